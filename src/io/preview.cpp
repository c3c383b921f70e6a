#include "io/preview.h"

#include "core/operators.h"
#include "core/raster.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace morphotex::io {

namespace {

Eigen::Vector4d sample_bilinear(const Image& photo, double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) return Eigen::Vector4d::Zero();
  x = std::clamp(x - 0.5, 0.0, photo.width - 1.0);
  y = std::clamp(y - 0.5, 0.0, photo.height - 1.0);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, photo.width - 1), y1 = std::min(y0 + 1, photo.height - 1);
  const double fx = x - x0, fy = y - y0;
  auto px = [&](int u, int v) -> Eigen::Vector4d {
    const std::uint8_t* p = &photo.rgba[4 * (static_cast<std::size_t>(v) * photo.width + u)];
    return Eigen::Vector4d(p[0], p[1], p[2], p[3]) / 255.0;
  };
  return (1 - fy) * ((1 - fx) * px(x0, y0) + fx * px(x1, y0)) + fy * ((1 - fx) * px(x0, y1) + fx * px(x1, y1));
}

Image blank(int width, int height) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgba.resize(static_cast<std::size_t>(width) * height * 4);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      // A faint checkerboard shows where nothing is.
      const std::uint8_t g = ((x / 16 + y / 16) % 2) ? 46 : 38;
      std::uint8_t* p = &image.rgba[4 * (static_cast<std::size_t>(y) * width + x)];
      p[0] = p[1] = p[2] = g;
      p[3] = 255;
    }
  return image;
}

void paste(Image& canvas, const Image& tile, int ox, int oy) {
  for (int y = 0; y < tile.height && oy + y < canvas.height; ++y)
    for (int x = 0; x < tile.width && ox + x < canvas.width; ++x)
      for (int c = 0; c < 4; ++c)
        canvas.rgba[4 * (static_cast<std::size_t>(oy + y) * canvas.width + ox + x) + c] =
            tile.rgba[4 * (static_cast<std::size_t>(y) * tile.width + x) + c];
}

void dot(Image& image, double cx, double cy, int radius, const Eigen::Vector3i& colour) {
  if (!(cx > -radius && cy > -radius && cx < image.width + radius && cy < image.height + radius)) return;
  for (int y = static_cast<int>(cy) - radius; y <= static_cast<int>(cy) + radius; ++y)
    for (int x = static_cast<int>(cx) - radius; x <= static_cast<int>(cx) + radius; ++x) {
      if (x < 0 || y < 0 || x >= image.width || y >= image.height) continue;
      if ((x + 0.5 - cx) * (x + 0.5 - cx) + (y + 0.5 - cy) * (y + 0.5 - cy) > radius * radius) continue;
      std::uint8_t* p = &image.rgba[4 * (static_cast<std::size_t>(y) * image.width + x)];
      for (int c = 0; c < 3; ++c) p[c] = static_cast<std::uint8_t>(colour(c));
    }
}

} // namespace

Image render_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& uv,
                  const std::vector<std::uint8_t>& textured, const Image& photo, const core::AffineCamera& camera,
                  int width, int height) {
  Image image = blank(width, height);
  const Eigen::Vector3d view = camera.view_direction();
  const Eigen::MatrixXd N = core::face_normals(V, F);
  std::vector<float> depth(static_cast<std::size_t>(width) * height, std::numeric_limits<float>::infinity());
  Eigen::MatrixXd projected(V.rows(), 2);
  for (Eigen::Index v = 0; v < V.rows(); ++v) projected.row(v) = camera.project(V.row(v).transpose()).transpose();
  const Eigen::VectorXd z = V * view;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    const double facing = -N.row(f).dot(view);
    const double shade = 0.25 + 0.75 * std::abs(facing);
    const bool front = facing > 0;
    core::rasterize_triangle(projected.row(a), projected.row(b), projected.row(c), width, height,
                             [&](int x, int y, const Eigen::Vector3d& w) {
                               const std::size_t k = static_cast<std::size_t>(y) * width + x;
                               const float d = static_cast<float>(w(0) * z(a) + w(1) * z(b) + w(2) * z(c));
                               if (d >= depth[k]) return;
                               depth[k] = d;
                               Eigen::Vector3d colour(0.55, 0.55, 0.58);
                               if (textured.size() == static_cast<std::size_t>(F.rows()) && textured[f] && front) {
                                 const Eigen::Vector2d q = w(0) * uv.row(a) + w(1) * uv.row(b) + w(2) * uv.row(c);
                                 colour = sample_bilinear(photo, q.x(), q.y()).head<3>();
                               } else if (!front) {
                                 colour = Eigen::Vector3d(0.35, 0.30, 0.40); // inside of the surface
                               }
                               colour *= shade;
                               for (int ch = 0; ch < 3; ++ch)
                                 image.rgba[4 * k + ch] =
                                     static_cast<std::uint8_t>(std::clamp(colour(ch), 0.0, 1.0) * 255.0);
                             });
  }
  return image;
}

core::AffineCamera framing_camera(const Eigen::MatrixXd& V, const Eigen::Vector3d& view, const Eigen::Vector3d& up,
                                  int width, int height) {
  const Eigen::Vector3d right = view.cross(up).normalized();
  const Eigen::Vector3d down = view.cross(right).normalized();
  Eigen::Matrix<double, 2, 3> R;
  R.row(0) = right.transpose();
  R.row(1) = down.transpose();
  const Eigen::MatrixXd P = V * R.transpose();
  const Eigen::RowVector2d lo = P.colwise().minCoeff(), hi = P.colwise().maxCoeff();
  const Eigen::RowVector2d extent = (hi - lo).cwiseMax(1e-12);
  const double s = 0.9 * std::min(width / extent(0), height / extent(1));
  core::AffineCamera cam;
  cam.M = s * R;
  cam.c = Eigen::Vector2d(width / 2.0, height / 2.0) - s * (0.5 * (lo + hi)).transpose();
  return cam;
}

Image render_preview(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& result, const Eigen::MatrixXi& F,
                     const Eigen::MatrixXd& uv, const std::vector<std::uint8_t>& textured, const Image& photo,
                     const core::AffineCamera& global_camera, const Eigen::MatrixXd& feature_pixels, int width,
                     int height) {
  // Panels at the photo's aspect, 400 pixels high (a small photo enlarged,
  // a large one reduced; four side by side at most about 4,000 wide), or as
  // large as the asked size allows.
  const bool sized = width > 0 && height > 0;
  const double zoom = sized ? std::max(1e-3, std::min((width - 30.0) / (4.0 * photo.width), (height - 20.0) / photo.height))
                            : std::min(400.0 / photo.height, 1000.0 / photo.width);
  const int w = std::max(1, static_cast<int>(photo.width * zoom)), h = std::max(1, static_cast<int>(photo.height * zoom));
  core::AffineCamera as_photo = global_camera;
  as_photo.M *= zoom;
  as_photo.c *= zoom;

  Image photo_panel = blank(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector4d p = sample_bilinear(photo, (x + 0.5) / zoom, (y + 0.5) / zoom);
      std::uint8_t* q = &photo_panel.rgba[4 * (static_cast<std::size_t>(y) * w + x)];
      for (int c = 0; c < 3; ++c) q[c] = static_cast<std::uint8_t>(p(3) * p(c) * 255 + (1 - p(3)) * q[c]);
    }
  for (Eigen::Index j = 0; j < feature_pixels.rows(); ++j)
    dot(photo_panel, feature_pixels(j, 0) * zoom, feature_pixels(j, 1) * zoom, 3, Eigen::Vector3i(40, 220, 255));

  const Image input_panel = render_mesh(rest, F, uv, {}, photo, as_photo, w, h);
  const Image result_panel = render_mesh(result, F, uv, textured, photo, as_photo, w, h);
  // From the side: turn the view 90 degrees about the photo's vertical axis.
  const Eigen::Vector3d view = global_camera.view_direction();
  const Eigen::Vector3d down = Eigen::Vector3d(global_camera.M.row(1)).normalized();
  const Eigen::Vector3d side = view.cross(down).normalized();
  const Image side_panel =
      render_mesh(result, F, uv, textured, photo, framing_camera(result, side, -down, w, h), w, h);

  Image canvas = blank(sized ? width : 4 * w + 30, sized ? height : h + 20);
  const int ox = std::max(0, (canvas.width - (4 * w + 30)) / 2), oy = std::max(0, (canvas.height - (h + 20)) / 2);
  paste(canvas, photo_panel, ox + 6, oy + 10);
  paste(canvas, input_panel, ox + w + 12, oy + 10);
  paste(canvas, result_panel, ox + 2 * w + 18, oy + 10);
  paste(canvas, side_panel, ox + 3 * w + 24, oy + 10);
  return canvas;
}

} // namespace morphotex::io
