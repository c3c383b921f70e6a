#include "app/viewer_window.h"

#include "app/new_scene.h"
#include "core/error.h"
#include "core/nearest_pixel.h"
#include "core/operators.h"
#include "core/raster.h"
#include "io/gltf_writer.h"
#include "io/image.h"
#include "io/mesh_io.h"
#include "io/read_file.h"
#include "io/result_writer.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <filesystem>

namespace fs = std::filesystem;

namespace morphotex::app {

void Viewer::load(const std::string& path) {
  show_loaded(io::load_scene(path, false), false); // fewer than 4 features is a scene being authored
}

void Viewer::start_new_scene(const std::string& mesh, const std::string& photo) { show_loaded(new_scene(mesh, photo), true); }

void Viewer::show_loaded(io::Scene scene, bool fresh) {
  adopt(std::move(scene));
  if (fresh) {
    restart(true);
    say("new scene " + scene_.path + " (not saved yet): click the mesh, then the photo, to add a pair; "
        "4 pairs or more solve");
    return;
  }
  if (!is_demo()) recent_.add(scene_.path);
  say("loaded " + scene_.path);
  (void)restore_autosave(); // replaces the message when it restores
  restart(true);
}

void Viewer::begin_loading(const std::string& what, std::function<io::Scene()> read, bool fresh) {
  if (loading()) {
    say("still loading " + loading_what_ + ": wait for it first");
    return;
  }
  loading_what_ = what;
  loading_fresh_ = fresh;
  loading_since_ = std::chrono::steady_clock::now();
  loading_ = std::async(std::launch::async, std::move(read));
  say("loading " + what);
}

bool Viewer::finish_loading() {
  if (!loading() || loading_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
  try {
    show_loaded(loading_.get(), loading_fresh_);
    return true;
  } catch (const std::exception& e) {
    say(e.what()); // the open scene stays as it was
    return false;
  }
}

void Viewer::adopt(io::Scene scene) {
  scene_ = std::move(scene);
  editor_.reset(scene_.features, scene_.mask.polygons);
  drawing_mask_ = false;
  lasso_.clear();
  suggestions_.clear();
  // A scene brings its own params (what was tuned and saved with it); the rest are the defaults.
  const bool deform = params_.deform;
  params_ = core::SolverParams{};
  params_.deform = deform; // a view option (--no-deform), not a scene's
  io::apply_scene_params(scene_.params, params_);
  view_ = std::make_unique<render::MeshView>();
  view_->set_faces(scene_.mesh.F);
  upload_photo();
  camera_.reset(scene_.mesh.V);
  if (view_rect_.z > 1 && view_rect_.w > 1) camera_.frame(scene_.mesh.V, view_rect_.z / view_rect_.w);
  snapshot_.reset();
  history_.clear();
  pending_.reset();
  resume_after_pair_ = false;
  selected_ = -1;
  upload_original();
}

io::Scene Viewer::scene_file() const {
  // What the file holds: no mesh or photo (copied on every edit, they would cost a frame).
  io::Scene file;
  file.path = scene_.path;
  file.mesh_entry = scene_.mesh_entry;
  file.image_entry = scene_.image_entry;
  file.features = scene_.features;
  file.params = scene_.params;
  file.mask.file_entry = scene_.mask.file_entry;
  file.mask.file_path = scene_.mask.file_path;
  file.mask.polygons = scene_.mask.polygons;
  return file;
}

void Viewer::upload_photo() {
  const io::Image& image = scene_.image;
  view_->set_photo(image.width, image.height, image.rgba);
  if (!scene_.mask.empty()) view_->set_photo_as_loaded(scene_.photo.width, scene_.photo.height, scene_.photo.rgba);
  if (!image.has_alpha) {
    view_->set_subject_distance(0, 0, {});
    return;
  }
  // The subject's outline, per fragment: each pixel's distance to the subject.
  std::vector<std::uint8_t> inside(static_cast<std::size_t>(image.width) * image.height);
  for (std::size_t k = 0; k < inside.size(); ++k) inside[k] = image.rgba[4 * k + 3] >= 128;
  view_->set_subject_distance(image.width, image.height,
                              core::nearest_inside_pixels(inside, image.width, image.height).distance);
}

bool Viewer::sync_mask() {
  if (editor_.mask() == scene_.mask.polygons) return false;
  scene_.mask.polygons = editor_.mask();
  io::update_subject(scene_);
  upload_photo();
  restart(false, true);
  return true;
}

namespace {

/// Where a demo's unsaved edits wait: the demos' folder is never written.
fs::path demo_autosave_folder() {
  if (const char* state = std::getenv("XDG_STATE_HOME"); state && *state) return fs::path(state) / "morphotex";
  const char* home = std::getenv("HOME");
  return fs::path(home && *home ? home : ".") / ".local" / "state" / "morphotex";
}

} // namespace

std::string Viewer::autosave_path() const {
  const fs::path p(scene_.path);
  const std::string name = p.stem().string() + ".autosave.json";
  return ((is_demo() ? demo_autosave_folder() : p.parent_path()) / name).string();
}

void Viewer::write_autosave() {
  if (!editor_.dirty()) return;
  try {
    io::Scene copy = scene_file();
    copy.features = editor_.features();
    std::error_code ec;
    if (is_demo()) {
      // Kept in the user's state folder: entries that open from there too.
      fs::create_directories(fs::path(autosave_path()).parent_path(), ec);
      copy.mesh_entry = fs::absolute(scene_.mesh_path, ec).string();
      copy.image_entry = fs::absolute(scene_.image_path, ec).string();
      if (!copy.mask.file_entry.empty()) copy.mask.file_entry = fs::absolute(scene_.mask.file_path, ec).string();
    }
    autosave_writer_.write(autosave_path(), io::scene_to_json(copy).dump(2) + "\n");
  } catch (const std::exception& e) {
    say(std::string("autosave failed: ") + e.what());
  }
}

bool Viewer::restore_autosave() {
  const std::string path = autosave_path();
  autosave_writer_.flush(); // an autosave of this scene still on its way is part of it
  std::error_code ec;
  if (!fs::exists(path) || fs::last_write_time(path, ec) < fs::last_write_time(scene_.path, ec)) return false;
  try {
    // Only its features and outlines are taken, checked against the open scene's mesh and photo.
    io::Scene saved = io::parse_scene(path, io::read_file(path, "autosave"));
    saved.mesh = scene_.mesh;
    saved.image = scene_.image;
    io::check_scene_features(saved, false);
    editor_.replace_all(saved.features, saved.mask.polygons); // one undoable step, and unsaved
    sync_mask();
    say("restored unsaved edits from " + path + " (Ctrl+S keeps them, Ctrl+Z steps back)");
    return true;
  } catch (const std::exception& e) {
    say("could not read " + path + ": " + e.what());
    return false;
  }
}

void Viewer::restart(bool from_original, bool photo_changed) {
  scene_.features = editor_.features();
  write_autosave();
  try {
    // An edit goes to the worker's living solver as features only; a scene,
    // a new subject (the mesh the same: the solver lives on) or a reset to
    // the original shape as a whole problem.
    requested_generation_ = from_original || photo_changed
                                ? worker_.set_problem(io::to_problem(scene_), params_, from_original)
                                : worker_.set_features(io::to_features(scene_));
    if (auto_run_) worker_.run();
  } catch (const std::exception& e) {
    say(e.what());
  }
  history_.clear();
}

bool Viewer::poll_solver() {
  if (finish_loading()) return true;
  auto latest = worker_.latest();
  const bool adopt = should_adopt(latest, snapshot_, requested_generation_, scene_.mesh);
  if (adopt) {
    if (!snapshot_ && !user_moved_view_) global_view_ = true; // first result: show it as the photo sees it
    snapshot_ = latest;
    if (history_.empty() || snapshot_->iteration <= static_cast<int>(history_.size())) history_.clear();
    history_.push_back(static_cast<float>(snapshot_->energy));
    upload();
  }
  const auto status = worker_.status();
  if (status.error != reported_error_) {
    reported_error_ = status.error;
    // Too few pairs is where every new scene starts: say what to do, not what failed.
    const std::size_t pairs = editor_.features().size();
    if (!status.error.empty())
      say(pairs < 4 ? std::to_string(pairs) + " of the 4 pairs the solver needs: click the mesh, then the photo"
                    : status.error);
  }
  return adopt;
}

void Viewer::upload_original() {
  global_bounds_.reset();
  const Eigen::MatrixXd& V = scene_.mesh.V;
  Eigen::MatrixXd cameras(V.rows(), 8);
  cameras.setZero();
  view_->set_shape(V, core::vertex_normals(V, scene_.mesh.F), cameras,
                   std::vector<std::uint8_t>(scene_.mesh.F.rows(), 0), std::vector<float>(scene_.mesh.F.rows(), 0));
}

void Viewer::upload() {
  if (!snapshot_) return upload_original();
  const auto start = std::chrono::steady_clock::now();
  // Normals and stretch come with the snapshot, computed on the solver's thread.
  if (show_original_)
    view_->set_shape(scene_.mesh.V, core::vertex_normals(scene_.mesh.V, scene_.mesh.F), snapshot_->cameras,
                     snapshot_->textured, snapshot_->stretch);
  else
    view_->set_shape(snapshot_->V, snapshot_->normals, snapshot_->cameras, snapshot_->textured, snapshot_->stretch);
  upload_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  update_global_bounds();
}

void Viewer::save_scene() {
  if (is_demo()) {
    ask_file(Purpose::SaveAs, "The demos are part of morphotex: save your copy somewhere else.");
    return;
  }
  scene_.features = editor_.features();
  scene_.params = io::scene_params_of(params_, scene_.params); // what the sliders say is kept with the scene
  try {
    io::save_scene(scene_.path, scene_);
    editor_.mark_saved();
    autosave_writer_.remove(autosave_path());
    recent_.add(scene_.path);
    say("saved " + scene_.path);
  } catch (const std::exception& e) {
    say(e.what());
  }
}

void Viewer::save_scene_as(const std::string& path) {
  std::error_code ec;
  const fs::path target = fs::absolute(path, ec);
  const fs::path folder = target.parent_path();
  // The mesh and the photo stay where they are: the entries point there from the new folder.
  const auto entry = [&](const std::string& file) {
    const fs::path absolute = fs::absolute(file, ec);
    const fs::path relative = fs::relative(absolute, folder, ec);
    return ec || relative.empty() ? absolute.string() : relative.generic_string();
  };
  io::Scene copy = scene_file();
  copy.path = target.string();
  copy.features = editor_.features();
  copy.params = io::scene_params_of(params_, scene_.params);
  copy.mesh_entry = entry(scene_.mesh_path);
  copy.image_entry = entry(scene_.image_path);
  if (!scene_.mask.file_entry.empty()) copy.mask.file_entry = entry(scene_.mask.file_path);
  try {
    io::save_scene(copy.path, copy);
  } catch (const std::exception& e) {
    say(e.what());
    return;
  }
  // The edits now live in the new file: the old scene's autosave would bring them back there.
  autosave_writer_.remove(autosave_path());
  scene_.path = copy.path;
  scene_.mesh_entry = copy.mesh_entry;
  scene_.image_entry = copy.image_entry;
  scene_.mask.file_entry = copy.mask.file_entry;
  scene_.features = copy.features;
  scene_.params = copy.params;
  autosave_writer_.remove(autosave_path());
  editor_.mark_saved();
  recent_.add(scene_.path);
  say("saved " + scene_.path);
}

void Viewer::export_obj(const std::string& dir) {
  if (!snapshot_) {
    say("nothing to export yet: run the solver");
    return;
  }
  try {
    io::Scene edited = scene_;
    edited.features = editor_.features();
    io::SolveRecord record = io::start_record(edited, params_);
    record.converged = snapshot_->converged;
    record.steps.push_back(io::StepRecord::of(*snapshot_));
    io::write_result(dir, scene_.mesh.F, *snapshot_, scene_.image_path, scene_.image,
                     io::make_report(record, *snapshot_), nullptr);
    say("exported " + (fs::path(dir) / "result.obj").string());
  } catch (const std::exception& e) {
    say(e.what());
  }
}

void Viewer::export_glb(const std::string& path) {
  if (!snapshot_) {
    say("nothing to export yet: run the solver");
    return;
  }
  try {
    io::write_glb(path, scene_.mesh.F, *snapshot_, scene_.image);
    say("exported " + path);
  } catch (const std::exception& e) {
    say(e.what());
  }
}

void Viewer::open(const std::string& path) {
  begin_loading(path, [path] { return io::load_scene(path, false); }, false);
}

void Viewer::drop(const std::vector<std::string>& paths) {
  // A drop never changes the open scene: a mesh or a photo (or both) start a
  // new one, its other file taken from the open scene.
  const OpenPlan plan = plan_open(paths, scene_.mesh_path, scene_.image_path);
  if (!plan.error.empty()) {
    say("drop: " + plan.error);
    return;
  }
  if (!plan.scene.empty()) open(plan.scene);
  else begin_loading(plan.mesh + " and " + plan.photo, [plan] { return new_scene(plan.mesh, plan.photo); }, true);
}

void Viewer::say(const std::string& message) {
  // Also on stderr, once per new message: a scripted or remote session reads what the status bar says.
  if (message != message_) std::fprintf(stderr, "morphotex: %s\n", message.c_str());
  message_ = message;
}

void Viewer::begin_pair(const Pick& pick) {
  if (drawing_mask_) { // the photo's clicks are the pair's again
    drawing_mask_ = false;
    lasso_.clear();
  }
  if (!pending_) {
    const auto status = worker_.status();
    resume_after_pair_ = status.running || status.busy;
    if (resume_after_pair_) worker_.pause();
  }
  pending_ = pick;
  say("picked face " + std::to_string(pick.face) + ": now click the matching point on the photo (Esc cancels)");
}

void Viewer::end_pair() {
  pending_.reset();
  if (resume_after_pair_ && auto_run_) worker_.run();
  resume_after_pair_ = false;
}

void Viewer::undo(bool redo) {
  const std::size_t before = editor_.features().size();
  if (!(redo ? editor_.redo() : editor_.undo())) {
    say(redo ? "nothing to redo" : "nothing to undo");
    return;
  }
  selected_ = -1; // the rows may have moved
  suggestions_.clear(); // made for the features that were
  const std::size_t outlines = scene_.mask.polygons.size();
  if (sync_mask()) {
    say(std::string(redo ? "redone" : "undone") + ": " + std::to_string(editor_.mask().size()) +
        " subject outlines (were " + std::to_string(outlines) + ")");
    return;
  }
  restart(false);
  say(std::string(redo ? "redone" : "undone") + ": " + std::to_string(editor_.features().size()) + " pairs (were " +
      std::to_string(before) + ")");
}

void Viewer::clear_features() {
  if (editor_.features().empty()) return;
  const auto before = editor_.features();
  editor_.preview({});
  editor_.commit_drag(before); // one undoable step
  selected_ = -1;
  end_pair();
  restart(false);
  say("cleared " + std::to_string(before.size()) + " feature pairs (Ctrl+Z brings them back)");
}

void Viewer::solve_now(int max_iterations) {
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

} // namespace morphotex::app
