#include "core/intrinsic_triangulation.h"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <unordered_map>
#include <vector>

namespace morphotex::core {

namespace {

/// The area of a triangle of side lengths a, b, c (Heron, in Kahan's stable
/// form), 0 for lengths that violate the triangle inequality.
double triangle_area(double a, double b, double c) {
  if (a < b) std::swap(a, b);
  if (b < c) std::swap(b, c);
  if (a < b) std::swap(a, b); // a >= b >= c
  const double q = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
  return q > 0 ? 0.25 * std::sqrt(q) : 0.0;
}

/// cot of the angle opposite side a in a triangle of sides a, b, c.
double cotangent(double a, double b, double c) {
  const double area = triangle_area(a, b, c);
  const double numerator = b * b + c * c - a * a;
  if (!(area > 0)) return numerator >= 0 ? 1e8 : -1e8; // degenerate: as flat as it gets
  return numerator / (4 * area);
}

/// The third corner of a triangle laid out with its first side on the x axis
/// from (0, 0) to (a, 0), at distance b from the origin and c from (a, 0).
Eigen::Vector2d third_corner(double a, double b, double c) {
  const double x = (a * a + b * b - c * c) / (2 * a);
  return {x, std::sqrt(std::max(0.0, b * b - x * x))};
}

} // namespace

IntrinsicTriangulation IntrinsicTriangulation::build(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                                     double mollify_factor) {
  IntrinsicTriangulation t;
  t.F = F;
  const Eigen::Index nf = F.rows();
  t.lengths.resize(nf, 3);
  double total = 0;
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      t.lengths(f, k) = (V.row(F(f, (k + 1) % 3)) - V.row(F(f, k))).norm();
      total += t.lengths(f, k);
    }
  if (nf == 0) return t;

  // Mollification: the least uniform growth that leaves every triangle a margin.
  const double delta = mollify_factor * total / (3.0 * nf);
  double grow = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const double a = t.lengths(f, 0), b = t.lengths(f, 1), c = t.lengths(f, 2);
    grow = std::max({grow, delta - (b + c - a), delta - (a + c - b), delta - (a + b - c)});
  }
  if (grow > 0) t.lengths.array() += grow;
  t.mollified = grow;

  // Halfedge h = 3 f + k runs from corner k to corner k + 1 of face f.
  const Eigen::Index nh = 3 * nf;
  std::vector<Eigen::Index> twin(nh, -1);
  {
    std::unordered_map<std::uint64_t, Eigen::Index> open;
    open.reserve(nh);
    auto key = [](std::uint64_t a, std::uint64_t b) { return a << 32 | b; };
    for (Eigen::Index h = 0; h < nh; ++h) {
      const std::uint64_t a = F(h / 3, h % 3), b = F(h / 3, (h % 3 + 1) % 3);
      if (auto it = open.find(key(b, a)); it != open.end()) {
        twin[h] = it->second;
        twin[it->second] = h;
        open.erase(it);
      } else {
        open.emplace(key(a, b), h);
      }
    }
  }
  auto length = [&](Eigen::Index h) -> double& { return t.lengths(h / 3, h % 3); };
  auto corner = [&](Eigen::Index f, Eigen::Index k) -> int& { return t.F(f, k % 3); };
  // Sum of the cotangents opposite the edge of h, on both sides (>= 0: Delaunay).
  auto cot_sum = [&](Eigen::Index h) {
    const Eigen::Index f = h / 3, k = h % 3;
    double s = cotangent(length(h), length(3 * f + (k + 1) % 3), length(3 * f + (k + 2) % 3));
    const Eigen::Index o = twin[h], g = o / 3, m = o % 3;
    s += cotangent(length(o), length(3 * g + (m + 1) % 3), length(3 * g + (m + 2) % 3));
    return s;
  };

  std::vector<Eigen::Index> stack;
  std::vector<std::uint8_t> queued(nh, 0);
  const long max_flips = 100 * static_cast<long>(nh) + 1000; // the algorithm terminates; this is a guard
  // Passes over every edge until one makes no flip: a flip re-labels
  // halfedges, so the queue marks are a hint, the final pass the proof.
  for (bool flipped = true; flipped && t.flips < max_flips;) {
    flipped = false;
    std::fill(queued.begin(), queued.end(), 0);
    for (Eigen::Index h = 0; h < nh; ++h)
      if (twin[h] > h) {
        stack.push_back(h);
        queued[h] = queued[twin[h]] = 1;
      }
    while (!stack.empty() && t.flips < max_flips) {
      const Eigen::Index h = stack.back();
      stack.pop_back();
      const Eigen::Index o = twin[h];
      if (o < 0) continue;
      queued[h] = queued[o] = 0;
      if (cot_sum(h) >= -1e-12) continue;
      const Eigen::Index f1 = h / 3, k1 = h % 3, f2 = o / 3, k2 = o % 3;
      if (f1 == f2) continue; // a face glued to itself: no quad to flip
      const int i = corner(f1, k1), j = corner(f1, k1 + 1), k = corner(f1, k1 + 2), l = corner(f2, k2 + 2);
      const Eigen::Index h_jk = 3 * f1 + (k1 + 1) % 3, h_ki = 3 * f1 + (k1 + 2) % 3;
      const Eigen::Index h_il = 3 * f2 + (k2 + 1) % 3, h_lj = 3 * f2 + (k2 + 2) % 3;
      const double L_ij = length(h), L_jk = length(h_jk), L_ki = length(h_ki), L_il = length(h_il),
                   L_lj = length(h_lj);
      const Eigen::Index T_jk = twin[h_jk], T_ki = twin[h_ki], T_il = twin[h_il], T_lj = twin[h_lj];
      // The quad laid out flat across the edge: k above it, l below.
      const Eigen::Vector2d pk = third_corner(L_ij, L_ki, L_jk);
      Eigen::Vector2d pl = third_corner(L_ij, L_il, L_lj);
      pl.y() = -pl.y();
      const double L_kl = (pk - pl).norm();
      // New faces (i, l, k) and (l, j, k), in the same orientation.
      t.F.row(f1) << i, l, k;
      t.F.row(f2) << l, j, k;
      t.lengths.row(f1) << L_il, L_kl, L_ki;
      t.lengths.row(f2) << L_lj, L_jk, L_kl;
      const Eigen::Index n_il = 3 * f1, n_lk = 3 * f1 + 1, n_ki = 3 * f1 + 2;
      const Eigen::Index n_lj = 3 * f2, n_jk = 3 * f2 + 1, n_kl = 3 * f2 + 2;
      const auto link = [&](Eigen::Index a, Eigen::Index b) {
        twin[a] = b;
        if (b >= 0) twin[b] = a;
      };
      link(n_il, T_il);
      link(n_ki, T_ki);
      link(n_lj, T_lj);
      link(n_jk, T_jk);
      link(n_lk, n_kl);
      ++t.flips;
      flipped = true;
      for (Eigen::Index e : {n_il, n_ki, n_lj, n_jk})
        if (twin[e] >= 0 && !queued[e]) {
          stack.push_back(e);
          queued[e] = queued[twin[e]] = 1;
        }
    }
  }
  return t;
}

Eigen::VectorXd IntrinsicTriangulation::face_areas() const {
  Eigen::VectorXd area(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) area(f) = triangle_area(lengths(f, 0), lengths(f, 1), lengths(f, 2));
  return area;
}

Eigen::VectorXd IntrinsicTriangulation::vertex_areas(Eigen::Index vertex_count) const {
  const Eigen::VectorXd area = face_areas();
  Eigen::VectorXd out = Eigen::VectorXd::Zero(vertex_count);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) out(F(f, k)) += area(f) / 3.0;
  return out;
}

Eigen::SparseMatrix<double> IntrinsicTriangulation::cotan_stiffness(Eigen::Index vertex_count) const {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(F.rows()) * 12);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      // The edge from corner k to k + 1, opposite corner k + 2.
      const double w =
          0.5 * cotangent(lengths(f, k), lengths(f, (k + 1) % 3), lengths(f, (k + 2) % 3));
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      triplets.emplace_back(a, b, -w);
      triplets.emplace_back(b, a, -w);
      triplets.emplace_back(a, a, w);
      triplets.emplace_back(b, b, w);
    }
  Eigen::SparseMatrix<double> K(vertex_count, vertex_count);
  K.setFromTriplets(triplets.begin(), triplets.end());
  return K;
}

Eigen::MatrixXd IntrinsicTriangulation::layouts() const {
  Eigen::MatrixXd out(F.rows(), 6);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const double a = lengths(f, 0); // corner 0 to 1
    const Eigen::Vector2d p2 = third_corner(a, lengths(f, 2), lengths(f, 1));
    out.row(f) << 0, 0, a, 0, p2.x(), p2.y();
  }
  return out;
}

} // namespace morphotex::core
