// Per-step cost of the alternation on CGAL's lion.off (7.5 k vertices) and its
// Loop subdivisions (30 k, 120 k, 480 k), and on CGAL's man.off midpoint-
// subdivided to 1.1 M vertices (slivers kept), with 86 features, on one thread;
// and the whole alternation, to convergence, on each demo scene in examples/.
// scripts/bench.sh runs each size in its own process and prints the tables.
#include "core/fill.h"
#include "core/labelling.h"
#include "core/levelling.h"
#include "core/operators.h"
#include "core/parallel.h"
#include "core/raster.h"
#include "core/shapes.h"
#include "core/solver.h"
#include "io/fill_texture.h"
#include "io/mesh_io.h"
#include "io/scene.h"
#include "io/texture_atlas.h"

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <Eigen/Geometry>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <chrono>
#include <thread>
#include <stop_token>

using namespace morphotex;

namespace {

std::string assets() {
  const char* dir = std::getenv("MORPHOTEX_ASSETS");
  return dir ? dir : MORPHOTEX_SOURCE_DIR "/assets/fetched";
}

/// The size that stands for a million vertices: CGAL's man.off,
/// midpoint-subdivided 3 times (1,119,554 vertices), which keeps its sliver
/// faces as slivers (Loop subdivision would smooth them away).
constexpr int kMillion = 4;

/// The lion, subdivided `levels` times (0 to 3), or the million-vertex man
/// (kMillion), with 86 features whose pixels are the projection of a
/// smoothly displaced copy (so the deformation has work to do).
const core::Problem& lion_problem(int levels) {
  static std::map<int, core::Problem> cache;
  if (auto it = cache.find(levels); it != cache.end()) return it->second;
  const std::string path = assets() + (levels == kMillion ? "/cgal/man.off" : "/cgal/lion.off");
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + " missing: run scripts/fetch-assets.sh");
  core::Mesh mesh = io::load_mesh(path);
  if (levels == kMillion)
    for (int k = 0; k < 3; ++k) mesh = core::midpoint_subdivide(mesh);
  else
    for (int k = 0; k < levels; ++k) mesh = core::loop_subdivide(mesh);
  core::Problem problem;
  problem.mesh = mesh;
  problem.image_width = 1024;
  problem.image_height = 1024;
  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const double s = 0.8 * 1024 / (hi - lo).maxCoeff();
  core::AffineCamera cam;
  cam.M << s, 0, 0, 0, -s, 0;
  cam.c = Eigen::Vector2d(512, 512) - cam.M * (0.5 * (lo + hi)).transpose();
  // Farthest-point features over the front-facing half.
  const Eigen::MatrixXd N = core::vertex_normals(mesh.V, mesh.F);
  std::vector<int> front;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    if (N(v, 2) > 0.2) front.push_back(static_cast<int>(v));
  const double diag = (hi - lo).norm();
  for (int v : core::farthest_point_samples(mesh.V, front, 86)) {
    const Eigen::Vector3d p = mesh.V.row(v);
    const Eigen::Vector3d moved = p + 0.03 * diag * Eigen::Vector3d(std::sin(6 * p.y() / diag), std::cos(5 * p.x() / diag), 0);
    problem.features.push_back({core::SurfacePoint::at_vertex(v), cam.project(moved)});
  }
  return cache[levels] = std::move(problem);
}

/// The displaced lion (as lion_problem's features see it) as `cam` sees it:
/// 86 farthest-point features over the vertices facing it and its silhouette
/// as the photo's alpha, which the outline term pulls the contour onto.
core::Photo lion_photo(const core::Mesh& mesh, const core::AffineCamera& cam) {
  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const double diag = (hi - lo).norm();
  const auto displaced = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(p + 0.03 * diag * Eigen::Vector3d(std::sin(6 * p.y() / diag), std::cos(5 * p.x() / diag), 0));
  };
  core::Photo photo;
  photo.image_width = photo.image_height = 1024;
  const Eigen::Vector3d towards = -Eigen::Vector3d(cam.M.row(0)).cross(Eigen::Vector3d(cam.M.row(1))).normalized();
  const Eigen::MatrixXd N = core::vertex_normals(mesh.V, mesh.F);
  std::vector<int> seen;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    if (N.row(v).dot(towards) > 0.2) seen.push_back(static_cast<int>(v));
  for (int v : core::farthest_point_samples(mesh.V, seen, 86))
    photo.features.push_back({core::SurfacePoint::at_vertex(v), cam.project(displaced(mesh.V.row(v).transpose()))});
  photo.alpha.assign(static_cast<std::size_t>(photo.image_width) * photo.image_height, 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    Eigen::Vector2d corner[3];
    for (int k = 0; k < 3; ++k) corner[k] = cam.project(displaced(mesh.V.row(mesh.F(f, k)).transpose()));
    core::rasterize_triangle(corner[0], corner[1], corner[2], photo.image_width, photo.image_height,
                             [&](int x, int y, const Eigen::Vector3d&) {
                               photo.alpha[static_cast<std::size_t>(y) * photo.image_width + x] = 255;
                             });
  }
  return photo;
}

/// lion_problem's camera (the front), or one turned 90 degrees about the vertical (the side).
core::AffineCamera lion_camera(const core::Mesh& mesh, bool side) {
  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const double s = 0.8 * 1024 / (hi - lo).maxCoeff();
  core::AffineCamera cam;
  if (side) cam.M << 0, 0, -s, 0, -s, 0;
  else cam.M << s, 0, 0, 0, -s, 0;
  cam.c = Eigen::Vector2d(512, 512) - cam.M * (0.5 * (lo + hi)).transpose();
  return cam;
}

/// The same with a photo subject: the displaced lion's silhouette, which the
/// outline term pulls the contour onto.
const core::Problem& lion_problem_with_subject(int levels) {
  static std::map<int, core::Problem> cache;
  if (auto it = cache.find(levels); it != cache.end()) return it->second;
  core::Problem problem = lion_problem(levels);
  problem.alpha = lion_photo(problem.mesh, lion_camera(problem.mesh, false)).alpha;
  return cache[levels] = std::move(problem);
}

/// The lion with a front photo (which = 0), a side photo (1), or both (2),
/// each with 86 features and its subject.
core::Problem lion_problem_from(int levels, int which) {
  core::Problem problem;
  problem.mesh = lion_problem(levels).mesh;
  const core::Photo front = lion_photo(problem.mesh, lion_camera(problem.mesh, false));
  const core::Photo side = lion_photo(problem.mesh, lion_camera(problem.mesh, true));
  static_cast<core::Photo&>(problem) = which == 1 ? side : front;
  if (which == 2) problem.more_photos.push_back(side);
  return problem;
}

double peak_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

void report(benchmark::State& state, const std::vector<core::Snapshot>& steps) {
  core::PhaseTimes mean;
  for (const auto& s : steps) {
    mean.geodesic += s.ms.geodesic / steps.size();
    mean.cameras += s.ms.cameras / steps.size();
    mean.deform += s.ms.deform / steps.size();
    mean.visibility += s.ms.visibility / steps.size();
    mean.total += s.ms.total / steps.size();
  }
  state.counters["geodesic_ms"] = mean.geodesic;
  state.counters["cameras_ms"] = mean.cameras;
  state.counters["deform_ms"] = mean.deform;
  state.counters["visibility_ms"] = mean.visibility;
  state.counters["step_ms"] = mean.total;
  state.counters["alternation_ms"] = mean.geodesic + mean.cameras + mean.deform;
  double constraints = 0;
  for (const auto& s : steps) constraints += s.ms.constraints / static_cast<double>(steps.size());
  state.counters["constraints_ms"] = constraints;
  state.counters["N"] = static_cast<double>(lion_problem(static_cast<int>(state.range(0))).mesh.vertex_count());
  state.counters["peak_MiB"] = peak_mib();
}

/// The first step: factors the heat systems and the deformation, computes all distances.
void BM_FirstStep(benchmark::State& state) {
  core::set_thread_count(1);
  const core::Problem& problem = lion_problem(static_cast<int>(state.range(0)));
  std::vector<core::Snapshot> steps;
  for (auto _ : state) {
    core::Solver solver(problem, core::SolverParams{});
    steps.push_back(*solver.step());
  }
  report(state, steps);
}

/// A later step with the front photo (range 1 = 0), the side photo (1) or
/// both (2), each with its subject and the outline term on: what a second
/// photo adds to a step, against the sum of the two alone.
void BM_PhotosStep(benchmark::State& state) {
  core::set_thread_count(1);
  const core::Problem problem = lion_problem_from(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  core::Solver solver(problem, core::SolverParams{});
  (void)solver.step();
  std::vector<core::Snapshot> steps;
  for (auto _ : state) steps.push_back(*solver.step());
  report(state, steps);
}

/// A later step: distances kept (edge lengths changed by less than the tolerance), factors reused.
void BM_Step(benchmark::State& state) {
  core::set_thread_count(1);
  const core::Problem& problem = lion_problem(static_cast<int>(state.range(0)));
  core::Solver solver(problem, core::SolverParams{});
  (void)solver.step();
  std::vector<core::Snapshot> steps;
  for (auto _ : state) steps.push_back(*solver.step());
  report(state, steps);
}

/// A later step on the lion with a photo subject, the outline term off
/// (range 1 = 0) or on (`--silhouette 1`): what the term adds to a step;
/// range 2, where given, is `--silhouette-max-pairs`.
void BM_StepWithOutline(benchmark::State& state) {
  core::set_thread_count(1);
  const core::Problem& problem = lion_problem_with_subject(static_cast<int>(state.range(0)));
  core::SolverParams params;
  params.outline = static_cast<double>(state.range(1));
  if (state.range(2) > 0) params.outline_max_pairs = static_cast<int>(state.range(2));
  core::Solver solver(problem, params);
  (void)solver.step();
  std::vector<core::Snapshot> steps;
  for (auto _ : state) steps.push_back(*solver.step());
  report(state, steps);
  double pairs = 0;
  for (const auto& s : steps) pairs += s.outline_pairs / static_cast<double>(steps.size());
  state.counters["outline_pairs"] = pairs;
}

/// A later step with the distances of the first shape kept throughout (the
/// option the tolerance gives when ARAP barely changes edge lengths).
void BM_StepKeepingDistances(benchmark::State& state) {
  core::set_thread_count(1);
  const core::Problem& problem = lion_problem(static_cast<int>(state.range(0)));
  core::SolverParams params;
  params.geodesic_tolerance = 1e9;
  core::Solver solver(problem, params);
  (void)solver.step();
  std::vector<core::Snapshot> steps;
  for (auto _ : state) steps.push_back(*solver.step());
  report(state, steps);
}

const std::vector<std::string> demos = {"elephant", "bull", "camel", "bottle", "man"};

/// A demo scene solved to convergence with its own parameters, as
/// `morphotex solve` does: in a fresh solver, first step included.
void BM_DemoSolve(benchmark::State& state) {
  core::set_thread_count(1);
  const std::string name = demos.at(static_cast<std::size_t>(state.range(0)));
  const io::Scene scene = io::load_scene(MORPHOTEX_SOURCE_DIR "/examples/" + name + ".json");
  core::SolverParams params;
  io::apply_scene_params(scene, params);
  const core::Problem problem = io::to_problem(scene);
  std::vector<core::Snapshot> steps;
  bool converged = false;
  for (auto _ : state) {
    core::Solver solver(problem, params);
    steps.clear();
    while (!solver.converged() && solver.iteration() < params.iterations) steps.push_back(*solver.step());
    converged = solver.converged();
  }
  double later = 0;
  for (std::size_t k = 1; k < steps.size(); ++k) later += steps[k].ms.total / double(steps.size() - 1);
  state.SetLabel(name);
  state.counters["N"] = static_cast<double>(problem.mesh.vertex_count());
  state.counters["P"] = static_cast<double>(problem.features.size());
  state.counters["iterations"] = static_cast<double>(steps.size());
  state.counters["converged"] = converged ? 1 : 0;
  state.counters["first_ms"] = steps.front().ms.total;
  state.counters["later_ms"] = later;
}

/// What textures the whole model once a demo has converged: the labelling of
/// the faces by photo (core::label_faces), the photos' colour levels
/// (core::level_photos), the fill (core::fill_surface), its picture for the
/// export (io::bake_fill_texture) and the export's atlas (io::bake_atlas), on one thread.
void BM_WholeModel(benchmark::State& state) {
  core::set_thread_count(1);
  const std::string name = demos.at(static_cast<std::size_t>(state.range(0)));
  const io::Scene scene = io::load_scene(MORPHOTEX_SOURCE_DIR "/examples/" + name + ".json");
  core::SolverParams params;
  io::apply_scene_params(scene, params);
  core::Solver solver(io::to_problem(scene), params);
  std::optional<core::Snapshot> last;
  while (!solver.converged() && solver.iteration() < params.iterations) last = solver.step();
  std::vector<core::PhotoView> views;
  for (int k = 0; k < last->photo_count(); ++k) views.push_back(last->photo(k));
  std::vector<core::LabelPhoto> photos;
  std::vector<const Eigen::MatrixXd*> uvs;
  std::vector<core::PhotoPixels> pixels;
  for (int k = 0; k < last->photo_count(); ++k) {
    photos.push_back({&views[k].textured, &views[k].stretch, views[k].global_camera.scale(),
                      params.photo(k).shape_weight > 0 ? 0.0 : core::kMirrorPenalty});
    uvs.push_back(&views[k].uv);
    const io::Image& image = scene.photo_at(k).image;
    pixels.push_back({image.width, image.height, image.rgba.data()});
  }
  const std::vector<int> same_exposure = scene.exposure_groups();
  std::vector<io::AtlasPhoto> sources;
  for (int k = 0; k < last->photo_count(); ++k) {
    sources.push_back({&scene.photo_at(k).image, uvs[static_cast<std::size_t>(k)]});
  }
  double label_ms = 0, level_ms = 0, fill_ms = 0, bake_ms = 0, atlas_ms = 0;
  const auto ms = [](auto from, auto to) { return std::chrono::duration<double, std::milli>(to - from).count(); };
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto labels = core::label_faces(last->V, scene.mesh.F, photos);
    const auto t1 = std::chrono::steady_clock::now();
    const auto levels = core::level_photos(core::seam_samples(scene.mesh.F, labels, uvs, pixels), last->photo_count(),
                                           same_exposure);
    const auto t2 = std::chrono::steady_clock::now();
    const core::SurfaceFill fill = core::fill_surface(scene.mesh.F, last->V.rows(), labels, uvs, pixels);
    const auto t3 = std::chrono::steady_clock::now();
    const io::FillTexture texture = io::bake_fill_texture(scene.mesh.F, fill);
    const auto t4 = std::chrono::steady_clock::now();
    const io::TextureAtlas atlas = io::bake_atlas(scene.mesh.F, labels, sources, &texture);
    const auto t5 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(levels.data());
    benchmark::DoNotOptimize(atlas.image.rgba.data());
    label_ms = ms(t0, t1), level_ms = ms(t1, t2), fill_ms = ms(t2, t3), bake_ms = ms(t3, t4), atlas_ms = ms(t4, t5);
  }
  state.SetLabel(name);
  state.counters["photos"] = last->photo_count();
  state.counters["faces"] = static_cast<double>(scene.mesh.F.rows());
  state.counters["label_ms"] = label_ms;
  state.counters["fill_ms"] = fill_ms;
  state.counters["bake_ms"] = bake_ms;
  state.counters["level_ms"] = level_ms;
  state.counters["atlas_ms"] = atlas_ms;
}

/// A solver of the lion that has made its first step (factorisations and distances done), kept per size.
core::Solver& stepped_solver(int levels) {
  static std::map<int, std::unique_ptr<core::Solver>> solvers;
  auto& solver = solvers[levels];
  if (!solver) {
    solver = std::make_unique<core::Solver>(lion_problem(levels), core::SolverParams{});
    (void)solver->step();
  }
  return *solver;
}

/// An edit in the viewer: one feature moved to a neighbouring vertex and
/// another's pixel dragged, then the worker's first new step (the living
/// solver keeps both factorisations and the other distances). Alternates
/// between two feature sets, so that every edit has one new distance column.
void BM_FeatureEditRestart(benchmark::State& state) {
  core::set_thread_count(static_cast<int>(state.range(1))); // the viewer's worker uses every core
  const int levels = static_cast<int>(state.range(0));
  const core::Problem& problem = lion_problem(levels);
  core::Solver& solver = stepped_solver(levels);
  std::vector<core::Feature> edited = problem.features;
  const core::Mesh& mesh = problem.mesh;
  const int v = edited[10].point.vertices(0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) // a neighbour of v
    if (mesh.F(f, 0) == v) {
      edited[10].point = core::SurfacePoint::at_vertex(mesh.F(f, 1));
      break;
    }
  edited[20].pixel += Eigen::Vector2d(6, -4);
  std::vector<double> ms;
  std::vector<core::Snapshot> steps;
  bool flip = false;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    solver.set_features((flip = !flip) ? edited : problem.features);
    steps.push_back(*solver.step());
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  report(state, steps);
  state.counters["restart_ms"] = *std::max_element(ms.begin(), ms.end());
  state.counters["N"] = static_cast<double>(mesh.vertex_count());
}

/// A beta or epsilon slider move: the weights are derived again, nothing refactored.
void BM_WeightEditRestart(benchmark::State& state) {
  core::set_thread_count(static_cast<int>(state.range(1)));
  const int levels = static_cast<int>(state.range(0));
  core::Solver& solver = stepped_solver(levels);
  core::SolverParams params = solver.params();
  std::vector<double> ms;
  std::vector<core::Snapshot> steps;
  int k = 0;
  for (auto _ : state) {
    params.beta = ++k % 2 ? 1.8 : 2.0;
    params.epsilon = k % 2 ? 0.02 : 0.01;
    const auto start = std::chrono::steady_clock::now();
    solver.set_params(params);
    steps.push_back(*solver.step());
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  report(state, steps);
  state.counters["restart_ms"] = *std::max_element(ms.begin(), ms.end());
  state.counters["N"] = static_cast<double>(lion_problem(levels).mesh.vertex_count());
}

/// How long a step takes to return after a stop is requested at a point in
/// it (spread over the step): the worst and the mean, over steps that keep
/// their distances and steps that recompute them.
void BM_CancelLatency(benchmark::State& state) {
  core::set_thread_count(1);
  const int levels = static_cast<int>(state.range(0));
  core::Solver& solver = stepped_solver(levels);
  std::vector<double> latency;
  double step_ms = 0;
  for (auto _ : state) {
    // Time an uncancelled step, then cancel at 8 points spread over such a step.
    const auto t0 = std::chrono::steady_clock::now();
    (void)solver.step();
    step_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    for (int k = 1; k <= 8; ++k) {
      std::stop_source stop;
      std::chrono::steady_clock::time_point requested;
      std::thread canceller([&] {
        std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(step_ms * k / 9.0));
        requested = std::chrono::steady_clock::now();
        stop.request_stop();
      });
      const auto snap = solver.step(stop.get_token());
      const auto returned = std::chrono::steady_clock::now();
      canceller.join();
      if (!snap) latency.push_back(std::chrono::duration<double, std::milli>(returned - requested).count());
    }
  }
  double mean = 0;
  for (double l : latency) mean += l / static_cast<double>(latency.size());
  state.counters["cancel_max_ms"] = latency.empty() ? 0 : *std::max_element(latency.begin(), latency.end());
  state.counters["cancel_mean_ms"] = mean;
  state.counters["cancelled"] = static_cast<double>(latency.size());
  state.counters["step_ms"] = step_ms;
  state.counters["N"] = static_cast<double>(lion_problem(levels).mesh.vertex_count());
}

} // namespace

// The first step runs first, in a fresh process, as a solve from the command line does.
BENCHMARK(BM_FirstStep)->DenseRange(0, kMillion)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_StepKeepingDistances)->DenseRange(0, kMillion)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_Step)->DenseRange(0, kMillion)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_StepWithOutline)->ArgsProduct({{0, 1, 2}, {0, 1}, {0}})->Unit(benchmark::kMillisecond)->Iterations(8);
BENCHMARK(BM_StepWithOutline)->ArgsProduct({{0, 1, 2}, {1}, {256}})->Unit(benchmark::kMillisecond)->Iterations(8);
// {mesh size, threads}: one thread as every row here, and two as the viewer's worker on this machine.
BENCHMARK(BM_PhotosStep)->ArgsProduct({{0, 1, 2}, {0, 1, 2}})->Unit(benchmark::kMillisecond)->Iterations(8);
BENCHMARK(BM_FeatureEditRestart)->ArgsProduct({{0, 1, 2, 3}, {1, 2}})->Unit(benchmark::kMillisecond)->Iterations(4);
BENCHMARK(BM_WeightEditRestart)->ArgsProduct({{0, 1, 2, 3}, {1, 2}})->Unit(benchmark::kMillisecond)->Iterations(4);
BENCHMARK(BM_CancelLatency)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_DemoSolve)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_WholeModel)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->MinTime(0.5);

int main(int argc, char** argv) {
  core::keep_freed_memory(); // as the morphotex executable does
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
