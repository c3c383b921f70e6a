// Two photos of different exposure meet without a step once levelled.
#include "core/levelling.h"
#include "core/shapes.h"

#include <gtest/gtest.h>

using namespace morphotex::core;

namespace {

/// A picture with a smooth gradient, `exposure` times as bright.
std::vector<std::uint8_t> gradient(int w, int h, double exposure) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w) * h * 4, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &rgba[(static_cast<std::size_t>(y) * w + x) * 4];
      p[0] = static_cast<std::uint8_t>(exposure * (120 + x));
      p[1] = static_cast<std::uint8_t>(exposure * (80 + 2 * y));
      p[2] = static_cast<std::uint8_t>(exposure * 100);
    }
  return rgba;
}

} // namespace

TEST(Levelling, TwoExposuresMeetWithAThirdOfTheirStepOrLess) {
  // A strip seen by two photos of one scene, the second darker; the left
  // half wears the first, the right half the second.
  const Mesh grid = grid_plane(40, 10, 40, 10);
  const int w = 64, h = 32;
  const std::vector<std::uint8_t> bright = gradient(w, h, 1.0), dark = gradient(w, h, 0.6);
  Eigen::MatrixXd uv(grid.V.rows(), 2);
  for (Eigen::Index v = 0; v < grid.V.rows(); ++v) uv.row(v) << 10 + grid.V(v, 0), 5 + 2 * grid.V(v, 1);
  std::vector<std::int8_t> face_photo(static_cast<std::size_t>(grid.F.rows()));
  for (Eigen::Index f = 0; f < grid.F.rows(); ++f) {
    const double x = (grid.V(grid.F(f, 0), 0) + grid.V(grid.F(f, 1), 0) + grid.V(grid.F(f, 2), 0)) / 3;
    face_photo[static_cast<std::size_t>(f)] = x < 20 ? 0 : 1;
  }
  const auto seams = seam_samples(grid.F, face_photo, {&uv, &uv}, {{w, h, bright.data()}, {w, h, dark.data()}});
  ASSERT_GT(seams.size(), 10u);
  const double before = seam_difference(seams, {});
  const std::vector<ColourLevels> levels = level_photos(seams, 2);
  const double after = seam_difference(seams, levels);
  EXPECT_GT(before, 0.1);
  EXPECT_LE(after, before / 3) << "before " << before << ", after " << after;
  // Photo 0 is the reference; the darker one is brought up to it.
  EXPECT_TRUE(levels[0].identity());
  for (const SeamSample& sample : seams) {
    const Eigen::Vector3f dark_one = sample.photo_a == 1 ? sample.a : sample.b;
    EXPECT_GT(levels[1].apply(dark_one).mean(), dark_one.mean() + 0.05f) << "brought up towards photo 0";
  }
  // A photo of the same exposure (a mirror) is not levelled against it.
  EXPECT_TRUE(level_photos(seams, 2, {0, 0})[1].identity());
}

TEST(Levelling, OnePhotoOrNoSeamChangesNothing) {
  EXPECT_TRUE(level_photos({}, 2)[0].identity());
  EXPECT_TRUE(level_photos({}, 2)[1].identity());
  EXPECT_TRUE(level_photos({SeamSample{}}, 1)[0].identity());
}
