#pragma once

#include "core/fill.h"
#include "io/image.h"

#include <Eigen/Core>

#include <vector>

namespace morphotex::io {

/// The fill (core::fill_surface) baked for files that carry colour in a
/// texture: every filled face gets a triangle of its own in a picture, in
/// cells of two faces, its colours interpolated from its corners; a cell's
/// pixels beyond its triangles take their nearest point's colour, so that
/// filtering never bleeds one face into another.
struct FillTexture {
  Image image;                       ///< RGBA, opaque
  std::vector<int> slot;             ///< #F: the face's triangle in the picture, -1 for a face not filled
  std::vector<Eigen::Vector2d> uv;   ///< 3 per slot: the corners' texture coordinates (u right, v down, in [0, 1])

  [[nodiscard]] bool empty() const { return uv.empty(); }
};

/// Pixels per cell side, and the fewest: a picture wider than kMaxFillSide
/// takes smaller cells (what glTF viewers and GPUs load is bounded).
inline constexpr int kFillCell = 8;
inline constexpr int kMinFillCell = 2;
inline constexpr int kMaxFillSide = 8192;

[[nodiscard]] FillTexture bake_fill_texture(const Eigen::MatrixXi& F, const core::SurfaceFill& fill);

} // namespace morphotex::io
