#include "app/photo_panel.h"

#include "app/ui_hint.h"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace morphotex::app {

void PhotoPanel::build_tools(SceneModel& model, const Frame& frame) {
  if (ImGui::Checkbox("draw subject", &drawing_)) {
    lasso_.clear();
    if (drawing_) {
      if (frame.pair_pending && frame.cancel_pair) frame.cancel_pair();
      model.say("outline the photo's subject: click points around it (or drag), then click the first point, "
                "double-click or press Enter");
    }
  }
  hint("Say what the photo's subject is where the photo has no alpha (a JPEG) or a wrong one:\n"
       "click points around it or drag freehand; the first point, a double-click or Enter closes it,\n"
       "Backspace takes the last point back, Esc drops the outline. Outlines add up; the scene saves\n"
       "them as its \"mask\". The texture stops at the subject, and the outline term pulls the mesh's\n"
       "contour onto it.");
  ImGui::SameLine();
  const FeatureEditor::Mask& outlines = model.editor().mask();
  ImGui::BeginDisabled(outlines.empty());
  if (ImGui::Button("clear")) model.clear_subject_outlines();
  ImGui::EndDisabled();
  hint("Removes the outlines drawn here (a mask file named by the scene stays)");
  ImGui::SameLine();
  const io::Scene& scene = model.scene();
  const std::size_t n = outlines.size();
  if (n > 0) ImGui::TextDisabled("%zu outline%s", n, n == 1 ? "" : "s");
  else if (!scene.mask.file_entry.empty()) ImGui::TextDisabled("mask %s", scene.mask.file_entry.c_str());
  else if (scene.image.has_alpha) ImGui::TextDisabled("subject: the photo's alpha");
  else ImGui::TextDisabled("no subject: the whole photo");
}

void PhotoPanel::close_outline(SceneModel& model) {
  if (model.add_subject_outline(lasso_)) lasso_.clear();
}

bool PhotoPanel::handle_key(SceneModel& model, int key) {
  if (!drawing_) return false;
  if (key == GLFW_KEY_ENTER || key == GLFW_KEY_KP_ENTER) {
    close_outline(model);
  } else if (key == GLFW_KEY_BACKSPACE && !lasso_.empty()) { // with none drawn it deletes the selected feature
    lasso_.pop_back();
  } else if (key == GLFW_KEY_ESCAPE) {
    if (lasso_.empty()) drawing_ = false;
    model.say(lasso_.empty() ? "outline tool off" : "outline dropped");
    lasso_.clear();
  } else {
    return false;
  }
  return true;
}

bool PhotoPanel::handle_drawing(SceneModel& model, bool hovered, const Eigen::Vector2d& mouse_pixel, float zoom) {
  if (!drawing_) return false;
  const auto near_first = [&] { return lasso_.size() >= 3 && (lasso_.front() - mouse_pixel).norm() * zoom < 8; };
  if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left) && lasso_.size() >= 3) {
    close_outline(model);
  } else if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    if (near_first()) close_outline(model);
    else lasso_.push_back(mouse_pixel);
  } else if (hovered && ImGui::IsMouseDown(ImGuiMouseButton_Left) && !lasso_.empty() &&
             (lasso_.back() - mouse_pixel).norm() * zoom > 5 && !near_first()) {
    lasso_.push_back(mouse_pixel); // freehand
  }
  return true;
}

template <typename ToPanel>
int PhotoPanel::suggestion_at(const SceneModel& model, ImVec2 point, const ToPanel& to_panel) {
  int best = -1;
  float best_distance = 8.0f;
  const auto& suggestions = model.suggestions();
  for (std::size_t k = 0; k < suggestions.size(); ++k) {
    const ImVec2 p = to_panel(suggestions[k].pixel);
    const float d = std::hypot(p.x - point.x, p.y - point.y);
    if (d < best_distance) best_distance = d, best = static_cast<int>(k);
  }
  return best;
}

void PhotoPanel::draw_magnifier(const SceneModel& model, const Frame& frame, const Eigen::Vector2d& pixel, float zoom,
                                ImVec2 mouse) const {
  // Where one photo pixel is less than a few screen pixels, a loupe beside the
  // cursor shows the pixels about it enlarged, the one under the cursor marked.
  constexpr float kScreenPixelsPerPhotoPixel = 10, kSize = 150;
  if (zoom * 2 >= kScreenPixelsPerPhotoPixel) return;
  const io::Image& image = model.active_photo().image;
  const float half = kSize / kScreenPixelsPerPhotoPixel / 2; // photo pixels each side
  const ImVec2 uv0(float((pixel.x() - half) / image.width), float((pixel.y() - half) / image.height));
  const ImVec2 uv1(float((pixel.x() + half) / image.width), float((pixel.y() + half) / image.height));
  ImDrawList* draw = ImGui::GetForegroundDrawList();
  const ImVec2 corner(mouse.x + 24, mouse.y + 24), far(corner.x + kSize, corner.y + kSize);
  draw->AddRectFilled(corner, far, IM_COL32(40, 42, 46, 255));
  draw->AddImage(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(frame.photo_texture)), corner, far, uv0, uv1);
  const auto at = [&](const Eigen::Vector2d& p) {
    return ImVec2(corner.x + float(p.x() - pixel.x() + half) * kScreenPixelsPerPhotoPixel,
                  corner.y + float(p.y() - pixel.y() + half) * kScreenPixelsPerPhotoPixel);
  };
  draw->PushClipRect(corner, far, true);
  for (const auto& f : model.editor().features()) draw->AddCircleFilled(at(f.pixel), 4.0f, IM_COL32(40, 220, 255, 255));
  const ImVec2 c = at(pixel);
  draw->AddLine(ImVec2(c.x - 12, c.y), ImVec2(c.x - 3, c.y), IM_COL32(255, 80, 80, 255), 1.5f);
  draw->AddLine(ImVec2(c.x + 3, c.y), ImVec2(c.x + 12, c.y), IM_COL32(255, 80, 80, 255), 1.5f);
  draw->AddLine(ImVec2(c.x, c.y - 12), ImVec2(c.x, c.y - 3), IM_COL32(255, 80, 80, 255), 1.5f);
  draw->AddLine(ImVec2(c.x, c.y + 3), ImVec2(c.x, c.y + 12), IM_COL32(255, 80, 80, 255), 1.5f);
  draw->PopClipRect();
  draw->AddRect(corner, far, IM_COL32(255, 255, 255, 200));
  char text[48];
  std::snprintf(text, sizeof text, "(%.1f, %.1f)", pixel.x(), pixel.y());
  draw->AddText(ImVec2(corner.x + 4, far.y - 16), IM_COL32(255, 255, 255, 230), text);
}

void PhotoPanel::build_tabs(SceneModel& model, int& selected) {
  const io::Scene& scene = model.scene();
  if (scene.photo_count() < 2) return;
  // A tab per photo; an undo that changes another photo brings its tab to the front.
  const int active = model.active_photo_index();
  const bool forced = active != shown_photo_;
  int clicked = -1;
  if (ImGui::BeginTabBar("photos")) {
    for (int k = 0; k < scene.photo_count(); ++k) {
      const auto& of = scene.photo_at(k).mirror_of;
      const std::string label = "photo " + std::to_string(k) + ": " +
                                (of ? "mirror of photo " + std::to_string(*of)
                                    : std::filesystem::path(scene.photo_at(k).image_path).filename().string()) +
                                " (" + std::to_string(model.editor().features(k).size()) + " pairs)###photo" +
                                std::to_string(k);
      if (ImGui::BeginTabItem(label.c_str(), nullptr, forced && k == active ? ImGuiTabItemFlags_SetSelected : 0)) {
        if (!forced && k != active) clicked = k;
        ImGui::EndTabItem();
      }
      hint("The photo in front: new pairs, outlines and suggestions are its own, and the model wears its texture");
    }
    ImGui::EndTabBar();
  }
  shown_photo_ = active;
  if (const auto& of = scene.photo_at(active).mirror_of)
    ImGui::TextDisabled("Photo %d's mirror image: its pairs follow photo %d's (edit them there)", *of, *of);
  if (clicked >= 0) {
    stop_drawing();
    dragged_ = -1;
    selected = -1; // a row of the other photo's list
    model.set_active_photo(clicked);
    shown_photo_ = clicked;
  }
}

void PhotoPanel::build(SceneModel& model, const Frame& frame, int& selected) {
  build_tabs(model, selected);
  build_tools(model, frame);
  const io::Image& image = model.active_photo().image;
  const auto& snapshot = model.snapshot();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float fit = 0.94f * std::min(avail.x / image.width, avail.y / image.height); // room for markers at the border
  const float zoom = fit * zoom_;
  const ImVec2 photo_origin(origin.x + pan_.x + (avail.x - image.width * zoom) / 2,
                            origin.y + pan_.y + (avail.y - image.height * zoom) / 2);
  ImGui::InvisibleButton("photo canvas", avail, ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                                                     ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->PushClipRect(origin, ImVec2(origin.x + avail.x, origin.y + avail.y), true);
  draw->AddRectFilled(origin, ImVec2(origin.x + avail.x, origin.y + avail.y), IM_COL32(40, 42, 46, 255));
  const ImVec2 end(photo_origin.x + image.width * zoom, photo_origin.y + image.height * zoom);
  const auto texture = [](unsigned id) { return reinterpret_cast<ImTextureID>(static_cast<intptr_t>(id)); };
  // A scene's mask: the whole photo dimmed behind its subject, so that what is left out still shows.
  if (!model.active_photo().mask.empty() && frame.dimmed_texture)
    draw->AddImage(texture(frame.dimmed_texture), photo_origin, end, ImVec2(0, 0), ImVec2(1, 1),
                   IM_COL32(255, 255, 255, 90));
  draw->AddImage(texture(frame.photo_texture), photo_origin, end);
  auto to_panel = [&](const Eigen::Vector2d& p) {
    return ImVec2(photo_origin.x + float(p.x()) * zoom, photo_origin.y + float(p.y()) * zoom);
  };
  if (drawing_) {
    for (const auto& polygon : model.editor().mask())
      for (std::size_t k = 0; k < polygon.size(); ++k)
        draw->AddLine(to_panel(polygon[k]), to_panel(polygon[(k + 1) % polygon.size()]), IM_COL32(255, 90, 220, 230),
                      1.5f);
    for (std::size_t k = 0; k < lasso_.size(); ++k) {
      if (k + 1 < lasso_.size()) draw->AddLine(to_panel(lasso_[k]), to_panel(lasso_[k + 1]), IM_COL32(255, 230, 60, 255), 2.0f);
      draw->AddCircleFilled(to_panel(lasso_[k]), k == 0 ? 5.0f : 2.5f, IM_COL32(255, 230, 60, 255));
    }
    if (!lasso_.empty())
      draw->AddLine(to_panel(lasso_.back()), ImGui::GetIO().MousePos, IM_COL32(255, 230, 60, 150), 1.0f);
  }
  // Made with the snapshot on the worker's thread.
  if (frame.show_outline && snapshot && model.active_photo_index() == 0) // photo 0's
    for (const auto& [a, b] : snapshot->textured_outline)
      draw->AddLine(to_panel(a), to_panel(b), IM_COL32(120, 255, 120, 220), 1.0f);
  const auto& features = model.editor().features();
  for (std::size_t j = 0; j < features.size(); ++j) {
    const ImVec2 p = to_panel(features[j].pixel);
    if (frame.feature_uv)
      if (auto uv = frame.feature_uv(features[j])) draw->AddLine(p, to_panel(*uv), IM_COL32(255, 200, 60, 255), 1.5f);
    const bool sel = static_cast<int>(j) == selected;
    draw->AddCircleFilled(p, sel ? 6.0f : 4.5f, sel ? IM_COL32(255, 80, 80, 255) : IM_COL32(40, 220, 255, 255));
    char number[24];
    std::snprintf(number, sizeof number, "%zu", j);
    draw->AddText(ImVec2(p.x + 6, p.y - 8), IM_COL32(255, 255, 255, 230), number);
  }
  if (snapshot)
    for (const auto& s : model.suggestions()) {
      // A ghost: where the outline is, and where the model's contour is now.
      const ImVec2 p = to_panel(s.pixel);
      const ImVec2 from = to_panel(snapshot->global_camera_of(model.active_photo_index()).project(snapshot->V.row(s.vertex).transpose()));
      draw->AddLine(from, p, IM_COL32(255, 90, 220, 160), 1.0f);
      draw->AddCircle(p, 5.5f, IM_COL32(255, 90, 220, 255), 12, 2.0f);
    }
  draw->PopClipRect();

  // Zoom about the cursor, pan with the right or middle button.
  ImGuiIO& io = ImGui::GetIO();
  if (hovered && io.MouseWheel != 0) {
    const float old = zoom_;
    zoom_ = std::clamp(zoom_ * std::pow(1.15f, io.MouseWheel), 0.2f, 40.0f);
    const float k = zoom_ / old;
    const ImVec2 centre(origin.x + avail.x / 2 + pan_.x, origin.y + avail.y / 2 + pan_.y);
    pan_.x += (io.MousePos.x - centre.x) * (1 - k);
    pan_.y += (io.MousePos.y - centre.y) * (1 - k);
  }
  if (ImGui::IsItemActive() && (ImGui::IsMouseDragging(ImGuiMouseButton_Right) || ImGui::IsMouseDragging(ImGuiMouseButton_Middle))) {
    pan_.x += io.MouseDelta.x;
    pan_.y += io.MouseDelta.y;
  }
  const Eigen::Vector2d mouse_pixel((io.MousePos.x - photo_origin.x) / zoom, (io.MousePos.y - photo_origin.y) / zoom);
  const bool inside =
      mouse_pixel.x() >= 0 && mouse_pixel.y() >= 0 && mouse_pixel.x() <= image.width && mouse_pixel.y() <= image.height;
  if (handle_drawing(model, hovered, mouse_pixel, zoom)) return; // the outline tool has the clicks
  if (hovered && !frame.pair_pending &&
      (ImGui::IsMouseClicked(ImGuiMouseButton_Left) || ImGui::IsMouseClicked(ImGuiMouseButton_Right))) {
    if (const int k = suggestion_at(model, io.MousePos, to_panel); k >= 0) {
      if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) model.take_suggestions(k);
      else model.drop_suggestions(k);
      return;
    }
  }
  FeatureEditor& editor = model.editor();
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    // Grab a marker, or finish a pending pair.
    dragged_ = -1;
    for (std::size_t j = 0; j < features.size(); ++j) {
      const ImVec2 p = to_panel(features[j].pixel);
      if (std::hypot(p.x - io.MousePos.x, p.y - io.MousePos.y) < 7) dragged_ = static_cast<int>(j);
    }
    if (dragged_ >= 0 && !frame.pair_pending) {
      selected = dragged_;
      drag_before_ = features;
    } else if (frame.pair_pending && inside) {
      dragged_ = -1;
      if (frame.finish_pair) frame.finish_pair(mouse_pixel);
    } else if (frame.pair_pending) {
      dragged_ = -1;
      model.say("outside the photo: click inside it to finish the pair (Esc cancels)");
    } else if (dragged_ < 0) {
      model.say("click the mesh first, then the matching point here");
    }
  }
  if (dragged_ >= static_cast<int>(editor.features().size())) dragged_ = -1; // undone meanwhile
  if (hovered && inside && (frame.pair_pending || dragged_ >= 0))
    draw_magnifier(model, frame, mouse_pixel, zoom, io.MousePos);
  if (dragged_ >= 0 && ImGui::IsMouseDragging(ImGuiMouseButton_Left) && inside) {
    auto moved = editor.features();
    moved[dragged_].pixel = mouse_pixel;
    editor.preview(moved);
  }
  if (dragged_ >= 0 && ImGui::IsMouseReleased(ImGuiMouseButton_Left)) {
    if (editor.features()[dragged_].pixel != drag_before_[dragged_].pixel) {
      editor.commit_drag(drag_before_);
      model.restart(false);
    }
    dragged_ = -1;
  }
}

} // namespace morphotex::app
