#include "core/draw_arrays.h"
#include "core/shapes.h"

#include <gtest/gtest.h>

using namespace morphotex;

// A photo's faces for drawing with per-fragment edges: its own (1), the free
// faces that share a vertex with them (2: the photo may reach into them per
// fragment), and nothing else (0), a face of another photo included.
TEST(FragmentEdgeFlags, ThePhotosFacesAndTheFreeFacesBesideThem) {
  const core::Mesh strip = core::grid_plane(6, 1, 6.0, 1.0); // 12 faces, two per cell, cells left to right
  ASSERT_EQ(strip.F.rows(), 12);
  const auto cell = [&](Eigen::Index f) { return static_cast<int>(strip.V(strip.F(f, 0), 0) + strip.V(strip.F(f, 1), 0) + strip.V(strip.F(f, 2), 0)) / 3; };
  std::vector<std::uint8_t> wears(12, 0), free(12, 1);
  for (Eigen::Index f = 0; f < 12; ++f) {
    const int c = cell(f);
    wears[static_cast<std::size_t>(f)] = c == 0 || c == 1;
    free[static_cast<std::size_t>(f)] = c >= 2 && c != 5; // cell 5 wears another photo
  }
  const std::vector<std::uint8_t> flags = core::fragment_edge_flags(strip.F, wears, free);
  for (Eigen::Index f = 0; f < 12; ++f) {
    const int c = cell(f);
    const int expected = c <= 1 ? 1 : c == 2 ? 2 : 0; // cell 2 touches cell 1; cells 3 to 5 do not
    EXPECT_EQ(flags[static_cast<std::size_t>(f)], expected) << "face " << f << " in cell " << c;
  }
}
