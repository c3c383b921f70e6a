#pragma once

#include "core/cameras.h"
#include "core/solver.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace morphotex::core {

/// How far, in pixels, each feature's point on the shape V lands from its pixel
/// under `camera`: what the deformation is for (one camera explains the photo).
[[nodiscard]] Eigen::VectorXd reprojection_errors(const std::vector<Feature>& features, const Eigen::MatrixXd& V,
                                                  const AffineCamera& camera);

/// Textured faces whose triangle in the photo (uv, #V by 2 pixels) is turned
/// over relative to the same face seen by `camera` on the shape V: places where
/// the texture folds over itself.
[[nodiscard]] int flipped_textured_faces(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& uv,
                                         const std::vector<std::uint8_t>& textured, const AffineCamera& camera);

} // namespace morphotex::core
