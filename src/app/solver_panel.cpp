#include "app/solver_panel.h"

#include "app/progress.h"
#include "app/ui_hint.h"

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
  float alpha = float(params.alpha), beta = float(params.beta), epsilon = float(params.epsilon);
  float outline = float(params.silhouette);
  changed |= ImGui::SliderFloat("alpha", &alpha, 0.0f, 1.0f, "%.3f");
  drag();
  hint("How far the shape follows the photo: E = (1 - alpha) E_detail + alpha E_photo (the paper's Eq. 1).\n"
       "0 keeps the mesh's shape (texture only); towards 1 the features pull harder than the detail resists.");
  changed |= ImGui::SliderFloat("beta", &beta, 0.25f, 6.0f, "%.2f");
  drag();
  hint("How local each vertex's camera is: weights 1 / (epsilon + D^beta), D the geodesic distance\n"
       "to a feature. Larger beta: the nearest features dominate; smaller: all features blend.");
  changed |= ImGui::SliderFloat("epsilon", &epsilon, 1e-4f, 1.0f, "%.4f", ImGuiSliderFlags_Logarithmic);
  drag();
  hint("Regulariser of the camera weights (in bounding-box diagonals^beta): the weight a feature's\n"
       "own vertex gets is 1 / epsilon. Smaller: cameras pass closer through their features.");
  changed |= ImGui::SliderFloat("outline", &outline, 0.0f, 4.0f, "%.2f");
  drag();
  hint("Pulls the mesh's contour onto the photo subject's outline (its alpha);\n"
       "1 weighs the outline as much as all features together, 0 turns it off");
  int max_pairs = params.silhouette_max_pairs;
  if (ImGui::SliderInt("outline pairs", &max_pairs, 8, 1024, "%d", ImGuiSliderFlags_Logarithmic)) {
    params.silhouette_max_pairs = max_pairs;
    changed = true;
  }
  drag();
  hint("The most contour vertices the outline pulls per step, spread along it (default 64).\n"
       "More fit the outline closer where there are many features; each costs the deformation a column.");
  changed |= ImGui::SliderInt("iterations", &params.iterations, 1, 200);
  drag();
  hint("The iteration limit: the alternation stops here if it has not converged");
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
    params.alpha = alpha;
    params.beta = beta;
    params.epsilon = epsilon;
    params.silhouette = outline;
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
