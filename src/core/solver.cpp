#include "core/solver.h"

#include "core/nearest_pixel.h"

#include "core/error.h"
#include "core/heat_geodesics.h"
#include "core/nearest_pixel.h"
#include "core/operators.h"
#include "core/parallel.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <unistd.h>
#include <cmath>
#include <limits>
#include <set>

namespace morphotex::core {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string feature_name(std::size_t j) { return "feature " + std::to_string(j); }

/// Ratio of the second to the first singular value of centred points: ~0 when
/// they lie on one line.
double line_spread(const Eigen::MatrixXd& points) {
  const Eigen::MatrixXd centred = points.rowwise() - points.colwise().mean();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred);
  const auto& s = svd.singularValues();
  return s(0) > 0 ? s(1) / s(0) : 0.0;
}

Eigen::MatrixXd cameras_to_mesh_units(const Eigen::MatrixXd& cameras, const Eigen::Vector3d& centre, double diag) {
  Eigen::MatrixXd out(cameras.rows(), 8);
  for (Eigen::Index i = 0; i < cameras.rows(); ++i)
    for (int r = 0; r < 2; ++r) {
      const Eigen::Vector3d m(cameras(i, 4 * r), cameras(i, 4 * r + 1), cameras(i, 4 * r + 2));
      out.block<1, 3>(i, 4 * r) = (m / diag).transpose();
      out(i, 4 * r + 3) = cameras(i, 4 * r + 3) - m.dot(centre) / diag;
    }
  return out;
}

} // namespace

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

void check_params(const SolverParams& params) {
  if (!(params.alpha >= 0 && params.alpha <= 1)) throw InputError("alpha must be in [0, 1]");
  check_weight_params(params.beta, params.epsilon);
  if (params.iterations < 1) throw InputError("iterations must be at least 1");
  if (!(params.tolerance >= 0) || !std::isfinite(params.tolerance)) throw InputError("tolerance must be a number >= 0");
  if (!(params.bending >= 0) || !std::isfinite(params.bending)) throw InputError("bending must be a number >= 0");
  if (!(params.grazing_angle_degrees > 0 && params.grazing_angle_degrees <= 90))
    throw InputError("the grazing angle must be in (0, 90] degrees");
  if (!(params.geodesic_tolerance >= 0)) throw InputError("the geodesic tolerance must be >= 0");
}

void check_features(const Problem& problem) {
  const auto& features = problem.features;
  const int nv = problem.mesh.vertex_count();
  if (features.size() < 4)
    throw InputError("need at least 4 features, got " + std::to_string(features.size()));
  if (features.size() > kMaxFeatures)
    throw InputError(std::to_string(features.size()) + " features: at most " + std::to_string(kMaxFeatures) +
                     " are supported (the solver keeps dense #V x #P and #P x #P matrices)");
  // The dense distance, weight and Woodbury matrices, with room for copies.
  const double count = static_cast<double>(features.size());
  const double bytes = 8.0 * (4.0 * nv * count + 4.0 * count * count);
  const double memory = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (memory > 0 && bytes > 0.75 * memory) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "%zu features on %d vertices need about %.1f GB for the distances and weights, more than this "
                  "machine's %.1f GB allow",
                  features.size(), nv, bytes / 1e9, memory / 1e9);
    throw InputError(text);
  }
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
    X.row(j) = f.point.position(problem.mesh.V).transpose();
    P.row(j) = f.pixel.transpose();
  }
  const double diag = std::max(1e-300, bounding_box_diagonal(problem.mesh.V));
  for (std::size_t a = 0; a < features.size(); ++a)
    for (std::size_t b = a + 1; b < features.size(); ++b)
      if ((X.row(a) - X.row(b)).norm() <= 1e-9 * diag)
        throw InputError("features " + std::to_string(a) + " and " + std::to_string(b) +
                         " are duplicates: both at the same mesh point");
  if (line_spread(X) < 1e-6) throw InputError("all features lie on one line on the mesh: the camera is undetermined");
  if (line_spread(P) < 1e-6) throw InputError("all feature pixels lie on one line in the photo: the camera is undetermined");
}

struct Solver::State {
  Problem problem;
  SolverParams params;
  std::uint64_t generation = 0;
  std::vector<std::string> warnings;

  Eigen::Vector3d centre;
  double diag = 1;
  Eigen::MatrixXd V0;      // normalised rest shape: (V - centre) / diag
  Eigen::MatrixXd V;       // normalised current shape
  Components components;
  std::vector<std::uint8_t> movable; // vertex lies in a component with a feature
  std::vector<std::uint8_t> silhouette; // the photo's alpha grown by the margin, made at the first step
  double silhouette_margin = 0;         // in pixels
  std::vector<SurfacePoint> points;
  Eigen::MatrixXd pixels;  // #P by 2
  Eigen::SparseMatrix<double> selection;
  Eigen::VectorXd mass_fraction; // vertex area / total area

  HeatGeodesics heat;
  /// Distances and everything derived from them; replaced as a whole, so that
  /// a cancelled step can drop a fresh one without copying the old.
  struct DistanceField {
    Eigen::MatrixXd D, W;          // #V by #P distances (diagonals) and camera weights
    Eigen::MatrixXd lengths;       // face edge lengths of the shape D was computed on
    Eigen::Index nearest = 0;      // least total distance to the features (the paper's camera)
    Eigen::VectorXd omega;         // per-feature photo weight of the global-camera deformation
    [[nodiscard]] bool empty() const { return D.size() == 0; }
  };
  DistanceField field;
  AffineCamera prior; // all features, equal weights, on the rest shape (normalised units)
  double prior_scale = 1;
  std::unique_ptr<Deformer> deformer;

  int iteration = 0;
  bool converged = false;
  double last_energy = std::numeric_limits<double>::quiet_NaN();

  Eigen::MatrixXd feature_positions(const Eigen::MatrixXd& shape) const { return selection * shape; }

  /// Distances on the current shape, measured against the field in use.
  DistanceField compute_distances(Snapshot& snap) {
    heat.factor(V, problem.mesh.F, components.vertex_component);
    DistanceField fresh;
    fresh.D = heat.distances(points);
    if (field.D.size() == fresh.D.size()) {
      double err = 0;
      for (Eigen::Index k = 0; k < fresh.D.size(); ++k)
        if (std::isfinite(fresh.D(k)) && std::isfinite(field.D(k)))
          err = std::max(err, std::abs(fresh.D(k) - field.D(k)));
      snap.distance_error = err;
    }
    fresh.lengths = face_edge_lengths(V, problem.mesh.F);
    derive_weights(fresh);
    snap.geodesics_recomputed = true;
    return fresh;
  }

  /// Camera weights, the vertex nearest all features and the feature weights, from D.
  void derive_weights(DistanceField& f) const {
    const Eigen::MatrixXd& D = f.D;
    f.W.resize(D.rows(), D.cols());
    const double beta = params.beta, eps = params.epsilon;
    const bool square = beta == 2.0; // the default: skip pow
    for (Eigen::Index k = 0; k < D.size(); ++k) {
      const double d = D(k);
      f.W(k) = std::isfinite(d) ? 1.0 / (eps + (square ? d * d : std::pow(d, beta))) : 0.0;
    }
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < D.rows(); ++i) {
      if (!movable[i]) continue;
      double sum = 0;
      for (Eigen::Index j = 0; j < D.cols(); ++j) sum += std::isfinite(D(i, j)) ? D(i, j) : 1e3;
      if (sum < best) {
        best = sum;
        f.nearest = i;
      }
    }
    f.omega = f.W.transpose() * mass_fraction;
  }

  double edge_length_change() const {
    const Eigen::MatrixXd& then = field.lengths;
    if (then.size() == 0) return 0;
    const Eigen::MatrixXd now = face_edge_lengths(V, problem.mesh.F);
    double sum = 0;
    Eigen::Index count = 0;
    for (Eigen::Index k = 0; k < now.size(); ++k)
      if (then(k) > 0) {
        sum += std::abs(now(k) - then(k)) / then(k);
        ++count;
      }
    return count ? sum / count : 0;
  }
};

Solver::Solver(Problem problem, const SolverParams& params, std::uint64_t generation)
    : state_(std::make_unique<State>()) {
  limit_blas_threads();
  auto& s = *state_;
  check_manifold(problem.mesh, "");
  check_features(problem);
  check_params(params);
  s.problem = std::move(problem);
  s.params = params;
  s.generation = generation;
  const Mesh& mesh = s.problem.mesh;

  s.centre = 0.5 * (mesh.V.colwise().maxCoeff() + mesh.V.colwise().minCoeff()).transpose();
  s.diag = std::max(1e-300, bounding_box_diagonal(mesh.V));
  s.V0 = (mesh.V.rowwise() - s.centre.transpose()) / s.diag;
  s.V = s.V0;
  s.silhouette_margin = params.silhouette_margin >= 0
                            ? params.silhouette_margin
                            : 0.05 * std::hypot(s.problem.image_width, s.problem.image_height);

  int clamped = 0;
  (void)cotan_stiffness(s.V0, mesh.F, &clamped);
  if (clamped > 0)
    s.warnings.push_back(std::to_string(clamped) +
                         " degenerate or sliver faces: their cotangent weights were clamped");

  const auto P = s.problem.features.size();
  s.pixels.resize(P, 2);
  for (std::size_t j = 0; j < P; ++j) {
    s.points.push_back(s.problem.features[j].point);
    s.pixels.row(j) = s.problem.features[j].pixel.transpose();
  }
  std::vector<Eigen::Triplet<double>> sel;
  for (std::size_t j = 0; j < P; ++j)
    for (int k = 0; k < 3; ++k)
      if (s.points[j].bary(k) != 0) sel.emplace_back(j, s.points[j].vertices(k), s.points[j].bary(k));
  s.selection.resize(P, mesh.vertex_count());
  s.selection.setFromTriplets(sel.begin(), sel.end());

  s.components = connected_components(mesh);
  std::vector<std::uint8_t> has_feature(s.components.count, 0);
  for (const auto& p : s.points) has_feature[s.components.vertex_component[p.vertices(0)]] = 1;
  s.movable.resize(mesh.vertex_count());
  for (int v = 0; v < mesh.vertex_count(); ++v) s.movable[v] = has_feature[s.components.vertex_component[v]];
  // Count only components with faces (isolated vertices are not worth a warning).
  std::vector<std::uint8_t> has_face(s.components.count, 0);
  for (int f = 0; f < mesh.face_count(); ++f) has_face[s.components.vertex_component[mesh.F(f, 0)]] = 1;
  int without = 0, with_faces = 0;
  for (int c = 0; c < s.components.count; ++c) {
    with_faces += has_face[c];
    without += has_face[c] && !has_feature[c];
  }
  if (without > 0)
    s.warnings.push_back(std::to_string(without) + " of " + std::to_string(with_faces) +
                         " mesh components have no feature: they keep their shape and stay untextured");

  if (!s.problem.alpha.empty() &&
      std::all_of(s.problem.alpha.begin(), s.problem.alpha.end(), [](std::uint8_t a) { return a < 128; }))
    s.warnings.push_back("the photo's alpha channel is transparent everywhere: it shows no subject, so no face "
                         "is textured");

  const Eigen::VectorXd area = vertex_areas(s.V0, mesh.F);
  s.mass_fraction = area / area.sum();

  s.prior = fit_affine_camera(s.feature_positions(s.V0), s.pixels, Eigen::VectorXd::Ones(P));
  s.prior_scale = s.prior.scale();
  if (!(s.prior_scale > 0)) throw InputError("the features do not determine a camera (degenerate configuration)");

  if (params.deform) {
    DeformSettings ds;
    ds.mode = params.deform_mode;
    ds.alpha = params.alpha;
    ds.bending = params.bending;
    ds.arap_iterations = params.arap_iterations;
    s.deformer = std::make_unique<Deformer>(s.V0, mesh.F, s.points, s.movable, ds);
  }
}

Solver::~Solver() = default;

std::optional<Snapshot> Solver::step(std::stop_token stop) {
  limit_blas_threads(); // the step may run on another thread than the constructor
  auto& s = *state_;
  const auto start = Clock::now();
  const Mesh& mesh = s.problem.mesh;
  Snapshot snap;
  snap.generation = s.generation;

  // 1. Geodesic distances (kept while the shape's edge lengths barely changed).
  auto phase = Clock::now();
  const bool local_mode = s.params.deform_camera == DeformCamera::Local;
  snap.edge_length_change = s.edge_length_change();
  // Local mode holds the weights fixed so that the alternation is an exact descent.
  const bool need_distances =
      s.field.empty() || (!local_mode && snap.edge_length_change > s.params.geodesic_tolerance);
  // A fresh field is committed only with the step: a cancelled step leaves the state untouched.
  std::optional<State::DistanceField> fresh;
  if (need_distances) fresh = s.compute_distances(snap);
  const State::DistanceField& field = fresh ? *fresh : s.field;
  const Eigen::MatrixXd& W = field.W;
  snap.ms.geodesic = ms_since(phase);
  if (stop.stop_requested()) return std::nullopt;

  // 2. Local cameras; 3. the global camera.
  phase = Clock::now();
  const Eigen::MatrixXd X = s.feature_positions(s.V);
  const Eigen::MatrixXd cameras = fit_local_cameras(W, X, s.pixels, s.prior, s.params.tikhonov, s.V);
  AffineCamera global;
  if (s.params.known_camera) {
    // Mesh units to the solver's normalised units: x = centre + diag * x_n.
    global.M = s.params.known_camera->M * s.diag;
    global.c = s.params.known_camera->c + s.params.known_camera->M * s.centre;
  } else if (s.params.global_camera == GlobalCameraChoice::Paper) {
    global = AffineCamera::unpack(cameras.row(field.nearest));
  } else {
    global = fit_robust_camera(X, s.pixels, CameraModel::ScaledOrthographic).camera;
  }
  snap.ms.cameras = ms_since(phase);
  if (stop.stop_requested()) return std::nullopt;

  if (!cameras.allFinite() || !global.M.allFinite() || !global.c.allFinite())
    throw SolverError("the camera fit gave non-finite values at iteration " + std::to_string(s.iteration + 1) +
                      " (beta " + std::to_string(s.params.beta) + ", epsilon " + std::to_string(s.params.epsilon) +
                      "): the weights 1 / (epsilon + D^beta) span too many orders of magnitude");

  // 4. Deformation.
  phase = Clock::now();
  Eigen::MatrixXd V_next = s.V;
  double detail = 0;
  if (s.deformer) {
    if (!local_mode) {
      // Follows the distances; a change only refactors the #P x #P Woodbury matrix.
      V_next = s.deformer->deform_global(s.V, global, s.pixels, field.omega);
    } else {
      // Q_j = sum_i w'_ij M_i^T M_i, r_j = sum_i w'_ij M_i^T (p_j - c_i) with w' = m_i w_ij / s0^2.
      const Eigen::MatrixXd Wm = (s.mass_fraction.asDiagonal() * W) / (s.prior_scale * s.prior_scale);
      Eigen::MatrixXd G(cameras.rows(), 18);
      for (Eigen::Index i = 0; i < cameras.rows(); ++i) {
        const AffineCamera cam = AffineCamera::unpack(cameras.row(i));
        const Eigen::Matrix3d MtM = cam.M.transpose() * cam.M;
        const Eigen::Vector3d Mtc = cam.M.transpose() * cam.c;
        G.block<1, 9>(i, 0) = Eigen::Map<const Eigen::Matrix<double, 1, 9>>(MtM.data());
        G.block<1, 3>(i, 9) = cam.M.row(0);
        G.block<1, 3>(i, 12) = cam.M.row(1);
        G.block<1, 3>(i, 15) = Mtc.transpose();
      }
      const Eigen::MatrixXd H = Wm.transpose() * G; // #P by 18
      std::vector<Eigen::Matrix3d> Q(s.points.size());
      std::vector<Eigen::Vector3d> r(s.points.size());
      for (std::size_t j = 0; j < s.points.size(); ++j) {
        Q[j] = Eigen::Map<const Eigen::Matrix3d>(H.row(j).segment<9>(0).eval().data());
        r[j] = H.row(j).segment<3>(9).transpose() * s.pixels(j, 0) + H.row(j).segment<3>(12).transpose() * s.pixels(j, 1) -
               H.row(j).segment<3>(15).transpose();
      }
      V_next = s.deformer->deform_local(s.V, Q, r);
    }
    detail = s.deformer->detail_energy(V_next);
  }
  snap.ms.deform = ms_since(phase);
  if (!V_next.allFinite())
    throw SolverError("the deformation gave non-finite positions at iteration " + std::to_string(s.iteration + 1) +
                      "; try a smaller alpha or --no-deform");
  if (stop.stop_requested()) return std::nullopt;

  // 5. Visibility, photo coordinates and Eq. 1 at the new shape.
  phase = Clock::now();
  const Eigen::VectorXd misfit =
      local_camera_energies(W, s.feature_positions(V_next), s.pixels, cameras, s.prior, s.params.tikhonov);
  const double photo = s.mass_fraction.dot(misfit) / (s.prior_scale * s.prior_scale);
  snap.detail_term = detail;
  snap.photo_term = photo;
  snap.energy = (1 - s.params.alpha) * detail + s.params.alpha * photo;

  snap.V = (V_next * s.diag).rowwise() + s.centre.transpose();
  snap.cameras = cameras_to_mesh_units(cameras, s.centre, s.diag);
  snap.global_camera = AffineCamera::unpack(cameras_to_mesh_units(global.packed(), s.centre, s.diag).row(0));
  snap.uv = project_with_cameras(snap.cameras, snap.V);
  VisibilitySettings vis;
  vis.grazing_angle_degrees = s.params.grazing_angle_degrees;
  if (!s.problem.alpha.empty() && s.silhouette.empty())
    s.silhouette = grow_silhouette(s.problem.alpha, s.problem.image_width, s.problem.image_height,
                                   s.silhouette_margin);
  snap.textured = textured_faces(snap.V, mesh.F, snap.cameras, snap.uv, snap.global_camera, s.problem.image_width,
                                 s.problem.image_height, vis, s.silhouette, s.movable);
  snap.normals = vertex_normals(snap.V, mesh.F);
  {
    const Eigen::VectorXd area = face_areas(snap.V, mesh.F);
    const double scale = snap.global_camera.scale();
    snap.stretch.resize(mesh.F.rows());
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      const Eigen::Vector2d a = snap.uv.row(mesh.F(f, 1)) - snap.uv.row(mesh.F(f, 0));
      const Eigen::Vector2d b = snap.uv.row(mesh.F(f, 2)) - snap.uv.row(mesh.F(f, 0));
      const double ratio = 0.5 * std::abs(a.x() * b.y() - a.y() * b.x()) / std::max(1e-30, area(f) * scale * scale);
      snap.stretch[f] = static_cast<float>(0.5 * std::log2(std::max(ratio, 1e-6)));
    }
  }
  snap.ms.visibility = ms_since(phase);
  if (stop.stop_requested()) return std::nullopt;

  // Commit.
  if (fresh) s.field = std::move(*fresh);
  s.V = V_next;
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
  snap.ms.total = ms_since(start);
  return snap;
}

bool Solver::reuse_distances_from(const Solver& other) {
  auto& s = *state_;
  const auto& o = *other.state_;
  if (o.field.empty() || o.problem.mesh.F.rows() != s.problem.mesh.F.rows() || o.V.rows() != s.V.rows() ||
      o.points.size() != s.points.size() || o.problem.mesh.F != s.problem.mesh.F)
    return false;
  for (std::size_t j = 0; j < s.points.size(); ++j)
    if (o.points[j].vertices != s.points[j].vertices || o.points[j].bary != s.points[j].bary) return false;
  s.field.D = o.field.D;
  s.field.lengths = o.field.lengths;
  s.derive_weights(s.field); // this solver's beta and epsilon
  return true;
}

bool Solver::reuse_silhouette_from(const Solver& other) {
  auto& s = *state_;
  const auto& o = *other.state_;
  if (o.silhouette.empty() || o.silhouette_margin != s.silhouette_margin || o.problem.alpha != s.problem.alpha ||
      o.problem.image_width != s.problem.image_width)
    return false;
  s.silhouette = o.silhouette;
  return true;
}

bool Solver::converged() const { return state_->converged; }
int Solver::iteration() const { return state_->iteration; }
const SolverParams& Solver::params() const { return state_->params; }
const Problem& Solver::problem() const { return state_->problem; }
const std::vector<std::string>& Solver::warnings() const { return state_->warnings; }

Eigen::MatrixXd Solver::positions() const {
  return (state_->V * state_->diag).rowwise() + state_->centre.transpose();
}

void Solver::restart_from(const Eigen::MatrixXd& V) {
  auto& s = *state_;
  if (V.rows() != s.V.rows() || V.cols() != 3) throw InputError("restart shape has the wrong number of vertices");
  s.V = (V.rowwise() - s.centre.transpose()) / s.diag;
  s.iteration = 0;
  s.converged = false;
  s.last_energy = std::numeric_limits<double>::quiet_NaN();
}

} // namespace morphotex::core
