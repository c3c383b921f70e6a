#include "core/symmetry.h"

#include "core/heat_geodesics.h"
#include "core/shapes.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace morphotex::core {
namespace {

/// The point of triangle abc closest to p, as barycentric weights (Ericson,
/// Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) return {1, 0, 0}; // a degenerate face: its first corner
  const double v = vb / denom, w = vc / denom;
  return {1 - v - w, v, w};
}

/// Vertex areas (a third of each face's) and their sum.
Eigen::VectorXd vertex_areas(const Mesh& mesh) {
  Eigen::VectorXd area = Eigen::VectorXd::Zero(mesh.V.rows());
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const double third = (b - a).cross(c - a).norm() / 6;
    for (int k = 0; k < 3; ++k) area(mesh.F(f, k)) += third;
  }
  return area;
}

/// The best plane for pairs (v, q) meant to be each other's mirror images:
/// the normal along their differences, through their midpoints.
SymmetryPlane fit_plane(const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& pairs,
                        const Eigen::Vector3d& previous_normal) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& [v, q] : pairs) scatter += (v - q) * (v - q).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Eigen::Vector3d n = eig.eigenvectors().col(2);
  if (n.dot(previous_normal) < 0) n = -n;
  double offset = 0;
  for (const auto& [v, q] : pairs) offset += n.dot(v + q) / 2;
  return {n, offset / static_cast<double>(std::max<std::size_t>(pairs.size(), 1))};
}

/// ICP on a plane: pair each sampled vertex with the surface point nearest
/// its reflection, drop the farthest half, refit; until the plane settles.
SymmetryPlane refine(const Mesh& mesh, const SurfaceLocator& locator, const std::vector<int>& sample,
                     SymmetryPlane plane) {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pairs;
  std::vector<double> residual;
  for (int round = 0; round < 20; ++round) {
    pairs.clear();
    residual.clear();
    for (const int v : sample) {
      const Eigen::Vector3d x = mesh.V.row(v);
      const SurfaceLocator::Hit hit = locator.closest(plane.reflect(x));
      if (hit.face < 0) continue; // a mesh without faces
      const Eigen::Vector3d q = hit.bary(0) * mesh.V.row(mesh.F(hit.face, 0)).transpose() +
                                hit.bary(1) * mesh.V.row(mesh.F(hit.face, 1)).transpose() +
                                hit.bary(2) * mesh.V.row(mesh.F(hit.face, 2)).transpose();
      pairs.emplace_back(x, q);
      residual.push_back(hit.distance);
    }
    if (residual.empty()) break;
    std::vector<double> sorted = residual;
    const std::size_t keep = std::max<std::size_t>(3, sorted.size() / 2);
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(keep - 1), sorted.end());
    const double cut = sorted[keep - 1];
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> kept;
    for (std::size_t i = 0; i < pairs.size(); ++i)
      if (residual[i] <= cut) kept.push_back(pairs[i]);
    const SymmetryPlane next = fit_plane(kept, plane.normal);
    const double moved = (next.normal - plane.normal).norm() + std::abs(next.offset - plane.offset) / locator.diagonal();
    plane = next;
    if (moved < 1e-6) break;
  }
  return plane;
}

} // namespace

SurfaceLocator::SurfaceLocator(const Mesh& mesh) : V_(mesh.V), F_(mesh.F) {
  const int n = static_cast<int>(V_.rows());
  // Only vertices of faces: one of no face has no surface near it (and would widen the box).
  std::vector<std::uint8_t> used(static_cast<std::size_t>(n), 0);
  for (Eigen::Index f = 0; f < F_.rows(); ++f)
    for (int k = 0; k < 3; ++k) used[static_cast<std::size_t>(F_(f, k))] = 1;
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), high = -low;
  for (int v = 0; v < n; ++v)
    if (used[static_cast<std::size_t>(v)]) {
      order_.push_back(v);
      low = low.cwiseMin(V_.row(v).transpose());
      high = high.cwiseMax(V_.row(v).transpose());
    }
  if (!order_.empty()) diagonal_ = std::max((high - low).norm(), 1e-300);
  axis_.assign(order_.size(), 0);
  build(0, static_cast<int>(order_.size()));
  faces_start_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (Eigen::Index f = 0; f < F_.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++faces_start_[static_cast<std::size_t>(F_(f, k)) + 1];
  for (int v = 0; v < n; ++v) faces_start_[v + 1] += faces_start_[v];
  faces_.resize(static_cast<std::size_t>(faces_start_.back()));
  std::vector<int> fill(faces_start_.begin(), faces_start_.end() - 1);
  for (Eigen::Index f = 0; f < F_.rows(); ++f)
    for (int k = 0; k < 3; ++k) faces_[static_cast<std::size_t>(fill[F_(f, k)]++)] = static_cast<int>(f);
}

void SurfaceLocator::build(int lo, int hi) {
  if (hi - lo <= 1) return;
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), high = -low;
  for (int i = lo; i < hi; ++i) {
    low = low.cwiseMin(V_.row(order_[i]).transpose());
    high = high.cwiseMax(V_.row(order_[i]).transpose());
  }
  int axis = 0;
  (high - low).maxCoeff(&axis);
  const int mid = (lo + hi) / 2;
  std::nth_element(order_.begin() + lo, order_.begin() + mid, order_.begin() + hi,
                   [&](int a, int b) { return V_(a, axis) < V_(b, axis); });
  axis_[static_cast<std::size_t>(mid)] = static_cast<std::int8_t>(axis);
  build(lo, mid);
  build(mid + 1, hi);
}

void SurfaceLocator::nearest(const Eigen::Vector3d& x, int lo, int hi, int k,
                             std::vector<std::pair<double, int>>& best) const {
  if (hi <= lo) return;
  const int mid = (lo + hi) / 2;
  const int v = order_[static_cast<std::size_t>(mid)];
  const double d2 = (V_.row(v).transpose() - x).squaredNorm();
  if (static_cast<int>(best.size()) < k || d2 < best.front().first) {
    if (static_cast<int>(best.size()) == k) {
      std::pop_heap(best.begin(), best.end());
      best.pop_back();
    }
    best.emplace_back(d2, v);
    std::push_heap(best.begin(), best.end());
  }
  if (hi - lo == 1) return;
  const int axis = axis_[static_cast<std::size_t>(mid)];
  const double gap = x(axis) - V_(v, axis);
  const bool left_first = gap < 0;
  nearest(x, left_first ? lo : mid + 1, left_first ? mid : hi, k, best);
  if (static_cast<int>(best.size()) < k || gap * gap < best.front().first)
    nearest(x, left_first ? mid + 1 : lo, left_first ? hi : mid, k, best);
}

int SurfaceLocator::nearest_vertex(const Eigen::Vector3d& x) const {
  std::vector<std::pair<double, int>> best;
  nearest(x, 0, static_cast<int>(order_.size()), 1, best);
  return best.empty() ? -1 : best.front().second;
}

SurfaceLocator::Hit SurfaceLocator::closest(const Eigen::Vector3d& x) const {
  // The closest point lies on a face around one of the nearest vertices on
  // any mesh whose faces are not far larger than their neighbours.
  std::vector<std::pair<double, int>> near;
  nearest(x, 0, static_cast<int>(order_.size()), 8, near);
  Hit hit;
  hit.distance = std::numeric_limits<double>::infinity();
  for (const auto& [d2, v] : near)
    for (int i = faces_start_[v]; i < faces_start_[v + 1]; ++i) {
      const int f = faces_[static_cast<std::size_t>(i)];
      const Eigen::Vector3d a = V_.row(F_(f, 0)), b = V_.row(F_(f, 1)), c = V_.row(F_(f, 2));
      const Eigen::Vector3d w = closest_on_triangle(x, a, b, c);
      const double d = (w(0) * a + w(1) * b + w(2) * c - x).norm();
      if (d < hit.distance) hit = {f, w, d};
    }
  return hit;
}

namespace {

Symmetry measure_symmetry(const Mesh& mesh, const SurfaceLocator& locator, const Eigen::VectorXd& area,
                          const SymmetryPlane& plane) {
  const double total = std::max(area.sum(), 1e-300);
  Symmetry out;
  out.plane = plane;
  double sum = 0, matched = 0;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    const double d = locator.closest(plane.reflect(mesh.V.row(v).transpose())).distance / locator.diagonal();
    sum += area(v) * d * d;
    if (d <= kMirrorReach) matched += area(v);
  }
  out.rms = std::sqrt(sum / total);
  out.matched = matched / total;
  return out;
}

} // namespace

Symmetry measure_symmetry(const Mesh& mesh, const SymmetryPlane& plane) {
  return measure_symmetry(mesh, SurfaceLocator(mesh), vertex_areas(mesh), plane);
}

Symmetry detect_symmetry(const Mesh& mesh) {
  const SurfaceLocator locator(mesh);
  const Eigen::VectorXd area = vertex_areas(mesh);
  const double total = std::max(area.sum(), 1e-300);
  const Eigen::Vector3d centre = (mesh.V.transpose() * area) / total;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    const Eigen::Vector3d d = mesh.V.row(v).transpose() - centre;
    covariance += area(v) * d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
  // About 1000 vertices spread over the index range suffice for the plane.
  std::vector<int> sample;
  const Eigen::Index stride = std::max<Eigen::Index>(1, mesh.V.rows() / 1000);
  for (Eigen::Index v = 0; v < mesh.V.rows(); v += stride) sample.push_back(static_cast<int>(v));

  // Candidate normals: the principal axes and directions spread over a
  // hemisphere, each scored by the median gap of its reflection on the
  // sample; the best few are refined and the one that maps the most surface kept.
  std::vector<Eigen::Vector3d> normals;
  for (int axis = 0; axis < 3; ++axis) normals.push_back(eig.eigenvectors().col(axis));
  constexpr int kDirections = 96;
  for (int i = 0; i < kDirections; ++i) {
    const double z = 1 - (i + 0.5) / kDirections, r = std::sqrt(1 - z * z), phi = i * M_PI * (3 - std::sqrt(5.0));
    normals.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  std::vector<std::pair<double, int>> scored;
  std::vector<double> gaps(sample.size());
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const SymmetryPlane plane{normals[i], normals[i].dot(centre)};
    for (std::size_t j = 0; j < sample.size(); ++j)
      gaps[j] = locator.closest(plane.reflect(mesh.V.row(sample[j]).transpose())).distance;
    std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
    scored.emplace_back(gaps[gaps.size() / 2], static_cast<int>(i));
  }
  std::sort(scored.begin(), scored.end());
  Symmetry best;
  best.matched = -1;
  for (std::size_t c = 0; c < std::min<std::size_t>(6, scored.size()); ++c) {
    const Eigen::Vector3d& n = normals[static_cast<std::size_t>(scored[c].second)];
    const Symmetry candidate = measure_symmetry(mesh, locator, area, refine(mesh, locator, sample, {n, n.dot(centre)}));
    if (candidate.matched > best.matched) best = candidate;
  }
  return best;
}

Symmetry refine_symmetry(const Mesh& mesh, const SymmetryPlane& guess) {
  const SurfaceLocator locator(mesh);
  std::vector<int> sample;
  const Eigen::Index stride = std::max<Eigen::Index>(1, mesh.V.rows() / 1000);
  for (Eigen::Index v = 0; v < mesh.V.rows(); v += stride) sample.push_back(static_cast<int>(v));
  return measure_symmetry(mesh, locator, vertex_areas(mesh), refine(mesh, locator, sample, guess));
}

SurfacePoint mirror_point(const Mesh& mesh, const SurfaceLocator& locator, const SymmetryPlane& plane,
                          const SurfacePoint& point, double* distance, int* face) {
  const SurfaceLocator::Hit hit = locator.closest(plane.reflect(point.position(mesh.V)));
  if (distance) *distance = hit.distance;
  if (face) *face = hit.face;
  if (hit.face < 0) return point; // a mesh without faces: no surface to land on
  SurfacePoint out;
  out.vertices = mesh.F.row(hit.face).transpose();
  out.bary = hit.bary;
  return out;
}

MirrorMap::MirrorMap(const Mesh& mesh, const SymmetryPlane& plane) : mesh_(mesh), plane_(plane), locator_(mesh) {
  const Eigen::Index n = mesh.V.rows();
  faces_start_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++faces_start_[static_cast<std::size_t>(mesh.F(f, k)) + 1];
  for (Eigen::Index v = 0; v < n; ++v) faces_start_[v + 1] += faces_start_[v];
  faces_.resize(static_cast<std::size_t>(faces_start_.back()));
  std::vector<int> fill(faces_start_.begin(), faces_start_.end() - 1);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) faces_[static_cast<std::size_t>(fill[mesh.F(f, k)]++)] = static_cast<int>(f);

  // Anchors where the reflection maps the surface onto itself, away from the
  // plane (a point on it is its own image and tells left from right nothing).
  std::vector<int> candidates;
  for (Eigen::Index v = 0; v < n; ++v) {
    const Eigen::Vector3d x = mesh.V.row(v);
    const double side = std::abs(plane.normal.dot(x) - plane.offset) / locator_.diagonal();
    if (side > 2 * kMirrorReach && locator_.closest(plane.reflect(x)).distance <= kMirrorReach * locator_.diagonal())
      candidates.push_back(static_cast<int>(v));
  }
  if (candidates.size() < 4) return; // nothing to anchor on: the extrinsic image everywhere
  anchors_ = farthest_point_samples(mesh.V, candidates, std::min<int>(16, static_cast<int>(candidates.size())));
  std::vector<SurfacePoint> sources;
  for (const int a : anchors_) sources.push_back(SurfacePoint::at_vertex(a));
  for (const int a : anchors_) sources.push_back(mirror_point(mesh, locator_, plane, SurfacePoint::at_vertex(a)));
  distances_ = heat_geodesic_distances(mesh.V, mesh.F, sources);
}

SurfacePoint MirrorMap::intrinsic_image(const SurfacePoint& point, int* face) const {
  const Eigen::Index m = static_cast<Eigen::Index>(anchors_.size());
  if (m == 0) return mirror_point(mesh_, locator_, plane_, point, nullptr, face);
  // The point's distances to the anchors, and the vertex whose distances to
  // their images match them best.
  Eigen::RowVectorXd own = Eigen::RowVectorXd::Zero(m);
  for (int k = 0; k < 3; ++k) own += point.bary(k) * distances_.row(point.vertices(k)).head(m);
  const auto mismatch = [&](const Eigen::RowVectorXd& d) {
    double sum = 0;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (!std::isfinite(own(i))) continue; // an anchor on another part than the point
      if (!std::isfinite(d(i))) return std::numeric_limits<double>::infinity();
      sum += (d(i) - own(i)) * (d(i) - own(i));
    }
    return sum;
  };
  Eigen::Index best = -1;
  double lowest = std::numeric_limits<double>::infinity();
  for (Eigen::Index v = 0; v < distances_.rows(); ++v)
    if (faces_start_[v + 1] > faces_start_[v]) // a vertex of some face
      if (const double e = mismatch(distances_.row(v).tail(m)); e < lowest) lowest = e, best = v;
  if (best < 0) return mirror_point(mesh_, locator_, plane_, point, nullptr, face);
  // Then within the faces around it, on a grid of barycentric weights (the
  // vertex itself is on it: the result is always on a face).
  SurfacePoint out = SurfacePoint::at_vertex(static_cast<int>(best));
  int out_face = -1;
  lowest = std::numeric_limits<double>::infinity();
  constexpr int kSteps = 12;
  for (int i = faces_start_[best]; i < faces_start_[best + 1]; ++i) {
    const int f = faces_[static_cast<std::size_t>(i)];
    for (int a = 0; a <= kSteps; ++a)
      for (int b = 0; a + b <= kSteps; ++b) {
        const Eigen::Vector3d w(a, b, kSteps - a - b);
        const Eigen::RowVectorXd d = (w(0) * distances_.row(mesh_.F(f, 0)).tail(m) +
                                      w(1) * distances_.row(mesh_.F(f, 1)).tail(m) +
                                      w(2) * distances_.row(mesh_.F(f, 2)).tail(m)) / kSteps;
        if (const double e = mismatch(d); e < lowest) {
          lowest = e;
          out.vertices = mesh_.F.row(f).transpose();
          out.bary = w / kSteps;
          out_face = f;
        }
      }
  }
  if (out_face < 0) return mirror_point(mesh_, locator_, plane_, point, nullptr, face);
  if (face) *face = out_face;
  return out;
}

MirrorMap::Image MirrorMap::operator()(const SurfacePoint& point) const {
  Image image;
  double gap = 0;
  image.point = mirror_point(mesh_, locator_, plane_, point, &gap, &image.face);
  image.reflection_gap = gap / locator_.diagonal();
  if (image.reflection_gap > kMirrorReach && !anchors_.empty()) {
    image.point = intrinsic_image(point, &image.face);
    image.intrinsic = true;
  }
  return image;
}

} // namespace morphotex::core
