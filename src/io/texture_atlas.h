#pragma once

#include "io/fill_texture.h"
#include "io/image.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace morphotex::io {

/// Everything a result of several photos (or of a fill) wears, in one
/// picture: the faces that one photo textures are cut into charts (faces
/// joined by an edge), each chart the rectangle of its photo that its faces
/// cover, copied pixel for pixel with a margin of the photo around it; the
/// fill's picture is one more chart. Charts are packed with stb_rect_pack.
struct TextureAtlas {
  Image image;                       ///< RGBA, opaque
  std::vector<Eigen::Vector2d> uv;   ///< texture coordinates in [0, 1], u right, v down (the top-left is 0, 0)
  Eigen::MatrixXi corner;            ///< #F x 3: each corner's entry in `uv`, -1 on a face the atlas does not colour
  std::vector<int> source;           ///< #F: the photo the face wears (0, 1, ...), kFillSource, or kNoSource
  int charts = 0;
  double scale = 1;                  ///< atlas pixels per photo pixel: 1 unless shrunk to fit kMaxAtlasSide

  [[nodiscard]] bool empty() const { return uv.empty(); }
};

inline constexpr int kFillSource = -1; ///< TextureAtlas::source of a filled face
inline constexpr int kNoSource = -2;   ///< of a face that neither a photo nor the fill colours

/// Photo pixels kept around each chart: bilinear filtering and the first
/// mipmap levels read the photo's own continuation, never a neighbour chart.
inline constexpr int kAtlasMargin = 4;
/// The atlas's largest side: beyond it every chart is scaled down alike.
inline constexpr int kMaxAtlasSide = 8192;

/// A source's material in result.obj and result.glb: `photo` (one photo) or
/// `photo0`, `photo1`, ...; `fill`; `untextured` (kNoSource).
[[nodiscard]] std::string material_name(int source, int photo_count);

/// One photo as the atlas cuts it: its (levelled) picture and the vertices'
/// photo coordinates in pixels (the top-left pixel's centre at 0.5, 0.5).
struct AtlasPhoto {
  const Image* image = nullptr;
  const Eigen::MatrixXd* uv = nullptr;
};

/// \param face_photo #F: the photo each face wears, -1 for none
/// \param fill where given, the faces it bakes (FillTexture::slot) go on its picture
/// \param max_side the largest side allowed (tests make it small)
[[nodiscard]] TextureAtlas bake_atlas(const Eigen::MatrixXi& F, const std::vector<std::int8_t>& face_photo,
                                      const std::vector<AtlasPhoto>& photos, const FillTexture* fill,
                                      int max_side = kMaxAtlasSide);

} // namespace morphotex::io
