#include "app/feature_editor.h"

#include <algorithm>

namespace morphotex::app {

namespace {

bool same_feature(const io::FeatureSpec& a, const io::FeatureSpec& b) {
  return a.vertex == b.vertex && a.face == b.face && a.bary == b.bary && a.pixel == b.pixel && a.name == b.name;
}

} // namespace

void FeatureEditor::reset(Features features, Mask mask) {
  std::vector<Features> all{std::move(features)};
  std::vector<Mask> masks{std::move(mask)};
  reset_photos(std::move(all), std::move(masks));
}

void FeatureEditor::reset_photos(std::vector<Features> features, std::vector<Mask> masks) {
  photos_.assign(std::max<std::size_t>(1, features.size()), {});
  for (std::size_t k = 0; k < features.size(); ++k) photos_[k].features = std::move(features[k]);
  for (std::size_t k = 0; k < masks.size() && k < photos_.size(); ++k) photos_[k].mask = std::move(masks[k]);
  active_ = 0;
  undo_.clear();
  redo_.clear();
  dirty_ = false;
  ++revision_;
}

void FeatureEditor::set_active(int photo) {
  if (photo < 0 || photo >= photo_count() || photo == active_) return;
  active_ = photo;
  ++revision_;
}

void FeatureEditor::push_undo(State before) {
  undo_.push_back(std::move(before));
  redo_.clear();
  dirty_ = true;
  ++revision_;
}

void FeatureEditor::record() { push_undo(state()); }

void FeatureEditor::change_params(const core::SolverParams& before, const core::SolverParams& after) {
  State was = state();
  was.params = before;
  push_undo(std::move(was));
  params_ = after;
}

void FeatureEditor::change_plane(std::optional<core::SymmetryPlane> before, std::optional<core::SymmetryPlane> after) {
  State was = state();
  was.plane = std::move(before);
  push_undo(std::move(was));
  plane_ = std::move(after);
}

void FeatureEditor::set_derived(int photo, bool derived) {
  if (photo < 0) return;
  if (derived_.size() <= static_cast<std::size_t>(photo)) derived_.resize(static_cast<std::size_t>(photo) + 1, false);
  derived_[static_cast<std::size_t>(photo)] = derived;
}

bool FeatureEditor::derived(int photo) const {
  return photo >= 0 && static_cast<std::size_t>(photo) < derived_.size() && derived_[static_cast<std::size_t>(photo)];
}

void FeatureEditor::set_derived_features(int photo, Features features) {
  if (photo < 0 || photo >= photo_count()) return;
  photos_[static_cast<std::size_t>(photo)].features = std::move(features);
  ++revision_;
}

void FeatureEditor::add(const io::FeatureSpec& feature) {
  if (active_is_derived()) return;
  record();
  edited().push_back(feature);
}

void FeatureEditor::remove(int index) {
  if (active_is_derived()) return;
  if (index < 0 || index >= static_cast<int>(features().size())) return;
  record();
  edited().erase(edited().begin() + index);
}

void FeatureEditor::move_pixel(int index, const Eigen::Vector2d& pixel) {
  if (active_is_derived()) return;
  if (index < 0 || index >= static_cast<int>(features().size())) return;
  record();
  edited()[index].pixel = pixel;
}

void FeatureEditor::rename(int index, const std::string& name) {
  if (active_is_derived()) return;
  if (index < 0 || index >= static_cast<int>(features().size()) || features()[index].name == name) return;
  record();
  edited()[index].name = name;
}

void FeatureEditor::move_point(int index, int face, const Eigen::Vector3d& bary) {
  if (active_is_derived()) return;
  if (index < 0 || index >= static_cast<int>(features().size())) return;
  record();
  edited()[index].vertex.reset();
  edited()[index].face = face;
  edited()[index].bary = bary;
}

void FeatureEditor::preview(Features features) {
  if (active_is_derived()) return;
  edited() = std::move(features);
  ++revision_;
}

void FeatureEditor::commit_drag(const Features& before) {
  if (active_is_derived()) return;
  State was = state();
  was.photos[static_cast<std::size_t>(active_)].features = before;
  push_undo(std::move(was));
}

void FeatureEditor::add_mask_polygon(io::MaskPolygon polygon) {
  if (active_is_derived()) return;
  if (polygon.size() < 3) return;
  record();
  photos_[static_cast<std::size_t>(active_)].mask.push_back(std::move(polygon));
}

void FeatureEditor::clear_mask() {
  if (active_is_derived()) return;
  if (mask().empty()) return;
  record();
  photos_[static_cast<std::size_t>(active_)].mask.clear();
}

void FeatureEditor::replace_all(Features features, Mask mask) {
  if (active_is_derived()) return;
  record();
  photos_[static_cast<std::size_t>(active_)] = {std::move(features), std::move(mask)};
}

void FeatureEditor::replace_photos(std::vector<Features> features, std::vector<Mask> masks) {
  record();
  for (std::size_t k = 0; k < photos_.size(); ++k) {
    photos_[k].features = k < features.size() ? std::move(features[k]) : Features{};
    photos_[k].mask = k < masks.size() ? std::move(masks[k]) : Mask{};
  }
}

void FeatureEditor::swap_in(State to, std::vector<State>& keep) {
  keep.push_back(state());
  // The photo the step changes is the one to look at; a step of the settings alone keeps the one in front.
  to.active = active_;
  for (std::size_t k = 0; k < to.photos.size() && k < photos_.size(); ++k)
    if (derived(static_cast<int>(k))) continue; // a mirror's pairs follow its source's (or the plane's)
    else if (to.photos[k].mask != photos_[k].mask ||
        !std::equal(to.photos[k].features.begin(), to.photos[k].features.end(), photos_[k].features.begin(),
                    photos_[k].features.end(), same_feature)) {
      to.active = static_cast<int>(k);
      break;
    }
  photos_ = std::move(to.photos);
  params_ = std::move(to.params);
  plane_ = std::move(to.plane);
  active_ = std::clamp(to.active, 0, photo_count() - 1);
  dirty_ = true;
  ++revision_;
}

bool FeatureEditor::undo() {
  if (undo_.empty()) return false;
  State to = std::move(undo_.back());
  undo_.pop_back();
  swap_in(std::move(to), redo_);
  return true;
}

bool FeatureEditor::redo() {
  if (redo_.empty()) return false;
  State to = std::move(redo_.back());
  redo_.pop_back();
  swap_in(std::move(to), undo_);
  return true;
}

} // namespace morphotex::app
