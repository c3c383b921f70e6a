#pragma once

#include <cstdint>
#include <vector>

namespace morphotex::render {

/// An off-screen colour + depth target for screenshots at any size.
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
  unsigned framebuffer_ = 0, colour_ = 0, depth_ = 0;
};

} // namespace morphotex::render
