#pragma once
// Exact polyhedral geodesic distances (CGAL's Surface_mesh_shortest_path, the
// Chen-Han/MMP family), a test-only oracle for the heat method.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_shortest_path.h>

#include <Eigen/Core>

#include <algorithm>
#include <vector>

namespace morphotex::testing {

/// #V by #sources exact distances from the given source vertices.
inline Eigen::MatrixXd exact_geodesics(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                       const std::vector<int>& sources) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
  using ShortestPath = CGAL::Surface_mesh_shortest_path<CGAL::Surface_mesh_shortest_path_traits<Kernel, SurfaceMesh>>;
  SurfaceMesh mesh;
  std::vector<SurfaceMesh::Vertex_index> vertices;
  for (Eigen::Index v = 0; v < V.rows(); ++v) vertices.push_back(mesh.add_vertex({V(v, 0), V(v, 1), V(v, 2)}));
  for (Eigen::Index f = 0; f < F.rows(); ++f) mesh.add_face(vertices[F(f, 0)], vertices[F(f, 1)], vertices[F(f, 2)]);
  Eigen::MatrixXd D(V.rows(), static_cast<Eigen::Index>(sources.size()));
  for (std::size_t s = 0; s < sources.size(); ++s) {
    ShortestPath paths(mesh);
    paths.add_source_point(vertices[sources[s]]);
    for (Eigen::Index v = 0; v < V.rows(); ++v)
      D(v, static_cast<Eigen::Index>(s)) = paths.shortest_distance_to_source_points(vertices[v]).first;
  }
  return D;
}

struct ErrorStats {
  double mean = 0, p95 = 0;
};

/// Relative errors of `approx` against `exact`, over the pairs farther than
/// `near` from their source (the heat method rounds the cone at a source by design).
inline ErrorStats relative_errors(const Eigen::MatrixXd& approx, const Eigen::MatrixXd& exact, double near = 0) {
  if (near <= 0) near = 0.02 * exact.maxCoeff();
  std::vector<double> e;
  for (Eigen::Index k = 0; k < exact.size(); ++k)
    if (exact(k) > near) e.push_back(std::abs(approx(k) - exact(k)) / exact(k));
  std::sort(e.begin(), e.end());
  ErrorStats s;
  for (double x : e) s.mean += x;
  s.mean /= std::max<std::size_t>(1, e.size());
  s.p95 = e.empty() ? 0 : e[e.size() * 95 / 100];
  return s;
}

} // namespace morphotex::testing
