#pragma once
// Generated meshes with known defects, for the geodesic tests.
#include "core/shapes.h"

#include <random>

namespace morphotex::testing {

/// An icosphere whose vertices slide along the surface at random: many obtuse
/// triangles, so that the extrinsic cotangent Laplacian has negative weights.
inline core::Mesh jittered_sphere(int subdivisions, double amount, unsigned seed) {
  core::Mesh m = core::icosphere(subdivisions);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, amount);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    const Eigen::Vector3d p = m.V.row(v).transpose() + Eigen::Vector3d(n(rng), n(rng), n(rng));
    m.V.row(v) = p.normalized().transpose();
  }
  return m;
}

} // namespace morphotex::testing
