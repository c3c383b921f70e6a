#include "core/raster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace morphotex::core {

void rasterize_triangle(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, int width,
                        int height, const std::function<void(int, int, const Eigen::Vector3d&)>& visit) {
  const double area = (p1 - p0).x() * (p2 - p0).y() - (p1 - p0).y() * (p2 - p0).x();
  if (!(std::abs(area) > 1e-12)) return;
  const double min_x = std::min({p0.x(), p1.x(), p2.x()}), max_x = std::max({p0.x(), p1.x(), p2.x()});
  const double min_y = std::min({p0.y(), p1.y(), p2.y()}), max_y = std::max({p0.y(), p1.y(), p2.y()});
  const int x0 = std::max(0, static_cast<int>(std::ceil(min_x - 0.5)));
  const int x1 = std::min(width - 1, static_cast<int>(std::floor(max_x - 0.5)));
  const int y0 = std::max(0, static_cast<int>(std::ceil(min_y - 0.5)));
  const int y1 = std::min(height - 1, static_cast<int>(std::floor(max_y - 0.5)));
  auto edge = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double x, double y) {
    return (b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x());
  };
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double cx = x + 0.5, cy = y + 0.5;
      const double w0 = edge(p1, p2, cx, cy) / area, w1 = edge(p2, p0, cx, cy) / area,
                   w2 = edge(p0, p1, cx, cy) / area;
      if (w0 >= 0 && w1 >= 0 && w2 >= 0) visit(x, y, Eigen::Vector3d(w0, w1, w2));
    }
}

DepthBuffer::DepthBuffer(int w, int h)
    : width(w), height(h), depth(Eigen::VectorXf::Constant(static_cast<Eigen::Index>(w) * h,
                                                           std::numeric_limits<float>::infinity())) {}

void DepthBuffer::draw(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
                       const Eigen::Vector3d& corner_depth) {
  rasterize_triangle(p0, p1, p2, width, height, [&](int x, int y, const Eigen::Vector3d& b) {
    const float z = static_cast<float>(b.dot(corner_depth));
    float& slot = depth(static_cast<Eigen::Index>(y) * width + x);
    slot = std::min(slot, z);
  });
}

} // namespace morphotex::core
