#pragma once

#include "core/solver.h"
#include "io/fill_texture.h"
#include "io/image.h"
#include "io/texture_atlas.h"

#include <string>
#include <vector>

namespace morphotex::io {

/// Writes a binary glTF (.glb) of a result: the deformed vertices with
/// normals and one texture coordinate each (u = x / W, v = y / H: glTF's
/// origin is the image's top-left), the textured faces as one primitive whose
/// base-colour texture is the photo (embedded as PNG), the untextured faces as
/// a second, grey primitive. Atomic (temporary name, then renamed).
/// \throw IoError naming the file
void write_glb(const std::string& path, const Eigen::MatrixXi& F, const core::Snapshot& result, const Image& photo);

/// The same for a result of several photos (photos[k] is photo k, levelled)
/// or with a fill: everything on one atlas (bake_atlas of Snapshot::face_photo),
/// as the overload below writes it. One photo without a fill: the overload above.
void write_glb(const std::string& path, const Eigen::MatrixXi& F, const core::Snapshot& result,
               const std::vector<const Image*>& photos, const FillTexture* fill = nullptr);

/// A result on its atlas: a glTF vertex per mesh vertex and atlas coordinate,
/// a primitive per source (`photo0`, `photo1`, ... or `photo` for one,
/// `fill`, `untextured`), every textured one on the atlas, embedded as PNG.
void write_glb(const std::string& path, const Eigen::MatrixXi& F, const Eigen::MatrixXd& V, const TextureAtlas& atlas,
               int photo_count);

} // namespace morphotex::io
