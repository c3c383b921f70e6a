#pragma once

#include "core/cameras.h"
#include "io/image.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace morphotex::io {

/// Software render of a mesh under an affine camera: textured faces sample the
/// photo at their interpolated photo coordinates (#V by 2 pixels), the others
/// are neutral grey; Lambert shading with a light at the viewer.
[[nodiscard]] Image render_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& uv,
                                const std::vector<std::uint8_t>& textured, const Image& photo,
                                const core::AffineCamera& camera, int width, int height);

/// A camera that looks along `view` (unit), with `up` roughly up in the
/// picture, framing V in a width x height picture with a margin.
[[nodiscard]] core::AffineCamera framing_camera(const Eigen::MatrixXd& V, const Eigen::Vector3d& view,
                                                const Eigen::Vector3d& up, int width, int height);

/// One picture of a result: the photo with its feature pixels, the input
/// mesh and the result as the photo sees them, and the result from the side.
/// Panels at the photo's aspect: at most 400 pixels high by default; with a
/// `width` x `height` given (both > 0), as large as fit and the picture
/// exactly that size.
[[nodiscard]] Image render_preview(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& result,
                                   const Eigen::MatrixXi& F, const Eigen::MatrixXd& uv,
                                   const std::vector<std::uint8_t>& textured, const Image& photo,
                                   const core::AffineCamera& global_camera, const Eigen::MatrixXd& feature_pixels,
                                   int width = 0, int height = 0);

} // namespace morphotex::io
