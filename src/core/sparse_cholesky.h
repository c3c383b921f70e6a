#pragma once

// One sparse Cholesky type for the whole core: CHOLMOD (SuiteSparse) through
// Eigen, whose supernodal solve handles many right-hand sides with BLAS-3.
#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>

namespace morphotex::core {

using SparseCholesky = Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>, Eigen::Lower>;

} // namespace morphotex::core
