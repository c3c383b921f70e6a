// The viewer's file dialogs (FileDialog): where they start, and what
// choosing a file does.
#include "app/viewer_window.h"

#include "app/demo_scenes.h"
#include "app/new_scene.h"

#include <cstdlib>
#include <filesystem>
#include <optional>

namespace fs = std::filesystem;

namespace morphotex::app {

fs::path Viewer::output_folder() const {
  // Beside the scene; for a demo, the folder morphotex was started in (unless that is the demos' own).
  std::error_code ec;
  if (!is_demo()) return fs::absolute(scene_.path, ec).parent_path();
  const fs::path here = fs::current_path(ec);
  if (!path_inside(here, examples_dir())) return here;
  const char* home = std::getenv("HOME");
  return home ? fs::path(home) : here;
}

void Viewer::ask_file(FilePurpose purpose, std::string note) {
  dialog_.emplace(purpose, scene_.path, output_folder(), std::move(note));
  say(dialog_->note().empty() ? dialog_->title() : dialog_->note());
}

void Viewer::build_file_dialog() {
  if (!dialog_) return;
  const std::optional<FileDialog::Chosen> chosen = dialog_->build([this](const std::string& m) { say(m); });
  if (!dialog_->is_open()) dialog_.reset();
  if (chosen) file_chosen(*chosen); // may open the next dialog (New scene's photo)
}

void Viewer::file_chosen(const FileDialog::Chosen& chosen) {
  const fs::path& path = chosen.path;
  switch (chosen.purpose) {
  case FilePurpose::NewSceneMesh:
    ask_file(FilePurpose::NewScenePhoto, "mesh: " + path.string());
    dialog_->follow_mesh(path.string(), chosen.folder); // photos usually sit beside their meshes
    return;
  case FilePurpose::NewScenePhoto:
    begin_loading(chosen.mesh + " and " + path.string(),
                  [mesh = chosen.mesh, photo = path.string()] { return new_scene(mesh, photo); }, true);
    return;
  case FilePurpose::Open:
    open(path.string());
    return;
  case FilePurpose::SaveAs:
    save_scene_as(path.string());
    return;
  case FilePurpose::ExportObj:
    export_obj(path.string());
    return;
  case FilePurpose::ExportGlb:
    export_glb(path.string());
    return;
  }
}

} // namespace morphotex::app
