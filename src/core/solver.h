#pragma once

#include "core/cameras.h"
#include "core/deformation.h"
#include "core/draw_arrays.h"
#include "core/mesh.h"
#include "core/surface_point.h"
#include "core/visibility.h"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

namespace morphotex::core {

/// A mesh point and the photo pixel it must project onto (x right, y down,
/// the top-left pixel's centre at (0.5, 0.5)).
struct Feature {
  SurfacePoint point;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

/// A contour vertex and the line of the photo's outline it belongs on: held
/// across the line through `pixel` with unit normal `normal`, free along it.
struct OutlinePair {
  int vertex = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
};

/// What the solver knows of one photo: its size, its features, and optionally
/// its subject's silhouette and outline pairs known in advance.
struct Photo {
  int image_width = 0;
  int image_height = 0;
  std::vector<Feature> features;
  std::vector<std::uint8_t> alpha; ///< optional, row-major width x height: the subject's silhouette
  /// Where `alpha` comes from, for messages: the photo's own alpha channel, or a mask.
  bool alpha_from_mask = false;
  /// Optional: the outline term's pairs known in advance (another tool's
  /// contour matching, a benchmark's ground truth), used every step instead
  /// of the term's own search on the alpha. Weighted by params.outline;
  /// dropped by Solver::set_photo with another photo (its pixels are the old one's).
  std::vector<OutlinePair> known_outline;
};

/// The most photos one solve takes.
inline constexpr int kMaxPhotos = 16;

/// What the solver works on: no files, no pixels beyond the optional alpha
/// silhouettes. Photo 0 is the problem itself (the single-photo form every
/// caller knows); further photos of the same subject follow in `more_photos`.
struct Problem : Photo {
  Mesh mesh;
  std::vector<Photo> more_photos;

  [[nodiscard]] int photo_count() const { return 1 + static_cast<int>(more_photos.size()); }
  [[nodiscard]] const Photo& photo(int k) const { return k == 0 ? *this : more_photos[static_cast<std::size_t>(k - 1)]; }
  [[nodiscard]] Photo& photo(int k) { return k == 0 ? *this : more_photos[static_cast<std::size_t>(k - 1)]; }
};

enum class DeformCamera {
  Global, ///< the projection term uses the one global camera (decoupled, factored once)
  Local   ///< every vertex's own camera: exact block-coordinate descent of Eq. 1
};

enum class GlobalCameraChoice {
  Robust, ///< one scaled-orthographic camera fitted to all features by IRLS
  Paper   ///< the local camera of the vertex with the least total geodesic distance to the features
};

/// The settings of one photo's term: its camera weights, its cameras, what
/// of it textures, and its outline term.
struct PhotoParams {
  double beta = 2.0;     ///< exponent of the geodesic distance in the camera weights
  double epsilon = 0.01; ///< regulariser of the camera weights, in bounding-box diagonals^beta
  GlobalCameraChoice global_camera = GlobalCameraChoice::Robust;
  double tikhonov = 1e-4;          ///< pull of each local camera towards the all-feature camera
  double grazing_angle_degrees = 80.0;
  /// Pixels around the photo's subject (its alpha silhouette) that still give
  /// texture, so that a shape slightly wider than the subject is not left grey
  /// at its outline; negative: 5 % of the photo's diagonal.
  double silhouette_margin = -1;
  /// A known global camera (mesh units to pixels), for instance from a
  /// calibration; when set it replaces the fitted one.
  std::optional<AffineCamera> known_camera;
  /// Weight of the outline term (0: off): the mesh's visible contour under the
  /// global camera is pulled onto the photo subject's outline (its alpha
  /// silhouette), relative to all features together (1: as much as they).
  /// Used by the global-camera deformation; ignored without an alpha channel
  /// (or a mask) and by `deform_camera = Local`. On by default: with a photo
  /// whose subject is cut out, the outline is the cheapest strong evidence of
  /// the shape (docs/accuracy.md).
  double outline = 1;
  /// Outline pairs farther apart than this fraction of the photo's diagonal are ignored (outliers).
  double outline_reach = 0.05;
  /// The most contour vertices the outline term pulls per step, spread along
  /// the contour. Each new one costs the deformation one back-substitution
  /// and a row of its capacitance matrix: on the ground-truth table 256 fit
  /// closer than 64 with many features (docs/accuracy.md), at about +40 % per
  /// step on a 7.5k-vertex mesh. A problem's known outline is never capped.
  int outline_max_pairs = 64;
  /// How much the photo pulls the shape, 0 to 1: 0 fits its cameras and
  /// textures with it only. A mirrored photo takes 0 (io::update_mirrors):
  /// it shows the subject's pose mirrored, which contradicts the photo it
  /// mirrors wherever the subject does not stand symmetrically.
  double shape_weight = 1;
};

/// The solve-wide settings, with photo 0's as the base; photo k > 0 takes
/// more_photos[k - 1] where given, photo 0's otherwise.
struct SolverParams : PhotoParams {
  double alpha = 0.5;    ///< photo term weight in Eq. 1; 0 keeps the shape (texture only)
  int iterations = 20;
  double tolerance = 1e-3; ///< stop when |E_k - E_k-1| / E_k-1 falls below this
  bool deform = true;
  /// Asap by default: on the ground-truth poses of docs/accuracy.md and on every demo it fits
  /// closer than Arap (parts may grow and shrink); Arap stays for shapes that must keep their size.
  DeformMode deform_mode = DeformMode::Asap;
  DeformCamera deform_camera = DeformCamera::Global;
  double bending = 0.01;           ///< bending stiffness (see DeformSettings::bending)
  int arap_iterations = 2;         ///< local/global rounds per alternation step
  double geodesic_tolerance = 0.02; ///< recompute distances when mean relative edge-length change exceeds this
  /// The sparse solver behind the heat method and the deformation.
  LinearSolverKind linear_solver = LinearSolverKind::Cholmod;
  /// Settings of photos 1, 2, ... (fewer than the photos: the rest take photo 0's).
  std::vector<PhotoParams> more_photos;

  [[nodiscard]] const PhotoParams& photo(int k) const {
    return k == 0 || static_cast<std::size_t>(k) > more_photos.size() ? *this
                                                                        : more_photos[static_cast<std::size_t>(k - 1)];
  }
};

/// The smallest epsilon: the camera weights 1 / (epsilon + D^beta) then span
/// at most 12 orders of magnitude, what a double's normal equations can resolve.
inline constexpr double kMinEpsilon = 1e-12;
/// The largest beta: beyond it every weight is 1 / epsilon or 0.
inline constexpr double kMaxBeta = 16;

/// The most outline pairs a step may pull (outline_max_pairs).
inline constexpr int kMaxOutlinePairs = 4096;
/// The largest outline weight (and margin in pixels) taken: far past any that
/// changes a result, short of the overflow that bigger ones cause.
inline constexpr double kMaxSilhouette = 1e6;

/// The most features a scene may have.
inline constexpr std::size_t kMaxFeatures = 10000;

/// \throw InputError when beta or epsilon are out of range, saying why
void check_weight_params(double beta, double epsilon);

/// The phases of one alternation step, in order.
enum class Phase { Geodesics, Cameras, GlobalCamera, Deformation, Visibility };
[[nodiscard]] const char* to_string(Phase phase);

struct PhaseTimes {
  double geodesic = 0, cameras = 0, deform = 0, visibility = 0, total = 0; ///< milliseconds
  /// Part of `deform`: building every photo's constraints, which is the
  /// outline term's search (its contour, depth buffer and matching) and next to nothing for the features.
  double constraints = 0;
};

/// What one photo's term made of a step: its cameras and what it textures.
struct PhotoView {
  Eigen::MatrixXd cameras;     ///< #V by 8 packed per-vertex cameras, mesh units to pixels
  Eigen::MatrixXd uv;          ///< #V by 2 photo coordinates in pixels: M_i v_i + c_i
  std::vector<float> stretch;  ///< #F: 0.5 log2(photo area / (3D area * scale^2)); 0 = no stretch
  std::vector<std::uint8_t> textured; ///< #F: 1 where the face gets this photo
  AffineCamera global_camera;  ///< mesh units to pixels
  double photo_term = 0;       ///< this photo's features at the new shape
  double outline_term = 0;  ///< its outline term at the new shape (0 when off)
  int outline_pairs = 0;    ///< contour vertices pulled onto its outline
};

/// Everything one alternation step produced, by value: safe to hand to another thread.
/// Photo 0's view is the snapshot's own fields (cameras, uv, textured, ...);
/// further photos' are in more_photos.
struct Snapshot {
  int iteration = 0;           ///< 1 for the first step
  std::uint64_t generation = 0; ///< identifies the solve (changes when the problem or parameters change)
  Eigen::MatrixXd V;           ///< #V by 3 positions in the mesh's own units
  Eigen::MatrixXd cameras;     ///< #V by 8 packed per-vertex cameras, mesh units to pixels
  Eigen::MatrixXd uv;          ///< #V by 2 photo coordinates in pixels: M_i v_i + c_i
  Eigen::MatrixXd normals;     ///< #V by 3 unit vertex normals of V (area-weighted)
  std::vector<float> stretch;  ///< #F: 0.5 log2(photo area / (3D area * scale^2)); 0 = no stretch
  std::vector<std::uint8_t> textured; ///< #F: 1 where the face gets the photo
  /// The outline of the textured region on the photo (core::textured_region_outline):
  /// made for the viewer by its worker thread, empty from Solver::step.
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> textured_outline;
  /// V, normals, cameras, textured and stretch as the viewer uploads them: also
  /// made by its worker thread, empty from Solver::step.
  DrawArrays draw;
  AffineCamera global_camera;  ///< mesh units to pixels
  /// Eq. 1 and its terms; photo_term and outline_term sum over all photos,
  /// each weighted by how much it pulls the shape (PhotoParams::shape_weight).
  double energy = 0, detail_term = 0, photo_term = 0;
  double outline_term = 0;    ///< the outline term at the new shape (0 when off), in the photo term's units
  int outline_pairs = 0;      ///< contour vertices pulled onto the outline (all photos)
  PhaseTimes ms;
  bool converged = false;
  bool geodesics_recomputed = false;
  double edge_length_change = 0; ///< mean relative edge-length change since distances were computed
  double distance_error = -1;    ///< when recomputed: max change of a distance, in diagonals (-1: not measured)
  std::vector<PhotoView> more_photos; ///< photos 1, 2, ...
  /// Photo 0's share of photo_term, outline_term and outline_pairs.
  double first_photo_term = 0, first_outline_term = 0;
  int first_outline_pairs = 0;
  /// The rigid motion taken out of the shape and into every camera: the
  /// shape and fitted global cameras share it (a turned shape under a turned
  /// camera looks the same), so the result is put where the input sat, the
  /// best mass-weighted rigid fit of the vertices that move to their input
  /// positions. V = R V_solved + t there; photo coordinates, terms and errors
  /// are as they were. The identity where a photo's camera is known (it fixes
  /// the frame) and without deformation.
  Eigen::Matrix3d frame_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d frame_shift = Eigen::Vector3d::Zero();
  /// Why the shape does not follow the photos fully (their pairs nearly on
  /// one line: PhotoTerm::held), or empty; the status bar says it.
  std::string shape_held;
  /// Solver::warnings() as of this step: problems survived (clamped slivers, a raised anchor, ...).
  std::vector<std::string> warnings;
  /// #F: the photo that textures each face (-1: none), the best-seen of those that texture it.
  std::vector<std::int8_t> face_photo;
  /// face_photo, or for a solve of one photo (which leaves it empty) 0 where `textured`, -1 elsewhere.
  [[nodiscard]] std::vector<std::int8_t> faces_by_photo() const {
    if (photo_count() > 1 && face_photo.size() == textured.size()) return face_photo;
    std::vector<std::int8_t> out(textured.size());
    for (std::size_t f = 0; f < out.size(); ++f) out[f] = textured[f] ? 0 : -1;
    return out;
  }

  [[nodiscard]] int photo_count() const { return 1 + static_cast<int>(more_photos.size()); }
  /// Photo k's view (k = 0: a copy of the snapshot's own fields).
  [[nodiscard]] PhotoView photo(int k) const;
  /// Photo k's global camera and photo coordinates, without copying its view.
  [[nodiscard]] const AffineCamera& global_camera_of(int k) const {
    return k == 0 ? global_camera : more_photos[static_cast<std::size_t>(k - 1)].global_camera;
  }
  [[nodiscard]] const Eigen::MatrixXd& uv_of(int k) const {
    return k == 0 ? uv : more_photos[static_cast<std::size_t>(k - 1)].uv;
  }
};

/// The numbers of one step without its arrays: what a report lists per iteration.
struct StepStats {
  int iteration = 0;
  double energy = 0, detail_term = 0, photo_term = 0, outline_term = 0;
  int outline_pairs = 0;
  PhaseTimes ms;
  bool geodesics_recomputed = false;
  double edge_length_change = 0;
  double distance_error = -1;

  [[nodiscard]] static StepStats of(const Snapshot& snap);
};

/// The alternating least-squares solver of "Texturing and Deforming Meshes with
/// Casual Images" (Shen, Wang, Chen & Chen). Each step runs five phases:
/// geodesic distances, local cameras (FlexiStickers), the global camera, the
/// deformation, then visibility and Eq. 1 (docs/architecture.md).
///
/// The solver lives through edits: set_features, set_params and set_photo
/// start a new solve from the current shape and drop only what the edit
/// invalidates (distances of points that stayed are kept, the deformation's
/// factor survives a feature edit, the weights are re-derived for a new beta).
/// Not thread-safe: one thread drives it.
class Solver {
public:
  /// \throw InputError for a bad mesh or features (the message names them)
  Solver(Problem problem, const SolverParams& params, std::uint64_t generation = 0);
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  /// Called after each phase of a step that was not cancelled (tests cancel from it).
  using PhaseObserver = std::function<void(Phase)>;

  /// One alternation step. Returns nothing, and changes nothing, when stop is
  /// requested: every phase works on copies and the step commits at its end;
  /// long phases check stop inside (blocks of distance columns, ARAP rounds).
  [[nodiscard]] std::optional<Snapshot> step(std::stop_token stop = {}, const PhaseObserver& after_phase = {});

  /// New features on the same mesh. \throw InputError (and keeps the old ones) when they are bad
  void set_features(std::vector<Feature> features);
  /// New parameters. \throw InputError (and keeps the old ones) when they are out of range
  void set_params(const SolverParams& params);
  /// A new photo (its size and alpha silhouette) with its features, whose
  /// pixels are in its frame. \throw InputError (and keeps the old ones) when they do not fit
  void set_photo(int width, int height, std::vector<std::uint8_t> alpha, std::vector<Feature> features,
                 bool alpha_from_mask = false);
  /// New features for photo k (0: set_features). \throw InputError (and keeps the old ones) when they are bad
  void set_photo_features(int k, std::vector<Feature> features);
  /// The generation the next snapshots carry.
  void set_generation(std::uint64_t generation);

  [[nodiscard]] bool converged() const;
  [[nodiscard]] int iteration() const;
  [[nodiscard]] const SolverParams& params() const;
  [[nodiscard]] const Problem& problem() const;
  /// Problems that were survived (clamped sliver faces, components without features).
  [[nodiscard]] const std::vector<std::string>& warnings() const;
  /// Current shape in mesh units, as the solve holds it: before the rigid
  /// motion that a snapshot takes out into its cameras (Snapshot::frame_rotation).
  [[nodiscard]] Eigen::MatrixXd positions() const;
  /// Restarts from `V` (mesh units, same vertex count), keeping the features and parameters.
  void restart_from(const Eigen::MatrixXd& V);

  /// What the caches hold (for tests and the benchmarks).
  struct CacheCounters {
    int distance_fields = 0;      ///< distance fields computed in full
    int distance_columns = 0;     ///< distance columns computed (full fields included)
    int deformation_factors = 0;  ///< Deformers built (each factors A once)
  };
  [[nodiscard]] CacheCounters cache_counters() const;

private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Validates every photo's features against the mesh and photo size.
/// \throw InputError naming the feature ("photo 1, feature 3: ..." when there
///        are several photos): index out of range, barycentric coordinates
///        not summing to 1, pixel outside the photo, NaN, duplicates, fewer
///        than 4, or all on one line.
void check_features(const Problem& problem);

/// Validates one photo's features against the mesh's vertices V.
/// \param name prefixes every message ("photo 1, "; empty for the only photo)
void check_photo_features(const Eigen::MatrixXd& V, const Photo& photo, const std::string& name);

/// \throw InputError for a parameter out of its range, saying which and why
void check_params(const SolverParams& params);

} // namespace morphotex::core
