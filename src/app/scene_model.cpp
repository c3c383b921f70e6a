#include "app/scene_model.h"

#include "app/new_scene.h"
#include "core/error.h"

#include "app/demo_scenes.h"
#include "app/file_browser.h"
#include "core/param_table.h"
#include "io/read_file.h"
#include "io/result_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace fs = std::filesystem;

namespace morphotex::app {

void SceneModel::adopt_scene(io::Scene scene) {
  scene_ = std::move(scene);
  std::vector<FeatureEditor::Features> features;
  std::vector<FeatureEditor::Mask> masks;
  for (int k = 0; k < scene_.photo_count(); ++k) {
    features.push_back(scene_.photo_at(k).features);
    masks.push_back(scene_.photo_at(k).mask.polygons);
  }
  editor_.reset_photos(std::move(features), std::move(masks));
  for (int k = 0; k < std::max(scene_.photo_count(), 16); ++k)
    editor_.set_derived(k, k < scene_.photo_count() && scene_.photo_at(k).mirror_of.has_value());
  // A scene brings its own params (what was tuned and saved with it); the rest are the defaults.
  const bool deform = params_.deform;
  params_ = core::SolverParams{};
  params_.deform = deform; // a view option (--no-deform), not a scene's
  io::apply_scene_params(scene_, params_);
  editor_.set_params(params_);
  editor_.set_plane(plane_in_use()); // found or given: an undo back to it needs no search
  snapshot_.reset();
  history_.clear();
  suggestions_.clear();
  on_scene_adopted();
}

namespace {

bool same_plane(const std::optional<core::SymmetryPlane>& a, const std::optional<core::SymmetryPlane>& b) {
  if (!a || !b) return a.has_value() == b.has_value();
  return a->normal == b->normal && a->offset == b->offset;
}

bool same_features(const FeatureEditor::Features& a, const FeatureEditor::Features& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const io::FeatureSpec& x, const io::FeatureSpec& y) {
    return x.pixel == y.pixel && x.vertex == y.vertex && x.face == y.face && x.bary == y.bary && x.name == y.name;
  });
}

/// What the file holds of a photo: its entries, paths, features, outlines and camera; no pixels.
void copy_photo_entries(const io::ScenePhoto& from, io::ScenePhoto& to) {
  to.image_entry = from.image_entry;
  to.image_path = from.image_path;
  to.features = from.features;
  to.mask.file_entry = from.mask.file_entry;
  to.mask.file_path = from.mask.file_path;
  to.mask.polygons = from.mask.polygons;
  to.camera = from.camera;
  to.params = from.params;
  to.mirror_of = from.mirror_of; // a mirror is saved as the entry it is
}

} // namespace

io::Scene SceneModel::scene_file() const {
  // What the file holds: no mesh or photo (copied on every edit, they would cost a frame).
  io::Scene file;
  file.path = scene_.path;
  file.mesh_entry = scene_.mesh_entry;
  file.mesh_path = scene_.mesh_path;
  file.params = scene_.params;
  file.symmetry_plane = scene_.symmetry_plane;
  file.up = scene_.up;
  copy_photo_entries(scene_, file);
  for (const io::ScenePhoto& photo : scene_.more_photos) copy_photo_entries(photo, file.more_photos.emplace_back());
  // The edits as they stand, every photo's.
  for (int k = 0; k < file.photo_count() && k < editor_.photo_count(); ++k) {
    file.photo_at(k).features = editor_.features(k);
    file.photo_at(k).mask.polygons = editor_.mask(k);
  }
  return file;
}

bool SceneModel::sync_mask() {
  bool changed = false;
  for (int k = 0; k < scene_.photo_count() && k < editor_.photo_count(); ++k) {
    io::ScenePhoto& photo = scene_.photo_at(k);
    // A mirror's subject is its source's, mirrored (follow_mirrors), never the editor's.
    if (photo.mirror_of || editor_.mask(k) == photo.mask.polygons) continue;
    photo.mask.polygons = editor_.mask(k);
    io::update_subject(photo);
    changed = true;
  }
  if (!changed) return false;
  on_photo_changed();
  restart(false, true);
  return true;
}

const io::ScenePhoto& SceneModel::active_photo() const { return scene_.photo_at(active_photo_index()); }

int SceneModel::active_photo_index() const { return std::clamp(editor_.active(), 0, scene_.photo_count() - 1); }

void SceneModel::set_active_photo(int photo) {
  if (photo == editor_.active() || photo < 0 || photo >= scene_.photo_count()) return;
  editor_.set_active(photo);
  suggestions_.clear(); // made on the other photo
  on_photo_changed();
}

void SceneModel::take_editor_features() {
  for (int k = 0; k < scene_.photo_count() && k < editor_.photo_count(); ++k)
    scene_.photo_at(k).features = editor_.features(k);
}

std::vector<std::string> SceneModel::input_files(bool with_scene) const {
  std::vector<std::string> inputs = scene_.input_files();
  inputs.erase(inputs.begin()); // the scene itself, first
  if (with_scene) inputs.push_back(scene_.path);
  return inputs;
}

bool SceneModel::is_demo() const { return !scene_.path.empty() && path_inside(scene_.path, examples_dir()); }

namespace {

/// Where a demo's unsaved edits wait: the demos' folder is never written.
fs::path demo_autosave_folder() {
  if (const char* state = std::getenv("XDG_STATE_HOME"); state && *state) return fs::path(state) / "morphotex";
  const char* home = std::getenv("HOME");
  return fs::path(home && *home ? home : ".") / ".local" / "state" / "morphotex";
}

} // namespace

std::string SceneModel::autosave_path() const {
  const fs::path p(scene_.path);
  const std::string name = p.stem().string() + ".autosave.json";
  return ((is_demo() ? demo_autosave_folder() : p.parent_path()) / name).string();
}

void SceneModel::write_autosave() {
  if (!editor_.dirty()) return;
  try {
    io::Scene copy = scene_file();
    std::error_code ec;
    if (is_demo()) {
      // Kept in the user's state folder: entries that open from there too.
      fs::create_directories(fs::path(autosave_path()).parent_path(), ec);
      copy.mesh_entry = fs::absolute(scene_.mesh_path, ec).string();
      for (int k = 0; k < copy.photo_count(); ++k) {
        io::ScenePhoto& photo = copy.photo_at(k);
        photo.image_entry = fs::absolute(photo.image_path, ec).string();
        if (!photo.mask.file_entry.empty()) photo.mask.file_entry = fs::absolute(photo.mask.file_path, ec).string();
      }
    }
    autosave_writer_.write(autosave_path(), io::scene_to_json(copy).dump(2) + "\n");
  } catch (const std::exception& e) {
    say("autosave failed: " + describe(e));
  }
}

bool SceneModel::restore_autosave() {
  const std::string path = autosave_path();
  autosave_writer_.flush(); // an autosave of this scene still on its way is part of it
  std::error_code ec;
  if (!fs::exists(path) || fs::last_write_time(path, ec) < fs::last_write_time(scene_.path, ec)) return false;
  try {
    // Only its features and outlines are taken, checked against the open scene's mesh and photo.
    io::Scene saved = io::parse_scene(path, io::read_file(path, "autosave", io::kMaxJsonBytes));
    if (saved.photo_count() != scene_.photo_count())
      throw InputError("it has " + std::to_string(saved.photo_count()) + " photos, the scene " +
                       std::to_string(scene_.photo_count()));
    saved.mesh = scene_.mesh;
    std::vector<FeatureEditor::Features> features;
    std::vector<FeatureEditor::Mask> masks;
    for (int k = 0; k < saved.photo_count(); ++k) {
      if (saved.photo_at(k).mirror_of != scene_.photo_at(k).mirror_of)
        throw InputError("its photo " + std::to_string(k) + " is " + (saved.photo_at(k).mirror_of ? "" : "not ") +
                         "a mirror, the scene's is " + (scene_.photo_at(k).mirror_of ? "" : "not"));
      saved.photo_at(k).image = scene_.photo_at(k).image;
    }
    io::check_scene_features(saved, false);
    // Its mirrors' pairs are its sources' pairs mirrored, through its own mirror plane where it has another.
    if (scene_.symmetry && saved.symmetry_plane && !same_plane(saved.symmetry_plane, scene_.symmetry_plane)) {
      const auto kept_plane = scene_.symmetry_plane;
      const auto kept = scene_.symmetry;
      scene_.symmetry_plane = saved.symmetry_plane;
      scene_.symmetry.reset();
      try {
        io::update_mirrors(scene_);
      } catch (...) {
        scene_.symmetry_plane = kept_plane; // the open scene as it was
        scene_.symmetry = kept;
        throw;
      }
    }
    saved.symmetry = scene_.symmetry;
    io::update_mirrors(saved);
    for (int k = 0; k < saved.photo_count(); ++k) {
      features.push_back(saved.photo_at(k).features);
      masks.push_back(saved.photo_at(k).mirror_of ? editor_.mask(k) : saved.photo_at(k).mask.polygons);
    }
    editor_.replace_photos(std::move(features), std::move(masks)); // one undoable step, and unsaved
    editor_.set_plane(plane_in_use());                                // the step's plane: undone with it
    sync_mask();
    say("restored unsaved edits from " + path + " (Ctrl+S keeps them, Ctrl+Z steps back)");
    return true;
  } catch (const std::exception& e) {
    say("could not read " + path + ": " + describe(e));
    return false;
  }
}

void SceneModel::follow_mirrors(std::vector<int>& edited, bool photo_changed) {
  if (!scene_.symmetry) return;
  bool source_edited = photo_changed;
  for (const int k : edited) source_edited |= !scene_.photo_at(k).mirror_of;
  if (!source_edited) return;
  try {
    io::update_mirrors(scene_);
  } catch (const std::exception& e) {
    say(describe(e));
    return;
  }
  for (int k = 1; k < scene_.photo_count() && k < editor_.photo_count(); ++k) {
    if (!scene_.photo_at(k).mirror_of) continue;
    editor_.set_derived_features(k, scene_.photo_at(k).features);
    if (std::find(edited.begin(), edited.end(), k) == edited.end()) edited.push_back(k);
  }
  if (photo_changed) on_photo_changed(); // the mirrors' pictures follow the subject drawn
}

std::optional<core::SymmetryPlane> SceneModel::plane_in_use() const {
  return scene_.symmetry ? std::optional(scene_.symmetry->symmetry.plane) : scene_.symmetry_plane;
}

bool SceneModel::set_symmetry_plane(std::optional<core::SymmetryPlane> plane) {
  return apply_symmetry_plane(std::move(plane), true);
}

bool SceneModel::apply_symmetry_plane(std::optional<core::SymmetryPlane> plane, bool record) {
  if (!scene_.symmetry) {
    say("mirror plane: the scene has no mirrored photo");
    return false;
  }
  char line[240];
  if (plane) {
    // Measured first: a plane that maps too little is refused before anything changes.
    const core::Symmetry measured = core::measure_symmetry(scene_.mesh, *plane);
    if (!(measured.matched >= io::kMinMirrorMatch)) {
      std::snprintf(line, sizeof line,
                    "mirror plane refused: it maps %.1f %% of the surface (at least %.0f %% needed); the plane in use is kept",
                    100 * measured.matched, 100 * io::kMinMirrorMatch);
      say(line);
      return false;
    }
  }
  take_editor_features(); // the sources' pairs as edited
  bool solvable = true; // a scene still being authored (too few pairs) is not refused a plane for it
  try {
    io::check_scene_features(scene_, true);
  } catch (const std::exception&) {
    solvable = false;
  }
  const auto kept_plane = scene_.symmetry_plane;
  const core::SymmetryPlane in_use = scene_.symmetry->symmetry.plane; // given or found
  const auto kept = scene_.symmetry;
  const auto kept_features = [&] {
    std::vector<std::vector<io::FeatureSpec>> out;
    for (int k = 0; k < scene_.photo_count(); ++k) out.push_back(scene_.photo_at(k).features);
    return out;
  }();
  scene_.symmetry_plane = plane;
  scene_.symmetry.reset(); // measured (or found) again, its map made again
  try {
    io::update_mirrors(scene_);
    // The mirrored pairs must make a solvable set (two pairs may land on one point).
    if (solvable) io::check_scene_features(scene_, true);
  } catch (const std::exception& e) {
    scene_.symmetry_plane = kept_plane;
    scene_.symmetry = kept;
    for (int k = 0; k < scene_.photo_count(); ++k) scene_.photo_at(k).features = kept_features[static_cast<std::size_t>(k)];
    say("mirror plane refused, the plane in use is kept: " + describe(e));
    return false;
  }
  // A plane found is kept as given from now on: the file, the autosave and its restore say which.
  const bool found = !plane;
  scene_.symmetry_plane = scene_.symmetry->symmetry.plane;
  // Recorded before the mirror's new pairs go in, so that the step undone brings back the old ones.
  if (record && !same_plane(in_use, scene_.symmetry_plane)) editor_.change_plane(in_use, scene_.symmetry_plane);
  else editor_.set_plane(scene_.symmetry_plane);
  for (int k = 1; k < scene_.photo_count() && k < editor_.photo_count(); ++k)
    if (scene_.photo_at(k).mirror_of) editor_.set_derived_features(k, scene_.photo_at(k).features);
  const core::Symmetry& s = scene_.symmetry->symmetry;
  std::snprintf(line, sizeof line, "mirror plane%s: maps %.1f %% of the surface (RMS gap %.4f of the diagonal)",
                found ? " found" : "", 100 * s.matched, s.rms);
  say(line);
  restart(true);
  return true;
}

void SceneModel::restart(bool from_original, bool photo_changed) {
  // The photos whose pairs changed since the worker was last told.
  std::vector<int> edited;
  for (int k = 0; k < scene_.photo_count() && k < editor_.photo_count(); ++k)
    if (!same_features(scene_.photo_at(k).features, editor_.features(k))) edited.push_back(k);
  take_editor_features();
  follow_mirrors(edited, photo_changed);
  write_autosave();
  try {
    // An edit goes to the worker's living solver as features only; a scene,
    // a new subject (the mesh the same: the solver lives on) or a reset to
    // the original shape as a whole problem.
    if (from_original || photo_changed) {
      requested_generation_ = worker_.set_problem(io::to_problem(scene_), params_, from_original);
    } else {
      if (edited.empty()) edited.push_back(active_photo_index()); // a restart asked for: the photo in front
      for (const int k : edited) requested_generation_ = worker_.set_features(io::to_features(scene_, scene_.photo_at(k)), k);
    }
    if (auto_run_) worker_.run();
  } catch (const std::exception& e) {
    say(describe(e));
  }
  history_.clear();
}

bool SceneModel::take_snapshot() {
  auto latest = worker_.latest();
  if (!should_adopt(latest, snapshot_, requested_generation_, scene_.mesh)) return false;
  snapshot_ = std::move(latest);
  if (history_.empty() || snapshot_->iteration <= static_cast<int>(history_.size())) history_.clear();
  history_.push_back(static_cast<float>(snapshot_->energy));
  return true;
}

bool SceneModel::step_waiting() const {
  return should_adopt(worker_.latest(), snapshot_, requested_generation_, scene_.mesh);
}

void SceneModel::report_worker_error() {
  const auto status = worker_.status();
  if (status.error == reported_error_) return;
  reported_error_ = status.error;
  // Too few pairs is where every new scene starts: say what to do, not what failed.
  const std::size_t pairs = editor_.features().size();
  if (!status.error.empty())
    say(pairs < 4 ? std::to_string(pairs) + " of the 4 pairs the solver needs: click the mesh, then the photo"
                  : status.error);
}

namespace {

/// The parameters the solver panel sets: the table's, the mode and whether to deform.
bool same_sliders(const core::SolverParams& a, const core::SolverParams& b) {
  return core::same_table_values(a, b, 1 + static_cast<int>(std::max(a.more_photos.size(), b.more_photos.size()))) &&
         a.deform_mode == b.deform_mode && a.deform == b.deform;
}

/// "alpha 0.6 -> 0.5, beta 2 -> 3": what an undo of the sliders changes.
std::string describe_slider_change(const core::SolverParams& from, const core::SolverParams& to) {
  std::string text;
  const auto add = [&](std::string_view name, const std::string& a, const std::string& b) {
    if (a != b) text += (text.empty() ? "" : ", ") + std::string(name) + " " + a + " -> " + b;
  };
  const auto number = [](double x) {
    char s[32];
    std::snprintf(s, sizeof s, "%.4g", x);
    return std::string(s);
  };
  for (const core::ParamInfo& info : core::param_table())
    add(info.slider.label.empty() ? info.key : info.slider.label, number(info.get(from)), number(info.get(to)));
  add("deform", io::deform_mode_name(from.deform_mode), io::deform_mode_name(to.deform_mode));
  add("deform the shape", from.deform ? "on" : "off", to.deform ? "on" : "off");
  return text;
}

} // namespace

void SceneModel::record_params_edit(const core::SolverParams& before) {
  if (!same_sliders(before, params_)) editor_.change_params(before, params_);
}

bool SceneModel::undo_edit(bool redo) {
  const int photo_before = editor_.active();
  std::vector<FeatureEditor::Features> every_earlier;
  for (int k = 0; k < editor_.photo_count(); ++k) every_earlier.push_back(editor_.features(k));
  if (!(redo ? editor_.redo() : editor_.undo())) {
    say(redo ? "nothing to redo" : "nothing to undo");
    return false;
  }
  // The photo the step changed is in front now.
  const FeatureEditor::Features earlier = every_earlier[static_cast<std::size_t>(editor_.active())];
  const std::size_t before = earlier.size();
  if (editor_.active() != photo_before) on_photo_changed();
  suggestions_.clear(); // made for the features that were
  // A mirror plane undone to: the mirror's pairs go through it again, solved
  // from the original shape. The subject's outlines of the step go in first,
  // so that this restart, from the original shape, is the last one.
  const std::size_t outlines = active_photo().mask.polygons.size();
  const bool plane_differs = scene_.symmetry && !same_plane(editor_.plane(), plane_in_use());
  std::optional<bool> outlines_synced;
  std::string plane_what;
  if (plane_differs) {
    outlines_synced = sync_mask();
    if (apply_symmetry_plane(editor_.plane(), false)) {
      plane_what = message(); // "mirror plane: maps ..."
    } else {
      // Refused (it was taken once; the pairs it mirrors may have changed since):
      // the plane in use stays, in the history's state too, with its mirror's pairs.
      plane_what = "the mirror plane kept (" + message() + ")";
      editor_.set_plane(plane_in_use());
      take_editor_features();
      io::update_mirrors(scene_);
      for (int k = 1; k < scene_.photo_count() && k < editor_.photo_count(); ++k)
        if (scene_.photo_at(k).mirror_of) editor_.set_derived_features(k, scene_.photo_at(k).features);
      restart(false);
    }
  }
  bool features_changed = false;
  for (int k = 0; k < scene_.photo_count() && k < editor_.photo_count(); ++k)
    features_changed |= !same_features(scene_.photo_at(k).features, editor_.features(k));
  // The sliders' parameters of the state undone to, where they differ: taken
  // first, so that the restart below solves with them.
  std::string params_what;
  if (const auto& recorded = editor_.params(); recorded && !same_sliders(*recorded, params_)) {
    params_what = describe_slider_change(params_, *recorded);
    if (params_what.empty()) params_what = "the further photos' settings"; // only a photo k > 0's differ
    params_ = *recorded;
  }
  const bool outlines_changed = outlines_synced ? *outlines_synced : sync_mask(); // restarts with the new subject
  if (!outlines_changed && !plane_differs) { // a plane restarted the solve already
    if (!params_what.empty()) apply_params(restart_from_original);
    restart(false);
  }
  std::string what;
  const auto& now = editor_.features();
  std::vector<std::size_t> changed; // with as many pairs as before: which changed (moved or renamed)
  if (now.size() == before)
    for (std::size_t j = 0; j < now.size(); ++j)
      if (now[j].pixel != earlier[j].pixel || now[j].vertex != earlier[j].vertex || now[j].face != earlier[j].face ||
          now[j].bary != earlier[j].bary || now[j].name != earlier[j].name)
        changed.push_back(j);
  if (!changed.empty()) {
    // Not "17 pairs (were 17)".
    const auto label = [&](std::size_t j) {
      return "pair " + std::to_string(j + 1) + (now[j].name.empty() ? "" : " \"" + now[j].name + "\"");
    };
    const bool renamed = changed.size() == 1 && now[changed[0]].name != earlier[changed[0]].name;
    what = changed.size() == 1 ? label(changed[0]) + (renamed ? " renamed" : " moved")
                               : std::to_string(changed.size()) + " pairs moved";
  } else if (now.size() != before || (features_changed && params_what.empty()) ||
             (!outlines_changed && params_what.empty() && plane_what.empty())) {
    what = std::to_string(now.size()) + " pairs (were " + std::to_string(before) + ")";
  }
  if (outlines_changed)
    what += (what.empty() ? "" : ", ") + std::to_string(editor_.mask().size()) + " subject outlines (were " +
            std::to_string(outlines) + ")";
  if (!params_what.empty()) what += (what.empty() ? "" : ", ") + params_what;
  if (!plane_what.empty()) what += (what.empty() ? "" : ", ") + plane_what;
  const bool plane_alone = !plane_what.empty() && what == plane_what; // a step of no photo's
  const std::string photo = scene_.photo_count() > 1 && !plane_alone ? "photo " + std::to_string(editor_.active()) + ", " : "";
  say(std::string(redo ? "redone" : "undone") + ": " + photo + what);
  return true;
}

void SceneModel::clear_all_features() {
  if (editor_.features().empty()) return;
  const auto before = editor_.features();
  editor_.preview({});
  editor_.commit_drag(before); // one undoable step
  restart(false);
  say("cleared " + std::to_string(before.size()) + " feature pairs (Ctrl+Z brings them back)");
}

void SceneModel::rename_feature(int index, const std::string& name) {
  if (index < 0 || index >= static_cast<int>(editor_.features().size())) return;
  editor_.rename(index, name);
  take_editor_features();
  write_autosave();
}

bool SceneModel::add_subject_outline(io::MaskPolygon polygon) {
  if (polygon.size() < 3) {
    say("an outline needs 3 points or more");
    return false;
  }
  editor_.add_mask_polygon(std::move(polygon));
  sync_mask();
  say("subject outline " + std::to_string(editor_.mask().size()) +
      " added: the texture and the outline term follow the new subject (Ctrl+Z undoes)");
  return true;
}

void SceneModel::clear_subject_outlines() {
  const std::size_t n = editor_.mask().size();
  if (n == 0) return;
  editor_.clear_mask();
  sync_mask();
  say("cleared " + std::to_string(n) + " subject outlines (Ctrl+Z brings them back)");
}

void SceneModel::suggest_features() {
  const io::Image& image = active_photo().image;
  if (!snapshot_ || !image.has_alpha) return;
  const int W = image.width, H = image.height;
  const double diagonal = std::hypot(W, H);
  std::vector<Eigen::Vector2d> taken;
  for (const auto& f : editor_.features()) taken.push_back(f.pixel);
  // Gaps over 2 px and within 8 % of the photo; 4 % apart: a handful along the outline, not a fringe.
  suggestions_ = core::suggest_outline_pairs(scene_.mesh.F, snapshot_->V,
                                             snapshot_->photo(active_photo_index()).global_camera, image.alpha(),
                                             W, H, taken, 8, 2.0, 0.08 * diagonal, 0.04 * diagonal);
  say(suggestions_.empty()
          ? std::string("no suggestions: the model's contour follows the subject's outline (or is too far from it)")
          : std::to_string(suggestions_.size()) +
                " pairs suggested along the outline: click a ghost on the photo to take it, right-click to drop it");
}

void SceneModel::take_suggestions(int k) {
  if (suggestions_.empty() || k >= static_cast<int>(suggestions_.size())) return;
  const auto before = editor_.features();
  auto features = before;
  const std::size_t first = k < 0 ? 0 : static_cast<std::size_t>(k), last = k < 0 ? suggestions_.size() : first + 1;
  for (std::size_t s = first; s < last; ++s) {
    io::FeatureSpec spec;
    spec.vertex = suggestions_[s].vertex;
    spec.pixel = suggestions_[s].pixel;
    spec.name = "outline " + std::to_string(features.size());
    features.push_back(spec);
  }
  suggestions_.erase(suggestions_.begin() + static_cast<std::ptrdiff_t>(first),
                     suggestions_.begin() + static_cast<std::ptrdiff_t>(last));
  editor_.preview(std::move(features));
  editor_.commit_drag(before); // one undoable step
  say("took " + std::to_string(last - first) + " suggested pairs (Ctrl+Z undoes)");
  restart(false);
}

void SceneModel::drop_suggestions(int k) {
  if (k >= static_cast<int>(suggestions_.size())) return;
  if (k < 0) {
    say("dropped " + std::to_string(suggestions_.size()) + " suggestions");
    suggestions_.clear();
    return;
  }
  suggestions_.erase(suggestions_.begin() + k);
  say("suggestion dropped (" + std::to_string(suggestions_.size()) + " left)");
}

void SceneModel::reset_solve() {
  auto_run_ = false;
  history_.clear();
  requested_generation_ = worker_.reset();
  snapshot_.reset();
  on_shape_reset();
}

void SceneModel::reset_params(bool as_saved) {
  const core::SolverParams before = params_;
  const bool deform = params_.deform;
  params_ = core::SolverParams{};
  params_.deform = deform; // a view option (--no-deform), not a scene's
  params_.iterations = kNewSceneIterations; // the viewer's own limit, as a new scene starts with
  if (as_saved) io::apply_scene_params(scene_, params_);
  else io::apply_photo_cameras(scene_, params_);
  apply_params(restart_from_original);
  record_params_edit(before);
  say(as_saved ? "parameters as saved with the scene" : "default parameters");
}

void SceneModel::run() {
  auto_run_ = true;
  worker_.run();
}

void SceneModel::pause() {
  auto_run_ = false;
  worker_.pause();
}

void SceneModel::step_once() {
  auto_run_ = false;
  worker_.step();
}

void SceneModel::apply_params(bool from_original) {
  history_.clear();
  requested_generation_ = worker_.set_params(params_, from_original);
  if (auto_run_) worker_.run();
}

bool SceneModel::write_scene() {
  sync_mask(); // the outlines drawn are part of the file
  take_editor_features();
  io::keep_params(params_, scene_); // what the sliders say is kept with the scene
  try {
    io::save_scene(scene_.path, scene_);
  } catch (const std::exception& e) {
    say(describe(e));
    return false;
  }
  editor_.mark_saved();
  autosave_writer_.remove(autosave_path());
  say("saved " + scene_.path);
  return true;
}

bool SceneModel::write_scene_as(const std::string& path) {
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
  io::keep_params(params_, copy);
  try {
    io::check_output_file(target.string(), input_files(false)); // over the scene itself is Save
  } catch (const std::exception& e) {
    say(describe(e));
    return false;
  }
  copy.mesh_entry = entry(scene_.mesh_path);
  for (int k = 0; k < copy.photo_count(); ++k) {
    io::ScenePhoto& photo = copy.photo_at(k);
    photo.image_entry = entry(photo.image_path);
    if (!photo.mask.file_entry.empty()) photo.mask.file_entry = entry(photo.mask.file_path);
  }
  try {
    io::save_scene(copy.path, copy);
  } catch (const std::exception& e) {
    say(describe(e));
    return false;
  }
  // The edits now live in the new file: the old scene's autosave would bring them back there.
  autosave_writer_.remove(autosave_path());
  scene_.path = copy.path;
  scene_.mesh_entry = copy.mesh_entry;
  scene_.image_entry = copy.image_entry;
  scene_.mask.file_entry = copy.mask.file_entry;
  for (std::size_t k = 0; k < scene_.more_photos.size(); ++k) {
    scene_.more_photos[k].image_entry = copy.more_photos[k].image_entry;
    scene_.more_photos[k].mask.file_entry = copy.more_photos[k].mask.file_entry;
  }
  take_editor_features();
  scene_.params = copy.params;
  for (int k = 0; k < scene_.photo_count(); ++k) scene_.photo_at(k).params = copy.photo_at(k).params;
  autosave_writer_.remove(autosave_path());
  editor_.mark_saved();
  say("saved " + scene_.path);
  return true;
}

void SceneModel::say(const std::string& message) {
  // Also on stderr, once per new message: a scripted or remote session reads what the status bar says.
  if (message != message_) std::fprintf(stderr, "morphotex: %s\n", message.c_str());
  message_ = message;
}

} // namespace morphotex::app
