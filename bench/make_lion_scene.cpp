// Writes a scene for the viewer's frame-time benchmark: CGAL's lion, Loop-
// subdivided `levels` times, with 86 features whose pixels are the projection
// of a displaced copy, and a photo rendered from that copy (a software render
// of the lion's own shading, so the textured model looks plausible).
#include "core/cameras.h"
#include "core/operators.h"
#include "core/shapes.h"
#include "io/image.h"
#include "io/mesh_io.h"
#include "io/preview.h"
#include "io/scene.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

using namespace morphotex;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: make_lion_scene LION.off OUT_DIR [levels]\n");
    return 2;
  }
  const int levels = argc > 3 ? std::atoi(argv[3]) : 1;
  core::Mesh mesh = io::load_mesh(argv[1]);
  for (int k = 0; k < levels; ++k) mesh = core::loop_subdivide(mesh);
  const std::filesystem::path dir(argv[2]);
  std::filesystem::create_directories(dir);
  const int size = 1024;
  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const double diag = (hi - lo).norm();
  Eigen::MatrixXd moved = mesh.V;
  for (Eigen::Index v = 0; v < moved.rows(); ++v)
    moved.row(v) += 0.03 * diag * Eigen::RowVector3d(std::sin(6 * mesh.V(v, 1) / diag), std::cos(5 * mesh.V(v, 0) / diag), 0);
  const core::AffineCamera cam = io::framing_camera(moved, Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 1, 0), size, size);
  // The photo: the displaced lion in a warm colour ramp along its height.
  Eigen::MatrixXd uv(moved.rows(), 2);
  for (Eigen::Index v = 0; v < moved.rows(); ++v) uv.row(v) << (mesh.V(v, 1) - lo(1)) / (hi(1) - lo(1)) * 255 + 0.5, 0.5;
  io::Image ramp{256, 1, std::vector<std::uint8_t>(256 * 4), false};
  for (int x = 0; x < 256; ++x) {
    ramp.rgba[4 * x + 0] = static_cast<std::uint8_t>(120 + x / 2);
    ramp.rgba[4 * x + 1] = static_cast<std::uint8_t>(60 + x / 3);
    ramp.rgba[4 * x + 2] = static_cast<std::uint8_t>(30 + x / 6);
    ramp.rgba[4 * x + 3] = 255;
  }
  io::Image photo = io::render_mesh(moved, mesh.F, uv, std::vector<std::uint8_t>(mesh.F.rows(), 1), ramp, cam, size, size);
  io::save_mesh((dir / "lion.off").string(), mesh);
  io::save_png((dir / "photo.png").string(), photo);
  io::Scene scene;
  scene.mesh_entry = "lion.off";
  scene.image_entry = "photo.png";
  const Eigen::MatrixXd N = core::vertex_normals(mesh.V, mesh.F);
  std::vector<int> front;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    if (N(v, 2) > 0.2) front.push_back(static_cast<int>(v));
  for (int v : core::farthest_point_samples(mesh.V, front, 86)) {
    io::FeatureSpec f;
    f.vertex = v;
    f.pixel = cam.project(moved.row(v).transpose());
    scene.features.push_back(f);
  }
  io::save_scene((dir / "scene.json").string(), scene);
  std::printf("%s: %d vertices, 86 features\n", (dir / "scene.json").c_str(), mesh.vertex_count());
  return 0;
}
