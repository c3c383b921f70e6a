// Texture-only accuracy on ground-truth cases made from CGAL's real meshes:
// each mesh posed by a known bend, twist or taper, seen by a known camera,
// P features from that projection (+0.5 px noise). Compares morphotex
// (--no-deform: heat geodesics on the intrinsic Delaunay triangulation, the
// batched camera fit) with a brute-force reference of the same method (exact
// polyhedral geodesics, every vertex's 2x4 fit solved on its own, centred at
// the vertex). Prints the markdown table of docs/accuracy.md.
//   morphotex_texture_accuracy MESH.off...   (default: the fetched cow, camel, homer)
#include "core/cameras.h"
#include "core/operators.h"
#include "core/shapes.h"
#include "poses.h"
#include "core/solver.h"
#include "core/synthetic_scene.h"
#include "io/mesh_io.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_shortest_path.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <vector>

using namespace morphotex;
using namespace morphotex::core;
using namespace morphotex::bench;

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using ShortestPath = CGAL::Surface_mesh_shortest_path<CGAL::Surface_mesh_shortest_path_traits<Kernel, SurfaceMesh>>;

/// Exact distances from source vertices, cached per source (poses and feature
/// counts share most of them).
class ExactDistances {
public:
  explicit ExactDistances(const Mesh& m) : nv_(m.V.rows()) {
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) vertices_.push_back(mesh_.add_vertex({m.V(v, 0), m.V(v, 1), m.V(v, 2)}));
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      mesh_.add_face(vertices_[m.F(f, 0)], vertices_[m.F(f, 1)], vertices_[m.F(f, 2)]);
  }
  const Eigen::VectorXd& from(int source) {
    auto it = cache_.find(source);
    if (it != cache_.end()) return it->second;
    ShortestPath paths(mesh_);
    paths.add_source_point(vertices_[source]);
    Eigen::VectorXd d(nv_);
    for (Eigen::Index v = 0; v < nv_; ++v) d(v) = paths.shortest_distance_to_source_points(vertices_[v]).first;
    return cache_.emplace(source, std::move(d)).first->second;
  }

private:
  Eigen::Index nv_;
  SurfaceMesh mesh_;
  std::vector<SurfaceMesh::Vertex_index> vertices_;
  std::map<int, Eigen::VectorXd> cache_;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Score {
  double median = 0;       ///< over the vertices the photo shows
  double feature_max = 0;  ///< the texture at the features
  double feature_mean = 0;
};

Score score(const SyntheticScene& scene, const Eigen::MatrixXd& uv) {
  Score s;
  std::vector<double> e;
  for (Eigen::Index v = 0; v < uv.rows(); ++v)
    if (scene.seen[v]) e.push_back((uv.row(v) - scene.true_uv.row(v)).norm());
  s.median = median(e);
  for (const auto& f : scene.problem.features) {
    const double d = (uv.row(f.point.vertices(0)).transpose() - f.pixel).norm();
    s.feature_max = std::max(s.feature_max, d);
    s.feature_mean += d / static_cast<double>(scene.problem.features.size());
  }
  return s;
}

/// The reference: exact geodesics, weights 1 / (epsilon + D^2), each vertex's
/// camera from its own 4x4 normal equations centred at the vertex, the pull
/// (1e-4 of the total weight) on the linear part towards the all-feature camera.
Eigen::MatrixXd reference_uv(const SyntheticScene& scene, ExactDistances& exact, double epsilon) {
  const auto& p = scene.problem;
  const Eigen::Index P = static_cast<Eigen::Index>(p.features.size()), N = p.mesh.V.rows();
  Eigen::MatrixXd X(P, 3), pixels(P, 2), D(N, P);
  for (Eigen::Index j = 0; j < P; ++j) {
    const int v = p.features[j].point.vertices(0);
    X.row(j) = p.mesh.V.row(v);
    pixels.row(j) = p.features[j].pixel.transpose();
    D.col(j) = exact.from(v);
  }
  const AffineCamera prior = fit_affine_camera(X, pixels, Eigen::VectorXd::Ones(P));
  Eigen::MatrixXd uv(N, 2);
  for (Eigen::Index i = 0; i < N; ++i) {
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    Eigen::Matrix<double, 2, 4> B = Eigen::Matrix<double, 2, 4>::Zero();
    double total = 0;
    for (Eigen::Index j = 0; j < P; ++j) {
      const double w = 1.0 / (epsilon + D(i, j) * D(i, j));
      Eigen::Vector4d x;
      x << (X.row(j) - p.mesh.V.row(i)).transpose(), 1.0;
      A += w * x * x.transpose();
      B += w * pixels.row(j).transpose() * x.transpose();
      total += w;
    }
    const double lambda = 1e-4 * total;
    A.topLeftCorner<3, 3>() += lambda * Eigen::Matrix3d::Identity();
    B.leftCols<3>() += lambda * prior.M;
    const Eigen::Matrix<double, 2, 4> C = A.ldlt().solve(B.transpose()).transpose();
    uv.row(i) = C.col(3).transpose();
  }
  return uv;
}

} // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths(argv + 1, argv + argc);
  if (paths.empty())
    for (const char* name : {"cow", "camel", "homer"})
      paths.push_back(std::string(MORPHOTEX_SOURCE_DIR) + "/assets/fetched/cgal/" + name + ".off");
  constexpr double epsilon = 1e-3; // the cases' scene params: alpha 0.5, beta 2, epsilon 0.001
  std::printf("| mesh | pose | P | morphotex median (px) | reference median (px) | morphotex / reference | "
              "morphotex at features, mean / max (px) | reference at features, mean / max (px) |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|\n");
  std::vector<double> ratios;
  for (const auto& path : paths) {
    const Mesh mesh = normalised(io::load_mesh(path));
    ExactDistances exact(mesh);
    const std::string name = std::filesystem::path(path).stem().string();
    const std::vector<std::pair<std::string, Eigen::MatrixXd>> poses = {
        {"bend 40°", bend_about_z(mesh.V, 40 * std::numbers::pi / 180, 0.1, 0.15)},
        {"twist 45°", twist_about_x(mesh.V, 45 * std::numbers::pi / 180)},
        {"taper 30 %", taper_along_x(mesh.V, 0.3)},
    };
    for (const auto& [pose, posed] : poses)
      for (int P : {12, 24, 48}) {
        SyntheticSceneOptions o;
        o.features = P;
        const SyntheticScene scene = make_posed_scene(mesh, posed, o);
        SolverParams params;
        params.deform = false;
        params.epsilon = epsilon;
        Solver solver(scene.problem, params);
        const Snapshot snap = *solver.step();
        const Score ours = score(scene, snap.uv);
        const Score ref = score(scene, reference_uv(scene, exact, epsilon));
        ratios.push_back(ours.median / ref.median);
        std::printf("| %s | %s | %d | %.2f | %.2f | %.2f | %.2f / %.2f | %.2f / %.2f |\n", name.c_str(), pose.c_str(), P,
                    ours.median, ref.median, ours.median / ref.median, ours.feature_mean, ours.feature_max,
                    ref.feature_mean, ref.feature_max);
        std::fflush(stdout);
      }
  }
  std::printf("\nmedian of morphotex / reference over %zu cases: %.3f\n", ratios.size(), median(ratios));
  return 0;
}
