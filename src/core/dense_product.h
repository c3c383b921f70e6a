#pragma once

#include <Eigen/Core>

namespace morphotex::core {

/// A B for a tall A (#V by #P) and a narrow B (#P by k, k a few dozen at
/// most): the per-vertex sums over features of the camera fit and the
/// deformation's low-rank correction. Row blocks run in parallel, each one
/// BLAS call, which reads A once where Eigen's product would first copy
/// (pack) all of it.
[[nodiscard]] Eigen::MatrixXd tall_times_narrow(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

} // namespace morphotex::core
