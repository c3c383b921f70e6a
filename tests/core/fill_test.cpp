// The fill colours what no photo textures from what photos do, smoothly;
// what no textured face reaches stays without colour.
#include "core/fill.h"
#include "core/mesh.h"
#include "core/shapes.h"

#include <gtest/gtest.h>

using namespace morphotex::core;

namespace {

/// A picture whose left half is red and right half blue.
std::vector<std::uint8_t> halves(int w, int h) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w) * h * 4, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &rgba[(static_cast<std::size_t>(y) * w + x) * 4];
      p[0] = x < w / 2 ? 255 : 0;
      p[1] = 0;
      p[2] = x < w / 2 ? 0 : 255;
    }
  return rgba;
}

} // namespace

TEST(Fill, AStripBetweenTwoColoursIsFilledWithTheBlendBetweenThem) {
  // A long grid: its first and last columns of faces wear the photo (red at
  // the left end, blue at the right); everything between is filled.
  const Mesh grid = grid_plane(40, 4, 40, 4);
  const int w = 64, h = 8;
  const std::vector<std::uint8_t> rgba = halves(w, h);
  Eigen::MatrixXd uv(grid.V.rows(), 2);
  for (Eigen::Index v = 0; v < grid.V.rows(); ++v) uv.row(v) << (grid.V(v, 0) < 20 ? 4.0 : 60.0), 4.0;
  std::vector<std::int8_t> face_photo(static_cast<std::size_t>(grid.F.rows()), -1);
  for (Eigen::Index f = 0; f < grid.F.rows(); ++f) {
    const double x = (grid.V(grid.F(f, 0), 0) + grid.V(grid.F(f, 1), 0) + grid.V(grid.F(f, 2), 0)) / 3;
    if (x < 1 || x > 39) face_photo[static_cast<std::size_t>(f)] = 0;
  }
  const SurfaceFill fill = fill_surface(grid.F, grid.V.rows(), face_photo, {&uv}, {{w, h, rgba.data()}});
  int filled = 0;
  for (Eigen::Index f = 0; f < grid.F.rows(); ++f) {
    EXPECT_EQ(fill.filled[static_cast<std::size_t>(f)], face_photo[static_cast<std::size_t>(f)] < 0 ? 1 : 0);
    filled += fill.filled[static_cast<std::size_t>(f)];
  }
  EXPECT_GT(filled, 0);
  for (Eigen::Index v = 0; v < grid.V.rows(); ++v) {
    ASSERT_TRUE(fill.coloured[static_cast<std::size_t>(v)]);
    const double x = grid.V(v, 0);
    // Harmonic along the strip: red fades into blue nearly linearly (the
    // graph Laplacian of a triangulated grid is not quite the continuous one), green stays 0.
    if (x > 1 && x < 39) {
      const double t = (x - 1) / 38;
      EXPECT_NEAR(fill.colour(v, 0), 1 - t, 0.05) << "x = " << x;
      EXPECT_NEAR(fill.colour(v, 2), t, 0.05) << "x = " << x;
    }
    EXPECT_NEAR(fill.colour(v, 1), 0, 1e-6);
  }
}

TEST(Fill, APartNoTexturedFaceReachesStaysWithoutColour) {
  // Two spheres: one wears a grey photo, the other nothing at all.
  Mesh a = icosphere(2), b = icosphere(2);
  Mesh both;
  both.V.resize(a.V.rows() * 2, 3);
  both.V << a.V, (b.V.rowwise() + Eigen::RowVector3d(3, 0, 0));
  both.F.resize(a.F.rows() * 2, 3);
  both.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  std::vector<std::uint8_t> rgba(4 * 4 * 4, 128);
  Eigen::MatrixXd uv = Eigen::MatrixXd::Constant(both.V.rows(), 2, 2.0);
  std::vector<std::int8_t> face_photo(static_cast<std::size_t>(both.F.rows()), -1);
  for (Eigen::Index f = 0; f < a.F.rows() / 2; ++f) face_photo[static_cast<std::size_t>(f)] = 0;
  const SurfaceFill fill = fill_surface(both.F, both.V.rows(), face_photo, {&uv}, {{4, 4, rgba.data()}});
  for (Eigen::Index f = a.F.rows() / 2; f < a.F.rows(); ++f) EXPECT_TRUE(fill.filled[static_cast<std::size_t>(f)]);
  for (Eigen::Index f = a.F.rows(); f < both.F.rows(); ++f) EXPECT_FALSE(fill.filled[static_cast<std::size_t>(f)]);
  for (Eigen::Index v = 0; v < a.V.rows(); ++v) EXPECT_NEAR(fill.colour(v, 0), 128 / 255.0, 1e-4);
}
