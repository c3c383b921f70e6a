#pragma once

// The known poses of the ground-truth cases (docs/accuracy.md): real meshes
// normalised, then bent, twisted, tapered or grown along their longest axis.

#include "core/mesh.h"
#include "core/operators.h"

#include <Eigen/Core>

#include <cmath>

namespace morphotex::bench {

/// The mesh centred, its longest extent along x, scaled to a unit bounding-box diagonal.
inline core::Mesh normalised(core::Mesh m) {
  const Eigen::RowVector3d lo = m.V.colwise().minCoeff(), hi = m.V.colwise().maxCoeff();
  m.V.rowwise() -= 0.5 * (lo + hi);
  Eigen::Index longest = 0;
  (hi - lo).maxCoeff(&longest);
  if (longest != 0) m.V.col(0).swap(m.V.col(longest));
  if (longest != 0) m.F.col(1).swap(m.F.col(2)); // a swap of axes mirrors: keep the faces outward
  m.V /= core::bounding_box_diagonal(m.V);
  return m;
}

/// Turned about x by an angle growing from 0 to `angle` along x.
inline Eigen::MatrixXd twist_about_x(const Eigen::MatrixXd& V, double angle) {
  const double lo = V.col(0).minCoeff(), hi = V.col(0).maxCoeff();
  Eigen::MatrixXd out = V;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const double a = angle * (V(v, 0) - lo) / (hi - lo);
    out(v, 1) = std::cos(a) * V(v, 1) - std::sin(a) * V(v, 2);
    out(v, 2) = std::sin(a) * V(v, 1) + std::cos(a) * V(v, 2);
  }
  return out;
}

/// The cross-section shrunk along x, by `amount` at the far end.
inline Eigen::MatrixXd taper_along_x(const Eigen::MatrixXd& V, double amount) {
  const double lo = V.col(0).minCoeff(), hi = V.col(0).maxCoeff();
  Eigen::MatrixXd out = V;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const double s = 1 - amount * (V(v, 0) - lo) / (hi - lo);
    out(v, 1) *= s;
    out(v, 2) *= s;
  }
  return out;
}

/// Every point scaled by 1 + amount t² (t from 0 to 1 along x): a part that grows, not only turns.
inline Eigen::MatrixXd grow_along_x(const Eigen::MatrixXd& V, double amount) {
  const double lo = V.col(0).minCoeff(), hi = V.col(0).maxCoeff();
  Eigen::MatrixXd out = V;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const double t = (V(v, 0) - lo) / (hi - lo);
    out.row(v) = V.row(v) * (1 + amount * t * t);
  }
  return out;
}

} // namespace morphotex::bench
