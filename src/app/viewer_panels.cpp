#include "app/viewer_window.h"

#include "app/demo_scenes.h"
#include "app/progress.h"
#include "app/ui_hint.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;

namespace morphotex::app {

void Viewer::build_ui() {
  if (const std::string failed = autosave_writer_.take_error(); !failed.empty()) say("autosave failed: " + failed);
  ImGuiIO& io = ImGui::GetIO();
  const float W = io.DisplaySize.x, H = io.DisplaySize.y;
  const float menu_h = ImGui::GetFrameHeight(), status_h = ImGui::GetFrameHeight() + 6;
  const float panel_w = 330, photo_w = std::max(200.0f, (W - panel_w) * 0.42f);

  if (ImGui::BeginMainMenuBar()) {
    if (ImGui::BeginMenu("File")) {
      if (ImGui::MenuItem("New scene...", "Ctrl+N")) ask_file(FilePurpose::NewSceneMesh);
      hint("A mesh, then a photo (or drop both on the window): a scene with no features yet");
      if (ImGui::MenuItem("Open...", "Ctrl+O")) ask_file(FilePurpose::Open);
      if (ImGui::BeginMenu("Open Recent")) {
        const auto recent = recent_.existing();
        for (const auto& path : recent)
          if (ImGui::MenuItem(path.filename().string().c_str())) open(path.string());
          else if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", path.string().c_str());
        if (recent.empty()) ImGui::TextDisabled("none yet");
        ImGui::EndMenu();
      }
      ImGui::Separator();
      if (ImGui::MenuItem("Save", "Ctrl+S")) save_scene();
      hint("The features and the parameters, in place (a demo asks where to save your copy)");
      if (ImGui::MenuItem("Save As...", "Ctrl+Shift+S")) ask_file(FilePurpose::SaveAs);
      ImGui::Separator();
      if (ImGui::MenuItem("Export OBJ + MTL + PNG...")) ask_file(FilePurpose::ExportObj);
      hint("result.obj (with normals), result.mtl, the photo and report.json, as `morphotex solve` writes them");
      if (ImGui::MenuItem("Export binary glTF...")) ask_file(FilePurpose::ExportGlb);
      hint("One .glb with the photo embedded as the base-colour texture");
      if (ImGui::MenuItem("Screenshot", "F12")) screenshot();
      hint("The 3D view, into screenshots/ beside the scene");
      ImGui::Separator();
      if (ImGui::MenuItem("Quit", "Ctrl+Q")) glfwSetWindowShouldClose(window_, GLFW_TRUE);
      ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Demos")) {
      // Edits to the open scene are in its autosave: switching loses nothing.
      for (const auto& [name, path] : demos_)
        if (ImGui::MenuItem(name.c_str(), nullptr, fs::path(scene_.path) == path)) open(path.string());
      if (demos_.empty()) ImGui::TextDisabled("none: run scripts/fetch-assets.sh");
      ImGui::Separator();
      if (ImGui::MenuItem("Generated default scene")) open(generated_default_scene());
      ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Edit")) {
      if (ImGui::MenuItem("Undo", "Ctrl+Z", false, editor_.can_undo())) undo(false);
      if (ImGui::MenuItem("Redo", "Ctrl+Shift+Z", false, editor_.can_redo())) undo(true);
      ImGui::Separator();
      if (ImGui::MenuItem("Clear all features", nullptr, false, !editor_.features().empty())) clear_features();
      ImGui::Separator();
      if (ImGui::MenuItem("Parameters as saved")) reset_params(true);
      if (ImGui::MenuItem("Default parameters")) reset_params(false);
      ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("View")) {
      if (ImGui::MenuItem("Reset view", "R")) reset_view();
      ImGui::MenuItem("View from the global camera", "G", &display_.global_view);
      ImGui::Separator();
      if (ImGui::MenuItem("Turntable: 36 screenshots around the model", "Shift+F12")) save_turntable(36);
      hint("From the view shown, turning about the vertical, all at one framing: PNGs in the screenshots folder\n"
           "(as `morphotex view SCENE --turntable 36 --screenshot NAME.png`)");
      ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Help")) {
      ImGui::MenuItem("Shortcuts and mouse", "F1", &show_help_);
      ImGui::Separator();
      ImGui::TextDisabled("morphotex: a casual photo onto a 3D model");
      ImGui::TextDisabled("Rest the mouse on a control to see what it does.");
      ImGui::EndMenu();
    }
    ImGui::EndMainMenuBar();
  }

  const ImGuiWindowFlags fixed = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse;
  ImGui::SetNextWindowPos(ImVec2(0, menu_h));
  ImGui::SetNextWindowSize(ImVec2(panel_w, H - menu_h - status_h));
  ImGui::Begin("Controls", nullptr, fixed);
  // The labels' column fits the longest label; the controls take the rest.
  ImGui::PushItemWidth(-(ImGui::CalcTextSize("screenshot scale").x + ImGui::GetStyle().ItemInnerSpacing.x * 2));
  solver_panel_.build(*this, upload_ms_);
  if (DisplayPanel::build(display_)) upload();
  build_mirror_plane_panel();
  {
    FeaturesPanel::Frame frame;
    frame.pair_pending = pending_.has_value();
    frame.feature_uv = [this](const io::FeatureSpec& f) { return feature_uv(f); };
    frame.clear_all = [this] { clear_features(); };
    mean_feature_error_ = FeaturesPanel::build(*this, frame, selected_);
  }
  ImGui::PopItemWidth();
  ImGui::End();

  view_rect_ = ImVec4(panel_w, menu_h, W - panel_w - photo_w, H - menu_h - status_h);
  {
    // Once per frame: the markers and picks below all use it.
    glm::mat4 mv, proj;
    matrices(int(view_rect_.z), int(view_rect_.w), mv, proj);
    frame_view_projection_ = proj * mv;
  }

  ImGui::SetNextWindowPos(ImVec2(W - photo_w, menu_h));
  ImGui::SetNextWindowSize(ImVec2(photo_w, H - menu_h - status_h));
  ImGui::Begin("Photo", nullptr, fixed | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  {
    PhotoPanel::Frame frame;
    frame.photo_texture = view_->photo_texture();
    frame.dimmed_texture = view_->photo_as_loaded_texture();
    frame.show_outline = display_.show_outline;
    frame.pair_pending = pending_.has_value();
    frame.feature_uv = [this](const io::FeatureSpec& f) { return feature_uv(f); };
    frame.finish_pair = [this](const Eigen::Vector2d& pixel) {
      if (const auto& of = active_photo().mirror_of) {
        say("photo " + std::to_string(active_photo_index()) + " is photo " + std::to_string(*of) +
            "'s mirror image: its pairs follow photo " + std::to_string(*of) + "'s; make the pair there");
        end_pair();
        return;
      }
      io::FeatureSpec spec;
      spec.face = pending_->face;
      spec.bary = pending_->bary;
      spec.pixel = pixel;
      editor_.add(spec);
      selected_ = static_cast<int>(editor_.features().size()) - 1;
      say("added feature " + std::to_string(selected_));
      end_pair();
      restart(false);
    };
    frame.cancel_pair = [this] { end_pair(); };
    photo_panel_.build(*this, frame, selected_);
  }
  ImGui::End();

  ImGui::SetNextWindowPos(ImVec2(0, H - status_h));
  ImGui::SetNextWindowSize(ImVec2(W, status_h));
  ImGui::Begin("Status", nullptr, fixed | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar);
  const auto status = worker_.status();
  const std::string progress = describe_progress(status, params_.iterations, history_, mean_feature_error_);
  // How a solve ended goes to stderr too, once (scripts and tests read it there).
  const bool ended = progress.rfind("converged", 0) == 0 || progress.rfind("stopped", 0) == 0;
  if (ended && progress != reported_progress_) std::fprintf(stderr, "morphotex: %s\n", progress.c_str());
  reported_progress_ = ended ? progress : std::string();
  char fps[32] = "";
  if (status.running || status.busy) std::snprintf(fps, sizeof fps, " | %.0f fps", io.Framerate); // idle frames sleep
  char text[1024];
  char loading_text[300] = "";
  if (loading())
    std::snprintf(loading_text, sizeof loading_text, "loading %s, %.0f s | ", loading_what_.c_str(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - loading_since_).count());
  // Why the shape does not follow the pairs yet, while it does not.
  std::string held = snapshot_ && !snapshot_->shape_held.empty() ? snapshot_->shape_held + " | " : "";
  // What the solve survived (a sliver's raised anchor): the newest, and how many more.
  if (snapshot_ && !snapshot_->warnings.empty()) {
    held += "warning: " + snapshot_->warnings.back();
    if (snapshot_->warnings.size() > 1) held += " (+" + std::to_string(snapshot_->warnings.size() - 1) + " more)";
    held += " | ";
  }
  std::snprintf(text, sizeof text, "%s%s%s | E %.4e | step %.1f ms%s | %s%s%s", loading_text,
                pending_ ? "making a pair, solver paused | " : "", progress.c_str(), snapshot_ ? snapshot_->energy : 0.0,
                snapshot_ ? snapshot_->ms.total : 0.0, fps, held.c_str(), editor_.dirty() ? "unsaved edits | " : "",
                message_.c_str());
  ImGui::TextUnformatted(text);
  ImGui::End();

  handle_view_input();
  draw_overlays();
  build_help_window();
  build_file_dialog();
  build_quit_dialog();
  update_title();
}

void Viewer::build_help_window() {
  if (!show_help_) return;
  ImGui::SetNextWindowPos(ImVec2(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.5f),
                          ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  if (!ImGui::Begin("Shortcuts and mouse", &show_help_, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::End();
    return;
  }
  static const char* rows[][2] = {
      {"3D view", ""},
      {"  left drag", "orbit"},
      {"  right or middle drag", "pan"},
      {"  wheel", "zoom"},
      {"  click", "pick a mesh point for a new pair (the solver pauses until its photo point)"},
      {"  drag a marker", "move that pair's mesh point"},
      {"Photo panel", ""},
      {"  click", "the photo point of the pair being made"},
      {"  drag a marker", "move that pair's pixel"},
      {"  wheel / right drag", "zoom about the cursor / pan"},
      {"  click / right-click a ghost", "take / drop a pair proposed by Suggest (Features panel)"},
      {"  with \"draw subject\" on", "click or drag around the subject; the first point, a double-click or Enter closes"},
      {"Keys", ""},
      {"  R", "frame the model from the front"},
      {"  G", "view from the global camera (as the photo sees it)"},
      {"  Esc", "cancel the pair being made"},
      {"  Delete", "remove the selected pair"},
      {"  Ctrl+Z, Ctrl+Shift+Z", "undo, redo (every edit)"},
      {"  Ctrl+S", "save the scene (with its parameters)"},
      {"  F12", "screenshot of the 3D view"},
      {"  Shift+F12", "turntable: 36 screenshots around the model"},
      {"  Ctrl+Q", "quit (asks first when edits are unsaved)"},
      {"  F1", "this window"},
      {"Drop files", ""},
      {"  a mesh and/or a photo", "start a new scene (the open one is never changed)"},
      {"  a scene (.json)", "open it"},
  };
  if (ImGui::BeginTable("help", 2, ImGuiTableFlags_SizingFixedFit)) {
    for (const auto& row : rows) {
      ImGui::TableNextRow();
      ImGui::TableSetColumnIndex(0);
      if (row[1][0] == 0) ImGui::TextColored(ImVec4(0.55f, 0.8f, 1.0f, 1.0f), "%s", row[0]);
      else ImGui::TextUnformatted(row[0]);
      ImGui::TableSetColumnIndex(1);
      ImGui::TextUnformatted(row[1]);
    }
    ImGui::EndTable();
  }
  ImGui::End();
}

void Viewer::update_title() {
  const std::string title = "morphotex - " + fs::path(scene_.path).filename().string() + (editor_.dirty() ? " *" : "");
  if (title != title_) {
    glfwSetWindowTitle(window_, title.c_str());
    title_ = title;
  }
}


void Viewer::build_quit_dialog() {
  if (glfwWindowShouldClose(window_) && editor_.dirty() && !quit_confirmed_) {
    glfwSetWindowShouldClose(window_, GLFW_FALSE);
    ImGui::OpenPopup("Unsaved edits");
  }
  if (ImGui::BeginPopupModal("Unsaved edits", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("The features were edited since the scene was saved.");
    // Keys as well as buttons: S saves, D discards, Esc stays.
    const bool no_typing = !ImGui::GetIO().WantTextInput;
    if (ImGui::Button("Save and quit (S)") || (no_typing && ImGui::IsKeyPressed(GLFW_KEY_S, false))) {
      save_scene();
      if (!editor_.dirty()) {
        quit_confirmed_ = true;
        glfwSetWindowShouldClose(window_, GLFW_TRUE);
      }
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Quit without saving (D)") || (no_typing && ImGui::IsKeyPressed(GLFW_KEY_D, false))) {
      // Discarded means discarded: the next open must not bring the edits back.
      autosave_writer_.remove(autosave_path());
      quit_confirmed_ = true;
      glfwSetWindowShouldClose(window_, GLFW_TRUE);
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel (Esc)") || ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

void Viewer::build_mirror_plane_panel() {
  if (!scene_.symmetry) return;
  const core::SymmetryPlane& plane = scene_.symmetry->symmetry.plane;
  const bool changed = !plane_shown_ || plane_shown_->normal != plane.normal || plane_shown_->offset != plane.offset;
  if (changed) {
    plane_draft_ = {static_cast<float>(plane.normal.x()), static_cast<float>(plane.normal.y()),
                    static_cast<float>(plane.normal.z()), static_cast<float>(plane.offset)};
    plane_shown_ = plane;
  }
  if (!ImGui::CollapsingHeader("Mirror plane")) return;
  const core::Symmetry& s = scene_.symmetry->symmetry;
  ImGui::TextWrapped("%s maps %.1f %% of the surface onto itself (at least %.0f %% needed; RMS gap %.4f of the "
                     "diagonal). A mirror textures, it does not shape.",
                     scene_.symmetry->detected ? "The plane found" : "The scene's plane", 100 * s.matched,
                     100 * io::kMinMirrorMatch, s.rms);
  hint("Maps: the share of the surface whose reflection lands within 1 % of its diagonal of the surface.\n"
       "A posed subject (a leg raised) maps less: the elephant demo's midline plane maps 18.5 %.");
  ImGui::DragFloat3("normal", plane_draft_.data(), 0.005f, -1.0f, 1.0f, "%.3f");
  hint("The plane's normal (any length: it is made unit): the mirrored photo's pairs are mirrored through\n"
       "the plane n . x = d of the mesh as loaded. Display > mirror plane shows it.");
  const float extent = static_cast<float>((scene_.mesh.V.colwise().maxCoeff() - scene_.mesh.V.colwise().minCoeff()).norm());
  ImGui::DragFloat("offset d", &plane_draft_[3], 0.002f * extent, -extent, extent, "%.4f");
  hint("Where the plane is along its normal, in the mesh's units");
  if (ImGui::Button("apply")) {
    const Eigen::Vector3d n(plane_draft_[0], plane_draft_[1], plane_draft_[2]);
    if (!(n.norm() > 1e-9)) {
      say("mirror plane: the normal is zero");
    } else {
      display_.show_symmetry = true; // see what was applied
      (void)set_symmetry_plane(core::SymmetryPlane{n.normalized(), plane_draft_[3] / n.norm()});
    }
  }
  hint("Mirror the pairs through this plane and solve again from the original shape: the mirrored photo's\n"
       "texture follows (saved with the scene; Ctrl+Z takes it back)");
  ImGui::SameLine();
  if (ImGui::Button("find")) (void)set_symmetry_plane(std::nullopt);
  hint("Find the mesh's own mirror plane and use it at once (the solve starts again)");
  ImGui::SameLine();
  if (ImGui::Button("revert")) plane_shown_.reset();
  hint("Reset the fields to the plane in use (an applied plane stays)");
}

} // namespace morphotex::app
