#include "core/linear_solver.h"

#include "core/error.h"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include <new>
#include <string>

namespace morphotex::core {

namespace {

using SpMat = Eigen::SparseMatrix<double>;

/// CHOLMOD's decomposition, quiet (a failure is the caller's to say) and
/// telling where a factorisation stopped.
class CholmodCholesky : public Eigen::CholmodDecomposition<SpMat, Eigen::Lower> {
public:
  CholmodCholesky() {
    cholmod().print = 0;
    // A small system takes the simplicial path, whose LDL^T factors an
    // indefinite matrix without a word: LL^T stops at the first bad pivot.
    cholmod().final_ll = 1;
    // AMD alone: CHOLMOD's default also tries METIS on a matrix with much
    // fill, which on the deformation's 2-ring pattern took 6.8 of the
    // analysis's 7.5 s at 476 k vertices to save 1.4 s of factorisation (at
    // 1.1 M the two come out even; AMD's factor takes 6 % more memory).
    cholmod().nmethods = 1;
    cholmod().method[0].ordering = CHOLMOD_AMD;
    // Simplicial below 70 flops per factor entry (CHOLMOD's default: 40):
    // the lion's heat systems (51 at 7.5 k vertices) then take 15 % less, and
    // the supernodal path wins from the 30 k lion's (95) on (measured).
    cholmod().supernodal_switch = 70;
  }
  /// Eigen's analyzePattern, with an ordering given or computed.
  void analyze(const SpMat& matrix, const std::vector<int>& order) {
    if (order.empty()) {
      analyzePattern(matrix);
      return;
    }
    if (m_cholmodFactor) cholmod_free_factor(&m_cholmodFactor, &cholmod());
    cholmod_sparse A = Eigen::viewAsCholmod(matrix.template selfadjointView<Eigen::Lower>());
    cholmod().nmethods = 1;
    cholmod().method[0].ordering = CHOLMOD_GIVEN;
    m_cholmodFactor = cholmod_analyze_p(&A, const_cast<int*>(order.data()), nullptr, 0, &cholmod());
    cholmod().method[0].ordering = CHOLMOD_AMD;
    throw_if_out_of_memory();
    if (!m_cholmodFactor) throw std::bad_alloc();
    m_isInitialized = true;
    m_info = Eigen::Success;
    m_analysisIsOk = true;
    m_factorizationIsOk = false;
  }
  [[nodiscard]] std::vector<int> ordering() const {
    const cholmod_factor* L = m_cholmodFactor;
    if (!L || !L->Perm) return {};
    const int* perm = static_cast<const int*>(L->Perm);
    return {perm, perm + L->n};
  }
  /// Eigen reads only L->minor: an allocation that failed inside CHOLMOD would pass for success.
  void throw_if_out_of_memory() {
    if (cholmod().status == CHOLMOD_OUT_OF_MEMORY) throw std::bad_alloc();
  }
  /// L->minor is the first column of the permuted matrix that failed; Perm maps it back.
  [[nodiscard]] Eigen::Index failed_row() const {
    const cholmod_factor* L = m_cholmodFactor;
    if (!L || L->minor >= L->n) return -1;
    return L->Perm ? static_cast<const StorageIndex*>(L->Perm)[L->minor] : static_cast<Eigen::Index>(L->minor);
  }
};

/// Eigen's LDL^T: the first pivot that is not positive, in A's own numbering.
class EigenLdlt : public Eigen::SimplicialLDLT<SpMat, Eigen::Lower> {
public:
  void throw_if_out_of_memory() {}
  /// The fallback computes its own AMD ordering every time.
  void analyze(const SpMat& matrix, const std::vector<int>&) { analyzePattern(matrix); }
  [[nodiscard]] std::vector<int> ordering() const { return {}; }
  [[nodiscard]] Eigen::Index failed_row() const {
    const Eigen::VectorXd D = vectorD();
    for (Eigen::Index k = 0; k < D.size(); ++k)
      if (!(D(k) > 0)) return permutationPinv().indices()(k);
    return -1;
  }
};

/// Any Eigen sparse Cholesky-like decomposition with analyzePattern/factorize/solve.
template <typename Decomposition>
class EigenSolver final : public LinearSolver {
public:
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const override { return decomposition_.solve(B); }
  [[nodiscard]] std::vector<int> ordering() const override { return decomposition_.ordering(); }

protected:
  void analyze(const SpMat& A, const std::vector<int>& order) override { decomposition_.analyze(A, order); }
  bool factorize(const SpMat& A) override {
    decomposition_.factorize(A);
    decomposition_.throw_if_out_of_memory();
    // LDL^T takes a negative pivot without complaint: A is not positive definite all the same.
    return decomposition_.info() == Eigen::Success && decomposition_.failed_row() < 0;
  }
  [[nodiscard]] Eigen::Index failed_row() const override { return decomposition_.failed_row(); }

private:
  // Eigen's solve() is const but CHOLMOD's wrapper keeps workspace: one thread per solver.
  mutable Decomposition decomposition_;
};

} // namespace

LinearSolverKind parse_linear_solver(std::string_view name) {
  if (name == "cholmod") return LinearSolverKind::Cholmod;
  if (name == "ldlt") return LinearSolverKind::SimplicialLdlt;
  throw InputError("unknown linear solver '" + std::string(name) + "' (expected cholmod or ldlt)");
}

const char* to_string(LinearSolverKind kind) {
  return kind == LinearSolverKind::Cholmod ? "cholmod" : "ldlt";
}

void LinearSolver::factor(const SpMat& A, bool same_pattern, const char* what) {
  factored_ = false;
  if (!analyzed_ || !same_pattern || A.rows() != rows_) {
    const bool given = given_order_.size() == static_cast<std::size_t>(A.rows());
    analyze(A, given ? given_order_ : std::vector<int>{});
    ++analyses_;
    if (!given || ordering().empty()) ++orderings_;
    analyzed_ = true;
    rows_ = A.rows();
  }
  if (!factorize(A)) {
    const Eigen::Index row = failed_row();
    std::string message = std::string(what) + ": the system matrix is not positive definite";
    if (row >= 0) message += " at vertex " + std::to_string(row);
    throw NotPositiveDefinite(message, static_cast<long>(row));
  }
  factored_ = true;
}

std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind) {
  if (kind == LinearSolverKind::SimplicialLdlt) return std::make_unique<EigenSolver<EigenLdlt>>();
  return std::make_unique<EigenSolver<CholmodCholesky>>();
}

} // namespace morphotex::core
