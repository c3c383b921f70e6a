#include "core/outline_term.h"

#include "core/operators.h"
#include "core/shapes.h"

#include <algorithm>
#include <cmath>

namespace morphotex::core {

namespace {

/// Steps without a new lowest energy after which the outline pairs are kept
/// as they are: re-found every step, the pairs of a shape that cannot meet
/// the outline everywhere jitter (a few percent of the energy) and the
/// alternation would not settle; fixed, it converges like the features alone.
constexpr int kOutlineSettleSteps = 10;

/// The photo's known outline pairs, the movable ones.
OutlinePairs known_outline_pairs(const Photo& photo, const std::vector<std::uint8_t>& movable) {
  OutlinePairs pairs;
  for (const OutlinePair& known : photo.known_outline) {
    if (!movable[known.vertex]) continue;
    pairs.vertex.push_back(known.vertex);
    pairs.target.push_back(known.pixel);
    pairs.normal.push_back(known.normal.normalized());
  }
  return pairs;
}

} // namespace

bool OutlineTerm::active(const Photo& photo, const PhotoParams& params, DeformCamera deform_camera) {
  return deform_camera == DeformCamera::Global && params.outline > 0 &&
         (!photo.alpha.empty() || !photo.known_outline.empty());
}

// The contour under the global camera (edges between a face turned towards it
// and one turned away, and boundary edges), the vertices of it that the camera
// sees (a depth buffer) and that make its outline (no other part just beyond
// them: an inner contour has no counterpart in the photo's outline), each
// matched to the nearest outline pixel of the subject and pulled across the
// outline's tangent there. Pairs farther apart than the reach are outliers.
OutlinePairs OutlineTerm::pairs(const ShapeFrame& frame, const Eigen::MatrixXd& V, const AffineCamera& global,
                                double omega_sum, const std::vector<std::uint8_t>& movable, const Photo& photo,
                                const PhotoParams& params) {
  if (settled_) return *settled_;
  if (!photo.known_outline.empty()) return weighted(known_outline_pairs(photo, movable), global, omega_sum, params);
  if (!outline_)
    outline_ = std::make_shared<const SubjectOutline>(
        SubjectOutline::build(photo.alpha, photo.image_width, photo.image_height));
  const int W = photo.image_width, H = photo.image_height;
  const double reach = params.outline_reach * std::hypot(W, H);
  OutlinePairs pairs;
  const Eigen::MatrixXd normals = vertex_normals(V, frame.F);
  // Hidden contour vertices are never pulled.
  for (int i : outline_contour_vertices(frame.F, frame.edges, V, normals, global, W, H)) {
    if (!movable[i]) continue;
    const Eigen::Vector2d p = global.project(V.row(i).transpose());
    // The rim's outward direction in the photo is its normal's projection.
    const auto target = outline_target(*outline_, photo.alpha, p, global.M * normals.row(i).transpose(), reach);
    if (!target) continue;
    pairs.vertex.push_back(static_cast<int>(i));
    pairs.target.push_back(target->pixel);
    pairs.normal.push_back(target->normal);
  }
  // At most outline_max_pairs, spread along the contour (farthest points in
  // the photo): each new contour vertex costs the deformation one
  // back-substitution and one row of its capacitance matrix.
  std::vector<int> rim = pairs.vertex;
  std::sort(rim.begin(), rim.end());
  const auto max_pairs = static_cast<std::size_t>(params.outline_max_pairs);
  if (pairs.vertex.size() > max_pairs) {
    Eigen::MatrixXd at(static_cast<Eigen::Index>(pairs.vertex.size()), 3);
    for (std::size_t k = 0; k < pairs.vertex.size(); ++k) at.row(k) << pairs.target[k].transpose(), 0.0;
    std::vector<int> all(pairs.vertex.size());
    for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
    OutlinePairs kept;
    for (int k : farthest_point_samples(at, all, params.outline_max_pairs)) {
      kept.vertex.push_back(pairs.vertex[k]);
      kept.target.push_back(pairs.target[k]);
      kept.normal.push_back(pairs.normal[k]);
    }
    pairs = std::move(kept);
  }
  carry_on_known_columns(pairs, rim, frame, V, movable, global);
  return weighted(std::move(pairs), global, omega_sum, params);
}

/// Together as strong as all features at silhouette = 1, in the camera's frame (pixels over its scale).
OutlinePairs OutlineTerm::weighted(OutlinePairs pairs, const AffineCamera& global, double omega_sum,
                                   const PhotoParams& params) const {
  const double scale = std::max(global.scale(), 1e-300);
  const double each = pairs.vertex.empty()
                          ? 0.0
                          : params.outline * omega_sum / (static_cast<double>(pairs.vertex.size()) * scale * scale);
  pairs.weight.assign(pairs.vertex.size(), each);
  return pairs;
}

/// A pair whose contour vertex this solve has not pulled yet (the deformation
/// has no column for it: one back-substitution) is carried instead by a
/// neighbour that it has pulled, across the same line by the same amount: as
/// the contour moves a ring at a time, most pairs then cost nothing new. Only
/// this solve's own steps count, so that a solver that lived through edits
/// gives a fresh one's result.
/// \param rim the contour vertices that had a target this step, sorted: a
/// carrier is one of them (one inside the rim, pulled past it, would fold the
/// faces between them in the photo).
void OutlineTerm::carry_on_known_columns(OutlinePairs& pairs, const std::vector<int>& rim, const ShapeFrame& frame,
                                         const Eigen::MatrixXd& V, const std::vector<std::uint8_t>& movable,
                                         const AffineCamera& global) const {
  const auto was_pulled = [&](int v) { return static_cast<std::size_t>(v) < pulled_.size() && pulled_[v]; };
  std::vector<int> taken = pairs.vertex;
  std::sort(taken.begin(), taken.end());
  for (std::size_t k = 0; k < pairs.vertex.size(); ++k) {
    const int i = pairs.vertex[k];
    if (was_pulled(i)) continue;
    const Eigen::Vector2d at = global.project(V.row(i).transpose());
    int carrier = -1;
    double nearest = std::numeric_limits<double>::infinity();
    const auto consider = [&](int j) {
      if (!movable[j] || std::binary_search(taken.begin(), taken.end(), j)) return;
      if (!was_pulled(j) || !std::binary_search(rim.begin(), rim.end(), j)) return;
      const double d = (global.project(V.row(j).transpose()) - at).squaredNorm();
      if (d < nearest) nearest = d, carrier = j;
    };
    for (int n = frame.neighbours_start[i]; n < frame.neighbours_start[i + 1]; ++n) consider(frame.neighbours[n]);
    if (carrier < 0) continue;
    const double across = pairs.normal[k].dot(pairs.target[k] - at);
    pairs.vertex[k] = carrier;
    pairs.target[k] = global.project(V.row(carrier).transpose()) + across * pairs.normal[k];
    taken.insert(std::upper_bound(taken.begin(), taken.end(), carrier), carrier);
  }
}

void OutlineTerm::add_constraints(const OutlinePairs& pairs, const AffineCamera& global, ConstraintSet& set) {
  for (std::size_t k = 0; k < pairs.vertex.size(); ++k) {
    ProjectionConstraint c;
    c.point = SurfacePoint::at_vertex(pairs.vertex[k]);
    c.camera = global;
    c.target = pairs.target[k];
    c.weight = pairs.weight[k] * pairs.normal[k] * pairs.normal[k].transpose(); // across the outline only
    set.add(c);
  }
}

double OutlineTerm::energy(const OutlinePairs& pairs, const AffineCamera& global, const Eigen::MatrixXd& V) {
  double e = 0;
  for (std::size_t k = 0; k < pairs.vertex.size(); ++k) {
    const double r = pairs.normal[k].dot(global.project(V.row(pairs.vertex[k]).transpose()) - pairs.target[k]);
    e += pairs.weight[k] * r * r;
  }
  return e;
}

void OutlineTerm::commit(OutlinePairs pairs, const AffineCamera& global, bool pin_scale, double energy,
                         double tolerance, Eigen::Index vertex_count) {
  pulled_.resize(static_cast<std::size_t>(vertex_count), 0);
  for (int v : pairs.vertex) pulled_[v] = 1;
  if (pairs.vertex.empty()) return;
  if (!pinned_scale_ && pin_scale) pinned_scale_ = global.scale();
  if (settled_) return;
  if (energy < best_energy_ * (1 - tolerance)) {
    best_energy_ = energy;
    steps_since_best_ = 0;
  } else if (++steps_since_best_ >= kOutlineSettleSteps) {
    settled_ = std::move(pairs);
  }
}

void OutlineTerm::restart() {
  pulled_.clear();
  best_energy_ = std::numeric_limits<double>::infinity();
  steps_since_best_ = 0;
  settled_.reset();
  pinned_scale_.reset();
}

} // namespace morphotex::core
