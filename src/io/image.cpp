#include "io/image.h"

#include "core/error.h"
#include "core/nearest_pixel.h"
#include "io/atomic_output.h"
#include "io/read_file.h"

#include <algorithm>
#include <stb_image.h>
#include <stb_image_write.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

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

namespace {

std::uint32_t le16(const std::string& b, std::size_t at) {
  return static_cast<std::uint8_t>(b[at]) | static_cast<std::uint8_t>(b[at + 1]) << 8;
}
std::uint32_t le32(const std::string& b, std::size_t at) { return le16(b, at) | le16(b, at + 2) << 16; }
std::uint32_t be32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int k = 0; k < 4; ++k) v = v << 8 | static_cast<std::uint8_t>(b[at + k]);
  return v;
}

enum class PhotoFormat { Png, Jpeg, Bmp, Tga, Unknown };

PhotoFormat sniff(const std::string& b) {
  if (b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) return PhotoFormat::Png;
  if (b.compare(0, 3, "\xff\xd8\xff") == 0) return PhotoFormat::Jpeg;
  if (b.compare(0, 2, "BM") == 0) return PhotoFormat::Bmp;
  // TGA has no magic: a header whose fields are those of a colour-mapped,
  // true-colour or grey image, plain or run-length encoded.
  if (b.size() >= 18) {
    const int colormap = static_cast<std::uint8_t>(b[1]), type = static_cast<std::uint8_t>(b[2]);
    const int bpp = static_cast<std::uint8_t>(b[16]);
    const bool known_type = type == 1 || type == 2 || type == 3 || type == 9 || type == 10 || type == 11;
    if (colormap <= 1 && known_type && (bpp == 8 || bpp == 15 || bpp == 16 || bpp == 24 || bpp == 32))
      return PhotoFormat::Tga;
  }
  return PhotoFormat::Unknown;
}

/// A BMP's pixel rows must all be in the file (stb_image fills missing rows with black).
void check_bmp(const std::string& path, const std::string& b) {
  if (b.size() < 26) throw IoError(path + ": the BMP file is cut short (" + std::to_string(b.size()) + " bytes)");
  const std::uint64_t offset = le32(b, 10), header = le32(b, 14);
  std::int64_t w = 0, h = 0;
  std::uint64_t bpp = 0, compression = 0;
  if (header == 12) {
    w = static_cast<std::int16_t>(le16(b, 18));
    h = static_cast<std::int16_t>(le16(b, 20));
    bpp = le16(b, 24);
  } else {
    if (b.size() < 34) throw IoError(path + ": the BMP header is cut short");
    w = static_cast<std::int32_t>(le32(b, 18));
    h = static_cast<std::int32_t>(le32(b, 22));
    bpp = le16(b, 28);
    compression = le32(b, 30);
  }
  if (compression != 0 && compression != 3 && compression != 6) return; // compressed: stb decodes or refuses it
  const std::uint64_t row = (static_cast<std::uint64_t>(std::llabs(w)) * bpp + 31) / 32 * 4;
  const std::uint64_t needed = offset + row * static_cast<std::uint64_t>(std::llabs(h));
  if (needed > b.size())
    throw IoError(path + ": the BMP file is cut short (" + std::to_string(b.size()) + " bytes; its " +
                  std::to_string(std::llabs(w)) + " x " + std::to_string(std::llabs(h)) + " pixels need " +
                  std::to_string(needed) + ")");
}

/// Every PNG chunk must lie inside the file: stb_image reserves a chunk's
/// claimed length before reading it (a 100-byte file claiming a 1 GB chunk
/// would cost 2 GB).
void check_png(const std::string& path, const std::string& b) {
  std::size_t at = 8;
  while (at + 12 <= b.size()) {
    const std::uint64_t length = be32(b, at);
    std::string type = b.substr(at + 4, 4);
    for (char& c : type)
      if (!std::isalpha(static_cast<unsigned char>(c))) c = '?'; // a chunk type is four letters
    if (at + 12 + length > b.size())
      throw IoError(path + ": the PNG file is cut short (its " + type + " chunk at byte " + std::to_string(at) +
                    " claims " + std::to_string(length) + " bytes; " + std::to_string(b.size() - at - 12) +
                    " remain)");
    if (type == "IEND") return;
    at += 12 + length;
  }
  throw IoError(path + ": the PNG file is cut short (it ends without an IEND chunk)");
}

/// A TGA's pixels must all be in the file: the plain layout by its size, the
/// run-length encoded one by walking its packets (without decoding them).
void check_tga(const std::string& path, const std::string& b) {
  const std::uint64_t id_length = static_cast<std::uint8_t>(b[0]);
  const int type = static_cast<std::uint8_t>(b[2]);
  const std::uint64_t map_length = le16(b, 5), map_bits = static_cast<std::uint8_t>(b[7]);
  const std::uint64_t w = le16(b, 12), h = le16(b, 14), bpp = static_cast<std::uint8_t>(b[16]);
  const std::uint64_t pixel_bytes = (bpp + 7) / 8;
  std::uint64_t at = 18 + id_length + (b[1] ? map_length * ((map_bits + 7) / 8) : 0);
  const std::uint64_t pixels = w * h;
  const auto cut_short = [&] {
    return IoError(path + ": the TGA file is cut short (" + std::to_string(b.size()) + " bytes for " +
                   std::to_string(w) + " x " + std::to_string(h) + " pixels)");
  };
  if (type < 9) {
    if (at + pixels * pixel_bytes > b.size()) throw cut_short();
    return;
  }
  for (std::uint64_t done = 0; done < pixels;) {
    if (at >= b.size()) throw cut_short();
    const unsigned packet = static_cast<std::uint8_t>(b[at++]);
    const std::uint64_t count = (packet & 0x7f) + 1;
    at += (packet & 0x80) ? pixel_bytes : count * pixel_bytes;
    done += count;
  }
  if (at > b.size()) throw cut_short();
}

} // namespace

void check_photo_header(const std::string& path, const std::string& bytes) {
  const PhotoFormat format = sniff(bytes);
  if (format == PhotoFormat::Unknown)
    throw IoError(path + ": not a PNG, JPEG, BMP or TGA photo");
  int w = 0, h = 0, channels = 0;
  if (!stbi_info_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), static_cast<int>(bytes.size()), &w, &h,
                             &channels))
    throw IoError(path + ": cannot decode the photo (" + std::string(stbi_failure_reason()) + ")");
  if (w <= 0 || h <= 0) throw IoError(path + ": the photo is empty");
  const std::uint64_t pixels = static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h);
  if (pixels > kMaxPhotoPixels)
    throw IoError(path + ": the photo is " + std::to_string(w) + " x " + std::to_string(h) + " pixels, over the " +
                  std::to_string(kMaxPhotoPixels / 1000000) + "-megapixel limit");
  if (format == PhotoFormat::Png) check_png(path, bytes);
  if (format == PhotoFormat::Bmp) check_bmp(path, bytes);
  if (format == PhotoFormat::Tga) check_tga(path, bytes);
}

std::pair<int, int> photo_size(const std::string& path, const std::string& bytes) {
  check_photo_header(path, bytes);
  int w = 0, h = 0, channels = 0;
  stbi_info_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), static_cast<int>(bytes.size()), &w, &h,
                        &channels);
  return {w, h};
}

Image load_image(const std::string& path, bool bleed) {
  std::error_code ec;
  if (path.empty()) throw IoError("the scene names no photo file (\"image\" is empty)");
  if (!std::filesystem::exists(path, ec)) throw IoError(path + ": photo not found");
  return decode_image(path, read_file(path, "photo"), bleed);
}

Image decode_image(const std::string& path, const std::string& bytes, bool bleed) {
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw IoError(path + ": the photo file is over 2 GB");
  check_photo_header(path, bytes);
  int w = 0, h = 0, channels = 0;
  stbi_uc* data = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                                        static_cast<int>(bytes.size()), &w, &h, &channels, 4);
  if (!data) throw IoError(path + ": cannot decode the photo (" + std::string(stbi_failure_reason()) + ")");
  Image image;
  image.width = w;
  image.height = h;
  image.has_alpha = channels == 2 || channels == 4;
  image.file_bytes = bytes;
  image.rgba.assign(data, data + static_cast<std::size_t>(w) * h * 4);
  stbi_image_free(data);
  if (w <= 0 || h <= 0) throw IoError(path + ": the photo is empty");
  if (bleed && image.has_alpha) bleed_subject_colours(image);
  return image;
}

std::string encode_png(const Image& image) {
  std::string bytes;
  const auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
  };
  if (!stbi_write_png_to_func(append, &bytes, image.width, image.height, 4, image.rgba.data(), image.width * 4))
    throw EnvironmentError("cannot encode a " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                           " PNG");
  return bytes;
}

void save_png(const std::string& path, const Image& image) { write_file_atomically(path, encode_png(image)); }

void unpremultiply(Image& image) {
  for (std::size_t k = 0; k + 3 < image.rgba.size(); k += 4) {
    const int a = image.rgba[k + 3];
    if (a == 0 || a == 255) continue;
    for (int c = 0; c < 3; ++c)
      image.rgba[k + c] = static_cast<std::uint8_t>(std::min(255, (image.rgba[k + c] * 255 + a / 2) / a));
  }
}

} // namespace morphotex::io
