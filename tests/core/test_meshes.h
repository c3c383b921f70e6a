#pragma once
// Generated meshes with known defects, for the geodesic and deformation tests.
#include "core/shapes.h"

#include <random>
#include <vector>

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

/// An icosphere with zero-area caps, as a T-junction repair leaves them: on
/// every `every`-th face's first edge (a, b) a vertex m at the chord's
/// midpoint splits that face in two, and the face across keeps its edge and
/// gains the degenerate face (a, b, m) of three collinear corners. With
/// `lift` > 0, m sits that fraction of |ab| outwards: a needle-thin cap of
/// small but true area (angles of about 2 lift radians at a and b).
inline core::Mesh capped_sphere(int subdivisions, int every, double lift = 0) {
  const core::Mesh sphere = core::icosphere(subdivisions);
  std::vector<Eigen::RowVector3d> V;
  for (Eigen::Index v = 0; v < sphere.V.rows(); ++v) V.push_back(sphere.V.row(v));
  std::vector<Eigen::RowVector3i> F;
  for (Eigen::Index f = 0; f < sphere.F.rows(); ++f) F.push_back(sphere.F.row(f));
  std::vector<char> touched(F.size(), 0);
  const std::size_t original = F.size();
  for (std::size_t f = 0; f < original; f += static_cast<std::size_t>(every)) {
    const int a = F[f](0), b = F[f](1), c = F[f](2);
    std::size_t across = 0;
    for (; across < original; ++across) {
      const auto& g = F[across];
      if ((g(0) == b && g(1) == a) || (g(1) == b && g(2) == a) || (g(2) == b && g(0) == a)) break;
    }
    if (touched[f] || across == original || touched[across]) continue;
    touched[f] = touched[across] = 1;
    const int m = static_cast<int>(V.size());
    const Eigen::RowVector3d middle = 0.5 * (V[a] + V[b]);
    V.push_back(middle + lift * (V[b] - V[a]).norm() * middle.normalized());
    F[f] = Eigen::RowVector3i(a, m, c);
    F.emplace_back(m, b, c);
    F.emplace_back(a, b, m);
    touched.resize(F.size(), 1);
  }
  core::Mesh out;
  out.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t v = 0; v < V.size(); ++v) out.V.row(static_cast<Eigen::Index>(v)) = V[v];
  out.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f) out.F.row(static_cast<Eigen::Index>(f)) = F[f];
  return out;
}

} // namespace morphotex::testing
