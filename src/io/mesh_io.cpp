#include "io/mesh_io.h"

#include "core/error.h"
#include "io/atomic_output.h"
#include "io/read_file.h"
#include "io/text_mesh_readers.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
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
    // Not added to the scratch mesh: a face of the file may name any index;
    // the lists are checked, with messages, after reading.
    return OpenMesh::FaceHandle();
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

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

bool is_mesh_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".off" || ext == ".obj" || ext == ".ply" || ext == ".stl";
}

namespace {

/// PLY and STL through OpenMesh, once their headers are known to match the file.
PolygonSoup read_with_openmesh(const std::string& path) {
  PolyMesh scratch;
  RawImporter importer(scratch);
  OpenMesh::IO::Options options;
  if (!OpenMesh::IO::IOManager().read(path, importer, options))
    throw IoError(path + ": cannot read the mesh (malformed file)");
  return {std::move(importer.points), std::move(importer.faces)};
}

} // namespace

core::Mesh load_mesh(const std::string& path) {
  static QuietOpenMesh quiet;
  std::error_code ec;
  if (path.empty()) throw IoError("the scene names no mesh file (\"mesh\" is empty)");
  if (!std::filesystem::exists(path, ec)) throw IoError(path + ": mesh not found");
  const std::string ext = lower_extension(path);
  PolygonSoup soup;
  if (ext == ".off") {
    soup = read_off(path, read_file(path, "mesh"));
  } else if (ext == ".obj") {
    soup = read_obj(path, read_file(path, "mesh"));
  } else if (ext == ".ply") {
    check_ply(path, read_file(path, "mesh"));
    soup = read_with_openmesh(path);
  } else if (ext == ".stl") {
    check_stl(path, read_file(path, "mesh"));
    soup = read_with_openmesh(path);
  } else {
    throw IoError(path + ": unknown mesh format '" + ext + "' (OFF, OBJ, PLY or STL)");
  }

  const int nv = static_cast<int>(soup.points.size());
  std::vector<Eigen::Vector3i> triangles;
  for (std::size_t f = 0; f < soup.faces.size(); ++f) {
    const auto& face = soup.faces[f];
    for (int v : face)
      if (v < 0 || v >= nv)
        throw InputError(path + ": face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                         " out of range (" + std::to_string(nv) + " vertices)");
    if (face.size() < 3) throw InputError(path + ": face " + std::to_string(f) + " has fewer than 3 vertices");
    for (std::size_t k = 1; k + 1 < face.size(); ++k) triangles.emplace_back(face[0], face[k], face[k + 1]);
  }
  core::Mesh mesh;
  mesh.V.resize(nv, 3);
  for (int v = 0; v < nv; ++v) mesh.V.row(v) = soup.points[v].transpose();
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
      throw EnvironmentError(path + ": cannot write the mesh");
    std::filesystem::rename(named, temporary);
  });
}

} // namespace morphotex::io
