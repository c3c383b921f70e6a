#include "core/nearest_pixel.h"

#include <cmath>
#include <limits>

namespace morphotex::core {

NearestPixels nearest_inside_pixels(const std::vector<std::uint8_t>& inside, int width, int height) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  NearestPixels out{std::vector<int>(n, -1), std::vector<float>(n, std::numeric_limits<float>::infinity())};
  for (std::size_t k = 0; k < n; ++k)
    if (inside[k]) out.source[k] = static_cast<int>(k), out.distance[k] = 0;
  auto offer = [&](int x, int y, int nx, int ny) {
    if (nx < 0 || ny < 0 || nx >= width || ny >= height) return;
    const int s = out.source[static_cast<std::size_t>(ny) * width + nx];
    if (s < 0) return;
    const float dx = static_cast<float>(s % width - x), dy = static_cast<float>(s / width - y);
    const float d = std::sqrt(dx * dx + dy * dy);
    const std::size_t k = static_cast<std::size_t>(y) * width + x;
    if (d < out.distance[k]) out.distance[k] = d, out.source[k] = s;
  };
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) offer(x, y, x - 1, y), offer(x, y, x - 1, y - 1), offer(x, y, x, y - 1),
                                    offer(x, y, x + 1, y - 1);
    for (int x = width - 1; x >= 0; --x) offer(x, y, x + 1, y);
  }
  for (int y = height - 1; y >= 0; --y) {
    for (int x = width - 1; x >= 0; --x) offer(x, y, x + 1, y), offer(x, y, x + 1, y + 1), offer(x, y, x, y + 1),
                                         offer(x, y, x - 1, y + 1);
    for (int x = 0; x < width; ++x) offer(x, y, x - 1, y);
  }
  return out;
}

std::vector<std::uint8_t> grow_silhouette(const std::vector<std::uint8_t>& alpha, int width, int height,
                                          double margin) {
  std::vector<std::uint8_t> inside(alpha.size());
  for (std::size_t k = 0; k < alpha.size(); ++k) inside[k] = alpha[k] >= 128;
  const NearestPixels nearest = nearest_inside_pixels(inside, width, height);
  std::vector<std::uint8_t> grown(alpha.size());
  for (std::size_t k = 0; k < alpha.size(); ++k) grown[k] = nearest.distance[k] <= margin ? 255 : 0;
  return grown;
}

} // namespace morphotex::core
