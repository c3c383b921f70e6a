#include "core/mesh.h"

#include "core/error.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace morphotex::core {

namespace {

struct DirectedEdge {
  int from, to, face;
};

std::string where(const std::string& name) { return name.empty() ? std::string() : name + ": "; }

int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

} // namespace

void check_manifold(const Mesh& mesh, const std::string& name) {
  const int nv = mesh.vertex_count();
  const int nf = mesh.face_count();
  if (nv == 0 || nf == 0) throw InputError(where(name) + "the mesh is empty (no vertices or no faces)");
  for (int v = 0; v < nv; ++v)
    if (!mesh.V.row(v).allFinite())
      throw InputError(where(name) + "vertex " + std::to_string(v) + " has a non-finite coordinate");

  // Every undirected edge: at most two faces, and those use it in opposite directions.
  std::vector<DirectedEdge> edges;
  edges.reserve(3 * nf);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k);
      if (a < 0 || a >= nv)
        throw InputError(where(name) + "face " + std::to_string(f) + " refers to vertex " + std::to_string(a) +
                         ", but the mesh has " + std::to_string(nv) + " vertices");
    }
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    if (a == b || b == c || a == c)
      throw InputError(where(name) + "face " + std::to_string(f) + " uses vertex " +
                       std::to_string(a == b || a == c ? a : b) + " twice");
    edges.push_back({a, b, f});
    edges.push_back({b, c, f});
    edges.push_back({c, a, f});
  }
  auto key_less = [](const DirectedEdge& x, const DirectedEdge& y) {
    const auto kx = std::minmax(x.from, x.to), ky = std::minmax(y.from, y.to);
    return kx < ky;
  };
  std::sort(edges.begin(), edges.end(), key_less);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && !key_less(edges[i], edges[j])) ++j;
    const auto [lo, hi] = std::minmax(edges[i].from, edges[i].to);
    const std::string edge = "edge (" + std::to_string(lo) + ", " + std::to_string(hi) + ")";
    if (j - i > 2)
      throw InputError(where(name) + "non-manifold " + edge + " is shared by " + std::to_string(j - i) +
                       " faces (" + std::to_string(edges[i].face) + ", " + std::to_string(edges[i + 1].face) +
                       ", " + std::to_string(edges[i + 2].face) + ")");
    if (j - i == 2 && edges[i].from == edges[i + 1].from)
      throw InputError(where(name) + "faces " + std::to_string(edges[i].face) + " and " +
                       std::to_string(edges[i + 1].face) + " have opposite orientations across " + edge);
    i = j;
  }

  // Non-manifold vertex: its faces must form a single fan. Count the fans by
  // joining faces around the vertex that share an edge through it.
  std::vector<std::vector<int>> vertex_faces(nv);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) vertex_faces[mesh.F(f, k)].push_back(f);
  for (int v = 0; v < nv; ++v) {
    const auto& faces = vertex_faces[v];
    if (faces.size() < 2) continue;
    // Map "other vertex" -> local face ids; faces sharing an other vertex are adjacent in the fan.
    std::vector<int> parent(faces.size());
    std::iota(parent.begin(), parent.end(), 0);
    std::unordered_map<int, int> first_face_with;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        const int w = mesh.F(faces[i], k);
        if (w == v) continue;
        auto [it, inserted] = first_face_with.emplace(w, static_cast<int>(i));
        if (!inserted) parent[find_root(parent, static_cast<int>(i))] = find_root(parent, it->second);
      }
    }
    int fans = 0;
    for (std::size_t i = 0; i < faces.size(); ++i)
      if (find_root(parent, static_cast<int>(i)) == static_cast<int>(i)) ++fans;
    if (fans > 1)
      throw InputError(where(name) + "non-manifold vertex " + std::to_string(v) + ": its faces form " +
                       std::to_string(fans) + " separate fans");
  }
}

Components connected_components(const Mesh& mesh) {
  const int nv = mesh.vertex_count();
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  for (int f = 0; f < mesh.face_count(); ++f)
    for (int k = 1; k < 3; ++k) {
      const int a = find_root(parent, mesh.F(f, 0)), b = find_root(parent, mesh.F(f, k));
      if (a != b) parent[b] = a;
    }
  Components result;
  result.vertex_component.assign(nv, -1);
  std::vector<int> id_of_root(nv, -1);
  for (int v = 0; v < nv; ++v) {
    const int root = find_root(parent, v);
    if (id_of_root[root] < 0) id_of_root[root] = result.count++;
    result.vertex_component[v] = id_of_root[root];
  }
  return result;
}

Eigen::MatrixXi unique_edges(const Eigen::MatrixXi& F) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(3 * F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) edges.push_back(std::minmax(F(f, k), F(f, (k + 1) % 3)));
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  Eigen::MatrixXi E(edges.size(), 2);
  for (std::size_t e = 0; e < edges.size(); ++e) E.row(e) << edges[e].first, edges[e].second;
  return E;
}

std::string faces_around_vertex(const Mesh& mesh, long vertex) {
  const Eigen::MatrixXd& V = mesh.V;
  const Eigen::MatrixXi& F = mesh.F;
  std::vector<Eigen::Index> faces;
  double smallest = 180;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (F(f, 0) != vertex && F(f, 1) != vertex && F(f, 2) != vertex) continue;
    faces.push_back(f);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = V.row(F(f, (k + 1) % 3)) - V.row(F(f, k)), b = V.row(F(f, (k + 2) % 3)) - V.row(F(f, k));
      smallest = std::min(smallest, std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / std::numbers::pi);
    }
  }
  if (faces.empty()) return "";
  std::string text = " (of faces";
  for (std::size_t k = 0; k < std::min<std::size_t>(faces.size(), 8); ++k)
    text += (k ? ", " : " ") + std::to_string(faces[k]);
  if (faces.size() > 8) text += ", ...";
  char angle[64];
  std::snprintf(angle, sizeof angle, "; their smallest angle %.3g degrees)", smallest);
  return text + angle;
}

} // namespace morphotex::core
