#include "core/linear_solver.h"

#include "core/error.h"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include <string>

namespace morphotex::core {

namespace {

using SpMat = Eigen::SparseMatrix<double>;

/// Any Eigen sparse Cholesky-like decomposition with analyzePattern/factorize/solve.
template <typename Decomposition>
class EigenSolver final : public LinearSolver {
public:
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const override { return decomposition_.solve(B); }

protected:
  void analyze(const SpMat& A) override { decomposition_.analyzePattern(A); }
  bool factorize(const SpMat& A) override {
    decomposition_.factorize(A);
    return decomposition_.info() == Eigen::Success;
  }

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
    analyze(A);
    ++analyses_;
    analyzed_ = true;
    rows_ = A.rows();
  }
  if (!factorize(A)) throw SolverError(std::string(what) + ": the system matrix is not positive definite");
  factored_ = true;
}

std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind) {
  if (kind == LinearSolverKind::SimplicialLdlt)
    return std::make_unique<EigenSolver<Eigen::SimplicialLDLT<SpMat, Eigen::Lower>>>();
  return std::make_unique<EigenSolver<Eigen::CholmodDecomposition<SpMat, Eigen::Lower>>>();
}

} // namespace morphotex::core
