#include "io/texture_atlas.h"

#include "core/contour.h"
#include "core/error.h"
#include "core/fill.h"

#include <stb_rect_pack.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace morphotex::io {

namespace {

/// A chart: faces of one source, and the rectangle of the source's picture
/// they cover (in its pixels, margin not included).
struct Chart {
  int source = kNoSource;
  std::vector<int> faces;
  const Image* image = nullptr;
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0; ///< whole pixels: the covered pixels' corners
  int atlas_x = 0, atlas_y = 0;          ///< where its rectangle (margin included) sits in the atlas
  int width = 0, height = 0;             ///< of that rectangle, at the atlas's scale
};

int find(std::vector<int>& parent, int f) {
  while (parent[static_cast<std::size_t>(f)] != f)
    f = parent[static_cast<std::size_t>(f)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(f)])];
  return f;
}

/// A coordinate clamped into [0, side]; one that is not a number reads the border at 0.
double clamp_to(double x, int side) { return std::isfinite(x) ? std::clamp(x, 0.0, static_cast<double>(side)) : 0.0; }

/// Packs the charts at `scale` into a picture `side` wide; its height, or -1
/// when a chart does not fit.
int pack(std::vector<Chart>& charts, double scale, int side) {
  std::vector<stbrp_rect> rects(charts.size());
  for (std::size_t c = 0; c < charts.size(); ++c) {
    Chart& chart = charts[c];
    chart.width = static_cast<int>(std::ceil((chart.x1 - chart.x0) * scale)) + 2 * kAtlasMargin;
    chart.height = static_cast<int>(std::ceil((chart.y1 - chart.y0) * scale)) + 2 * kAtlasMargin;
    rects[c] = {static_cast<int>(c), chart.width, chart.height, 0, 0, 0};
  }
  constexpr int kTall = 1 << 20;
  std::vector<stbrp_node> nodes(static_cast<std::size_t>(side));
  stbrp_context context;
  stbrp_init_target(&context, side, kTall, nodes.data(), side);
  if (!stbrp_pack_rects(&context, rects.data(), static_cast<int>(rects.size()))) return -1;
  int height = 0;
  for (const stbrp_rect& r : rects) {
    Chart& chart = charts[static_cast<std::size_t>(r.id)];
    chart.atlas_x = r.x;
    chart.atlas_y = r.y;
    height = std::max(height, r.y + r.h);
  }
  return height;
}

} // namespace

TextureAtlas bake_atlas(const Eigen::MatrixXi& F, const std::vector<std::int8_t>& face_photo,
                        const std::vector<AtlasPhoto>& photos, const FillTexture* fill, int max_side) {
  const auto faces = static_cast<std::size_t>(F.rows());
  TextureAtlas atlas;
  atlas.source.assign(faces, kNoSource);
  atlas.corner = Eigen::MatrixXi::Constant(F.rows(), 3, -1);
  for (std::size_t f = 0; f < faces; ++f) {
    const int k = f < face_photo.size() ? face_photo[f] : -1;
    if (k >= 0 && static_cast<std::size_t>(k) < photos.size()) atlas.source[f] = k;
    else if (fill && !fill->empty() && fill->slot[f] >= 0) atlas.source[f] = kFillSource;
  }

  // Charts: the faces of one photo joined across their edges.
  std::vector<int> parent(faces);
  std::iota(parent.begin(), parent.end(), 0);
  for (const Eigen::Vector4i& e : core::edge_faces(F)) {
    if (e(3) < 0) continue;
    const int s = atlas.source[static_cast<std::size_t>(e(2))];
    if (s >= 0 && s == atlas.source[static_cast<std::size_t>(e(3))])
      parent[static_cast<std::size_t>(find(parent, e(2)))] = find(parent, e(3));
  }
  std::vector<Chart> charts;
  std::vector<int> chart_of_root(faces, -1);
  for (std::size_t f = 0; f < faces; ++f) {
    const int s = atlas.source[f];
    if (s < 0) continue;
    const auto root = static_cast<std::size_t>(find(parent, static_cast<int>(f)));
    if (chart_of_root[root] < 0) {
      chart_of_root[root] = static_cast<int>(charts.size());
      Chart& chart = charts.emplace_back();
      chart.source = s;
      chart.image = photos[static_cast<std::size_t>(s)].image;
      chart.x0 = chart.y0 = std::numeric_limits<double>::infinity();
      chart.x1 = chart.y1 = -std::numeric_limits<double>::infinity();
    }
    Chart& chart = charts[static_cast<std::size_t>(chart_of_root[root])];
    chart.faces.push_back(static_cast<int>(f));
    const Image& image = *chart.image;
    const Eigen::MatrixXd& uv = *photos[static_cast<std::size_t>(s)].uv;
    for (int k = 0; k < 3; ++k) {
      // A corner beyond the photo reads its border, as the viewer's clamped sampler does.
      const double x = clamp_to(uv(F(f, k), 0), image.width), y = clamp_to(uv(F(f, k), 1), image.height);
      chart.x0 = std::min(chart.x0, x), chart.x1 = std::max(chart.x1, x);
      chart.y0 = std::min(chart.y0, y), chart.y1 = std::max(chart.y1, y);
    }
  }
  for (Chart& chart : charts) {
    chart.x0 = std::floor(chart.x0), chart.y0 = std::floor(chart.y0);
    chart.x1 = std::max(std::ceil(chart.x1), chart.x0 + 1), chart.y1 = std::max(std::ceil(chart.y1), chart.y0 + 1);
  }
  // The fill's picture, baked in cells already, is one chart.
  if (fill && !fill->empty()) {
    Chart& chart = charts.emplace_back();
    chart.source = kFillSource;
    chart.image = &fill->image;
    chart.x1 = fill->image.width, chart.y1 = fill->image.height;
    for (std::size_t f = 0; f < faces; ++f)
      if (atlas.source[f] == kFillSource) chart.faces.push_back(static_cast<int>(f));
  }
  atlas.charts = static_cast<int>(charts.size());
  if (charts.empty()) return atlas;

  // A near-square picture at full scale, or every chart shrunk alike until it fits.
  int width = 0, height = -1;
  for (double scale = 1; scale > 1.0 / 64; scale *= 0.8) {
    double area = 0, widest = 0;
    for (const Chart& c : charts) {
      const double w = std::ceil((c.x1 - c.x0) * scale) + 2 * kAtlasMargin;
      area += w * (std::ceil((c.y1 - c.y0) * scale) + 2 * kAtlasMargin);
      widest = std::max(widest, w);
    }
    width = static_cast<int>(std::max(widest, std::ceil(std::sqrt(area * 1.15))));
    width = (width + 3) / 4 * 4;
    if (width > max_side) continue;
    height = pack(charts, scale, width);
    if (height > 0 && height <= max_side) {
      atlas.scale = scale;
      break;
    }
    height = -1;
  }
  if (height < 0)
    throw EnvironmentError("texture atlas: " + std::to_string(charts.size()) + " charts do not fit " +
                           std::to_string(max_side) + " pixels a side, even at 1/64 of the photos' scale");
  height = (height + 3) / 4 * 4;
  atlas.image.width = width;
  atlas.image.height = height;
  atlas.image.rgba.assign(static_cast<std::size_t>(width) * height * 4, 255);
  for (std::size_t p = 0; p < atlas.image.rgba.size(); p += 4)
    atlas.image.rgba[p] = atlas.image.rgba[p + 1] = atlas.image.rgba[p + 2] = 128;

  // Each chart's rectangle read from its picture: at scale 1 pixel for pixel
  // (an atlas pixel's centre is a photo pixel's), shrunk with 2 x 2 samples.
  const double s = atlas.scale;
  const int taps = s < 1 ? 2 : 1;
  std::vector<int> vertex_uv(static_cast<std::size_t>(F.maxCoeff() + 1), -1);
  for (const Chart& chart : charts) {
    const Image& image = *chart.image;
    const core::PhotoPixels pixels{image.width, image.height, image.rgba.data()};
    for (int y = 0; y < chart.height; ++y)
      for (int x = 0; x < chart.width; ++x) {
        Eigen::Vector3f colour = Eigen::Vector3f::Zero();
        for (int ty = 0; ty < taps; ++ty)
          for (int tx = 0; tx < taps; ++tx)
            colour += core::sample_photo(pixels, {chart.x0 + (x + (tx + 0.5) / taps - kAtlasMargin) / s,
                                                  chart.y0 + (y + (ty + 0.5) / taps - kAtlasMargin) / s});
        colour *= 255.0f / static_cast<float>(taps * taps);
        std::uint8_t* out =
            atlas.image.rgba.data() + (static_cast<std::size_t>(chart.atlas_y + y) * width + chart.atlas_x + x) * 4;
        for (int c = 0; c < 3; ++c) out[c] = static_cast<std::uint8_t>(std::lround(std::clamp(colour(c), 0.0f, 255.0f)));
      }
    // A picture position in the chart's picture to the atlas's [0, 1].
    const auto place = [&](double px, double py) {
      return Eigen::Vector2d((chart.atlas_x + kAtlasMargin + (px - chart.x0) * s) / width,
                             (chart.atlas_y + kAtlasMargin + (py - chart.y0) * s) / height);
    };
    if (chart.source == kFillSource) {
      for (int f : chart.faces)
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector2d& t = fill->uv[static_cast<std::size_t>(fill->slot[static_cast<std::size_t>(f)]) * 3 + k];
          atlas.corner(f, k) = static_cast<int>(atlas.uv.size());
          atlas.uv.push_back(place(t.x() * image.width, t.y() * image.height));
        }
      continue;
    }
    // A chart's faces share their corners' coordinates: one entry per vertex and chart.
    const Eigen::MatrixXd& uv = *photos[static_cast<std::size_t>(chart.source)].uv;
    std::vector<int> touched;
    for (int f : chart.faces)
      for (int k = 0; k < 3; ++k) {
        const int v = F(f, k);
        int& entry = vertex_uv[static_cast<std::size_t>(v)];
        if (entry < 0) {
          entry = static_cast<int>(atlas.uv.size());
          touched.push_back(v);
          atlas.uv.push_back(place(clamp_to(uv(v, 0), image.width), clamp_to(uv(v, 1), image.height)));
        }
        atlas.corner(f, k) = entry;
      }
    for (int v : touched) vertex_uv[static_cast<std::size_t>(v)] = -1;
  }
  return atlas;
}

} // namespace morphotex::io
