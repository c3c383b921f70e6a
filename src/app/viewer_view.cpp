#include "app/viewer_window.h"

#include "core/error.h"
#include "io/image.h"
#include "io/result_writer.h"

#include <Eigen/Dense>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <cstdio>
#include <numbers>

namespace fs = std::filesystem;

namespace morphotex::app {

namespace {

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%d-%H%M%S", std::localtime(&now));
  return text;
}

} // namespace

const Eigen::MatrixXd& Viewer::shape() const {
  return (snapshot_ && !display_.show_original) ? snapshot_->V : scene_.mesh.V;
}

Viewer::PhotoFrame Viewer::photo_frame(double width, double height, bool model_only) const {
  // The photo and the model as the global camera sees it, whichever reaches
  // farther, with a margin: nothing of either is cut off.
  PhotoFrame f{0, 0, double(active_photo().image.width), double(active_photo().image.height)};
  if (model_only && global_bounds_) {
    f = *global_bounds_;
  } else if (global_bounds_) {
    f.x0 = std::min(f.x0, global_bounds_->x0), f.y0 = std::min(f.y0, global_bounds_->y0);
    f.x1 = std::max(f.x1, global_bounds_->x1), f.y1 = std::max(f.y1, global_bounds_->y1);
  }
  const double margin = CameraController::kFrameMargin / (1 - 2 * CameraController::kFrameMargin) *
                        std::max(f.x1 - f.x0, f.y1 - f.y0);
  f.x0 -= margin, f.y0 -= margin, f.x1 += margin, f.y1 += margin;
  const double aspect = width / std::max(1.0, height), frame_aspect = (f.x1 - f.x0) / (f.y1 - f.y0);
  if (aspect > frame_aspect) {
    const double extra = (aspect * (f.y1 - f.y0) - (f.x1 - f.x0)) / 2;
    f.x0 -= extra, f.x1 += extra;
  } else {
    const double extra = ((f.x1 - f.x0) / aspect - (f.y1 - f.y0)) / 2;
    f.y0 -= extra, f.y1 += extra;
  }
  return f;
}

void Viewer::update_global_bounds() {
  global_bounds_.reset();
  if (!snapshot_) return;
  const Eigen::MatrixXd& V = shape();
  if (V.rows() == 0) return;
  const core::AffineCamera& cam = snapshot_->global_camera_of(active_photo_index());
  const Eigen::MatrixXd xy = (V * cam.M.transpose()).rowwise() + cam.c.transpose();
  global_bounds_ = PhotoFrame{xy.col(0).minCoeff(), xy.col(1).minCoeff(), xy.col(0).maxCoeff(), xy.col(1).maxCoeff()};
}

void Viewer::reset_view() {
  camera_.reset(shape());
  camera_.frame(shape(), view_rect_.z / std::max(1.0f, view_rect_.w));
  display_.global_view = false;
}

void Viewer::leave_global_view() {
  if (!display_.global_view) return;
  display_.global_view = false;
  if (!snapshot_) return;
  camera_.look_along(snapshot_->global_camera_of(active_photo_index()).view_direction());
  camera_.frame(shape(), view_rect_.z / std::max(1.0f, view_rect_.w));
}

void Viewer::matrices(int width, int height, glm::mat4& mv, glm::mat4& proj) const {
  if (display_.global_view && snapshot_) {
    const PhotoFrame f = photo_frame(width, height, framing_model_);
    core::AffineCamera cam = snapshot_->global_camera_of(active_photo_index());
    cam.c -= Eigen::Vector2d(f.x0, f.y0);
    CameraController::photo_matrices(cam, f.x1 - f.x0, f.y1 - f.y0, shape(), mv, proj);
  } else {
    mv = camera_.model_view();
    proj = camera_.projection(float(width) / std::max(1, height));
  }
}

std::optional<ImVec2> Viewer::to_screen(const Eigen::Vector3d& p) const {
  const glm::vec4 clip = frame_view_projection_ * glm::vec4(p.x(), p.y(), p.z(), 1.0);
  if (clip.w <= 0) return std::nullopt;
  const float x = (clip.x / clip.w * 0.5f + 0.5f) * view_rect_.z + view_rect_.x;
  const float y = (0.5f - clip.y / clip.w * 0.5f) * view_rect_.w + view_rect_.y;
  return ImVec2(x, y);
}

std::optional<Pick> Viewer::pick_at(ImVec2 mouse) const {
  glm::mat4 mv, proj;
  matrices(int(view_rect_.z), int(view_rect_.w), mv, proj);
  const float nx = (mouse.x - view_rect_.x) / view_rect_.z * 2 - 1;
  const float ny = 1 - (mouse.y - view_rect_.y) / view_rect_.w * 2;
  const glm::mat4 inv = glm::inverse(proj * mv);
  glm::vec4 a = inv * glm::vec4(nx, ny, -1, 1), b = inv * glm::vec4(nx, ny, 1, 1);
  a /= a.w;
  b /= b.w;
  const Eigen::Vector3d origin(a.x, a.y, a.z), far_point(b.x, b.y, b.z);
  return pick_face(shape(), scene_.mesh.F, origin, (far_point - origin).normalized());
}

Eigen::Vector3d Viewer::feature_position(const io::FeatureSpec& f) const {
  const Eigen::MatrixXd& V = shape();
  if (f.vertex) return V.row(*f.vertex).transpose();
  const auto face = scene_.mesh.F.row(*f.face);
  return f.bary(0) * V.row(face(0)).transpose() + f.bary(1) * V.row(face(1)).transpose() +
         f.bary(2) * V.row(face(2)).transpose();
}

std::optional<Eigen::Vector2d> Viewer::feature_uv(const io::FeatureSpec& f) const {
  if (!snapshot_ || snapshot_->uv_of(active_photo_index()).rows() != scene_.mesh.V.rows()) return std::nullopt;
  if (f.vertex) return Eigen::Vector2d(snapshot_->uv_of(active_photo_index()).row(*f.vertex).transpose());
  const auto face = scene_.mesh.F.row(*f.face);
  return Eigen::Vector2d(f.bary(0) * snapshot_->uv_of(active_photo_index()).row(face(0)).transpose() +
                         f.bary(1) * snapshot_->uv_of(active_photo_index()).row(face(1)).transpose() +
                         f.bary(2) * snapshot_->uv_of(active_photo_index()).row(face(2)).transpose());
}

render::DrawOptions Viewer::draw_options() const {
  render::DrawOptions options = display_.draw;
  options.fragment_edges = options.fragment_edges && !display_.show_original;
  return options;
}

void Viewer::draw_3d(int fb_width, int fb_height, float scale_x, float scale_y) {
  glViewport(int(view_rect_.x * scale_x), int(fb_height - (view_rect_.y + view_rect_.w) * scale_y),
             int(view_rect_.z * scale_x), int(view_rect_.w * scale_y));
  glm::mat4 mv, proj;
  matrices(int(view_rect_.z), int(view_rect_.w), mv, proj);
  view_->draw(mv, proj, draw_options());
  probe_marker_depths(fb_height, scale_x, scale_y);
}

void Viewer::probe_marker_depths(int fb_height, float scale_x, float scale_y) {
  // A marker is in front when the depth drawn at its pixel is not nearer than
  // the marker itself, moved toward the eye by a little of the model's size.
  const auto& features = editor_.features();
  marker_in_front_.assign(features.size(), 1);
  if (!display_.show_markers || features.empty()) return;
  const Eigen::MatrixXd& V = shape();
  const double nudge = 0.01 * (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  const glm::vec3 eye = camera_.eye();
  for (std::size_t j = 0; j < features.size(); ++j) {
    const Eigen::Vector3d p = feature_position(features[j]);
    const Eigen::Vector3d toward = display_.global_view && snapshot_
                                       ? Eigen::Vector3d(-snapshot_->global_camera_of(active_photo_index()).view_direction())
                                       : (Eigen::Vector3d(eye.x, eye.y, eye.z) - p).normalized();
    const Eigen::Vector3d q = p + nudge * toward;
    const glm::vec4 clip = frame_view_projection_ * glm::vec4(q.x(), q.y(), q.z(), 1.0);
    if (clip.w <= 0) continue;
    const glm::vec3 ndc = glm::vec3(clip) / clip.w;
    if (std::abs(ndc.x) > 1 || std::abs(ndc.y) > 1 || std::abs(ndc.z) > 1) continue;
    const int x = int((view_rect_.x + (ndc.x * 0.5f + 0.5f) * view_rect_.z) * scale_x);
    const int y = int(fb_height - (view_rect_.y + (0.5f - ndc.y * 0.5f) * view_rect_.w) * scale_y);
    float drawn = 1.0f;
    glReadPixels(x, y, 1, 1, GL_DEPTH_COMPONENT, GL_FLOAT, &drawn);
    marker_in_front_[j] = ndc.z * 0.5f + 0.5f <= drawn;
  }
}

void Viewer::render_to(render::OffscreenTarget& target, bool transparent) const {
  target.bind();
  // Transparent: cleared to transparent black, so that the multisample
  // resolve leaves edges premultiplied (save_screenshot makes them straight).
  if (transparent) glClearColor(0, 0, 0, 0);
  else glClearColor(0.16f, 0.17f, 0.19f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glm::mat4 mv, proj;
  matrices(target.width(), target.height(), mv, proj);
  view_->draw(mv, proj, draw_options());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void Viewer::save_screenshot(const std::string& path, int width, int height, bool transparent) {
  io::check_output_file(path, input_files(true));
  take_fill(true); // the picture shows the fill of the shape it shows
  render::OffscreenTarget target(width, height);
  render_to(target, transparent);
  io::Image image{width, height, target.read_rgba(), transparent};
  if (transparent) io::unpremultiply(image);
  io::save_png(path, image);
}

void Viewer::screenshot() {
  // Beside the scene (for a demo, in the folder morphotex was started in).
  const fs::path folder = output_folder() / "screenshots";
  const std::string path = (folder / ("morphotex-" + timestamp() + ".png")).string();
  try {
    fs::create_directories(folder); // throws in a read-only folder: said, not fatal
    // A picture of the model: in the photo's view it is framed as the model, not the whole photo.
    framing_model_ = true;
    struct Restore {
      bool& flag;
      ~Restore() { flag = false; }
    } restore{framing_model_};
    save_screenshot(path, int(view_rect_.z) * display_.screenshot_scale, int(view_rect_.w) * display_.screenshot_scale,
                    display_.screenshot_transparent);
    say("saved " + path);
  } catch (const std::exception& e) {
    say("screenshot failed: " + describe(e));
  }
}

void Viewer::save_turntable(int frames) {
  const fs::path folder = output_folder() / "screenshots";
  const std::string stem = "morphotex-" + timestamp() + "-turntable";
  const CameraController before = camera_;
  const bool was_global = display_.global_view;
  const int width = int(view_rect_.z) * display_.screenshot_scale, height = int(view_rect_.w) * display_.screenshot_scale;
  try {
    fs::create_directories(folder);
    start_turntable(frames, float(width) / float(std::max(1, height)));
    for (int k = 0; k < frames; ++k) {
      char suffix[16];
      std::snprintf(suffix, sizeof suffix, "_%03d.png", k);
      if (k > 0) camera_.turn(float(2 * std::numbers::pi / frames));
      save_screenshot((folder / (stem + suffix)).string(), width, height, display_.screenshot_transparent);
    }
    say("saved " + std::to_string(frames) + " turntable frames: " + (folder / (stem + "_000.png")).string() + " ...");
  } catch (const std::exception& e) {
    say("turntable failed: " + describe(e));
  }
  camera_ = before;
  display_.global_view = was_global;
}

void Viewer::handle_view_input() {
  ImGuiIO& io = ImGui::GetIO();
  const bool over_view = io.MousePos.x >= view_rect_.x && io.MousePos.x < view_rect_.x + view_rect_.z &&
                         io.MousePos.y >= view_rect_.y && io.MousePos.y < view_rect_.y + view_rect_.w;
  if (io.WantCaptureMouse && !view_dragging_) return;
  if (over_view && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    press_ = io.MousePos;
    view_dragging_ = true;
    mesh_drag_ = -1;
    if (display_.show_markers) {
      const auto& features = editor_.features();
      for (std::size_t j = 0; j < features.size(); ++j)
        if (auto s = to_screen(feature_position(features[j])); s && marker_in_front(j))
          if (std::hypot(s->x - io.MousePos.x, s->y - io.MousePos.y) < 8) mesh_drag_ = static_cast<int>(j);
      if (mesh_drag_ >= 0) {
        selected_ = mesh_drag_;
        drag_before_ = features;
      }
    }
  }
  if (over_view && (ImGui::IsMouseClicked(ImGuiMouseButton_Right) || ImGui::IsMouseClicked(ImGuiMouseButton_Middle)))
    view_dragging_ = true;
  if (view_dragging_) {
    if (mesh_drag_ >= 0 && ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      if (auto hit = pick_at(io.MousePos)) {
        auto moved = editor_.features();
        moved[mesh_drag_].vertex.reset();
        moved[mesh_drag_].face = hit->face;
        moved[mesh_drag_].bary = hit->bary;
        editor_.preview(moved);
      }
    } else if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      if (io.MouseDelta.x != 0 || io.MouseDelta.y != 0) {
        leave_global_view();
        user_moved_view_ = true;
        camera_.orbit(io.MouseDelta.x, io.MouseDelta.y);
      }
    } else if (ImGui::IsMouseDown(ImGuiMouseButton_Right) || ImGui::IsMouseDown(ImGuiMouseButton_Middle)) {
      leave_global_view();
      camera_.pan(io.MouseDelta.x, io.MouseDelta.y, view_rect_.w);
    }
  }
  if (ImGui::IsMouseReleased(ImGuiMouseButton_Left) && view_dragging_) {
    const bool click = std::hypot(io.MousePos.x - press_.x, io.MousePos.y - press_.y) < 3;
    if (mesh_drag_ >= 0) {
      if (!click) {
        editor_.commit_drag(drag_before_);
        restart(false);
      }
    } else if (click) {
      if (auto hit = pick_at(io.MousePos)) {
        begin_pair(*hit);
      } else {
        say(pending_ ? "no surface there: the picked point is kept, click the photo (Esc cancels)"
                            : "no surface there: click on the mesh, then on the photo");
      }
    }
    mesh_drag_ = -1;
  }
  if (!ImGui::IsMouseDown(ImGuiMouseButton_Left) && !ImGui::IsMouseDown(ImGuiMouseButton_Right) &&
      !ImGui::IsMouseDown(ImGuiMouseButton_Middle))
    view_dragging_ = false;
  if (over_view && !io.WantCaptureMouse && io.MouseWheel != 0) {
    leave_global_view();
    camera_.zoom(io.MouseWheel);
  }
}

void Viewer::handle_shortcuts() {
  ImGuiIO& io = ImGui::GetIO();
  auto keys = std::move(keys_);
  keys_.clear();
  if (io.WantTextInput || dialog_) return; // typing, or a file dialog is open
  for (const auto& [key, mods] : keys) {
    const bool ctrl = mods & GLFW_MOD_CONTROL, shift = mods & GLFW_MOD_SHIFT;
    if (ctrl && key == GLFW_KEY_Z) {
      undo(shift);
    } else if (ctrl && key == GLFW_KEY_Y) {
      undo(true);
    } else if (ctrl && shift && key == GLFW_KEY_S) {
      ask_file(FilePurpose::SaveAs);
    } else if (ctrl && key == GLFW_KEY_S) {
      save_scene();
    } else if (ctrl && key == GLFW_KEY_N) {
      ask_file(FilePurpose::NewSceneMesh);
    } else if (ctrl && key == GLFW_KEY_O) {
      ask_file(FilePurpose::Open);
    } else if (ctrl && key == GLFW_KEY_Q) {
      glfwSetWindowShouldClose(window_, GLFW_TRUE); // the quit dialog asks first when edits are unsaved
    } else if (key == GLFW_KEY_F12 && shift) {
      save_turntable(36);
    } else if (key == GLFW_KEY_F12) {
      screenshot();
    } else if (key == GLFW_KEY_F1) {
      show_help_ = !show_help_;
    } else if (!ctrl && key == GLFW_KEY_R) {
      reset_view();
    } else if (!ctrl && key == GLFW_KEY_G) {
      display_.global_view = !display_.global_view;
    } else if (photo_panel_.handle_key(*this, key)) {
      // the subject outline tool's Enter, Backspace or Esc
    } else if (key == GLFW_KEY_ESCAPE) {
      if (pending_) {
        end_pair();
        say("pair cancelled");
      }
    } else if ((key == GLFW_KEY_DELETE || key == GLFW_KEY_BACKSPACE) && selected_ >= 0) {
      editor_.remove(selected_);
      selected_ = -1;
      restart(false);
    }
  }
}

void Viewer::draw_overlays() {
  // Behind every ImGui window (the help, the tooltips), over the 3D view drawn before them.
  ImDrawList* draw = ImGui::GetBackgroundDrawList();
  draw->PushClipRect(ImVec2(view_rect_.x, view_rect_.y), ImVec2(view_rect_.x + view_rect_.z, view_rect_.y + view_rect_.w));
  if (display_.global_view && snapshot_ && display_.onion_opacity > 0) {
    // The photo over the view, in the same frame as the 3D projection.
    const PhotoFrame f = photo_frame(view_rect_.z, view_rect_.w);
    const float sx = view_rect_.z / float(f.x1 - f.x0), sy = view_rect_.w / float(f.y1 - f.y0);
    const ImVec2 a(view_rect_.x + float(-f.x0) * sx, view_rect_.y + float(-f.y0) * sy);
    const float w = active_photo().image.width * sx, h = active_photo().image.height * sy;
    draw->AddImage(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(view_->photo_texture())), a,
                   ImVec2(a.x + w, a.y + h), ImVec2(0, 0), ImVec2(1, 1),
                   IM_COL32(255, 255, 255, int(display_.onion_opacity * 255)));
  }
  if (display_.show_markers) {
    const auto& features = editor_.features();
    for (std::size_t j = 0; j < features.size(); ++j)
      if (auto s = to_screen(feature_position(features[j]))) {
        // Behind the surface: a faint ring, so that the far side does not read as the near one.
        const bool sel = static_cast<int>(j) == selected_, front = marker_in_front(j);
        const ImU32 colour = sel ? IM_COL32(255, 80, 80, 255) : IM_COL32(40, 220, 255, 255);
        if (front) draw->AddCircleFilled(*s, sel ? 6.0f : 4.5f, colour);
        else draw->AddCircle(*s, sel ? 5.0f : 3.5f, (colour & 0x00ffffffu) | (90u << 24), 0, 1.0f);
        char number[24];
        std::snprintf(number, sizeof number, "%zu", j);
        draw->AddText(ImVec2(s->x + 6, s->y - 8), front ? IM_COL32(255, 255, 255, 230) : IM_COL32(255, 255, 255, 70), number);
      }
    if (pending_) {
      const auto face = scene_.mesh.F.row(pending_->face);
      const Eigen::MatrixXd& V = shape();
      const Eigen::Vector3d p = pending_->bary(0) * V.row(face(0)).transpose() +
                                pending_->bary(1) * V.row(face(1)).transpose() +
                                pending_->bary(2) * V.row(face(2)).transpose();
      if (auto s = to_screen(p)) draw->AddCircle(*s, 8.0f, IM_COL32(255, 255, 0, 255), 0, 2.5f);
    }
  }
  if (display_.show_frustum && snapshot_ && !display_.global_view) draw_frustum(draw);
  if (display_.show_symmetry && scene_.symmetry) draw_symmetry_plane(draw);
  if (display_.draw.stretch) draw_stretch_legend(draw);
  if (loading()) {
    // Over the scene still shown: what is being read, with a turning arc.
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - loading_since_).count();
    const std::string text = "Loading " + fs::path(loading_what_).filename().string() + "...";
    const ImVec2 size = ImGui::CalcTextSize(text.c_str());
    const ImVec2 c(view_rect_.x + view_rect_.z / 2, view_rect_.y + view_rect_.w / 2);
    draw->AddRectFilled(ImVec2(c.x - size.x / 2 - 40, c.y - 22), ImVec2(c.x + size.x / 2 + 16, c.y + 22),
                        IM_COL32(20, 20, 24, 220), 6.0f);
    const float a = static_cast<float>(seconds * 4.0);
    draw->PathArcTo(ImVec2(c.x - size.x / 2 - 20, c.y), 9.0f, a, a + 4.2f, 24);
    draw->PathStroke(IM_COL32(90, 200, 255, 255), 0, 2.5f);
    draw->AddText(ImVec2(c.x - size.x / 2, c.y - size.y / 2), IM_COL32(235, 235, 235, 255), text.c_str());
  }
  draw->PopClipRect();
}

void Viewer::draw_stretch_legend(ImDrawList* draw) {
  // The shader's scale: t = log2 of a face's linear scale on the photo over
  // the global camera's (half log2 of the area ratio), blue at 1/2 or less, red at 2 or more.
  const float w = 180, h = 12, pad = 12;
  const ImVec2 a(view_rect_.x + pad, view_rect_.y + view_rect_.w - pad - h - 18);
  const ImU32 blue = IM_COL32(38, 89, 242, 255), white = IM_COL32(255, 255, 255, 255), red = IM_COL32(230, 38, 26, 255);
  draw->AddRectFilled(ImVec2(a.x - 6, a.y - 20), ImVec2(a.x + w + 6, a.y + h + 20), IM_COL32(20, 20, 24, 200), 4.0f);
  draw->AddRectFilledMultiColor(a, ImVec2(a.x + w / 2, a.y + h), blue, white, white, blue);
  draw->AddRectFilledMultiColor(ImVec2(a.x + w / 2, a.y), ImVec2(a.x + w, a.y + h), white, red, red, white);
  draw->AddText(ImVec2(a.x, a.y - 17), IM_COL32(230, 230, 230, 255), "photo scale / global camera's");
  draw->AddText(ImVec2(a.x - 2, a.y + h + 2), IM_COL32(230, 230, 230, 255), "1/2");
  draw->AddText(ImVec2(a.x + w / 2 - 4, a.y + h + 2), IM_COL32(230, 230, 230, 255), "1");
  draw->AddText(ImVec2(a.x + w - 14, a.y + h + 2), IM_COL32(230, 230, 230, 255), "x2");
}

void Viewer::draw_frustum(ImDrawList* draw) {
  // An affine camera's frustum is a box: the photo's rectangle swept along the viewing direction.
  const core::AffineCamera& cam = snapshot_->global_camera_of(active_photo_index());
  const Eigen::Vector3d d = cam.view_direction();
  const Eigen::MatrixXd& V = shape();
  const Eigen::VectorXd depth = V * d;
  const Eigen::Vector3d centre = V.colwise().mean().transpose();
  Eigen::Matrix3d A;
  A.row(0) = cam.M.row(0);
  A.row(1) = cam.M.row(1);
  A.row(2) = d.transpose();
  const Eigen::Matrix3d inv = A.inverse();
  auto corner = [&](double x, double y, double z) {
    return Eigen::Vector3d(inv * Eigen::Vector3d(x - cam.c(0), y - cam.c(1), z));
  };
  const double lo = depth.minCoeff() - 0.2 * (depth.maxCoeff() - depth.minCoeff()), hi = depth.maxCoeff();
  (void)centre;
  const double W = active_photo().image.width, H = active_photo().image.height;
  const Eigen::Vector3d c[8] = {corner(0, 0, lo), corner(W, 0, lo), corner(W, H, lo), corner(0, H, lo),
                                corner(0, 0, hi), corner(W, 0, hi), corner(W, H, hi), corner(0, H, hi)};
  const int edges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (const auto& e : edges) {
    auto a = to_screen(c[e[0]]), b = to_screen(c[e[1]]);
    if (a && b) draw->AddLine(*a, *b, IM_COL32(255, 210, 80, 200), e[0] < 4 && e[1] < 4 ? 2.0f : 1.0f);
  }
}

void Viewer::draw_symmetry_plane(ImDrawList* draw) {
  // The polygon where n . x = d cuts the input mesh's bounding box: the
  // plane's crossings of the box's 12 edges, in order about their centre.
  const core::SymmetryPlane& plane = scene_.symmetry->symmetry.plane;
  const Eigen::MatrixXd& V = scene_.mesh.V;
  if (V.rows() == 0) return;
  const Eigen::Vector3d lo = V.colwise().minCoeff().transpose(), hi = V.colwise().maxCoeff().transpose();
  const auto corner = [&](int i) {
    return Eigen::Vector3d(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  };
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 8; ++i)
    for (int bit = 1; bit < 8; bit <<= 1) {
      if (i & bit) continue; // each edge once, from its lower corner
      const Eigen::Vector3d a = corner(i), b = corner(i | bit);
      const double fa = plane.normal.dot(a) - plane.offset, fb = plane.normal.dot(b) - plane.offset;
      if ((fa < 0) == (fb < 0) || fa == fb) continue;
      points.push_back(a + fa / (fa - fb) * (b - a));
    }
  if (points.size() < 3) return;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : points) centre += p / static_cast<double>(points.size());
  const Eigen::Vector3d u = (points[0] - centre).normalized(), w = plane.normal.cross(u);
  std::sort(points.begin(), points.end(), [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2((a - centre).dot(w), (a - centre).dot(u)) < std::atan2((b - centre).dot(w), (b - centre).dot(u));
  });
  std::vector<ImVec2> screen;
  for (const auto& p : points) {
    const auto s = to_screen(p);
    if (!s) return; // behind the eye: not drawn rather than drawn wrong
    screen.push_back(*s);
  }
  // Faint: it is drawn over the model, which shows through it.
  draw->AddConvexPolyFilled(screen.data(), static_cast<int>(screen.size()), IM_COL32(90, 200, 255, 22));
  draw->AddPolyline(screen.data(), static_cast<int>(screen.size()), IM_COL32(90, 200, 255, 160), ImDrawFlags_Closed, 1.5f);

  // Where it cuts the mesh, found once per plane on the mesh as loaded, drawn on the shape shown.
  const bool same = plane_cut_of_ && plane_cut_of_->normal == plane.normal && plane_cut_of_->offset == plane.offset;
  if (!same) {
    plane_cut_.clear();
    const Eigen::MatrixXi& F = scene_.mesh.F;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      std::array<PlaneCut, 2> cut{};
      int found = 0;
      for (int k = 0; k < 3 && found < 2; ++k) {
        const int a = F(f, k), b = F(f, (k + 1) % 3);
        const double fa = plane.normal.dot(V.row(a).transpose()) - plane.offset;
        const double fb = plane.normal.dot(V.row(b).transpose()) - plane.offset;
        if ((fa < 0) == (fb < 0) || fa == fb) continue;
        cut[static_cast<std::size_t>(found++)] = {a, b, fa / (fa - fb)};
      }
      if (found == 2) plane_cut_.push_back(cut);
    }
    plane_cut_of_ = plane;
  }
  const Eigen::MatrixXd& shown = shape();
  if (shown.rows() != V.rows()) return;
  const auto at = [&](const PlaneCut& c) {
    return Eigen::Vector3d((1 - c.t) * shown.row(c.a) + c.t * shown.row(c.b));
  };
  for (const auto& [p, q] : plane_cut_) {
    const auto sp = to_screen(at(p)), sq = to_screen(at(q));
    if (sp && sq) draw->AddLine(*sp, *sq, IM_COL32(120, 220, 255, 255), 2.0f);
  }
}

void Viewer::set_scripted_view(const std::string& view, double orbit_degrees, std::optional<double> elevation_degrees,
                               float aspect) {
  camera_.reset(shape());
  display_.global_view = view == "global" && snapshot_;
  if (view == "side") camera_.set_yaw_pitch(float(std::numbers::pi / 2), 0.0f);
  if (view == "back") camera_.set_yaw_pitch(float(std::numbers::pi), 0.0f);
  if (orbit_degrees != 0 || elevation_degrees) {
    // Leave the photo's view for the orbit camera looking the same way, then turn.
    if (display_.global_view) camera_.look_along(snapshot_->global_camera_of(active_photo_index()).view_direction());
    display_.global_view = false;
    camera_.turn(static_cast<float>(orbit_degrees * std::numbers::pi / 180.0));
    if (elevation_degrees) camera_.set_pitch(static_cast<float>(*elevation_degrees * std::numbers::pi / 180.0));
  }
  if (!display_.global_view) camera_.frame(shape(), aspect);
}

void Viewer::start_turntable(int frames, float aspect) {
  // The first frame is the view asked for; from the photo's view, the orbit camera looking the same way.
  if (display_.global_view && snapshot_) camera_.look_along(snapshot_->global_camera_of(active_photo_index()).view_direction());
  display_.global_view = false;
  camera_.frame_turntable(shape(), aspect, frames);
}

} // namespace morphotex::app
