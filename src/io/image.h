#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace morphotex::io {

/// An 8-bit RGBA picture, rows top to bottom.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba; ///< width * height * 4
  bool has_alpha = false;          ///< the file had an alpha channel (the subject's silhouette)
  /// The file's bytes as read (empty for a picture made in memory): a result
  /// copies the photo that was solved, not whatever the file holds by then.
  std::string file_bytes;

  [[nodiscard]] std::vector<std::uint8_t> alpha() const;
};

/// The largest photo read: 400 MB as RGBA, before the derived masks.
inline constexpr std::uint64_t kMaxPhotoPixels = 100'000'000;

/// Checks a photo file's header against its size before anything is decoded:
/// a supported format (PNG, JPEG, BMP, TGA by content), at most
/// kMaxPhotoPixels, and for BMP and TGA every pixel present in the file.
/// \throw IoError naming the file
void check_photo_header(const std::string& path, const std::string& bytes);

/// check_photo_header, then the width and height the header gives: what a
/// picture's size can be compared with before it is decoded.
[[nodiscard]] std::pair<int, int> photo_size(const std::string& path, const std::string& bytes);

/// Reads PNG, JPEG, BMP or TGA through stb_image. In a photo with an alpha
/// channel the colours under the transparent background are replaced by the
/// nearest subject colour (alpha kept), so that texture filtering and faces
/// that overlap the outline take the subject's colour, not the background's.
/// \param bleed false: the colours as in the file (a scene's mask may replace the alpha later)
/// \throw IoError naming the file when it is missing or cannot be decoded
[[nodiscard]] Image load_image(const std::string& path, bool bleed = true);

/// load_image on bytes already read; `path` names them in messages.
[[nodiscard]] Image decode_image(const std::string& path, const std::string& bytes, bool bleed = true);

/// The colour replacement that load_image does for photos with alpha.
void bleed_subject_colours(Image& image);

/// The PNG encoding of the image.
[[nodiscard]] std::string encode_png(const Image& image);

/// Writes a PNG (to a temporary name, every write checked, then renamed).
/// \throw EnvironmentError naming the file
void save_png(const std::string& path, const Image& image);

/// Turns colours premultiplied by their alpha (what a render cleared to
/// transparent black and resolved from multisamples holds) into straight
/// alpha, as PNG stores it: an edge pixel keeps the model's colour, not a
/// darkened one that shows as a dark fringe on a light page.
void unpremultiply(Image& image);

} // namespace morphotex::io
