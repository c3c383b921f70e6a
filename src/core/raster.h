#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace morphotex::core {

/// Scan-converts one triangle given in pixel coordinates (x right, y down, the
/// top-left pixel's centre at (0.5, 0.5)) into a width x height grid. For every
/// pixel whose centre lies inside, calls visit(x, y, b) with the barycentric
/// coordinates b of the centre. Either orientation is accepted.
/// A template so that the per-pixel visit inlines.
template <typename Visit>
void rasterize_triangle(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, int width,
                        int height, Visit&& visit) {
  const double area = (p1 - p0).x() * (p2 - p0).y() - (p1 - p0).y() * (p2 - p0).x();
  if (!(std::abs(area) > 1e-12)) return;
  const double min_x = std::min({p0.x(), p1.x(), p2.x()}), max_x = std::max({p0.x(), p1.x(), p2.x()});
  const double min_y = std::min({p0.y(), p1.y(), p2.y()}), max_y = std::max({p0.y(), p1.y(), p2.y()});
  // Clamped in double before the cast: a corner far outside the grid (or
  // NaN) must not overflow the conversion to int.
  const auto to_column = [](double x, int limit) {
    return static_cast<int>(std::clamp(std::isnan(x) ? -1.0 : x, -1.0, static_cast<double>(limit)));
  };
  const int x0 = std::max(0, to_column(std::ceil(min_x - 0.5), width));
  const int x1 = std::min(width - 1, to_column(std::floor(max_x - 0.5), width));
  const int y0 = std::max(0, to_column(std::ceil(min_y - 0.5), height));
  const int y1 = std::min(height - 1, to_column(std::floor(max_y - 0.5), height));
  const double inv = 1.0 / area;
  for (int y = y0; y <= y1; ++y) {
    const double cy = y + 0.5;
    for (int x = x0; x <= x1; ++x) {
      const double cx = x + 0.5;
      const double w0 = ((p2.x() - p1.x()) * (cy - p1.y()) - (p2.y() - p1.y()) * (cx - p1.x())) * inv;
      const double w1 = ((p0.x() - p2.x()) * (cy - p2.y()) - (p0.y() - p2.y()) * (cx - p2.x())) * inv;
      const double w2 = 1.0 - w0 - w1;
      if (w0 >= 0 && w1 >= 0 && w2 >= 0) visit(x, y, Eigen::Vector3d(w0, w1, w2));
    }
  }
}

/// A float depth buffer (smaller is nearer) over a width x height grid.
struct DepthBuffer {
  int width = 0, height = 0;
  Eigen::VectorXf depth; ///< row-major, +inf where empty

  DepthBuffer(int w, int h);
  [[nodiscard]] float at(int x, int y) const { return depth(static_cast<Eigen::Index>(y) * width + x); }
  /// Draws the triangle with per-corner depths, keeping the nearest.
  void draw(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
            const Eigen::Vector3d& corner_depth);
};

/// The pixels of a width x height grid that the given faces cover in the
/// plane of `points` (#V by 2, pixel coordinates), as 0 / 1, row-major;
/// faces with `use[f] == 0` are skipped (all are used when `use` is empty).
[[nodiscard]] std::vector<std::uint8_t> covered_pixels(const Eigen::MatrixXi& F, const Eigen::MatrixXd& points,
                                                       const std::vector<std::uint8_t>& use, int width, int height);

/// The outline of a 0 / 1 mask by marching squares over the pixel centres:
/// segments (pixel coordinates) between covered and uncovered pixels; the
/// grid's border counts as uncovered, so that every region is closed.
[[nodiscard]] std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>
mask_outline(const std::vector<std::uint8_t>& mask, int width, int height);

/// The outline, on a width x height photo, of the pixels the textured faces
/// take their colour from (uv: #V by 2 photo pixels), as segments in photo
/// pixels; rastered at most 1024 cells on the long side, so that large
/// photos stay cheap.
[[nodiscard]] std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>
textured_region_outline(const Eigen::MatrixXi& F, const Eigen::MatrixXd& uv, const std::vector<std::uint8_t>& textured,
                        int width, int height);

} // namespace morphotex::core
