#pragma once

#include "core/surface_point.h"

#include <Eigen/Core>

#include <optional>

namespace morphotex::app {

struct Pick {
  int face = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();
  double distance = 0; ///< along the ray
};

/// The nearest face hit by the ray origin + t direction (t > 0), with the
/// barycentric point of the hit (Moller-Trumbore on every face).
[[nodiscard]] std::optional<Pick> pick_face(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                            const Eigen::Vector3d& origin, const Eigen::Vector3d& direction);

} // namespace morphotex::app
