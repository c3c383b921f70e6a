#include "app/file_dialog.h"

#include "app/demo_scenes.h"
#include "app/new_scene.h"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cstdio>

namespace fs = std::filesystem;

namespace morphotex::app {

namespace {

constexpr const char* kDemoNote = "The demos are part of morphotex: save your copy somewhere else.";

} // namespace

FileDialog::FileDialog(FilePurpose purpose, const fs::path& scene_path, const fs::path& output_folder, std::string note)
    : purpose_(purpose), browser_(FileBrowser::Mode::Open, {}, {}), note_(std::move(note)) {
  std::error_code ec;
  const fs::path scene_folder = fs::absolute(scene_path, ec).parent_path();
  std::string name;
  switch (purpose) {
  case FilePurpose::NewSceneMesh:
    title_ = "New scene: the mesh (1 of 2)";
    browser_ = FileBrowser(FileBrowser::Mode::Open, scene_folder, extensions_of(FileKind::Mesh));
    break;
  case FilePurpose::NewScenePhoto:
    title_ = "New scene: the photo (2 of 2)";
    browser_ = FileBrowser(FileBrowser::Mode::Open, scene_folder, extensions_of(FileKind::Photo));
    break;
  case FilePurpose::Open:
    title_ = "Open a scene";
    browser_ = FileBrowser(FileBrowser::Mode::Open, scene_folder, extensions_of(FileKind::Scene));
    break;
  case FilePurpose::SaveAs:
    title_ = "Save the scene as";
    browser_ = FileBrowser(FileBrowser::Mode::Save, output_folder, extensions_of(FileKind::Scene));
    name = fs::path(scene_path).filename().string();
    break;
  case FilePurpose::ExportObj:
    title_ = "Export OBJ + MTL + PNG into a folder";
    browser_ = FileBrowser(FileBrowser::Mode::Folder, output_folder, {});
    name = fs::path(scene_path).stem().string() + "-result";
    break;
  case FilePurpose::ExportGlb:
    title_ = "Export binary glTF";
    browser_ = FileBrowser(FileBrowser::Mode::Save, output_folder, {".glb"});
    name = fs::path(scene_path).stem().string() + ".glb";
    break;
  }
  if (purpose == FilePurpose::SaveAs || purpose == FilePurpose::ExportObj || purpose == FilePurpose::ExportGlb)
    browser_.protect(examples_dir(), kDemoNote);
  std::snprintf(typed_, sizeof typed_, "%s", name.c_str());
}

std::optional<FileDialog::Chosen> FileDialog::build(const std::function<void(const std::string&)>& say) {
  // One popup id whatever its title says.
  const std::string popup = title_ + "###file dialog";
  if (!shown_) {
    ImGui::OpenPopup(popup.c_str());
    shown_ = true;
    focus_name_ = true;
  }
  const ImVec2 size(std::min(720.0f, ImGui::GetIO().DisplaySize.x - 40), std::min(520.0f, ImGui::GetIO().DisplaySize.y - 60));
  ImGui::SetNextWindowSize(size, ImGuiCond_Appearing);
  ImGui::SetNextWindowPos(ImVec2(ImGui::GetIO().DisplaySize.x / 2, ImGui::GetIO().DisplaySize.y / 2), ImGuiCond_Appearing,
                          ImVec2(0.5f, 0.5f));
  if (!ImGui::BeginPopupModal(popup.c_str(), nullptr, ImGuiWindowFlags_NoSavedSettings)) {
    open_ = false; // closed by ImGui
    return std::nullopt;
  }
  if (!note_.empty()) ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.4f, 1.0f), "%s", note_.c_str());
  if (ImGui::Button("Up")) browser_.up();
  ImGui::SameLine();
  ImGui::TextUnformatted(browser_.folder().string().c_str());

  bool take = false;
  const float footer = ImGui::GetFrameHeightWithSpacing() * 3;
  ImGui::BeginChild("entries", ImVec2(0, -footer), true);
  if (!browser_.listing_error().empty()) ImGui::TextDisabled("%s", browser_.listing_error().c_str());
  std::optional<fs::path> go_into;
  for (const auto& e : browser_.entries()) {
    char label[600];
    if (e.folder) std::snprintf(label, sizeof label, "%s/", e.name.c_str());
    else std::snprintf(label, sizeof label, "%s", e.name.c_str());
    const bool picked = !e.folder && e.name == typed_;
    if (ImGui::Selectable(label, picked, ImGuiSelectableFlags_AllowDoubleClick | ImGuiSelectableFlags_DontClosePopups)) {
      if (e.folder && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) go_into = browser_.folder() / e.name;
      else if (!e.folder) {
        if (browser_.mode() == FileBrowser::Mode::Open || browser_.mode() == FileBrowser::Mode::Save)
          std::snprintf(typed_, sizeof typed_, "%s", e.name.c_str());
        take = ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left);
      } else if (browser_.mode() == FileBrowser::Mode::Folder) {
        std::snprintf(typed_, sizeof typed_, "%s", e.name.c_str());
      }
    }
    if (!e.folder && ImGui::IsItemHovered()) ImGui::SetTooltip("%.1f MB", double(e.bytes) / 1e6);
  }
  ImGui::EndChild();
  if (go_into) {
    browser_.set_folder(*go_into);
    typed_[0] = browser_.mode() == FileBrowser::Mode::Open ? '\0' : typed_[0];
  }

  // A name, a relative or an absolute path; Enter takes it (a folder is gone into).
  if (focus_name_) {
    ImGui::SetKeyboardFocusHere();
    focus_name_ = false;
  }
  ImGui::SetNextItemWidth(-1);
  if (ImGui::InputTextWithHint("##name", "a name, or a path (Enter)", typed_, sizeof typed_,
                               ImGuiInputTextFlags_EnterReturnsTrue)) {
    take = true;
    focus_name_ = true;
  }
  const FileBrowser::Choice preview = browser_.choose(typed_);
  if (!preview.error.empty() && typed_[0] != '\0') ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "%s", preview.error.c_str());
  else if (!preview.warning.empty()) ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.4f, 1.0f), "%s", preview.warning.c_str());
  else ImGui::TextUnformatted(preview.path.empty() || preview.enter ? "" : preview.path.string().c_str());
  const char* verb = browser_.mode() == FileBrowser::Mode::Open ? "Open" : purpose_ == FilePurpose::SaveAs ? "Save" : "Export";
  take |= ImGui::Button(verb);
  ImGui::SameLine();
  const bool cancel = ImGui::Button("Cancel") || ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false);
  std::optional<fs::path> chosen;
  if (take) {
    const FileBrowser::Choice c = browser_.choose(typed_);
    if (c.enter) {
      browser_.set_folder(c.path);
      if (browser_.mode() == FileBrowser::Mode::Open) typed_[0] = '\0';
      else std::snprintf(typed_, sizeof typed_, "%s", fs::path(typed_).filename().string().c_str());
    } else if (c.error.empty()) {
      chosen = c.path;
    } else {
      say(c.error);
    }
  }
  if (cancel) {
    ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
    open_ = false;
    say("cancelled");
    return std::nullopt;
  }
  if (!chosen) {
    ImGui::EndPopup();
    return std::nullopt;
  }
  ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
  open_ = false;
  return Chosen{purpose_, *chosen, browser_.folder(), mesh_};
}


} // namespace morphotex::app
