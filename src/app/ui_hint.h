#pragma once

#include <imgui.h>

namespace morphotex::app {

/// A one-line explanation when the mouse rests on the last control.
inline void hint(const char* text) {
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) ImGui::SetTooltip("%s", text);
}

} // namespace morphotex::app
