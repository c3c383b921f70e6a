#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace morphotex::core {

/// One triangle in pixel coordinates (x right, y down, the top-left pixel's
/// centre at (0.5, 0.5)) over a width x height grid: the range of pixels its
/// bounding box covers, and whether a pixel's centre lies inside. Every scan
/// of the project decides "inside" here, so that a full depth buffer and the
/// probes below agree to the bit. Either orientation is accepted.
class TriangleScan {
public:
  TriangleScan(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, int width,
               int height)
      : p0_(p0), p1_(p1), p2_(p2) {
    const double area = (p1 - p0).x() * (p2 - p0).y() - (p1 - p0).y() * (p2 - p0).x();
    if (!(std::abs(area) > 1e-12)) return; // degenerate (or NaN): covers nothing
    const double min_x = std::min({p0.x(), p1.x(), p2.x()}), max_x = std::max({p0.x(), p1.x(), p2.x()});
    const double min_y = std::min({p0.y(), p1.y(), p2.y()}), max_y = std::max({p0.y(), p1.y(), p2.y()});
    // Clamped in double before the cast: a corner far outside the grid (or
    // NaN) must not overflow the conversion to int.
    const auto to_column = [](double x, int limit) {
      return static_cast<int>(std::clamp(std::isnan(x) ? -1.0 : x, -1.0, static_cast<double>(limit)));
    };
    x0 = std::max(0, to_column(std::ceil(min_x - 0.5), width));
    x1 = std::min(width - 1, to_column(std::floor(max_x - 0.5), width));
    y0 = std::max(0, to_column(std::ceil(min_y - 0.5), height));
    y1 = std::min(height - 1, to_column(std::floor(max_y - 0.5), height));
    inv_ = 1.0 / area;
  }

  int x0 = 0, x1 = -1, y0 = 0, y1 = -1; ///< the pixels to test, inclusive; empty when x1 < x0 or y1 < y0

  /// Whether the centre of pixel (x, y) is inside, with its barycentrics in b.
  bool covers(int x, int y, Eigen::Vector3d& b) const {
    const double cx = x + 0.5, cy = y + 0.5;
    const double w0 = ((p2_.x() - p1_.x()) * (cy - p1_.y()) - (p2_.y() - p1_.y()) * (cx - p1_.x())) * inv_;
    const double w1 = ((p0_.x() - p2_.x()) * (cy - p2_.y()) - (p0_.y() - p2_.y()) * (cx - p2_.x())) * inv_;
    const double w2 = 1.0 - w0 - w1;
    b = Eigen::Vector3d(w0, w1, w2);
    return w0 >= 0 && w1 >= 0 && w2 >= 0;
  }

private:
  Eigen::Vector2d p0_, p1_, p2_;
  double inv_ = 0;
};

/// Scan-converts one triangle into a width x height grid (TriangleScan's
/// conventions): for every pixel whose centre lies inside, calls
/// visit(x, y, b) with the barycentric coordinates b of the centre.
/// A template so that the per-pixel visit inlines.
template <typename Visit>
void rasterize_triangle(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, int width,
                        int height, Visit&& visit) {
  const TriangleScan scan(p0, p1, p2, width, height);
  Eigen::Vector3d b;
  for (int y = scan.y0; y <= scan.y1; ++y)
    for (int x = scan.x0; x <= scan.x1; ++x)
      if (scan.covers(x, y, b)) visit(x, y, b);
}

/// A float depth buffer (smaller is nearer) over a width x height grid.
struct DepthBuffer {
  int width = 0, height = 0;
  Eigen::VectorXf depth; ///< row-major, +inf where empty

  DepthBuffer(int w, int h);
  [[nodiscard]] float at(int x, int y) const { return depth(static_cast<Eigen::Index>(y) * width + x); }
  /// Draws the triangle with per-corner depths, keeping the nearest.
  void draw(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
            const Eigen::Vector3d& corner_depth);
};

/// The nearest depth at chosen pixels of a width x height grid: what a
/// DepthBuffer would hold there, bit for bit, without filling the rest. A
/// test that reads one pixel per face (visibility) then costs the faces'
/// probes, not every pixel the mesh covers.
class DepthProbes {
public:
  /// \param pixels row-major pixel indices (y * width + x), repeats allowed
  DepthProbes(int width, int height, const std::vector<int>& pixels);
  /// Draws the triangle with per-corner depths, keeping the nearest at each probe.
  void draw(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
            const Eigen::Vector3d& corner_depth);
  /// The depth at pixels[i] of the constructor's list (+inf where nothing was drawn).
  [[nodiscard]] float at(std::size_t i) const {
    return dense_ ? dense_->depth(pixels_[i]) : depth_[slot_of_[i]];
  }

private:
  static constexpr int tile = 8; ///< pixels per side of the buckets the probes are sorted into
  /// A grid of at most this many pixels per probe is drawn whole: sorting the
  /// probes would cost more than filling it (a small photo, a dense mesh).
  static constexpr std::size_t dense_pixels_per_probe = 16;
  std::optional<DepthBuffer> dense_;
  std::vector<int> pixels_; ///< the constructor's list, read in the dense case
  int width_, height_, tiles_x_, tiles_y_;
  std::vector<int> slot_of_;      ///< per given pixel, its probe
  std::vector<int> tile_start_;   ///< probes of tile t: [tile_start_[t], tile_start_[t + 1])
  std::vector<int> probe_x_, probe_y_; ///< each probe's pixel
  std::vector<float> depth_;
};

/// The pixels of a width x height grid that the given faces cover in the
/// plane of `points` (#V by 2, pixel coordinates), as 0 / 1, row-major;
/// faces with `use[f] == 0` are skipped (all are used when `use` is empty).
[[nodiscard]] std::vector<std::uint8_t> covered_pixels(const Eigen::MatrixXi& F, const Eigen::MatrixXd& points,
                                                       const std::vector<std::uint8_t>& use, int width, int height);

/// The outline of a 0 / 1 mask by marching squares over the pixel centres:
/// segments (pixel coordinates) between covered and uncovered pixels; the
/// grid's border counts as uncovered, so that every region is closed.
[[nodiscard]] std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>
mask_outline(const std::vector<std::uint8_t>& mask, int width, int height);

/// The outline, on a width x height photo, of the pixels the textured faces
/// take their colour from (uv: #V by 2 photo pixels), as segments in photo
/// pixels; rastered at most 1024 cells on the long side, so that large
/// photos stay cheap.
[[nodiscard]] std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>
textured_region_outline(const Eigen::MatrixXi& F, const Eigen::MatrixXd& uv, const std::vector<std::uint8_t>& textured,
                        int width, int height);

} // namespace morphotex::core
