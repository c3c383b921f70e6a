#include "core/shape_frame.h"

#include "core/contour.h"
#include "core/operators.h"

#include <algorithm>

namespace morphotex::core {

ShapeFrame ShapeFrame::build(const Mesh& mesh) {
  ShapeFrame s;
  s.F = mesh.F;
  s.centre = 0.5 * (mesh.V.colwise().maxCoeff() + mesh.V.colwise().minCoeff()).transpose();
  s.diag = std::max(1e-300, bounding_box_diagonal(mesh.V));
  s.V0 = (mesh.V.rowwise() - s.centre.transpose()) / s.diag;
  s.operators = ShapeOperators::build(s.V0, mesh.F);
  s.mass_fraction = s.operators.mass / s.operators.mass.sum();
  s.components = connected_components(mesh);
  s.edges = edge_faces(mesh.F);

  const auto n = static_cast<std::size_t>(mesh.vertex_count());
  s.neighbours_start.assign(n + 1, 0);
  for (const auto& e : s.edges) ++s.neighbours_start[e(0) + 1], ++s.neighbours_start[e(1) + 1];
  for (std::size_t v = 0; v < n; ++v) s.neighbours_start[v + 1] += s.neighbours_start[v];
  s.neighbours.resize(static_cast<std::size_t>(s.neighbours_start[n]));
  std::vector<int> next(s.neighbours_start.begin(), s.neighbours_start.end() - 1);
  for (const auto& e : s.edges) s.neighbours[next[e(0)]++] = e(1), s.neighbours[next[e(1)]++] = e(0);

  if (s.operators.clamped_faces > 0)
    s.warnings.push_back(std::to_string(s.operators.clamped_faces) +
                         " degenerate or sliver faces: their cotangent weights were clamped, and the "
                         "bending term leaves them out");
  // Vertices of no face: pinned where they are (every system gives them an
  // identity row) and kept in the result's order, named so they can be found.
  std::vector<std::uint8_t> used(n, 0);
  for (Eigen::Index k = 0; k < mesh.F.size(); ++k) used[static_cast<std::size_t>(mesh.F.data()[k])] = 1;
  std::string names;
  int isolated = 0;
  for (std::size_t v = 0; v < n; ++v)
    if (!used[v] && ++isolated <= 5) names += (names.empty() ? "" : ", ") + std::to_string(v);
  if (isolated > 0)
    s.warnings.push_back(std::to_string(isolated) + (isolated == 1 ? " vertex belongs" : " vertices belong") +
                         " to no face (vertex " + names + (isolated > 5 ? ", ..." : "") +
                         "): kept where it is, untextured");
  return s;
}

Eigen::MatrixXd ShapeFrame::to_normalised(const Eigen::MatrixXd& V) const {
  return (V.rowwise() - centre.transpose()) / diag;
}

Eigen::MatrixXd ShapeFrame::to_mesh_units(const Eigen::MatrixXd& V) const {
  return (V * diag).rowwise() + centre.transpose();
}

Eigen::MatrixXd ShapeFrame::cameras_to_mesh_units(const Eigen::MatrixXd& cameras) const {
  Eigen::MatrixXd out(cameras.rows(), 8);
  for (Eigen::Index i = 0; i < cameras.rows(); ++i)
    for (int r = 0; r < 2; ++r) {
      const Eigen::Vector3d m(cameras(i, 4 * r), cameras(i, 4 * r + 1), cameras(i, 4 * r + 2));
      out.block<1, 3>(i, 4 * r) = (m / diag).transpose();
      out(i, 4 * r + 3) = cameras(i, 4 * r + 3) - m.dot(centre) / diag;
    }
  return out;
}

AffineCamera ShapeFrame::camera_to_mesh_units(const AffineCamera& camera) const {
  return AffineCamera::unpack(cameras_to_mesh_units(camera.packed()).row(0));
}

AffineCamera ShapeFrame::camera_from_mesh_units(const AffineCamera& camera) const {
  // x = centre + diag * x_n.
  AffineCamera out;
  out.M = camera.M * diag;
  out.c = camera.c + camera.M * centre;
  return out;
}

} // namespace morphotex::core
