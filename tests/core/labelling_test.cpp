// The faces' choice of photo: each face from a photo that may texture it,
// the better one where both may, in regions whose seams are short.
#include "core/labelling.h"
#include "core/shapes.h"

#include <gtest/gtest.h>

#include <map>
#include <random>

using namespace morphotex::core;

namespace {

struct TwoViews {
  Mesh grid = grid_plane(40, 10, 40, 10);
  std::vector<std::uint8_t> seen[2];
  std::vector<float> stretch[2];
  std::vector<double> x; ///< each face's centre
};

/// Photo 0 sees x < 24, photo 1 x > 16; where both see, each is better on its
/// own side, by a margin smaller than the noise of its per-face quality.
TwoViews two_views(unsigned seed) {
  TwoViews t;
  std::mt19937 random(seed);
  std::normal_distribution<float> noise(0.0f, 0.4f);
  const auto faces = static_cast<std::size_t>(t.grid.F.rows());
  for (int k = 0; k < 2; ++k) t.seen[k].assign(faces, 0), t.stretch[k].assign(faces, 0);
  for (std::size_t f = 0; f < faces; ++f) {
    const auto& F = t.grid.F;
    const double x = (t.grid.V(F(f, 0), 0) + t.grid.V(F(f, 1), 0) + t.grid.V(F(f, 2), 0)) / 3;
    t.x.push_back(x);
    t.seen[0][f] = x < 24;
    t.seen[1][f] = x > 16;
    t.stretch[0][f] = static_cast<float>(-0.02 * (x - 20)) + noise(random);
    t.stretch[1][f] = static_cast<float>(0.02 * (x - 20)) + noise(random);
  }
  return t;
}

int seam_edges(const Eigen::MatrixXi& F, const std::vector<std::int8_t>& label) {
  std::map<std::pair<int, int>, int> first;
  int seams = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const auto key = std::minmax(F(f, c), F(f, (c + 1) % 3));
      const auto [it, fresh] = first.emplace(std::pair<int, int>(key.first, key.second), static_cast<int>(f));
      if (!fresh) seams += label[static_cast<std::size_t>(it->second)] != label[static_cast<std::size_t>(f)];
    }
  return seams;
}

} // namespace

TEST(Labelling, EachHalfFromThePhotoThatSeesItWithOneShortSeamBetween) {
  const TwoViews t = two_views(7);
  const std::vector<LabelPhoto> photos{{&t.seen[0], &t.stretch[0], 1.0, 0.0}, {&t.seen[1], &t.stretch[1], 1.0, 0.0}};
  const auto labels = label_faces(t.grid.V, t.grid.F, photos);
  const auto best = best_photo_per_face(t.grid.F.rows(), photos);
  for (std::size_t f = 0; f < labels.size(); ++f) {
    ASSERT_GE(labels[f], 0) << "every face is seen";
    EXPECT_TRUE(t.seen[static_cast<std::size_t>(labels[f])][f]) << "face " << f << " from a photo that does not see it";
    if (t.x[f] < 16) EXPECT_EQ(labels[f], 0);
    if (t.x[f] > 24) EXPECT_EQ(labels[f], 1);
  }
  // The per-face best is speckled where both see; the labelling leaves one
  // seam across the strip: about its height in edges (10 rows, a diagonal each).
  const int seams = seam_edges(t.grid.F, labels), speckled = seam_edges(t.grid.F, best);
  EXPECT_GT(speckled, 60);
  EXPECT_LE(seams, 30) << "against " << speckled << " for each face's best";
}

TEST(Labelling, AFaceNoPhotoSeesStaysUntexturedAndAMirrorGivesWay) {
  TwoViews t = two_views(3);
  t.seen[0][5] = t.seen[1][5] = 0;
  // Photo 1 as a mirror: where both see equally, the real photo wins.
  std::vector<float> even(t.stretch[0].size(), 0.0f);
  std::vector<std::uint8_t> all(even.size(), 1);
  all[5] = 0;
  const std::vector<LabelPhoto> photos{{&all, &even, 1.0, 0.0}, {&all, &even, 1.0, kMirrorPenalty}};
  const auto labels = label_faces(t.grid.V, t.grid.F, photos);
  EXPECT_EQ(labels[5], -1);
  for (std::size_t f = 0; f < labels.size(); ++f)
    if (f != 5) EXPECT_EQ(labels[f], 0) << "face " << f;
}
