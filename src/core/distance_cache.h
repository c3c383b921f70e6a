#pragma once

#include "core/heat_geodesics.h"
#include "core/linear_solver.h"
#include "core/surface_point.h"

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <memory>
#include <stop_token>
#include <vector>

namespace morphotex::core {

/// Geodesic distances from a set of surface points, one column each, all on
/// one shape. Immutable once made: a step builds a new one and the solver
/// commits it, so that a cancelled step leaves the committed one untouched.
struct DistanceTable {
  std::vector<SurfacePoint> sources;          ///< one column per source
  std::shared_ptr<const Eigen::MatrixXd> D;   ///< #V by #sources, in bounding-box diagonals
  Eigen::MatrixXd shape;                      ///< the (normalised) shape D was computed on
  Eigen::MatrixXd lengths;                    ///< its face edge lengths
  std::uint64_t shape_id = 0;

  /// The column of `point`, which must be one of the sources.
  [[nodiscard]] Eigen::Index column(const SurfacePoint& point) const;

private:
  friend class DistanceCache;
  std::map<SurfacePoint, Eigen::Index, SurfacePointLess> index_;
};

/// The distances every photo's term reads, computed once per surface point
/// whatever the number of photos that have a feature there, and kept across
/// steps and edits: the heat method's factors on one shape and the columns
/// of the points asked for so far.
class DistanceCache {
public:
  explicit DistanceCache(LinearSolverKind kind);
  ~DistanceCache();

  struct Update {
    bool recomputed = false;
    double edge_length_change = 0; ///< mean relative edge-length change since the committed table's shape
    double distance_error = -1;    ///< when recomputed for the same points: max change of a distance
  };

  /// The distances from `points` for the shape V: the committed table when it
  /// has them all; recomputed in full on V when `may_recompute` and the edge
  /// lengths moved past `tolerance` (or nothing is committed); else the
  /// committed table completed with columns for new points (on its own shape).
  /// Changes only the heat factors (which shape they hold is tracked).
  [[nodiscard]] std::shared_ptr<const DistanceTable> prepare(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                                             const std::vector<int>& vertex_component,
                                                             const std::vector<SurfacePoint>& points,
                                                             bool may_recompute, double tolerance, Update& update,
                                                             std::stop_token stop);
  /// Another sparse solver for the heat systems (the committed columns stay).
  void set_linear_solver(LinearSolverKind kind);
  void commit(std::shared_ptr<const DistanceTable> table) { committed_ = std::move(table); }
  [[nodiscard]] const std::shared_ptr<const DistanceTable>& committed() const { return committed_; }

  [[nodiscard]] int fields() const { return fields_; }   ///< tables computed in full
  [[nodiscard]] int columns() const { return columns_; } ///< columns computed (full tables included)

private:
  double edge_length_change(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) const;

  std::unique_ptr<HeatGeodesics> heat_;
  std::uint64_t heat_shape_id_ = 0, next_shape_id_ = 0; // 0: factored on no shape
  std::shared_ptr<const DistanceTable> committed_;
  int fields_ = 0, columns_ = 0;
};

} // namespace morphotex::core
