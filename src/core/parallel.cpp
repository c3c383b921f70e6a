#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#include "core/error.h"

#include <dlfcn.h>
#include <malloc.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <string>

namespace morphotex::core {

void keep_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
}

namespace {
using SetThreads = void (*)(int);
// Looked up at run time: present when the BLAS is OpenBLAS and when CHOLMOD
// brought in OpenMP, absent otherwise.
SetThreads find_setter(const char* name) { return reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, name)); }
} // namespace

void limit_blas_threads() {
  static const SetThreads openblas = find_setter("openblas_set_num_threads");
  static const SetThreads omp = find_setter("omp_set_num_threads");
  static const bool blas_done = [] {
    if (openblas) openblas(1);
    return true;
  }();
  (void)blas_done;
  // OpenMP's thread count is per calling thread: set it on each one.
  thread_local const bool omp_done = [] {
    if (omp) omp(1);
    return true;
  }();
  (void)omp_done;
}

namespace {
/// Under an address-space limit every parallel_for runs on one thread: each
/// thread that calls the BLAS at the same time needs a workspace of its own.
std::atomic<bool> one_workspace{false};
} // namespace

void reserve_blas_workspace() {
  struct rlimit limit {};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return;
  limit_blas_threads(); // one BLAS thread: one workspace
  one_workspace = true;
  // Room for the workspace and what the first steps allocate beside it.
  constexpr std::size_t kRoom = std::size_t{192} << 20;
  void* probe = ::mmap(nullptr, kRoom, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (probe == MAP_FAILED)
    throw EnvironmentError("not enough memory: the address-space limit (ulimit -v) of " +
                           std::to_string(limit.rlim_cur >> 20) +
                           " MiB leaves no room for the linear algebra's workspace (128 MiB)");
  ::munmap(probe, kRoom);
  // A 1 x 1 Cholesky factorisation: OpenBLAS maps its workspace and keeps it.
  using Potrf = void (*)(const char*, const int*, double*, const int*, int*);
  if (const auto potrf = reinterpret_cast<Potrf>(dlsym(RTLD_DEFAULT, "dpotrf_"))) {
    const int n = 1;
    int info = 0;
    double a = 1;
    potrf("L", &n, &a, &n, &info);
  }
}

void check_address_space(std::size_t bytes, const std::string& what) {
  struct rlimit limit {};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return;
  const std::size_t room = bytes + (std::size_t{128} << 20);
  void* probe = ::mmap(nullptr, room, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (probe == MAP_FAILED)
    throw EnvironmentError("not enough memory: " + what + " needs about " + std::to_string(room >> 20) +
                           " MiB more than the address-space limit (ulimit -v) of " +
                           std::to_string(limit.rlim_cur >> 20) + " MiB leaves");
  ::munmap(probe, room);
}

namespace {
std::atomic<int> requested_threads{0};
}

void set_thread_count(int threads) { requested_threads = std::max(0, threads); }

int thread_count() {
  if (one_workspace) return 1;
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
