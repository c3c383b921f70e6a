#include "render/mesh_view.h"

#include "render/embedded_shaders.h"

#include <algorithm>
#include <limits>

namespace morphotex::render {

namespace {

template <typename T>
void upload(GLenum target, unsigned buffer, const std::vector<T>& data) {
  glBindBuffer(target, buffer);
  glBufferData(target, static_cast<GLsizeiptr>(data.size() * sizeof(T)), data.data(), GL_DYNAMIC_DRAW);
}

} // namespace

MeshView::MeshView()
    : program_(std::make_unique<GlProgram>(
          shaders::mesh_vert, shaders::mesh_frag,
          std::vector<std::string>{"u_model_view", "u_projection", "u_photo_size", "u_photo", "u_face_textured",
                                   "u_face_stretch", "u_mode", "u_untextured_colour", "u_flat_colour", "u_outside",
                                   "u_outline_band", "u_fill", "u_tint", "u_tint_amount", "u_gain", "u_offset",
                                   "u_photo_view", "u_fragment_edges", "u_cos_grazing", "u_photo_depth_map",
                                   "u_has_depth_map", "u_depth_tolerance"},
          std::vector<GlProgram::Attribute>{
              {"a_position", 0}, {"a_normal", 1}, {"a_camera_row0", 2}, {"a_camera_row1", 3}, {"a_fill", 4}})) {
  glGenVertexArrays(1, &vao_);
  unsigned buffers[7];
  glGenBuffers(7, buffers);
  positions_ = buffers[0];
  normals_ = buffers[1];
  cameras_ = buffers[2];
  indices_ = buffers[3];
  textured_buffer_ = buffers[4];
  stretch_buffer_ = buffers[5];
  glDeleteBuffers(1, &buffers[6]);
  unsigned textures[4];
  glGenTextures(4, textures);
  textured_texture_ = textures[0];
  stretch_texture_ = textures[1];
  photo_ = textures[2];
  outside_ = textures[3];
  set_subject_distance(0, 0, {}); // none until a photo with a silhouette comes

  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, positions_);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindBuffer(GL_ARRAY_BUFFER, normals_);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindBuffer(GL_ARRAY_BUFFER, cameras_);
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, 8 * sizeof(float), nullptr);
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 8 * sizeof(float), reinterpret_cast<void*>(4 * sizeof(float)));
  glGenBuffers(1, &fill_);
  glBindBuffer(GL_ARRAY_BUFFER, fill_);
  glVertexAttribPointer(4, 4, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, indices_);
  glBindVertexArray(0);
}

void MeshView::set_fill(const std::vector<float>& rgba) {
  has_fill_ = !rgba.empty();
  glBindVertexArray(vao_);
  if (has_fill_) {
    glBindBuffer(GL_ARRAY_BUFFER, fill_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(rgba.size() * sizeof(float)), rgba.data(), GL_STREAM_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glEnableVertexAttribArray(4);
  } else {
    glDisableVertexAttribArray(4);
  }
  glBindVertexArray(0);
}

MeshView::~MeshView() {
  set_other_photo_count(0);
  release(front_depth_);
  glDeleteBuffers(1, &fill_);
  unsigned buffers[] = {positions_, normals_, cameras_, indices_, textured_buffer_, stretch_buffer_};
  glDeleteBuffers(6, buffers);
  unsigned textures[] = {textured_texture_, stretch_texture_, photo_, outside_};
  glDeleteTextures(4, textures);
  if (photo_as_loaded_) glDeleteTextures(1, &photo_as_loaded_);
  glDeleteVertexArrays(1, &vao_);
}

void MeshView::set_faces(const Eigen::MatrixXi& F) {
  std::vector<unsigned> indices(F.size());
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) indices[3 * f + k] = static_cast<unsigned>(F(f, k));
  glBindVertexArray(vao_);
  upload(GL_ELEMENT_ARRAY_BUFFER, indices_, indices);
  glBindVertexArray(0);
  index_count_ = static_cast<int>(indices.size());
}

void MeshView::set_shape(SharedArray<float> positions, SharedArray<float> normals, SharedArray<float> cameras,
                         SharedArray<std::uint8_t> textured, SharedArray<float> stretch) {
  last_uploads_ = {};
  auto send = [this](GLenum target, unsigned buffer, auto& sent, auto& array) {
    if (!array || array == sent) return false;
    const auto bytes = static_cast<GLsizeiptr>(array->size() * sizeof(array->front()));
    glBindBuffer(target, buffer);
    // Orphaned first: the driver gives fresh storage instead of waiting for draws that read the old.
    glBufferData(target, bytes, nullptr, GL_STREAM_DRAW);
    glBufferSubData(target, 0, bytes, array->data());
    sent = std::move(array);
    ++last_uploads_.arrays;
    last_uploads_.bytes += static_cast<std::size_t>(bytes);
    return true;
  };
  if (send(GL_ARRAY_BUFFER, positions_, positions_sent_, positions)) {
    // A new shape: every photo's depth map is drawn again before it is read.
    front_depth_.stale = true;
    for (OtherPhoto& o : others_) o.depth.stale = true;
  }
  send(GL_ARRAY_BUFFER, normals_, normals_sent_, normals);
  send(GL_ARRAY_BUFFER, cameras_, cameras_sent_, cameras);
  // A texture buffer's view is bound to the buffer object, which orphaning keeps.
  if (send(GL_TEXTURE_BUFFER, textured_buffer_, textured_sent_, textured)) {
    glBindTexture(GL_TEXTURE_BUFFER, textured_texture_);
    glTexBuffer(GL_TEXTURE_BUFFER, GL_R8UI, textured_buffer_);
  }
  if (send(GL_TEXTURE_BUFFER, stretch_buffer_, stretch_sent_, stretch)) {
    glBindTexture(GL_TEXTURE_BUFFER, stretch_texture_);
    glTexBuffer(GL_TEXTURE_BUFFER, GL_R32F, stretch_buffer_);
  }
  glBindTexture(GL_TEXTURE_BUFFER, 0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glBindBuffer(GL_TEXTURE_BUFFER, 0);
}

namespace {

void upload_distance(unsigned texture, int width, int height, const std::vector<float>& distance);

void upload_rgba(unsigned texture, int width, int height, const std::vector<std::uint8_t>& rgba) {
  glBindTexture(GL_TEXTURE_2D, texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, 0);
}

} // namespace

void MeshView::set_photo(int width, int height, const std::vector<std::uint8_t>& rgba) {
  upload_rgba(photo_, width, height, rgba);
  photo_size_ = glm::vec2(width, height);
}

void MeshView::set_photo_as_loaded(int width, int height, const std::vector<std::uint8_t>& rgba) {
  if (!photo_as_loaded_) glGenTextures(1, &photo_as_loaded_);
  upload_rgba(photo_as_loaded_, width, height, rgba);
}

void MeshView::set_subject_distance(int width, int height, const std::vector<float>& distance) {
  const bool given = width > 0 && height > 0 && distance.size() == static_cast<std::size_t>(width) * height;
  upload_distance(outside_, given ? width : 0, given ? height : 0, distance);
  outline_band_ = given ? kOutlineBand : 0.0f;
}

namespace {

void upload_distance(unsigned texture, int width, int height, const std::vector<float>& distance) {
  const bool given = width > 0 && height > 0;
  const float none = 0.0f;
  glBindTexture(GL_TEXTURE_2D, texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, given ? width : 1, given ? height : 1, 0, GL_RED, GL_FLOAT,
               given ? distance.data() : &none);
  // Linear between pixel centres: the outline is a smooth curve, not the pixel grid.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, 0);
}

} // namespace

void MeshView::set_other_photo_count(int count) {
  while (static_cast<int>(others_.size()) > count) {
    OtherPhoto& o = others_.back();
    unsigned buffers[] = {o.cameras, o.textured_buffer};
    glDeleteBuffers(2, buffers);
    unsigned textures[] = {o.textured_texture, o.photo, o.outside};
    glDeleteTextures(3, textures);
    release(o.depth);
    others_.pop_back();
  }
  while (static_cast<int>(others_.size()) < count) {
    OtherPhoto& o = others_.emplace_back();
    unsigned buffers[2], textures[3];
    glGenBuffers(2, buffers);
    glGenTextures(3, textures);
    o.cameras = buffers[0];
    o.textured_buffer = buffers[1];
    o.textured_texture = textures[0];
    o.photo = textures[1];
    o.outside = textures[2];
  }
}

void MeshView::set_other_photo(int i, int width, int height, const std::vector<std::uint8_t>& rgba,
                               const std::vector<float>& subject_distance) {
  OtherPhoto& o = others_.at(static_cast<std::size_t>(i));
  upload_rgba(o.photo, width, height, rgba);
  o.size = glm::vec2(width, height);
  const bool given = width > 0 && height > 0 && subject_distance.size() == static_cast<std::size_t>(width) * height;
  upload_distance(o.outside, given ? width : 0, given ? height : 0, subject_distance);
  o.outline_band = given ? kOutlineBand : 0.0f;
}

void MeshView::set_other_photo_shape(int i, SharedArray<float> cameras, SharedArray<std::uint8_t> textured) {
  OtherPhoto& o = others_.at(static_cast<std::size_t>(i));
  if (cameras && cameras != o.cameras_sent) {
    glBindBuffer(GL_ARRAY_BUFFER, o.cameras);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(cameras->size() * sizeof(float)), cameras->data(), GL_STREAM_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    o.cameras_sent = std::move(cameras);
  }
  if (textured && textured != o.textured_sent) {
    glBindBuffer(GL_TEXTURE_BUFFER, o.textured_buffer);
    glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(textured->size()), textured->data(), GL_STREAM_DRAW);
    glBindTexture(GL_TEXTURE_BUFFER, o.textured_texture);
    glTexBuffer(GL_TEXTURE_BUFFER, GL_R8UI, o.textured_buffer);
    glBindTexture(GL_TEXTURE_BUFFER, 0);
    glBindBuffer(GL_TEXTURE_BUFFER, 0);
    o.textured_sent = std::move(textured);
  }
}

void MeshView::release(PhotoDepth& depth) {
  if (depth.framebuffer) glDeleteFramebuffers(1, &depth.framebuffer);
  if (depth.texture) glDeleteTextures(1, &depth.texture);
  depth.framebuffer = depth.texture = 0;
}

void MeshView::set_photo_camera(int pass, const std::array<float, 8>& packed, int width, int height,
                                float cos_grazing, float depth_tolerance) {
  PhotoDepth& depth = pass == 0 ? front_depth_ : others_.at(static_cast<std::size_t>(pass - 1)).depth;
  const bool given = width > 0 && height > 0;
  const glm::vec2 size(std::max(width, 1), std::max(height, 1));
  // Drawn again only for a new camera (a new shape marks it too, in set_shape).
  if (given != depth.given || packed != depth.camera || size != depth.size || depth_tolerance != depth.tolerance)
    depth.stale = true;
  depth.given = given;
  depth.camera = packed;
  depth.size = size;
  depth.cos_grazing = cos_grazing;
  depth.tolerance = depth_tolerance;
}

void MeshView::use_depth(const PhotoDepth& depth, bool on) const {
  program_->use();
  const bool drawn = on && depth.given && positions_sent_ && !positions_sent_->empty();
  if (drawn && depth.stale) {
    // The camera's depth runs along its viewing direction, over the shape's extent.
    const glm::vec3 row0(depth.camera[0], depth.camera[1], depth.camera[2]);
    const glm::vec3 row1(depth.camera[4], depth.camera[5], depth.camera[6]);
    glm::vec3 view = glm::cross(row0, row1);
    view = glm::length(view) > 0 ? glm::normalize(view) : glm::vec3(0, 0, 1);
    float near = std::numeric_limits<float>::infinity(), far = -near;
    const std::vector<float>& p = *positions_sent_;
    for (std::size_t i = 0; i + 2 < p.size(); i += 3) {
      const float z = view.x * p[i] + view.y * p[i + 1] + view.z * p[i + 2];
      near = std::min(near, z), far = std::max(far, z);
    }
    const float pad = std::max(1e-6f, 0.01f * (far - near)), range = far - near + 2 * pad;
    near -= pad;
    // Rows: pixel x over the width to [-1, 1], y over the height to [1, -1]
    // (the photo's rows top first), depth over the range to [-1, 1].
    glm::mat4 clip(0.0f);
    const float sx = 2.0f / depth.size.x, sy = -2.0f / depth.size.y, sz = 2.0f / range;
    for (int c = 0; c < 3; ++c) {
      clip[c][0] = sx * row0[c];
      clip[c][1] = sy * row1[c];
      clip[c][2] = sz * view[c];
    }
    clip[3] = glm::vec4(sx * depth.camera[3] - 1.0f, sy * depth.camera[7] + 1.0f, -sz * near - 1.0f, 1.0f);
    depth.clip = clip;
    depth.clip_tolerance = depth.tolerance / range;
    // The map at the photo's aspect, kDepthMapSide on its long side: finer
    // than a small photo's pixels, so that a hidden part's edge is no pixel staircase.
    const float zoom = static_cast<float>(kDepthMapSide) / std::max(depth.size.x, depth.size.y);
    const int w = std::max(1, static_cast<int>(depth.size.x * zoom)), h = std::max(1, static_cast<int>(depth.size.y * zoom));
    if (!depth.texture) {
      glGenTextures(1, &depth.texture);
      glGenFramebuffers(1, &depth.framebuffer);
    }
    GLint active_unit = GL_TEXTURE0;
    glGetIntegerv(GL_ACTIVE_TEXTURE, &active_unit);
    glActiveTexture(GL_TEXTURE4); // the depth map's own unit: the caller's bindings stay
    glBindTexture(GL_TEXTURE_2D, depth.texture);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, w, h, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_NONE);
    glBindTexture(GL_TEXTURE_2D, 0);
    // Drawn into its own framebuffer; the caller's framebuffer, viewport and masks come back.
    GLint draw_fb = 0, read_fb = 0, viewport[4];
    GLboolean colour_mask[4], depth_mask = GL_TRUE;
    GLint depth_func = GL_LESS;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw_fb);
    glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read_fb);
    glGetIntegerv(GL_VIEWPORT, viewport);
    glGetBooleanv(GL_COLOR_WRITEMASK, colour_mask);
    glGetBooleanv(GL_DEPTH_WRITEMASK, &depth_mask);
    glGetIntegerv(GL_DEPTH_FUNC, &depth_func);
    const GLboolean depth_test = glIsEnabled(GL_DEPTH_TEST), cull = glIsEnabled(GL_CULL_FACE),
                    scissor = glIsEnabled(GL_SCISSOR_TEST), offset = glIsEnabled(GL_POLYGON_OFFSET_FILL);
    GLint polygon_mode[2] = {GL_FILL, GL_FILL};
    glGetIntegerv(GL_POLYGON_MODE, polygon_mode);
    GLint vertex_array = 0;
    glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &vertex_array);
    glBindFramebuffer(GL_FRAMEBUFFER, depth.framebuffer);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth.texture, 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    glViewport(0, 0, w, h);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDepthMask(GL_TRUE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_POLYGON_OFFSET_FILL);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    glClear(GL_DEPTH_BUFFER_BIT);
    // Every sampler on its own unit (two kinds on one unit make the draw
    // fail), and none on the map being drawn.
    program_->set("u_photo", 0);
    program_->set("u_face_textured", 1);
    program_->set("u_face_stretch", 2);
    program_->set("u_outside", 3);
    program_->set("u_photo_depth_map", 4);
    glActiveTexture(GL_TEXTURE4);
    glBindTexture(GL_TEXTURE_2D, 0);
    glActiveTexture(GL_TEXTURE0);
    program_->set("u_model_view", clip);
    program_->set("u_projection", glm::mat4(1.0f));
    program_->set("u_mode", 2);
    glBindVertexArray(vao_);
    glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
    glBindVertexArray(0);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(draw_fb));
    glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(read_fb));
    glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
    glColorMask(colour_mask[0], colour_mask[1], colour_mask[2], colour_mask[3]);
    glDepthMask(depth_mask);
    glDepthFunc(static_cast<GLenum>(depth_func));
    if (!depth_test) glDisable(GL_DEPTH_TEST);
    if (cull) glEnable(GL_CULL_FACE);
    if (scissor) glEnable(GL_SCISSOR_TEST);
    if (offset) glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonMode(GL_FRONT_AND_BACK, static_cast<GLenum>(polygon_mode[0]));
    glActiveTexture(static_cast<GLenum>(active_unit));
    glBindVertexArray(static_cast<GLuint>(vertex_array));
    depth.stale = false;
  }
  program_->set("u_fragment_edges", on ? 1 : 0);
  program_->set("u_cos_grazing", depth.cos_grazing);
  program_->set("u_has_depth_map", drawn ? 1 : 0);
  program_->set("u_photo_view", depth.clip);
  program_->set("u_depth_tolerance", depth.clip_tolerance);
  glActiveTexture(GL_TEXTURE4);
  glBindTexture(GL_TEXTURE_2D, drawn ? depth.texture : 0);
  program_->set("u_photo_depth_map", 4);
  glActiveTexture(GL_TEXTURE0);
}

void MeshView::set_levels(std::size_t i) const {
  const bool given = i < levels_.size();
  program_->set("u_gain", given ? levels_[i].first : glm::vec3(1.0f));
  program_->set("u_offset", given ? levels_[i].second : glm::vec3(0.0f));
}

void MeshView::bind_cameras(unsigned buffer) const {
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, 8 * sizeof(float), nullptr);
  glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 8 * sizeof(float), reinterpret_cast<void*>(4 * sizeof(float)));
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

void MeshView::draw(const glm::mat4& model_view, const glm::mat4& projection, const DrawOptions& options) const {
  if (index_count_ == 0) return;
  // The photos' depth maps first: each is drawn with this program, before its uniforms are set for the view.
  const bool edges = options.fragment_edges && !options.stretch;
  for (const OtherPhoto& o : others_) use_depth(o.depth, edges);
  use_depth(front_depth_, edges);
  program_->set("u_model_view", model_view);
  program_->set("u_projection", projection);
  program_->set("u_photo_size", photo_size_);
  program_->set("u_untextured_colour", options.untextured_colour);
  program_->set("u_fill", options.fill && has_fill_ ? 1 : 0);
  const float tint_amount = options.photo_regions ? 0.55f : 0.0f;
  program_->set("u_tint_amount", tint_amount);
  program_->set("u_tint", tint(0));
  set_levels(0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, photo_);
  program_->set("u_photo", 0);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_BUFFER, textured_texture_);
  program_->set("u_face_textured", 1);
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_BUFFER, stretch_texture_);
  program_->set("u_face_stretch", 2);
  glActiveTexture(GL_TEXTURE3);
  glBindTexture(GL_TEXTURE_2D, outside_);
  program_->set("u_outside", 3);
  program_->set("u_outline_band", options.fragment_outline ? outline_band_ : 0.0f);
  glActiveTexture(GL_TEXTURE0);

  glBindVertexArray(vao_);
  glEnable(GL_DEPTH_TEST);
  program_->set("u_mode", options.stretch ? 1 : 0);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 1.0f);
  glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
  if (!options.stretch && !others_.empty()) {
    // Each further photo over the faces it textures, at the very depths of
    // the first pass (the same vertices through the same shader).
    GLint depth_func = GL_LESS;
    glGetIntegerv(GL_DEPTH_FUNC, &depth_func);
    glDepthFunc(GL_LEQUAL);
    program_->set("u_mode", 3);
    for (std::size_t i = 0; i < others_.size(); ++i) {
      const OtherPhoto& o = others_[i];
      if (!o.cameras_sent || !o.textured_sent) continue;
      program_->set("u_tint", tint(i + 1));
      set_levels(i + 1);
      bind_cameras(o.cameras);
      program_->set("u_photo_size", o.size);
      program_->set("u_outline_band", options.fragment_outline ? o.outline_band : 0.0f);
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, o.photo);
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_BUFFER, o.textured_texture);
      glActiveTexture(GL_TEXTURE3);
      glBindTexture(GL_TEXTURE_2D, o.outside);
      glActiveTexture(GL_TEXTURE0);
      use_depth(o.depth, edges);
      glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
    }
    // The front photo's state back, as the first pass had it.
    bind_cameras(cameras_);
    use_depth(front_depth_, edges);
    program_->set("u_tint", tint(0));
    set_levels(0);
    program_->set("u_photo_size", photo_size_);
    program_->set("u_outline_band", options.fragment_outline ? outline_band_ : 0.0f);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_BUFFER, textured_texture_);
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, outside_);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, photo_);
    glDepthFunc(static_cast<GLenum>(depth_func));
  }
  glDisable(GL_POLYGON_OFFSET_FILL);
  if (options.wireframe) {
    program_->set("u_mode", 2);
    program_->set("u_flat_colour", glm::vec3(0.08f, 0.08f, 0.1f));
    glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  }
  glBindVertexArray(0);
}

} // namespace morphotex::render
