#pragma once

#include "io/image.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace morphotex::io {

/// An outline drawn on the photo, in the features' pixel coordinates.
using MaskPolygon = std::vector<Eigen::Vector2d>;

/// The photo's subject where the photo's alpha channel does not say (a JPEG)
/// or says it wrong: a mask file (white = subject) and polygons drawn on the
/// photo, united. A scene writes it as "mask": "cup_mask.png", or as
/// {"file": "cup_mask.png", "polygons": [[[x, y], ...], ...]} (either part
/// optional). Where a scene has a mask, it replaces the photo's own alpha.
struct SubjectMask {
  std::string file_entry;               ///< as written in the scene; empty: no file
  std::string file_path;                ///< resolved against the scene's folder
  std::vector<std::uint8_t> file_alpha; ///< the file's subject (0 / 255), once loaded
  std::vector<MaskPolygon> polygons;

  [[nodiscard]] bool empty() const { return file_entry.empty() && polygons.empty(); }
};

/// The most points a scene's mask polygons may have together: far more than
/// any outline drawn or traced needs.
inline constexpr std::size_t kMaxMaskPoints = 250'000;

/// The pixels whose centres lie inside any of the polygons (each by the
/// even-odd rule), as 0 / 255, row-major width x height.
[[nodiscard]] std::vector<std::uint8_t> rasterize_polygons(const std::vector<MaskPolygon>& polygons, int width,
                                                           int height);

/// A mask picture's subject: its white pixels (mean of red, green and blue at
/// least 128) that are not transparent, as 0 / 255.
[[nodiscard]] std::vector<std::uint8_t> subject_of_mask_image(const Image& mask);

/// The photo as morphotex textures with it: the mask (where there is one) as
/// its alpha, and the colours under a transparent background replaced by the
/// nearest subject colour (bleed_subject_colours).
/// \param photo as decoded, colours untouched
[[nodiscard]] Image compose_subject(const Image& photo, const SubjectMask& mask);

/// Reads the scene's "mask" entry (a file name, or an object with "file"
/// and "polygons"); file_path is left for the scene to resolve. `where`
/// names the scene in messages.
/// \throw InputError naming the scene, the polygon and the point
[[nodiscard]] SubjectMask parse_mask(const nlohmann::json& value, const std::string& where);

/// The "mask" entry as parse_mask reads it back; null for an empty mask.
[[nodiscard]] nlohmann::json mask_to_json(const SubjectMask& mask);

/// Loads the mask's file, checked against the photo's size.
/// \throw IoError naming the mask file when it is missing or unreadable
/// \throw InputError naming it when its size is not the photo's
void load_mask_file(SubjectMask& mask, int photo_width, int photo_height);

} // namespace morphotex::io
