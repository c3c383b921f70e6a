#include "io/mesh_io.h"

#include "core/error.h"
#include "io/atomic_output.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace morphotex::io {

namespace {

using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;

/// Records vertices and faces exactly as the file lists them. OpenMesh's own
/// importer silently duplicates vertices of faces it cannot add (non-manifold
/// input); the raw lists let us keep the file's vertex order and say where the
/// mesh is broken instead.
class RawImporter : public OpenMesh::IO::ImporterT<PolyMesh> {
public:
  explicit RawImporter(PolyMesh& mesh) : ImporterT<PolyMesh>(mesh) {}

  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3f& p) override {
    points.emplace_back(p[0], p[1], p[2]);
    return ImporterT<PolyMesh>::add_vertex(p);
  }
  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3d& p) override {
    points.emplace_back(p[0], p[1], p[2]);
    return ImporterT<PolyMesh>::add_vertex(OpenMesh::Vec3f(p));
  }
  OpenMesh::VertexHandle add_vertex() override {
    points.emplace_back(0, 0, 0);
    return ImporterT<PolyMesh>::add_vertex();
  }
  void set_point(OpenMesh::VertexHandle vh, const OpenMesh::Vec3f& p) override {
    if (vh.idx() >= 0 && vh.idx() < static_cast<int>(points.size())) points[vh.idx()] = Eigen::Vector3d(p[0], p[1], p[2]);
    ImporterT<PolyMesh>::set_point(vh, p);
  }
  OpenMesh::FaceHandle add_face(const VHandles& indices) override {
    std::vector<int> face;
    for (const auto& vh : indices) face.push_back(vh.idx());
    faces.push_back(std::move(face));
    return ImporterT<PolyMesh>::add_face(indices);
  }

  std::vector<Eigen::Vector3d> points;
  std::vector<std::vector<int>> faces;
};

struct QuietOpenMesh {
  QuietOpenMesh() {
    omerr().disable();
    omlog().disable();
    omout().disable();
  }
};

} // namespace

/// OpenMesh's text readers stop at "nan" or "inf" and read garbage after it:
/// find such a token first and say where it is.
void check_text_numbers(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (ext == ".ply" || ext == ".PLY") {
    std::getline(in, line);
    std::getline(in, line);
    if (line.find("ascii") == std::string::npos) return;
  } else if (ext != ".off" && ext != ".OFF" && ext != ".obj" && ext != ".OBJ") {
    return;
  }
  in.seekg(0);
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line[0] == '#') continue;
    std::istringstream words(line);
    std::string word;
    while (words >> word) {
      std::string lower;
      for (char c : word) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos)
        throw InputError(path + ": line " + std::to_string(number) + " has a non-finite number (" + word + ")");
    }
  }
}

core::Mesh load_mesh(const std::string& path) {
  static QuietOpenMesh quiet;
  if (!std::filesystem::is_regular_file(path)) throw IoError(path + ": mesh not found");
  check_text_numbers(path);
  PolyMesh scratch;
  RawImporter importer(scratch);
  OpenMesh::IO::Options options;
  if (!OpenMesh::IO::IOManager().read(path, importer, options))
    throw IoError(path + ": cannot read the mesh (unknown format or malformed file)");

  const int nv = static_cast<int>(importer.points.size());
  std::vector<Eigen::Vector3i> triangles;
  for (std::size_t f = 0; f < importer.faces.size(); ++f) {
    const auto& face = importer.faces[f];
    for (int v : face)
      if (v < 0 || v >= nv)
        throw InputError(path + ": face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                         " out of range (" + std::to_string(nv) + " vertices)");
    if (face.size() < 3) throw InputError(path + ": face " + std::to_string(f) + " has fewer than 3 vertices");
    for (std::size_t k = 1; k + 1 < face.size(); ++k) triangles.emplace_back(face[0], face[k], face[k + 1]);
  }
  core::Mesh mesh;
  mesh.V.resize(nv, 3);
  for (int v = 0; v < nv; ++v) mesh.V.row(v) = importer.points[v].transpose();
  mesh.F.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t f = 0; f < triangles.size(); ++f) mesh.F.row(f) = triangles[f].transpose();
  core::check_manifold(mesh, path);
  return mesh;
}

void save_mesh(const std::string& path, const core::Mesh& mesh) {
  static QuietOpenMesh quiet;
  TriMesh out;
  std::vector<TriMesh::VertexHandle> handles;
  handles.reserve(mesh.V.rows());
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    handles.push_back(out.add_vertex(TriMesh::Point(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2))));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    out.add_face(handles[mesh.F(f, 0)], handles[mesh.F(f, 1)], handles[mesh.F(f, 2)]);
  const std::string ext = std::filesystem::path(path).extension().string();
  write_atomically(path, [&](const std::string& temporary) {
    // OpenMesh picks the writer by extension: keep it on the temporary name.
    const std::string named = temporary + ext;
    if (!OpenMesh::IO::write_mesh(out, named, OpenMesh::IO::Options(), 10))
      throw IoError(path + ": cannot write the mesh");
    std::filesystem::rename(named, temporary);
  });
}

} // namespace morphotex::io
