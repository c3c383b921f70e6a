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
      ImGui::MenuItem("View from the global camera", "G", &global_view_);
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
  build_solver_panel();
  build_display_panel();
  build_feature_list();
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
    frame.show_outline = show_outline_;
    frame.pair_pending = pending_.has_value();
    frame.feature_uv = [this](const io::FeatureSpec& f) { return feature_uv(f); };
    frame.finish_pair = [this](const Eigen::Vector2d& pixel) {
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
  char text[512];
  char loading_text[300] = "";
  if (loading())
    std::snprintf(loading_text, sizeof loading_text, "loading %s, %.0f s | ", loading_what_.c_str(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - loading_since_).count());
  std::snprintf(text, sizeof text, "%s%s%s | E %.4e | step %.1f ms%s | %s%s", loading_text,
                pending_ ? "making a pair, solver paused | " : "", progress.c_str(), snapshot_ ? snapshot_->energy : 0.0,
                snapshot_ ? snapshot_->ms.total : 0.0, fps, editor_.dirty() ? "unsaved edits | " : "",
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

void Viewer::build_solver_panel() {
  if (!ImGui::CollapsingHeader("Solver", ImGuiTreeNodeFlags_DefaultOpen)) return;
  bool changed = false;
  float alpha = float(params_.alpha), beta = float(params_.beta), epsilon = float(params_.epsilon);
  float outline = float(params_.silhouette);
  changed |= ImGui::SliderFloat("alpha", &alpha, 0.0f, 1.0f, "%.3f");
  hint("How far the shape follows the photo: E = (1 - alpha) E_detail + alpha E_photo (the paper's Eq. 1).\n"
       "0 keeps the mesh's shape (texture only); towards 1 the features pull harder than the detail resists.");
  changed |= ImGui::SliderFloat("beta", &beta, 0.25f, 6.0f, "%.2f");
  hint("How local each vertex's camera is: weights 1 / (epsilon + D^beta), D the geodesic distance\n"
       "to a feature. Larger beta: the nearest features dominate; smaller: all features blend.");
  changed |= ImGui::SliderFloat("epsilon", &epsilon, 1e-4f, 1.0f, "%.4f", ImGuiSliderFlags_Logarithmic);
  hint("Regulariser of the camera weights (in bounding-box diagonals^beta): the weight a feature's\n"
       "own vertex gets is 1 / epsilon. Smaller: cameras pass closer through their features.");
  changed |= ImGui::SliderFloat("outline", &outline, 0.0f, 4.0f, "%.2f");
  hint("Pulls the mesh's contour onto the photo subject's outline (its alpha);\n"
       "1 weighs the outline as much as all features together, 0 turns it off");
  changed |= ImGui::SliderInt("iterations", &params_.iterations, 1, 200);
  hint("The iteration limit: the alternation stops here if it has not converged");
  int mode = static_cast<int>(params_.deform_mode);
  const char* modes[] = {"laplacian", "arap", "sr-arap", "asap"}; // in DeformMode's order
  changed |= ImGui::Combo("deform", &mode, modes, 4);
  hint("laplacian: Laplacian coordinates (the paper's Eq. 3), fast, no rotations;\n"
       "arap: as-rigid-as-possible with bending; sr-arap: smoothed rotations;\n"
       "asap (the default): as-similar-as-possible, arap whose parts may also grow or shrink (a taper, a squat cup)");
  changed |= ImGui::Checkbox("deform the shape", &params_.deform);
  hint("Off: texture only, the mesh keeps its shape (as solve --no-deform)");
  int from = restart_from_original_ ? 0 : 1;
  const char* froms[] = {"the original shape", "the current shape"};
  if (ImGui::Combo("restart", &from, froms, 2)) restart_from_original_ = from == 0;
  hint("Where a parameter change starts solving again. The original shape: the same settings always\n"
       "give the same result. The current shape: quicker to settle, but the result remembers the path.\n"
       "Feature edits always go on from the current shape; Reset goes back to the original.");
  if (changed) {
    params_.alpha = alpha;
    params_.beta = beta;
    params_.epsilon = epsilon;
    params_.silhouette = outline;
    params_.deform_mode = static_cast<core::DeformMode>(mode);
    apply_params(restart_from_original_);
  }
  if (ImGui::Button("Run")) {
    auto_run_ = true;
    worker_.run();
  }
  hint("Solve until converged or the iteration limit");
  ImGui::SameLine();
  if (ImGui::Button("Pause")) {
    auto_run_ = false;
    worker_.pause();
  }
  hint("Stop after the step in flight (cancelled: the shape stays as shown)");
  ImGui::SameLine();
  if (ImGui::Button("Step")) {
    auto_run_ = false;
    worker_.step();
  }
  hint("One alternation step, then pause");
  ImGui::SameLine();
  if (ImGui::Button("Reset")) {
    reset_solve();
    upload_original();
    say("back to the original shape, paused: Run or Step to solve");
  }
  hint("Back to the original shape, paused");
  ImGui::SameLine();
  if (ImGui::Button("Defaults")) reset_params(false);
  hint("alpha, beta, epsilon, outline, iterations and mode back to their defaults\n"
       "(Edit > Parameters as saved goes back to the scene's own)");
  if (!history_.empty()) {
    // How the solve stands, over the curve itself: the first word of the status bar's line.
    const std::string progress = describe_progress(worker_.status(), params_.iterations, history_);
    const char* overlay = progress.rfind("converged", 0) == 0 ? "converged"
                          : progress.rfind("stopped", 0) == 0 ? "not converged: the iteration limit"
                          : progress.find("rising") != std::string::npos ? "rising"
                                                                          : nullptr;
    ImGui::PlotLines("energy", history_.data(), static_cast<int>(history_.size()), 0, overlay, FLT_MAX, FLT_MAX,
                     ImVec2(0, 60));
    hint("Eq. 1's energy per iteration of this solve: it should fall and level off");
  }
  if (snapshot_) {
    ImGui::Text("last step %.1f ms: geodesic %.1f,\ncameras %.1f, deform %.1f, visibility %.1f;\nupload %.1f ms",
                       snapshot_->ms.total, snapshot_->ms.geodesic, snapshot_->ms.cameras, snapshot_->ms.deform,
                       snapshot_->ms.visibility, upload_ms_);
  }
}

void Viewer::reset_params(bool as_saved) {
  const bool deform = params_.deform;
  params_ = core::SolverParams{};
  params_.deform = deform; // a view option (--no-deform), not a scene's
  if (as_saved) io::apply_scene_params(scene_.params, params_);
  apply_params(restart_from_original_);
  say(as_saved ? "parameters as saved with the scene" : "default parameters");
}

void Viewer::build_display_panel() {
  if (!ImGui::CollapsingHeader("Display", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::Checkbox("wireframe", &draw_options_.wireframe);
  hint("The triangle edges over the surface");
  if (ImGui::Checkbox("original shape", &show_original_)) upload();
  hint("Show the mesh as loaded, textured by the current cameras");
  ImGui::Checkbox("feature markers", &show_markers_);
  hint("Numbered markers on the mesh (faint when behind the surface); drag one to move it");
  ImGui::Checkbox("texture ends at the outline", &draw_options_.fragment_outline);
  hint("The photo stops where its subject does (its alpha), per pixel, and the mesh beyond it is grey.\n"
       "Off: whole faces take the photo, the background past the outline filled with the subject's colours\n"
       "(as the exported OBJ and glTF are textured).");
  ImGui::Checkbox("texture stretch heat map", &draw_options_.stretch);
  hint("How large each face is on the photo against the global camera's scale:\n"
       "blue squeezed (1/2), white even, red stretched (x2); the legend is in the view's corner");
  ImGui::Checkbox("outline on the photo", &show_outline_);
  hint("On the photo panel: the outline of the pixels the textured faces use");
  ImGui::Checkbox("view from the global camera", &global_view_);
  hint("See the model as the photo does (G)");
  ImGui::SliderFloat("onion skin", &onion_opacity_, 0.0f, 1.0f, "%.2f");
  hint("The photo over the view from the global camera, this opaque");
  ImGui::Checkbox("global camera frustum", &show_frustum_);
  hint("The global camera's viewing box, in the orbit view");
  ImGui::SliderInt("screenshot scale", &screenshot_scale_, 1, 4);
  hint("F12 saves the 3D view at this multiple of its size on screen");
  ImGui::Checkbox("transparent screenshots", &screenshot_transparent_);
  hint("F12 leaves the background transparent (straight alpha: clean edges on any page)");
}

void Viewer::build_feature_list() {
  const auto& features = editor_.features();
  int worst = -1;
  double worst_error = -1;
  std::vector<double> errors(features.size(), -1);
  double error_sum = 0;
  int measured = 0;
  for (std::size_t j = 0; j < features.size(); ++j)
    if (auto uv = feature_uv(features[j])) {
      errors[j] = (*uv - features[j].pixel).norm();
      error_sum += errors[j];
      ++measured;
      if (errors[j] > worst_error) {
        worst_error = errors[j];
        worst = static_cast<int>(j);
      }
    }
  mean_feature_error_ = measured > 0 ? error_sum / measured : -1; // for the status bar, the panel open or not
  if (!ImGui::CollapsingHeader("Features", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::TextWrapped(pending_.has_value() ? "Now click the matching point on the photo (Esc cancels)."
                                          : "Click the mesh, then the photo, to add a pair. Drag a marker "
                                            "to move it; Delete removes the selected one.");
  {
    // Landmark names ("left eye") make a scene readable; renaming is an edit like any other.
    // Always there (disabled with no selection), so that selecting does not move the list.
    const bool any = selected_ >= 0 && selected_ < static_cast<int>(features.size());
    char name[64];
    std::snprintf(name, sizeof name, "%s", any ? features[selected_].name.c_str() : "");
    ImGui::BeginDisabled(!any);
    // Committed on Enter or when the field loses focus: a typed name is never lost.
    ImGui::InputTextWithHint("name", any ? "name this feature" : "select a row to name it", name, sizeof name);
    if (any && ImGui::IsItemDeactivatedAfterEdit()) rename_feature(selected_, name);
    ImGui::EndDisabled();
  }
  ImGui::BeginDisabled(features.empty());
  if (ImGui::Button("Clear all")) clear_features();
  ImGui::EndDisabled();
  hint("Remove every feature pair (one undoable step: Ctrl+Z)");
  ImGui::SameLine();
  ImGui::BeginDisabled(!snapshot_ || !scene_.image.has_alpha);
  if (ImGui::Button("Suggest")) suggest_features();
  ImGui::EndDisabled();
  hint("Proposes pairs along the photo subject's outline where the model's contour, seen from the\n"
       "global camera, misses it: ghost markers on the photo. Click a ghost to take it as a feature,\n"
       "right-click to drop it. Needs a subject (the photo's alpha or a drawn outline).");
  if (!suggestions().empty()) {
    ImGui::SameLine();
    if (ImGui::Button("Accept all")) take_suggestions(-1);
    ImGui::SameLine();
    if (ImGui::Button("Drop all")) drop_suggestions(-1);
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
    if (ImGui::Selectable(label, selected_ == static_cast<int>(j))) selected_ = static_cast<int>(j);
    if (static_cast<int>(j) == worst) ImGui::PopStyleColor();
    hint("Number, name, the distance in photo pixels from the pair's pixel to where its mesh point\n"
         "lands on the photo under the current cameras (the worst in red), and the pixel. Delete removes it.");
  }
  ImGui::EndChild();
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

} // namespace morphotex::app
