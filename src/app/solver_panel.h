#pragma once

#include <optional>

#include "app/scene_model.h"

namespace morphotex::app {

/// The Solver panel: Eq. 1's sliders (alpha, beta, epsilon, the outline
/// weight), the iteration limit and the deformation mode, where a change
/// solves from, Run / Pause / Step / Reset / Defaults, the energy curve and
/// the last step's phases. Holds nothing: it reads the model and sends it commands.
class SolverPanel {
public:
  /// \param upload_ms what the window's last upload of a snapshot took
  void build(SceneModel& model, double upload_ms);

private:
  /// The parameters when a slider was grabbed: its whole drag is one undoable edit.
  std::optional<core::SolverParams> before_drag_;
};

} // namespace morphotex::app
