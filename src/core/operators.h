#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace morphotex::core {

/// The cotangent stiffness matrix K (#V by #V, symmetric positive semi-definite):
/// K_ij = -(cot a_ij + cot b_ij) / 2 for each edge, K_ii = -sum_j K_ij.
/// Cotangents of degenerate or sliver triangles are clamped to +-max_cot.
/// \param clamped_faces if not null, receives how many faces had a cotangent clamped
[[nodiscard]] Eigen::SparseMatrix<double> cotan_stiffness(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                                          int* clamped_faces = nullptr, double max_cot = 1e3);

/// Lumped (barycentric) vertex areas, #V; vertices in no face get a tiny positive area.
[[nodiscard]] Eigen::VectorXd vertex_areas(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Face areas, #F.
[[nodiscard]] Eigen::VectorXd face_areas(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Unit face normals, #F by 3 (zero for degenerate faces).
[[nodiscard]] Eigen::MatrixXd face_normals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Area-weighted unit vertex normals, #V by 3.
[[nodiscard]] Eigen::MatrixXd vertex_normals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Mean length of the face edges (each interior edge counted twice).
[[nodiscard]] double mean_edge_length(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Length of the axis-aligned bounding box's diagonal.
[[nodiscard]] double bounding_box_diagonal(const Eigen::MatrixXd& V);

/// Lengths of the three edges of every face (#F by 3, edge k runs from corner k to k+1).
[[nodiscard]] Eigen::MatrixXd face_edge_lengths(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

} // namespace morphotex::core
