#pragma once

#include "core/linear_solver.h"
#include "core/surface_point.h"

#include <Eigen/Core>

#include <memory>
#include <stop_token>
#include <vector>

namespace morphotex::core {

/// Geodesic distances by the heat method (Crane, Weischedel & Wardetzky,
/// "Geodesics in Heat", 2013) on the cotangent Laplacian of the intrinsic
/// Delaunay triangulation (IntrinsicTriangulation: no negative weights, zero-area
/// faces mollified), with t = h^2 for the mean edge length h. The two systems
/// are factored once per shape; a new shape whose triangulation flips only
/// edges seen before reuses the symbolic analysis (the union of the patterns is kept). All sources are solved as one
/// multi-column right-hand side. A source inside a face is at its straight
/// distance from that face's corners.
class HeatGeodesics {
public:
  explicit HeatGeodesics(LinearSolverKind solver = LinearSolverKind::Cholmod);
  ~HeatGeodesics();
  HeatGeodesics(const HeatGeodesics&) = delete;
  HeatGeodesics& operator=(const HeatGeodesics&) = delete;

  /// Factors both systems for the shape V (#V by 3) with faces F (#F by 3).
  /// \param vertex_component component id per vertex (see connected_components)
  /// \throw SolverError if a factorisation fails
  void factor(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const std::vector<int>& vertex_component);

  /// Distances from every source to every vertex: #V by #sources, in the units
  /// of V, +infinity where a vertex is in another component than the source.
  /// \pre factor() was called
  /// \throw Cancelled when stop is requested (checked between blocks of sources)
  [[nodiscard]] Eigen::MatrixXd distances(const std::vector<SurfacePoint>& sources,
                                          std::stop_token stop = {}) const;

  [[nodiscard]] bool is_factored() const { return factored_; }
  /// How many times the heat system's sparsity pattern was analysed (see factor()).
  [[nodiscard]] int pattern_analyses() const;
  /// How many fill-reducing orderings the two systems computed: one per
  /// analysis, since the Poisson system takes the heat system's.
  [[nodiscard]] int orderings() const;

private:
  struct Factors;
  std::unique_ptr<Factors> factors_;
  Eigen::MatrixXi F_;  ///< the intrinsic Delaunay faces
  Eigen::MatrixXd V_;  ///< the shape, for distances inside a source's own face
  std::vector<int> vertex_component_;
  bool factored_ = false;
};

/// One-off convenience: factor and solve.
[[nodiscard]] Eigen::MatrixXd heat_geodesic_distances(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                                      const std::vector<SurfacePoint>& sources);

} // namespace morphotex::core
