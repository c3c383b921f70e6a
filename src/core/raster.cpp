#include "core/raster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace morphotex::core {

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
