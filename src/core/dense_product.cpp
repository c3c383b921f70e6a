#include "core/dense_product.h"

#include "core/parallel.h"

#include <cblas.h>

#include <cassert>

namespace morphotex::core {

Eigen::MatrixXd tall_times_narrow(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  assert(A.cols() == B.rows());
  const Eigen::Index n = A.rows(), inner = A.cols(), k = B.cols();
  Eigen::MatrixXd product(n, k);
  if (n == 0 || k == 0) return product;
  if (inner == 0) return product.setZero();
  limit_blas_threads(); // the parallelism is ours: one BLAS thread per block
  parallel_for(
      static_cast<std::size_t>(n),
      [&](std::size_t begin, std::size_t end) {
        const auto rows = static_cast<int>(end - begin);
        cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, rows, static_cast<int>(k),
                    static_cast<int>(inner), 1.0, A.data() + begin, static_cast<int>(n), B.data(),
                    static_cast<int>(inner), 0.0, product.data() + begin, static_cast<int>(n));
      },
      4096);
  return product;
}

} // namespace morphotex::core
