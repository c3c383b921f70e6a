#include "core/solver.h"

#include "core/labelling.h"

#include "core/distance_cache.h"
#include "core/error.h"
#include "core/operators.h"
#include "core/parallel.h"
#include "core/param_table.h"
#include "core/photo_term.h"
#include "core/shape_frame.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <unistd.h>
#include <cmath>
#include <limits>
#include <map>

namespace morphotex::core {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// Ratio of the second to the first singular value of centred points: ~0 when
/// they lie on one line.
double line_spread(const Eigen::MatrixXd& points) {
  const Eigen::MatrixXd centred = points.rowwise() - points.colwise().mean();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred);
  const auto& s = svd.singularValues();
  return s(0) > 0 ? s(1) / s(0) : 0.0;
}

} // namespace

const char* to_string(Phase phase) {
  switch (phase) {
  case Phase::Geodesics: return "geodesics";
  case Phase::Cameras: return "cameras";
  case Phase::GlobalCamera: return "global camera";
  case Phase::Deformation: return "deformation";
  case Phase::Visibility: return "visibility";
  }
  return "?";
}

void check_weight_params(double beta, double epsilon) {
  if (!(beta > 0 && beta <= kMaxBeta))
    throw InputError("beta must be in (0, " + std::to_string(static_cast<int>(kMaxBeta)) + "], got " +
                     std::to_string(beta));
  if (!(epsilon >= kMinEpsilon && std::isfinite(epsilon))) {
    char text[320];
    std::snprintf(text, sizeof text,
                  "epsilon must be a finite number of at least %g, got %g: a feature's camera weight is "
                  "1 / (epsilon + D^beta), 1 / epsilon at the feature itself, and beyond 1e12 the per-vertex "
                  "camera fits lose all precision",
                  kMinEpsilon, epsilon);
    throw InputError(text);
  }
}

namespace {

/// Every setting of the table in its range (core/param_table.cpp), photo
/// by photo; beta and epsilon first, in their own words.
void check_table_values(const SolverParams& params, int photo, const std::string& name) {
  for (const ParamInfo& info : param_table()) {
    if (photo > 0 && info.scope() == ParamScope::Solve) continue;
    if (const std::string why = info.check(info.get(params, photo)); !why.empty()) throw InputError(name + why);
  }
}

} // namespace

namespace {

/// The rotation R and shift t that put `from` best onto `to` over the rows
/// with w > 0: the least sum of w_i |R from_i + t - to_i|^2 (Kabsch, weighted).
std::pair<Eigen::Matrix3d, Eigen::Vector3d> best_rigid_fit(const Eigen::MatrixXd& from, const Eigen::MatrixXd& to,
                                                           const Eigen::VectorXd& w) {
  const double total = w.sum();
  if (!(total > 0)) return {Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()};
  const Eigen::Vector3d a = (from.transpose() * w) / total, b = (to.transpose() * w) / total;
  const Eigen::MatrixXd A = from.rowwise() - a.transpose(), B = to.rowwise() - b.transpose();
  const Eigen::Matrix3d C = B.transpose() * w.asDiagonal() * A; // sum w (to - b)(from - a)^T
  const Eigen::Matrix3d R = closest_rotation(C);
  return {R, b - R * a};
}

/// A photo's cameras for the moving vertices moved by (R, t): M R^T and
/// c - M R^T t, so that every vertex keeps its photo coordinates.
void fold_motion(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const std::vector<std::uint8_t>& moving,
                 PhotoView& view) {
  const auto fold = [&](AffineCamera& cam) {
    cam.M = cam.M * R.transpose();
    cam.c -= cam.M * t;
  };
  for (Eigen::Index i = 0; i < view.cameras.rows(); ++i) {
    if (!moving[static_cast<std::size_t>(i)]) continue;
    AffineCamera cam = AffineCamera::unpack(view.cameras.row(i));
    fold(cam);
    view.cameras.row(i) = cam.packed();
  }
  fold(view.global_camera);
}

} // namespace

void check_params(const SolverParams& params) {
  check_weight_params(params.beta, params.epsilon);
  check_table_values(params, 0, "");
  if (params.more_photos.size() + 1 > static_cast<std::size_t>(kMaxPhotos))
    throw InputError("settings for " + std::to_string(params.more_photos.size() + 1) + " photos: at most " +
                     std::to_string(kMaxPhotos) + " are supported");
  for (std::size_t k = 0; k < params.more_photos.size(); ++k)
    check_table_values(params, static_cast<int>(k + 1), "photo " + std::to_string(k + 1) + ": ");
}

namespace {

/// The dense distance, weight and Woodbury matrices of `count` features on
/// `nv` vertices, with room for copies (the capacitance matrix is up to 3P x 3P).
void check_feature_memory(int nv, std::size_t features, const std::string& name) {
  const double count = static_cast<double>(features);
  const double bytes = 8.0 * (4.0 * nv * count + 13.0 * count * count);
  const double memory = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (memory > 0 && bytes > 0.75 * memory) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "%zu features on %d vertices need about %.1f GB for the distances and weights, more than this "
                  "machine's %.1f GB allow",
                  features, nv, bytes / 1e9, memory / 1e9);
    throw InputError(name + text);
  }
}

} // namespace

void check_photo_features(const Eigen::MatrixXd& V, const Photo& problem, const std::string& name) {
  const auto& features = problem.features;
  const auto nv = static_cast<int>(V.rows());
  const auto feature_name = [&](std::size_t j) { return name + "feature " + std::to_string(j); };
  if (features.size() < 4)
    throw InputError(name + "need at least 4 features, got " + std::to_string(features.size()));
  if (features.size() > kMaxFeatures)
    throw InputError(name + std::to_string(features.size()) + " features: at most " + std::to_string(kMaxFeatures) +
                     " are supported (the solver keeps dense #V x #P and #P x #P matrices)");
  check_feature_memory(nv, features.size(), name);
  Eigen::MatrixXd X(features.size(), 3), P(features.size(), 2);
  for (std::size_t j = 0; j < features.size(); ++j) {
    const Feature& f = features[j];
    for (int k = 0; k < 3; ++k)
      if (f.point.vertices(k) < 0 || f.point.vertices(k) >= nv)
        throw InputError(feature_name(j) + ": vertex " + std::to_string(f.point.vertices(k)) +
                         " is out of range (the mesh has " + std::to_string(nv) + " vertices)");
    if (!f.point.bary.allFinite() || !f.pixel.allFinite())
      throw InputError(feature_name(j) + ": NaN or infinite value");
    if (std::abs(f.point.bary.sum() - 1.0) > 1e-6)
      throw InputError(feature_name(j) + ": barycentric coordinates sum to " + std::to_string(f.point.bary.sum()) +
                       ", not 1");
    if ((f.point.bary.array() < -1e-9).any())
      throw InputError(feature_name(j) + ": negative barycentric coordinate (the point is outside its face)");
    if (f.pixel.x() < 0 || f.pixel.y() < 0 || f.pixel.x() > problem.image_width ||
        f.pixel.y() > problem.image_height)
      throw InputError(feature_name(j) + ": pixel (" + std::to_string(f.pixel.x()) + ", " +
                       std::to_string(f.pixel.y()) + ") is outside the " + std::to_string(problem.image_width) +
                       "x" + std::to_string(problem.image_height) + " photo");
    X.row(j) = f.point.position(V).transpose();
    P.row(j) = f.pixel.transpose();
  }
  const double diag = std::max(1e-300, bounding_box_diagonal(V));
  for (std::size_t a = 0; a < features.size(); ++a)
    for (std::size_t b = a + 1; b < features.size(); ++b)
      if ((X.row(a) - X.row(b)).norm() <= 1e-9 * diag)
        throw InputError(name + "features " + std::to_string(a) + " and " + std::to_string(b) +
                         " are duplicates: both at the same mesh point");
  if (line_spread(X) < 1e-6) throw InputError(name + "all features lie on one line on the mesh: the camera is undetermined");
  if (line_spread(P) < 1e-6) throw InputError(name + "all feature pixels lie on one line in the photo: the camera is undetermined");
}

void check_features(const Problem& problem) {
  if (problem.photo_count() > kMaxPhotos)
    throw InputError(std::to_string(problem.photo_count()) + " photos: at most " + std::to_string(kMaxPhotos) +
                     " are supported");
  const bool several = problem.photo_count() > 1;
  std::size_t total = 0;
  for (int k = 0; k < problem.photo_count(); ++k) {
    check_photo_features(problem.mesh.V, problem.photo(k), several ? "photo " + std::to_string(k) + ", " : "");
    total += problem.photo(k).features.size();
  }
  // Each photo may fit alone and all of them together not.
  if (several) check_feature_memory(problem.mesh.vertex_count(), total, "the photos together: ");
}

void check_known_outline(const Problem& problem) {
  const int nv = problem.mesh.vertex_count();
  for (int p = 0; p < problem.photo_count(); ++p) {
    const Photo& photo = problem.photo(p);
    const std::string of = problem.photo_count() > 1 ? "photo " + std::to_string(p) + ", " : "";
    for (std::size_t k = 0; k < photo.known_outline.size(); ++k) {
      const OutlinePair& pair = photo.known_outline[k];
      const std::string name = of + "outline pair " + std::to_string(k);
      if (pair.vertex < 0 || pair.vertex >= nv)
        throw InputError(name + ": vertex " + std::to_string(pair.vertex) + " is out of range (the mesh has " +
                         std::to_string(nv) + " vertices)");
      if (!pair.pixel.allFinite() || !pair.normal.allFinite()) throw InputError(name + ": NaN or infinite value");
      if (pair.pixel.x() < 0 || pair.pixel.y() < 0 || pair.pixel.x() > photo.image_width ||
          pair.pixel.y() > photo.image_height)
        throw InputError(name + ": pixel (" + std::to_string(pair.pixel.x()) + ", " + std::to_string(pair.pixel.y()) +
                         ") is outside the " + std::to_string(photo.image_width) + "x" +
                         std::to_string(photo.image_height) + " photo");
      if (!(pair.normal.norm() > 1e-12)) throw InputError(name + ": the outline's normal is zero");
    }
  }
}

PhotoView Snapshot::photo(int k) const {
  if (k > 0) return more_photos[static_cast<std::size_t>(k - 1)];
  PhotoView view;
  view.cameras = cameras;
  view.uv = uv;
  view.stretch = stretch;
  view.textured = textured;
  view.global_camera = global_camera;
  view.photo_term = first_photo_term;
  view.outline_term = first_outline_term;
  view.outline_pairs = first_outline_pairs;
  return view;
}

StepStats StepStats::of(const Snapshot& snap) {
  StepStats r;
  r.iteration = snap.iteration;
  r.energy = snap.energy;
  r.detail_term = snap.detail_term;
  r.photo_term = snap.photo_term;
  r.outline_term = snap.outline_term;
  r.outline_pairs = snap.outline_pairs;
  r.ms = snap.ms;
  r.geodesics_recomputed = snap.geodesics_recomputed;
  r.edge_length_change = snap.edge_length_change;
  r.distance_error = snap.distance_error;
  return r;
}

/// The solve: the shape's frame, the distances every photo reads, a term per
/// photo and the deformation that takes all their constraints at once.
struct Solver::State {
  Problem problem; // as given, with the features of the latest edits
  SolverParams params;
  std::uint64_t generation = 0;
  ShapeFrame frame;
  std::unique_ptr<DistanceCache> distances;
  std::vector<PhotoTerm> photos;
  std::vector<std::uint8_t> movable;   // vertex lies in a component with a feature of some photo
  std::unique_ptr<Deformer> deformer;  // movable, mode, alpha, bending
  int deformation_factors = 0;
  mutable std::vector<std::string> all_warnings;

  // The solve.
  Eigen::MatrixXd V; // normalised current shape
  std::vector<Eigen::Matrix3d> rotations; // the deformation's last local step
  int iteration = 0;
  bool answering_edit = false; // the next step is the first after an edit
  bool converged = false;
  double last_energy = std::numeric_limits<double>::quiet_NaN();

  void restart() {
    answering_edit = true;
    iteration = 0;
    converged = false;
    last_energy = std::numeric_limits<double>::quiet_NaN();
    rotations.clear();
    for (auto& photo : photos) photo.restart();
  }

  /// The union of the photos' covered vertices; a change rebuilds the deformer
  /// (its system fixes the vertices of other components).
  void update_movable() {
    std::vector<std::uint8_t> now = photos.front().features().covered();
    for (std::size_t k = 1; k < photos.size(); ++k) {
      const auto& covered = photos[k].features().covered();
      for (std::size_t v = 0; v < now.size(); ++v) now[v] = now[v] || covered[v];
    }
    if (now != movable) deformer.reset();
    movable = std::move(now);
  }

  void adopt_params(const SolverParams& next) {
    const bool same_deformation = next.deform == params.deform && next.deform_mode == params.deform_mode &&
                                  next.alpha == params.alpha && next.bending == params.bending &&
                                  next.arap_iterations == params.arap_iterations &&
                                  next.linear_solver == params.linear_solver;
    if (!same_deformation) deformer.reset();
    if (!distances) distances = std::make_unique<DistanceCache>(next.linear_solver);
    else if (next.linear_solver != params.linear_solver) distances->set_linear_solver(next.linear_solver);
    params = next;
    for (std::size_t k = 0; k < photos.size(); ++k) photos[k].set_params(params.photo(static_cast<int>(k)));
  }

  void require_deformer() {
    if (deformer || !params.deform) return;
    DeformSettings ds;
    ds.mode = params.deform_mode;
    ds.alpha = params.alpha;
    ds.bending = params.bending;
    ds.arap_iterations = params.arap_iterations;
    ds.linear_solver = params.linear_solver;
    deformer = std::make_unique<Deformer>(frame.V0, frame.operators, movable, ds);
    ++deformation_factors;
  }

  /// Every photo's feature points, each once (photo 0's first, in order).
  std::vector<SurfacePoint> feature_points() const {
    std::vector<SurfacePoint> all = photos.front().features().points();
    if (photos.size() == 1) return all;
    std::map<SurfacePoint, int, SurfacePointLess> seen;
    for (const auto& p : all) seen.emplace(p, 0);
    for (std::size_t k = 1; k < photos.size(); ++k)
      for (const auto& p : photos[k].features().points())
        if (seen.emplace(p, 0).second) all.push_back(p);
    return all;
  }

  /// Face by face, the photo it wears: a labelling that trades each photo's
  /// pixels per unit of surface against seams (core::label_faces). A photo
  /// that does not shape (a mirror) gives way where a real one sees as well.
  std::vector<std::int8_t> face_photos(const Eigen::MatrixXd& V, const std::vector<PhotoView>& views) const {
    std::vector<LabelPhoto> photos;
    for (std::size_t k = 0; k < views.size(); ++k)
      photos.push_back({&views[k].textured, &views[k].stretch, views[k].global_camera.scale(),
                        params.photo(static_cast<int>(k)).shape_weight > 0 ? 0.0 : kMirrorPenalty});
    return label_faces(V, frame.F, photos);
  }
};

Solver::Solver(Problem problem, const SolverParams& params, std::uint64_t generation)
    : state_(std::make_unique<State>()) {
  limit_blas_threads();
  auto& s = *state_;
  check_manifold(problem.mesh, "");
  check_features(problem);
  check_known_outline(problem);
  check_params(params);
  s.problem = std::move(problem);
  s.generation = generation;
  s.frame = ShapeFrame::build(s.problem.mesh);
  s.V = s.frame.V0;
  for (int k = 0; k < s.problem.photo_count(); ++k) {
    try {
      s.photos.emplace_back(s.frame, s.problem.photo(k), params.photo(k));
    } catch (const InputError& e) {
      if (s.problem.photo_count() == 1) throw;
      throw InputError("photo " + std::to_string(k) + ": " + e.what());
    }
  }
  s.params = params;
  s.adopt_params(params);
  s.update_movable();
}

Solver::~Solver() = default;

void Solver::set_features(std::vector<Feature> features) { set_photo_features(0, std::move(features)); }

void Solver::set_photo_features(int k, std::vector<Feature> features) {
  auto& s = *state_;
  if (k < 0 || k >= s.problem.photo_count())
    throw InputError("photo " + std::to_string(k) + " does not exist (the solve has " +
                     std::to_string(s.problem.photo_count()) + ")");
  const Photo& photo = s.problem.photo(k);
  Photo probe; // the checks read the photo size
  probe.image_width = photo.image_width;
  probe.image_height = photo.image_height;
  probe.features = features;
  check_photo_features(s.problem.mesh.V, probe, s.problem.photo_count() > 1 ? "photo " + std::to_string(k) + ", " : "");
  s.photos[static_cast<std::size_t>(k)].set_features(s.frame, features);
  s.problem.photo(k).features = std::move(features);
  s.update_movable();
  s.restart();
}

void Solver::set_params(const SolverParams& params) {
  check_params(params);
  state_->adopt_params(params);
  state_->restart();
}

void Solver::set_photo(int width, int height, std::vector<std::uint8_t> alpha, std::vector<Feature> features,
                       bool alpha_from_mask) {
  auto& s = *state_;
  Photo photo;
  photo.image_width = width;
  photo.image_height = height;
  photo.features = std::move(features);
  check_photo_features(s.problem.mesh.V, photo, s.problem.photo_count() > 1 ? "photo 0, " : "");
  if (!alpha.empty() && alpha.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    throw InputError("the photo's alpha has " + std::to_string(alpha.size()) + " values, not " +
                     std::to_string(width) + " x " + std::to_string(height));
  photo.alpha = std::move(alpha);
  photo.alpha_from_mask = alpha_from_mask;
  PhotoTerm& term = s.photos.front();
  term.set_photo(s.frame, photo); // first: it may refuse the features, and then nothing changed
  static_cast<Photo&>(s.problem) = term.photo();
  s.update_movable();
  s.restart();
}

void Solver::set_generation(std::uint64_t generation) { state_->generation = generation; }

std::optional<Snapshot> Solver::step(std::stop_token stop, const PhaseObserver& after_phase) {
  limit_blas_threads(); // the step may run on another thread than the constructor
  auto& s = *state_;
  const auto start = Clock::now();
  const int n_photos = static_cast<int>(s.photos.size());
  const int iteration = s.iteration + 1;
  Snapshot snap;
  snap.generation = s.generation;
  auto began = Clock::now();
  const auto finish = [&](Phase phase, double& ms) {
    ms += ms_since(began);
    throw_if_cancelled(stop);
    if (after_phase) after_phase(phase);
    throw_if_cancelled(stop);
    began = Clock::now();
  };
  try {
    // 1. Distances from every photo's features, shared. Local mode holds them
    // fixed so that the alternation is an exact descent; the first step after
    // an edit keeps them (completed for new features), so that an edit is
    // answered at once; the next step recomputes if needed.
    DistanceCache::Update update;
    const bool may_recompute = s.params.deform_camera != DeformCamera::Local && !s.answering_edit;
    const std::shared_ptr<const DistanceTable> table =
        s.distances->prepare(s.V, s.frame.F, s.frame.components.vertex_component, s.feature_points(), may_recompute,
                             s.params.geodesic_tolerance, update, stop);
    snap.edge_length_change = update.edge_length_change;
    snap.distance_error = update.distance_error;
    snap.geodesics_recomputed = update.recomputed;
    finish(Phase::Geodesics, snap.ms.geodesic);

    // 2-3. Each photo's cameras: per vertex (FlexiStickers), then the global one.
    std::vector<PhotoStep> steps(static_cast<std::size_t>(n_photos));
    for (int k = 0; k < n_photos; ++k) s.photos[k].fit_cameras(steps[k], table, s.V, s.frame, iteration);
    finish(Phase::Cameras, snap.ms.cameras);
    for (int k = 0; k < n_photos; ++k) s.photos[k].fit_global_camera(steps[k], s.V, s.frame, iteration);
    finish(Phase::GlobalCamera, snap.ms.cameras);

    // 4. One deformation under every photo's constraints.
    s.require_deformer();
    Deformer::Result deformed{s.V, s.rotations, 0.0};
    if (s.deformer) {
      ConstraintSet constraints;
      const auto building = Clock::now();
      for (int k = 0; k < n_photos; ++k)
        s.photos[k].add_constraints(steps[k], s.V, s.frame, s.movable, s.params.deform_camera, constraints);
      snap.ms.constraints = ms_since(building);
      throw_if_cancelled(stop);
      deformed = s.deformer->deform(s.V, s.rotations, constraints, stop);
      if (!deformed.V.allFinite())
        throw SolverError("the deformation gave non-finite positions at iteration " + std::to_string(iteration) +
                          "; try a smaller alpha or --no-deform");
    }
    finish(Phase::Deformation, snap.ms.deform);

    // 5. Eq. 1 at the new shape; each photo's cameras and what it textures.
    snap.V = s.frame.to_mesh_units(deformed.V);
    std::vector<PhotoView> views;
    double photo_terms = 0, outline_terms = 0;
    for (int k = 0; k < n_photos; ++k) {
      views.push_back(s.photos[k].evaluate(steps[k], deformed.V, snap.V, s.frame, stop));
      // Eq. 1 holds the photos as they pull the shape: one that only textures
      // (a mirror) is fitted, not minimised, and would stall the convergence test.
      const double pull = std::clamp(s.params.photo(k).shape_weight, 0.0, 1.0);
      photo_terms += pull * views.back().photo_term;
      outline_terms += pull * views.back().outline_term;
      snap.outline_pairs += views.back().outline_pairs;
    }
    // The rigid motion the moving part shares with fitted cameras goes into
    // the cameras: the result sits where the input sat (the solve's own
    // shape goes on as it is; only what is shown and written moves). Parts
    // without features stay exactly where they were.
    bool known_camera = false;
    for (int k = 0; k < n_photos; ++k) known_camera |= s.params.photo(k).known_camera.has_value();
    if (s.params.deform && !known_camera) {
      Eigen::VectorXd w = s.frame.mass_fraction;
      for (Eigen::Index v = 0; v < w.size(); ++v)
        if (!s.movable[static_cast<std::size_t>(v)]) w(v) = 0;
      const auto [R, t] = best_rigid_fit(snap.V, s.problem.mesh.V, w);
      for (Eigen::Index v = 0; v < snap.V.rows(); ++v)
        if (s.movable[static_cast<std::size_t>(v)]) snap.V.row(v) = (R * snap.V.row(v).transpose() + t).transpose();
      for (PhotoView& view : views) fold_motion(R, t, s.movable, view);
      snap.frame_rotation = R;
      snap.frame_shift = t;
    }
    snap.detail_term = deformed.detail;
    snap.photo_term = photo_terms;
    snap.outline_term = outline_terms;
    snap.energy = (1 - s.params.alpha) * deformed.detail + s.params.alpha * (photo_terms + outline_terms);
    snap.normals = vertex_normals(snap.V, s.frame.F);
    snap.face_photo = s.face_photos(snap.V, views);
    if (s.params.deform && s.params.alpha > 0)
      for (int k = 0; k < n_photos; ++k)
        if (const std::string why = s.photos[k].held(); !why.empty())
          snap.shape_held += (snap.shape_held.empty() ? "" : "; ") + (n_photos > 1 ? "photo " + std::to_string(k) + ": " : std::string()) + why;
    PhotoView& first = views.front();
    snap.first_photo_term = first.photo_term;
    snap.first_outline_term = first.outline_term;
    snap.first_outline_pairs = first.outline_pairs;
    snap.cameras = std::move(first.cameras);
    snap.uv = std::move(first.uv);
    snap.stretch = std::move(first.stretch);
    snap.textured = std::move(first.textured);
    snap.global_camera = first.global_camera;
    snap.more_photos.assign(std::make_move_iterator(views.begin() + 1), std::make_move_iterator(views.end()));
    finish(Phase::Visibility, snap.ms.visibility);

    // Commit: nothing above changed the solve's state.
    s.distances->commit(table);
    for (int k = 0; k < n_photos; ++k)
      s.photos[k].commit(std::move(steps[k]), snap.energy, s.params.tolerance, deformed.V.rows());
    s.V = std::move(deformed.V);
    s.rotations = std::move(deformed.rotations);
    s.answering_edit = false;
  } catch (const Cancelled&) {
    return std::nullopt;
  } catch (const NotPositiveDefinite& e) {
    if (e.row() < 0 || e.row() >= s.frame.V0.rows()) throw;
    throw SolverError(e.what() + faces_around_vertex(s.problem.mesh, e.row()));
  }
  ++s.iteration;
  snap.iteration = s.iteration;
  const double previous = s.last_energy;
  s.last_energy = snap.energy;
  if (!s.deformer) {
    s.converged = true; // the shape is fixed: the cameras are final after one fit
  } else if (s.iteration >= 2) {
    const double change = std::abs(snap.energy - previous);
    s.converged = change <= s.params.tolerance * std::max(std::abs(previous), 1e-300) ||
                  (snap.energy == 0 && previous == 0);
  }
  snap.converged = s.converged;
  snap.warnings = warnings(); // what the solve survived so far (a raised anchor), for the viewer's status bar
  snap.ms.total = ms_since(start);
  return snap;
}

bool Solver::converged() const { return state_->converged; }
int Solver::iteration() const { return state_->iteration; }
const SolverParams& Solver::params() const { return state_->params; }
const Problem& Solver::problem() const { return state_->problem; }

Solver::CacheCounters Solver::cache_counters() const {
  CacheCounters c;
  c.distance_fields = state_->distances->fields();
  c.distance_columns = state_->distances->columns();
  c.deformation_factors = state_->deformation_factors;
  return c;
}

const std::vector<std::string>& Solver::warnings() const {
  auto& s = *state_;
  s.all_warnings = s.frame.warnings;
  if (s.deformer)
    if (const auto raise = s.deformer->anchor_raise(); raise.factor > 1) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "the deformation's system was not positive definite at vertex %ld", raise.vertex);
      s.all_warnings.push_back(text + faces_around_vertex(s.problem.mesh, raise.vertex) + ": its anchor was raised " +
                               std::to_string(static_cast<int>(raise.factor)) +
                               "-fold, which slows the steps but does not move where they converge");
    }
  const bool several = s.photos.size() > 1;
  for (std::size_t k = 0; k < s.photos.size(); ++k) {
    std::vector<std::string> photo = s.photos[k].warnings();
    // Held only where the shape may deform at all.
    if (const std::string why = s.photos[k].held(); !why.empty() && s.params.deform && s.params.alpha > 0)
      photo.push_back(why);
    for (const auto& w : photo) s.all_warnings.push_back(several ? "photo " + std::to_string(k) + ": " + w : w);
  }
  return s.all_warnings;
}

Eigen::MatrixXd Solver::positions() const { return state_->frame.to_mesh_units(state_->V); }

void Solver::restart_from(const Eigen::MatrixXd& V) {
  auto& s = *state_;
  if (V.rows() != s.V.rows() || V.cols() != 3) throw InputError("restart shape has the wrong number of vertices");
  s.V = s.frame.to_normalised(V);
  s.restart();
  s.answering_edit = false; // another shape: its distances are due as the tolerance says
}

} // namespace morphotex::core
