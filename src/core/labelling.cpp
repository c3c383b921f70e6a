#include "core/labelling.h"

#include "core/contour.h"

// Boost Graph's max-flow warns of its own uninitialised edge descriptors.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <CGAL/boost/graph/alpha_expansion_graphcut.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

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

  // Only the faces that more than one photo may texture have a choice: the
  // others keep their one photo (leaving such a face bare costs more than any
  // seam around it), and the cut runs on the contested faces alone, each
  // paying the seams to its fixed neighbours in its own costs.
  std::vector<int> index(faces, -1);
  std::vector<std::size_t> contested;
  for (std::size_t f = 0; f < faces; ++f) {
    int candidates = 0;
    for (const auto& photo : photos) candidates += (*photo.textured)[f] ? 1 : 0;
    if (candidates > 1) index[f] = static_cast<int>(contested.size()), contested.push_back(f);
  }
  if (contested.empty()) return best;

  // Seams: the faces across each interior edge, weighted by its length.
  std::vector<std::array<std::size_t, 2>> across;
  std::vector<double> lengths;
  for (const Eigen::Vector4i& e : edge_faces(F)) {
    if (e(3) < 0) continue; // a boundary edge: no face across it
    across.push_back({static_cast<std::size_t>(e(2)), static_cast<std::size_t>(e(3))});
    lengths.push_back((V.row(e(0)) - V.row(e(1))).norm());
  }
  double mean = 0;
  for (const double l : lengths) mean += l;
  mean = lengths.empty() ? 1 : std::max(mean / static_cast<double>(lengths.size()), 1e-300);

  // Data costs of the contested faces, by label, relative to each face's best photo.
  const std::size_t m = contested.size();
  std::vector<std::vector<double>> cost(photos.size() + 1, std::vector<double>(m, kOut));
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t f = contested[i];
    const double top = quality(photos[static_cast<std::size_t>(best[f])], f);
    for (std::size_t k = 0; k < photos.size(); ++k)
      if ((*photos[k].textured)[f]) cost[k][i] = top - quality(photos[k], f);
    cost[none][i] = settings.untextured;
  }
  std::vector<std::pair<std::size_t, std::size_t>> edges;
  std::vector<double> edge_costs;
  for (std::size_t e = 0; e < across.size(); ++e) {
    const double seam = settings.seam * lengths[e] / mean;
    const int a = index[across[e][0]], b = index[across[e][1]];
    if (a >= 0 && b >= 0) {
      edges.emplace_back(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
      edge_costs.push_back(seam);
    } else if (a >= 0 || b >= 0) {
      // A seam to a fixed neighbour: paid by every label but the neighbour's.
      const std::size_t i = static_cast<std::size_t>(a >= 0 ? a : b);
      const int fixed = best[a >= 0 ? across[e][1] : across[e][0]];
      const std::size_t label = fixed < 0 ? none : static_cast<std::size_t>(fixed);
      for (std::size_t l = 0; l <= none; ++l)
        if (l != label) cost[l][i] += seam;
    }
  }

  std::vector<std::size_t> labels(m);
  for (std::size_t i = 0; i < m; ++i) labels[i] = static_cast<std::size_t>(best[contested[i]]);
  CGAL::alpha_expansion_graphcut(edges, edge_costs, cost, labels, CGAL::Alpha_expansion_boost_compressed_sparse_row_tag());

  std::vector<std::int8_t> out = best;
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t f = contested[i];
    // Never a photo that may not texture the face (the cut keeps to finite costs).
    if (labels[i] == none) out[f] = -1;
    else if ((*photos[labels[i]].textured)[f]) out[f] = static_cast<std::int8_t>(labels[i]);
  }
  return out;
}

} // namespace morphotex::core

#pragma GCC diagnostic pop
