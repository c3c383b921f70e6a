#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace morphotex::core {

/// A triangle mesh as Eigen matrices: V is #V by 3 positions, F is #F by 3
/// vertex indices with counter-clockwise (outward) orientation.
struct Mesh {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;

  [[nodiscard]] int vertex_count() const { return static_cast<int>(V.rows()); }
  [[nodiscard]] int face_count() const { return static_cast<int>(F.rows()); }
};

/// Connected components over faces. Vertices referenced by no face form a
/// component of their own each.
struct Components {
  std::vector<int> vertex_component; ///< #V component id per vertex
  int count = 0;
};

/// Checks that the mesh is a usable manifold triangle mesh.
/// \param name the file name used in messages
/// \throw InputError on an empty mesh, a non-finite coordinate, an index out of
///        range, a face with a repeated vertex, an edge shared by more than two
///        faces, inconsistently oriented neighbours, or a non-manifold vertex;
///        the message names the face, edge or vertex.
void check_manifold(const Mesh& mesh, const std::string& name);

/// Connected components of the mesh (by shared vertices).
[[nodiscard]] Components connected_components(const Mesh& mesh);

/// Undirected edges, each once, as #E by 2 (smaller index first).
[[nodiscard]] Eigen::MatrixXi unique_edges(const Eigen::MatrixXi& F);

/// A vertex as a person finds it in a modeller, for messages: the faces
/// around it and their smallest angle, " (of faces 3, 8, 9; their smallest
/// angle 0.01 degrees)"; empty for a vertex of no face.
[[nodiscard]] std::string faces_around_vertex(const Mesh& mesh, long vertex);

} // namespace morphotex::core
