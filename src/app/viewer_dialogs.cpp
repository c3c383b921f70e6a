// The viewer's file dialogs (New scene, Open, Save As, Export) over the
// GL-free FileBrowser, and what choosing a file does.
#include "app/viewer_window.h"

#include "app/demo_scenes.h"
#include "app/new_scene.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

namespace fs = std::filesystem;

namespace morphotex::app {

namespace {

constexpr const char* kDemoNote = "The demos are part of morphotex: save your copy somewhere else.";

} // namespace


fs::path Viewer::output_folder() const {
  // Beside the scene; for a demo, the folder morphotex was started in (unless that is the demos' own).
  std::error_code ec;
  if (!is_demo()) return fs::absolute(scene_.path, ec).parent_path();
  const fs::path here = fs::current_path(ec);
  if (!path_inside(here, examples_dir())) return here;
  const char* home = std::getenv("HOME");
  return home ? fs::path(home) : here;
}

void Viewer::ask_file(Purpose purpose, std::string note) {
  std::error_code ec;
  const fs::path scene_folder = fs::absolute(scene_.path, ec).parent_path();
  FileDialog d{purpose, FileBrowser(FileBrowser::Mode::Open, scene_folder, {}), {}, std::move(note), {}};
  std::string name;
  switch (purpose) {
  case Purpose::NewSceneMesh:
    d.title = "New scene: the mesh (1 of 2)";
    d.browser = FileBrowser(FileBrowser::Mode::Open, scene_folder, extensions_of(FileKind::Mesh));
    break;
  case Purpose::NewScenePhoto:
    d.title = "New scene: the photo (2 of 2)";
    d.browser = FileBrowser(FileBrowser::Mode::Open, scene_folder, extensions_of(FileKind::Photo));
    break;
  case Purpose::Open:
    d.title = "Open a scene";
    d.browser = FileBrowser(FileBrowser::Mode::Open, scene_folder, extensions_of(FileKind::Scene));
    break;
  case Purpose::SaveAs:
    d.title = "Save the scene as";
    d.browser = FileBrowser(FileBrowser::Mode::Save, output_folder(), extensions_of(FileKind::Scene));
    name = fs::path(scene_.path).filename().string();
    break;
  case Purpose::ExportObj:
    d.title = "Export OBJ + MTL + PNG into a folder";
    d.browser = FileBrowser(FileBrowser::Mode::Folder, output_folder(), {});
    name = fs::path(scene_.path).stem().string() + "-result";
    break;
  case Purpose::ExportGlb:
    d.title = "Export binary glTF";
    d.browser = FileBrowser(FileBrowser::Mode::Save, output_folder(), {".glb"});
    name = fs::path(scene_.path).stem().string() + ".glb";
    break;
  }
  if (purpose == Purpose::SaveAs || purpose == Purpose::ExportObj || purpose == Purpose::ExportGlb)
    d.browser.protect(examples_dir(), kDemoNote);
  std::snprintf(d.typed, sizeof d.typed, "%s", name.c_str());
  say(d.note.empty() ? d.title : d.note);
  dialog_ = std::move(d);
}

void Viewer::build_file_dialog() {
  if (!dialog_) return;
  FileDialog& d = *dialog_;
  // One popup id whatever its title says.
  const std::string popup = d.title + "###file dialog";
  if (!d.opened) {
    ImGui::OpenPopup(popup.c_str());
    d.opened = true;
    d.focus_name = true;
  }
  const ImVec2 size(std::min(720.0f, ImGui::GetIO().DisplaySize.x - 40), std::min(520.0f, ImGui::GetIO().DisplaySize.y - 60));
  ImGui::SetNextWindowSize(size, ImGuiCond_Appearing);
  ImGui::SetNextWindowPos(ImVec2(ImGui::GetIO().DisplaySize.x / 2, ImGui::GetIO().DisplaySize.y / 2), ImGuiCond_Appearing,
                          ImVec2(0.5f, 0.5f));
  if (!ImGui::BeginPopupModal(popup.c_str(), nullptr, ImGuiWindowFlags_NoSavedSettings)) {
    dialog_.reset(); // closed by ImGui
    return;
  }
  if (!d.note.empty()) ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.4f, 1.0f), "%s", d.note.c_str());
  if (ImGui::Button("Up")) d.browser.up();
  ImGui::SameLine();
  ImGui::TextUnformatted(d.browser.folder().string().c_str());

  bool take = false;
  const float footer = ImGui::GetFrameHeightWithSpacing() * 3;
  ImGui::BeginChild("entries", ImVec2(0, -footer), true);
  if (!d.browser.listing_error().empty()) ImGui::TextDisabled("%s", d.browser.listing_error().c_str());
  std::optional<fs::path> go_into;
  for (const auto& e : d.browser.entries()) {
    char label[600];
    if (e.folder) std::snprintf(label, sizeof label, "%s/", e.name.c_str());
    else std::snprintf(label, sizeof label, "%s", e.name.c_str());
    const bool picked = !e.folder && e.name == d.typed;
    if (ImGui::Selectable(label, picked, ImGuiSelectableFlags_AllowDoubleClick | ImGuiSelectableFlags_DontClosePopups)) {
      if (e.folder && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) go_into = d.browser.folder() / e.name;
      else if (!e.folder) {
        if (d.browser.mode() == FileBrowser::Mode::Open || d.browser.mode() == FileBrowser::Mode::Save)
          std::snprintf(d.typed, sizeof d.typed, "%s", e.name.c_str());
        take = ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left);
      } else if (d.browser.mode() == FileBrowser::Mode::Folder) {
        std::snprintf(d.typed, sizeof d.typed, "%s", e.name.c_str());
      }
    }
    if (!e.folder && ImGui::IsItemHovered()) ImGui::SetTooltip("%.1f MB", double(e.bytes) / 1e6);
  }
  ImGui::EndChild();
  if (go_into) {
    d.browser.set_folder(*go_into);
    d.typed[0] = d.browser.mode() == FileBrowser::Mode::Open ? '\0' : d.typed[0];
  }

  // A name, a relative or an absolute path; Enter takes it (a folder is gone into).
  if (d.focus_name) {
    ImGui::SetKeyboardFocusHere();
    d.focus_name = false;
  }
  ImGui::SetNextItemWidth(-1);
  if (ImGui::InputTextWithHint("##name", "a name, or a path (Enter)", d.typed, sizeof d.typed,
                               ImGuiInputTextFlags_EnterReturnsTrue)) {
    take = true;
    d.focus_name = true;
  }
  const FileBrowser::Choice preview = d.browser.choose(d.typed);
  if (!preview.error.empty() && d.typed[0] != '\0') ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "%s", preview.error.c_str());
  else if (!preview.warning.empty()) ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.4f, 1.0f), "%s", preview.warning.c_str());
  else ImGui::TextUnformatted(preview.path.empty() || preview.enter ? "" : preview.path.string().c_str());
  const char* verb = d.browser.mode() == FileBrowser::Mode::Open ? "Open" : d.purpose == Purpose::SaveAs ? "Save" : "Export";
  take |= ImGui::Button(verb);
  ImGui::SameLine();
  const bool cancel = ImGui::Button("Cancel") || ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false);
  std::optional<fs::path> chosen;
  if (take) {
    const FileBrowser::Choice c = d.browser.choose(d.typed);
    if (c.enter) {
      d.browser.set_folder(c.path);
      if (d.browser.mode() == FileBrowser::Mode::Open) d.typed[0] = '\0';
      else std::snprintf(d.typed, sizeof d.typed, "%s", fs::path(d.typed).filename().string().c_str());
    } else if (c.error.empty()) {
      chosen = c.path;
    } else {
      say(c.error);
    }
  }
  if (cancel) {
    ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
    dialog_.reset();
    say("cancelled");
    return;
  }
  if (!chosen) {
    ImGui::EndPopup();
    return;
  }
  ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
  const Purpose purpose = d.purpose;
  const fs::path folder = d.browser.folder();
  const std::string mesh = d.mesh;
  dialog_.reset();
  file_chosen(purpose, *chosen, folder, mesh);
}

void Viewer::file_chosen(Purpose purpose, const fs::path& path, const fs::path& folder, const std::string& mesh) {
  switch (purpose) {
  case Purpose::NewSceneMesh:
    ask_file(Purpose::NewScenePhoto, "mesh: " + path.string());
    dialog_->mesh = path.string();
    dialog_->browser.set_folder(folder); // photos usually sit beside their meshes
    return;
  case Purpose::NewScenePhoto:
    begin_loading(mesh + " and " + path.string(), [mesh, photo = path.string()] { return new_scene(mesh, photo); },
                  true);
    return;
  case Purpose::Open:
    open(path.string());
    return;
  case Purpose::SaveAs:
    save_scene_as(path.string());
    return;
  case Purpose::ExportObj:
    export_obj(path.string());
    return;
  case Purpose::ExportGlb:
    export_glb(path.string());
    return;
  }
}

} // namespace morphotex::app
