#pragma once

// What the status bar says about the solve: running, converged, or stopped
// without converging (the iteration limit, a rising energy). No GL.

#include "app/solver_worker.h"

#include <string>
#include <vector>

namespace morphotex::app {

/// \param limit the iteration limit the solve runs to
/// \param energies the energy of each step shown so far (the plot's history)
[[nodiscard]] std::string describe_progress(const SolverWorker::Status& status, int limit,
                                            const std::vector<float>& energies);

} // namespace morphotex::app
