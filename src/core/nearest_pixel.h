#pragma once

#include <cstdint>
#include <vector>

namespace morphotex::core {

/// For every pixel of a width x height grid, the index (y * width + x) of the
/// nearest pixel where `inside` is nonzero, and the distance to it, by two
/// raster sweeps that pass nearest sources on (exact but for rare ties);
/// -1 and +inf everywhere when nothing is inside.
struct NearestPixels {
  std::vector<int> source;
  std::vector<float> distance;
};
[[nodiscard]] NearestPixels nearest_inside_pixels(const std::vector<std::uint8_t>& inside, int width, int height);

/// The silhouette (alpha >= 128) grown by `margin` pixels, as 0 / 255.
[[nodiscard]] std::vector<std::uint8_t> grow_silhouette(const std::vector<std::uint8_t>& alpha, int width, int height,
                                                        double margin);

} // namespace morphotex::core
