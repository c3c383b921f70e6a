#include "io/texture_atlas.h"

#include "core/contour.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

using namespace morphotex;

namespace {

/// A grid of (nx + 1) x (ny + 1) vertices, two faces per cell, on [0, 1]^2.
struct Grid {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
};

Grid grid(int nx, int ny) {
  Grid g;
  g.V.resize((nx + 1) * (ny + 1), 3);
  for (int y = 0; y <= ny; ++y)
    for (int x = 0; x <= nx; ++x) g.V.row(y * (nx + 1) + x) << static_cast<double>(x) / nx, static_cast<double>(y) / ny, 0;
  g.F.resize(2 * nx * ny, 3);
  int f = 0;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const int a = y * (nx + 1) + x, b = a + 1, c = a + nx + 1, d = c + 1;
      g.F.row(f++) << a, b, d;
      g.F.row(f++) << a, d, c;
    }
  return g;
}

/// A picture whose every pixel differs from its neighbours (a copy off by one pixel shows).
io::Image pattern(int width, int height, int seed) {
  io::Image image;
  image.width = width, image.height = height;
  image.rgba.resize(static_cast<std::size_t>(width) * height * 4);
  std::mt19937 random(static_cast<unsigned>(seed));
  for (std::size_t p = 0; p < image.rgba.size(); p += 4) {
    for (int c = 0; c < 3; ++c) image.rgba[p + c] = static_cast<std::uint8_t>(random() % 256);
    image.rgba[p + 3] = 255;
  }
  return image;
}

io::Image smooth(int width, int height) {
  io::Image image;
  image.width = width, image.height = height;
  image.rgba.resize(static_cast<std::size_t>(width) * height * 4, 255);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      std::uint8_t* p = image.rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4;
      p[0] = static_cast<std::uint8_t>(255.0 * x / (width - 1));
      p[1] = static_cast<std::uint8_t>(255.0 * y / (height - 1));
      p[2] = static_cast<std::uint8_t>(127.5 + 127.5 * std::sin(0.05 * (x + y)));
    }
  return image;
}

/// RGB at a position in pixels (the top-left pixel's centre at 0.5, 0.5), bilinear, clamped.
Eigen::Vector3d at(const io::Image& image, Eigen::Vector2d q) {
  const double x = std::clamp(q.x() - 0.5, 0.0, image.width - 1.0), y = std::clamp(q.y() - 0.5, 0.0, image.height - 1.0);
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const int jx = std::min(ix + 1, image.width - 1), jy = std::min(iy + 1, image.height - 1);
  const double fx = x - ix, fy = y - iy;
  const auto px = [&](int cx, int cy) {
    const std::uint8_t* p = image.rgba.data() + (static_cast<std::size_t>(cy) * image.width + cx) * 4;
    return Eigen::Vector3d(p[0], p[1], p[2]);
  };
  return (1 - fy) * ((1 - fx) * px(ix, iy) + fx * px(jx, iy)) + fy * ((1 - fx) * px(ix, jy) + fx * px(jx, jy));
}

/// The largest colour difference between what a face shows through the atlas
/// and through its photo, over points spread inside every face of `source`.
double largest_difference(const Grid& g, const io::TextureAtlas& atlas, int source, const io::Image& photo,
                          const Eigen::MatrixXd& uv) {
  double worst = 0;
  const Eigen::Vector2d size(atlas.image.width, atlas.image.height);
  for (Eigen::Index f = 0; f < g.F.rows(); ++f) {
    if (atlas.source[static_cast<std::size_t>(f)] != source) continue;
    for (const Eigen::Vector3d w : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.2, 0.3, 0.5),
                                    Eigen::Vector3d(0.5, 0.5, 0), Eigen::Vector3d(0.1, 0.1, 0.8)}) {
      Eigen::Vector2d in_photo = Eigen::Vector2d::Zero(), in_atlas = Eigen::Vector2d::Zero();
      for (int k = 0; k < 3; ++k) {
        in_photo += w(k) * uv.row(g.F(f, k)).transpose();
        in_atlas += w(k) * atlas.uv[static_cast<std::size_t>(atlas.corner(f, k))].cwiseProduct(size);
      }
      worst = std::max(worst, (at(atlas.image, in_atlas) - at(photo, in_photo)).cwiseAbs().maxCoeff());
    }
  }
  return worst;
}

} // namespace

// Two photos, each textures one half of a grid: every face shows through the
// atlas exactly the pixels it showed through its photo, copied pixel for pixel.
TEST(TextureAtlas, EveryFaceShowsThroughTheAtlasWhatItShowedThroughItsPhoto) {
  const Grid g = grid(12, 8);
  const io::Image left = pattern(120, 90, 1), right = pattern(80, 100, 2);
  // Each photo sees the grid at its own scale and shift, away from whole pixels.
  Eigen::MatrixXd uv_left(g.V.rows(), 2), uv_right(g.V.rows(), 2);
  for (Eigen::Index v = 0; v < g.V.rows(); ++v) {
    uv_left.row(v) << 7.3 + 100.1 * g.V(v, 0), 5.6 + 70.7 * g.V(v, 1);
    uv_right.row(v) << 3.1 + 60.2 * g.V(v, 1), 9.9 + 80.4 * g.V(v, 0);
  }
  std::vector<std::int8_t> face_photo(static_cast<std::size_t>(g.F.rows()));
  for (Eigen::Index f = 0; f < g.F.rows(); ++f) {
    const double x = (g.V(g.F(f, 0), 0) + g.V(g.F(f, 1), 0) + g.V(g.F(f, 2), 0)) / 3;
    face_photo[static_cast<std::size_t>(f)] = x < 0.5 ? 0 : 1;
  }
  face_photo[5] = -1; // a face neither colours
  const io::TextureAtlas atlas = io::bake_atlas(g.F, face_photo, {{&left, &uv_left}, {&right, &uv_right}}, nullptr);
  EXPECT_EQ(atlas.scale, 1.0);
  EXPECT_EQ(atlas.charts, 2);
  EXPECT_EQ(atlas.source[5], io::kNoSource);
  EXPECT_EQ(atlas.corner.row(5).maxCoeff(), -1);
  // No more pixels than the two charts and their margins need, and not much larger than them packed.
  EXPECT_LT(atlas.image.width * atlas.image.height, 1.6 * ((52 + 8) * (73 + 8) + (62 + 8) * (42 + 8)));
  // Bilinear through a picture copied whole pixels off: rounding alone (0.5 per level).
  EXPECT_LE(largest_difference(g, atlas, 0, left, uv_left), 1.0);
  EXPECT_LE(largest_difference(g, atlas, 1, right, uv_right), 1.0);
  // Every coordinate inside the picture, each used by one chart only (a vertex on the seam has two).
  std::set<int> used[2];
  for (Eigen::Index f = 0; f < g.F.rows(); ++f)
    for (int k = 0; k < 3 && atlas.source[static_cast<std::size_t>(f)] >= 0; ++k)
      used[atlas.source[static_cast<std::size_t>(f)]].insert(atlas.corner(f, k));
  for (int t : used[0]) EXPECT_EQ(used[1].count(t), 0u);
  for (const Eigen::Vector2d& t : atlas.uv) EXPECT_TRUE(t.minCoeff() > 0 && t.maxCoeff() < 1) << t.transpose();
}

// Faces of one photo that do not touch are charts of their own; a chart's
// margin is its own photo, so that a neighbour never bleeds into it.
TEST(TextureAtlas, PartsThatDoNotTouchAreChartsWithAMarginOfTheirOwnPhoto) {
  const Grid g = grid(10, 1);
  const io::Image photo = pattern(200, 40, 3), other = pattern(200, 40, 4);
  Eigen::MatrixXd uv(g.V.rows(), 2);
  for (Eigen::Index v = 0; v < g.V.rows(); ++v) uv.row(v) << 10 + 180 * g.V(v, 0), 10 + 20 * g.V(v, 1);
  std::vector<std::int8_t> face_photo(static_cast<std::size_t>(g.F.rows()), -1);
  for (int f : {0, 1, 8, 9, 18, 19}) face_photo[static_cast<std::size_t>(f)] = 0;
  for (int f : {4, 5}) face_photo[static_cast<std::size_t>(f)] = 1;
  const io::TextureAtlas atlas = io::bake_atlas(g.F, face_photo, {{&photo, &uv}, {&other, &uv}}, nullptr);
  EXPECT_EQ(atlas.charts, 4);
  // Sampled just outside each face's corners, by up to the margin, the atlas still reads the face's own photo.
  const Eigen::Vector2d size(atlas.image.width, atlas.image.height);
  for (Eigen::Index f = 0; f < g.F.rows(); ++f) {
    const int s = atlas.source[static_cast<std::size_t>(f)];
    if (s < 0) continue;
    const io::Image& source = s == 0 ? photo : other;
    Eigen::Vector2d centre_photo = Eigen::Vector2d::Zero(), centre_atlas = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) {
      centre_photo += uv.row(g.F(f, k)).transpose() / 3;
      centre_atlas += atlas.uv[static_cast<std::size_t>(atlas.corner(f, k))].cwiseProduct(size) / 3;
    }
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d corner_photo = uv.row(g.F(f, k)).transpose();
      const Eigen::Vector2d out = (corner_photo - centre_photo).normalized() * (io::kAtlasMargin - 1.5);
      const Eigen::Vector2d corner_atlas = atlas.uv[static_cast<std::size_t>(atlas.corner(f, k))].cwiseProduct(size);
      EXPECT_LE((at(atlas.image, corner_atlas + out) - at(source, corner_photo + out)).cwiseAbs().maxCoeff(), 1.0)
          << "face " << f << " corner " << k;
    }
  }
}

// The fill's picture is a chart too: a filled face shows its cell's colours.
TEST(TextureAtlas, TheFillIsOneMoreChart) {
  const Grid g = grid(6, 4);
  const io::Image photo = pattern(64, 64, 5);
  Eigen::MatrixXd uv(g.V.rows(), 2);
  for (Eigen::Index v = 0; v < g.V.rows(); ++v) uv.row(v) << 2 + 60 * g.V(v, 0), 2 + 60 * g.V(v, 1);
  std::vector<std::int8_t> face_photo(static_cast<std::size_t>(g.F.rows()), 0);
  core::SurfaceFill surface;
  surface.filled.assign(static_cast<std::size_t>(g.F.rows()), 0);
  surface.colour = Eigen::MatrixXf::Zero(g.V.rows(), 3);
  surface.coloured.assign(static_cast<std::size_t>(g.V.rows()), 1);
  for (Eigen::Index v = 0; v < g.V.rows(); ++v)
    surface.colour.row(v) << static_cast<float>(g.V(v, 0)), static_cast<float>(g.V(v, 1)), 0.5f;
  for (Eigen::Index f = 0; f < g.F.rows(); f += 3) {
    face_photo[static_cast<std::size_t>(f)] = -1;
    surface.filled[static_cast<std::size_t>(f)] = 1;
  }
  const io::FillTexture fill = io::bake_fill_texture(g.F, surface);
  const io::TextureAtlas atlas = io::bake_atlas(g.F, face_photo, {{&photo, &uv}}, &fill);
  const Eigen::Vector2d size(atlas.image.width, atlas.image.height), fill_size(fill.image.width, fill.image.height);
  int filled = 0;
  for (Eigen::Index f = 0; f < g.F.rows(); ++f) {
    if (atlas.source[static_cast<std::size_t>(f)] != io::kFillSource) continue;
    ++filled;
    Eigen::Vector2d in_atlas = Eigen::Vector2d::Zero(), in_fill = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) {
      in_atlas += atlas.uv[static_cast<std::size_t>(atlas.corner(f, k))].cwiseProduct(size) / 3;
      in_fill += fill.uv[static_cast<std::size_t>(fill.slot[static_cast<std::size_t>(f)]) * 3 + k].cwiseProduct(fill_size) / 3;
    }
    EXPECT_LE((at(atlas.image, in_atlas) - at(fill.image, in_fill)).cwiseAbs().maxCoeff(), 1.0) << "face " << f;
  }
  EXPECT_EQ(filled, static_cast<int>(g.F.rows() + 2) / 3);
  EXPECT_LE(largest_difference(g, atlas, 0, photo, uv), 1.0);
}

// Charts that would not fit the largest side are shrunk alike, the picture
// within the side, each face still showing its photo (blurred by the shrink).
TEST(TextureAtlas, ChartsThatDoNotFitAreShrunkAlike) {
  const Grid g = grid(8, 8);
  const io::Image photo = smooth(300, 300);
  Eigen::MatrixXd uv(g.V.rows(), 2);
  for (Eigen::Index v = 0; v < g.V.rows(); ++v) uv.row(v) << 1 + 298 * g.V(v, 0), 1 + 298 * g.V(v, 1);
  const std::vector<std::int8_t> face_photo(static_cast<std::size_t>(g.F.rows()), 0);
  const io::TextureAtlas atlas = io::bake_atlas(g.F, face_photo, {{&photo, &uv}}, nullptr, 128);
  EXPECT_LT(atlas.scale, 0.5);
  EXPECT_LE(atlas.image.width, 128);
  EXPECT_LE(atlas.image.height, 128);
  EXPECT_LE(largest_difference(g, atlas, 0, photo, uv), 12.0);
}
