#pragma once

#include "core/fill.h"
#include "core/solver.h"
#include "io/image.h"
#include "io/result_writer.h"
#include "io/scene.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <vector>

namespace morphotex::io {

/// What a result wears besides its photos as loaded: with several photos,
/// each levelled to photo 0's exposure where they meet (core::level_photos);
/// with a fill, the (levelled) colours spread over what no photo textures.
/// The command line's `solve` and the viewer's export write the same.
struct ResultColours {
  std::vector<std::int8_t> face_photo; ///< #F: the photo each face wears, -1 for none
  std::vector<Image> levelled;         ///< photo k levelled, with several photos; empty with one
  nlohmann::json levels;               ///< report.json's "colour_levels"; null with one photo
  std::optional<core::SurfaceFill> fill;

  /// The photos to write: the levelled ones where there are, else the scene's.
  [[nodiscard]] std::vector<ResultPhoto> photos(const Scene& scene) const;
};

[[nodiscard]] ResultColours colour_result(const Scene& scene, const core::Snapshot& last, bool fill);

} // namespace morphotex::io
