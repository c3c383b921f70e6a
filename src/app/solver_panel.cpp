#include "app/solver_panel.h"

#include "app/progress.h"
#include "app/ui_hint.h"
#include "core/param_table.h"

#include <imgui.h>

#include <cfloat>
#include <string>

namespace morphotex::app {

void SolverPanel::build(SceneModel& model, double upload_ms) {
  core::SolverParams& params = model.mutable_params();
  if (!ImGui::CollapsingHeader("Solver", ImGuiTreeNodeFlags_DefaultOpen)) return;
  bool changed = false;
  const core::SolverParams before_frame = params;
  std::optional<core::SolverParams> finished; // an edit that ends this frame, from these parameters
  // A slider: grabbed, its parameters kept; released after a change, one undoable edit.
  const auto drag = [&] {
    if (ImGui::IsItemActivated()) before_drag_ = before_frame;
    if (ImGui::IsItemDeactivatedAfterEdit() && before_drag_) finished = std::exchange(before_drag_, std::nullopt);
  };
  // A choice (a combo, a checkbox): one undoable edit when made.
  const auto choice = [&](bool made) {
    if (made) finished = before_frame;
    return made;
  };
  // A slider for each setting the table gives one (core/param_table.cpp); it sets every photo's.
  for (const core::ParamInfo& info : core::param_table()) {
    const core::ParamSlider& slider = info.slider;
    if (slider.label.empty()) continue;
    const std::string label(slider.label), format(slider.format);
    const ImGuiSliderFlags flags = slider.logarithmic ? ImGuiSliderFlags_Logarithmic : 0;
    bool moved = false;
    double value = 0;
    if (info.integer()) {
      int v = static_cast<int>(info.get(params));
      moved = ImGui::SliderInt(label.c_str(), &v, static_cast<int>(slider.min), static_cast<int>(slider.max),
                               format.c_str(), flags);
      value = v;
    } else {
      float v = static_cast<float>(info.get(params));
      moved = ImGui::SliderFloat(label.c_str(), &v, static_cast<float>(slider.min), static_cast<float>(slider.max),
                                 format.c_str(), flags);
      value = v;
    }
    if (moved) {
      info.set_everywhere(params, value);
      changed = true;
    }
    drag();
    hint(std::string(slider.hint.empty() ? info.help : slider.hint).c_str());
  }
  int mode = static_cast<int>(params.deform_mode);
  const char* modes[] = {"laplacian", "arap", "sr-arap", "asap"}; // in DeformMode's order
  changed |= choice(ImGui::Combo("deform", &mode, modes, 4));
  hint("laplacian: Laplacian coordinates (the paper's Eq. 3), fast, no rotations;\n"
       "arap: as-rigid-as-possible with bending; sr-arap: smoothed rotations;\n"
       "asap (the default): as-similar-as-possible, arap whose parts may also grow or shrink (a taper, a squat cup)");
  changed |= choice(ImGui::Checkbox("deform the shape", &params.deform));
  hint("Off: texture only, the mesh keeps its shape (as solve --no-deform)");
  int from = model.restart_from_original ? 0 : 1;
  const char* froms[] = {"the original shape", "the current shape"};
  if (ImGui::Combo("restart", &from, froms, 2)) model.restart_from_original = from == 0;
  hint("Where a parameter change starts solving again. The original shape: the same settings always\n"
       "give the same result. The current shape: quicker to settle, but the result remembers the path.\n"
       "Feature edits always go on from the current shape; Reset goes back to the original.");
  if (changed) {
    params.deform_mode = static_cast<core::DeformMode>(mode);
    model.apply_params(model.restart_from_original);
  }
  if (finished) model.record_params_edit(*finished);
  if (ImGui::Button("Run")) model.run();
  hint("Solve until converged or the iteration limit");
  ImGui::SameLine();
  if (ImGui::Button("Pause")) model.pause();
  hint("Stop after the step in flight (cancelled: the shape stays as shown)");
  ImGui::SameLine();
  if (ImGui::Button("Step")) model.step_once();
  hint("One alternation step, then pause");
  ImGui::SameLine();
  if (ImGui::Button("Reset")) {
    model.reset_solve();
    model.say("back to the original shape, paused: Run or Step to solve");
  }
  hint("Back to the original shape, paused");
  ImGui::SameLine();
  if (ImGui::Button("Defaults")) model.reset_params(false);
  hint("alpha, beta, epsilon, outline, outline pairs, iterations and mode back to their defaults\n"
       "(Edit > Parameters as saved goes back to the scene's own)");
  const std::vector<float>& history = model.energy_history();
  if (!history.empty()) {
    // How the solve stands, over the curve itself: the first word of the status bar's line.
    const std::string progress = describe_progress(model.worker().status(), params.iterations, history);
    const char* overlay = progress.rfind("converged", 0) == 0 ? "converged"
                          : progress.rfind("stopped", 0) == 0 ? "not converged: the iteration limit"
                          : progress.find("rising") != std::string::npos ? "rising"
                                                                          : nullptr;
    ImGui::PlotLines("energy", history.data(), static_cast<int>(history.size()), 0, overlay, FLT_MAX, FLT_MAX,
                     ImVec2(0, 60));
    hint("Eq. 1's energy per iteration of this solve: it should fall and level off");
  }
  if (const auto& snapshot = model.snapshot()) {
    ImGui::Text("last step %.1f ms: geodesic %.1f,\ncameras %.1f, deform %.1f, visibility %.1f;\nupload %.1f ms",
                       snapshot->ms.total, snapshot->ms.geodesic, snapshot->ms.cameras, snapshot->ms.deform,
                       snapshot->ms.visibility, upload_ms);
  }
}

} // namespace morphotex::app
