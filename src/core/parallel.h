#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace morphotex::core {

/// Caps the worker threads of parallel_for (0 = all hardware threads).
void set_thread_count(int threads);

/// Number of threads parallel_for uses.
[[nodiscard]] int thread_count();

/// Keeps the BLAS under the sparse factorisations single-threaded: its
/// spinning worker threads would compete with parallel_for for the cores, and
/// the dense blocks of these factors are too small to gain from them.
void limit_blas_threads();

/// Process-wide allocator tuning for programs that run many steps: every step
/// frees and reallocates large temporaries, which glibc would hand back to the
/// system and fault in again page by page (about half the time of a distance
/// update on a virtual machine). Keeps freed memory for reuse instead. Call
/// once, early in main; the library never calls it itself.
void keep_freed_memory();

/// Under an address-space limit (`ulimit -v`), makes the BLAS take its
/// workspace now, while the process is small: OpenBLAS maps 128 MiB per
/// thread on first use and, when that mapping fails later, retries for ever.
/// Under such a limit parallel_for then runs on one thread (each thread that
/// calls the BLAS at once needs a workspace of its own). Without a limit it
/// does nothing. Call once, early in main.
/// \throw EnvironmentError "not enough memory: ..." when the limit leaves no room for it
void reserve_blas_workspace();

/// Under an address-space limit, refuses at once a solve that would not fit:
/// `bytes` (an estimate of what it allocates) and room for a second BLAS
/// workspace must be free, or OpenBLAS may spin for ever when it runs out.
/// Without a limit it does nothing.
/// \throw EnvironmentError "not enough memory: ..."
void check_address_space(std::size_t bytes, const std::string& what);

/// Calls body(begin, end) on disjoint chunks covering [0, n), in parallel.
/// Small ranges run on the calling thread.
void parallel_for(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body,
                  std::size_t min_chunk = 1024);

} // namespace morphotex::core
