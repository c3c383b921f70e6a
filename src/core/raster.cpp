#include "core/raster.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace morphotex::core {

DepthBuffer::DepthBuffer(int w, int h)
    : width(w), height(h), depth(Eigen::VectorXf::Constant(static_cast<Eigen::Index>(w) * h,
                                                           std::numeric_limits<float>::infinity())) {}

void DepthBuffer::draw(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
                       const Eigen::Vector3d& corner_depth) {
  rasterize_triangle(p0, p1, p2, width, height, [&](int x, int y, const Eigen::Vector3d& b) {
    const float z = static_cast<float>(b.dot(corner_depth));
    float& slot = depth(static_cast<Eigen::Index>(y) * width + x);
    slot = std::min(slot, z);
  });
}

DepthProbes::DepthProbes(int width, int height, const std::vector<int>& pixels)
    : width_(width), height_(height), tiles_x_((width + tile - 1) / tile), tiles_y_((height + tile - 1) / tile) {
  const auto cells = static_cast<std::int64_t>(width) * height;
  if (width < 0 || height < 0 || cells > std::numeric_limits<int>::max())
    throw std::invalid_argument("depth probes: a grid of " + std::to_string(width) + " x " + std::to_string(height) +
                                " pixels does not fit int indices");
  for (int pixel : pixels)
    if (pixel < 0 || pixel >= cells) throw std::out_of_range("depth probes: pixel " + std::to_string(pixel) + " is off the grid");
  if (static_cast<std::size_t>(width) * static_cast<std::size_t>(height) <= dense_pixels_per_probe * pixels.size()) {
    dense_.emplace(width, height);
    pixels_ = pixels;
    return;
  }
  // Each distinct pixel is one probe, and the probes are sorted by tile so
  // that a triangle visits only the tiles its box covers.
  std::vector<int> distinct = pixels;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  const auto tile_of = [&](int pixel) { return (pixel / width / tile) * tiles_x_ + (pixel % width) / tile; };
  tile_start_.assign(static_cast<std::size_t>(tiles_x_) * tiles_y_ + 1, 0);
  for (int pixel : distinct) ++tile_start_[tile_of(pixel) + 1];
  for (std::size_t t = 1; t < tile_start_.size(); ++t) tile_start_[t] += tile_start_[t - 1];
  std::vector<int> next(tile_start_.begin(), tile_start_.end() - 1);
  std::vector<int> probe_of_distinct(distinct.size());
  probe_x_.resize(distinct.size());
  probe_y_.resize(distinct.size());
  for (std::size_t i = 0; i < distinct.size(); ++i) {
    const int probe = next[tile_of(distinct[i])]++;
    probe_of_distinct[i] = probe;
    probe_x_[probe] = distinct[i] % width;
    probe_y_[probe] = distinct[i] / width;
  }
  slot_of_.resize(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i)
    slot_of_[i] = probe_of_distinct[std::lower_bound(distinct.begin(), distinct.end(), pixels[i]) - distinct.begin()];
  depth_.assign(distinct.size(), std::numeric_limits<float>::infinity());
}

void DepthProbes::draw(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
                       const Eigen::Vector3d& corner_depth) {
  if (dense_) return dense_->draw(p0, p1, p2, corner_depth);
  const TriangleScan scan(p0, p1, p2, width_, height_);
  if (scan.x1 < scan.x0 || scan.y1 < scan.y0) return;
  // A box covers a dozen probes for every one inside: tested without branches.
  Eigen::Vector3d b;
  for (int ty = scan.y0 / tile; ty <= scan.y1 / tile; ++ty)
    for (int tx = scan.x0 / tile; tx <= scan.x1 / tile; ++tx) {
      const int t = ty * tiles_x_ + tx;
      for (int probe = tile_start_[t]; probe < tile_start_[t + 1]; ++probe) {
        const int x = probe_x_[probe], y = probe_y_[probe];
        const bool inside = scan.covers(x, y, b) & (x >= scan.x0) & (x <= scan.x1) & (y >= scan.y0) & (y <= scan.y1);
        const float z = static_cast<float>(b.dot(corner_depth));
        depth_[probe] = inside ? std::min(depth_[probe], z) : depth_[probe];
      }
    }
}

std::vector<std::uint8_t> covered_pixels(const Eigen::MatrixXi& F, const Eigen::MatrixXd& points,
                                         const std::vector<std::uint8_t>& use, int width, int height) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(width) * height, 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (!use.empty() && !use[f]) continue;
    rasterize_triangle(points.row(F(f, 0)), points.row(F(f, 1)), points.row(F(f, 2)), width, height,
                       [&](int x, int y, const Eigen::Vector3d&) { mask[static_cast<std::size_t>(y) * width + x] = 1; });
  }
  return mask;
}

std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> mask_outline(const std::vector<std::uint8_t>& mask, int width,
                                                                       int height) {
  auto at = [&](int x, int y) -> int {
    if (x < 0 || y < 0 || x >= width || y >= height) return 0;
    return mask[static_cast<std::size_t>(y) * width + x] ? 1 : 0;
  };
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> segments;
  // Cells between the centres of pixels (x, y) and (x + 1, y + 1), one ring past the border.
  for (int y = -1; y < height; ++y)
    for (int x = -1; x < width; ++x) {
      const int a = at(x, y), b = at(x + 1, y), c = at(x + 1, y + 1), d = at(x, y + 1);
      const int code = a | (b << 1) | (c << 2) | (d << 3);
      if (code == 0 || code == 15) continue;
      // Edge midpoints of the cell: top, right, bottom, left.
      const double cx = x + 0.5, cy = y + 0.5;
      const Eigen::Vector2d top(cx + 0.5, cy), right(cx + 1, cy + 0.5), bottom(cx + 0.5, cy + 1), left(cx, cy + 0.5);
      auto add = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q) { segments.emplace_back(p, q); };
      switch (code) {
      case 1: case 14: add(left, top); break;
      case 2: case 13: add(top, right); break;
      case 3: case 12: add(left, right); break;
      case 4: case 11: add(right, bottom); break;
      case 6: case 9: add(top, bottom); break;
      case 7: case 8: add(left, bottom); break;
      case 5: add(left, top), add(right, bottom); break;  // diagonal corners a and c: two pieces
      case 10: add(top, right), add(left, bottom); break; // diagonal corners b and d
      }
    }
  return segments;
}

std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>
textured_region_outline(const Eigen::MatrixXi& F, const Eigen::MatrixXd& uv, const std::vector<std::uint8_t>& textured,
                        int width, int height) {
  const double scale = std::min(1.0, 1024.0 / std::max(width, height));
  const int w = std::max(1, static_cast<int>(width * scale));
  const int h = std::max(1, static_cast<int>(height * scale));
  const Eigen::MatrixXd grid_uv = uv * scale;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> segments = mask_outline(covered_pixels(F, grid_uv, textured, w, h), w, h);
  for (auto& [p, q] : segments) p /= scale, q /= scale;
  return segments;
}

} // namespace morphotex::core
