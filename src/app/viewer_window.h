#pragma once

// The viewer's window state, shared by its parts:
//   viewer_scene.cpp   the scene (loaded in the background), its features and autosave, the solver
//                      worker, saving and exporting
//   viewer_view.cpp    the 3D view: cameras, framing, picking, drawing, overlays, input, screenshots
//   viewer_panels.cpp  the layout, menus, help, the status bar, the quit dialog
//   viewer_dialogs.cpp what the file dialogs start from and what choosing a file does
//   viewer.cpp         the `view` command: the GLFW loop and the scripted capture
// with panels of their own: SolverPanel and FeaturesPanel (over the model),
// DisplayPanel (DisplaySettings), PhotoPanel (its zoom, pan and the outline
// being drawn), FileDialog (it says what was chosen).
// The scene, its edits, the worker hand-off and the autosave are the GL-free
// SceneModel it derives from (library morphotex_app_model, with the other
// GL-free parts tested on their own: camera_controller, feature_editor,
// file_browser, new_scene, progress, solver_worker, background_writer).

#include "app/camera_controller.h"
#include "app/feature_editor.h"
#include "app/file_browser.h"
#include "app/display_panel.h"
#include "app/features_panel.h"
#include "app/file_dialog.h"
#include "app/photo_panel.h"
#include "app/picking.h"
#include "app/scene_model.h"
#include "app/solver_panel.h"
#include "app/solver_worker.h"
#include "core/contour.h"
#include "core/fill.h"
#include "core/levelling.h"
#include "core/solver.h"
#include "io/scene.h"
#include "render/mesh_view.h"
#include "render/offscreen.h"

#include <epoxy/gl.h>

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <Eigen/Core>
#include <glm/glm.hpp>

#include <array>
#include <chrono>
#include <filesystem>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace morphotex::app {

/// The window over a SceneModel: what the viewer shows and how it is edited.
class Viewer : public SceneModel {
public:
  /// \param demos the demo scenes for the Demos menu, by name
  /// \param files a scene file, or a mesh and a photo for a new scene (see plan_open)
  /// How the viewer starts: `deform` false is texture only (--no-deform);
  /// `auto_run` false leaves the worker paused (the scripted capture solves by itself).
  struct Start {
    bool deform = true;
    bool auto_run = true;
  };
  Viewer(GLFWwindow* window, const std::vector<std::string>& files,
         std::vector<std::pair<std::string, std::filesystem::path>> demos, Start start)
      : window_(window), demos_(std::move(demos)) {
    params_.deform = start.deform;
    auto_run_ = start.auto_run;
    if (files.size() == 1) load(files.front());
    else start_new_scene(files.at(0), files.at(1));
  }

  // One frame: take the newest snapshot, handle keys, build the panels, draw.
  /// Picks up the newest snapshot without waiting for the solver; true when it took one.
  bool poll_solver();
  void handle_shortcuts();
  void build_ui();
  void draw_3d(int fb_width, int fb_height, float scale_x, float scale_y);

  // Input from GLFW's callbacks.
  /// Key presses arrive through GLFW's callback (queued), so that a press and
  /// release between two frames still counts.
  void key_pressed(int key, int mods) { keys_.emplace_back(key, mods); }
  void drop(const std::vector<std::string>& paths); ///< scenes, photos or meshes dropped on the window

  // Scripted capture and measurement.
  void solve_now(int max_iterations);
  /// The view of a scripted capture, framed for a picture of this aspect.
  void set_scripted_view(const std::string& view, double orbit_degrees, std::optional<double> elevation_degrees,
                         float aspect);
  /// Turns the scripted view into the first of `frames` turntable views (the
  /// camera then turns by 2 pi / frames about the vertical between them),
  /// framed so that the model fills the picture in every one at one distance.
  void start_turntable(int frames, float aspect);
  void save_screenshot(const std::string& path, int width, int height, bool transparent);
  [[nodiscard]] double upload_ms() const { return upload_ms_; }
  [[nodiscard]] bool loading() const { return loading_.valid(); }
  CameraController& camera() { return camera_; }
  void set_global_view(bool on) { display_.global_view = on; }
  /// Faces no photo textures: the fill's colours (on) or the untextured grey.
  void set_fill_shown(bool on) {
    display_.draw.fill = on;
    upload();
  }
  /// The textured region ends per fragment (on) or at whole faces (Display > "texture ends where the photo stops seeing").
  void set_fragment_edges(bool on) {
    display_.draw.fragment_edges = on;
    upload();
  }
  /// Each face tinted with its photo's colour (Display > "photo regions").
  void set_photo_regions_shown(bool on) { display_.draw.photo_regions = on; }

private:
  // The scene and the solver (viewer_scene.cpp).
  void load(const std::string& path);
  /// A scene from a mesh and a photo, no features, not saved (new_scene).
  void start_new_scene(const std::string& mesh, const std::string& photo);
  /// Shows a scene just read: an existing one (its autosave restored, listed
  /// as recent) or a fresh one from a mesh and a photo; solving starts.
  void show_loaded(io::Scene scene, bool fresh);
  /// Reads a scene's files on a background thread: the open scene stays on
  /// screen and usable until the new one is ready (large meshes take seconds).
  void begin_loading(const std::string& what, std::function<io::Scene()> read, bool fresh);
  /// Shows the scene begin_loading read once it is ready; true when it did.
  bool finish_loading();
  void clear_features();
  /// Undo (or redo) one edit, and say what it did.
  void undo(bool redo);
  void open(const std::string& path); ///< load, keeping the current scene where that fails
  /// The photo textures and the subject's distance field, from the scene's image.
  void upload_photo();
  void upload_original();
  void upload();
  void hide_other_photos(); ///< the model wears the photo in front alone
  // The model's hooks: GPU copies of the scene and of its photo.
  void on_scene_adopted() override;
  void on_photo_changed() override {
    upload_photo();
    upload(); // the model wears the photo in front
  }
  void on_shape_reset() override { upload_original(); }
  /// Ctrl+S: in place, or through Save As for a demo (never overwritten).
  void save_scene();
  /// The scene at `path`, its mesh and photo entries made relative to it; it becomes the open scene.
  void save_scene_as(const std::string& path);
  void export_obj(const std::string& folder);
  void export_glb(const std::string& path);

  // The 3D view (viewer_view.cpp).
  [[nodiscard]] const Eigen::MatrixXd& shape() const;
  /// The photo pixels a viewport of width x height shows from the global
  /// camera: the whole photo with a margin (what overhangs it stays in view),
  /// letterboxed to the viewport's aspect.
  struct PhotoFrame {
    double x0, y0, x1, y1;
  };
  /// The part of the photo plane the global view shows: the photo and the
  /// model, or with `model_only` the model alone (an F12 screenshot), with a margin.
  [[nodiscard]] PhotoFrame photo_frame(double width, double height, bool model_only = false) const;
  /// The model's extent in photo pixels under the global camera (for photo_frame); per snapshot.
  void update_global_bounds();
  /// Frames the model from the front (R): the viewport filled, with a margin.
  void reset_view();
  /// Leaves the photo's view for the orbit camera looking the same way and
  /// framed, so that the first drag or wheel after G starts from what is shown.
  void leave_global_view();
  void matrices(int width, int height, glm::mat4& mv, glm::mat4& proj) const;
  /// Where a 3D point lands in the 3D view (screen pixels), or nothing if behind.
  [[nodiscard]] std::optional<ImVec2> to_screen(const Eigen::Vector3d& p) const;
  [[nodiscard]] std::optional<Pick> pick_at(ImVec2 mouse) const;
  [[nodiscard]] Eigen::Vector3d feature_position(const io::FeatureSpec& f) const;
  /// The feature's photo coordinate under the current cameras.
  [[nodiscard]] std::optional<Eigen::Vector2d> feature_uv(const io::FeatureSpec& f) const;
  void render_to(render::OffscreenTarget& target, bool transparent) const;
  /// Display's drawing options as the shape shown allows: the mesh as loaded
  /// (Show original) has no per-fragment edges, its normals not the cameras' shape.
  [[nodiscard]] render::DrawOptions draw_options() const;
  void screenshot();
  /// `frames` screenshots around the model (as `view --turntable`), from the
  /// view shown, into the screenshots folder; the view is put back after.
  void save_turntable(int frames);
  void handle_view_input();
  void draw_overlays();
  /// Reads the drawn depth under each feature marker (after the 3D view is
  /// drawn): the next frame draws markers behind the surface faint.
  void probe_marker_depths(int fb_height, float scale_x, float scale_y);
  [[nodiscard]] bool marker_in_front(std::size_t j) const {
    return j >= marker_in_front_.size() || marker_in_front_[j] != 0;
  }
  /// A mesh point is picked: wait for its photo point, the solver paused so
  /// that the surface stays still under the cursor meanwhile.
  void begin_pair(const Pick& pick);
  /// The pair is made or cancelled: the solver runs again if it was running.
  void end_pair();
  void draw_frustum(ImDrawList* draw);
  /// The mirror plane of a scene with a mirrored photo, where it cuts the mesh's bounding box.
  void draw_symmetry_plane(ImDrawList* draw);

  // The file dialogs (viewer_dialogs.cpp).
  /// Where dialogs that write start: beside the scene, for a demo the
  /// current folder (or home): never inside the demos' folder.
  [[nodiscard]] std::filesystem::path output_folder() const;
  void ask_file(FilePurpose purpose, std::string note = {});
  void build_file_dialog();
  void file_chosen(const FileDialog::Chosen& chosen);

  // The panels (viewer_panels.cpp).
  void build_quit_dialog();
  void build_help_window();
  /// The colour scale of the stretch heat map, in the 3D view's corner.
  void draw_stretch_legend(ImDrawList* draw);
  /// "morphotex - cow.json *": the scene, and a star while edits are unsaved.
  void update_title();

  GLFWwindow* window_;
  std::unique_ptr<render::MeshView> view_;
  CameraController camera_;
  DisplaySettings display_;
  ImVec4 view_rect_{0, 0, 1, 1};
  ImVec2 press_{0, 0};
  bool user_moved_view_ = false;
  bool view_dragging_ = false, quit_confirmed_ = false;
  int selected_ = -1, mesh_drag_ = -1;
  FeatureEditor::Features drag_before_;
  std::optional<Pick> pending_;
  bool resume_after_pair_ = false;
  bool show_help_ = false;
  std::string title_, reported_progress_;
  double mean_feature_error_ = -1; ///< photo pixels, over the features the cameras place (this frame's list)
  /// The mirror plane's controls (scenes with a mirrored photo): the plane as
  /// typed (nx, ny, nz, d), taken from the scene's whenever that changes.
  void build_mirror_plane_panel();
  std::array<float, 4> plane_draft_{};
  std::optional<core::SymmetryPlane> plane_shown_;
  /// Where the mirror plane cuts the mesh as loaded: per crossed face, two
  /// points, each on an edge (its two vertices and the share along it), so
  /// that the line is drawn on whatever shape is shown.
  struct PlaneCut {
    int a, b;
    double t;
  };
  std::vector<std::array<PlaneCut, 2>> plane_cut_;
  std::optional<core::SymmetryPlane> plane_cut_of_;
  std::optional<FileDialog> dialog_;
  PhotoPanel photo_panel_;
  SolverPanel solver_panel_;
  std::future<io::Scene> loading_;
  std::string loading_what_;
  bool loading_fresh_ = false;
  std::chrono::steady_clock::time_point loading_since_;
  RecentFiles recent_{RecentFiles::default_store()};
  std::vector<char> marker_in_front_;
  std::vector<std::pair<int, int>> keys_;
  glm::mat4 frame_view_projection_{1.0f};
  std::optional<PhotoFrame> global_bounds_;
  bool framing_model_ = false; ///< an F12 screenshot of the global view frames the model, not the photo
  std::vector<std::pair<std::string, std::filesystem::path>> demos_;
  core::DrawArrays original_draw_; ///< the scene's own shape as drawn (Show original), made with its first upload
  double upload_ms_ = 0;

  // The fill (core::fill_surface) of the snapshot shown, made off the UI
  // thread: a job at a time, the newest snapshot's next when one came meanwhile.
  /// The photos as the job reads them; replaced only while no job runs
  /// (declared first: the job, which may still read them, goes first).
  std::vector<io::Image> fill_photos_;
  /// What the job makes: the photos' colour levels (several photos) and the fill.
  struct SurfaceColours {
    core::SurfaceFill fill;
    std::vector<core::ColourLevels> levels;
  };
  std::future<SurfaceColours> fill_job_;
  bool fill_stale_ = false;
  void request_fill();
  /// Uploads a finished job's colours (waiting for it with `wait`); true when it did.
  bool take_fill(bool wait = false);
  void cancel_fill();
};

} // namespace morphotex::app
