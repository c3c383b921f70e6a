#pragma once

#include <Eigen/Core>

#include <vector>

namespace morphotex::core {

/// An affine camera x -> M x + c from 3D positions to photo pixels.
struct AffineCamera {
  Eigen::Matrix<double, 2, 3> M = Eigen::Matrix<double, 2, 3>::Zero();
  Eigen::Vector2d c = Eigen::Vector2d::Zero();

  [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector3d& x) const { return M * x + c; }
  /// Unit viewing direction, from the camera into the scene (row0 x row1, so
  /// that x right, y down, depth forward is right-handed).
  [[nodiscard]] Eigen::Vector3d view_direction() const;
  /// sqrt(sigma_1 sigma_2) of M: pixels per unit length.
  [[nodiscard]] double scale() const;
  /// Packed as [m00 m01 m02 c0 m10 m11 m12 c1].
  [[nodiscard]] Eigen::Matrix<double, 1, 8> packed() const;
  [[nodiscard]] static AffineCamera unpack(const Eigen::Ref<const Eigen::Matrix<double, 1, 8>>& row);
};

/// Weighted least-squares affine camera. X is #P by 3, pixels #P by 2, weights #P.
[[nodiscard]] AffineCamera fit_affine_camera(const Eigen::MatrixXd& X, const Eigen::MatrixXd& pixels,
                                             const Eigen::VectorXd& weights);

/// Weighted scaled-orthographic camera (M = s R, R with orthonormal rows):
/// the affine fit projected onto the nearest scaled rotation, then s and c refit.
[[nodiscard]] AffineCamera fit_scaled_orthographic_camera(const Eigen::MatrixXd& X, const Eigen::MatrixXd& pixels,
                                                          const Eigen::VectorXd& weights);

enum class CameraModel { ScaledOrthographic, Affine };

struct RobustCameraFit {
  AffineCamera camera;
  Eigen::VectorXd weights; ///< #P final IRLS weights in [0, 1]: near 0 for features that moved
};

/// One camera for all features by iteratively reweighted least squares (Huber,
/// then Tukey's biweight with a MAD scale), so that features on parts that moved
/// are down-weighted.
[[nodiscard]] RobustCameraFit fit_robust_camera(const Eigen::MatrixXd& X, const Eigen::MatrixXd& pixels,
                                                CameraModel model);

/// Per-vertex affine cameras (FlexiStickers): camera i minimises
///   sum_j W(i, j) ||M_i x_j + c_i - p_j||^2 + lambda_i ||M_i - M_0||^2
/// with lambda_i = tikhonov * sum_j W(i, j), a pull of the linear part towards
/// the prior camera's that keeps near-coplanar or few features solvable. The
/// fit is made in coordinates centred at the vertex v_i, where c_i + M_i v_i
/// is the vertex's photo coordinate: the pull never moves it, so that a
/// vertex feature's coordinate lands on its pixel as epsilon goes to 0.
/// \param W #V by #P weights, \param X #P by 3 feature positions, \param pixels #P by 2
/// \param V #V by 3 vertex positions, in the frame of X
/// \return #V by 8 packed cameras; energies (if not null) gets each vertex's minimum.
/// Vertices with zero total weight get the prior camera.
[[nodiscard]] Eigen::MatrixXd fit_local_cameras(const Eigen::MatrixXd& W, const Eigen::MatrixXd& X,
                                                const Eigen::MatrixXd& pixels, const AffineCamera& prior,
                                                double tikhonov, const Eigen::MatrixXd& V,
                                                Eigen::VectorXd* energies = nullptr);

/// Each vertex's camera objective (as minimised by fit_local_cameras) for
/// fixed cameras at new feature positions X.
[[nodiscard]] Eigen::VectorXd local_camera_energies(const Eigen::MatrixXd& W, const Eigen::MatrixXd& X,
                                                    const Eigen::MatrixXd& pixels, const Eigen::MatrixXd& cameras,
                                                    const AffineCamera& prior, double tikhonov);

/// Photo coordinates uv_i = M_i v_i + c_i for packed cameras (#V by 8) at V (#V by 3).
[[nodiscard]] Eigen::MatrixXd project_with_cameras(const Eigen::MatrixXd& cameras, const Eigen::MatrixXd& V);

} // namespace morphotex::core
