#include "core/shapes.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <vector>

namespace morphotex::core {

namespace {

int midpoint(std::map<std::pair<int, int>, int>& cache, std::vector<Eigen::Vector3d>& points, int a, int b) {
  const auto key = std::minmax(a, b);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  points.push_back(((points[a] + points[b]) * 0.5).normalized());
  return cache[key] = static_cast<int>(points.size()) - 1;
}

Mesh from_lists(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3i>& faces) {
  Mesh mesh;
  mesh.V.resize(points.size(), 3);
  mesh.F.resize(faces.size(), 3);
  for (std::size_t i = 0; i < points.size(); ++i) mesh.V.row(i) = points[i];
  for (std::size_t f = 0; f < faces.size(); ++f) mesh.F.row(f) = faces[f];
  return mesh;
}

} // namespace

Mesh icosphere(int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> points = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : points) p.normalize();
  std::vector<Eigen::Vector3i> faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                        {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                        {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                        {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> cache;
    std::vector<Eigen::Vector3i> refined;
    refined.reserve(faces.size() * 4);
    for (const auto& f : faces) {
      const int a = midpoint(cache, points, f(0), f(1));
      const int b = midpoint(cache, points, f(1), f(2));
      const int c = midpoint(cache, points, f(2), f(0));
      refined.emplace_back(f(0), a, c);
      refined.emplace_back(f(1), b, a);
      refined.emplace_back(f(2), c, b);
      refined.emplace_back(a, b, c);
    }
    faces = std::move(refined);
  }
  return from_lists(points, faces);
}

Mesh grid_plane(int nx, int ny, double width, double height) {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3i> faces;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) points.emplace_back(width * i / nx, height * j / ny, 0.0);
  auto id = [nx](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      faces.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      faces.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return from_lists(points, faces);
}

namespace {

/// A closed surface of revolution about x: `profile` holds the (x, radius) of
/// the rings between the two poles at x = x_first and x = x_last.
Mesh revolve_about_x(double x_first, const std::vector<std::pair<double, double>>& profile, double x_last,
                     int segments) {
  std::vector<Eigen::Vector3d> points;
  points.emplace_back(x_first, 0, 0);
  for (const auto& [x, r] : profile)
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * std::numbers::pi * s / segments;
      points.emplace_back(x, r * std::cos(phi), r * std::sin(phi));
    }
  points.emplace_back(x_last, 0, 0);
  const int last = static_cast<int>(points.size()) - 1;
  const int nr = static_cast<int>(profile.size());
  auto id = [segments](int ring, int s) { return 1 + ring * segments + (s % segments); };
  std::vector<Eigen::Vector3i> faces;
  // Orientation: outward normals. Going along +x with phi increasing about +x
  // gives (dx) x (dphi) pointing outward.
  for (int s = 0; s < segments; ++s) faces.emplace_back(0, id(0, s + 1), id(0, s));
  for (int ring = 0; ring + 1 < nr; ++ring)
    for (int s = 0; s < segments; ++s) {
      faces.emplace_back(id(ring, s), id(ring, s + 1), id(ring + 1, s + 1));
      faces.emplace_back(id(ring, s), id(ring + 1, s + 1), id(ring + 1, s));
    }
  for (int s = 0; s < segments; ++s) faces.emplace_back(last, id(nr - 1, s), id(nr - 1, s + 1));
  return from_lists(points, faces);
}

} // namespace

Mesh capsule(double half_length, double radius, int segments, int rings) {
  // A profile (x, r) from the left pole to the right pole, swept around the axis.
  const int cap_rings = std::max(2, segments / 4);
  std::vector<std::pair<double, double>> profile; // interior rings only (no poles)
  for (int k = 1; k <= cap_rings; ++k) {
    const double a = std::numbers::pi / 2 * (1.0 - double(k) / cap_rings); // from pi/2 down to 0
    profile.emplace_back(-half_length - radius * std::sin(a), radius * std::cos(a));
  }
  for (int k = 1; k < rings; ++k)
    profile.emplace_back(-half_length + 2 * half_length * k / rings, radius);
  for (int k = 0; k < cap_rings; ++k) {
    const double a = std::numbers::pi / 2 * double(k) / cap_rings;
    profile.emplace_back(half_length + radius * std::sin(a), radius * std::cos(a));
  }
  return revolve_about_x(-half_length - radius, profile, half_length + radius, segments);
}

Mesh closed_cylinder(double radius, double height, int segments, int rings, int cap_rings) {
  // Built along x (bottom cap, side, top cap), then turned so that x becomes y.
  std::vector<std::pair<double, double>> profile;
  for (int k = 1; k <= cap_rings; ++k) profile.emplace_back(0.0, radius * k / cap_rings);
  for (int k = 1; k < rings; ++k) profile.emplace_back(height * k / rings, radius);
  for (int k = cap_rings; k >= 1; --k) profile.emplace_back(height, radius * k / cap_rings);
  Mesh mesh = revolve_about_x(0.0, profile, height, segments);
  // (x, y, z) -> (y, x, -z): a rotation, so the orientation stays outward.
  Eigen::MatrixXd turned(mesh.V.rows(), 3);
  turned.col(0) = mesh.V.col(1);
  turned.col(1) = mesh.V.col(0);
  turned.col(2) = -mesh.V.col(2);
  mesh.V = turned;
  return mesh;
}

Eigen::MatrixXd bend_about_z(const Eigen::MatrixXd& V, double angle, double joint, double half_width) {
  // Turning angle along the centre line, a smoothstep from 0 to `angle`.
  auto turn = [&](double x) {
    const double s = std::clamp((x - (joint - half_width)) / (2 * half_width), 0.0, 1.0);
    return angle * s * s * (3 - 2 * s);
  };
  // Centre line c(x) = integral of (cos turn, sin turn), tabulated finely.
  const double x0 = V.col(0).minCoeff() - 1e-9, x1 = V.col(0).maxCoeff() + 1e-9;
  const int samples = 4096;
  std::vector<Eigen::Vector2d> centre(samples + 1);
  centre[0] = {x0, 0};
  const double dx = (x1 - x0) / samples;
  for (int k = 0; k < samples; ++k) {
    const double mid = turn(x0 + (k + 0.5) * dx);
    centre[k + 1] = centre[k] + dx * Eigen::Vector2d(std::cos(mid), std::sin(mid));
  }
  Eigen::MatrixXd out = V;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const double x = V(v, 0);
    const double pos = (x - x0) / dx;
    const int k = std::clamp(static_cast<int>(pos), 0, samples - 1);
    const double frac = pos - k;
    const Eigen::Vector2d c = (1 - frac) * centre[k] + frac * centre[k + 1];
    const double a = turn(x);
    // The offset (0, y) from the centre line turns with it; z is untouched.
    out(v, 0) = c(0) - std::sin(a) * V(v, 1);
    out(v, 1) = c(1) + std::cos(a) * V(v, 1);
    out(v, 2) = V(v, 2);
  }
  return out;
}

std::vector<int> farthest_point_samples(const Eigen::MatrixXd& V, const std::vector<int>& candidates, int count,
                                        std::size_t first) {
  std::vector<int> picked;
  if (candidates.empty()) return picked;
  std::vector<double> nearest(candidates.size(), std::numeric_limits<double>::infinity());
  std::size_t pick = std::min(first, candidates.size() - 1);
  for (int j = 0; j < count; ++j) {
    const int v = candidates[pick];
    picked.push_back(v);
    double farthest = -1;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      nearest[k] = std::min(nearest[k], (V.row(candidates[k]) - V.row(v)).squaredNorm());
      if (nearest[k] > farthest) {
        farthest = nearest[k];
        pick = k;
      }
    }
  }
  return picked;
}

namespace {

/// A mesh's undirected edges, each with the index of the vertex that splits
/// it in a subdivision: vertex_count + its row in E.
struct EdgeSplit {
  Eigen::MatrixXi E;
  std::map<std::pair<int, int>, int> id;

  explicit EdgeSplit(const Eigen::MatrixXi& F) : E(unique_edges(F)) {
    for (Eigen::Index e = 0; e < E.rows(); ++e) id[{E(e, 0), E(e, 1)}] = static_cast<int>(e);
  }
  [[nodiscard]] int of(int a, int b) const { return id.at(std::minmax(a, b)); }

  /// Each face into four at its edges' new vertices (numbered from nv).
  [[nodiscard]] Eigen::MatrixXi four_way(const Eigen::MatrixXi& F, int nv) const {
    Eigen::MatrixXi out(4 * F.rows(), 3);
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
      const int ab = nv + of(a, b), bc = nv + of(b, c), ca = nv + of(c, a);
      out.row(4 * f + 0) << a, ab, ca;
      out.row(4 * f + 1) << b, bc, ab;
      out.row(4 * f + 2) << c, ca, bc;
      out.row(4 * f + 3) << ab, bc, ca;
    }
    return out;
  }
};

} // namespace

Mesh loop_subdivide(const Mesh& mesh) {
  const int nv = mesh.vertex_count();
  const EdgeSplit edges(mesh.F);
  const Eigen::MatrixXi& E = edges.E;
  // Opposite vertices of each edge, and neighbours of each vertex.
  std::vector<std::vector<int>> opposite(E.rows()), neighbours(nv);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3), c = mesh.F(f, (k + 2) % 3);
      opposite[edges.of(a, b)].push_back(c);
    }
  for (Eigen::Index e = 0; e < E.rows(); ++e) {
    neighbours[E(e, 0)].push_back(E(e, 1));
    neighbours[E(e, 1)].push_back(E(e, 0));
  }
  Mesh out;
  out.V.resize(nv + E.rows(), 3);
  for (int v = 0; v < nv; ++v) {
    const double n = static_cast<double>(neighbours[v].size());
    const double c = 3.0 / 8.0 + std::cos(2 * std::numbers::pi / n) / 4.0;
    const double beta = (5.0 / 8.0 - c * c) / n;
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
    for (int w : neighbours[v]) sum += mesh.V.row(w);
    out.V.row(v) = (1 - n * beta) * mesh.V.row(v) + beta * sum;
  }
  for (Eigen::Index e = 0; e < E.rows(); ++e) {
    const auto& opp = opposite[e];
    if (opp.size() == 2)
      out.V.row(nv + e) = 0.375 * (mesh.V.row(E(e, 0)) + mesh.V.row(E(e, 1))) +
                          0.125 * (mesh.V.row(opp[0]) + mesh.V.row(opp[1]));
    else
      out.V.row(nv + e) = 0.5 * (mesh.V.row(E(e, 0)) + mesh.V.row(E(e, 1)));
  }
  out.F = edges.four_way(mesh.F, nv);
  return out;
}

Mesh midpoint_subdivide(const Mesh& mesh) {
  const int nv = mesh.vertex_count();
  const EdgeSplit edges(mesh.F);
  Mesh out;
  out.V.resize(nv + edges.E.rows(), 3);
  out.V.topRows(nv) = mesh.V;
  for (Eigen::Index e = 0; e < edges.E.rows(); ++e)
    out.V.row(nv + e) = 0.5 * (mesh.V.row(edges.E(e, 0)) + mesh.V.row(edges.E(e, 1)));
  out.F = edges.four_way(mesh.F, nv);
  return out;
}

} // namespace morphotex::core
