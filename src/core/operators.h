#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace morphotex::core {

/// What cotan_stiffness makes of a degenerate or sliver face: one with a
/// cotangent beyond +-max_cot (an angle under 0.06 degrees or over 179.94).
enum class DegenerateFaces {
  Clamp, ///< its cotangents clamped to +-max_cot: the face keeps its edges stiff
  Skip   ///< left out: its cotangents are not its shape's, only rounding's
};

/// The cotangent stiffness matrix K (#V by #V, symmetric positive semi-definite):
/// K_ij = -(cot a_ij + cot b_ij) / 2 for each edge, K_ii = -sum_j K_ij.
/// \param clamped_faces if not null, receives how many faces were degenerate (clamped or skipped)
[[nodiscard]] Eigen::SparseMatrix<double> cotan_stiffness(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                                          int* clamped_faces = nullptr, double max_cot = 1e3,
                                                          DegenerateFaces degenerate = DegenerateFaces::Clamp);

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
