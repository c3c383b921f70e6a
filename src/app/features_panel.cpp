#include "app/features_panel.h"

#include "app/ui_hint.h"

#include <imgui.h>

#include <cstdio>
#include <vector>

namespace morphotex::app {

double FeaturesPanel::build(SceneModel& model, const Frame& frame, int& selected) {
  const auto& features = model.editor().features();
  int worst = -1;
  double worst_error = -1;
  std::vector<double> errors(features.size(), -1);
  double error_sum = 0;
  int measured = 0;
  for (std::size_t j = 0; j < features.size(); ++j)
    if (auto uv = frame.feature_uv ? frame.feature_uv(features[j]) : std::nullopt) {
      errors[j] = (*uv - features[j].pixel).norm();
      error_sum += errors[j];
      ++measured;
      if (errors[j] > worst_error) {
        worst_error = errors[j];
        worst = static_cast<int>(j);
      }
    }
  const double mean_error = measured > 0 ? error_sum / measured : -1;
  if (!ImGui::CollapsingHeader("Features", ImGuiTreeNodeFlags_DefaultOpen)) return mean_error;
  ImGui::TextWrapped(frame.pair_pending ? "Now click the matching point on the photo (Esc cancels)."
                                          : "Click the mesh, then the photo, to add a pair. Drag a marker "
                                            "to move it; Delete removes the selected one.");
  {
    // Landmark names ("left eye") make a scene readable; renaming is an edit like any other.
    // Always there (disabled with no selection), so that selecting does not move the list.
    const bool any = selected >= 0 && selected < static_cast<int>(features.size());
    char name[64];
    std::snprintf(name, sizeof name, "%s", any ? features[selected].name.c_str() : "");
    ImGui::BeginDisabled(!any);
    // Committed on Enter or when the field loses focus: a typed name is never lost.
    ImGui::InputTextWithHint("name", any ? "name this feature" : "select a row to name it", name, sizeof name);
    if (any && ImGui::IsItemDeactivatedAfterEdit()) model.rename_feature(selected, name);
    ImGui::EndDisabled();
  }
  ImGui::BeginDisabled(features.empty());
  if (ImGui::Button("Clear all") && frame.clear_all) frame.clear_all();
  ImGui::EndDisabled();
  hint("Remove every feature pair (one undoable step: Ctrl+Z)");
  ImGui::SameLine();
  ImGui::BeginDisabled(!model.snapshot() || !model.active_photo().image.has_alpha);
  if (ImGui::Button("Suggest")) model.suggest_features();
  ImGui::EndDisabled();
  hint("Proposes pairs along the photo subject's outline where the model's contour, seen from the\n"
       "global camera, misses it: ghost markers on the photo. Click a ghost to take it as a feature,\n"
       "right-click to drop it. Needs a subject (the photo's alpha or a drawn outline).");
  if (!model.suggestions().empty()) {
    ImGui::SameLine();
    if (ImGui::Button("Accept all")) model.take_suggestions(-1);
    ImGui::SameLine();
    if (ImGui::Button("Drop all")) model.drop_suggestions(-1);
  }
  ImGui::BeginChild("feature list", ImVec2(0, 0), true);
  for (std::size_t j = 0; j < features.size(); ++j) {
    char label[128];
    const char* name = features[j].name.empty() ? "" : features[j].name.c_str();
    if (errors[j] >= 0)
      std::snprintf(label, sizeof label, "%2zu  %-16.16s %6.2f px  (%.0f, %.0f)", j, name, errors[j],
                    features[j].pixel.x(), features[j].pixel.y());
    else
      std::snprintf(label, sizeof label, "%2zu  %-16.16s (%.0f, %.0f)", j, name, features[j].pixel.x(),
                    features[j].pixel.y());
    if (static_cast<int>(j) == worst) ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 110, 90, 255));
    if (ImGui::Selectable(label, selected == static_cast<int>(j))) selected = static_cast<int>(j);
    if (static_cast<int>(j) == worst) ImGui::PopStyleColor();
    hint("Number, name, the distance in photo pixels from the pair's pixel to where its mesh point\n"
         "lands on the photo under the current cameras (the worst in red), and the pixel. Delete removes it.");
  }
  ImGui::EndChild();
  return mean_error;
}

} // namespace morphotex::app
