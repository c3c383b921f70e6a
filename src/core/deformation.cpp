#include "core/deformation.h"

#include "core/error.h"
#include "core/operators.h"
#include "core/parallel.h"
#include "core/sparse_cholesky.h"

#include <Eigen/Dense>

#include <algorithm>

namespace morphotex::core {

namespace {

using SpMat = Eigen::SparseMatrix<double>;

/// Identity rows and columns for vertices that must not move. They only
/// connect to other fixed vertices (a component without features), so the
/// matrix stays symmetric.
void fix_rows(SpMat& A, const std::vector<std::uint8_t>& movable, int block) {
  for (int k = 0; k < A.outerSize(); ++k)
    for (SpMat::InnerIterator it(A, k); it; ++it) {
      const bool fixed_row = !movable[it.row() / block], fixed_col = !movable[it.col() / block];
      if (fixed_row || fixed_col) it.valueRef() = it.row() == it.col() ? 1.0 : 0.0;
    }
}

/// The rotation R maximising tr(R^T C). Fast path: the polar factor
/// C (C^T C)^-1/2 from a closed-form 3x3 eigen decomposition; an SVD where C is
/// near singular or a reflection.
Eigen::Matrix3d closest_rotation(const Eigen::Matrix3d& C) {
  if (C.determinant() > 0) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(C.transpose() * C);
    const Eigen::Vector3d lambda = eig.eigenvalues();
    if (lambda(0) > 1e-10 * lambda(2)) {
      const Eigen::Matrix3d& Q = eig.eigenvectors();
      const Eigen::Matrix3d R = C * Q * lambda.cwiseSqrt().cwiseInverse().asDiagonal() * Q.transpose();
      if ((R.transpose() * R - Eigen::Matrix3d::Identity()).squaredNorm() < 1e-12) return R;
    }
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  Eigen::Matrix3d R = U * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  return R;
}

} // namespace

struct Deformer::Impl {
  Eigen::MatrixXd V0;
  Eigen::MatrixXi F;
  std::vector<SurfacePoint> features;
  std::vector<std::uint8_t> movable;
  Eigen::VectorXd mass;
  // Edge weights (clamped cotangents) as adjacency lists.
  std::vector<int> adj_start, adj_index;
  std::vector<double> adj_weight;
  std::vector<std::vector<int>> colours; // no two neighbours share a colour
  SpMat detail;                          // the detail term's matrix (ARAP Laplacian [+ bending] or K M^-1 K)
  Eigen::MatrixXd rest_laplacian;        // K M^-1 K V0 (Laplacian mode)
  SpMat cotan;                           // K, the true cotangent matrix
  Eigen::VectorXd inv_mass;
  Eigen::MatrixXd rest_normals;          // M^-1 K V0: rest mean-curvature normals (Arap bending)
  double lambda = 0;                     // bending weight (Arap)
  SpMat selection;                       // #P by #V: feature positions = selection * V
  double gamma = 0;                      // rotation smoothness weight
  std::vector<Eigen::Matrix3d> rotations;

  // The depth axis has detail + anchor only (A); the image axes add the
  // photo term, a rank-#P update alpha S^T W S solved by Woodbury's identity
  // on A's factor, so that one factorisation serves all three axes.
  SparseCholesky global_solver;
  bool global_analyzed = false;
  Eigen::MatrixXd woodbury_Z;                    // A^-1 S^T (#V by #P)
  Eigen::PartialPivLU<Eigen::MatrixXd> woodbury; // I + alpha W S Z
  Eigen::VectorXd woodbury_scale;                // alpha W
  Eigen::VectorXd global_weights; // the feature weights the global factor was built for
  SparseCholesky local_solver;
  bool local_analyzed = false;

  [[nodiscard]] Eigen::Index n() const { return V0.rows(); }

  Eigen::MatrixXd arap_rhs() const {
    Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n(), 3);
    if (lambda > 0) {
      Eigen::MatrixXd turned(n(), 3);
      for (Eigen::Index i = 0; i < n(); ++i) turned.row(i) = (rotations[i] * rest_normals.row(i).transpose()).transpose();
      b = lambda * (cotan * turned);
    }
    parallel_for(n(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (int k = adj_start[i]; k < adj_start[i + 1]; ++k) {
          const int j = adj_index[k];
          const Eigen::Vector3d e0 = (V0.row(i) - V0.row(j)).transpose();
          sum += 0.5 * adj_weight[k] * (rotations[i] + rotations[j]) * e0;
        }
        b.row(i) += sum.transpose();
      }
    });
    return b;
  }

  /// Local/global rounds per call: one for the Laplacian mode, which has no rotations.
  [[nodiscard]] int rounds(const DeformSettings& s) const {
    return s.mode == DeformMode::Laplacian ? 1 : std::max(1, s.arap_iterations);
  }

  /// The detail term's right-hand side at `current`: the local step (rotations
  /// fitted to it) for the ARAP modes, the rest Laplacian coordinates otherwise.
  Eigen::MatrixXd detail_rhs(const Eigen::MatrixXd& current, DeformMode mode) {
    if (mode == DeformMode::Laplacian) return rest_laplacian;
    fit_rotations(current);
    return arap_rhs();
  }

  void fit_rotations(const Eigen::MatrixXd& V) {
    Eigen::MatrixXd normals;
    if (lambda > 0) normals = inv_mass.asDiagonal() * (cotan * V);
    if (gamma == 0) {
      // Each rotation depends only on its own vertex's terms: one parallel sweep is exact.
      parallel_for(n(), [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          if (!movable[i]) continue;
          Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
          for (int k = adj_start[i]; k < adj_start[i + 1]; ++k) {
            const int j = adj_index[k];
            C += adj_weight[k] * (V.row(i) - V.row(j)).transpose() * (V0.row(i) - V0.row(j));
          }
          if (lambda > 0) C += 2.0 * lambda * mass(i) * normals.row(i).transpose() * rest_normals.row(i);
          rotations[i] = closest_rotation(C);
        }
      }, 256);
      return;
    }
    for (const auto& group : colours)
      parallel_for(group.size(), [&](std::size_t begin, std::size_t end) {
        for (std::size_t g = begin; g < end; ++g) {
          const int i = group[g];
          if (!movable[i]) continue;
          Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
          for (int k = adj_start[i]; k < adj_start[i + 1]; ++k) {
            const int j = adj_index[k];
            const Eigen::Vector3d e = (V.row(i) - V.row(j)).transpose();
            const Eigen::Vector3d e0 = (V0.row(i) - V0.row(j)).transpose();
            C += adj_weight[k] * (e * e0.transpose() + 2.0 * gamma * rotations[j]);
          }
          rotations[i] = closest_rotation(C);
        }
      }, 64);
  }
};

Deformer::Deformer(const Eigen::MatrixXd& V0, const Eigen::MatrixXi& F, std::vector<SurfacePoint> features,
                   std::vector<std::uint8_t> movable, const DeformSettings& settings)
    : impl_(std::make_unique<Impl>()), settings_(settings) {
  auto& d = *impl_;
  d.V0 = V0;
  d.F = F;
  d.features = std::move(features);
  d.movable = std::move(movable);
  d.mass = vertex_areas(V0, F);
  const Eigen::Index nv = V0.rows();

  const SpMat K = cotan_stiffness(V0, F);
  // ARAP edge weights: cotangent weights clamped at zero keep every edge term convex.
  std::vector<Eigen::Triplet<double>> arap;
  d.adj_start.assign(nv + 1, 0);
  std::vector<std::vector<std::pair<int, double>>> adjacency(nv);
  for (int k = 0; k < K.outerSize(); ++k)
    for (SpMat::InnerIterator it(K, k); it; ++it) {
      if (it.row() == it.col()) continue;
      const double w = std::max(0.0, -it.value());
      adjacency[it.row()].emplace_back(static_cast<int>(it.col()), w);
      arap.emplace_back(it.row(), it.col(), -w);
      arap.emplace_back(it.row(), it.row(), w);
    }
  for (Eigen::Index i = 0; i < nv; ++i) {
    d.adj_start[i + 1] = d.adj_start[i] + static_cast<int>(adjacency[i].size());
    for (const auto& [j, w] : adjacency[i]) {
      d.adj_index.push_back(j);
      d.adj_weight.push_back(w);
    }
  }
  // Greedy colouring for the Gauss-Seidel rotation sweep.
  std::vector<int> colour(nv, -1);
  for (Eigen::Index i = 0; i < nv; ++i) {
    std::vector<bool> used;
    for (int k = d.adj_start[i]; k < d.adj_start[i + 1]; ++k) {
      const int c = colour[d.adj_index[k]];
      if (c >= 0) {
        if (c >= static_cast<int>(used.size())) used.resize(c + 1, false);
        used[c] = true;
      }
    }
    int c = 0;
    while (c < static_cast<int>(used.size()) && used[c]) ++c;
    colour[i] = c;
    if (c >= static_cast<int>(d.colours.size())) d.colours.resize(c + 1);
    d.colours[c].push_back(static_cast<int>(i));
  }

  d.cotan = K;
  d.inv_mass = d.mass.cwiseInverse();
  const double area = face_areas(V0, F).sum();
  if (settings.mode == DeformMode::Laplacian) {
    d.detail = K * d.inv_mass.asDiagonal() * K;
    d.rest_laplacian = d.detail * V0;
  } else {
    d.detail.resize(nv, nv);
    d.detail.setFromTriplets(arap.begin(), arap.end());
    if (settings.mode == DeformMode::SrArap) {
      d.gamma = settings.bending * area;
    } else if (settings.bending > 0) {
      d.lambda = settings.bending * area;
      d.rest_normals = d.inv_mass.asDiagonal() * (K * V0);
      d.detail += d.lambda * SpMat(K * d.inv_mass.asDiagonal() * K);
    }
  }
  d.rotations.assign(nv, Eigen::Matrix3d::Identity());

  std::vector<Eigen::Triplet<double>> sel;
  for (std::size_t j = 0; j < d.features.size(); ++j)
    for (int k = 0; k < 3; ++k)
      if (d.features[j].bary(k) != 0.0) sel.emplace_back(j, d.features[j].vertices(k), d.features[j].bary(k));
  d.selection.resize(static_cast<Eigen::Index>(d.features.size()), nv);
  d.selection.setFromTriplets(sel.begin(), sel.end());
}

Deformer::~Deformer() = default;

Eigen::MatrixXd Deformer::deform_global(const Eigen::MatrixXd& V, const AffineCamera& camera,
                                        const Eigen::MatrixXd& pixels, const Eigen::VectorXd& feature_weight) {
  auto& d = *impl_;
  const double alpha = settings_.alpha;
  const SpMat& S = d.selection;

  // The camera's frame: M = U diag(sigma) [a1 a2]^T; a3 completes it.
  Eigen::JacobiSVD<Eigen::Matrix<double, 2, 3>> svd(camera.M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d Vs = svd.matrixV();
  Eigen::Matrix3d frame; // rows a1, a2, a3
  frame.row(0) = Vs.col(0).transpose();
  frame.row(1) = Vs.col(1).transpose();
  frame.row(2) = Vs.col(0).cross(Vs.col(1)).transpose();
  const Eigen::Vector2d sigma = svd.singularValues().cwiseMax(1e-12);

  // Targets in the frame's image axes; the photo says nothing about depth.
  const Eigen::Index P = pixels.rows();
  Eigen::MatrixXd target(P, 2);
  for (Eigen::Index j = 0; j < P; ++j) {
    const Eigen::Vector2d q = svd.matrixU().transpose() * (pixels.row(j).transpose() - camera.c);
    target(j, 0) = q(0) / sigma(0);
    target(j, 1) = q(1) / sigma(1);
  }

  if (!d.global_analyzed || d.global_weights.size() != feature_weight.size() ||
      (d.global_weights - feature_weight).norm() > 1e-12 * feature_weight.norm()) {
    if (!d.global_analyzed) {
      SpMat A = (1 - alpha) * d.detail;
      for (Eigen::Index i = 0; i < d.n(); ++i) A.coeffRef(i, i) += settings_.anchor * d.mass(i);
      fix_rows(A, d.movable, 1);
      d.global_solver.analyzePattern(A);
      d.global_solver.factorize(A);
      if (d.global_solver.info() != Eigen::Success)
        throw SolverError("deformation: the system matrix is not positive definite");
      d.woodbury_Z = d.global_solver.solve(Eigen::MatrixXd(S.transpose()));
      d.global_analyzed = true;
    }
    d.woodbury_scale = alpha * feature_weight;
    const Eigen::MatrixXd SZ = S * d.woodbury_Z;
    d.woodbury.compute(Eigen::MatrixXd::Identity(SZ.rows(), SZ.cols()) + d.woodbury_scale.asDiagonal() * SZ);
    d.global_weights = feature_weight;
  }

  const Eigen::MatrixXd photo_rhs = S.transpose() * (feature_weight.asDiagonal() * target);
  Eigen::MatrixXd current = V;
  for (int round = 0; round < d.rounds(settings_); ++round) {
    const Eigen::MatrixXd detail_rhs = d.detail_rhs(current, settings_.mode);
    const Eigen::MatrixXd current_frame = current * frame.transpose();
    Eigen::MatrixXd rhs = (1 - alpha) * detail_rhs * frame.transpose() +
                          settings_.anchor * (d.mass.asDiagonal() * current_frame);
    rhs.leftCols<2>() += alpha * photo_rhs;
    for (Eigen::Index i = 0; i < d.n(); ++i)
      if (!d.movable[i]) rhs.row(i) = current_frame.row(i);
    Eigen::MatrixXd solved = d.global_solver.solve(rhs);
    if (alpha > 0) {
      const Eigen::MatrixXd Sy = S * solved.leftCols<2>();
      solved.leftCols<2>() -= d.woodbury_Z * d.woodbury.solve(d.woodbury_scale.asDiagonal() * Sy);
    }
    current = solved * frame;
  }
  return current;
}

Eigen::MatrixXd Deformer::deform_local(const Eigen::MatrixXd& V, const std::vector<Eigen::Matrix3d>& Q,
                                       const std::vector<Eigen::Vector3d>& r) {
  auto& d = *impl_;
  const double alpha = settings_.alpha;
  const Eigen::Index nv = d.n();
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(9 * d.detail.nonZeros() + 81 * d.features.size() + 3 * nv);
  for (int k = 0; k < d.detail.outerSize(); ++k)
    for (SpMat::InnerIterator it(d.detail, k); it; ++it)
      for (int a = 0; a < 3; ++a) triplets.emplace_back(3 * it.row() + a, 3 * it.col() + a, (1 - alpha) * it.value());
  Eigen::VectorXd photo_rhs = Eigen::VectorXd::Zero(3 * nv);
  for (std::size_t j = 0; j < d.features.size(); ++j) {
    const SurfacePoint& f = d.features[j];
    for (int s = 0; s < 3; ++s)
      for (int t = 0; t < 3; ++t) {
        const double bb = f.bary(s) * f.bary(t);
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b)
            triplets.emplace_back(3 * f.vertices(s) + a, 3 * f.vertices(t) + b, alpha * bb * Q[j](a, b));
      }
    for (int s = 0; s < 3; ++s) photo_rhs.segment<3>(3 * f.vertices(s)) += alpha * f.bary(s) * r[j];
  }
  for (Eigen::Index i = 0; i < nv; ++i)
    for (int a = 0; a < 3; ++a) triplets.emplace_back(3 * i + a, 3 * i + a, settings_.anchor * d.mass(i));
  SpMat A(3 * nv, 3 * nv);
  A.setFromTriplets(triplets.begin(), triplets.end());
  fix_rows(A, d.movable, 3);
  if (!d.local_analyzed) d.local_solver.analyzePattern(A);
  d.local_analyzed = true;
  d.local_solver.factorize(A);
  if (d.local_solver.info() != Eigen::Success)
    throw SolverError("deformation (local cameras): the system matrix is not positive definite");

  Eigen::MatrixXd current = V;
  for (int round = 0; round < d.rounds(settings_); ++round) {
    const Eigen::MatrixXd detail_rhs = d.detail_rhs(current, settings_.mode);
    Eigen::VectorXd rhs(3 * nv);
    for (Eigen::Index i = 0; i < nv; ++i) {
      if (!d.movable[i]) {
        rhs.segment<3>(3 * i) = current.row(i).transpose();
        continue;
      }
      rhs.segment<3>(3 * i) = (1 - alpha) * detail_rhs.row(i).transpose() + photo_rhs.segment<3>(3 * i) +
                              settings_.anchor * d.mass(i) * current.row(i).transpose();
    }
    const Eigen::VectorXd x = d.local_solver.solve(rhs);
    for (Eigen::Index i = 0; i < nv; ++i) current.row(i) = x.segment<3>(3 * i).transpose();
  }
  return current;
}

double Deformer::detail_energy(const Eigen::MatrixXd& V) const {
  const auto& d = *impl_;
  if (settings_.mode == DeformMode::Laplacian) {
    const Eigen::MatrixXd U = V - d.V0;
    return (U.transpose() * (d.detail * U)).trace();
  }
  double energy = 0;
  if (d.lambda > 0) {
    const Eigen::MatrixXd normals = d.inv_mass.asDiagonal() * (d.cotan * V);
    for (Eigen::Index i = 0; i < d.n(); ++i)
      energy += d.lambda * d.mass(i) *
                (normals.row(i).transpose() - d.rotations[i] * d.rest_normals.row(i).transpose()).squaredNorm();
  }
  for (Eigen::Index i = 0; i < d.n(); ++i)
    for (int k = d.adj_start[i]; k < d.adj_start[i + 1]; ++k) {
      const int j = d.adj_index[k];
      const Eigen::Vector3d e = (V.row(i) - V.row(j)).transpose();
      const Eigen::Vector3d e0 = (d.V0.row(i) - d.V0.row(j)).transpose();
      energy += 0.5 * d.adj_weight[k] *
                ((e - d.rotations[i] * e0).squaredNorm() + d.gamma * (d.rotations[i] - d.rotations[j]).squaredNorm());
    }
  return energy;
}

} // namespace morphotex::core
