#pragma once

#include <cstdint>
#include <vector>

namespace morphotex::render {

/// An off-screen colour + depth target for screenshots at any size, drawn
/// with 4x multisampling where the driver has it (resolved when read).
class OffscreenTarget {
public:
  OffscreenTarget(int width, int height);
  ~OffscreenTarget();
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;

  /// Binds it for drawing and sets the viewport to all of it.
  void bind() const;
  /// RGBA rows top to bottom.
  [[nodiscard]] std::vector<std::uint8_t> read_rgba() const;
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }

private:
  int width_, height_;
  int samples_ = 0; ///< 0: no multisampling
  unsigned framebuffer_ = 0, colour_ = 0, depth_ = 0;
  unsigned resolved_framebuffer_ = 0, resolved_colour_ = 0; ///< single-sampled copy, with multisampling
};

} // namespace morphotex::render
