#include "app/picking.h"

#include <Eigen/Geometry>

namespace morphotex::app {

std::optional<Pick> pick_face(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::Vector3d& origin,
                              const Eigen::Vector3d& direction) {
  std::optional<Pick> best;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d e1 = b - a, e2 = c - a;
    const Eigen::Vector3d p = direction.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-18) continue;
    const double inv = 1.0 / det;
    const Eigen::Vector3d s = origin - a;
    const double u = s.dot(p) * inv;
    if (u < 0 || u > 1) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = direction.dot(q) * inv;
    if (v < 0 || u + v > 1) continue;
    const double t = e2.dot(q) * inv;
    if (t <= 0 || (best && t >= best->distance)) continue;
    best = Pick{static_cast<int>(f), Eigen::Vector3d(1 - u - v, u, v), t};
  }
  return best;
}

} // namespace morphotex::app
