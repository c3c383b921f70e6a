#pragma once

#include "core/fill.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace morphotex::core {

/// A photo's colour correction, per channel: gain * colour + offset (colours in [0, 1]).
struct ColourLevels {
  Eigen::Array3f gain = Eigen::Array3f::Ones();
  Eigen::Array3f offset = Eigen::Array3f::Zero();

  [[nodiscard]] Eigen::Vector3f apply(const Eigen::Vector3f& colour) const {
    return (gain * colour.array() + offset).max(0.0f).min(1.0f).matrix();
  }
  [[nodiscard]] bool identity() const { return (gain == 1.0f).all() && (offset == 0.0f).all(); }
};

/// Where two photos meet: at each vertex of an edge between faces of photos
/// k and l, both photos' colours there.
struct SeamSample {
  int photo_a = 0, photo_b = 0;
  Eigen::Vector3f a = Eigen::Vector3f::Zero(), b = Eigen::Vector3f::Zero();
};
[[nodiscard]] std::vector<SeamSample> seam_samples(const Eigen::MatrixXi& F, const std::vector<std::int8_t>& face_photo,
                                                   const std::vector<const Eigen::MatrixXd*>& uvs,
                                                   const std::vector<PhotoPixels>& photos);

/// A gain and an offset per photo and channel that bring the photos to photo
/// 0's exposure where they meet (the seam samples, in one least-squares
/// solve), each held towards no change by `stiffness` (per photo, against
/// all samples' weight). Photo 0 is the reference: levelling every photo
/// freely would darken them all (smaller colours, smaller differences). The
/// first, global half of Waechter et al.'s colour adjustment; without seams,
/// no change.
/// \param same_exposure where given, photo k shares the exposure of photo
///        same_exposure[k] (a mirror its source's): seams between them are not
///        levelled, and k takes that photo's levels
[[nodiscard]] std::vector<ColourLevels> level_photos(const std::vector<SeamSample>& seams, int photo_count,
                                                     const std::vector<int>& same_exposure = {},
                                                     double stiffness = 0.05);

/// The mean colour difference across the seams (mean absolute per channel,
/// colours in [0, 1]) with the levels applied.
[[nodiscard]] double seam_difference(const std::vector<SeamSample>& seams, const std::vector<ColourLevels>& levels);

} // namespace morphotex::core
