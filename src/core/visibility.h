#pragma once

#include "core/cameras.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace morphotex::core {

struct VisibilitySettings {
  double grazing_angle_degrees = 80.0; ///< faces seen more obliquely than this get no photo
  double depth_tolerance = 0.0;        ///< in the units of V; 0 picks 2 mean edge lengths
};

/// How far behind the nearest surface under the global camera a point still
/// counts as seen: settings.depth_tolerance (or two mean edge lengths), plus
/// the depth change across two photo pixels at the grazing limit.
/// \param camera_scale AffineCamera::scale(), pixels per unit length
[[nodiscard]] double depth_tolerance(const VisibilitySettings& settings, double mean_edge_length, double camera_scale);

/// Which faces receive the photo (1) and which are untextured (0). A face gets
/// the photo when (a) it faces the mean of its vertices' cameras within the
/// grazing angle, (b) it is the nearest surface under the global camera (a
/// depth buffer at the photo's resolution), (c) its centre projects inside the
/// photo and, if `alpha` is given (row-major width x height), onto the subject
/// (alpha >= 128), and (d) `vertex_allowed` (if not empty) holds for all three
/// of its vertices.
/// \param cameras #V by 8 packed per-vertex cameras, \param uv #V by 2 photo coordinates
[[nodiscard]] std::vector<std::uint8_t> textured_faces(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                                       const Eigen::MatrixXd& cameras, const Eigen::MatrixXd& uv,
                                                       const AffineCamera& global, int width, int height,
                                                       const VisibilitySettings& settings,
                                                       const std::vector<std::uint8_t>& alpha = {},
                                                       const std::vector<std::uint8_t>& vertex_allowed = {});

} // namespace morphotex::core
