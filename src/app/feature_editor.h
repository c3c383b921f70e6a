#pragma once

#include "core/solver.h"
#include "core/symmetry.h"
#include "io/scene.h"

#include <optional>

#include <string>
#include <vector>

namespace morphotex::app {

/// The scene's feature pairs and the subject outlines drawn on its photos,
/// photo by photo, and the solver's parameters (the sliders), with undo and
/// redo of every edit. Edits go to the active photo (the photo panel's tab in
/// front); each stores the whole state before it, every photo's, so undo
/// restores it exactly and makes the photo it changed the active one.
class FeatureEditor {
public:
  using Features = std::vector<io::FeatureSpec>;
  using Mask = std::vector<io::MaskPolygon>;

  /// A newly loaded scene of one photo: no history, not dirty.
  void reset(Features features, Mask mask = {});
  /// A newly loaded scene of several photos (features[k], masks[k]); photo 0 active.
  void reset_photos(std::vector<Features> features, std::vector<Mask> masks);
  [[nodiscard]] int photo_count() const { return static_cast<int>(photos_.size()); }
  /// The photo that edits go to; choosing it is not an edit.
  [[nodiscard]] int active() const { return active_; }
  void set_active(int photo);

  /// The active photo's pairs, or photo k's.
  [[nodiscard]] const Features& features() const { return photos_[static_cast<std::size_t>(active_)].features; }
  [[nodiscard]] const Features& features(int photo) const { return photos_[static_cast<std::size_t>(photo)].features; }
  /// The polygons drawn around the active photo's subject (io::SubjectMask::polygons), or photo k's.
  [[nodiscard]] const Mask& mask() const { return photos_[static_cast<std::size_t>(active_)].mask; }
  [[nodiscard]] const Mask& mask(int photo) const { return photos_[static_cast<std::size_t>(photo)].mask; }

  /// A derived photo (a mirror image, io::ScenePhoto::mirror_of) takes its
  /// pairs from another: edits while it is active change nothing, and
  /// set_derived_features replaces its pairs outside the history.
  void set_derived(int photo, bool derived);
  [[nodiscard]] bool derived(int photo) const;
  [[nodiscard]] bool active_is_derived() const { return derived(active_); }
  void set_derived_features(int photo, Features features);

  void add(const io::FeatureSpec& feature);
  void remove(int index);
  void move_pixel(int index, const Eigen::Vector2d& pixel);
  void move_point(int index, int face, const Eigen::Vector3d& bary);
  void rename(int index, const std::string& name);
  /// Replaces the list without recording (a drag in progress); commit_drag records it.
  void preview(Features features);
  void commit_drag(const Features& before);

  void add_mask_polygon(io::MaskPolygon polygon);
  void clear_mask();
  /// Replaces the active photo's features and polygons as one undoable step.
  void replace_all(Features features, Mask mask);
  /// Replaces every photo's features and polygons as one undoable step (an autosave restored).
  void replace_photos(std::vector<Features> features, std::vector<Mask> masks);

  /// The parameters as the history knows them: set when a scene is loaded
  /// (not an edit), then changed by change_params (one undoable step).
  void set_params(const core::SolverParams& params) { params_ = params; }
  void change_params(const core::SolverParams& before, const core::SolverParams& after);
  [[nodiscard]] const std::optional<core::SolverParams>& params() const { return params_; }

  /// The mirror plane as the history knows it (scenes with a mirrored photo):
  /// set when a scene is loaded (not an edit), then changed by change_plane
  /// (one undoable step; the mirror's pairs of `before` with it).
  void set_plane(std::optional<core::SymmetryPlane> plane) { plane_ = std::move(plane); }
  void change_plane(std::optional<core::SymmetryPlane> before, std::optional<core::SymmetryPlane> after);
  [[nodiscard]] const std::optional<core::SymmetryPlane>& plane() const { return plane_; }

  bool undo();
  bool redo();
  [[nodiscard]] bool can_undo() const { return !undo_.empty(); }
  [[nodiscard]] bool can_redo() const { return !redo_.empty(); }
  [[nodiscard]] bool dirty() const { return dirty_; }
  void mark_saved() { dirty_ = false; }
  /// Increases with every change, so that views know when to refresh.
  [[nodiscard]] int revision() const { return revision_; }

private:
  struct PhotoEdits {
    Features features;
    Mask mask;
  };
  struct State {
    std::vector<PhotoEdits> photos;
    std::optional<core::SolverParams> params;
    std::optional<core::SymmetryPlane> plane;
    int active = 0;
  };
  [[nodiscard]] State state() const { return {photos_, params_, plane_, active_}; }
  /// Puts `to` in place and keeps the current state in `keep`; the photo
  /// that differs between the two becomes the active one.
  void swap_in(State to, std::vector<State>& keep);
  void record();
  void push_undo(State before);
  [[nodiscard]] Features& edited() { return photos_[static_cast<std::size_t>(active_)].features; }
  std::vector<PhotoEdits> photos_{1};
  std::vector<bool> derived_;
  int active_ = 0;
  std::optional<core::SolverParams> params_;
  std::optional<core::SymmetryPlane> plane_;
  std::vector<State> undo_, redo_;
  bool dirty_ = false;
  int revision_ = 0;
};

} // namespace morphotex::app
