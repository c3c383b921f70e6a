#include "core/operators.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace morphotex::core {

Eigen::SparseMatrix<double> cotan_stiffness(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                            int* clamped_faces, double max_cot, DegenerateFaces degenerate) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(12 * F.rows());
  int clamped = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    bool face_clamped = false;
    double cots[3];
    for (int k = 0; k < 3; ++k) {
      // Angle at corner k is opposite the edge (k+1, k+2).
      const int i = F(f, k), j = F(f, (k + 1) % 3), l = F(f, (k + 2) % 3);
      const Eigen::Vector3d a = V.row(j) - V.row(i), b = V.row(l) - V.row(i);
      const double sine = a.cross(b).norm();
      // A zero sine: +inf at a 0-degree corner, -inf at a 180-degree one.
      double cot = sine > 0 ? a.dot(b) / sine : std::copysign(std::numeric_limits<double>::infinity(), a.dot(b));
      if (!(std::abs(cot) <= max_cot)) { // a zero sine (a face of collinear corners) included
        cot = std::clamp(std::isnan(cot) ? max_cot : cot, -max_cot, max_cot);
        face_clamped = true;
      }
      cots[k] = cot;
    }
    clamped += face_clamped;
    if (face_clamped && degenerate == DegenerateFaces::Skip) continue;
    for (int k = 0; k < 3; ++k) {
      const int j = F(f, (k + 1) % 3), l = F(f, (k + 2) % 3);
      const double w = 0.5 * cots[k];
      triplets.emplace_back(j, l, -w);
      triplets.emplace_back(l, j, -w);
      triplets.emplace_back(j, j, w);
      triplets.emplace_back(l, l, w);
    }
  }
  Eigen::SparseMatrix<double> K(V.rows(), V.rows());
  K.setFromTriplets(triplets.begin(), triplets.end());
  if (clamped_faces) *clamped_faces = clamped;
  return K;
}

Eigen::VectorXd face_areas(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Eigen::VectorXd A(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 1)) - V.row(F(f, 0)), b = V.row(F(f, 2)) - V.row(F(f, 0));
    A(f) = 0.5 * a.cross(b).norm();
  }
  return A;
}

Eigen::VectorXd vertex_areas(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  const Eigen::VectorXd A = face_areas(V, F);
  Eigen::VectorXd M = Eigen::VectorXd::Zero(V.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) M(F(f, k)) += A(f) / 3.0;
  const double floor = std::max(1e-300, 1e-12 * (M.size() ? M.maxCoeff() : 1.0));
  for (Eigen::Index v = 0; v < M.size(); ++v) M(v) = std::max(M(v), floor);
  return M;
}

Eigen::MatrixXd face_normals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Eigen::MatrixXd N(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 1)) - V.row(F(f, 0)), b = V.row(F(f, 2)) - V.row(F(f, 0));
    const Eigen::Vector3d n = a.cross(b);
    const double len = n.norm();
    N.row(f) = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
  }
  return N;
}

Eigen::MatrixXd vertex_normals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 1)) - V.row(F(f, 0)), b = V.row(F(f, 2)) - V.row(F(f, 0));
    const Eigen::Vector3d n = a.cross(b); // length = twice the area: area weighting
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n.transpose();
  }
  for (Eigen::Index v = 0; v < N.rows(); ++v) {
    const double len = N.row(v).norm();
    if (len > 0) N.row(v) /= len;
  }
  return N;
}

Eigen::MatrixXd face_edge_lengths(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Eigen::MatrixXd L(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) L(f, k) = (V.row(F(f, (k + 1) % 3)) - V.row(F(f, k))).norm();
  return L;
}

double mean_edge_length(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  if (F.rows() == 0) return 0.0;
  return face_edge_lengths(V, F).mean();
}

double bounding_box_diagonal(const Eigen::MatrixXd& V) {
  if (V.rows() == 0) return 0.0;
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

} // namespace morphotex::core
