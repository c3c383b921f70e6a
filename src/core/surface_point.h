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
};

} // namespace morphotex::core
