#pragma once

#include <Eigen/Core>

#include <functional>

namespace morphotex::core {

/// Scan-converts one triangle given in pixel coordinates (x right, y down, the
/// top-left pixel's centre at (0.5, 0.5)) into a width x height grid. For every
/// pixel whose centre lies inside, calls visit(x, y, b) with the barycentric
/// coordinates b of the centre. Either orientation is accepted.
void rasterize_triangle(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, int width,
                        int height, const std::function<void(int, int, const Eigen::Vector3d&)>& visit);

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

} // namespace morphotex::core
