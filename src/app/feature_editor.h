#pragma once

#include "core/solver.h"
#include "io/scene.h"

#include <optional>

#include <string>
#include <vector>

namespace morphotex::app {

/// The scene's feature pairs, the subject outlines drawn on its photo and the
/// solver's parameters (the sliders), with undo and redo of every edit. Each
/// edit stores the whole state before it, so undo restores it exactly.
class FeatureEditor {
public:
  using Features = std::vector<io::FeatureSpec>;
  using Mask = std::vector<io::MaskPolygon>;

  /// A newly loaded scene: no history, not dirty.
  void reset(Features features, Mask mask = {});
  [[nodiscard]] const Features& features() const { return features_; }
  /// The polygons drawn around the photo's subject (io::SubjectMask::polygons).
  [[nodiscard]] const Mask& mask() const { return mask_; }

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
  /// Replaces the features and the polygons as one undoable step (an autosave restored).
  void replace_all(Features features, Mask mask);

  /// The parameters as the history knows them: set when a scene is loaded
  /// (not an edit), then changed by change_params (one undoable step).
  void set_params(const core::SolverParams& params) { params_ = params; }
  void change_params(const core::SolverParams& before, const core::SolverParams& after);
  [[nodiscard]] const std::optional<core::SolverParams>& params() const { return params_; }

  bool undo();
  bool redo();
  [[nodiscard]] bool can_undo() const { return !undo_.empty(); }
  [[nodiscard]] bool can_redo() const { return !redo_.empty(); }
  [[nodiscard]] bool dirty() const { return dirty_; }
  void mark_saved() { dirty_ = false; }
  /// Increases with every change, so that views know when to refresh.
  [[nodiscard]] int revision() const { return revision_; }

private:
  struct State {
    Features features;
    Mask mask;
    std::optional<core::SolverParams> params;
  };
  void record();
  void push_undo(State before);
  Features features_;
  Mask mask_;
  std::optional<core::SolverParams> params_;
  std::vector<State> undo_, redo_;
  bool dirty_ = false;
  int revision_ = 0;
};

} // namespace morphotex::app
