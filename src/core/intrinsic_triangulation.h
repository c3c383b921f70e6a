#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace morphotex::core {

/// An intrinsic Delaunay triangulation of a mesh (Fisher et al. 2007; Sharp,
/// Soliman & Crane 2019): the same vertices, the same surface, other edges.
/// Edges are flipped on their intrinsic lengths until every interior edge is
/// locally Delaunay, so that every cotangent weight is >= 0 and the Laplacian
/// built on it is a well-behaved M-matrix, whatever the mesh's triangle shapes.
/// Lengths are first mollified (Sharp & Crane 2020): all grow by the least
/// amount that gives every triangle a strict triangle inequality, so that
/// zero-area and needle faces get a positive intrinsic area.
struct IntrinsicTriangulation {
  Eigen::MatrixXi F;       ///< #F by 3, the flipped faces (same vertex indices, same count)
  Eigen::MatrixXd lengths; ///< #F by 3: length of the edge from corner k to corner k + 1
  int flips = 0;           ///< how many edges were flipped
  double mollified = 0;    ///< the length added to every edge

  /// Builds it from the extrinsic mesh.
  /// \param mollify_factor the triangle-inequality margin, times the mean edge length
  static IntrinsicTriangulation build(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                      double mollify_factor = 1e-6);

  /// Each face's area (Heron's formula on the intrinsic lengths).
  [[nodiscard]] Eigen::VectorXd face_areas() const;
  /// One third of the areas of the faces around each vertex.
  [[nodiscard]] Eigen::VectorXd vertex_areas(Eigen::Index vertex_count) const;
  /// The cotangent stiffness matrix (positive semi-definite, sum over faces of
  /// cot / 2 per edge), on the intrinsic lengths.
  [[nodiscard]] Eigen::SparseMatrix<double> cotan_stiffness(Eigen::Index vertex_count) const;
  /// Each face laid out in its own plane: corner 0 at the origin, corner 1 on
  /// +x, corner 2 above: #F by 6 (x0 y0 x1 y1 x2 y2).
  [[nodiscard]] Eigen::MatrixXd layouts() const;
};

} // namespace morphotex::core
