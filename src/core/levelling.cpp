#include "core/levelling.h"

#include "core/contour.h"

#include <Eigen/Cholesky>

#include <algorithm>

namespace morphotex::core {

std::vector<SeamSample> seam_samples(const Eigen::MatrixXi& F, const std::vector<std::int8_t>& face_photo,
                                     const std::vector<const Eigen::MatrixXd*>& uvs,
                                     const std::vector<PhotoPixels>& photos) {
  std::vector<SeamSample> out;
  const auto valid = [&](int k) {
    return k >= 0 && static_cast<std::size_t>(k) < uvs.size() && static_cast<std::size_t>(k) < photos.size();
  };
  for (const Eigen::Vector4i& e : edge_faces(F)) {
    if (e(3) < 0) continue; // a boundary edge
    const int k = face_photo[static_cast<std::size_t>(e(2))], l = face_photo[static_cast<std::size_t>(e(3))];
    if (k == l || !valid(k) || !valid(l)) continue;
    for (const int v : {e(0), e(1)}) {
      SeamSample s;
      s.photo_a = k;
      s.photo_b = l;
      s.a = sample_photo(photos[static_cast<std::size_t>(k)], uvs[static_cast<std::size_t>(k)]->row(v).transpose());
      s.b = sample_photo(photos[static_cast<std::size_t>(l)], uvs[static_cast<std::size_t>(l)]->row(v).transpose());
      out.push_back(s);
    }
  }
  return out;
}

std::vector<ColourLevels> level_photos(const std::vector<SeamSample>& seams, int photo_count,
                                       const std::vector<int>& same_exposure, double stiffness) {
  std::vector<ColourLevels> levels(static_cast<std::size_t>(std::max(photo_count, 0)));
  if (seams.empty() || photo_count < 2) return levels;
  // Exposure groups: a photo and the photos that share its exposure.
  std::vector<int> group(static_cast<std::size_t>(photo_count));
  for (int k = 0; k < photo_count; ++k) {
    const bool given = static_cast<std::size_t>(k) < same_exposure.size() && same_exposure[static_cast<std::size_t>(k)] >= 0 &&
                       same_exposure[static_cast<std::size_t>(k)] < photo_count;
    group[static_cast<std::size_t>(k)] = given ? same_exposure[static_cast<std::size_t>(k)] : k;
  }
  const int reference = group[0];
  // Unknowns: a gain and an offset for each group but the reference's.
  std::vector<int> unknown(static_cast<std::size_t>(photo_count), -1);
  int n = 0;
  for (int k = 0; k < photo_count; ++k)
    if (group[static_cast<std::size_t>(k)] == k && k != reference) unknown[static_cast<std::size_t>(k)] = 2 * (n++);
  if (n == 0) return levels;
  int used = 0;
  for (const SeamSample& s : seams) used += group[static_cast<std::size_t>(s.photo_a)] != group[static_cast<std::size_t>(s.photo_b)];
  if (used == 0) return levels;
  const double hold = stiffness * static_cast<double>(used) / (n + 1);
  for (int channel = 0; channel < 3; ++channel) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * n);
    for (const SeamSample& s : seams) {
      const int ga = group[static_cast<std::size_t>(s.photo_a)], gb = group[static_cast<std::size_t>(s.photo_b)];
      if (ga == gb) continue;
      // (gain_a a + offset_a) - (gain_b b + offset_b) = 0, the reference's gain 1 and offset 0 moved right.
      Eigen::VectorXd row = Eigen::VectorXd::Zero(2 * n);
      double constant = 0;
      if (const int u = unknown[static_cast<std::size_t>(ga)]; u >= 0) row(u) += s.a(channel), row(u + 1) += 1;
      else constant += s.a(channel);
      if (const int u = unknown[static_cast<std::size_t>(gb)]; u >= 0) row(u) -= s.b(channel), row(u + 1) -= 1;
      else constant -= s.b(channel);
      A.noalias() += row * row.transpose();
      rhs -= constant * row;
    }
    for (int i = 0; i < n; ++i) {
      A(2 * i, 2 * i) += hold;
      rhs(2 * i) += hold; // gain towards 1
      A(2 * i + 1, 2 * i + 1) += hold; // offset towards 0
    }
    const Eigen::VectorXd x = A.ldlt().solve(rhs);
    for (int k = 0; k < photo_count; ++k) {
      const int u = unknown[static_cast<std::size_t>(group[static_cast<std::size_t>(k)])];
      if (u < 0) continue; // the reference's exposure
      levels[static_cast<std::size_t>(k)].gain(channel) = static_cast<float>(std::clamp(x(u), 0.25, 4.0));
      levels[static_cast<std::size_t>(k)].offset(channel) = static_cast<float>(std::clamp(x(u + 1), -1.0, 1.0));
    }
  }
  return levels;
}

double seam_difference(const std::vector<SeamSample>& seams, const std::vector<ColourLevels>& levels) {
  if (seams.empty()) return 0;
  const ColourLevels none;
  const auto of = [&](int k) -> const ColourLevels& {
    return static_cast<std::size_t>(k) < levels.size() ? levels[static_cast<std::size_t>(k)] : none;
  };
  double sum = 0;
  for (const SeamSample& s : seams)
    sum += (of(s.photo_a).apply(s.a) - of(s.photo_b).apply(s.b)).cwiseAbs().mean();
  return sum / static_cast<double>(seams.size());
}

} // namespace morphotex::core
