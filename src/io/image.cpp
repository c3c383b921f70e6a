#include "io/image.h"

#include "core/error.h"
#include "core/nearest_pixel.h"
#include "io/atomic_output.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <filesystem>

namespace morphotex::io {

std::vector<std::uint8_t> Image::alpha() const {
  std::vector<std::uint8_t> a(static_cast<std::size_t>(width) * height);
  for (std::size_t k = 0; k < a.size(); ++k) a[k] = rgba[4 * k + 3];
  return a;
}

void bleed_subject_colours(Image& image) {
  const std::vector<std::uint8_t> a = image.alpha();
  std::vector<std::uint8_t> inside(a.size());
  bool any = false;
  for (std::size_t k = 0; k < a.size(); ++k) any |= (inside[k] = a[k] >= 128) != 0;
  if (!any) return;
  const core::NearestPixels nearest = core::nearest_inside_pixels(inside, image.width, image.height);
  for (std::size_t k = 0; k < a.size(); ++k)
    if (!inside[k])
      for (int c = 0; c < 3; ++c) image.rgba[4 * k + c] = image.rgba[4 * static_cast<std::size_t>(nearest.source[k]) + c];
}

Image load_image(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw IoError(path + ": photo not found");
  int w = 0, h = 0, channels = 0;
  stbi_uc* data = stbi_load(path.c_str(), &w, &h, &channels, 4);
  if (!data) throw IoError(path + ": cannot decode the photo (" + std::string(stbi_failure_reason()) + ")");
  Image image;
  image.width = w;
  image.height = h;
  image.has_alpha = channels == 2 || channels == 4;
  image.rgba.assign(data, data + static_cast<std::size_t>(w) * h * 4);
  stbi_image_free(data);
  if (w <= 0 || h <= 0) throw IoError(path + ": the photo is empty");
  if (image.has_alpha) bleed_subject_colours(image);
  return image;
}

void save_png(const std::string& path, const Image& image) {
  write_atomically(path, [&](const std::string& temporary) {
    if (!stbi_write_png(temporary.c_str(), image.width, image.height, 4, image.rgba.data(), image.width * 4))
      throw IoError(path + ": cannot write the PNG");
  });
}

} // namespace morphotex::io
