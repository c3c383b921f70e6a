#pragma once

#include <Eigen/Core>

namespace morphotex::core {

/// A point on a mesh: a face's three vertices with barycentric weights. A vertex
/// is the point with weights (1, 0, 0).
struct SurfacePoint {
  Eigen::Vector3i vertices = Eigen::Vector3i::Zero();
  Eigen::Vector3d bary = Eigen::Vector3d(1, 0, 0);

  [[nodiscard]] static SurfacePoint at_vertex(int v) { return {Eigen::Vector3i(v, v, v), Eigen::Vector3d(1, 0, 0)}; }

  /// The point's position on the shape V (#V by 3).
  [[nodiscard]] Eigen::Vector3d position(const Eigen::MatrixXd& V) const {
    return bary(0) * V.row(vertices(0)).transpose() + bary(1) * V.row(vertices(1)).transpose() +
           bary(2) * V.row(vertices(2)).transpose();
  }

  [[nodiscard]] bool operator==(const SurfacePoint& o) const { return vertices == o.vertices && bary == o.bary; }
};

/// A strict weak order on surface points, for maps keyed by them.
struct SurfacePointLess {
  [[nodiscard]] bool operator()(const SurfacePoint& a, const SurfacePoint& b) const {
    for (int k = 0; k < 3; ++k)
      if (a.vertices(k) != b.vertices(k)) return a.vertices(k) < b.vertices(k);
    for (int k = 0; k < 3; ++k)
      if (a.bary(k) != b.bary(k)) return a.bary(k) < b.bary(k);
    return false;
  }
};

} // namespace morphotex::core
