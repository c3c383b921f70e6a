#pragma once

// The seam between the core and its sparse solvers: every symmetric positive
// definite system (the heat method's two, the deformation's) goes through
// LinearSolver, so that an iterative or reduced solve can stand in for the
// direct factorisation without touching the callers.
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <string_view>
#include <vector>

namespace morphotex::core {

enum class LinearSolverKind {
  Cholmod,      ///< CHOLMOD's supernodal Cholesky (SuiteSparse): BLAS-3 on many right-hand sides
  SimplicialLdlt ///< Eigen's SimplicialLDLT with AMD ordering: no external library, slower
};

/// "cholmod" or "ldlt"; \throw InputError for another name
[[nodiscard]] LinearSolverKind parse_linear_solver(std::string_view name);
[[nodiscard]] const char* to_string(LinearSolverKind kind);

/// Solves A X = B for a symmetric positive definite A (its lower triangle is read).
class LinearSolver {
public:
  virtual ~LinearSolver() = default;
  /// Orders and factors A. A later matrix of the same sparsity pattern needs
  /// only factor(A, /*same_pattern=*/true), which skips the ordering.
  /// \throw NotPositiveDefinite when A is not: `what` names the system, and
  /// the message the row (a vertex) where the factorisation broke down
  void factor(const Eigen::SparseMatrix<double>& A, bool same_pattern, const char* what);
  [[nodiscard]] virtual Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const = 0;
  [[nodiscard]] bool is_factored() const { return factored_; }
  [[nodiscard]] Eigen::Index rows() const { return rows_; }
  /// How many times a sparsity pattern was analysed so far.
  [[nodiscard]] int analyses() const { return analyses_; }
  /// How many of those analyses computed a fill-reducing ordering (the rest used one given).
  [[nodiscard]] int orderings() const { return orderings_; }

  /// The fill-reducing ordering of the last analysis (row k of the factor is
  /// row order[k] of A); empty before one, or for a solver that keeps none.
  [[nodiscard]] virtual std::vector<int> ordering() const = 0;
  /// Later analyses use this ordering instead of computing one: another
  /// system of the same pattern then costs only its symbolic analysis. Not
  /// for another pattern, even one a few edges larger: an edge across one
  /// of the ordering's separators can multiply the fill. Empty: compute one.
  void set_ordering(std::vector<int> order) { given_order_ = std::move(order); }

protected:
  /// \param order empty, or a permutation of A's rows to use instead of computing one
  virtual void analyze(const Eigen::SparseMatrix<double>& A, const std::vector<int>& order) = 0;
  /// Returns false when A is not positive definite.
  virtual bool factorize(const Eigen::SparseMatrix<double>& A) = 0;
  /// After a failed factorize: the row of A where it broke down, -1 if unknown.
  [[nodiscard]] virtual Eigen::Index failed_row() const = 0;

private:
  bool analyzed_ = false, factored_ = false;
  int analyses_ = 0, orderings_ = 0;
  Eigen::Index rows_ = 0;
  std::vector<int> given_order_;
};

[[nodiscard]] std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind);

} // namespace morphotex::core
