#include "app/progress.h"

#include <chrono>
#include <cstdio>

namespace morphotex::app {

namespace {
/// The energy rose over the last few steps: the alternation is not descending.
bool rising(const std::vector<float>& e) {
  constexpr std::size_t kSteps = 5;
  if (e.size() < kSteps + 1) return false;
  for (std::size_t k = e.size() - kSteps; k < e.size(); ++k)
    if (!(e[k] > e[k - 1])) return false;
  return true;
}
} // namespace

std::string describe_progress(const SolverWorker::Status& status, int limit, const std::vector<float>& energies,
                              double mean_feature_error) {
  char text[200];
  const char* state = status.busy ? "solving" : (status.running ? "running" : "paused");
  if (status.converged) {
    // Converged is not the same as good: say when the texture misses its features.
    std::snprintf(text, sizeof text, "converged | iteration %d", status.iteration);
    if (mean_feature_error > kPoorFitPixels)
      std::snprintf(text, sizeof text, "converged | iteration %d, but the features are %.1f px off on average",
                    status.iteration, mean_feature_error);
  } else if (!status.running && !status.busy && status.iteration >= limit && limit > 0) {
    std::snprintf(text, sizeof text, "stopped at the iteration limit (%d), not converged%s", limit,
                  rising(energies) ? ": the energy was rising" : "");
  } else {
    // A step in flight names its phase once it has taken a moment (a first step on a large mesh: seconds).
    char phase[64] = "";
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - status.step_started).count();
    if (status.busy && status.phase && seconds >= 0.5)
      std::snprintf(phase, sizeof phase, " | %s, %.0f s", status.phase, seconds);
    std::snprintf(text, sizeof text, "%s | iteration %d of %d%s%s", state, status.iteration, limit, phase,
                  rising(energies) ? " | the energy is rising (try a smaller alpha)" : "");
  }
  return text;
}

} // namespace morphotex::app
