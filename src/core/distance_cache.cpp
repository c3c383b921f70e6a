#include "core/distance_cache.h"

#include "core/operators.h"

#include <cmath>

namespace morphotex::core {

namespace {

std::map<SurfacePoint, Eigen::Index, SurfacePointLess> index_of(const std::vector<SurfacePoint>& sources) {
  std::map<SurfacePoint, Eigen::Index, SurfacePointLess> index;
  for (std::size_t k = 0; k < sources.size(); ++k) index.emplace(sources[k], static_cast<Eigen::Index>(k));
  return index;
}

} // namespace

Eigen::Index DistanceTable::column(const SurfacePoint& point) const { return index_.at(point); }

DistanceCache::DistanceCache(LinearSolverKind kind) : heat_(std::make_unique<HeatGeodesics>(kind)) {}
DistanceCache::~DistanceCache() = default;

void DistanceCache::set_linear_solver(LinearSolverKind kind) {
  heat_ = std::make_unique<HeatGeodesics>(kind);
  heat_shape_id_ = 0;
}

double DistanceCache::edge_length_change(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) const {
  if (!committed_) return 0;
  const Eigen::MatrixXd& then = committed_->lengths;
  const Eigen::MatrixXd now = face_edge_lengths(V, F);
  double sum = 0;
  Eigen::Index count = 0;
  for (Eigen::Index k = 0; k < now.size(); ++k)
    if (then(k) > 0) {
      sum += std::abs(now(k) - then(k)) / then(k);
      ++count;
    }
  return count ? sum / count : 0;
}

std::shared_ptr<const DistanceTable> DistanceCache::prepare(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                                            const std::vector<int>& vertex_component,
                                                            const std::vector<SurfacePoint>& points,
                                                            bool may_recompute, double tolerance, Update& update,
                                                            std::stop_token stop) {
  update.edge_length_change = edge_length_change(V, F);
  const auto& old = committed_;
  if (!old || (may_recompute && update.edge_length_change > tolerance)) {
    auto fresh = std::make_shared<DistanceTable>();
    heat_shape_id_ = 0; // a failed or cancelled factorisation leaves no shape behind
    heat_->factor(V, F, vertex_component);
    heat_shape_id_ = ++next_shape_id_;
    fresh->shape_id = heat_shape_id_;
    fresh->shape = V;
    fresh->sources = points;
    fresh->index_ = index_of(points);
    fresh->D = std::make_shared<const Eigen::MatrixXd>(heat_->distances(points, stop));
    if (old && old->sources == points) {
      const Eigen::MatrixXd &now = *fresh->D, &then = *old->D;
      double err = 0;
      for (Eigen::Index k = 0; k < now.size(); ++k)
        if (std::isfinite(now(k)) && std::isfinite(then(k))) err = std::max(err, std::abs(now(k) - then(k)));
      update.distance_error = err;
    }
    fresh->lengths = face_edge_lengths(V, F);
    update.recomputed = true;
    ++fields_;
    columns_ += static_cast<int>(points.size());
    return fresh;
  }
  if (old->sources == points) return old;

  // Other points: keep the columns of those that stayed.
  auto edited = std::make_shared<DistanceTable>();
  edited->sources = points;
  edited->index_ = index_of(points);
  edited->shape = old->shape;
  edited->lengths = old->lengths;
  edited->shape_id = old->shape_id;
  auto D = std::make_shared<Eigen::MatrixXd>(V.rows(), static_cast<Eigen::Index>(points.size()));
  std::vector<SurfacePoint> missing;
  std::vector<Eigen::Index> missing_at;
  for (std::size_t j = 0; j < points.size(); ++j) {
    if (auto it = old->index_.find(points[j]); it != old->index_.end()) {
      D->col(static_cast<Eigen::Index>(j)) = old->D->col(it->second);
    } else {
      missing.push_back(points[j]);
      missing_at.push_back(static_cast<Eigen::Index>(j));
    }
  }
  if (!missing.empty()) {
    if (heat_shape_id_ != old->shape_id) {
      // A cancelled step factored the heat systems on another shape since:
      // factor them again on the table's own, so that all columns agree.
      heat_shape_id_ = 0;
      heat_->factor(old->shape, F, vertex_component);
      heat_shape_id_ = old->shape_id;
    }
    const Eigen::MatrixXd columns = heat_->distances(missing, stop);
    for (std::size_t m = 0; m < missing.size(); ++m) D->col(missing_at[m]) = columns.col(static_cast<Eigen::Index>(m));
    columns_ += static_cast<int>(missing.size());
  }
  edited->D = std::move(D);
  return edited;
}

} // namespace morphotex::core
