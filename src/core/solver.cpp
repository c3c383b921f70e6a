#include "core/solver.h"

#include "core/contour.h"
#include "core/error.h"
#include "core/heat_geodesics.h"
#include "core/nearest_pixel.h"
#include "core/raster.h"
#include "core/shapes.h"
#include "core/visibility.h"
#include "core/operators.h"
#include "core/parallel.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <unistd.h>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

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


/// Per face: 0.5 log2(photo area / (3D area * scale^2)); 0 = no stretch.
std::vector<float> face_stretch(const Snapshot& snap, const Eigen::MatrixXi& F) {
  const Eigen::VectorXd area = face_areas(snap.V, F);
  const double scale = snap.global_camera.scale();
  std::vector<float> stretch(static_cast<std::size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector2d a = snap.uv.row(F(f, 1)) - snap.uv.row(F(f, 0));
    const Eigen::Vector2d b = snap.uv.row(F(f, 2)) - snap.uv.row(F(f, 0));
    const double ratio = 0.5 * std::abs(a.x() * b.y() - a.y() * b.x()) / std::max(1e-30, area(f) * scale * scale);
    stretch[f] = static_cast<float>(0.5 * std::log2(std::max(ratio, 1e-6)));
  }
  return stretch;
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

void check_params(const SolverParams& params) {
  if (!(params.alpha >= 0 && params.alpha <= 1)) throw InputError("alpha must be in [0, 1]");
  check_weight_params(params.beta, params.epsilon);
  if (params.iterations < 1) throw InputError("iterations must be at least 1");
  if (!(params.tolerance >= 0) || !std::isfinite(params.tolerance)) throw InputError("tolerance must be a number >= 0");
  if (!(params.bending >= 0) || !std::isfinite(params.bending)) throw InputError("bending must be a number >= 0");
  if (!(params.grazing_angle_degrees > 0 && params.grazing_angle_degrees <= 90))
    throw InputError("the grazing angle must be in (0, 90] degrees");
  if (!(params.geodesic_tolerance >= 0)) throw InputError("the geodesic tolerance must be >= 0");
  if (!(params.silhouette >= 0 && params.silhouette <= kMaxSilhouette))
    throw InputError("silhouette must be a number in [0, 1e6] (0 turns the outline term off)");
  if (!(params.silhouette_margin == -1 || (params.silhouette_margin >= 0 && params.silhouette_margin <= kMaxSilhouette)))
    throw InputError("the silhouette margin must be a number of pixels in [0, 1e6]");
  if (!(params.silhouette_reach > 0 && params.silhouette_reach <= 1))
    throw InputError("the silhouette reach must be in (0, 1] (a fraction of the photo's diagonal)");
  if (params.silhouette_max_pairs < 1 || params.silhouette_max_pairs > kMaxOutlinePairs)
    throw InputError("the outline term's most pairs per step must be in [1, " + std::to_string(kMaxOutlinePairs) +
                     "], not " + std::to_string(params.silhouette_max_pairs));
}

void check_features(const Problem& problem) {
  const auto& features = problem.features;
  const int nv = problem.mesh.vertex_count();
  if (features.size() < 4)
    throw InputError("need at least 4 features, got " + std::to_string(features.size()));
  if (features.size() > kMaxFeatures)
    throw InputError(std::to_string(features.size()) + " features: at most " + std::to_string(kMaxFeatures) +
                     " are supported (the solver keeps dense #V x #P and #P x #P matrices)");
  // The dense distance, weight and Woodbury matrices, with room for copies
  // (the capacitance matrix is up to 3P x 3P).
  const double count = static_cast<double>(features.size());
  const double bytes = 8.0 * (4.0 * nv * count + 13.0 * count * count);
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

void check_known_outline(const Problem& problem) {
  const int nv = problem.mesh.vertex_count();
  for (std::size_t k = 0; k < problem.known_outline.size(); ++k) {
    const OutlinePair& pair = problem.known_outline[k];
    const std::string name = "outline pair " + std::to_string(k);
    if (pair.vertex < 0 || pair.vertex >= nv)
      throw InputError(name + ": vertex " + std::to_string(pair.vertex) + " is out of range (the mesh has " +
                       std::to_string(nv) + " vertices)");
    if (!pair.pixel.allFinite() || !pair.normal.allFinite()) throw InputError(name + ": NaN or infinite value");
    if (pair.pixel.x() < 0 || pair.pixel.y() < 0 || pair.pixel.x() > problem.image_width ||
        pair.pixel.y() > problem.image_height)
      throw InputError(name + ": pixel (" + std::to_string(pair.pixel.x()) + ", " + std::to_string(pair.pixel.y()) +
                       ") is outside the " + std::to_string(problem.image_width) + "x" +
                       std::to_string(problem.image_height) + " photo");
    if (!(pair.normal.norm() > 1e-12)) throw InputError(name + ": the outline's normal is zero");
  }
}

/// Distances from every feature point and everything derived from them.
/// Immutable once made: a step builds a new one and commits it, so that a
/// cancelled step leaves the committed one untouched.
struct DistanceField {
  std::vector<SurfacePoint> sources; // one column per source
  std::shared_ptr<const Eigen::MatrixXd> D; // #V by #P distances (diagonals), shared by re-weighted fields
  Eigen::MatrixXd W;                 // #V by #P camera weights
  Eigen::MatrixXd shape;             // the (normalised) shape D was computed on
  Eigen::MatrixXd lengths;           // its face edge lengths
  std::uint64_t shape_id = 0;        // which shape (see Solver::State::heat_shape_id)
  double beta = 0, epsilon = 0;      // what W was derived with
  Eigen::Index nearest = 0;          // least total distance to the features (the paper's camera)
  Eigen::VectorXd omega;             // per-feature photo weight of the global-camera deformation
};

/// Steps without a new lowest energy after which the outline pairs are kept
/// as they are: re-found every step, the pairs of a shape that cannot meet
/// the outline everywhere jitter (a few percent of the energy) and the
/// alternation would not settle; fixed, it converges like the features alone.
constexpr int kOutlineSettleSteps = 10;

/// Contour vertices matched to the outline: the silhouette term's data.
struct OutlinePairs {
  std::vector<int> vertex;
  std::vector<Eigen::Vector2d> target, normal;
  std::vector<double> weight;
};

struct Solver::State {
  Problem problem;
  SolverParams params;
  std::uint64_t generation = 0;
  std::vector<std::string> warnings;

  // The shape: fixed for the solver's life.
  Eigen::Vector3d centre;
  double diag = 1;
  Eigen::MatrixXd V0; // normalised rest shape: (V - centre) / diag
  Components components;
  ShapeOperators operators;
  Eigen::VectorXd mass_fraction; // vertex area / total area

  // The features (set_features).
  std::vector<SurfacePoint> points;
  Eigen::MatrixXd pixels; // #P by 2
  Eigen::SparseMatrix<double> selection;
  std::vector<std::uint8_t> movable; // vertex lies in a component with a feature
  std::vector<std::string> component_warnings;
  AffineCamera prior; // all features, equal weights, on the rest shape (normalised units)
  double prior_scale = 1;

  // Caches, each with what invalidates it.
  std::shared_ptr<const std::vector<std::uint8_t>> silhouette; // photo, margin
  double silhouette_margin = 0;                                // in pixels
  std::unique_ptr<HeatGeodesics> heat;                         // linear solver kind; factored on one shape
  std::uint64_t heat_shape_id = 0, next_shape_id = 0;
  std::shared_ptr<DistanceField> field;                        // shape (edge lengths), features, beta/epsilon
  std::unique_ptr<Deformer> deformer;                          // features' components, mode, alpha, bending
  std::shared_ptr<const SubjectOutline> outline;               // photo
  std::vector<Eigen::Vector4i> edges;                          // v0, v1, face, other face (-1: boundary); the mesh
  std::vector<int> neighbours_start, neighbours;               // each vertex's neighbours (CSR); the mesh
  std::vector<std::uint8_t> pulled;                            // vertices the outline term pulled in this solve's steps
  CacheCounters counters;
  mutable std::vector<std::string> all_warnings;

  // The solve.
  Eigen::MatrixXd V; // normalised current shape
  std::vector<Eigen::Matrix3d> rotations; // the deformation's last local step
  int iteration = 0;
  bool answering_edit = false; // the next step is the first after an edit
  bool converged = false;
  double last_energy = std::numeric_limits<double>::quiet_NaN();
  // The outline pairs settle (kOutlineSettleSteps): the best energy so far,
  // the steps since, and once settled the pairs kept.
  double best_energy = std::numeric_limits<double>::infinity();
  int steps_since_best = 0;
  std::optional<OutlinePairs> settled_pairs;
  // With the outline term the global camera keeps the scale of this solve's
  // first fit: a shape shrunk by s seen by a camera grown by 1 / s meets the
  // same pixels, and asap's detail energy, which shrinks with the shape,
  // would slide the two along that way step after step.
  std::optional<double> pinned_camera_scale;

  Eigen::MatrixXd feature_positions(const Eigen::MatrixXd& shape) const { return selection * shape; }

  void restart() {
    answering_edit = true;
    iteration = 0;
    converged = false;
    last_energy = std::numeric_limits<double>::quiet_NaN();
    rotations.clear();
    pulled.clear();
    best_energy = std::numeric_limits<double>::infinity();
    steps_since_best = 0;
    settled_pairs.reset();
    pinned_camera_scale.reset();
  }

  // ---- set-up, each for what it depends on

  /// Takes new features: everything is computed first and committed only when
  /// all of it holds, so that a refused set leaves the solver as it was.
  void adopt_features(std::vector<Feature> features) {
    const Mesh& mesh = problem.mesh;
    const auto P = features.size();
    std::vector<SurfacePoint> new_points;
    Eigen::MatrixXd new_pixels(static_cast<Eigen::Index>(P), 2);
    for (std::size_t j = 0; j < P; ++j) {
      new_points.push_back(features[j].point);
      new_pixels.row(static_cast<Eigen::Index>(j)) = features[j].pixel.transpose();
    }
    std::vector<Eigen::Triplet<double>> sel;
    for (std::size_t j = 0; j < P; ++j)
      for (int k = 0; k < 3; ++k)
        if (new_points[j].bary(k) != 0) sel.emplace_back(j, new_points[j].vertices(k), new_points[j].bary(k));
    Eigen::SparseMatrix<double> new_selection(static_cast<Eigen::Index>(P), mesh.vertex_count());
    new_selection.setFromTriplets(sel.begin(), sel.end());
    AffineCamera new_prior =
        fit_affine_camera(new_selection * V0, new_pixels, Eigen::VectorXd::Ones(static_cast<Eigen::Index>(P)));
    if (!(new_prior.scale() > 0)) throw InputError("the features do not determine a camera (degenerate configuration)");

    std::vector<std::uint8_t> has_feature(components.count, 0);
    for (const auto& p : new_points) has_feature[components.vertex_component[p.vertices(0)]] = 1;
    std::vector<std::uint8_t> now(mesh.vertex_count());
    for (int v = 0; v < mesh.vertex_count(); ++v) now[v] = has_feature[components.vertex_component[v]];
    // Count only components with faces (isolated vertices are not worth a warning).
    std::vector<std::uint8_t> has_face(components.count, 0);
    for (int f = 0; f < mesh.face_count(); ++f) has_face[components.vertex_component[mesh.F(f, 0)]] = 1;
    int without = 0, with_faces = 0;
    for (int c = 0; c < components.count; ++c) {
      with_faces += has_face[c];
      without += has_face[c] && !has_feature[c];
    }
    std::vector<std::string> warnings;
    if (without > 0)
      warnings.push_back(std::to_string(without) + " of " + std::to_string(with_faces) +
                         " mesh components have no feature: they keep their shape and stay untextured");

    // Commit: nothing below throws.
    problem.features = std::move(features);
    points = std::move(new_points);
    pixels = std::move(new_pixels);
    selection = std::move(new_selection);
    if (now != movable) deformer.reset(); // its system fixes the vertices of other components
    movable = std::move(now);
    component_warnings = std::move(warnings);
    prior_scale = new_prior.scale();
    prior = std::move(new_prior);
  }

  void adopt_params(const SolverParams& next) {
    const bool same_deformation = next.deform == params.deform && next.deform_mode == params.deform_mode &&
                                  next.alpha == params.alpha && next.bending == params.bending &&
                                  next.arap_iterations == params.arap_iterations &&
                                  next.linear_solver == params.linear_solver;
    if (!same_deformation) deformer.reset();
    if (next.linear_solver != params.linear_solver || !heat) {
      heat = std::make_unique<HeatGeodesics>(next.linear_solver);
      heat_shape_id = 0; // factored on no shape
    }
    params = next;
    const double margin = params.silhouette_margin >= 0
                              ? params.silhouette_margin
                              : 0.05 * std::hypot(problem.image_width, problem.image_height);
    if (margin != silhouette_margin) silhouette.reset();
    silhouette_margin = margin;
  }

  void require_deformer() {
    if (deformer || !params.deform) return;
    DeformSettings ds;
    ds.mode = params.deform_mode;
    ds.alpha = params.alpha;
    ds.bending = params.bending;
    ds.arap_iterations = params.arap_iterations;
    ds.linear_solver = params.linear_solver;
    deformer = std::make_unique<Deformer>(V0, operators, movable, ds);
    ++counters.deformation_factors;
  }

  // ---- the phases: inputs in, outputs out; only caches are written

  /// The vertex with the least total distance to the features (the paper's global camera), from D.
  void find_nearest(DistanceField& f) const {
    const Eigen::MatrixXd& D = *f.D;
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(D.rows());
    for (Eigen::Index j = 0; j < D.cols(); ++j) // column by column: D is column-major
      sum += D.col(j).unaryExpr([](double d) { return std::isfinite(d) ? d : 1e3; });
    double best = std::numeric_limits<double>::infinity();
    f.nearest = 0;
    for (Eigen::Index i = 0; i < D.rows(); ++i)
      if (movable[i] && sum(i) < best) {
        best = sum(i);
        f.nearest = i;
      }
  }

  /// Camera weights and the feature weights, from D, beta and epsilon.
  void derive_weights(DistanceField& f) const {
    const Eigen::MatrixXd& D = *f.D;
    const double beta = params.beta, eps = params.epsilon;
    f.beta = f.epsilon = std::numeric_limits<double>::quiet_NaN(); // W is not valid for anything until done
    f.W.resize(D.rows(), D.cols());
    parallel_for(static_cast<std::size_t>(D.size()), [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        const double d = D(static_cast<Eigen::Index>(k));
        // exp(beta log d): a fifth faster than pow; d = 0 gives 1 / epsilon, d = inf gives 0.
        const double power = beta == 2.0 ? d * d : std::exp(beta * std::log(d));
        f.W(static_cast<Eigen::Index>(k)) = std::isfinite(d) ? 1.0 / (eps + power) : 0.0;
      }
    }, 1 << 16);
    f.omega = f.W.transpose() * mass_fraction;
    f.beta = beta;
    f.epsilon = eps;
  }

  double edge_length_change() const {
    if (!field) return 0;
    const Eigen::MatrixXd& then = field->lengths;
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

  /// Phase 1: the distance field for the current features, recomputed in full
  /// on the current shape when its edge lengths moved past the tolerance,
  /// else the committed one, completed with columns for new feature points
  /// (on the shape it was computed on) and re-weighted for a new beta/epsilon.
  std::shared_ptr<DistanceField> geodesics(Snapshot& snap, std::stop_token stop) {
    const bool local_mode = params.deform_camera == DeformCamera::Local;
    snap.edge_length_change = edge_length_change();
    // Local mode holds the weights fixed so that the alternation is an exact descent.
    // The first step after an edit keeps the field (completed for new features),
    // so that an edit is answered at once; the next step recomputes if needed.
    const bool full = !field || (!local_mode && !answering_edit && snap.edge_length_change > params.geodesic_tolerance);
    if (full) {
      auto fresh = std::make_shared<DistanceField>();
      heat_shape_id = 0; // a failed or cancelled factorisation leaves no shape behind
      heat->factor(V, problem.mesh.F, components.vertex_component);
      heat_shape_id = ++next_shape_id;
      fresh->shape_id = heat_shape_id;
      fresh->shape = V;
      fresh->sources = points;
      fresh->D = std::make_shared<const Eigen::MatrixXd>(heat->distances(points, stop));
      if (field && field->sources == points) {
        const Eigen::MatrixXd &now = *fresh->D, &then = *field->D;
        double err = 0;
        for (Eigen::Index k = 0; k < now.size(); ++k)
          if (std::isfinite(now(k)) && std::isfinite(then(k))) err = std::max(err, std::abs(now(k) - then(k)));
        snap.distance_error = err;
      }
      fresh->lengths = face_edge_lengths(V, problem.mesh.F);
      find_nearest(*fresh);
      derive_weights(*fresh);
      snap.geodesics_recomputed = true;
      ++counters.distance_fields;
      counters.distance_columns += static_cast<int>(points.size());
      return fresh;
    }
    if (field->sources == points) {
      if (field->beta == params.beta && field->epsilon == params.epsilon) return field;
      if (field.use_count() == 1) {
        // No one else reads the committed field: re-weight it in place, which
        // spares a fresh #V x #P matrix (page faults cost as much as the
        // powers). A cancelled step leaves it weighted for the new beta and
        // epsilon, which is what the next step asks for.
        derive_weights(*field);
        return field;
      }
      auto reweighted = std::make_shared<DistanceField>();
      reweighted->sources = field->sources;
      reweighted->D = field->D; // shared, not copied
      reweighted->shape = field->shape;
      reweighted->lengths = field->lengths;
      reweighted->shape_id = field->shape_id;
      reweighted->nearest = field->nearest;
      derive_weights(*reweighted);
      return reweighted;
    }
    // New features: keep the columns of the points that stayed.
    std::map<SurfacePoint, Eigen::Index, SurfacePointLess> known;
    for (std::size_t k = 0; k < field->sources.size(); ++k) known.emplace(field->sources[k], static_cast<Eigen::Index>(k));
    auto edited = std::make_shared<DistanceField>();
    edited->sources = points;
    edited->shape = field->shape;
    edited->lengths = field->lengths;
    edited->shape_id = field->shape_id;
    auto D = std::make_shared<Eigen::MatrixXd>(V.rows(), static_cast<Eigen::Index>(points.size()));
    std::vector<SurfacePoint> missing;
    std::vector<Eigen::Index> missing_at;
    for (std::size_t j = 0; j < points.size(); ++j) {
      if (auto it = known.find(points[j]); it != known.end()) {
        D->col(static_cast<Eigen::Index>(j)) = field->D->col(it->second);
      } else {
        missing.push_back(points[j]);
        missing_at.push_back(static_cast<Eigen::Index>(j));
      }
    }
    if (!missing.empty()) {
      if (heat_shape_id != field->shape_id) {
        // A cancelled step factored the heat systems on another shape since:
        // factor them again on the field's own, so that all columns agree.
        heat_shape_id = 0;
        heat->factor(field->shape, problem.mesh.F, components.vertex_component);
        heat_shape_id = field->shape_id;
      }
      const Eigen::MatrixXd columns = heat->distances(missing, stop);
      for (std::size_t m = 0; m < missing.size(); ++m) D->col(missing_at[m]) = columns.col(static_cast<Eigen::Index>(m));
      counters.distance_columns += static_cast<int>(missing.size());
    }
    edited->D = std::move(D);
    find_nearest(*edited);
    derive_weights(*edited);
    return edited;
  }

  /// Phase 2: the per-vertex cameras (FlexiStickers) on the current shape.
  Eigen::MatrixXd local_cameras(const DistanceField& f) const {
    Eigen::MatrixXd cameras = fit_local_cameras(f.W, feature_positions(V), pixels, prior, params.tikhonov, V);
    if (!cameras.allFinite())
      throw SolverError("the camera fit gave non-finite values at iteration " + std::to_string(iteration + 1) +
                        " (beta " + std::to_string(params.beta) + ", epsilon " + std::to_string(params.epsilon) +
                        "): the weights 1 / (epsilon + D^beta) span too many orders of magnitude");
    return cameras;
  }

  /// Phase 3: the one camera of the deformation and of visibility (normalised units to pixels).
  AffineCamera global_camera(const Eigen::MatrixXd& cameras, const DistanceField& f) const {
    AffineCamera global;
    if (params.known_camera) {
      // Mesh units to the solver's normalised units: x = centre + diag * x_n.
      global.M = params.known_camera->M * diag;
      global.c = params.known_camera->c + params.known_camera->M * centre;
    } else if (params.global_camera == GlobalCameraChoice::Paper) {
      global = AffineCamera::unpack(cameras.row(f.nearest));
    } else {
      const Eigen::MatrixXd X = feature_positions(V);
      const RobustCameraFit fit = fit_robust_camera(X, pixels, CameraModel::ScaledOrthographic);
      global = fit.camera;
      if (pinned_camera_scale && global.scale() > 0) {
        // The outline term's gauge: its scale as first fitted, the offset refitted (robust weights).
        global.M *= *pinned_camera_scale / global.scale();
        const double total = fit.weights.sum();
        if (total > 0) {
          Eigen::Vector2d c = Eigen::Vector2d::Zero();
          for (Eigen::Index j = 0; j < X.rows(); ++j)
            c += fit.weights(j) * (pixels.row(j).transpose() - global.M * X.row(j).transpose());
          global.c = c / total;
        }
      }
    }
    if (!global.M.allFinite() || !global.c.allFinite())
      throw SolverError("the global camera fit gave non-finite values at iteration " + std::to_string(iteration + 1));
    return global;
  }

  /// Phase 4: the new shape and rotations under the photo term (the current shape without a deformer).
  Deformer::Result deformation(const Eigen::MatrixXd& cameras, const AffineCamera& global, const DistanceField& f,
                               OutlinePairs& pairs, std::stop_token stop) {
    require_deformer();
    if (!deformer) return {V, rotations, 0.0};
    const bool local_mode = params.deform_camera == DeformCamera::Local;
    ConstraintSet photo = local_mode ? local_photo_term(f.W, cameras) : global_photo_term(global, f);
    if (!local_mode && params.silhouette > 0 && (!problem.alpha.empty() || !problem.known_outline.empty())) {
      pairs = settled_pairs ? *settled_pairs : outline_pairs(global, f);
      for (std::size_t k = 0; k < pairs.vertex.size(); ++k) {
        ProjectionConstraint c;
        c.point = SurfacePoint::at_vertex(pairs.vertex[k]);
        c.camera = global;
        c.target = pairs.target[k];
        c.weight = pairs.weight[k] * pairs.normal[k] * pairs.normal[k].transpose(); // across the outline only
        photo.add(c);
      }
    }
    throw_if_cancelled(stop);
    Deformer::Result result = deformer->deform(V, rotations, photo, stop);
    if (!result.V.allFinite())
      throw SolverError("the deformation gave non-finite positions at iteration " + std::to_string(iteration + 1) +
                        "; try a smaller alpha or --no-deform");
    return result;
  }

  /// Phase 5: Eq. 1 at the new shape, photo coordinates, visibility, and the
  /// snapshot's shape, cameras, normals and stretch in mesh units. Returns the
  /// grown silhouette (made at the first step, kept after).
  std::shared_ptr<const std::vector<std::uint8_t>> visibility(const Deformer::Result& deformed,
                                                              const Eigen::MatrixXd& cameras,
                                                              const AffineCamera& global, const DistanceField& f,
                                                              const OutlinePairs& pairs, Snapshot& snap,
                                                              std::stop_token stop) const {
    const Mesh& mesh = problem.mesh;
    const Eigen::VectorXd misfit =
        local_camera_energies(f.W, feature_positions(deformed.V), pixels, cameras, prior, params.tikhonov);
    const double photo = mass_fraction.dot(misfit) / (prior_scale * prior_scale);
    snap.detail_term = deformed.detail;
    snap.photo_term = photo;
    // The outline pairs are re-found every step (an ICP-style correspondence): the term is measured on this step's.
    snap.silhouette_term = outline_energy(pairs, global, deformed.V);
    snap.silhouette_pairs = static_cast<int>(pairs.vertex.size());
    snap.energy = (1 - params.alpha) * deformed.detail + params.alpha * (photo + snap.silhouette_term);

    snap.V = (deformed.V * diag).rowwise() + centre.transpose();
    snap.cameras = cameras_to_mesh_units(cameras, centre, diag);
    snap.global_camera = AffineCamera::unpack(cameras_to_mesh_units(global.packed(), centre, diag).row(0));
    snap.uv = project_with_cameras(snap.cameras, snap.V);
    throw_if_cancelled(stop);
    VisibilitySettings vis;
    vis.grazing_angle_degrees = params.grazing_angle_degrees;
    std::shared_ptr<const std::vector<std::uint8_t>> grown = silhouette;
    if (!problem.alpha.empty() && !grown)
      grown = std::make_shared<const std::vector<std::uint8_t>>(
          grow_silhouette(problem.alpha, problem.image_width, problem.image_height, silhouette_margin));
    static const std::vector<std::uint8_t> no_silhouette;
    snap.textured = textured_faces(snap.V, mesh.F, snap.cameras, snap.uv, snap.global_camera, problem.image_width,
                                   problem.image_height, vis, grown ? *grown : no_silhouette, movable);
    throw_if_cancelled(stop);
    snap.normals = vertex_normals(snap.V, mesh.F);
    snap.stretch = face_stretch(snap, mesh.F);
    return grown;
  }

  /// The silhouette term's pairs on the current shape: the contour under the
  /// global camera (edges between a face turned towards it and one turned
  /// away, and boundary edges), the vertices of it that the camera sees
  /// (a depth buffer) and that make its outline (no other part just beyond
  /// them: an inner contour has no counterpart in the photo's outline),
  /// each matched to the nearest outline pixel of the
  /// subject and pulled across the outline's tangent there (point to line).
  /// Pairs farther apart than the reach are outliers and left out.
  OutlinePairs outline_pairs(const AffineCamera& global, const DistanceField& f) {
    if (!problem.known_outline.empty()) return weighted(known_outline_pairs(), global, f);
    if (!outline)
      outline = std::make_shared<const SubjectOutline>(
          SubjectOutline::build(problem.alpha, problem.image_width, problem.image_height));
    const int W = problem.image_width, H = problem.image_height;
    const double reach = params.silhouette_reach * std::hypot(W, H);
    OutlinePairs pairs;
    const Eigen::MatrixXd normals = vertex_normals(V, problem.mesh.F);
    // Hidden contour vertices are never pulled.
    for (int i : outline_contour_vertices(problem.mesh.F, edges, V, normals, global, W, H)) {
      if (!movable[i]) continue;
      const Eigen::Vector2d p = global.project(V.row(i).transpose());
      // The rim's outward direction in the photo is its normal's projection.
      const auto target = outline_target(*outline, problem.alpha, p, global.M * normals.row(i).transpose(), reach);
      if (!target) continue;
      pairs.vertex.push_back(static_cast<int>(i));
      pairs.target.push_back(target->pixel);
      pairs.normal.push_back(target->normal);
    }
    // At most silhouette_max_pairs, spread along the contour (farthest points in
    // the photo): each new contour vertex costs the deformation one
    // back-substitution and one row of its capacitance matrix.
    std::vector<int> rim = pairs.vertex;
    std::sort(rim.begin(), rim.end());
    const auto max_pairs = static_cast<std::size_t>(params.silhouette_max_pairs);
    if (pairs.vertex.size() > max_pairs) {
      Eigen::MatrixXd at(static_cast<Eigen::Index>(pairs.vertex.size()), 3);
      for (std::size_t k = 0; k < pairs.vertex.size(); ++k) at.row(k) << pairs.target[k].transpose(), 0.0;
      std::vector<int> all(pairs.vertex.size());
      for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
      OutlinePairs kept;
      for (int k : farthest_point_samples(at, all, params.silhouette_max_pairs)) {
        kept.vertex.push_back(pairs.vertex[k]);
        kept.target.push_back(pairs.target[k]);
        kept.normal.push_back(pairs.normal[k]);
      }
      pairs = std::move(kept);
    }
    carry_on_known_columns(pairs, rim, global);
    return weighted(std::move(pairs), global, f);
  }

  /// The problem's known outline pairs, the movable ones.
  OutlinePairs known_outline_pairs() const {
    OutlinePairs pairs;
    for (const OutlinePair& known : problem.known_outline) {
      if (!movable[known.vertex]) continue;
      pairs.vertex.push_back(known.vertex);
      pairs.target.push_back(known.pixel);
      pairs.normal.push_back(known.normal.normalized());
    }
    return pairs;
  }

  /// Together as strong as all features at silhouette = 1, in the camera's frame (pixels over its scale).
  OutlinePairs weighted(OutlinePairs pairs, const AffineCamera& global, const DistanceField& f) const {
    const double scale = std::max(global.scale(), 1e-300);
    const double each = pairs.vertex.empty() ? 0.0
                                             : params.silhouette * f.omega.sum() /
                                                   (static_cast<double>(pairs.vertex.size()) * scale * scale);
    pairs.weight.assign(pairs.vertex.size(), each);
    return pairs;
  }

  /// A pair whose contour vertex this solve has not pulled yet (the
  /// deformation has no column for it: one back-substitution) is carried
  /// instead by a neighbour that it has pulled, across the same line by the
  /// same amount: as the contour moves a ring at a time, most pairs then
  /// cost nothing new. Only this solve's own steps count, so that a solver
  /// that lived through edits gives a fresh one's result.
  /// \param rim the contour vertices that had a target this step, sorted: a
  /// carrier is one of them (one inside the rim, pulled past it, would fold
  /// the faces between them in the photo).
  void carry_on_known_columns(OutlinePairs& pairs, const std::vector<int>& rim, const AffineCamera& global) {
    const auto was_pulled = [&](int v) { return static_cast<std::size_t>(v) < pulled.size() && pulled[v]; };
    if (neighbours_start.empty()) {
      std::vector<std::vector<int>> ring(static_cast<std::size_t>(V.rows()));
      for (const auto& e : edges) ring[e(0)].push_back(e(1)), ring[e(1)].push_back(e(0));
      neighbours_start.assign(1, 0);
      for (const auto& r : ring) {
        neighbours.insert(neighbours.end(), r.begin(), r.end());
        neighbours_start.push_back(static_cast<int>(neighbours.size()));
      }
    }
    std::vector<int> taken = pairs.vertex;
    std::sort(taken.begin(), taken.end());
    for (std::size_t k = 0; k < pairs.vertex.size(); ++k) {
      const int i = pairs.vertex[k];
      if (was_pulled(i)) continue;
      const Eigen::Vector2d at = global.project(V.row(i).transpose());
      int carrier = -1;
      double nearest = std::numeric_limits<double>::infinity();
      const auto consider = [&](int j) {
        if (!movable[j] || std::binary_search(taken.begin(), taken.end(), j)) return;
        if (!was_pulled(j) || !std::binary_search(rim.begin(), rim.end(), j)) return;
        const double d = (global.project(V.row(j).transpose()) - at).squaredNorm();
        if (d < nearest) nearest = d, carrier = j;
      };
      for (int n = neighbours_start[i]; n < neighbours_start[i + 1]; ++n) consider(neighbours[n]);
      if (carrier < 0) continue;
      const double across = pairs.normal[k].dot(pairs.target[k] - at);
      pairs.vertex[k] = carrier;
      pairs.target[k] = global.project(V.row(carrier).transpose()) + across * pairs.normal[k];
      taken.insert(std::upper_bound(taken.begin(), taken.end(), carrier), carrier);
    }
  }

  /// The silhouette term of `pairs` at the shape V (normalised units).
  static double outline_energy(const OutlinePairs& pairs, const AffineCamera& global, const Eigen::MatrixXd& shape) {
    double e = 0;
    for (std::size_t k = 0; k < pairs.vertex.size(); ++k) {
      const double r = pairs.normal[k].dot(global.project(shape.row(pairs.vertex[k]).transpose()) - pairs.target[k]);
      e += pairs.weight[k] * r * r;
    }
    return e;
  }

  /// Phase 4's photo term under the one global camera: feature j pulled onto
  /// its pixel's ray with weight omega_j (M M^T)^-1, i.e. its residual measured
  /// in the camera's own frame (pixels over the camera's singular values).
  ConstraintSet global_photo_term(const AffineCamera& camera, const DistanceField& f) const {
    const Eigen::Matrix2d gram = camera.M * camera.M.transpose();
    const Eigen::Matrix2d frame_metric =
        gram.determinant() > 1e-24 * gram.squaredNorm() ? Eigen::Matrix2d(gram.inverse()) : Eigen::Matrix2d::Identity();
    ConstraintSet set;
    for (std::size_t j = 0; j < points.size(); ++j) {
      ProjectionConstraint c;
      c.point = points[j];
      c.camera = camera;
      c.target = pixels.row(static_cast<Eigen::Index>(j)).transpose();
      c.weight = f.omega(static_cast<Eigen::Index>(j)) * frame_metric;
      set.add(c);
    }
    return set;
  }

  /// Phase 4's photo term under every vertex's own camera (exact block
  /// coordinate descent of Eq. 1): feature j's quadratic sum_i w'_ij
  /// ||M_i x_j + c_i - p_j||^2 with w' = m_i w_ij / s0^2, i.e.
  /// Q_j = sum_i w'_ij M_i^T M_i and r_j = sum_i w'_ij M_i^T (p_j - c_i).
  ConstraintSet local_photo_term(const Eigen::MatrixXd& W, const Eigen::MatrixXd& cameras) const {
    const Eigen::MatrixXd Wm = (mass_fraction.asDiagonal() * W) / (prior_scale * prior_scale);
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
    ConstraintSet set;
    for (std::size_t j = 0; j < points.size(); ++j) {
      const auto row = H.row(static_cast<Eigen::Index>(j));
      const Eigen::Matrix3d Q = Eigen::Map<const Eigen::Matrix3d>(row.segment<9>(0).eval().data());
      const Eigen::Vector3d r = row.segment<3>(9).transpose() * pixels(j, 0) +
                                row.segment<3>(12).transpose() * pixels(j, 1) - row.segment<3>(15).transpose();
      set.add_quadratic(points[j], Q, r);
    }
    return set;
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
  std::vector<Feature> features = std::move(problem.features);
  s.problem = std::move(problem);
  s.generation = generation;
  const Mesh& mesh = s.problem.mesh;

  s.centre = 0.5 * (mesh.V.colwise().maxCoeff() + mesh.V.colwise().minCoeff()).transpose();
  s.diag = std::max(1e-300, bounding_box_diagonal(mesh.V));
  s.V0 = (mesh.V.rowwise() - s.centre.transpose()) / s.diag;
  s.V = s.V0;
  s.operators = ShapeOperators::build(s.V0, mesh.F);
  s.mass_fraction = s.operators.mass / s.operators.mass.sum();
  s.components = connected_components(mesh);
  s.edges = edge_faces(mesh.F);
  if (s.operators.clamped_faces > 0)
    s.warnings.push_back(std::to_string(s.operators.clamped_faces) +
                         " degenerate or sliver faces: their cotangent weights were clamped");
  {
    // Vertices of no face: pinned where they are (every system gives them an
    // identity row) and kept in the result's order, named so they can be found.
    std::vector<std::uint8_t> used(static_cast<std::size_t>(mesh.vertex_count()), 0);
    for (Eigen::Index k = 0; k < mesh.F.size(); ++k) used[static_cast<std::size_t>(mesh.F.data()[k])] = 1;
    std::string names;
    int isolated = 0;
    for (int v = 0; v < mesh.vertex_count(); ++v)
      if (!used[static_cast<std::size_t>(v)] && ++isolated <= 5) names += (names.empty() ? "" : ", ") + std::to_string(v);
    if (isolated > 0)
      s.warnings.push_back(std::to_string(isolated) + (isolated == 1 ? " vertex belongs" : " vertices belong") +
                           " to no face (vertex " + names + (isolated > 5 ? ", ..." : "") +
                           "): kept where it is, untextured");
  }
  s.params = params;
  s.adopt_params(params);
  s.adopt_features(std::move(features));
}

StepStats StepStats::of(const Snapshot& snap) {
  StepStats r;
  r.iteration = snap.iteration;
  r.energy = snap.energy;
  r.detail_term = snap.detail_term;
  r.photo_term = snap.photo_term;
  r.silhouette_term = snap.silhouette_term;
  r.silhouette_pairs = snap.silhouette_pairs;
  r.ms = snap.ms;
  r.geodesics_recomputed = snap.geodesics_recomputed;
  r.edge_length_change = snap.edge_length_change;
  r.distance_error = snap.distance_error;
  return r;
}

Solver::~Solver() = default;

void Solver::set_features(std::vector<Feature> features) {
  auto& s = *state_;
  Problem probe; // the checks read the mesh and the photo size
  probe.image_width = s.problem.image_width;
  probe.image_height = s.problem.image_height;
  probe.features = features;
  probe.mesh.V = s.problem.mesh.V;
  probe.mesh.F.resize(0, 3);
  check_features(probe);
  s.adopt_features(std::move(features));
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
  Problem probe;
  probe.image_width = width;
  probe.image_height = height;
  probe.features = features;
  probe.mesh.V = s.problem.mesh.V;
  probe.mesh.F.resize(0, 3);
  check_features(probe);
  if (!alpha.empty() && alpha.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    throw InputError("the photo's alpha has " + std::to_string(alpha.size()) + " values, not " +
                     std::to_string(width) + " x " + std::to_string(height));
  const bool same = width == s.problem.image_width && height == s.problem.image_height && alpha == s.problem.alpha;
  s.adopt_features(std::move(features)); // first: it may refuse them, and then nothing changed
  s.problem.alpha_from_mask = alpha_from_mask;
  s.problem.image_width = width;
  s.problem.image_height = height;
  s.problem.alpha = std::move(alpha);
  if (!same) {
    s.problem.known_outline.clear(); // its pixels are the old photo's
    s.silhouette.reset();
    s.outline.reset();
    s.silhouette_margin = -1; // a default margin follows the photo's size
    s.adopt_params(s.params);
  }
  s.restart();
}

void Solver::set_generation(std::uint64_t generation) { state_->generation = generation; }

std::optional<Snapshot> Solver::step(std::stop_token stop, const PhaseObserver& after_phase) {
  limit_blas_threads(); // the step may run on another thread than the constructor
  auto& s = *state_;
  const auto start = Clock::now();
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
    const std::shared_ptr<DistanceField> field = s.geodesics(snap, stop);
    finish(Phase::Geodesics, snap.ms.geodesic);
    const Eigen::MatrixXd cameras = s.local_cameras(*field);
    finish(Phase::Cameras, snap.ms.cameras);
    const AffineCamera global = s.global_camera(cameras, *field);
    finish(Phase::GlobalCamera, snap.ms.cameras);
    OutlinePairs outline;
    Deformer::Result deformed = s.deformation(cameras, global, *field, outline, stop);
    finish(Phase::Deformation, snap.ms.deform);
    std::shared_ptr<const std::vector<std::uint8_t>> silhouette =
        s.visibility(deformed, cameras, global, *field, outline, snap, stop);
    finish(Phase::Visibility, snap.ms.visibility);

    // Commit: nothing above changed the solve's state.
    s.field = field;
    s.silhouette = std::move(silhouette);
    s.V = std::move(deformed.V);
    s.rotations = std::move(deformed.rotations);
    s.pulled.resize(static_cast<std::size_t>(s.V.rows()), 0);
    for (int v : outline.vertex) s.pulled[v] = 1;
    if (!outline.vertex.empty() && !s.pinned_camera_scale && !s.params.known_camera &&
        s.params.global_camera == GlobalCameraChoice::Robust)
      s.pinned_camera_scale = global.scale();
    if (!outline.vertex.empty() && !s.settled_pairs) {
      if (snap.energy < s.best_energy * (1 - s.params.tolerance)) {
        s.best_energy = snap.energy;
        s.steps_since_best = 0;
      } else if (++s.steps_since_best >= kOutlineSettleSteps) {
        s.settled_pairs = std::move(outline);
      }
    }
    s.answering_edit = false;
  } catch (const Cancelled&) {
    return std::nullopt;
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
  snap.ms.total = ms_since(start);
  return snap;
}

bool Solver::converged() const { return state_->converged; }
int Solver::iteration() const { return state_->iteration; }
const SolverParams& Solver::params() const { return state_->params; }
const Problem& Solver::problem() const { return state_->problem; }
Solver::CacheCounters Solver::cache_counters() const { return state_->counters; }

const std::vector<std::string>& Solver::warnings() const {
  auto& s = *state_;
  s.all_warnings = s.warnings;
  s.all_warnings.insert(s.all_warnings.end(), s.component_warnings.begin(), s.component_warnings.end());
  if (!s.problem.alpha.empty() &&
      std::all_of(s.problem.alpha.begin(), s.problem.alpha.end(), [](std::uint8_t a) { return a < 128; }))
    s.all_warnings.push_back(s.problem.alpha_from_mask
                                 ? "the scene's mask covers no pixel of the photo: it shows no subject, so no face is "
                                   "textured"
                                 : "the photo's alpha channel is transparent everywhere: it shows no subject, so no "
                                   "face is textured");
  return s.all_warnings;
}

Eigen::MatrixXd Solver::positions() const {
  return (state_->V * state_->diag).rowwise() + state_->centre.transpose();
}

void Solver::restart_from(const Eigen::MatrixXd& V) {
  auto& s = *state_;
  if (V.rows() != s.V.rows() || V.cols() != 3) throw InputError("restart shape has the wrong number of vertices");
  s.V = (V.rowwise() - s.centre.transpose()) / s.diag;
  s.restart();
  s.answering_edit = false; // another shape: its distances are due as the tolerance says
}

} // namespace morphotex::core
