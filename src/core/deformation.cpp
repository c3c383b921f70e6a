#include "core/deformation.h"

#include "core/dense_product.h"
#include "core/error.h"
#include "core/operators.h"
#include "core/parallel.h"

#include <Eigen/Dense>

#include <algorithm>
#include <map>

namespace morphotex::core {

namespace {

using SpMat = Eigen::SparseMatrix<double>;

/// Identity rows and columns for vertices that must not move. They only
/// connect to other fixed vertices (a component without features), so the
/// matrix stays symmetric.
void fix_rows(SpMat& A, const std::vector<std::uint8_t>& movable) {
  for (int k = 0; k < A.outerSize(); ++k)
    for (SpMat::InnerIterator it(A, k); it; ++it)
      if (!movable[it.row()] || !movable[it.col()]) it.valueRef() = it.row() == it.col() ? 1.0 : 0.0;
}

SpMat selection_matrix(const std::vector<ConstraintSet::Term>& terms, Eigen::Index nv) {
  std::vector<Eigen::Triplet<double>> sel;
  for (std::size_t j = 0; j < terms.size(); ++j)
    for (int k = 0; k < 3; ++k)
      if (terms[j].point.bary(k) != 0.0) sel.emplace_back(j, terms[j].point.vertices(k), terms[j].point.bary(k));
  SpMat S(static_cast<Eigen::Index>(terms.size()), nv);
  S.setFromTriplets(sel.begin(), sel.end());
  return S;
}

} // namespace

// ---------------------------------------------------------------- constraints

void ConstraintSet::add_scaled(const ConstraintSet& other, double factor) {
  for (const Term& t : other.terms_) {
    Term& mine = term_at(t.point);
    mine.Q += factor * t.Q;
    mine.r += factor * t.r;
  }
  constant_ += factor * other.constant_;
}

ConstraintSet::Term& ConstraintSet::term_at(const SurfacePoint& point) {
  // Features are few and distinct: a linear search from the back finds the
  // usual case (constraints of one point added one after another) at once.
  for (auto it = terms_.rbegin(); it != terms_.rend(); ++it)
    if (it->point == point) return *it;
  terms_.push_back({point, Eigen::Matrix3d::Zero(), Eigen::Vector3d::Zero()});
  return terms_.back();
}

void ConstraintSet::add(const ProjectionConstraint& c) {
  // (M x + c - t)^T W (M x + c - t) = x^T M^T W M x - 2 (M^T W (t - c))^T x + (t - c)^T W (t - c)
  const Eigen::Matrix2d W = 0.5 * (c.weight + c.weight.transpose());
  const Eigen::Vector2d d = c.target - c.camera.c;
  add_quadratic(c.point, c.camera.M.transpose() * W * c.camera.M, c.camera.M.transpose() * (W * d), d.dot(W * d));
}

void ConstraintSet::add_quadratic(const SurfacePoint& point, const Eigen::Matrix3d& Q, const Eigen::Vector3d& r,
                                  double constant) {
  Term& term = term_at(point);
  term.Q += 0.5 * (Q + Q.transpose());
  term.r += r;
  constant_ += constant;
}

double ConstraintSet::energy(const Eigen::MatrixXd& V) const {
  double e = constant_;
  for (const Term& t : terms_) {
    const Eigen::Vector3d x = t.point.position(V);
    e += x.dot(t.Q * x) - 2 * t.r.dot(x);
  }
  return e;
}

// ---------------------------------------------------------------- rotations

Eigen::Matrix3d closest_rotation(const Eigen::Matrix3d& C) {
  // Fast path: the polar factor C (C^T C)^-1/2 from a closed-form 3x3 eigen
  // decomposition; an SVD where C is near singular or a reflection.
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
    U.col(2) *= -1; // flip the axis of the smallest singular value
    R = U * svd.matrixV().transpose();
  }
  return R;
}

// ---------------------------------------------------------------- operators

ShapeOperators ShapeOperators::build(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  ShapeOperators ops;
  ops.cotan = cotan_stiffness(V, F, &ops.clamped_faces);
  if (ops.clamped_faces > 0) ops.curvature = cotan_stiffness(V, F, nullptr, 1e3, DegenerateFaces::Skip);
  ops.mass = vertex_areas(V, F);
  ops.area = face_areas(V, F).sum();
  return ops;
}

// ---------------------------------------------------------------- deformer

/// The photo term's part of the deformation's solve: the rank-R update
/// B B^T of I_3 (x) A, one block of columns L_j (x) s_j per point with
/// alpha Q_j = L_j L_j^T. Woodbury's identity:
///   (A3 + B B^T)^-1 = A3^-1 - A3^-1 B (I + B^T A3^-1 B)^-1 B^T A3^-1,
/// where A3^-1 (L (x) s_j) = L (x) z_j and (B^T A3^-1 B) = (L_j^T L_l) G_jl,
/// G = S A^-1 S^T: only #points x #points work once Z = A^-1 S^T is known.
class LowRankUpdate {
public:
  /// Prepares the capacitance matrix for these terms; G belongs to `version` of the columns.
  void build(const std::vector<ConstraintSet::Term>& terms, double alpha, const Eigen::MatrixXd& G,
             std::uint64_t version, const std::vector<Eigen::Index>& slots) {
    two_level_ = false;
    if (build_shared(terms, alpha, G, version)) {
      two_level_cache_ = false; // its blocks share members with the shared path's
      return;
    }
    shared_ = false;
    if (build_two_level(terms, alpha, G, slots)) return;
    const std::size_t P = terms.size();
    L_.resize(P);
    offset_.assign(P + 1, 0);
    for (std::size_t j = 0; j < P; ++j) {
      L_[j] = factor_term(alpha * terms[j].Q);
      offset_[j + 1] = offset_[j] + L_[j].cols();
    }
    // The term's right-hand side alpha r_j = L_j w_j (r_j lies in Q_j's range).
    w_.resize(offset_[P]);
    for (std::size_t j = 0; j < P; ++j)
      for (Eigen::Index k = 0; k < L_[j].cols(); ++k)
        w_(offset_[j] + k) = L_[j].col(k).dot(alpha * terms[j].r) / L_[j].col(k).squaredNorm();
    const Eigen::Index R = offset_[P];
    Eigen::MatrixXd C = Eigen::MatrixXd::Identity(R, R);
    for (std::size_t j = 0; j < P; ++j)
      for (std::size_t l = 0; l < P; ++l)
        if (L_[j].cols() && L_[l].cols())
          C.block(offset_[j], offset_[l], L_[j].cols(), L_[l].cols()) += G(j, l) * (L_[j].transpose() * L_[l]);
    general_.compute(C);
  }

  /// The solution of (A3 + B B^T) x = b0 + B w, from y = A3^-1 b0 as S y
  /// (#P by 3: the points after the solve without the term): x = y - Z c for
  /// the coefficients c returned (#P by 3). By the push-through identity,
  /// (A3 + B B^T)^-1 B = A3^-1 B C^-1, so that c = L u with u = C^-1 (B^T y - w):
  /// no large right-hand side is solved and cancelled again, however stiff the term.
  [[nodiscard]] Eigen::MatrixXd coefficients(const Eigen::MatrixXd& SY) const {
    const Eigen::Index P = SY.rows();
    if (two_level_) return two_level_coefficients(SY);
    if (shared_) {
      // Block k of L_ref = basis sqrt(lambda): u_k = C_k^-1 (sqrt(alpha c_j lambda_k) basis_k^T y_j - w_jk)_j.
      // The correction lies in the basis' span: Z times one column per basis vector, not three.
      Eigen::MatrixXd U(P, basis_.cols());
      for (Eigen::Index k = 0; k < basis_.cols(); ++k) {
        const double root = std::sqrt(basis_lambda_(k));
        const Eigen::VectorXd b = root * (scale_.asDiagonal() * (SY * basis_.col(k))) - shared_w_.col(k);
        U.col(k) = root * (scale_.asDiagonal() * blocks_[block_of_[k]].solve(b));
      }
      return U * basis_.transpose();
    }
    Eigen::VectorXd By(offset_.back());
    for (Eigen::Index j = 0; j < P; ++j)
      if (L_[j].cols()) By.segment(offset_[j], L_[j].cols()) = L_[j].transpose() * SY.row(j).transpose();
    const Eigen::VectorXd u = general_.solve(By - w_);
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(P, 3);
    for (Eigen::Index j = 0; j < P; ++j)
      if (L_[j].cols()) c.row(j) = (L_[j] * u.segment(offset_[j], L_[j].cols())).transpose();
    return c;
  }

private:
  /// L with L L^T = Q: Q's eigenvectors scaled by the roots of its positive eigenvalues.
  static Eigen::Matrix<double, 3, Eigen::Dynamic> factor_term(const Eigen::Matrix3d& Q) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(Q);
    const Eigen::Vector3d lambda = eig.eigenvalues();
    const double top = std::max(lambda(2), 0.0);
    Eigen::Matrix<double, 3, Eigen::Dynamic> L(3, 0);
    if (!(top > 0)) return L;
    for (int k = 0; k < 3; ++k)
      if (lambda(k) > 1e-12 * top) {
        L.conservativeResize(3, L.cols() + 1);
        L.col(L.cols() - 1) = eig.eigenvectors().col(k) * std::sqrt(lambda(k));
      }
    return L;
  }

  /// The common case of one camera for all points (the global camera's term):
  /// every Q_j = c_j Q_ref. Then C splits into one #P x #P block per basis
  /// vector, I + lambda_k D G D with D = diag(sqrt(alpha c)), that does not
  /// depend on the camera when Q_ref is a projection: cached across steps.
  bool build_shared(const std::vector<ConstraintSet::Term>& terms, double alpha, const Eigen::MatrixXd& G,
                    std::uint64_t version) {
    std::size_t ref = 0;
    for (std::size_t j = 1; j < terms.size(); ++j)
      if (terms[j].Q.trace() > terms[ref].Q.trace()) ref = j;
    const double ref_trace = terms[ref].Q.trace();
    if (!(ref_trace > 0)) return false;
    const Eigen::Matrix3d Q_ref = terms[ref].Q / ref_trace;
    Eigen::VectorXd c(static_cast<Eigen::Index>(terms.size()));
    for (std::size_t j = 0; j < terms.size(); ++j) {
      c(j) = terms[j].Q.trace();
      if ((terms[j].Q - c(j) * Q_ref).norm() > 1e-12 * std::max(terms[j].Q.norm(), 1e-300)) return false;
    }
    const Eigen::Matrix<double, 3, Eigen::Dynamic> L = factor_term(Q_ref);
    const Eigen::VectorXd lambda = L.colwise().squaredNorm().transpose();
    const Eigen::VectorXd scale = (alpha * c).cwiseSqrt();
    basis_lambda_ = lambda;
    basis_.resize(3, L.cols());
    for (Eigen::Index k = 0; k < L.cols(); ++k) basis_.col(k) = L.col(k) / std::sqrt(lambda(k));
    // alpha r_j = sqrt(alpha c_j) sum_k sqrt(lambda_k) basis_k w_jk.
    shared_w_.resize(static_cast<Eigen::Index>(terms.size()), L.cols());
    for (std::size_t j = 0; j < terms.size(); ++j)
      for (Eigen::Index k = 0; k < L.cols(); ++k)
        shared_w_(j, k) = scale(j) > 0 ? basis_.col(k).dot(alpha * terms[j].r) / (scale(j) * std::sqrt(lambda(k))) : 0.0;
    // Blocks of equal lambda (a projection's are all 1) share one factor.
    std::vector<double> wanted;
    block_of_.assign(static_cast<std::size_t>(L.cols()), 0);
    for (Eigen::Index k = 0; k < L.cols(); ++k) {
      std::size_t b = 0;
      while (b < wanted.size() && std::abs(wanted[b] - lambda(k)) > 1e-12 * lambda(k)) ++b;
      if (b == wanted.size()) wanted.push_back(lambda(k));
      block_of_[k] = b;
    }
    const bool cached = shared_ && version == version_ && scale.size() == scale_.size() && scale == scale_ &&
                        wanted.size() == block_lambda_.size() &&
                        std::equal(wanted.begin(), wanted.end(), block_lambda_.begin(),
                                   [](double a, double b) { return std::abs(a - b) <= 1e-12 * b; });
    if (!cached) {
      blocks_.clear();
      for (double l : wanted) {
        Eigen::MatrixXd C = l * (scale.asDiagonal() * G * scale.asDiagonal());
        C.diagonal().array() += 1.0;
        blocks_.emplace_back(C);
      }
      block_lambda_ = wanted;
      scale_ = scale;
      version_ = version;
    }
    shared_ = true;
    return true;
  }

  /// Most terms a multiple of one matrix (the features under one camera) and
  /// a few not (outline pairs, another photo's features, a point with both):
  /// C = [C_ss C_so; C_os C_oo] with C_ss the shared blocks of build_shared,
  /// kept across steps while the shared points and weights stay, and the
  /// rest through the Schur complement C_oo - C_os C_ss^-1 C_so (R_o x R_o,
  /// SPD like C: Cholesky).
  bool build_two_level(const std::vector<ConstraintSet::Term>& terms, double alpha, const Eigen::MatrixXd& G,
                       const std::vector<Eigen::Index>& slots) {
    const std::size_t P = terms.size();
    if (P < 8) return false;
    // The reference: the first term's or the largest one's, whichever more terms are multiples of.
    std::vector<std::size_t> best_group;
    Eigen::Matrix3d best_ref;
    std::size_t largest = 0;
    for (std::size_t j = 1; j < P; ++j)
      if (terms[j].Q.trace() > terms[largest].Q.trace()) largest = j;
    for (std::size_t candidate : {std::size_t(0), largest}) {
      const double trace = terms[candidate].Q.trace();
      if (!(trace > 0)) continue;
      const Eigen::Matrix3d ref = terms[candidate].Q / trace;
      std::vector<std::size_t> group;
      for (std::size_t j = 0; j < P; ++j) {
        const double c = terms[j].Q.trace();
        if (c > 0 && (terms[j].Q - c * ref).norm() <= 1e-12 * terms[j].Q.norm()) group.push_back(j);
      }
      if (group.size() > best_group.size()) best_group = std::move(group), best_ref = ref;
    }
    if (best_group.size() < 8 || best_group.size() == P) return false;

    shared_index_ = best_group;
    other_index_.clear();
    {
      std::vector<std::uint8_t> in(P, 0);
      for (std::size_t j : shared_index_) in[j] = 1;
      for (std::size_t j = 0; j < P; ++j)
        if (!in[j]) other_index_.push_back(j);
    }
    const auto Ps = static_cast<Eigen::Index>(shared_index_.size());
    const Eigen::Matrix<double, 3, Eigen::Dynamic> L = factor_term(best_ref);
    const Eigen::VectorXd lambda = L.colwise().squaredNorm().transpose();
    basis_lambda_ = lambda;
    basis_.resize(3, L.cols());
    for (Eigen::Index k = 0; k < L.cols(); ++k) basis_.col(k) = L.col(k) / std::sqrt(lambda(k));
    Eigen::VectorXd scale(Ps);
    for (Eigen::Index a = 0; a < Ps; ++a) scale(a) = std::sqrt(alpha * terms[shared_index_[a]].Q.trace());
    std::vector<double> wanted;
    block_of_.assign(static_cast<std::size_t>(L.cols()), 0);
    for (Eigen::Index k = 0; k < L.cols(); ++k) {
      std::size_t b = 0;
      // Equal to rounding: a projection's two eigenvalues, which the direct 3 x 3
      // eigensolver gives to about 1e-8 only, take one block.
      while (b < wanted.size() && std::abs(wanted[b] - lambda(k)) > 1e-6 * lambda(k)) ++b;
      if (b == wanted.size()) wanted.push_back(lambda(k));
      block_of_[k] = b;
    }
    // The shared blocks depend only on the shared points' columns (their slots) and weights.
    // A slot's column is its point's while the point keeps the slot: both must match.
    std::vector<Eigen::Index> shared_slots;
    std::vector<SurfacePoint> shared_points;
    for (std::size_t j : shared_index_) shared_slots.push_back(slots[j]), shared_points.push_back(terms[j].point);
    // The weights as the cached blocks have them where they differ by rounding
    // only (a turned camera's projection has the same trace to 1e-15).
    const bool same_scale = scale.size() == scale_.size() && ((scale - scale_).array().abs() <= 1e-12 * scale_.array()).all();
    const bool cached = two_level_cache_ && shared_slots == cached_slots_ && shared_points == cached_points_ &&
                        same_scale && wanted.size() == block_lambda_.size() &&
                        std::equal(wanted.begin(), wanted.end(), block_lambda_.begin(),
                                   [](double a, double b) { return std::abs(a - b) <= 1e-6 * b; });
    if (cached) scale = scale_;
    shared_w_.resize(Ps, L.cols());
    for (Eigen::Index a = 0; a < Ps; ++a)
      for (Eigen::Index k = 0; k < L.cols(); ++k)
        shared_w_(a, k) = basis_.col(k).dot(alpha * terms[shared_index_[a]].r) / (scale(a) * std::sqrt(lambda(k)));
    if (!cached) {
      Eigen::MatrixXd Gss(Ps, Ps);
      for (Eigen::Index a = 0; a < Ps; ++a)
        for (Eigen::Index b = 0; b < Ps; ++b) Gss(a, b) = G(shared_index_[a], shared_index_[b]);
      shared_blocks_.clear();
      for (double l : wanted) {
        Eigen::MatrixXd C = l * (scale.asDiagonal() * Gss * scale.asDiagonal());
        C.diagonal().array() += 1.0;
        shared_blocks_.emplace_back(C);
      }
      block_lambda_ = wanted;
      scale_ = scale;
      cached_slots_ = std::move(shared_slots);
      cached_points_ = std::move(shared_points);
      two_level_cache_ = true;
    }

    // The other terms: a block of columns each, as in the general case.
    const std::size_t Po = other_index_.size();
    L_.resize(Po);
    offset_.assign(Po + 1, 0);
    for (std::size_t o = 0; o < Po; ++o) {
      L_[o] = factor_term(alpha * terms[other_index_[o]].Q);
      offset_[o + 1] = offset_[o] + L_[o].cols();
    }
    const Eigen::Index Ro = offset_[Po];
    w_.resize(Ro);
    for (std::size_t o = 0; o < Po; ++o)
      for (Eigen::Index m = 0; m < L_[o].cols(); ++m)
        w_(offset_[o] + m) = L_[o].col(m).dot(alpha * terms[other_index_[o]].r) / L_[o].col(m).squaredNorm();
    Eigen::MatrixXd Coo = Eigen::MatrixXd::Identity(Ro, Ro);
    for (std::size_t o = 0; o < Po; ++o)
      for (std::size_t q = 0; q < Po; ++q)
        if (L_[o].cols() && L_[q].cols())
          Coo.block(offset_[o], offset_[q], L_[o].cols(), L_[q].cols()) +=
              G(other_index_[o], other_index_[q]) * (L_[o].transpose() * L_[q]);
    // E_k = C_so's rows of basis vector k; X_k = C_k^-1 E_k.
    cross_.assign(static_cast<std::size_t>(L.cols()), Eigen::MatrixXd());
    cross_solved_.assign(static_cast<std::size_t>(L.cols()), Eigen::MatrixXd());
    Eigen::MatrixXd schur = Coo;
    for (Eigen::Index k = 0; k < L.cols(); ++k) {
      Eigen::MatrixXd E(Ps, Ro);
      for (std::size_t o = 0; o < Po; ++o)
        for (Eigen::Index m = 0; m < L_[o].cols(); ++m) {
          const double along = std::sqrt(lambda(k)) * basis_.col(k).dot(L_[o].col(m));
          for (Eigen::Index a = 0; a < Ps; ++a)
            E(a, offset_[o] + m) = scale(a) * G(shared_index_[a], other_index_[o]) * along;
        }
      Eigen::MatrixXd X = shared_blocks_[block_of_[k]].solve(E);
      schur.noalias() -= E.transpose() * X;
      cross_[k] = std::move(E);
      cross_solved_[k] = std::move(X);
    }
    schur_.compute(schur);
    if (schur_.info() != Eigen::Success) return false;
    two_level_ = true;
    return true;
  }

  [[nodiscard]] Eigen::MatrixXd two_level_coefficients(const Eigen::MatrixXd& SY) const {
    const Eigen::Index P = SY.rows(), K = basis_.cols();
    const auto Ps = static_cast<Eigen::Index>(shared_index_.size());
    Eigen::MatrixXd shared_y(Ps, 3);
    for (Eigen::Index a = 0; a < Ps; ++a) shared_y.row(a) = SY.row(static_cast<Eigen::Index>(shared_index_[a]));
    std::vector<Eigen::VectorXd> bs(static_cast<std::size_t>(K));
    Eigen::VectorXd bo(offset_.back());
    for (std::size_t o = 0; o < other_index_.size(); ++o)
      if (L_[o].cols())
        bo.segment(offset_[o], L_[o].cols()) =
            L_[o].transpose() * SY.row(static_cast<Eigen::Index>(other_index_[o])).transpose();
    bo -= w_;
    for (Eigen::Index k = 0; k < K; ++k) {
      const double root = std::sqrt(basis_lambda_(k));
      bs[k] = root * (scale_.asDiagonal() * (shared_y * basis_.col(k))) - shared_w_.col(k);
      bo.noalias() -= cross_solved_[k].transpose() * bs[k];
    }
    const Eigen::VectorXd uo = schur_.solve(bo);
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(P, 3);
    for (Eigen::Index k = 0; k < K; ++k) {
      const double root = std::sqrt(basis_lambda_(k));
      const Eigen::VectorXd us = shared_blocks_[block_of_[k]].solve(bs[k]) - cross_solved_[k] * uo;
      for (Eigen::Index a = 0; a < Ps; ++a)
        c.row(static_cast<Eigen::Index>(shared_index_[a])) += (root * scale_(a) * us(a)) * basis_.col(k).transpose();
    }
    for (std::size_t o = 0; o < other_index_.size(); ++o)
      if (L_[o].cols())
        c.row(static_cast<Eigen::Index>(other_index_[o])) =
            (L_[o] * uo.segment(offset_[o], L_[o].cols())).transpose();
    return c;
  }

  bool shared_ = false;
  // Two levels: the shared points' blocks (kept while their slots and weights stay) and the others' Schur complement.
  bool two_level_ = false, two_level_cache_ = false;
  std::vector<std::size_t> shared_index_, other_index_;
  std::vector<Eigen::Index> cached_slots_;
  std::vector<SurfacePoint> cached_points_;
  std::vector<Eigen::LLT<Eigen::MatrixXd>> shared_blocks_;
  std::vector<Eigen::MatrixXd> cross_, cross_solved_;
  Eigen::LLT<Eigen::MatrixXd> schur_;
  // General: one block of columns per point.
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> L_;
  std::vector<Eigen::Index> offset_;
  Eigen::PartialPivLU<Eigen::MatrixXd> general_;
  Eigen::VectorXd w_;
  // Shared: the unit basis of Q_ref, sqrt(alpha c_j), and a factor per distinct lambda.
  Eigen::Matrix<double, 3, Eigen::Dynamic> basis_;
  Eigen::VectorXd basis_lambda_;
  Eigen::MatrixXd shared_w_; // #P by rank
  Eigen::VectorXd scale_;
  std::vector<std::size_t> block_of_;
  std::vector<double> block_lambda_;
  std::vector<Eigen::PartialPivLU<Eigen::MatrixXd>> blocks_;
  std::uint64_t version_ = 0;
};


struct Deformer::Impl {
  Eigen::MatrixXd V0;
  std::vector<std::uint8_t> movable;
  Eigen::VectorXd mass;
  // Edge weights (clamped cotangents) as adjacency lists.
  std::vector<int> adj_start, adj_index;
  std::vector<double> adj_weight;
  std::vector<std::vector<int>> colours; // no two neighbours share a colour
  SpMat detail;                          // the detail term's matrix (ARAP Laplacian [+ bending] or K M^-1 K)
  Eigen::MatrixXd rest_laplacian;        // K M^-1 K V0 (Laplacian mode)
  SpMat cotan;                           // K of the curvature normals (degenerate faces left out, but in Laplacian mode)
  Eigen::VectorXd inv_mass;
  Eigen::MatrixXd rest_edge_sum;         // sum over i's edges of w_ij (v0_i - v0_j)
  Eigen::MatrixXd rest_normals;          // M^-1 K V0: rest mean-curvature normals (Arap bending)
  double lambda = 0;                     // bending weight (Arap)
  double gamma = 0;                      // rotation smoothness weight (SrArap)
  bool similar = false;                  // Asap: the local transforms are scaled rotations
  double scale_smoothness = 0, scale_prior = 0;
  Eigen::VectorXd rest_norm;             // Asap: sum_k w_k |e0_k|^2 (+ the bending term's |n0|^2), per vertex

  // Caches that depend only on the rest shape, the settings and the constraint points.
  std::unique_ptr<LinearSolver> solver;         // A = (1 - alpha) detail + anchor M, the same for x, y, z
  Eigen::MatrixXd Z;                            // A^-1 s_j for the points of slot_point (#V by #slots)
  std::vector<SurfacePoint> slot_point;         // the point of each of Z's columns
  std::vector<std::uint64_t> slot_used;         // the columns_version that last used each slot
  std::vector<Eigen::Index> term_slot;          // the slot of each term of the last deform()
  std::size_t columns_solved = 0;               // back-substitutions for points so far
  Eigen::MatrixXd G;                            // S A^-1 S^T (#terms by #terms)
  SpMat S;                                      // #points by #V
  std::uint64_t columns_version = 0;            // changes with Z and G
  LowRankUpdate update;                         // the photo term's capacitance matrix
  double anchor_raise = 1;                      // the anchor's factor that made A positive definite
  long failed_vertex = -1;                      // where A first broke down, when it was raised

  [[nodiscard]] Eigen::Index n() const { return V0.rows(); }

  void factor(const DeformSettings& s) {
    if (solver && solver->is_factored()) return;
    // The anchor pulls each vertex to where the round starts it: a stronger
    // one slows the steps but leaves where they converge. Raised only where
    // the factorisation's rounding outweighs it (a mesh's needles, a huge
    // bending weight), so that such a mesh solves instead of stopping.
    for (const double raise : {1.0, 1e2, 1e4}) {
      SpMat matrix = (1 - s.alpha) * detail;
      for (Eigen::Index i = 0; i < n(); ++i) matrix.coeffRef(i, i) += raise * s.anchor * mass(i);
      fix_rows(matrix, movable);
      auto fresh = make_linear_solver(s.linear_solver);
      try {
        fresh->factor(matrix, false, "deformation");
      } catch (const NotPositiveDefinite& e) {
        if (raise == 1e4) throw;
        if (raise == 1.0) failed_vertex = e.row();
        continue;
      }
      anchor_raise = raise;
      solver = std::move(fresh);
      return;
    }
  }

  /// Z and G for the points of `terms`. Z keeps its storage and its columns
  /// from step to step: a point seen before, in the last step or in one of
  /// the slots left over since, costs nothing; a new one takes the slot
  /// unused the longest and one back-substitution.
  void require_columns(const std::vector<ConstraintSet::Term>& terms) {
    const bool same = terms.size() == term_slot.size() &&
                      std::equal(terms.begin(), terms.end(), term_slot.begin(),
                                 [&](const ConstraintSet::Term& t, Eigen::Index k) { return t.point == slot_point[k]; });
    if (same) return;
    ++columns_version;
    std::map<SurfacePoint, Eigen::Index, SurfacePointLess> known;
    for (std::size_t k = 0; k < slot_point.size(); ++k) known.emplace(slot_point[k], static_cast<Eigen::Index>(k));
    const Eigen::Index P = static_cast<Eigen::Index>(terms.size());
    term_slot.assign(static_cast<std::size_t>(P), -1);
    std::vector<Eigen::Index> missing;
    for (Eigen::Index j = 0; j < P; ++j) {
      const auto it = known.find(terms[j].point);
      if (it != known.end() && slot_used[it->second] != columns_version) {
        term_slot[j] = it->second;
        slot_used[it->second] = columns_version;
      } else {
        missing.push_back(j);
      }
    }
    if (!missing.empty()) {
      // Free slots, the longest unused first; then new ones.
      std::vector<Eigen::Index> free;
      for (std::size_t k = 0; k < slot_used.size(); ++k)
        if (slot_used[k] != columns_version) free.push_back(static_cast<Eigen::Index>(k));
      std::sort(free.begin(), free.end(), [&](Eigen::Index a, Eigen::Index b) { return slot_used[a] < slot_used[b]; });
      const Eigen::Index grow = std::max<Eigen::Index>(0, static_cast<Eigen::Index>(missing.size() - free.size()));
      if (grow > 0) {
        const Eigen::Index old_cols = Z.cols();
        Z.conservativeResize(n(), old_cols + grow);
        for (Eigen::Index k = old_cols; k < Z.cols(); ++k) {
          free.push_back(k);
          slot_point.emplace_back();
          slot_used.push_back(0);
        }
      }
      // A chunk of columns at a time: the right-hand sides and their solutions
      // are two #V-tall temporaries, which for all 86 features at once cost
      // more than Z itself.
      constexpr std::size_t chunk = 32;
      for (std::size_t begin = 0; begin < missing.size(); begin += chunk) {
        const std::size_t count = std::min(chunk, missing.size() - begin);
        Eigen::MatrixXd columns = Eigen::MatrixXd::Zero(n(), static_cast<Eigen::Index>(count));
        for (std::size_t m = 0; m < count; ++m) {
          const SurfacePoint& p = terms[missing[begin + m]].point;
          for (int k = 0; k < 3; ++k) columns(p.vertices(k), static_cast<Eigen::Index>(m)) += p.bary(k);
        }
        const Eigen::MatrixXd solved = solver->solve(columns);
        for (std::size_t m = 0; m < count; ++m) {
          const Eigen::Index slot = free[begin + m];
          Z.col(slot) = solved.col(static_cast<Eigen::Index>(m));
          slot_point[slot] = terms[missing[begin + m]].point;
          slot_used[slot] = columns_version;
          term_slot[missing[begin + m]] = slot;
        }
      }
      columns_solved += missing.size();
    }
    S = selection_matrix(terms, n());
    // G = S Z for the terms' own columns, read at each point's three vertices:
    // P x P x 3, where the sparse product would sweep all of Z (every slot, every vertex).
    G.resize(P, P);
    for (Eigen::Index l = 0; l < P; ++l) {
      const auto column = Z.col(term_slot[static_cast<std::size_t>(l)]);
      for (Eigen::Index j = 0; j < P; ++j) {
        const SurfacePoint& p = terms[static_cast<std::size_t>(j)].point;
        G(j, l) = p.bary(0) * column(p.vertices(0)) + p.bary(1) * column(p.vertices(1)) + p.bary(2) * column(p.vertices(2));
      }
    }
  }

  /// Z times per-term coefficients (#terms rows): Z's columns are in slot order.
  [[nodiscard]] Eigen::MatrixXd z_times(const Eigen::MatrixXd& per_term) const {
    Eigen::MatrixXd per_slot = Eigen::MatrixXd::Zero(Z.cols(), per_term.cols());
    for (std::size_t j = 0; j < term_slot.size(); ++j) per_slot.row(term_slot[j]) = per_term.row(static_cast<Eigen::Index>(j));
    return tall_times_narrow(Z, per_slot);
  }

  Eigen::MatrixXd arap_rhs(const std::vector<Eigen::Matrix3d>& rotations) const {
    Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n(), 3);
    if (lambda > 0) {
      Eigen::MatrixXd turned(n(), 3);
      for (Eigen::Index i = 0; i < n(); ++i) turned.row(i) = (rotations[i] * rest_normals.row(i).transpose()).transpose();
      b = lambda * (cotan * turned);
    }
    parallel_for(n(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        // sum_k w_k (R_i + R_j) e0_k / 2, with sum_k w_k e0_k kept from the rest shape.
        Eigen::Vector3d sum = rotations[i] * rest_edge_sum.row(i).transpose();
        for (int k = adj_start[i]; k < adj_start[i + 1]; ++k) {
          const int j = adj_index[k];
          const Eigen::Vector3d e0 = (V0.row(i) - V0.row(j)).transpose();
          sum += adj_weight[k] * (rotations[j] * e0);
        }
        b.row(i) += 0.5 * sum.transpose();
      }
    });
    return b;
  }

  /// Asap: smooths the fitted log-scales across the mesh (Jacobi sweeps of the
  /// scale term's normal equations) and scales each rotation by its result.
  void apply_smooth_scales(const Eigen::VectorXd& fitted, std::vector<Eigen::Matrix3d>& rotations) const {
    Eigen::VectorXd x = fitted, next(n());
    for (int sweep = 0; sweep < 12; ++sweep) {
      for (Eigen::Index i = 0; i < n(); ++i) {
        double total = 0, sum = 0;
        for (int k = adj_start[i]; k < adj_start[i + 1]; ++k) {
          total += adj_weight[k];
          sum += adj_weight[k] * x(adj_index[k]);
        }
        const double neighbours = total > 0 ? sum / total : x(i);
        next(i) = movable[i] ? (fitted(i) + scale_smoothness * neighbours) / (1 + scale_smoothness + scale_prior) : 0.0;
      }
      x.swap(next);
    }
    for (Eigen::Index i = 0; i < n(); ++i)
      if (movable[i]) rotations[i] *= std::exp(x(i));
  }

  void fit_rotations(const Eigen::MatrixXd& V, std::vector<Eigen::Matrix3d>& rotations) const {
    Eigen::VectorXd log_scale = Eigen::VectorXd::Zero(similar ? n() : 0);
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
            // Fixed-size edge vectors: a row of a dynamic matrix would make this a dynamic outer product.
            const Eigen::Vector3d e = (V.row(i) - V.row(j)).transpose();
            const Eigen::Vector3d e0 = (V0.row(i) - V0.row(j)).transpose();
            C += adj_weight[k] * e * e0.transpose();
          }
          if (lambda > 0) {
            const Eigen::Vector3d n = normals.row(i).transpose(), n0 = rest_normals.row(i).transpose();
            C += 2.0 * lambda * mass(i) * n * n0.transpose();
          }
          rotations[i] = closest_rotation(C);
          // The best uniform scale for that rotation: trace(R^T C) / sum w |e0|^2.
          if (similar) log_scale(i) = std::log(std::clamp((rotations[i].transpose() * C).trace() / rest_norm(i), 0.2, 5.0));
        }
      }, 256);
      if (similar) apply_smooth_scales(log_scale, rotations);
      return;
    }
    // SR-ARAP: a Gauss-Seidel sweep, colour by colour, reading the neighbours' rotations.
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

Deformer::Deformer(const Eigen::MatrixXd& V0, const ShapeOperators& operators,
                   std::vector<std::uint8_t> movable, const DeformSettings& settings)
    : impl_(std::make_unique<Impl>()), settings_(settings) {
  auto& d = *impl_;
  d.V0 = V0;
  d.movable = std::move(movable);
  d.mass = operators.mass;
  const Eigen::Index nv = V0.rows();
  const SpMat& K = operators.cotan;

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
  d.rest_edge_sum = Eigen::MatrixXd::Zero(nv, 3);
  for (Eigen::Index i = 0; i < nv; ++i)
    for (int k = d.adj_start[i]; k < d.adj_start[i + 1]; ++k)
      d.rest_edge_sum.row(i) += d.adj_weight[k] * (V0.row(i) - V0.row(d.adj_index[k]));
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

  // Laplacian mode's detail term is K M^-1 K alone: without the degenerate
  // faces a vertex of only such faces would be held by nothing but the anchor.
  d.cotan = operators.curvature.size() && settings.mode != DeformMode::Laplacian ? operators.curvature : K;
  d.inv_mass = d.mass.cwiseInverse();
  if (settings.mode == DeformMode::Laplacian) {
    d.detail = d.cotan * d.inv_mass.asDiagonal() * d.cotan;
    d.rest_laplacian = d.detail * V0;
  } else {
    d.detail.resize(nv, nv);
    d.detail.setFromTriplets(arap.begin(), arap.end());
    if (settings.mode == DeformMode::SrArap) {
      d.gamma = settings.bending * operators.area;
    } else if (settings.bending > 0) {
      d.lambda = settings.bending * operators.area;
      d.rest_normals = d.inv_mass.asDiagonal() * (d.cotan * V0);
      d.detail += d.lambda * SpMat(d.cotan * d.inv_mass.asDiagonal() * d.cotan);
    }
    if (settings.mode == DeformMode::Asap) {
      d.similar = true;
      d.scale_smoothness = settings.scale_smoothness;
      d.scale_prior = settings.scale_prior;
      d.rest_norm = Eigen::VectorXd::Zero(nv);
      for (Eigen::Index i = 0; i < nv; ++i) {
        for (int k = d.adj_start[i]; k < d.adj_start[i + 1]; ++k)
          d.rest_norm(i) += d.adj_weight[k] * (V0.row(i) - V0.row(d.adj_index[k])).squaredNorm();
        if (d.lambda > 0) d.rest_norm(i) += 2.0 * d.lambda * d.mass(i) * d.rest_normals.row(i).squaredNorm();
        d.rest_norm(i) = std::max(d.rest_norm(i), 1e-300);
      }
    }
  }
}

Deformer::~Deformer() = default;

std::vector<Eigen::Matrix3d> Deformer::fit_rotations(const Eigen::MatrixXd& V,
                                                     std::vector<Eigen::Matrix3d> rotations) const {
  rotations.resize(impl_->n(), Eigen::Matrix3d::Identity());
  if (settings_.mode != DeformMode::Laplacian) impl_->fit_rotations(V, rotations);
  return rotations;
}

Deformer::Result Deformer::deform(const Eigen::MatrixXd& V, const std::vector<Eigen::Matrix3d>& rotations,
                                  const ConstraintSet& photo, std::stop_token stop) const {
  auto& d = *impl_;
  const double alpha = settings_.alpha;
  const Eigen::Index nv = d.n();
  d.factor(settings_);
  throw_if_cancelled(stop);

  // The photo term alpha sum_j x_j^T Q_j x_j - 2 r_j^T x_j, x_j = s_j^T X (LowRankUpdate).
  const auto& terms = photo.terms();
  const bool has_photo = alpha > 0 && !terms.empty();
  if (has_photo) {
    d.require_columns(terms);
    throw_if_cancelled(stop);
    d.update.build(terms, alpha, d.G, d.columns_version, d.term_slot);
  }

  Result result;
  result.rotations = rotations;
  result.rotations.resize(nv, Eigen::Matrix3d::Identity());
  Eigen::MatrixXd current = V;
  const int rounds = settings_.mode == DeformMode::Laplacian ? 1 : std::max(1, settings_.arap_iterations);
  for (int round = 0; round < rounds; ++round) {
    Eigen::MatrixXd detail_rhs;
    if (settings_.mode == DeformMode::Laplacian) {
      detail_rhs = d.rest_laplacian;
    } else {
      d.fit_rotations(current, result.rotations);
      throw_if_cancelled(stop);
      detail_rhs = d.arap_rhs(result.rotations);
      throw_if_cancelled(stop);
    }
    // The detail and anchor terms here; the photo term's right-hand side enters through the update.
    Eigen::MatrixXd rhs = (1 - alpha) * detail_rhs + d.anchor_raise * settings_.anchor * (d.mass.asDiagonal() * current);
    for (Eigen::Index i = 0; i < nv; ++i)
      if (!d.movable[i]) rhs.row(i) = current.row(i);
    Eigen::MatrixXd solved = d.solver->solve(rhs);
    throw_if_cancelled(stop);
    if (has_photo) solved -= d.z_times(d.update.coefficients(d.S * solved));
    current = std::move(solved);
  }
  result.V = std::move(current);
  result.detail = detail_energy(result.V, result.rotations);
  return result;
}

std::size_t Deformer::columns_solved() const { return impl_->columns_solved; }

Deformer::AnchorRaise Deformer::anchor_raise() const { return {impl_->anchor_raise, impl_->failed_vertex}; }

double Deformer::detail_energy(const Eigen::MatrixXd& V, const std::vector<Eigen::Matrix3d>& rotations) const {
  const auto& d = *impl_;
  if (settings_.mode == DeformMode::Laplacian) {
    const Eigen::MatrixXd U = V - d.V0;
    return (U.transpose() * (d.detail * U)).trace();
  }
  // Missing rotations are identities (a shape never deformed).
  std::vector<Eigen::Matrix3d> identities;
  if (static_cast<Eigen::Index>(rotations.size()) < d.n()) identities.assign(d.n(), Eigen::Matrix3d::Identity());
  const std::vector<Eigen::Matrix3d>& R = identities.empty() ? rotations : identities;
  double energy = 0;
  if (d.lambda > 0) {
    const Eigen::MatrixXd normals = d.inv_mass.asDiagonal() * (d.cotan * V);
    for (Eigen::Index i = 0; i < d.n(); ++i)
      energy += d.lambda * d.mass(i) * (normals.row(i).transpose() - R[i] * d.rest_normals.row(i).transpose()).squaredNorm();
  }
  for (Eigen::Index i = 0; i < d.n(); ++i)
    for (int k = d.adj_start[i]; k < d.adj_start[i + 1]; ++k) {
      const int j = d.adj_index[k];
      const Eigen::Vector3d e = (V.row(i) - V.row(j)).transpose();
      const Eigen::Vector3d e0 = (d.V0.row(i) - d.V0.row(j)).transpose();
      double term = (e - R[i] * e0).squaredNorm();
      if (d.gamma > 0) term += d.gamma * (R[i] - R[j]).squaredNorm();
      energy += 0.5 * d.adj_weight[k] * term;
    }
  return energy;
}

} // namespace morphotex::core
