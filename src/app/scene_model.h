#pragma once

#include "app/background_writer.h"
#include "app/feature_editor.h"
#include "app/solver_worker.h"
#include "core/contour.h"
#include "core/solver.h"
#include "io/scene.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace morphotex::app {

/// The viewer's scene, its edits and its solve, without a window: the open
/// scene, the feature editor with undo, the solver worker and the adoption of
/// its snapshots, the autosave. The Viewer adds the window, the GPU copies
/// and the panels, which read this state and call these commands; the hooks
/// tell it what to upload. Driven without a window by tests/app/scene_model_test.cpp.
class SceneModel {
public:
  SceneModel() = default;
  virtual ~SceneModel() = default;
  SceneModel(const SceneModel&) = delete;
  SceneModel& operator=(const SceneModel&) = delete;

  /// Shows the scene: its features and outlines (no history, not dirty), its
  /// params over the defaults, no snapshot until the worker's first for it.
  void adopt_scene(io::Scene scene);
  /// Sends the current features and parameters to the worker (and the
  /// photo's subject when the mask changed), running it unless paused.
  void restart(bool from_original, bool photo_changed = false);
  /// Mirrored photos follow the photos they mirror (io::update_mirrors): after
  /// an edit of a source, their pairs (and pictures, with the subject) are
  /// made again and added to `edited`.
  void follow_mirrors(std::vector<int>& edited, bool photo_changed);
  /// Takes the worker's newest snapshot when should_adopt allows it; true when it did.
  bool take_snapshot();
  /// The worker has a snapshot that take_snapshot would take.
  [[nodiscard]] bool step_waiting() const;
  /// Puts the worker's newest failure in the status message, once.
  void report_worker_error();
  /// Undo (or redo) one edit (pairs, outlines, sliders, the mirror plane), and say what it did; false if none.
  bool undo_edit(bool redo);
  /// Takes the editor's subject outlines into the scene (its image composed
  /// again, the solver told) when they differ from it; true when they did.
  bool sync_mask();
  /// The mirror plane of a scene with a mirrored photo: `plane`, or the one
  /// core::detect_symmetry finds (nullopt). The mirrors' pairs are made again
  /// through it (io::update_mirrors) and solved from the original shape. A
  /// plane that maps too little of the mesh is refused (said) and the plane
  /// before it kept. Unsaved until Save; one undoable step. False when refused.
  bool set_symmetry_plane(std::optional<core::SymmetryPlane> plane);
  /// Clears every feature pair, one undoable step.
  void clear_all_features();
  /// Names feature `index` ("left eye"), one undoable step; the solver is not
  /// told (it reads no names), the autosave is written.
  void rename_feature(int index, const std::string& name);
  /// Adds an outline of the photo's subject (photo pixels), one undoable
  /// step; the photo is composed again and the solver told. False (and
  /// said) for fewer than 3 points.
  bool add_subject_outline(io::MaskPolygon polygon);
  /// Removes every outline drawn (a mask file named by the scene stays), one undoable step.
  void clear_subject_outlines();

  /// Proposes pairs along the photo subject's outline on the shape shown
  /// (core::suggest_outline_pairs): at most 8, gaps over 2 px and within 8 %
  /// of the photo's diagonal, 4 % apart. Nothing without a snapshot or a subject.
  void suggest_features();
  /// Takes suggestion k (all of them when k < 0) as features: one undoable edit, the solver told.
  void take_suggestions(int k);
  /// Drops suggestion k (all of them when k < 0).
  void drop_suggestions(int k);
  /// The pairs suggested and neither taken nor dropped; gone with an edit they were not made for.
  [[nodiscard]] const std::vector<core::OutlineSuggestion>& suggestions() const { return suggestions_; }
  /// Back to the original shape, paused; no snapshot of the earlier solve is
  /// shown after it, and the window shows the original shape (on_shape_reset).
  void reset_solve();
  /// Sends params_ to the worker, from the original shape or the current one.
  void apply_params(bool from_original);
  /// A slider edit finished (released, or a choice made): one undoable step
  /// from `before` to the parameters now.
  void record_params_edit(const core::SolverParams& before);
  /// The defaults, or the scene's saved params over them, applied as a slider move is.
  void reset_params(bool as_saved);
  /// Where a parameter change solves from: the original shape (the same
  /// settings always give the same result) or the current one (quicker).
  bool restart_from_original = true;

  // The solve's transport: run to convergence, pause after the step in flight, one step.
  void run();
  void pause();
  void step_once();
  /// Whether edits start the solver by themselves (off after Pause, Step or Reset).
  [[nodiscard]] bool auto_run() const { return auto_run_; }

  /// Writes the scene in place (features, outlines, the sliders' params); the autosave goes.
  bool write_scene();
  /// Writes the scene at `path`, its entries made relative to it; it becomes the open scene.
  bool write_scene_as(const std::string& path);
  /// Unsaved edits also go to SCENE.autosave.json after every change (a demo's
  /// to the user's state folder), so that a crash or a killed session loses nothing.
  [[nodiscard]] std::string autosave_path() const;
  void write_autosave();
  /// Brings back the autosave's features and outlines when it is newer than the scene.
  bool restore_autosave();
  /// The files the open scene reads (its mesh, photo and mask file, and with
  /// `with_scene` the scene file itself): no output of the viewer may be one of them.
  [[nodiscard]] std::vector<std::string> input_files(bool with_scene) const;
  /// The open scene is one of the demos (inside examples_dir()): never written.
  [[nodiscard]] bool is_demo() const;

  /// The status bar's message (also on stderr when it is new).
  void say(const std::string& message);

  [[nodiscard]] const io::Scene& scene() const { return scene_; }
  /// The photo in front (the photo panel's tab): new pairs, outlines and
  /// suggestions are its own, and the 3D view wears its texture.
  [[nodiscard]] const io::ScenePhoto& active_photo() const;
  [[nodiscard]] int active_photo_index() const;
  /// Brings photo k to the front (not an edit: nothing is solved again).
  void set_active_photo(int photo);
  [[nodiscard]] const FeatureEditor& editor() const { return editor_; }
  FeatureEditor& editor() { return editor_; }
  [[nodiscard]] const std::shared_ptr<const core::Snapshot>& snapshot() const { return snapshot_; }
  /// Eq. 1's energy at each step of this solve that was shown.
  [[nodiscard]] const std::vector<float>& energy_history() const { return history_; }
  [[nodiscard]] const std::string& message() const { return message_; }
  SolverWorker& worker() { return worker_; }
  [[nodiscard]] const core::SolverParams& params() const { return params_; }
  core::SolverParams& mutable_params() { return params_; }

protected:
  /// A scene was adopted: the window makes its GPU copies and frames it.
  virtual void on_scene_adopted() {}
  /// The photo's pixels or its subject changed.
  virtual void on_photo_changed() {}
  /// Reset: no snapshot any more, the original shape is what is shown.
  virtual void on_shape_reset() {}

  /// The scene as its file holds it: entries, features, params, mask; no mesh or pixels.
  [[nodiscard]] io::Scene scene_file() const;
  io::ScenePhoto& edited_photo() { return scene_.photo_at(active_photo_index()); }
  /// Every photo's pairs from the editor into the scene.
  void take_editor_features();
  /// The mirror plane the mirrors go through now, found or given (none without a mirror).
  [[nodiscard]] std::optional<core::SymmetryPlane> plane_in_use() const;
  /// set_symmetry_plane's work; \param record whether it is a new step of the history (not an undo's).
  bool apply_symmetry_plane(std::optional<core::SymmetryPlane> plane, bool record);

  io::Scene scene_;
  FeatureEditor editor_;
  core::SolverParams params_;
  SolverWorker worker_;
  std::shared_ptr<const core::Snapshot> snapshot_;
  std::uint64_t requested_generation_ = 0; ///< of the worker's last restart: older snapshots are stale
  std::vector<float> history_;             ///< the energy of each step shown, for the plot
  std::vector<core::OutlineSuggestion> suggestions_; ///< ghost pairs, until taken or dropped
  bool auto_run_ = true;
  std::string message_, reported_error_;
  BackgroundWriter autosave_writer_; ///< the autosave after every edit, off the UI thread
};

} // namespace morphotex::app
