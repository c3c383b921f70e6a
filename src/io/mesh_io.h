#pragma once

#include "core/mesh.h"

#include <string>

namespace morphotex::io {

/// Reads OFF, OBJ, PLY or STL through OpenMesh, keeping the file's vertex
/// order. Polygons are split into fans of triangles.
/// \throw IoError when the file is missing or unreadable
/// \throw InputError when the mesh is empty or not manifold (naming where)
[[nodiscard]] core::Mesh load_mesh(const std::string& path);

/// A path's extension, lower case (".off").
[[nodiscard]] std::string lower_extension(const std::string& path);

/// Whether load_mesh reads files of this extension (OFF, OBJ, PLY, STL; any case).
[[nodiscard]] bool is_mesh_path(const std::string& path);

/// Writes the mesh in the format of the file's extension through OpenMesh
/// (to a temporary name, then renamed).
/// \throw IoError naming the file
void save_mesh(const std::string& path, const core::Mesh& mesh);

} // namespace morphotex::io
