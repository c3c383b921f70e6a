#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

// Present when the BLAS is OpenBLAS; null otherwise.
extern "C" void openblas_set_num_threads(int) __attribute__((weak));
// Present when a library brought in OpenMP (CHOLMOD does); null otherwise.
extern "C" void omp_set_num_threads(int) __attribute__((weak));

namespace morphotex::core {

void limit_blas_threads() {
  static const bool done = [] {
    if (openblas_set_num_threads) openblas_set_num_threads(1);
    if (omp_set_num_threads) omp_set_num_threads(1);
    return true;
  }();
  (void)done;
}

namespace {
std::atomic<int> requested_threads{0};
}

void set_thread_count(int threads) { requested_threads = std::max(0, threads); }

int thread_count() {
  const int requested = requested_threads.load();
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

void parallel_for(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body,
                  std::size_t min_chunk) {
  if (n == 0) return;
  const std::size_t threads =
      std::min<std::size_t>(thread_count(), (n + min_chunk - 1) / std::max<std::size_t>(1, min_chunk));
  if (threads <= 1) {
    body(0, n);
    return;
  }
  const std::size_t chunk = (n + threads - 1) / threads;
  std::vector<std::thread> workers;
  workers.reserve(threads - 1);
  for (std::size_t t = 1; t < threads; ++t) {
    const std::size_t begin = t * chunk;
    const std::size_t end = std::min(n, begin + chunk);
    if (begin < end) workers.emplace_back([&body, begin, end] { body(begin, end); });
  }
  body(0, std::min(n, chunk));
  for (auto& worker : workers) worker.join();
}

} // namespace morphotex::core
