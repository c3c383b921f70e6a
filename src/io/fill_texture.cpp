#include "io/fill_texture.h"

#include <algorithm>
#include <cmath>

namespace morphotex::io {

FillTexture bake_fill_texture(const Eigen::MatrixXi& F, const core::SurfaceFill& fill) {
  FillTexture out;
  out.slot.assign(static_cast<std::size_t>(F.rows()), -1);
  int slots = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    if (fill.filled[static_cast<std::size_t>(f)]) out.slot[static_cast<std::size_t>(f)] = slots++;
  if (slots == 0) return out;
  const int cells = (slots + 1) / 2;
  const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(cells))));
  const int rows = (cells + columns - 1) / columns;
  int cell = kFillCell;
  while (cell > kMinFillCell && static_cast<long long>(columns) * cell > kMaxFillSide) cell /= 2;
  out.image.width = columns * cell;
  out.image.height = rows * cell;
  out.image.rgba.assign(static_cast<std::size_t>(out.image.width) * out.image.height * 4, 255);
  out.uv.resize(static_cast<std::size_t>(slots) * 3);

  // A cell's two triangles share its diagonal, each corner a pixel in from
  // the cell's edge (in a cell of 2 pixels, at the pixel centres).
  const double lo = cell > 2 ? 1.0 : 0.5, hi = cell - lo;
  const Eigen::Vector2d corners[2][3] = {{{lo, lo}, {hi, lo}, {lo, hi}}, {{hi, hi}, {lo, hi}, {hi, lo}}};

  const double W = out.image.width, H = out.image.height;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int s = out.slot[static_cast<std::size_t>(f)];
    if (s < 0) continue;
    const int pair = s / 2, half = s % 2;
    const Eigen::Vector2d origin((pair % columns) * cell, (pair / columns) * cell);
    Eigen::Vector2d p[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = origin + corners[half][k];
      out.uv[static_cast<std::size_t>(s) * 3 + k] = Eigen::Vector2d(p[k].x() / W, p[k].y() / H);
    }
    // The half of the cell on this triangle's side of the diagonal: each pixel
    // centre's barycentric weights, clamped onto the triangle.
    const Eigen::Vector2d e1 = p[1] - p[0], e2 = p[2] - p[0];
    const double det = e1.x() * e2.y() - e1.y() * e2.x();
    for (int y = 0; y < cell; ++y)
      for (int x = 0; x < cell; ++x) {
        const bool first = x + y < cell; // the upper-left half (the diagonal pixels too)
        if (first != (half == 0)) continue;
        const Eigen::Vector2d q = origin + Eigen::Vector2d(x + 0.5, y + 0.5) - p[0];
        Eigen::Vector3d w;
        w(1) = (q.x() * e2.y() - q.y() * e2.x()) / det;
        w(2) = (e1.x() * q.y() - e1.y() * q.x()) / det;
        w(0) = 1 - w(1) - w(2);
        w = w.cwiseMax(0.0);
        w /= w.sum();
        Eigen::Vector3f colour = Eigen::Vector3f::Zero();
        for (int k = 0; k < 3; ++k) colour += static_cast<float>(w(k)) * fill.colour.row(F(f, k)).transpose();
        const std::size_t at = ((static_cast<std::size_t>(origin.y()) + y) * out.image.width +
                                static_cast<std::size_t>(origin.x()) + x) * 4;
        for (int c = 0; c < 3; ++c)
          out.image.rgba[at + c] = static_cast<std::uint8_t>(std::lround(std::clamp(colour(c), 0.0f, 1.0f) * 255));
      }
  }
  return out;
}

} // namespace morphotex::io
