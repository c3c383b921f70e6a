#pragma once

#include "core/cameras.h"
#include "core/deformation.h"
#include "core/distance_cache.h"
#include "core/shape_frame.h"
#include "core/solver.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace morphotex::core {

/// One photo's camera weights w_ij = 1 / (epsilon + D_ij^beta) of vertex i
/// for feature j, derived from the shared distance table.
/// Pairs that lie nearly on one line (in the photo or on the mesh) cannot
/// pin a shape: deformed towards them, it is squashed onto what they
/// happen to fit. Up to kHeldSpread of FeatureTerm::spread() the photo's
/// pull on the shape is off (the shape is held, the cameras are fitted);
/// from kFreeSpread it is whole; smoothly between.
inline constexpr double kHeldSpread = 0.05, kFreeSpread = 0.15;

/// The share of a photo's pull on the shape for pairs of this spread, in [0, 1].
[[nodiscard]] double deformation_share(double spread);

struct CameraWeights {
  std::shared_ptr<const DistanceTable> table; ///< what W was derived from
  Eigen::MatrixXd W;                          ///< #V by #P
  Eigen::VectorXd omega;   ///< W^T mass fraction: feature j's weight in the global-camera deformation
  Eigen::Index nearest = 0; ///< the vertex of least total distance to the features (the paper's camera)
  double beta = 0, epsilon = 0;
};

/// One photo's features as a term of Eq. 1: the per-vertex cameras fitted to
/// them (FlexiStickers), the global camera, and their pull on the shape.
/// Every method but adopt and commit is pure: a step's results are handed
/// back and committed by the solver when the whole step holds.
class FeatureTerm {
public:
  /// Takes new features; everything is computed before anything changes, so
  /// that refused features leave the term as it was. \throw InputError
  void adopt(const ShapeFrame& frame, std::vector<Feature> features);
  /// How far apart the pairs lie: the ratio of the second to the first
  /// principal spread of their pixels and of their points on the rest shape
  /// (the smaller), over that of the shape's own vertices, at most 1 (1: as
  /// far from a line as the shape itself; 0: on one line, which pins no shape).
  [[nodiscard]] double spread() const { return spread_; }

  [[nodiscard]] const std::vector<SurfacePoint>& points() const { return points_; }
  [[nodiscard]] const Eigen::MatrixXd& pixels() const { return pixels_; }
  /// #V flags: the vertex lies in a component with one of these features.
  [[nodiscard]] const std::vector<std::uint8_t>& covered() const { return covered_; }
  [[nodiscard]] const std::vector<std::string>& warnings() const { return warnings_; }
  /// The features' positions on the shape V (#P by 3).
  [[nodiscard]] Eigen::MatrixXd positions(const Eigen::MatrixXd& V) const { return selection_ * V; }

  /// The weights from `table` with the params' beta and epsilon: the
  /// committed ones where they match, re-weighted in place where no one
  /// else reads them (sparing a fresh #V x #P matrix).
  [[nodiscard]] std::shared_ptr<const CameraWeights> weights(const std::shared_ptr<const DistanceTable>& table,
                                                             const PhotoParams& params, const ShapeFrame& frame);
  /// The per-vertex cameras on the shape V (normalised units to pixels).
  [[nodiscard]] Eigen::MatrixXd local_cameras(const CameraWeights& w, const Eigen::MatrixXd& V,
                                              const PhotoParams& params, int step) const;
  /// The one camera of the deformation and of visibility. \param pinned_scale the outline term's gauge
  [[nodiscard]] AffineCamera global_camera(const Eigen::MatrixXd& cameras, const CameraWeights& w,
                                           const Eigen::MatrixXd& V, const PhotoParams& params,
                                           const ShapeFrame& frame, std::optional<double> pinned_scale,
                                           int step) const;
  /// Feature j pulled onto its pixel's ray under the global camera with weight
  /// omega_j (M M^T)^-1: its residual in the camera's own frame.
  void add_global_constraints(const AffineCamera& camera, const CameraWeights& w, ConstraintSet& set) const;
  /// Feature j's quadratic under every vertex's own camera (the exact block
  /// coordinate descent of Eq. 1).
  void add_local_constraints(const CameraWeights& w, const Eigen::MatrixXd& cameras, const ShapeFrame& frame,
                             ConstraintSet& set) const;
  /// The term of Eq. 1 at the shape V with fixed cameras.
  [[nodiscard]] double energy(const CameraWeights& w, const Eigen::MatrixXd& V, const Eigen::MatrixXd& cameras,
                              const PhotoParams& params, const ShapeFrame& frame) const;

  void commit(std::shared_ptr<const CameraWeights> weights) { weights_ = std::move(weights); }

private:
  std::vector<SurfacePoint> points_;
  Eigen::MatrixXd pixels_; // #P by 2
  Eigen::SparseMatrix<double> selection_;
  std::vector<std::uint8_t> covered_;
  std::vector<std::string> warnings_;
  AffineCamera prior_; // all features, equal weights, on the rest shape (normalised units)
  double prior_scale_ = 1;
  double spread_ = 0;
  std::shared_ptr<const CameraWeights> weights_;
};

} // namespace morphotex::core
