// The deformation modes on ground-truth cases made from CGAL's real meshes:
// each mesh posed by a known bend, twist or taper, seen by a known camera
// (the photo rendered from the posed mesh, with its silhouette), P features
// from that projection. For texture only and each deformation mode, solved to
// convergence (at most 40 iterations) with the cases' params (alpha 0.5,
// beta 2, epsilon 0.001): the median distance, in photo pixels, from each
// visible vertex's photo coordinate to its true one, and the result's
// silhouette IoU under the global camera. The last column is the outline
// term's bound: its pairs known (the posed mesh's own outline vertices, each
// held across the line through its true pixel), the most a photo's outline
// can tell the solve. Prints the table of docs/accuracy.md.
//   morphotex_deformation_accuracy [P] [--outline W] [--max-pairs N] [MESH.off...]
//   (default: 24 features, outline weight 1, 64 pairs; the fetched cow, camel, homer)
#include "core/contour.h"
#include "core/operators.h"
#include "core/raster.h"
#include "core/shapes.h"
#include "poses.h"
#include "core/solver.h"
#include "core/synthetic_scene.h"
#include "io/mesh_io.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

using namespace morphotex;
using namespace morphotex::core;
using namespace morphotex::bench;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Outcome {
  double median_px = 0, iou = 0;
  int iterations = 0;
};

/// The posed mesh's outline vertices under the true camera, each across the line through its true pixel.
std::vector<OutlinePair> true_outline(const SyntheticScene& scene) {
  const auto& p = scene.problem;
  const Eigen::MatrixXd normals = vertex_normals(scene.bent, p.mesh.F);
  std::vector<OutlinePair> pairs;
  for (int v : outline_contour_vertices(p.mesh.F, edge_faces(p.mesh.F), scene.bent, normals, scene.camera,
                                        p.image_width, p.image_height)) {
    const Eigen::Vector2d out = scene.camera.M * normals.row(v).transpose();
    if (out.norm() > 0) pairs.push_back({v, scene.true_uv.row(v).transpose(), out.normalized()});
  }
  return pairs;
}

int max_pairs = SolverParams{}.outline_max_pairs; // --max-pairs N

Outcome solve(const SyntheticScene& scene, bool deform, DeformMode mode, double silhouette = 0,
              std::vector<OutlinePair> known_outline = {}) {
  SolverParams params;
  params.outline_max_pairs = max_pairs;
  params.deform = deform;
  params.deform_mode = mode;
  params.outline = silhouette;
  params.epsilon = 1e-3;
  params.iterations = 40;
  Problem problem = scene.problem;
  problem.known_outline = std::move(known_outline);
  Solver solver(std::move(problem), params);
  std::optional<Snapshot> last;
  while (!solver.converged() && solver.iteration() < params.iterations) last = solver.step();
  Outcome o;
  std::vector<double> e;
  for (Eigen::Index v = 0; v < last->uv.rows(); ++v)
    if (scene.seen[v]) e.push_back((last->uv.row(v) - scene.true_uv.row(v)).norm());
  o.median_px = median(e);
  // The result's outline under the global camera against the photo subject's, as report.json's silhouette_iou.
  Eigen::MatrixXd projected(last->V.rows(), 2);
  for (Eigen::Index i = 0; i < last->V.rows(); ++i)
    projected.row(i) = last->global_camera.project(last->V.row(i).transpose()).transpose();
  const auto& p = scene.problem;
  const auto seen = covered_pixels(p.mesh.F, projected, {}, p.image_width, p.image_height);
  std::size_t both = 0, either = 0;
  for (std::size_t k = 0; k < seen.size(); ++k) {
    const bool subject = p.alpha[k] >= 128;
    both += seen[k] && subject;
    either += seen[k] || subject;
  }
  o.iou = either ? double(both) / double(either) : 0.0;
  o.iterations = last->iteration;
  return o;
}

} // namespace

int main(int argc, char** argv) {
  int P = 24;
  double outline_weight = 1.0; // --outline W: the last column's silhouette weight
  std::vector<std::string> paths;
  for (int k = 1; k < argc; ++k) {
    if (k == 1 && std::atoi(argv[k]) > 0) P = std::atoi(argv[k]);
    else if (std::string(argv[k]) == "--outline" && k + 1 < argc) outline_weight = std::atof(argv[++k]);
    else if (std::string(argv[k]) == "--max-pairs" && k + 1 < argc) max_pairs = std::atoi(argv[++k]);
    else paths.emplace_back(argv[k]);
  }
  if (paths.empty())
    for (const char* name : {"cow", "camel", "homer"})
      paths.push_back(std::string(MORPHOTEX_SOURCE_DIR) + "/assets/fetched/cgal/" + name + ".off");
  const std::vector<std::pair<const char*, DeformMode>> modes = {{"arap", DeformMode::Arap}, {"asap", DeformMode::Asap}};
  std::printf("P = %d, at most %d outline pairs per step. Each cell: median texture error (px) / silhouette IoU / iterations.\n\n", P, max_pairs);
  std::printf("| mesh | pose | texture only | arap | asap | asap, outline %g | asap, true outline %g |\n"
              "|---|---|---|---|---|---|---|\n", outline_weight, outline_weight);
  std::vector<double> texture_px, arap_px, asap_px, outline_px, bound_px, asap_iou, outline_iou;
  for (const auto& path : paths) {
    const Mesh mesh = normalised(io::load_mesh(path));
    const std::string name = std::filesystem::path(path).stem().string();
    const std::vector<std::pair<std::string, Eigen::MatrixXd>> poses = {
        {"bend 40°", bend_about_z(mesh.V, 40 * std::numbers::pi / 180, 0.1, 0.15)},
        {"twist 45°", twist_about_x(mesh.V, 45 * std::numbers::pi / 180)},
        {"taper 30 %", taper_along_x(mesh.V, 0.3)},
        {"grow 40 %", grow_along_x(mesh.V, 0.4)},
    };
    for (const auto& [pose, posed] : poses) {
      SyntheticSceneOptions o;
      o.features = P;
      const SyntheticScene scene = make_posed_scene(mesh, posed, o);
      const Outcome texture = solve(scene, false, DeformMode::Arap);
      texture_px.push_back(texture.median_px);
      std::printf("| %s | %s | %.2f / %.3f |", name.c_str(), pose.c_str(), texture.median_px, texture.iou);
      for (const auto& [mode_name, mode] : modes) {
        const Outcome d = solve(scene, true, mode);
        (mode == DeformMode::Arap ? arap_px : asap_px).push_back(d.median_px);
        if (mode == DeformMode::Asap) asap_iou.push_back(d.iou);
        std::printf(" %.2f / %.3f / %d |", d.median_px, d.iou, d.iterations);
      }
      // The photo's silhouette is exact here: what the outline term adds.
      const Outcome outlined = solve(scene, true, DeformMode::Asap, outline_weight);
      outline_px.push_back(outlined.median_px);
      outline_iou.push_back(outlined.iou);
      std::printf(" %.2f / %.3f / %d |", outlined.median_px, outlined.iou, outlined.iterations);
      const Outcome bound = solve(scene, true, DeformMode::Asap, outline_weight, true_outline(scene));
      bound_px.push_back(bound.median_px);
      std::printf(" %.2f / %.3f / %d |", bound.median_px, bound.iou, bound.iterations);
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  int asap_better = 0;
  for (std::size_t k = 0; k < arap_px.size(); ++k) asap_better += asap_px[k] < arap_px[k];
  std::printf("\nmedian over the cases: arap %.2f px, asap %.2f px; asap better on %d of %zu\n", median(arap_px),
              median(asap_px), asap_better, arap_px.size());
  int outline_better = 0;
  double iou_without = 0, iou_with = 0;
  for (std::size_t k = 0; k < asap_px.size(); ++k) {
    outline_better += outline_px[k] < asap_px[k];
    iou_without += asap_iou[k] / static_cast<double>(asap_px.size());
    iou_with += outline_iou[k] / static_cast<double>(asap_px.size());
  }
  std::printf("asap with the outline term: median %.2f px (without %.2f), better on %d of %zu; mean IoU %.3f (without %.3f)\n",
              median(outline_px), median(asap_px), outline_better, asap_px.size(), iou_with, iou_without);
  int bound_beats_texture = 0;
  for (std::size_t k = 0; k < bound_px.size(); ++k) bound_beats_texture += bound_px[k] < texture_px[k];
  std::printf("asap with the true outline (the term's bound): median %.2f px; better than texture only on %d of %zu\n",
              median(bound_px), bound_beats_texture, bound_px.size());
  return 0;
}
