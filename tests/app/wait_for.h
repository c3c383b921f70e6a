#pragma once
// Polls a condition that another thread makes true (the solver worker's).

#include <chrono>
#include <thread>

namespace morphotex::testing {

/// True as soon as done() is, false if it is not within `limit`.
template <typename Predicate>
bool wait_for(Predicate done, std::chrono::milliseconds limit = std::chrono::milliseconds(20000)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

} // namespace morphotex::testing
