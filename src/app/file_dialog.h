#pragma once

#include "app/file_browser.h"

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

namespace morphotex::app {

/// What a file dialog is for.
enum class FilePurpose { NewSceneMesh, NewScenePhoto, Open, SaveAs, ExportObj, ExportGlb };

/// A modal ImGui file dialog over the GL-free FileBrowser: a folder's
/// entries, a name or path typed or picked, Enter, Cancel and Esc. It only
/// says what was chosen; the viewer does it.
class FileDialog {
public:
  /// The dialog for `purpose`: what it lists, where it starts (opening:
  /// beside the scene; writing: `output_folder`, never inside the demos') and
  /// the name it proposes. `note` says why it opened (a demo is saved elsewhere).
  FileDialog(FilePurpose purpose, const std::filesystem::path& scene_path, const std::filesystem::path& output_folder,
             std::string note);

  struct Chosen {
    FilePurpose purpose;
    std::filesystem::path path;
    std::filesystem::path folder; ///< where the dialog was when it was chosen
    std::string mesh;             ///< New scene: the mesh chosen in step 1
  };
  /// Draws the dialog for one frame; the file once it is chosen. Errors and
  /// "cancelled" go to `say`. After a choice or a cancel, is_open() is false.
  std::optional<Chosen> build(const std::function<void(const std::string&)>& say);
  [[nodiscard]] bool is_open() const { return open_; }
  [[nodiscard]] const std::string& title() const { return title_; }
  [[nodiscard]] const std::string& note() const { return note_; }

  /// New scene, step 2: the mesh of step 1, and the photo looked for beside it.
  void follow_mesh(const std::string& mesh, const std::filesystem::path& folder) {
    mesh_ = mesh;
    browser_.set_folder(folder);
  }

private:
  FilePurpose purpose_;
  FileBrowser browser_;
  std::string title_, note_, mesh_;
  char typed_[1024] = "";
  bool shown_ = false, focus_name_ = false, open_ = true;
};

} // namespace morphotex::app
