#pragma once

#include "core/cameras.h"
#include "core/surface_point.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <vector>

namespace morphotex::core {

enum class DeformMode {
  Laplacian, ///< Laplacian coordinates (the paper's Eq. 3): one sparse solve, no rotations
  Arap,      ///< as-rigid-as-possible (Sorkine & Alexa 2007) plus rotated Laplacian coordinates for bending
  SrArap     ///< as-rigid-as-possible with smoothed rotations (SR-ARAP, Levi & Gotsman 2014)
};

struct DeformSettings {
  DeformMode mode = DeformMode::Arap;
  double alpha = 0.5;        ///< weight of the photo term against the detail term, in [0, 1]
  /// Bending stiffness, times the surface area. Arap: weight of
  /// sum_i m_i ||(M^-1 K V')_i - R_i (M^-1 K V0)_i||^2, the rest mean-curvature
  /// normals turned by each vertex's rotation (rotation-invariant, resists
  /// dimples at point constraints). SrArap: weight of the rotation smoothness
  /// sum_ij w_ij ||R_i - R_j||^2.
  double bending = 0.01;
  double anchor = 1e-2;      ///< weak pull of every vertex to where it is (makes every alpha solvable)
  int arap_iterations = 2;   ///< local/global rounds per call
};

/// Detail-preserving deformation with a projection constraint (Huang et al.
/// 2006): minimises (1 - alpha) E_detail(V') + alpha E_photo(V') where E_photo
/// pulls each feature onto the ray of its pixel. All positions are in the
/// solver's normalised units. The rest shape and features are fixed at
/// construction; systems are factored once per feature weighting.
class Deformer {
public:
  /// \param V0 #V by 3 rest shape, \param F #F by 3 faces
  /// \param movable #V flags: vertices that may move (components with features)
  Deformer(const Eigen::MatrixXd& V0, const Eigen::MatrixXi& F, std::vector<SurfacePoint> features,
           std::vector<std::uint8_t> movable, const DeformSettings& settings);
  ~Deformer();
  Deformer(const Deformer&) = delete;
  Deformer& operator=(const Deformer&) = delete;

  /// Deformation under one global camera. The projection term is measured in
  /// the camera's own frame (pixel residuals divided by the camera's singular
  /// values), so the three axes decouple and share one factorisation.
  /// \param V current shape, \param pixels #P by 2, \param feature_weight #P (omega_j)
  [[nodiscard]] Eigen::MatrixXd deform_global(const Eigen::MatrixXd& V, const AffineCamera& camera,
                                              const Eigen::MatrixXd& pixels, const Eigen::VectorXd& feature_weight);

  /// Deformation under every vertex's own camera: the photo term is
  /// sum_j x_j^T Q_j x_j - 2 r_j^T x_j for feature positions x_j (3N coupled system).
  /// \param Q #P 3x3 blocks, \param r #P 3-vectors
  [[nodiscard]] Eigen::MatrixXd deform_local(const Eigen::MatrixXd& V, const std::vector<Eigen::Matrix3d>& Q,
                                             const std::vector<Eigen::Vector3d>& r);

  /// E_detail of V with the current rotations (ARAP) or against the rest
  /// Laplacian coordinates (Laplacian mode). 0 at the rest shape.
  [[nodiscard]] double detail_energy(const Eigen::MatrixXd& V) const;

  [[nodiscard]] const DeformSettings& settings() const { return settings_; }

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  DeformSettings settings_;
};

} // namespace morphotex::core
