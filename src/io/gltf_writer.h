#pragma once

#include "core/solver.h"
#include "io/fill_texture.h"
#include "io/image.h"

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

/// The same for a result of several photos (photos[k] is photo k): a primitive
/// per photo with the faces it textures (Snapshot::face_photo), each with
/// that photo's texture coordinates and embedded photo, then the filled faces
/// (with `fill`: their own corners on the fill's picture), then the untextured faces.
void write_glb(const std::string& path, const Eigen::MatrixXi& F, const core::Snapshot& result,
               const std::vector<const Image*>& photos, const FillTexture* fill = nullptr);

} // namespace morphotex::io
