#pragma once

#include "render/gl_program.h"

#include <Eigen/Core>
#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace morphotex::render {

struct DrawOptions {
  bool wireframe = false;
  bool stretch = false; ///< heat map of texture stretch instead of the photo
  /// The textured region ends where the photo's subject does, per fragment
  /// (see set_subject_distance), not at whole faces.
  bool fragment_outline = true;
  /// The textured region also ends per fragment where the photo stops seeing
  /// the surface (grazing, or hidden: set_photo_camera), not at whole faces.
  bool fragment_edges = true;
  glm::vec3 untextured_colour{0.62f, 0.62f, 0.66f};
  /// Faces no photo textures take the fill's colours (set_fill) where it has them.
  bool fill = true;
  /// Each textured face tinted with its photo's colour (set_photo_tints):
  /// which photo textures what, and the seams between them.
  bool photo_regions = false;
};

/// GPU copy of one mesh: faces once, then shapes, cameras and visibility per
/// snapshot; the photo as a texture. Only uploads and draws.
class MeshView {
public:
  MeshView();
  ~MeshView();
  MeshView(const MeshView&) = delete;
  MeshView& operator=(const MeshView&) = delete;

  /// #F by 3 faces.
  void set_faces(const Eigen::MatrixXi& F);
  template <typename T>
  using SharedArray = std::shared_ptr<const std::vector<T>>;
  /// #V x 3 positions, #V x 3 normals, #V x 8 packed cameras (row major), #F
  /// flags and log2 stretch (core::DrawArrays makes them from a snapshot). Uploads only the arrays that are not the ones it
  /// holds from the last call (it keeps them: an array it holds is never
  /// another's), each into fresh storage, so that no upload waits for a draw
  /// that still reads the old contents.
  void set_shape(SharedArray<float> positions, SharedArray<float> normals, SharedArray<float> cameras,
                 SharedArray<std::uint8_t> textured, SharedArray<float> stretch);
  /// What the last set_shape sent to the GPU.
  struct Uploads {
    int arrays = 0;
    std::size_t bytes = 0;
  };
  [[nodiscard]] Uploads last_uploads() const { return last_uploads_; }
  /// RGBA rows top to bottom.
  void set_photo(int width, int height, const std::vector<std::uint8_t>& rgba);
  [[nodiscard]] unsigned photo_texture() const { return photo_; }
  /// The photo before a scene's mask set its alpha (the photo panel shows
  /// it dimmed behind the subject); 0 until set.
  void set_photo_as_loaded(int width, int height, const std::vector<std::uint8_t>& rgba);
  [[nodiscard]] unsigned photo_as_loaded_texture() const { return photo_as_loaded_; }
  /// Per photo pixel, its distance in pixels to the photo's subject (0
  /// inside; width x height, rows top first), or nothing for a photo without
  /// a silhouette. A textured face's fragments fade to the untextured colour
  /// over kOutlineBand pixels past the subject's outline, so that the
  /// textured region follows the outline instead of the faces' saw-tooth.
  void set_subject_distance(int width, int height, const std::vector<float>& distance);
  static constexpr float kOutlineBand = 1.5f; ///< photo pixels

  /// Further photos, drawn over the one in front on the faces each textures
  /// (its own per-vertex cameras and face flags), so that the model wears
  /// every photo at once. Their faces should not be the front photo's.
  void set_other_photo_count(int count);
  [[nodiscard]] int other_photo_count() const { return static_cast<int>(others_.size()); }
  /// Photo i's picture (RGBA rows top first) and its subject's distance field
  /// (as set_subject_distance; empty for none).
  void set_other_photo(int i, int width, int height, const std::vector<std::uint8_t>& rgba,
                       const std::vector<float>& subject_distance);
  /// Photo i's #V x 8 packed cameras and #F flags (1: the face wears it).
  void set_other_photo_shape(int i, SharedArray<float> cameras, SharedArray<std::uint8_t> textured);

  /// The global camera of the front photo (pass 0) or of further photo
  /// pass - 1: its packed rows (m00 m01 m02 c0 m10 m11 m12 c1), the photo's
  /// size, the grazing angle's cosine and the depth within which a fragment
  /// counts as the nearest surface (the mesh's units). Its depth map is
  /// drawn, kDepthMapSide on its long side, at the next draw after this or a
  /// new shape. No camera (a size of 0): per-fragment edges see only the grazing angle.
  void set_photo_camera(int pass, const std::array<float, 8>& packed, int width, int height, float cos_grazing,
                        float depth_tolerance);
  static constexpr int kDepthMapSide = 1536;

  /// #V x 4 colours of the fill (core::fill_surface), alpha 1 where a vertex
  /// has one; empty: none (the untextured colour everywhere).
  void set_fill(const std::vector<float>& rgba);
  /// The tints of DrawOptions::photo_regions: the front photo's, then each further photo's.
  void set_photo_tints(std::vector<glm::vec3> tints) { tints_ = std::move(tints); }
  /// Colour levels (gain, offset) of the front photo, then each further photo's; none: as they are.
  void set_photo_levels(std::vector<std::pair<glm::vec3, glm::vec3>> levels) { levels_ = std::move(levels); }
  [[nodiscard]] bool has_fill() const { return has_fill_; }

  void draw(const glm::mat4& model_view, const glm::mat4& projection, const DrawOptions& options) const;

private:
  /// A photo's view for the per-fragment edges: its depth map and how the shader reads it.
  struct PhotoDepth {
    mutable unsigned framebuffer = 0, texture = 0; ///< made at its first draw
    std::array<float, 8> camera{};
    glm::vec2 size{1, 1};
    float cos_grazing = 0.17364818f; // 80 degrees
    float tolerance = 0;             ///< the mesh's units
    bool given = false;
    mutable bool stale = true;
    mutable glm::mat4 clip{1.0f};    ///< the camera as a clip transform, depth over the shape's extent
    mutable float clip_tolerance = 0;
  };
  PhotoDepth front_depth_;
  void release(PhotoDepth& depth);
  /// Draws `depth`'s map if it is stale, and sets the shader's uniforms for it.
  void use_depth(const PhotoDepth& depth, bool on) const;

  struct OtherPhoto {
    unsigned cameras = 0, textured_buffer = 0, textured_texture = 0, photo = 0, outside = 0;
    SharedArray<float> cameras_sent;
    SharedArray<std::uint8_t> textured_sent;
    glm::vec2 size{1, 1};
    float outline_band = 0;
    PhotoDepth depth;
  };
  std::vector<OtherPhoto> others_;
  void bind_cameras(unsigned buffer) const;

  std::unique_ptr<GlProgram> program_;
  unsigned vao_ = 0, positions_ = 0, normals_ = 0, cameras_ = 0, indices_ = 0;
  unsigned textured_buffer_ = 0, textured_texture_ = 0, stretch_buffer_ = 0, stretch_texture_ = 0;
  unsigned photo_ = 0, outside_ = 0, photo_as_loaded_ = 0;
  SharedArray<float> positions_sent_, normals_sent_, cameras_sent_, stretch_sent_;
  SharedArray<std::uint8_t> textured_sent_;
  Uploads last_uploads_;
  float outline_band_ = 0;
  unsigned fill_ = 0;
  bool has_fill_ = false;
  std::vector<glm::vec3> tints_;
  std::vector<std::pair<glm::vec3, glm::vec3>> levels_;
  void set_levels(std::size_t i) const;
  [[nodiscard]] glm::vec3 tint(std::size_t i) const { return i < tints_.size() ? tints_[i] : glm::vec3(1.0f); }
  int index_count_ = 0;
  glm::vec2 photo_size_{1, 1};
};

} // namespace morphotex::render
