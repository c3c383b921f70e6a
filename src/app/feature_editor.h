#pragma once

#include "io/scene.h"

#include <string>
#include <vector>

namespace morphotex::app {

/// The scene's feature pairs with undo and redo of every edit. Each edit
/// stores the whole list before it, so undo restores it exactly.
class FeatureEditor {
public:
  using Features = std::vector<io::FeatureSpec>;

  void reset(Features features); ///< a newly loaded scene: no history, not dirty
  [[nodiscard]] const Features& features() const { return features_; }

  void add(const io::FeatureSpec& feature);
  void remove(int index);
  void move_pixel(int index, const Eigen::Vector2d& pixel);
  void move_point(int index, int face, const Eigen::Vector3d& bary);
  void rename(int index, const std::string& name);
  /// Replaces the list without recording (a drag in progress); commit_drag records it.
  void preview(Features features);
  void commit_drag(const Features& before);

  bool undo();
  bool redo();
  [[nodiscard]] bool can_undo() const { return !undo_.empty(); }
  [[nodiscard]] bool can_redo() const { return !redo_.empty(); }
  [[nodiscard]] bool dirty() const { return dirty_; }
  void mark_saved() { dirty_ = false; }
  /// Increases with every change, so that views know when to refresh.
  [[nodiscard]] int revision() const { return revision_; }

private:
  void record();
  Features features_;
  std::vector<Features> undo_, redo_;
  bool dirty_ = false;
  int revision_ = 0;
};

} // namespace morphotex::app
