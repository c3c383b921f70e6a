#include "core/cameras.h"

#include "core/dense_product.h"
#include "core/parallel.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

namespace morphotex::core {

Eigen::Vector3d AffineCamera::view_direction() const {
  const Eigen::Vector3d d = Eigen::Vector3d(M.row(0)).cross(Eigen::Vector3d(M.row(1)));
  const double len = d.norm();
  return len > 0 ? Eigen::Vector3d(d / len) : Eigen::Vector3d(0, 0, 1);
}

double AffineCamera::scale() const {
  Eigen::JacobiSVD<Eigen::Matrix<double, 2, 3>> svd(M);
  return std::sqrt(std::max(0.0, svd.singularValues()(0) * svd.singularValues()(1)));
}

Eigen::Matrix<double, 1, 8> AffineCamera::packed() const {
  Eigen::Matrix<double, 1, 8> row;
  row << M(0, 0), M(0, 1), M(0, 2), c(0), M(1, 0), M(1, 1), M(1, 2), c(1);
  return row;
}

AffineCamera AffineCamera::unpack(const Eigen::Ref<const Eigen::Matrix<double, 1, 8>>& row) {
  AffineCamera cam;
  cam.M << row(0), row(1), row(2), row(4), row(5), row(6);
  cam.c << row(3), row(7);
  return cam;
}

AffineCamera fit_affine_camera(const Eigen::MatrixXd& X, const Eigen::MatrixXd& pixels,
                               const Eigen::VectorXd& weights) {
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Matrix<double, 2, 4> B = Eigen::Matrix<double, 2, 4>::Zero();
  for (Eigen::Index j = 0; j < X.rows(); ++j) {
    const Eigen::Vector4d x(X(j, 0), X(j, 1), X(j, 2), 1.0);
    A += weights(j) * x * x.transpose();
    B += weights(j) * pixels.row(j).transpose() * x.transpose();
  }
  // A tiny ridge on the linear part only: coplanar features leave depth free.
  const double ridge = 1e-12 * std::max(1e-300, A.trace());
  A.topLeftCorner<3, 3>() += ridge * Eigen::Matrix3d::Identity();
  const Eigen::Matrix<double, 2, 4> C = A.ldlt().solve(B.transpose()).transpose();
  AffineCamera cam;
  cam.M = C.leftCols<3>();
  cam.c = C.col(3);
  return cam;
}

AffineCamera fit_scaled_orthographic_camera(const Eigen::MatrixXd& X, const Eigen::MatrixXd& pixels,
                                            const Eigen::VectorXd& weights) {
  const AffineCamera affine = fit_affine_camera(X, pixels, weights);
  Eigen::JacobiSVD<Eigen::Matrix<double, 2, 3>> svd(affine.M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix<double, 2, 3> R = svd.matrixU() * svd.matrixV().leftCols<2>().transpose();
  // With R fixed, s and c are a linear least-squares fit.
  const double total = std::max(1e-300, weights.sum());
  const Eigen::RowVector3d x_mean = (weights.asDiagonal() * X).colwise().sum() / total;
  const Eigen::RowVector2d p_mean = (weights.asDiagonal() * pixels).colwise().sum() / total;
  double num = 0, den = 0;
  for (Eigen::Index j = 0; j < X.rows(); ++j) {
    const Eigen::Vector2d q = R * (X.row(j) - x_mean).transpose();
    num += weights(j) * q.dot((pixels.row(j) - p_mean).transpose());
    den += weights(j) * q.squaredNorm();
  }
  const double s = den > 0 ? num / den : svd.singularValues().mean();
  AffineCamera cam;
  cam.M = s * R;
  cam.c = p_mean.transpose() - cam.M * x_mean.transpose();
  return cam;
}

RobustCameraFit fit_robust_camera(const Eigen::MatrixXd& X, const Eigen::MatrixXd& pixels, CameraModel model) {
  const Eigen::Index P = X.rows();
  auto fit = [&](const Eigen::VectorXd& w) {
    return model == CameraModel::Affine ? fit_affine_camera(X, pixels, w)
                                        : fit_scaled_orthographic_camera(X, pixels, w);
  };
  Eigen::VectorXd w = Eigen::VectorXd::Ones(P);
  AffineCamera cam = fit(w);
  constexpr int huber_iterations = 4, tukey_iterations = 8;
  for (int it = 0; it < huber_iterations + tukey_iterations; ++it) {
    std::vector<double> residual(P);
    for (Eigen::Index j = 0; j < P; ++j)
      residual[j] = (cam.project(X.row(j).transpose()) - pixels.row(j).transpose()).norm();
    std::vector<double> sorted = residual;
    std::nth_element(sorted.begin(), sorted.begin() + P / 2, sorted.end());
    // The scale from the median residual, floored so that exact data does not
    // make every weight 0 or 1 by noise. The residuals are 2-D norms: for
    // Gaussian pixel noise of sigma per axis they are Rayleigh distributed,
    // median sigma sqrt(2 ln 2), not the 1-D MAD's sigma / 1.4826.
    constexpr double kRayleighMedian = 1.1774100225154747; // sqrt(2 ln 2)
    const double sigma = std::max(sorted[P / 2] / kRayleighMedian, 0.25);
    Eigen::VectorXd next(P);
    for (Eigen::Index j = 0; j < P; ++j) {
      const double r = residual[j];
      if (it < huber_iterations) {
        const double k = 1.345 * sigma;
        next(j) = r <= k ? 1.0 : k / r;
      } else {
        const double c = 4.685 * sigma;
        const double u = r / c;
        next(j) = u < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
      }
    }
    if ((next.array() > 1e-3).count() < 4) break; // too few inliers left: keep the last fit
    w = next;
    cam = fit(w);
  }
  return {cam, w};
}

namespace {

constexpr int kNormalTerms = 19;

/// Per feature, the 10 products of xh = [x 1] (upper triangle), the 8 of
/// p xh^T and |p|^2; one GEMM with W turns them into every vertex's normal
/// equations (#V by 19).
Eigen::MatrixXd normal_sums(const Eigen::MatrixXd& W, const Eigen::MatrixXd& X, const Eigen::MatrixXd& p) {
  const Eigen::Index P = X.rows();
  Eigen::MatrixXd T(P, kNormalTerms);
  for (Eigen::Index j = 0; j < P; ++j) {
    const Eigen::Vector4d x(X(j, 0), X(j, 1), X(j, 2), 1.0);
    int k = 0;
    for (int a = 0; a < 4; ++a)
      for (int b = a; b < 4; ++b) T(j, k++) = x(a) * x(b);
    for (int r = 0; r < 2; ++r)
      for (int b = 0; b < 4; ++b) T(j, k++) = p(j, r) * x(b);
    T(j, k++) = p.row(j).squaredNorm();
  }
  return tall_times_narrow(W, T);
}

void unpack_normal_sums(const Eigen::MatrixXd& S, Eigen::Index i, Eigen::Matrix4d& A, Eigen::Matrix<double, 2, 4>& B,
                        double& pp) {
  int k = 0;
  for (int a = 0; a < 4; ++a)
    for (int b = a; b < 4; ++b) A(a, b) = A(b, a) = S(i, k++);
  for (int r = 0; r < 2; ++r)
    for (int b = 0; b < 4; ++b) B(r, b) = S(i, k++);
  pp = S(i, k);
}

} // namespace

Eigen::MatrixXd fit_local_cameras(const Eigen::MatrixXd& W, const Eigen::MatrixXd& X, const Eigen::MatrixXd& pixels,
                                  const AffineCamera& prior, double tikhonov, const Eigen::MatrixXd& V,
                                  Eigen::VectorXd* energies) {
  const Eigen::Index N = W.rows();
  // Pixels relative to their mean keep the expanded energy free of cancellation.
  const Eigen::RowVector2d p_mean = pixels.colwise().mean();
  const Eigen::MatrixXd S = normal_sums(W, X, pixels.rowwise() - p_mean);
  const Eigen::Matrix<double, 2, 3> M0 = prior.M;

  Eigen::MatrixXd cameras(N, 8);
  if (energies) energies->resize(N);
  parallel_for(
      N,
      [&](std::size_t begin, std::size_t end) {
        Eigen::Matrix4d A;
        Eigen::Matrix<double, 2, 4> B;
        double pp;
        for (std::size_t i = begin; i < end; ++i) {
          unpack_normal_sums(S, i, A, B, pp);
          const double total = A(3, 3);
          // In coordinates centred at the vertex (x - v_i), the constant term
          // is the vertex's own photo coordinate, and the pull to the prior
          // acts on the linear part alone: a feature at (or next to) the
          // vertex fixes its coordinate, whatever the regulariser.
          Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
          T.block<3, 1>(0, 3) = -V.row(i).transpose();
          Eigen::Matrix<double, 2, 4> C;
          double energy = 0;
          if (total > 0) {
            const double lambda = tikhonov * total;
            Eigen::Matrix4d Ac = T * A * T.transpose();
            Eigen::Matrix<double, 2, 4> Bc = B * T.transpose();
            Ac.topLeftCorner<3, 3>() += lambda * Eigen::Matrix3d::Identity();
            Bc.leftCols<3>() += lambda * M0;
            const Eigen::Matrix<double, 2, 4> Cc = Ac.ldlt().solve(Bc.transpose()).transpose();
            C = Cc * T; // back to [M_i c_i] in the original coordinates
            energy = std::max(0.0, (C * A * C.transpose()).trace() - 2 * (C * B.transpose()).trace() + pp +
                                       lambda * (C.leftCols<3>() - M0).squaredNorm());
          } else {
            C << prior.M.row(0), prior.c(0) - p_mean(0), prior.M.row(1), prior.c(1) - p_mean(1);
          }
          C(0, 3) += p_mean(0);
          C(1, 3) += p_mean(1);
          cameras.row(i) << C.row(0), C.row(1);
          if (energies) (*energies)(i) = energy;
        }
      },
      256);
  return cameras;
}

Eigen::VectorXd local_camera_energies(const Eigen::MatrixXd& W, const Eigen::MatrixXd& X,
                                      const Eigen::MatrixXd& pixels, const Eigen::MatrixXd& cameras,
                                      const AffineCamera& prior, double tikhonov) {
  const Eigen::Index N = W.rows(), P = W.cols();
  Eigen::VectorXd energies(N);
  // Evaluated directly, sum_j w_ij |C_i (x_j, 1) - p_j|^2, over blocks of
  // vertices (a column of W and of the cameras is contiguous): a third of the
  // work of the normal sums, and no cancellation to guard against.
  parallel_for(
      static_cast<std::size_t>(N),
      [&](std::size_t begin, std::size_t end) {
        constexpr std::size_t kBlock = 256;
        double misfit[kBlock], total[kBlock];
        const double* c[8];
        for (std::size_t b = begin; b < end; b += kBlock) {
          const std::size_t m = std::min(kBlock, end - b);
          for (int k = 0; k < 8; ++k) c[k] = cameras.col(k).data() + b;
          std::fill_n(misfit, m, 0.0);
          std::fill_n(total, m, 0.0);
          for (Eigen::Index j = 0; j < P; ++j) {
            const double x = X(j, 0), y = X(j, 1), z = X(j, 2), p0 = pixels(j, 0), p1 = pixels(j, 1);
            const double* w = W.col(j).data() + b;
            for (std::size_t i = 0; i < m; ++i) {
              const double u = c[0][i] * x + c[1][i] * y + c[2][i] * z + c[3][i] - p0;
              const double v = c[4][i] * x + c[5][i] * y + c[6][i] * z + c[7][i] - p1;
              misfit[i] += w[i] * (u * u + v * v);
              total[i] += w[i];
            }
          }
          for (std::size_t i = 0; i < m; ++i) {
            const Eigen::Index row = static_cast<Eigen::Index>(b + i);
            if (!(total[i] > 0)) {
              energies(row) = 0;
              continue;
            }
            Eigen::Matrix<double, 2, 3> M;
            M << cameras(row, 0), cameras(row, 1), cameras(row, 2), cameras(row, 4), cameras(row, 5), cameras(row, 6);
            energies(row) = misfit[i] + tikhonov * total[i] * (M - prior.M).squaredNorm();
          }
        }
      },
      256);
  return energies;
}

Eigen::MatrixXd project_with_cameras(const Eigen::MatrixXd& cameras, const Eigen::MatrixXd& V) {
  Eigen::MatrixXd uv(V.rows(), 2);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    uv(i, 0) = cameras(i, 0) * V(i, 0) + cameras(i, 1) * V(i, 1) + cameras(i, 2) * V(i, 2) + cameras(i, 3);
    uv(i, 1) = cameras(i, 4) * V(i, 0) + cameras(i, 5) * V(i, 1) + cameras(i, 6) * V(i, 2) + cameras(i, 7);
  }
  return uv;
}

} // namespace morphotex::core
