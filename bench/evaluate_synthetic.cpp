// Accuracy on the synthetic ground-truth scene: the median photo-coordinate
// error over the vertices the photo shows, for each solver configuration.
// Prints a markdown table (docs/accuracy.md is made from it).
#include "core/solver.h"
#include "core/synthetic_scene.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace morphotex::core;

namespace {

struct Outcome {
  double median_all = 0, median_still = 0;
  int iterations = 0;
  bool converged = false;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

Outcome run(const SyntheticScene& scene, SolverParams params) {
  Solver solver(scene.problem, params);
  std::optional<Snapshot> last;
  while (!solver.converged() && solver.iteration() < params.iterations) last = solver.step();
  std::vector<double> all, still;
  for (Eigen::Index v = 0; v < last->uv.rows(); ++v) {
    if (!scene.seen[v]) continue;
    const double e = (last->uv.row(v) - scene.true_uv.row(v)).norm();
    all.push_back(e);
    if (scene.problem.mesh.V(v, 0) < -0.1) still.push_back(e); // the part that did not move
  }
  return {median(all), median(still), solver.iteration(), solver.converged()};
}

} // namespace

int main(int argc, char** argv) {
  SyntheticSceneOptions options;
  if (argc > 1) options.features = std::atoi(argv[1]);
  if (argc > 2) options.bend_degrees = std::atof(argv[2]);
  const SyntheticScene scene = make_bent_tube_scene(options);
  std::printf("bent tube, %d vertices, %d features, bend %.0f degrees, noise %.1f px\n\n",
              scene.problem.mesh.vertex_count(), options.features, options.bend_degrees, options.noise_pixels);
  std::printf("| configuration | median error, visible (px) | median error, unmoved part (px) | iterations |\n");
  std::printf("|---|---|---|---|\n");
  struct Config {
    std::string name;
    SolverParams params;
  };
  std::vector<Config> configs;
  SolverParams base;
  if (const char* v = std::getenv("MORPHOTEX_EVAL_ITERATIONS")) base.iterations = std::atoi(v);
  if (const char* v = std::getenv("MORPHOTEX_EVAL_ARAP")) base.arap_iterations = std::atoi(v);
  if (const char* v = std::getenv("MORPHOTEX_EVAL_ALPHA")) base.alpha = std::atof(v);
  if (const char* v = std::getenv("MORPHOTEX_EVAL_BASE_BENDING")) base.bending = std::atof(v);
  {
    SolverParams p = base;
    p.deform = false;
    configs.push_back({"--no-deform (texture only)", p});
  }
  configs.push_back({"arap, robust global camera (default)", base});
  {
    SolverParams p = base;
    p.global_camera = GlobalCameraChoice::Paper;
    configs.push_back({"arap, paper's global camera", p});
  }
  {
    SolverParams p = base;
    p.known_camera = scene.camera;
    configs.push_back({"arap, the true camera (for reference)", p});
  }
  {
    SolverParams p = base;
    p.bending = 0;
    configs.push_back({"plain arap (bending 0)", p});
  }
  {
    SolverParams p = base;
    p.deform_mode = DeformMode::SrArap;
    configs.push_back({"sr-arap (smoothed rotations)", p});
  }
  {
    SolverParams p = base;
    p.deform_mode = DeformMode::Laplacian;
    configs.push_back({"laplacian, robust global camera", p});
  }
  {
    SolverParams p = base;
    p.deform_camera = DeformCamera::Local;
    configs.push_back({"arap, --deform-camera local", p});
  }
  if (const char* extra = std::getenv("MORPHOTEX_EVAL_BENDING")) {
    SolverParams p = base;
    p.bending = std::atof(extra);
    configs.push_back({std::string("arap, bending ") + extra, p});
  }
  for (const auto& c : configs) {
    const Outcome o = run(scene, c.params);
    std::printf("| %s | %.2f | %.2f | %d%s |\n", c.name.c_str(), o.median_all, o.median_still, o.iterations,
                o.converged ? "" : " (limit)");
  }
  return 0;
}
