#include "app/feature_editor.h"

namespace morphotex::app {

void FeatureEditor::reset(Features features) {
  features_ = std::move(features);
  undo_.clear();
  redo_.clear();
  dirty_ = false;
  ++revision_;
}

void FeatureEditor::record() {
  undo_.push_back(features_);
  redo_.clear();
  dirty_ = true;
  ++revision_;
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

void FeatureEditor::commit_drag(const Features& before) {
  undo_.push_back(before);
  redo_.clear();
  dirty_ = true;
  ++revision_;
}

bool FeatureEditor::undo() {
  if (undo_.empty()) return false;
  redo_.push_back(features_);
  features_ = undo_.back();
  undo_.pop_back();
  dirty_ = true;
  ++revision_;
  return true;
}

bool FeatureEditor::redo() {
  if (redo_.empty()) return false;
  undo_.push_back(features_);
  features_ = redo_.back();
  redo_.pop_back();
  dirty_ = true;
  ++revision_;
  return true;
}

} // namespace morphotex::app
