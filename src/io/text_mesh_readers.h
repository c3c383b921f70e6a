#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace morphotex::io {

/// Vertices and polygons exactly as a file lists them (0-based indices).
struct PolygonSoup {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::vector<int>> faces;
};

/// Strict OFF reader (OFF, COFF, NOFF, STOFF and their combinations; colours,
/// normals and texture coordinates after the coordinates are skipped):
/// comments (`#` to the end of a line) and blank lines anywhere, counts on
/// the header line or the next, every number checked, exactly the declared
/// number of vertices and faces, and element counts checked against the
/// file's size before anything is reserved.
/// \throw InputError "PATH: line L: ..." for anything else
[[nodiscard]] PolygonSoup read_off(const std::string& path, std::string_view text);

/// Strict OBJ reader: `v` (x y z, optional w or colour), `f` (v, v/vt,
/// v/vt/vn, v//vn, negative indices relative), everything else (vt, vn, o, g,
/// s, usemtl, mtllib, comments, unknown statements) skipped. A `v` line whose
/// coordinates are not finite numbers is refused, never dropped.
/// \throw InputError "PATH: line L: ..."
[[nodiscard]] PolygonSoup read_obj(const std::string& path, std::string_view text);

/// Checks a PLY header's element counts against the file's size (before a
/// reader reserves them), and that an ASCII body has only finite numbers.
/// \throw InputError naming the file and the element
void check_ply(const std::string& path, std::string_view bytes);

/// Checks that a binary STL holds the triangles its header declares.
/// \throw InputError naming the file
void check_stl(const std::string& path, std::string_view bytes);

} // namespace morphotex::io
