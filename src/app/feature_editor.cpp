#include "app/feature_editor.h"

namespace morphotex::app {

void FeatureEditor::reset(Features features, Mask mask) {
  features_ = std::move(features);
  mask_ = std::move(mask);
  undo_.clear();
  redo_.clear();
  dirty_ = false;
  ++revision_;
}

void FeatureEditor::push_undo(State before) {
  undo_.push_back(std::move(before));
  redo_.clear();
  dirty_ = true;
  ++revision_;
}

void FeatureEditor::record() { push_undo({features_, mask_, params_}); }

void FeatureEditor::change_params(const core::SolverParams& before, const core::SolverParams& after) {
  push_undo({features_, mask_, before});
  params_ = after;
}

void FeatureEditor::add(const io::FeatureSpec& feature) {
  record();
  features_.push_back(feature);
}

void FeatureEditor::remove(int index) {
  if (index < 0 || index >= static_cast<int>(features_.size())) return;
  record();
  features_.erase(features_.begin() + index);
}

void FeatureEditor::move_pixel(int index, const Eigen::Vector2d& pixel) {
  if (index < 0 || index >= static_cast<int>(features_.size())) return;
  record();
  features_[index].pixel = pixel;
}

void FeatureEditor::rename(int index, const std::string& name) {
  if (index < 0 || index >= static_cast<int>(features_.size()) || features_[index].name == name) return;
  record();
  features_[index].name = name;
}

void FeatureEditor::move_point(int index, int face, const Eigen::Vector3d& bary) {
  if (index < 0 || index >= static_cast<int>(features_.size())) return;
  record();
  features_[index].vertex.reset();
  features_[index].face = face;
  features_[index].bary = bary;
}

void FeatureEditor::preview(Features features) {
  features_ = std::move(features);
  ++revision_;
}

void FeatureEditor::commit_drag(const Features& before) { push_undo({before, mask_, params_}); }

void FeatureEditor::add_mask_polygon(io::MaskPolygon polygon) {
  if (polygon.size() < 3) return;
  record();
  mask_.push_back(std::move(polygon));
}

void FeatureEditor::clear_mask() {
  if (mask_.empty()) return;
  record();
  mask_.clear();
}

void FeatureEditor::replace_all(Features features, Mask mask) {
  record();
  features_ = std::move(features);
  mask_ = std::move(mask);
}

bool FeatureEditor::undo() {
  if (undo_.empty()) return false;
  redo_.push_back({features_, mask_, params_});
  features_ = std::move(undo_.back().features);
  mask_ = std::move(undo_.back().mask);
  params_ = std::move(undo_.back().params);
  undo_.pop_back();
  dirty_ = true;
  ++revision_;
  return true;
}

bool FeatureEditor::redo() {
  if (redo_.empty()) return false;
  undo_.push_back({features_, mask_, params_});
  features_ = std::move(redo_.back().features);
  mask_ = std::move(redo_.back().mask);
  params_ = std::move(redo_.back().params);
  redo_.pop_back();
  dirty_ = true;
  ++revision_;
  return true;
}

} // namespace morphotex::app
