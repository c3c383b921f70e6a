#include "render/offscreen.h"

#include <epoxy/gl.h>

#include <cstring>
#include "core/error.h"

#include <stdexcept>

namespace morphotex::render {

namespace {

/// A framebuffer with a colour and (optionally) a depth renderbuffer.
void make_target(int width, int height, int samples, bool with_depth, unsigned& framebuffer, unsigned& colour,
                 unsigned* depth) {
  glGenFramebuffers(1, &framebuffer);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glGenRenderbuffers(1, &colour);
  glBindRenderbuffer(GL_RENDERBUFFER, colour);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
  if (with_depth) {
    glGenRenderbuffers(1, depth);
    glBindRenderbuffer(GL_RENDERBUFFER, *depth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, *depth);
  }
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (status != GL_FRAMEBUFFER_COMPLETE) throw GlError("off-screen framebuffer is incomplete");
}

} // namespace

OffscreenTarget::OffscreenTarget(int width, int height) : width_(width), height_(height) {
  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples_ = max_samples >= 4 ? 4 : 0;
  make_target(width, height, samples_, true, framebuffer_, colour_, &depth_);
  if (samples_ > 0) make_target(width, height, 0, false, resolved_framebuffer_, resolved_colour_, nullptr);
}

OffscreenTarget::~OffscreenTarget() {
  glDeleteRenderbuffers(1, &colour_);
  glDeleteRenderbuffers(1, &depth_);
  glDeleteFramebuffers(1, &framebuffer_);
  if (samples_ > 0) {
    glDeleteRenderbuffers(1, &resolved_colour_);
    glDeleteFramebuffers(1, &resolved_framebuffer_);
  }
}

void OffscreenTarget::bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  glViewport(0, 0, width_, height_);
}

std::vector<std::uint8_t> OffscreenTarget::read_rgba() const {
  std::vector<std::uint8_t> bottom_up(static_cast<std::size_t>(width_) * height_ * 4);
  if (samples_ > 0) {
    // Resolve the samples into the single-sampled copy, then read that.
    glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolved_framebuffer_);
    glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, samples_ > 0 ? resolved_framebuffer_ : framebuffer_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  std::vector<std::uint8_t> top_down(bottom_up.size());
  const std::size_t row = static_cast<std::size_t>(width_) * 4;
  for (int y = 0; y < height_; ++y)
    std::memcpy(&top_down[y * row], &bottom_up[(height_ - 1 - y) * row], row);
  return top_down;
}

} // namespace morphotex::render
