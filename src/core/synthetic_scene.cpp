#include "core/synthetic_scene.h"

#include "core/operators.h"
#include "core/raster.h"
#include "core/shapes.h"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace morphotex::core {

namespace {

/// The tube's own colours: orange with dark stripes across it, a hue shift from
/// one end to the other and a pale belly, so a misplaced texture is easy to see.
Eigen::Vector3d tube_colour(const Eigen::Vector3d& rest) {
  const double x = rest.x();
  const double around = std::atan2(rest.z(), rest.y());
  const double t = std::clamp((x + 1.3) / 2.6, 0.0, 1.0);
  Eigen::Vector3d base = (1 - t) * Eigen::Vector3d(0.95, 0.45, 0.10) + t * Eigen::Vector3d(0.85, 0.70, 0.15);
  if (rest.y() < -0.12) base = base * 0.4 + Eigen::Vector3d(0.95, 0.92, 0.85) * 0.6; // belly
  const double stripe = std::sin(2 * std::numbers::pi * (2.2 * x + 0.12 * std::sin(3 * around)));
  if (stripe > 0.55) base = Eigen::Vector3d(0.10, 0.07, 0.05);
  return base;
}

} // namespace

SyntheticScene make_bent_tube_scene(const SyntheticSceneOptions& o) {
  const double half_length = 1.0, radius = 0.25;
  Mesh mesh = capsule(half_length, radius, o.segments, o.rings);
  Eigen::MatrixXd bent = bend_about_z(mesh.V, o.bend_degrees * std::numbers::pi / 180.0, 0.25, 0.3);
  return make_posed_scene(std::move(mesh), std::move(bent), o);
}

SyntheticScene make_posed_scene(Mesh mesh, Eigen::MatrixXd posed, const SyntheticSceneOptions& o) {
  SyntheticScene scene;
  scene.bent = std::move(posed);

  // Scaled orthographic, seen a little from above and from the side; image y points down.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(-0.25 + o.yaw_degrees * std::numbers::pi / 180.0,
                                               Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  const Eigen::RowVector3d lo = scene.bent.colwise().minCoeff(), hi = scene.bent.colwise().maxCoeff();
  Eigen::Vector2d extent = (hi - lo).head<2>().transpose();
  if (o.yaw_degrees != 0) {
    // Turned, the photo frames the pose as this camera sees it.
    const Eigen::MatrixXd seen = scene.bent * R.topRows<2>().transpose();
    extent = (seen.colwise().maxCoeff() - seen.colwise().minCoeff()).transpose();
  }
  const double s = 0.8 * std::min(o.width / extent.x(), o.height / extent.y());
  scene.camera.M.row(0) = s * R.row(0);
  scene.camera.M.row(1) = -s * R.row(1);
  const Eigen::Vector3d mid = 0.5 * (lo + hi).transpose();
  scene.camera.c = Eigen::Vector2d(o.width / 2.0, o.height / 2.0) - scene.camera.M * mid;

  const Eigen::Index nv = mesh.V.rows();
  scene.true_uv.resize(nv, 2);
  for (Eigen::Index v = 0; v < nv; ++v)
    scene.true_uv.row(v) = scene.camera.project(scene.bent.row(v).transpose()).transpose();

  // Render the bent tube: nearest face per pixel, its rest-pose point's colour, Lambert shading.
  const Eigen::MatrixXd N = face_normals(scene.bent, mesh.F);
  const Eigen::Vector3d view = scene.camera.view_direction();
  const Eigen::Vector3d light = (-view + Eigen::Vector3d(-0.3, 0.5, 0.0)).normalized();
  const int W = o.width, H = o.height;
  std::vector<float> depth(static_cast<std::size_t>(W) * H, std::numeric_limits<float>::infinity());
  scene.rgba.assign(static_cast<std::size_t>(W) * H * 4, 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    if (N.row(f).dot(view) >= 0) continue; // back face
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    const Eigen::Vector3d z(scene.bent.row(a).dot(view), scene.bent.row(b).dot(view), scene.bent.row(c).dot(view));
    const double shade = 0.35 + 0.65 * std::max(0.0, N.row(f).dot(light));
    rasterize_triangle(scene.true_uv.row(a), scene.true_uv.row(b), scene.true_uv.row(c), W, H,
                       [&](int x, int y, const Eigen::Vector3d& w) {
                         const std::size_t k = static_cast<std::size_t>(y) * W + x;
                         const float d = static_cast<float>(w.dot(z));
                         if (d >= depth[k]) return;
                         depth[k] = d;
                         const Eigen::Vector3d rest =
                             w(0) * mesh.V.row(a) + w(1) * mesh.V.row(b) + w(2) * mesh.V.row(c);
                         const Eigen::Vector3d colour = tube_colour(rest) * shade;
                         for (int ch = 0; ch < 3; ++ch)
                           scene.rgba[4 * k + ch] = static_cast<std::uint8_t>(std::clamp(colour(ch), 0.0, 1.0) * 255);
                         scene.rgba[4 * k + 3] = 255;
                       });
  }

  // Which vertices the photo shows: faces that face the camera and are not hidden.
  Eigen::MatrixXd true_cameras(nv, 8);
  for (Eigen::Index v = 0; v < nv; ++v) true_cameras.row(v) = scene.camera.packed();
  const auto visible_faces =
      textured_faces(scene.bent, mesh.F, true_cameras, scene.true_uv, scene.camera, W, H, VisibilitySettings{});
  scene.seen.assign(nv, 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    if (visible_faces[f])
      for (int k = 0; k < 3; ++k) scene.seen[mesh.F(f, k)] = 1;

  // Features: farthest-point samples among the seen vertices (geodesic spread
  // approximated on the rest shape), projected from the true pose plus noise.
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.noise_pixels);
  std::vector<int> candidates;
  for (Eigen::Index v = 0; v < nv; ++v)
    if (scene.seen[v]) candidates.push_back(static_cast<int>(v));
  std::size_t first = 0;
  for (std::size_t k = 0; k < candidates.size(); ++k)
    if (mesh.V(candidates[k], 0) < mesh.V(candidates[first], 0)) first = k; // start at the left tip
  scene.problem.features.clear();
  for (int v : farthest_point_samples(mesh.V, candidates, o.features, first)) {
    Feature feature;
    feature.point = SurfacePoint::at_vertex(v);
    feature.pixel = scene.true_uv.row(v).transpose() + Eigen::Vector2d(noise(rng), noise(rng));
    feature.pixel = feature.pixel.cwiseMax(Eigen::Vector2d(0, 0)).cwiseMin(Eigen::Vector2d(W, H));
    scene.problem.features.push_back(feature);
  }
  scene.problem.mesh = std::move(mesh);
  scene.problem.image_width = W;
  scene.problem.image_height = H;
  scene.problem.alpha.resize(static_cast<std::size_t>(W) * H);
  for (std::size_t k = 0; k < scene.problem.alpha.size(); ++k) scene.problem.alpha[k] = scene.rgba[4 * k + 3];
  return scene;
}

} // namespace morphotex::core
