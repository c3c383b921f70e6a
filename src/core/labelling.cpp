#include "core/labelling.h"

// Boost Graph's max-flow warns of its own uninitialised edge descriptors.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <CGAL/boost/graph/alpha_expansion_graphcut.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace morphotex::core {

namespace {

/// A face's quality in photo k, in log2 of photo pixels per unit of surface.
double quality(const LabelPhoto& photo, std::size_t f) {
  return (*photo.stretch)[f] + std::log2(std::max(photo.scale, 1e-300)) - photo.penalty;
}

/// A cost past any real one: the photo may not texture the face.
constexpr double kOut = 1e6;

} // namespace

std::vector<std::int8_t> best_photo_per_face(Eigen::Index faces, const std::vector<LabelPhoto>& photos) {
  std::vector<std::int8_t> best(static_cast<std::size_t>(faces), -1);
  std::vector<double> score(static_cast<std::size_t>(faces), -std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < photos.size(); ++k)
    for (std::size_t f = 0; f < best.size(); ++f)
      if ((*photos[k].textured)[f] && quality(photos[k], f) > score[f]) {
        score[f] = quality(photos[k], f);
        best[f] = static_cast<std::int8_t>(k);
      }
  return best;
}

std::vector<std::int8_t> label_faces(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                     const std::vector<LabelPhoto>& photos, const LabelSettings& settings) {
  const std::size_t faces = static_cast<std::size_t>(F.rows());
  const std::vector<std::int8_t> best = best_photo_per_face(F.rows(), photos);
  if (photos.size() < 2 || faces == 0) return best;
  const std::size_t none = photos.size(); // the label "no photo"

  // Data costs: label by face, relative to the face's best photo.
  std::vector<std::vector<double>> cost(photos.size() + 1, std::vector<double>(faces, kOut));
  for (std::size_t f = 0; f < faces; ++f) {
    if (best[f] < 0) {
      cost[none][f] = 0;
      continue;
    }
    const double top = quality(photos[static_cast<std::size_t>(best[f])], f);
    for (std::size_t k = 0; k < photos.size(); ++k)
      if ((*photos[k].textured)[f]) cost[k][f] = top - quality(photos[k], f);
    cost[none][f] = settings.untextured;
  }

  // Seams: the faces across each interior edge, weighted by its length.
  std::map<std::pair<int, int>, int> first_face;
  std::vector<std::pair<std::size_t, std::size_t>> edges;
  std::vector<double> lengths;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = F(f, c), b = F(f, (c + 1) % 3);
      const auto key = std::minmax(a, b);
      const auto [it, fresh] = first_face.emplace(std::pair<int, int>(key.first, key.second), static_cast<int>(f));
      if (fresh) continue;
      edges.emplace_back(static_cast<std::size_t>(it->second), static_cast<std::size_t>(f));
      lengths.push_back((V.row(a) - V.row(b)).norm());
    }
  double mean = 0;
  for (const double l : lengths) mean += l;
  mean = lengths.empty() ? 1 : std::max(mean / static_cast<double>(lengths.size()), 1e-300);
  std::vector<double> edge_costs;
  edge_costs.reserve(lengths.size());
  for (const double l : lengths) edge_costs.push_back(settings.seam * l / mean);

  std::vector<std::size_t> labels(faces);
  for (std::size_t f = 0; f < faces; ++f) labels[f] = best[f] < 0 ? none : static_cast<std::size_t>(best[f]);
  CGAL::alpha_expansion_graphcut(edges, edge_costs, cost, labels);

  std::vector<std::int8_t> out(faces);
  for (std::size_t f = 0; f < faces; ++f) {
    // Never a photo that may not texture the face (the cut keeps to finite costs).
    const bool allowed = labels[f] != none && cost[labels[f]][f] < kOut;
    out[f] = allowed ? static_cast<std::int8_t>(labels[f]) : (labels[f] == none ? std::int8_t{-1} : best[f]);
  }
  return out;
}

} // namespace morphotex::core

#pragma GCC diagnostic pop
