#include "core/nearest_pixel.h"
#include "core/raster.h"
#include "core/quality.h"
#include "core/shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

using namespace morphotex::core;

namespace {

AffineCamera front_camera() {
  AffineCamera cam;
  cam.M << 100, 0, 0, 0, -100, 0; // x right, y up in the world, looking along -z
  cam.c = Eigen::Vector2d(200, 200);
  return cam;
}

} // namespace

TEST(Quality, FlippedTexturedFacesCountsOnlyFoldedTexturedFaces) {
  const Mesh grid = grid_plane(4, 4, 1.0, 1.0);
  const AffineCamera cam = front_camera();
  Eigen::MatrixXd uv(grid.V.rows(), 2);
  for (Eigen::Index v = 0; v < grid.V.rows(); ++v) uv.row(v) = cam.project(grid.V.row(v).transpose()).transpose();
  std::vector<std::uint8_t> textured(grid.F.rows(), 1);
  EXPECT_EQ(flipped_textured_faces(grid.V, grid.F, uv, textured, cam), 0);

  // Mirror the photo coordinates: every face folds over...
  Eigen::MatrixXd mirrored = uv;
  mirrored.col(0) = 400.0 - mirrored.col(0).array();
  EXPECT_EQ(flipped_textured_faces(grid.V, grid.F, mirrored, textured, cam), grid.F.rows());
  // ...but only textured faces count.
  std::fill(textured.begin(), textured.begin() + 10, 0);
  EXPECT_EQ(flipped_textured_faces(grid.V, grid.F, mirrored, textured, cam), grid.F.rows() - 10);
}

TEST(Quality, ReprojectionErrorsMeasureFromEachPixel) {
  const Mesh grid = grid_plane(2, 2, 1.0, 1.0);
  const AffineCamera cam = front_camera();
  std::vector<Feature> features(2);
  features[0].point = SurfacePoint::at_vertex(0);
  features[0].pixel = cam.project(grid.V.row(0).transpose()) + Eigen::Vector2d(3, 4);
  features[1].point = SurfacePoint::at_vertex(4);
  features[1].pixel = cam.project(grid.V.row(4).transpose());
  const Eigen::VectorXd e = reprojection_errors(features, grid.V, cam);
  EXPECT_NEAR(e(0), 5.0, 1e-12);
  EXPECT_NEAR(e(1), 0.0, 1e-12);
}

TEST(Quality, GrowSilhouetteReachesTheMarginExactly) {
  const int w = 41, h = 21;
  std::vector<std::uint8_t> alpha(w * h, 0);
  alpha[10 * w + 20] = 255; // one subject pixel in the middle
  const auto grown = grow_silhouette(alpha, w, h, 5.0);
  EXPECT_EQ(grown[10 * w + 25], 255);     // 5 pixels right
  EXPECT_EQ(grown[10 * w + 26], 0);       // 6 pixels right
  EXPECT_EQ(grown[(10 + 3) * w + 24], 255); // distance 5 diagonally (3, 4)
  EXPECT_EQ(grown[(10 + 4) * w + 24], 0);   // distance 5.66
  const auto none = grow_silhouette(std::vector<std::uint8_t>(w * h, 0), w, h, 5.0);
  EXPECT_EQ(std::count(none.begin(), none.end(), 255), 0);
}

TEST(Raster, TheScanVisitsExactlyThePixelsWhoseCentreIsInside) {
  // Slivers, slanted needles, triangles off the grid and over its edges,
  // both orientations: every pixel of the grid is tested as the scan's own
  // inside test does, and the scan must visit the same ones with the same
  // barycentrics (it skips parts of each row it proves outside).
  constexpr int w = 64, h = 48;
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(-20.0, 84.0), nudge(-0.6, 0.6);
  for (int trial = 0; trial < 400; ++trial) {
    Eigen::Vector2d p0(coordinate(random), coordinate(random)), p1(coordinate(random), coordinate(random)), p2;
    // A quarter are needles: the third corner next to the line of the first two.
    p2 = trial % 4 == 0 ? Eigen::Vector2d(0.5 * (p0 + p1) + Eigen::Vector2d(nudge(random), nudge(random)))
                        : Eigen::Vector2d(coordinate(random), coordinate(random));
    std::map<std::pair<int, int>, Eigen::Vector3d> visited;
    rasterize_triangle(p0, p1, p2, w, h, [&](int x, int y, const Eigen::Vector3d& b) { visited[{x, y}] = b; });
    const double area = (p1 - p0).x() * (p2 - p0).y() - (p1 - p0).y() * (p2 - p0).x();
    std::size_t inside = 0;
    for (int y = 0; y < h && std::abs(area) > 1e-12; ++y)
      for (int x = 0; x < w; ++x) {
        const double cx = x + 0.5, cy = y + 0.5;
        const double w0 = ((p2.x() - p1.x()) * (cy - p1.y()) - (p2.y() - p1.y()) * (cx - p1.x())) * (1.0 / area);
        const double w1 = ((p0.x() - p2.x()) * (cy - p2.y()) - (p0.y() - p2.y()) * (cx - p2.x())) * (1.0 / area);
        if (!(w0 >= 0 && w1 >= 0 && 1.0 - w0 - w1 >= 0)) continue;
        ++inside;
        const auto it = visited.find({x, y});
        ASSERT_NE(it, visited.end()) << "trial " << trial << ": pixel " << x << ", " << y << " missed";
        EXPECT_NEAR(it->second(0), w0, 1e-12);
      }
    EXPECT_EQ(visited.size(), inside) << "trial " << trial;
  }
}

TEST(Raster, DepthProbesHoldWhatTheFullBufferHoldsThere) {
  // Overlapping triangles of every size at random depths, some over the
  // grid's edges; the probes (repeats, corners and empty pixels among them)
  // must read the full buffer's value to the bit: few probes (sorted into
  // tiles) and many (the grid drawn whole).
  constexpr int w = 61, h = 47; // not multiples of the probes' tiles
  int empty = 0;                // probes under no triangle, over both runs
  for (const int count : {60, 600}) {
    std::mt19937 random(11);
    std::uniform_real_distribution<double> coordinate(-10.0, 70.0), depth(-5.0, 5.0), size(0.2, 30.0);
    std::uniform_int_distribution<int> pixel(0, w * h - 1);
    std::vector<int> pixels = {0, w - 1, (h - 1) * w, w * h - 1};
    for (int i = 0; i < count; ++i) pixels.push_back(pixel(random));
    pixels.push_back(pixels[10]);
    DepthBuffer full(w, h);
    DepthProbes probes(w, h, pixels);
    for (int t = 0; t < 300; ++t) {
      const Eigen::Vector2d c(coordinate(random), coordinate(random));
      const double s = size(random);
      std::uniform_real_distribution<double> unit(-1.0, 1.0);
      const auto corner = [&] { return Eigen::Vector2d(c + s * Eigen::Vector2d(unit(random), unit(random))); };
      const Eigen::Vector2d p0 = corner(), p1 = corner(), p2 = corner();
      const Eigen::Vector3d d(depth(random), depth(random), depth(random));
      full.draw(p0, p1, p2, d);
      probes.draw(p0, p1, p2, d);
    }
    int drawn = 0;
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const float expected = full.at(pixels[i] % w, pixels[i] / w);
      drawn += std::isfinite(expected);
      EXPECT_EQ(probes.at(i), expected) << count << " probes; probe " << i << " at pixel " << pixels[i] % w << ", "
                                        << pixels[i] / w;
    }
    EXPECT_GT(drawn, count / 2) << "most probes lie under some triangle";
    empty += static_cast<int>(pixels.size()) - drawn;
  }
  EXPECT_GT(empty, 0) << "and some under none";
}

TEST(Raster, CoveredPixelsAndTheirOutline) {
  // Two triangles covering the square [2, 6] x [3, 7] of a 10 x 10 grid.
  Eigen::MatrixXd P(4, 2);
  P << 2, 3, 6, 3, 6, 7, 2, 7;
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 0, 2, 3;
  const auto mask = covered_pixels(F, P, {}, 10, 10);
  EXPECT_EQ(std::count(mask.begin(), mask.end(), 1), 16); // pixel centres 2.5 .. 5.5 in x and 3.5 .. 6.5 in y
  EXPECT_EQ(mask[3 * 10 + 2], 1);
  EXPECT_EQ(mask[3 * 10 + 6], 0);
  // Skipped faces leave their half empty.
  const auto half = covered_pixels(F, P, {1, 0}, 10, 10);
  EXPECT_LT(std::count(half.begin(), half.end(), 1), 16);

  // The outline of a 4 x 4 block: a closed loop of 16 unit-length segments
  // (straight sides of 3, corners cut by half-diagonals), every end shared by two segments.
  const auto outline = mask_outline(mask, 10, 10);
  std::map<std::pair<double, double>, int> ends;
  double length = 0;
  for (const auto& [p, q] : outline) {
    ++ends[{p.x(), p.y()}];
    ++ends[{q.x(), q.y()}];
    length += (q - p).norm();
  }
  for (const auto& [point, count] : ends) EXPECT_EQ(count, 2) << point.first << ", " << point.second;
  EXPECT_NEAR(length, 4 * 3 + 4 * std::sqrt(0.5), 1e-12);
  // It runs between covered and uncovered centres: x from 2 to 6, y from 3 to 7.
  for (const auto& [p, q] : outline) {
    EXPECT_GE(std::min(p.x(), q.x()), 2.0);
    EXPECT_LE(std::max(p.x(), q.x()), 6.0);
  }
}

TEST(Raster, OutlineOfDiagonalPixelsClosesBothLoops) {
  // Pixels touching only at a corner, both ways round (the two saddle cases):
  // each stays its own closed loop.
  for (const bool main_diagonal : {true, false}) {
    std::vector<std::uint8_t> mask(4 * 4, 0);
    mask[main_diagonal ? 1 * 4 + 1 : 1 * 4 + 2] = 1;
    mask[main_diagonal ? 2 * 4 + 2 : 2 * 4 + 1] = 1;
    std::map<std::pair<double, double>, int> ends;
    const auto outline = mask_outline(mask, 4, 4);
    for (const auto& [p, q] : outline) ++ends[{p.x(), p.y()}], ++ends[{q.x(), q.y()}];
    EXPECT_EQ(outline.size(), 8u); // a diamond of four around each pixel
    for (const auto& [point, count] : ends) EXPECT_EQ(count, 2) << point.first << ", " << point.second;
  }
}
