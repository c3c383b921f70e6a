#include "app/viewer.h"

#include "app/camera_controller.h"
#include "app/feature_editor.h"
#include "app/picking.h"
#include "app/solver_worker.h"
#include "core/error.h"
#include "core/operators.h"
#include "core/parallel.h"
#include "io/default_scene.h"
#include "io/gltf_writer.h"
#include "io/mesh_io.h"
#include "io/image.h"
#include "io/preview.h"
#include "io/result_writer.h"
#include "io/scene.h"
#include "render/mesh_view.h"
#include "render/offscreen.h"

#include <epoxy/gl.h>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <Eigen/Dense>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <thread>
#include <unordered_map>

namespace fs = std::filesystem;

namespace morphotex::app {

CLI::App* add_view_command(CLI::App& app, ViewerOptions& options) {
  auto* view = app.add_subcommand("view", "Open the interactive viewer (the default with no arguments)");
  view->add_option("scene", options.scene, "SCENE.json (default: the elephant demo, or the generated default scene without the fetched assets)");
  view->add_flag("--solve", options.solve, "Solve to convergence before the screenshot");
  view->add_option("--screenshot", options.screenshot, "Save the 3D view as this PNG and exit (scripted capture)");
  view->add_option("--size", options.size, "Screenshot size WIDTHxHEIGHT");
  view->add_option("--view", options.view, "Screenshot view: global, front, side or back")
      ->check(CLI::IsMember({"global", "front", "side", "back"}));
  view->add_option("--turntable", options.turntable, "Save N screenshots around the model (name_000.png ...)");
  view->add_flag("--transparent", options.transparent, "Transparent background in screenshots");
  view->add_flag("--no-deform", options.no_deform, "Texture only: keep the shape (as solve --no-deform)");
  view->add_option("--orbit", options.orbit_degrees,
                   "Screenshot: turn the view this many degrees about the vertical (from the photo's view with "
                   "--view global: the model seen from another side)");
  view->add_option("--elevation", options.elevation_degrees,
                   "Screenshot: look from this many degrees above the horizon (leaves the photo's view)");
  view->add_option("--benchmark-frames", options.benchmark_frames,
                   "Measure N frames while the solver runs and N idle, print median and 99th percentile");
  return view;
}

namespace {

std::string default_generated_scene() {
  const fs::path dir = fs::temp_directory_path() / "morphotex-default-scene";
  if (!fs::exists(dir / "scene.json")) io::write_default_scene(dir.string());
  return (dir / "scene.json").string();
}

fs::path examples_dir() {
  const char* override_dir = std::getenv("MORPHOTEX_EXAMPLES");
  return override_dir ? fs::path(override_dir) : fs::path(MORPHOTEX_EXAMPLES_DIR);
}

/// The demo scenes whose mesh and photo are present, by name, for the Demos menu.
std::vector<std::pair<std::string, fs::path>> available_demos() {
  std::vector<std::pair<std::string, fs::path>> demos;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(examples_dir(), ec)) {
    const fs::path& p = entry.path();
    if (p.extension() != ".json" || p.stem().extension() == ".autosave") continue;
    try {
      const auto doc = nlohmann::json::parse(std::ifstream(p));
      if (fs::exists(p.parent_path() / doc.at("mesh").get<std::string>()) &&
          fs::exists(p.parent_path() / doc.at("image").get<std::string>()))
        demos.emplace_back(p.stem().string(), p);
    } catch (const std::exception&) {
      // Not a scene: not listed.
    }
  }
  std::sort(demos.begin(), demos.end());
  return demos;
}

/// The scene `morphotex` opens without arguments: the elephant demo where its
/// fetched assets are present, otherwise the generated default scene.
std::string default_scene_path() {
  const fs::path demo = examples_dir() / "elephant.json";
  if (fs::exists(demo)) {
    try {
      (void)io::load_scene(demo.string(), false);
      return demo.string();
    } catch (const Error&) {
      // Assets not fetched: fall through to the generated scene.
    }
  }
  std::fprintf(stderr,
               "morphotex: the elephant demo needs its assets (run scripts/fetch-assets.sh); opening the generated "
               "default scene\n");
  return default_generated_scene();
}

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%d-%H%M%S", std::localtime(&now));
  return text;
}

/// Everything the viewer shows and edits.
class Viewer {
public:
  Viewer(GLFWwindow* window, const std::string& scene_path) : window_(window), demos_(available_demos()) {
    load(scene_path);
  }

  void load(const std::string& path) {
    io::Scene scene = io::load_scene(path, false); // fewer than 4 features is a scene being authored
    scene_ = std::move(scene);
    editor_.reset(scene_.features);
    io::apply_scene_params(scene_.params, params_);
    view_ = std::make_unique<render::MeshView>();
    view_->set_faces(scene_.mesh.F);
    view_->set_photo(scene_.image.width, scene_.image.height, scene_.image.rgba);
    build_edge_faces();
    camera_.reset(scene_.mesh.V);
    snapshot_.reset();
    history_.clear();
    upload_original();
    message_ = "loaded " + path;
    (void)restore_autosave(); // replaces the message when it restores
    restart(true);
  }

  /// Sends the current features and parameters to the worker.
  /// Edits not yet saved also go to SCENE.autosave.json after every change, so
  /// that a crash or a killed session loses nothing; a successful save removes it.
  [[nodiscard]] std::string autosave_path() const {
    const fs::path p(scene_.path);
    return (p.parent_path() / (p.stem().string() + ".autosave.json")).string();
  }

  void write_autosave() {
    if (!editor_.dirty()) return;
    try {
      io::Scene copy = scene_;
      copy.features = editor_.features();
      io::save_scene(autosave_path(), copy);
    } catch (const Error& e) {
      message_ = std::string("autosave failed: ") + e.what();
    }
  }

  bool restore_autosave() {
    const std::string path = autosave_path();
    std::error_code ec;
    if (!fs::exists(path) || fs::last_write_time(path, ec) < fs::last_write_time(scene_.path, ec)) return false;
    try {
      // The autosave sits beside the scene and names the same mesh and photo.
      const io::Scene saved = io::load_scene(path, false);
      const auto before = editor_.features();
      editor_.preview(saved.features);
      editor_.commit_drag(before); // one undoable step, and unsaved
      message_ = "restored unsaved edits from " + path + " (Ctrl+S keeps them, Ctrl+Z steps back)";
      return true;
    } catch (const std::exception& e) {
      message_ = "could not read " + path + ": " + e.what();
      return false;
    }
  }

  void restart(bool from_original) {
    scene_.features = editor_.features();
    write_autosave();
    try {
      worker_.set_problem(io::to_problem(scene_), params_, from_original);
      if (auto_run_) worker_.run();
    } catch (const Error& e) {
      message_ = e.what();
    }
    history_.clear();
  }

  /// Picks up the newest snapshot without waiting for the solver.
  void poll_solver() {
    auto latest = worker_.latest();
    if (latest && latest != snapshot_) {
      if (!snapshot_ && !user_moved_view_) global_view_ = true; // first result: show it as the photo sees it
      snapshot_ = latest;
      if (history_.empty() || snapshot_->iteration <= static_cast<int>(history_.size())) history_.clear();
      history_.push_back(static_cast<float>(snapshot_->energy));
      upload();
    }
    const auto status = worker_.status();
    if (!status.error.empty()) message_ = status.error;
  }

  void upload_original() {
    const Eigen::MatrixXd& V = scene_.mesh.V;
    Eigen::MatrixXd cameras(V.rows(), 8);
    cameras.setZero();
    view_->set_shape(V, core::vertex_normals(V, scene_.mesh.F), cameras,
                     std::vector<std::uint8_t>(scene_.mesh.F.rows(), 0), std::vector<float>(scene_.mesh.F.rows(), 0));
  }

  void upload() {
    if (!snapshot_) return upload_original();
    const auto start = std::chrono::steady_clock::now();
    // Normals and stretch come with the snapshot, computed on the solver's thread.
    if (show_original_)
      view_->set_shape(scene_.mesh.V, core::vertex_normals(scene_.mesh.V, scene_.mesh.F), snapshot_->cameras,
                       snapshot_->textured, snapshot_->stretch);
    else
      view_->set_shape(snapshot_->V, snapshot_->normals, snapshot_->cameras, snapshot_->textured, snapshot_->stretch);
    upload_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    rebuild_outline();
  }

  [[nodiscard]] const Eigen::MatrixXd& shape() const {
    return (snapshot_ && !show_original_) ? snapshot_->V : scene_.mesh.V;
  }

  /// The photo pixels a viewport of width x height shows from the global
  /// camera: the whole photo with a margin (what overhangs it stays in view),
  /// letterboxed to the viewport's aspect.
  struct PhotoFrame {
    double x0, y0, x1, y1;
  };
  [[nodiscard]] PhotoFrame photo_frame(double width, double height) const {
    const double pw = scene_.image.width, ph = scene_.image.height, margin = 0.06 * std::max(pw, ph);
    PhotoFrame f{-margin, -margin, pw + margin, ph + margin};
    const double aspect = width / std::max(1.0, height), frame_aspect = (f.x1 - f.x0) / (f.y1 - f.y0);
    if (aspect > frame_aspect) {
      const double extra = (aspect * (f.y1 - f.y0) - (f.x1 - f.x0)) / 2;
      f.x0 -= extra, f.x1 += extra;
    } else {
      const double extra = ((f.x1 - f.x0) / aspect - (f.y1 - f.y0)) / 2;
      f.y0 -= extra, f.y1 += extra;
    }
    return f;
  }

  void matrices(int width, int height, glm::mat4& mv, glm::mat4& proj) const {
    if (global_view_ && snapshot_) {
      const PhotoFrame f = photo_frame(width, height);
      core::AffineCamera cam = snapshot_->global_camera;
      cam.c -= Eigen::Vector2d(f.x0, f.y0);
      CameraController::photo_matrices(cam, f.x1 - f.x0, f.y1 - f.y0, shape(), mv, proj);
    } else {
      mv = camera_.model_view();
      proj = camera_.projection(float(width) / std::max(1, height));
    }
  }

  /// Where a 3D point lands in the 3D view (screen pixels), or nothing if behind.
  [[nodiscard]] std::optional<ImVec2> to_screen(const Eigen::Vector3d& p) const {
    const glm::vec4 clip = frame_view_projection_ * glm::vec4(p.x(), p.y(), p.z(), 1.0);
    if (clip.w <= 0) return std::nullopt;
    const float x = (clip.x / clip.w * 0.5f + 0.5f) * view_rect_.z + view_rect_.x;
    const float y = (0.5f - clip.y / clip.w * 0.5f) * view_rect_.w + view_rect_.y;
    return ImVec2(x, y);
  }

  [[nodiscard]] std::optional<Pick> pick_at(ImVec2 mouse) const {
    glm::mat4 mv, proj;
    matrices(int(view_rect_.z), int(view_rect_.w), mv, proj);
    const float nx = (mouse.x - view_rect_.x) / view_rect_.z * 2 - 1;
    const float ny = 1 - (mouse.y - view_rect_.y) / view_rect_.w * 2;
    const glm::mat4 inv = glm::inverse(proj * mv);
    glm::vec4 a = inv * glm::vec4(nx, ny, -1, 1), b = inv * glm::vec4(nx, ny, 1, 1);
    a /= a.w;
    b /= b.w;
    const Eigen::Vector3d origin(a.x, a.y, a.z), far_point(b.x, b.y, b.z);
    return pick_face(shape(), scene_.mesh.F, origin, (far_point - origin).normalized());
  }

  [[nodiscard]] Eigen::Vector3d feature_position(const io::FeatureSpec& f) const {
    const Eigen::MatrixXd& V = shape();
    if (f.vertex) return V.row(*f.vertex).transpose();
    const auto face = scene_.mesh.F.row(*f.face);
    return f.bary(0) * V.row(face(0)).transpose() + f.bary(1) * V.row(face(1)).transpose() +
           f.bary(2) * V.row(face(2)).transpose();
  }

  /// The feature's photo coordinate under the current cameras.
  [[nodiscard]] std::optional<Eigen::Vector2d> feature_uv(const io::FeatureSpec& f) const {
    if (!snapshot_ || snapshot_->uv.rows() != scene_.mesh.V.rows()) return std::nullopt;
    if (f.vertex) return Eigen::Vector2d(snapshot_->uv.row(*f.vertex).transpose());
    const auto face = scene_.mesh.F.row(*f.face);
    return Eigen::Vector2d(f.bary(0) * snapshot_->uv.row(face(0)).transpose() +
                           f.bary(1) * snapshot_->uv.row(face(1)).transpose() +
                           f.bary(2) * snapshot_->uv.row(face(2)).transpose());
  }

  void draw_3d(int fb_width, int fb_height, float scale_x, float scale_y) {
    glViewport(int(view_rect_.x * scale_x), int(fb_height - (view_rect_.y + view_rect_.w) * scale_y),
               int(view_rect_.z * scale_x), int(view_rect_.w * scale_y));
    glm::mat4 mv, proj;
    matrices(int(view_rect_.z), int(view_rect_.w), mv, proj);
    view_->draw(mv, proj, draw_options_);
  }

  void render_to(render::OffscreenTarget& target, bool transparent) const {
    target.bind();
    glClearColor(0.16f, 0.17f, 0.19f, transparent ? 0.0f : 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glm::mat4 mv, proj;
    matrices(target.width(), target.height(), mv, proj);
    view_->draw(mv, proj, draw_options_);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  void save_screenshot(const std::string& path, int width, int height, bool transparent) {
    render::OffscreenTarget target(width, height);
    render_to(target, transparent);
    io::Image image{width, height, target.read_rgba(), transparent};
    io::save_png(path, image);
  }

  void screenshot() {
    fs::create_directories("screenshots");
    const std::string path = "screenshots/morphotex-" + timestamp() + ".png";
    try {
      save_screenshot(path, int(view_rect_.z) * screenshot_scale_, int(view_rect_.w) * screenshot_scale_,
                      screenshot_transparent_);
      message_ = "saved " + path;
    } catch (const std::exception& e) {
      message_ = std::string("screenshot failed: ") + e.what();
    }
  }

  void save_scene() {
    scene_.features = editor_.features();
    try {
      io::save_scene(scene_.path, scene_);
      editor_.mark_saved();
      std::error_code ec;
      fs::remove(autosave_path(), ec);
      message_ = "saved " + scene_.path;
    } catch (const Error& e) {
      message_ = e.what();
    }
  }

  void export_obj() {
    if (!snapshot_) {
      message_ = "nothing to export yet: run the solver";
      return;
    }
    const std::string dir = (fs::path(scene_.path).parent_path() / "morphotex-result").string();
    try {
      io::SolveRecord record;
      record.scene_path = scene_.path;
      record.params = params_;
      record.vertex_count = scene_.mesh.vertex_count();
      record.feature_count = static_cast<int>(editor_.features().size());
      record.converged = snapshot_->converged;
      record.steps.push_back(*snapshot_);
      io::Scene edited = scene_;
      edited.features = editor_.features();
      record.features = io::to_problem(edited).features;
      for (const auto& f : edited.features) record.feature_names.push_back(f.name);
      record.faces = scene_.mesh.F;
      io::write_result(dir, scene_.mesh.F, *snapshot_, scene_.image_path, scene_.image,
                       io::make_report(record, *snapshot_), nullptr);
      message_ = "exported " + dir + "/result.obj";
    } catch (const Error& e) {
      message_ = e.what();
    }
  }

  void export_glb() {
    if (!snapshot_) {
      message_ = "nothing to export yet: run the solver";
      return;
    }
    const std::string path = (fs::path(scene_.path).parent_path() / "morphotex-result.glb").string();
    try {
      io::write_glb(path, scene_.mesh.F, *snapshot_, scene_.image);
      message_ = "exported " + path;
    } catch (const Error& e) {
      message_ = e.what();
    }
  }

  /// Key presses arrive through GLFW's callback (queued), so that a press and
  /// release between two frames still counts.
  void key_pressed(int key, int mods) { keys_.emplace_back(key, mods); }

  void handle_shortcuts() {
    ImGuiIO& io = ImGui::GetIO();
    auto keys = std::move(keys_);
    keys_.clear();
    if (io.WantTextInput) return;
    for (const auto& [key, mods] : keys) {
      const bool ctrl = mods & GLFW_MOD_CONTROL, shift = mods & GLFW_MOD_SHIFT;
      if (ctrl && key == GLFW_KEY_Z) {
        if (shift ? editor_.redo() : editor_.undo()) restart(false);
      } else if (ctrl && key == GLFW_KEY_Y) {
        if (editor_.redo()) restart(false);
      } else if (ctrl && key == GLFW_KEY_S) {
        save_scene();
      } else if (key == GLFW_KEY_F12) {
        screenshot();
      } else if (!ctrl && key == GLFW_KEY_R) {
        camera_.reset(shape());
        global_view_ = false;
      } else if (!ctrl && key == GLFW_KEY_G) {
        global_view_ = !global_view_;
      } else if (key == GLFW_KEY_ESCAPE) {
        pending_.reset();
      } else if ((key == GLFW_KEY_DELETE || key == GLFW_KEY_BACKSPACE) && selected_ >= 0) {
        editor_.remove(selected_);
        selected_ = -1;
        restart(false);
      }
    }
  }

  void build_ui() {
    ImGuiIO& io = ImGui::GetIO();
    const float W = io.DisplaySize.x, H = io.DisplaySize.y;
    const float menu_h = ImGui::GetFrameHeight(), status_h = ImGui::GetFrameHeight() + 6;
    const float panel_w = 330, photo_w = std::max(200.0f, (W - panel_w) * 0.42f);

    if (ImGui::BeginMainMenuBar()) {
      if (ImGui::BeginMenu("File")) {
        if (ImGui::MenuItem("Save scene", "Ctrl+S")) save_scene();
        if (ImGui::MenuItem("Export OBJ + MTL + PNG")) export_obj();
        if (ImGui::MenuItem("Export binary glTF (.glb)")) export_glb();
        if (ImGui::MenuItem("Screenshot", "F12")) screenshot();
        ImGui::Separator();
        if (ImGui::MenuItem("Quit")) glfwSetWindowShouldClose(window_, GLFW_TRUE);
        ImGui::EndMenu();
      }
      if (ImGui::BeginMenu("Demos")) {
        // Edits to the open scene are in its autosave: switching loses nothing.
        for (const auto& [name, path] : demos_)
          if (ImGui::MenuItem(name.c_str(), nullptr, fs::path(scene_.path) == path)) open(path.string());
        if (demos_.empty()) ImGui::TextDisabled("none: run scripts/fetch-assets.sh");
        ImGui::Separator();
        if (ImGui::MenuItem("Generated default scene")) open(default_generated_scene());
        ImGui::EndMenu();
      }
      if (ImGui::BeginMenu("Edit")) {
        if (ImGui::MenuItem("Undo", "Ctrl+Z", false, editor_.can_undo()) && editor_.undo()) restart(false);
        if (ImGui::MenuItem("Redo", "Ctrl+Shift+Z", false, editor_.can_redo()) && editor_.redo()) restart(false);
        ImGui::EndMenu();
      }
      if (ImGui::BeginMenu("View")) {
        if (ImGui::MenuItem("Reset view", "R")) {
          camera_.reset(shape());
          global_view_ = false;
        }
        ImGui::MenuItem("View from the global camera", "G", &global_view_);
        ImGui::EndMenu();
      }
      ImGui::EndMainMenuBar();
    }

    const ImGuiWindowFlags fixed = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse;
    ImGui::SetNextWindowPos(ImVec2(0, menu_h));
    ImGui::SetNextWindowSize(ImVec2(panel_w, H - menu_h - status_h));
    ImGui::Begin("Controls", nullptr, fixed);
    build_solver_panel();
    build_display_panel();
    build_feature_list();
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
    build_photo_panel();
    ImGui::End();

    ImGui::SetNextWindowPos(ImVec2(0, H - status_h));
    ImGui::SetNextWindowSize(ImVec2(W, status_h));
    ImGui::Begin("Status", nullptr, fixed | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar);
    const auto status = worker_.status();
    char text[512];
    std::snprintf(text, sizeof text, "%s | iteration %d%s | E %.4e | step %.1f ms | %.0f fps | %s%s",
                  status.busy ? "solving" : (status.running ? "running" : "paused"), status.iteration,
                  status.converged ? " (converged)" : "", snapshot_ ? snapshot_->energy : 0.0,
                  snapshot_ ? snapshot_->ms.total : 0.0, io.Framerate, editor_.dirty() ? "unsaved edits | " : "",
                  message_.c_str());
    ImGui::TextUnformatted(text);
    ImGui::End();

    handle_view_input();
    draw_overlays();
    build_quit_dialog();
  }

  void build_solver_panel() {
    if (!ImGui::CollapsingHeader("Solver", ImGuiTreeNodeFlags_DefaultOpen)) return;
    bool changed = false;
    float alpha = float(params_.alpha), beta = float(params_.beta), epsilon = float(params_.epsilon);
    changed |= ImGui::SliderFloat("alpha", &alpha, 0.0f, 1.0f, "%.3f");
    changed |= ImGui::SliderFloat("beta", &beta, 0.25f, 6.0f, "%.2f");
    changed |= ImGui::SliderFloat("epsilon", &epsilon, 1e-4f, 1.0f, "%.4f", ImGuiSliderFlags_Logarithmic);
    changed |= ImGui::SliderInt("iterations", &params_.iterations, 1, 200);
    int mode = static_cast<int>(params_.deform_mode);
    const char* modes[] = {"laplacian", "arap", "sr-arap"};
    changed |= ImGui::Combo("deform", &mode, modes, 3);
    changed |= ImGui::Checkbox("deform the shape", &params_.deform);
    if (changed) {
      params_.alpha = alpha;
      params_.beta = beta;
      params_.epsilon = epsilon;
      params_.deform_mode = static_cast<core::DeformMode>(mode);
      history_.clear();
      worker_.set_params(params_);
      if (auto_run_) worker_.run();
    }
    if (ImGui::Button("Run")) {
      auto_run_ = true;
      worker_.run();
    }
    ImGui::SameLine();
    if (ImGui::Button("Pause")) {
      auto_run_ = false;
      worker_.pause();
    }
    ImGui::SameLine();
    if (ImGui::Button("Step")) {
      auto_run_ = false;
      worker_.step();
    }
    ImGui::SameLine();
    if (ImGui::Button("Reset")) {
      auto_run_ = false;
      history_.clear();
      worker_.reset();
      snapshot_.reset();
      upload_original();
    }
    if (!history_.empty())
      ImGui::PlotLines("energy", history_.data(), static_cast<int>(history_.size()), 0, nullptr, FLT_MAX, FLT_MAX,
                       ImVec2(0, 60));
    if (snapshot_)
      ImGui::Text("last step %.1f ms: geodesic %.1f, cameras %.1f,\ndeform %.1f, visibility %.1f; upload %.1f ms",
                  snapshot_->ms.total, snapshot_->ms.geodesic, snapshot_->ms.cameras, snapshot_->ms.deform,
                  snapshot_->ms.visibility, upload_ms_);
  }

  void build_display_panel() {
    if (!ImGui::CollapsingHeader("Display", ImGuiTreeNodeFlags_DefaultOpen)) return;
    ImGui::Checkbox("wireframe", &draw_options_.wireframe);
    if (ImGui::Checkbox("original shape", &show_original_)) upload();
    ImGui::Checkbox("feature markers", &show_markers_);
    ImGui::Checkbox("texture stretch heat map", &draw_options_.stretch);
    ImGui::Checkbox("outline on the photo", &show_outline_);
    ImGui::Checkbox("view from the global camera", &global_view_);
    ImGui::SliderFloat("onion skin", &onion_opacity_, 0.0f, 1.0f, "%.2f");
    ImGui::Checkbox("global camera frustum", &show_frustum_);
    ImGui::SliderInt("screenshot scale", &screenshot_scale_, 1, 4);
    ImGui::Checkbox("transparent screenshots", &screenshot_transparent_);
  }

  void build_feature_list() {
    if (!ImGui::CollapsingHeader("Features", ImGuiTreeNodeFlags_DefaultOpen)) return;
    ImGui::TextWrapped(pending_.has_value() ? "Now click the matching point on the photo (Esc cancels)."
                                            : "Click the mesh, then the photo, to add a pair. Drag a marker "
                                              "to move it; Delete removes the selected one.");
    const auto& features = editor_.features();
    int worst = -1;
    double worst_error = -1;
    std::vector<double> errors(features.size(), -1);
    for (std::size_t j = 0; j < features.size(); ++j)
      if (auto uv = feature_uv(features[j])) {
        errors[j] = (*uv - features[j].pixel).norm();
        if (errors[j] > worst_error) {
          worst_error = errors[j];
          worst = static_cast<int>(j);
        }
      }
    if (selected_ >= 0 && selected_ < static_cast<int>(features.size())) {
      // Landmark names ("left eye") make a scene readable; renaming is an edit like any other.
      char name[64];
      std::snprintf(name, sizeof name, "%s", features[selected_].name.c_str());
      if (ImGui::InputText("name", name, sizeof name, ImGuiInputTextFlags_EnterReturnsTrue)) {
        editor_.rename(selected_, name);
        scene_.features = editor_.features(); // no restart: the solver does not read names
        write_autosave();
      }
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
    }
    ImGui::EndChild();
  }

  void build_photo_panel() {
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    const float fit = 0.94f * std::min(avail.x / scene_.image.width, avail.y / scene_.image.height); // room for markers at the border
    const float zoom = fit * photo_zoom_;
    photo_origin_ = ImVec2(origin.x + photo_pan_.x + (avail.x - scene_.image.width * zoom) / 2,
                           origin.y + photo_pan_.y + (avail.y - scene_.image.height * zoom) / 2);
    ImGui::InvisibleButton("photo canvas", avail, ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                                                       ImGuiButtonFlags_MouseButtonMiddle);
    const bool hovered = ImGui::IsItemHovered();
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->PushClipRect(origin, ImVec2(origin.x + avail.x, origin.y + avail.y), true);
    draw->AddRectFilled(origin, ImVec2(origin.x + avail.x, origin.y + avail.y), IM_COL32(40, 42, 46, 255));
    const ImVec2 end(photo_origin_.x + scene_.image.width * zoom, photo_origin_.y + scene_.image.height * zoom);
    draw->AddImage(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(view_->photo_texture())), photo_origin_, end);
    auto to_panel = [&](const Eigen::Vector2d& p) {
      return ImVec2(photo_origin_.x + float(p.x()) * zoom, photo_origin_.y + float(p.y()) * zoom);
    };
    if (show_outline_ && snapshot_) draw_outline(draw, to_panel);
    const auto& features = editor_.features();
    for (std::size_t j = 0; j < features.size(); ++j) {
      const ImVec2 p = to_panel(features[j].pixel);
      if (auto uv = feature_uv(features[j])) draw->AddLine(p, to_panel(*uv), IM_COL32(255, 200, 60, 255), 1.5f);
      const bool sel = static_cast<int>(j) == selected_;
      draw->AddCircleFilled(p, sel ? 6.0f : 4.5f, sel ? IM_COL32(255, 80, 80, 255) : IM_COL32(40, 220, 255, 255));
      char number[24];
      std::snprintf(number, sizeof number, "%zu", j);
      draw->AddText(ImVec2(p.x + 6, p.y - 8), IM_COL32(255, 255, 255, 230), number);
    }
    draw->PopClipRect();

    // Zoom about the cursor, pan with the right or middle button.
    ImGuiIO& io = ImGui::GetIO();
    if (hovered && io.MouseWheel != 0) {
      const float old = photo_zoom_;
      photo_zoom_ = std::clamp(photo_zoom_ * std::pow(1.15f, io.MouseWheel), 0.2f, 40.0f);
      const float k = photo_zoom_ / old;
      const ImVec2 centre(origin.x + avail.x / 2 + photo_pan_.x, origin.y + avail.y / 2 + photo_pan_.y);
      photo_pan_.x += (io.MousePos.x - centre.x) * (1 - k);
      photo_pan_.y += (io.MousePos.y - centre.y) * (1 - k);
    }
    if (ImGui::IsItemActive() && (ImGui::IsMouseDragging(ImGuiMouseButton_Right) || ImGui::IsMouseDragging(ImGuiMouseButton_Middle))) {
      photo_pan_.x += io.MouseDelta.x;
      photo_pan_.y += io.MouseDelta.y;
    }
    const Eigen::Vector2d mouse_pixel((io.MousePos.x - photo_origin_.x) / zoom, (io.MousePos.y - photo_origin_.y) / zoom);
    const bool inside = mouse_pixel.x() >= 0 && mouse_pixel.y() >= 0 && mouse_pixel.x() <= scene_.image.width &&
                        mouse_pixel.y() <= scene_.image.height;
    if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
      // Grab a marker, or finish a pending pair.
      photo_drag_ = -1;
      for (std::size_t j = 0; j < features.size(); ++j) {
        const ImVec2 p = to_panel(features[j].pixel);
        if (std::hypot(p.x - io.MousePos.x, p.y - io.MousePos.y) < 7) photo_drag_ = static_cast<int>(j);
      }
      if (photo_drag_ >= 0 && !pending_) {
        selected_ = photo_drag_;
        drag_before_ = features;
      } else if (pending_ && inside) {
        io::FeatureSpec spec;
        spec.face = pending_->face;
        spec.bary = pending_->bary;
        spec.pixel = mouse_pixel;
        editor_.add(spec);
        selected_ = static_cast<int>(editor_.features().size()) - 1;
        message_ = "added feature " + std::to_string(selected_);
        pending_.reset();
        photo_drag_ = -1;
        restart(false);
      }
    }
    if (photo_drag_ >= 0 && ImGui::IsMouseDragging(ImGuiMouseButton_Left) && inside) {
      auto moved = editor_.features();
      moved[photo_drag_].pixel = mouse_pixel;
      editor_.preview(moved);
    }
    if (photo_drag_ >= 0 && ImGui::IsMouseReleased(ImGuiMouseButton_Left)) {
      if (editor_.features()[photo_drag_].pixel != drag_before_[photo_drag_].pixel) {
        editor_.commit_drag(drag_before_);
        restart(false);
      }
      photo_drag_ = -1;
    }
  }

  /// The boundary of the textured region in photo coordinates: edges with
  /// exactly one textured face. Rebuilt per snapshot, not per frame.
  void rebuild_outline() {
    outline_.clear();
    if (!snapshot_) return;
    const auto& T = snapshot_->textured;
    for (Eigen::Index e = 0; e < edges_.rows(); ++e) {
      const int f0 = edge_faces_(e, 0), f1 = edge_faces_(e, 1);
      const bool t0 = f0 >= 0 && T[f0], t1 = f1 >= 0 && T[f1];
      if (t0 != t1)
        outline_.emplace_back(snapshot_->uv.row(edges_(e, 0)).transpose(), snapshot_->uv.row(edges_(e, 1)).transpose());
    }
  }

  /// Each edge's one or two faces (-1 where there is none), for the outline.
  void build_edge_faces() {
    edges_ = core::unique_edges(scene_.mesh.F);
    std::unordered_map<std::uint64_t, int> index;
    index.reserve(edges_.rows() * 2);
    for (Eigen::Index e = 0; e < edges_.rows(); ++e)
      index[(std::uint64_t(edges_(e, 0)) << 32) | std::uint32_t(edges_(e, 1))] = static_cast<int>(e);
    edge_faces_ = Eigen::MatrixXi::Constant(edges_.rows(), 2, -1);
    for (Eigen::Index f = 0; f < scene_.mesh.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        const auto [a, b] = std::minmax(scene_.mesh.F(f, k), scene_.mesh.F(f, (k + 1) % 3));
        const int e = index[(std::uint64_t(a) << 32) | std::uint32_t(b)];
        edge_faces_(e, edge_faces_(e, 0) < 0 ? 0 : 1) = static_cast<int>(f);
      }
  }

  template <typename ToPanel>
  void draw_outline(ImDrawList* draw, const ToPanel& to_panel) {
    for (const auto& [a, b] : outline_) draw->AddLine(to_panel(a), to_panel(b), IM_COL32(120, 255, 120, 220), 1.0f);
  }

  void handle_view_input() {
    ImGuiIO& io = ImGui::GetIO();
    const bool over_view = io.MousePos.x >= view_rect_.x && io.MousePos.x < view_rect_.x + view_rect_.z &&
                           io.MousePos.y >= view_rect_.y && io.MousePos.y < view_rect_.y + view_rect_.w;
    if (io.WantCaptureMouse && !view_dragging_) return;
    if (over_view && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
      press_ = io.MousePos;
      view_dragging_ = true;
      mesh_drag_ = -1;
      if (show_markers_) {
        const auto& features = editor_.features();
        for (std::size_t j = 0; j < features.size(); ++j)
          if (auto s = to_screen(feature_position(features[j])))
            if (std::hypot(s->x - io.MousePos.x, s->y - io.MousePos.y) < 8) mesh_drag_ = static_cast<int>(j);
        if (mesh_drag_ >= 0) {
          selected_ = mesh_drag_;
          drag_before_ = features;
        }
      }
    }
    if (over_view && (ImGui::IsMouseClicked(ImGuiMouseButton_Right) || ImGui::IsMouseClicked(ImGuiMouseButton_Middle)))
      view_dragging_ = true;
    if (view_dragging_) {
      if (mesh_drag_ >= 0 && ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
        if (auto hit = pick_at(io.MousePos)) {
          auto moved = editor_.features();
          moved[mesh_drag_].vertex.reset();
          moved[mesh_drag_].face = hit->face;
          moved[mesh_drag_].bary = hit->bary;
          editor_.preview(moved);
        }
      } else if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
        if (io.MouseDelta.x != 0 || io.MouseDelta.y != 0) {
          global_view_ = false;
          user_moved_view_ = true;
          camera_.orbit(io.MouseDelta.x, io.MouseDelta.y);
        }
      } else if (ImGui::IsMouseDown(ImGuiMouseButton_Right) || ImGui::IsMouseDown(ImGuiMouseButton_Middle)) {
        global_view_ = false;
        camera_.pan(io.MouseDelta.x, io.MouseDelta.y, view_rect_.w);
      }
    }
    if (ImGui::IsMouseReleased(ImGuiMouseButton_Left) && view_dragging_) {
      const bool click = std::hypot(io.MousePos.x - press_.x, io.MousePos.y - press_.y) < 3;
      if (mesh_drag_ >= 0) {
        if (!click) {
          editor_.commit_drag(drag_before_);
          restart(false);
        }
      } else if (click) {
        if (auto hit = pick_at(io.MousePos)) {
          pending_ = hit;
          message_ = "picked face " + std::to_string(hit->face) + ": now click the photo";
        }
      }
      mesh_drag_ = -1;
    }
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left) && !ImGui::IsMouseDown(ImGuiMouseButton_Right) &&
        !ImGui::IsMouseDown(ImGuiMouseButton_Middle))
      view_dragging_ = false;
    if (over_view && !io.WantCaptureMouse && io.MouseWheel != 0) {
      global_view_ = false;
      camera_.zoom(io.MouseWheel);
    }
  }

  void draw_overlays() {
    ImDrawList* draw = ImGui::GetForegroundDrawList();
    draw->PushClipRect(ImVec2(view_rect_.x, view_rect_.y), ImVec2(view_rect_.x + view_rect_.z, view_rect_.y + view_rect_.w));
    if (global_view_ && snapshot_ && onion_opacity_ > 0) {
      // The photo over the view, in the same frame as the 3D projection.
      const PhotoFrame f = photo_frame(view_rect_.z, view_rect_.w);
      const float sx = view_rect_.z / float(f.x1 - f.x0), sy = view_rect_.w / float(f.y1 - f.y0);
      const ImVec2 a(view_rect_.x + float(-f.x0) * sx, view_rect_.y + float(-f.y0) * sy);
      const float w = scene_.image.width * sx, h = scene_.image.height * sy;
      draw->AddImage(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(view_->photo_texture())), a,
                     ImVec2(a.x + w, a.y + h), ImVec2(0, 0), ImVec2(1, 1),
                     IM_COL32(255, 255, 255, int(onion_opacity_ * 255)));
    }
    if (show_markers_) {
      const auto& features = editor_.features();
      for (std::size_t j = 0; j < features.size(); ++j)
        if (auto s = to_screen(feature_position(features[j]))) {
          const bool sel = static_cast<int>(j) == selected_;
          draw->AddCircleFilled(*s, sel ? 6.0f : 4.5f, sel ? IM_COL32(255, 80, 80, 255) : IM_COL32(40, 220, 255, 255));
          char number[24];
          std::snprintf(number, sizeof number, "%zu", j);
          draw->AddText(ImVec2(s->x + 6, s->y - 8), IM_COL32(255, 255, 255, 230), number);
        }
      if (pending_) {
        const auto face = scene_.mesh.F.row(pending_->face);
        const Eigen::MatrixXd& V = shape();
        const Eigen::Vector3d p = pending_->bary(0) * V.row(face(0)).transpose() +
                                  pending_->bary(1) * V.row(face(1)).transpose() +
                                  pending_->bary(2) * V.row(face(2)).transpose();
        if (auto s = to_screen(p)) draw->AddCircle(*s, 8.0f, IM_COL32(255, 255, 0, 255), 0, 2.5f);
      }
    }
    if (show_frustum_ && snapshot_ && !global_view_) draw_frustum(draw);
    draw->PopClipRect();
  }

  void draw_frustum(ImDrawList* draw) {
    // An affine camera's frustum is a box: the photo's rectangle swept along the viewing direction.
    const core::AffineCamera& cam = snapshot_->global_camera;
    const Eigen::Vector3d d = cam.view_direction();
    const Eigen::MatrixXd& V = shape();
    const Eigen::VectorXd depth = V * d;
    const Eigen::Vector3d centre = V.colwise().mean().transpose();
    Eigen::Matrix3d A;
    A.row(0) = cam.M.row(0);
    A.row(1) = cam.M.row(1);
    A.row(2) = d.transpose();
    const Eigen::Matrix3d inv = A.inverse();
    auto corner = [&](double x, double y, double z) {
      return Eigen::Vector3d(inv * Eigen::Vector3d(x - cam.c(0), y - cam.c(1), z));
    };
    const double lo = depth.minCoeff() - 0.2 * (depth.maxCoeff() - depth.minCoeff()), hi = depth.maxCoeff();
    (void)centre;
    const double W = scene_.image.width, H = scene_.image.height;
    const Eigen::Vector3d c[8] = {corner(0, 0, lo), corner(W, 0, lo), corner(W, H, lo), corner(0, H, lo),
                                  corner(0, 0, hi), corner(W, 0, hi), corner(W, H, hi), corner(0, H, hi)};
    const int edges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
    for (const auto& e : edges) {
      auto a = to_screen(c[e[0]]), b = to_screen(c[e[1]]);
      if (a && b) draw->AddLine(*a, *b, IM_COL32(255, 210, 80, 200), e[0] < 4 && e[1] < 4 ? 2.0f : 1.0f);
    }
  }

  void build_quit_dialog() {
    if (glfwWindowShouldClose(window_) && editor_.dirty() && !quit_confirmed_) {
      glfwSetWindowShouldClose(window_, GLFW_FALSE);
      ImGui::OpenPopup("Unsaved edits");
    }
    if (ImGui::BeginPopupModal("Unsaved edits", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::Text("The features were edited since the scene was saved.");
      if (ImGui::Button("Save and quit")) {
        save_scene();
        if (!editor_.dirty()) {
          quit_confirmed_ = true;
          glfwSetWindowShouldClose(window_, GLFW_TRUE);
        }
        ImGui::CloseCurrentPopup();
      }
      ImGui::SameLine();
      if (ImGui::Button("Quit without saving")) {
        quit_confirmed_ = true;
        glfwSetWindowShouldClose(window_, GLFW_TRUE);
        ImGui::CloseCurrentPopup();
      }
      ImGui::SameLine();
      if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
      ImGui::EndPopup();
    }
  }

  /// Loads another scene, keeping the current one where that fails.
  void open(const std::string& path) {
    try {
      load(path);
    } catch (const Error& e) {
      message_ = e.what();
    }
  }

  void drop(const std::string& path) {
    const std::string ext = fs::path(path).extension().string();
    try {
      std::string lower = ext;
      for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (lower == ".json") {
        load(path);
      } else if (lower == ".png" || lower == ".jpg" || lower == ".jpeg" || lower == ".bmp" || lower == ".tga") {
        // A new photo for the same mesh: features whose pixel falls outside it are dropped.
        scene_.image = io::load_image(path);
        scene_.image_path = path;
        scene_.image_entry = fs::relative(path, fs::path(scene_.path).parent_path()).string();
        auto kept = editor_.features();
        std::erase_if(kept, [&](const io::FeatureSpec& f) {
          return f.pixel.x() > scene_.image.width || f.pixel.y() > scene_.image.height;
        });
        const auto before = editor_.features();
        editor_.preview(kept);
        editor_.commit_drag(before);
        view_->set_photo(scene_.image.width, scene_.image.height, scene_.image.rgba);
        restart(true);
        message_ = "photo " + path;
      } else {
        // A new mesh with the same photo: features on vertices or faces it lacks are dropped.
        core::Mesh mesh = io::load_mesh(path);
        scene_.mesh = std::move(mesh);
        scene_.mesh_path = path;
        scene_.mesh_entry = fs::relative(path, fs::path(scene_.path).parent_path()).string();
        auto kept = editor_.features();
        std::erase_if(kept, [&](const io::FeatureSpec& f) {
          return (f.vertex && *f.vertex >= scene_.mesh.vertex_count()) || (f.face && *f.face >= scene_.mesh.face_count());
        });
        const auto before = editor_.features();
        editor_.preview(kept);
        editor_.commit_drag(before);
        view_->set_faces(scene_.mesh.F);
        build_edge_faces();
        camera_.reset(scene_.mesh.V);
        snapshot_.reset();
        upload_original();
        restart(true);
        message_ = "mesh " + path;
      }
    } catch (const Error& e) {
      message_ = e.what();
    }
  }

  // Scripted capture.
  void solve_now(int max_iterations) {
    core::Solver solver(io::to_problem(scene_), params_);
    while (!solver.converged() && solver.iteration() < max_iterations) {
      auto snap = solver.step();
      std::printf("iteration %2d  E %.6e  %.1f ms%s\n", snap->iteration, snap->energy, snap->ms.total,
                  snap->converged ? "  converged" : "");
      snapshot_ = std::make_shared<const core::Snapshot>(std::move(*snap));
    }
    std::fflush(stdout);
    upload();
  }

  void set_scripted_view(const std::string& view, double orbit_degrees, std::optional<double> elevation_degrees) {
    camera_.reset(shape());
    global_view_ = view == "global" && snapshot_;
    if (view == "side") camera_.set_yaw_pitch(float(std::numbers::pi / 2), 0.0f);
    if (view == "back") camera_.set_yaw_pitch(float(std::numbers::pi), 0.0f);
    if (orbit_degrees == 0 && !elevation_degrees) return;
    // Leave the photo's view for the orbit camera looking the same way, then turn.
    if (global_view_) camera_.look_along(snapshot_->global_camera.view_direction());
    global_view_ = false;
    camera_.turn(static_cast<float>(orbit_degrees * std::numbers::pi / 180.0));
    if (elevation_degrees) camera_.set_pitch(static_cast<float>(*elevation_degrees * std::numbers::pi / 180.0));
    camera_.zoom(1.5f); // the framing sphere is loose for a model seen from the side
  }

  SolverWorker& worker() { return worker_; }
  core::SolverParams& mutable_params() { return params_; }
  double upload_ms() const { return upload_ms_; }
  CameraController& camera() { return camera_; }
  bool global_view() const { return global_view_; }
  void set_global_view(bool on) { global_view_ = on; }
  const core::SolverParams& params() const { return params_; }
  ImVec4& view_rect() { return view_rect_; }

private:
  GLFWwindow* window_;
  io::Scene scene_;
  FeatureEditor editor_;
  core::SolverParams params_;
  SolverWorker worker_;
  std::unique_ptr<render::MeshView> view_;
  std::shared_ptr<const core::Snapshot> snapshot_;
  std::vector<float> history_;
  CameraController camera_;
  Eigen::MatrixXi edges_, edge_faces_;
  render::DrawOptions draw_options_;
  ImVec4 view_rect_{0, 0, 1, 1};
  ImVec2 photo_origin_{0, 0}, photo_pan_{0, 0}, press_{0, 0};
  float photo_zoom_ = 1.0f, onion_opacity_ = 0.0f;
  bool auto_run_ = true, show_original_ = false, show_markers_ = true, show_outline_ = true, global_view_ = false;
  bool user_moved_view_ = false;
  bool show_frustum_ = false, view_dragging_ = false, quit_confirmed_ = false, screenshot_transparent_ = false;
  int screenshot_scale_ = 1, selected_ = -1, photo_drag_ = -1, mesh_drag_ = -1;
  FeatureEditor::Features drag_before_;
  std::optional<Pick> pending_;
  std::vector<std::pair<int, int>> keys_;
  glm::mat4 frame_view_projection_{1.0f};
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> outline_;
  std::vector<std::pair<std::string, fs::path>> demos_;
  std::string message_;
  double upload_ms_ = 0;

public:
  friend int run_view(const ViewerOptions& options);
};

Viewer* dropped_target = nullptr;

void on_drop(GLFWwindow*, int count, const char** paths) {
  if (dropped_target && count > 0) dropped_target->drop(paths[0]);
}

void on_key(GLFWwindow*, int key, int, int action, int mods) {
  if (dropped_target && action == GLFW_PRESS) dropped_target->key_pressed(key, mods);
}

bool parse_size(const std::string& text, int& w, int& h) {
  return std::sscanf(text.c_str(), "%dx%d", &w, &h) == 2 && w > 0 && h > 0 && w <= 16384 && h <= 16384;
}

} // namespace

int run_view(const ViewerOptions& options) {
  const bool scripted = !options.screenshot.empty();
  int shot_w = 1280, shot_h = 800;
  if (!parse_size(options.size, shot_w, shot_h)) throw InputError("--size must be WIDTHxHEIGHT, got " + options.size);
  const std::string scene_path = options.scene.empty() ? default_scene_path() : options.scene;
  // Check the scene before any window appears, for a clear error.
  (void)io::load_scene(scene_path, false);

  glfwSetErrorCallback([](int, const char* text) { std::fprintf(stderr, "morphotex: GLFW: %s\n", text); });
  if (!glfwInit())
    throw IoError("cannot open a window (no display?); run under Xvfb, e.g. xvfb-run -a morphotex view ... "
                  "--screenshot out.png");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  if (scripted) glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  GLFWwindow* window = glfwCreateWindow(1600, 900, "morphotex", nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    throw IoError("cannot create an OpenGL 3.3 window");
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);

  glfwSetKeyCallback(window, on_key); // before ImGui's backend, which chains it
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  int code = 0;
  // Leave a core to the render loop (Mesa's software renderer uses threads too).
  core::set_thread_count(std::max(1, static_cast<int>(std::thread::hardware_concurrency()) - 1));
  {
    Viewer viewer(window, scene_path);
    if (scripted) {
      std::printf("scene: %s\n", scene_path.c_str());
      if (options.no_deform) viewer.mutable_params().deform = false;
      if (options.solve) viewer.solve_now(viewer.params().iterations);
      viewer.set_scripted_view(options.view, options.orbit_degrees, options.elevation_degrees);
      const int frames = std::max(1, options.turntable);
      for (int k = 0; k < frames; ++k) {
        std::string path = options.screenshot;
        if (options.turntable > 0) {
          const fs::path p(options.screenshot);
          char suffix[16];
          std::snprintf(suffix, sizeof suffix, "_%03d", k);
          path = (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
          viewer.set_global_view(false);
          viewer.camera().set_yaw_pitch(float(2 * std::numbers::pi * k / frames), 0.25f);
        }
        viewer.save_screenshot(path, shot_w, shot_h, options.transparent);
        std::printf("wrote %s\n", path.c_str());
      }
    } else {
      dropped_target = &viewer;
      glfwSetDropCallback(window, on_drop);
      // --benchmark-frames: first N frames while the solver runs without end, then N idle.
      const int bench = options.benchmark_frames;
      std::vector<double> busy_ms, idle_ms, upload_ms;
      if (bench > 0) {
        glfwSwapInterval(0);
        viewer.mutable_params().tolerance = 0;
        viewer.mutable_params().iterations = 1000000;
        viewer.worker().set_params(viewer.mutable_params());
        viewer.worker().run();
      }
      auto frame_start = std::chrono::steady_clock::now();
      int frame = 0;
      while (!glfwWindowShouldClose(window)) { // the quit dialog clears the flag while edits are unsaved
        glfwPollEvents();
        if (glfwGetWindowAttrib(window, GLFW_ICONIFIED)) {
          glfwWaitEventsTimeout(0.1);
          continue;
        }
        viewer.poll_solver();
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        viewer.handle_shortcuts();
        viewer.build_ui();
        ImGui::Render();
        int fb_w = 0, fb_h = 0, win_w = 1, win_h = 1;
        glfwGetFramebufferSize(window, &fb_w, &fb_h);
        glfwGetWindowSize(window, &win_w, &win_h);
        glViewport(0, 0, fb_w, fb_h);
        glClearColor(0.16f, 0.17f, 0.19f, 1.0f);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        viewer.draw_3d(fb_w, fb_h, float(fb_w) / win_w, float(fb_h) / win_h);
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        glfwSwapBuffers(window);
        if (bench > 0) {
          glFinish();
          const auto now = std::chrono::steady_clock::now();
          const double ms = std::chrono::duration<double, std::milli>(now - frame_start).count();
          frame_start = now;
          ++frame;
          if (frame > 10 && frame <= 10 + bench) {
            busy_ms.push_back(ms);
            upload_ms.push_back(viewer.upload_ms());
          }
          if (frame == 10 + bench) viewer.worker().pause();
          if (frame > 20 + bench && frame <= 20 + 2 * bench) idle_ms.push_back(ms);
          if (frame == 20 + 2 * bench) break;
        }
      }
      if (bench > 0) {
        auto quantile = [](std::vector<double> v, double q) {
          std::sort(v.begin(), v.end());
          return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
        };
        std::printf("{\"frames\": %d, \"solving_median_ms\": %.2f, \"solving_p99_ms\": %.2f, "
                    "\"idle_median_ms\": %.2f, \"idle_p99_ms\": %.2f, \"upload_ms\": %.2f, \"steps\": %d}\n",
                    bench, quantile(busy_ms, 0.5), quantile(busy_ms, 0.99), quantile(idle_ms, 0.5),
                    quantile(idle_ms, 0.99), quantile(upload_ms, 0.5), viewer.worker().status().iteration);
      }
      dropped_target = nullptr;
    }
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return code;
}

} // namespace morphotex::app
