#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace morphotex::core {

/// A mirrored photo's penalty (LabelPhoto::penalty): where it and a real
/// photo see a face about as well, the real one textures it.
inline constexpr double kMirrorPenalty = 0.5;

/// What the labelling knows of one photo.
struct LabelPhoto {
  const std::vector<std::uint8_t>* textured = nullptr; ///< #F: 1 where the photo may texture the face
  const std::vector<float>* stretch = nullptr;         ///< #F: 0.5 log2(photo area / (3D area * scale^2))
  double scale = 1;   ///< the global camera's scale (pixels per mesh unit)
  double penalty = 0; ///< added to its cost everywhere (in halvings of pixel density): a mirror's
};

/// How the labelling weighs quality against seams.
struct LabelSettings {
  /// Cost of a seam per mean edge length, in the data term's units (one unit:
  /// a photo with half the pixels per unit of surface of the best one).
  double seam = 1.0;
  /// Cost of leaving a face without a photo that could texture it.
  double untextured = 8.0;
};

/// Which photo each face wears (-1: none), as a labelling: each face's cost
/// for photo k is how much fewer photo pixels per unit of its surface k
/// gives than the best photo that may texture it (foreshortening and
/// resolution: PhotoView::stretch and the camera's scale), plus k's penalty;
/// a photo that may not texture it is out; and two faces across an edge with
/// different photos pay a seam in proportion to the edge's length (a Potts
/// term, Lempitsky and Ivanov 2007). Minimised by alpha-expansion (CGAL's
/// graph cut), from each face's best photo.
[[nodiscard]] std::vector<std::int8_t> label_faces(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                                   const std::vector<LabelPhoto>& photos,
                                                   const LabelSettings& settings = {});

/// Each face's best photo alone (no seam term): the labelling's start.
[[nodiscard]] std::vector<std::int8_t> best_photo_per_face(Eigen::Index faces, const std::vector<LabelPhoto>& photos);

} // namespace morphotex::core
