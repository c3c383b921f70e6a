#pragma once

// What the status bar says about the solve: running, converged, or stopped
// without converging (the iteration limit, a rising energy). No GL.

#include "app/solver_worker.h"

#include <string>
#include <vector>

namespace morphotex::app {

/// A converged solve whose features miss by more than this, on average, is said to fit poorly.
inline constexpr double kPoorFitPixels = 5.0;

/// \param limit the iteration limit the solve runs to
/// \param energies the energy of each step shown so far (the plot's history)
/// \param mean_feature_error photo pixels from each feature's pixel to where
///        the cameras put it, on average (negative: not known)
[[nodiscard]] std::string describe_progress(const SolverWorker::Status& status, int limit,
                                            const std::vector<float>& energies, double mean_feature_error = -1);

} // namespace morphotex::app
