#include "core/contour.h"

#include "core/operators.h"
#include "core/raster.h"
#include "core/shapes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

namespace morphotex::core {

std::vector<Eigen::Vector4i> edge_faces(const Eigen::MatrixXi& F) {
  std::vector<std::tuple<int, int, int>> halves; // (min, max, face)
  halves.reserve(static_cast<std::size_t>(3 * F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      halves.emplace_back(std::min(a, b), std::max(a, b), static_cast<int>(f));
    }
  std::sort(halves.begin(), halves.end());
  std::vector<Eigen::Vector4i> edges;
  for (std::size_t k = 0; k < halves.size();) {
    const auto [a, b, f] = halves[k];
    if (k + 1 < halves.size() && std::get<0>(halves[k + 1]) == a && std::get<1>(halves[k + 1]) == b) {
      edges.emplace_back(a, b, f, std::get<2>(halves[k + 1]));
      k += 2;
    } else {
      edges.emplace_back(a, b, f, -1);
      k += 1;
    }
  }
  return edges;
}

SubjectOutline SubjectOutline::build(const std::vector<std::uint8_t>& alpha, int width, int height) {
  SubjectOutline o;
  o.width = width;
  o.height = height;
  // The photo's frame is not the subject's outline (a subject cut off by it,
  // a photo whose alpha is opaque everywhere): beyond the frame counts as
  // more of the subject.
  const auto inside = [&](int x, int y) {
    x = std::clamp(x, 0, width - 1), y = std::clamp(y, 0, height - 1);
    return alpha[static_cast<std::size_t>(y) * width + x] >= 128;
  };
  std::vector<std::uint8_t> border(alpha.size(), 0);
  o.normal.assign(alpha.size(), Eigen::Vector2f::Zero());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      if (!inside(x, y)) continue;
      if (inside(x - 1, y) && inside(x + 1, y) && inside(x, y - 1) && inside(x, y + 1)) continue;
      border[static_cast<std::size_t>(y) * width + x] = 1;
      // Sobel on the silhouette: the outward normal points to where it is not.
      float gx = 0, gy = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const float v = inside(x + dx, y + dy) ? 1.f : 0.f;
          const float w = (dx == 0 || dy == 0) ? 2.f : 1.f;
          gx += static_cast<float>(dx) * w * v;
          gy += static_cast<float>(dy) * w * v;
        }
      const Eigen::Vector2f n(-gx, -gy);
      if (n.norm() > 0) o.normal[static_cast<std::size_t>(y) * width + x] = n.normalized();
    }
  o.nearest = nearest_inside_pixels(border, width, height);
  return o;
}

namespace {

/// visible_contour_vertices, and with `normals` only those on the outer
/// silhouette (outline_contour_vertices).
std::vector<int> contour_vertices(const Eigen::MatrixXi& F, const std::vector<Eigen::Vector4i>& edges,
                                  const Eigen::MatrixXd& V, const Eigen::MatrixXd* normals, const AffineCamera& camera,
                                  int width, int height) {
  const Eigen::Vector3d view = camera.view_direction();
  const Eigen::MatrixXd N = face_normals(V, F);
  std::vector<std::uint8_t> rim(static_cast<std::size_t>(V.rows()), 0);
  for (const auto& e : edges) {
    const bool contour = e(3) < 0 || (N.row(e(2)).dot(view) < 0) != (N.row(e(3)).dot(view) < 0);
    if (contour) rim[e(0)] = rim[e(1)] = 1;
  }
  // Which rim vertices the camera sees: a coarse depth buffer (at most 512
  // pixels across), read only around the rim (DepthProbes).
  const double coarse = std::min(1.0, 512.0 / std::max(width, height));
  const int cw = std::max(1, static_cast<int>(width * coarse)), ch = std::max(1, static_cast<int>(height * coarse));
  Eigen::MatrixXd P(V.rows(), 2);
  Eigen::VectorXd depth(V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3d x = V.row(i).transpose();
    P.row(i) = camera.project(x).transpose();
    depth(i) = view.dot(x);
  }
  // Per rim vertex: the 3 x 3 pixels around it (the nearest depth there, for
  // pixel-wide contours), and with `normals` one pixel just beyond the rim
  // along its outward direction (another part of the mesh there makes it an
  // inner contour).
  constexpr int no_pixel = -1;
  struct RimProbe {
    int vertex;
    std::size_t first; // its pixels in `pixels`: 9 around it, then the one beyond (or no_pixel)
  };
  std::vector<RimProbe> rim_probes;
  std::vector<int> pixels;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    if (!rim[i]) continue;
    const Eigen::Vector2d p = P.row(i).transpose();
    if (!(p.x() >= 0 && p.y() >= 0 && p.x() < width && p.y() < height)) continue;
    rim_probes.push_back({static_cast<int>(i), pixels.size()});
    const int bx = std::min(cw - 1, static_cast<int>(p.x() * coarse)), by = std::min(ch - 1, static_cast<int>(p.y() * coarse));
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = bx + dx, y = by + dy;
        pixels.push_back(x >= 0 && y >= 0 && x < cw && y < ch ? y * cw + x : no_pixel);
      }
    int beyond = no_pixel;
    if (normals) {
      const Eigen::Vector2d out = camera.M * normals->row(i).transpose();
      if (out.norm() > 0) {
        const Eigen::Vector2d q = coarse * p + 2.0 * out.normalized();
        const int qx = static_cast<int>(std::floor(q.x())), qy = static_cast<int>(std::floor(q.y()));
        if (qx >= 0 && qy >= 0 && qx < cw && qy < ch) beyond = qy * cw + qx;
      }
    }
    pixels.push_back(beyond);
  }
  std::vector<int> probed; // pixels without the placeholders, and each entry's index in it
  std::vector<std::size_t> probe_index(pixels.size());
  for (std::size_t k = 0; k < pixels.size(); ++k)
    if (pixels[k] != no_pixel) probe_index[k] = probed.size(), probed.push_back(pixels[k]);
  DepthProbes buffer(cw, ch, probed);
  for (Eigen::Index t = 0; t < F.rows(); ++t)
    buffer.draw(coarse * P.row(F(t, 0)).transpose(), coarse * P.row(F(t, 1)).transpose(),
                coarse * P.row(F(t, 2)).transpose(), Eigen::Vector3d(depth(F(t, 0)), depth(F(t, 1)), depth(F(t, 2))));
  const auto depth_at = [&](std::size_t k) {
    return pixels[k] == no_pixel ? std::numeric_limits<float>::infinity() : buffer.at(probe_index[k]);
  };
  const double slack = 2.0 * mean_edge_length(V, F);
  std::vector<int> seen;
  for (const RimProbe& r : rim_probes) {
    float nearest_depth = std::numeric_limits<float>::infinity();
    for (std::size_t k = r.first; k < r.first + 9; ++k) nearest_depth = std::min(nearest_depth, depth_at(k));
    if (depth(r.vertex) > nearest_depth + slack) continue; // hidden behind another part
    if (std::isfinite(depth_at(r.first + 9))) continue;    // an inner contour
    seen.push_back(r.vertex);
  }
  return seen;
}

} // namespace

std::vector<int> visible_contour_vertices(const Eigen::MatrixXi& F, const std::vector<Eigen::Vector4i>& edges,
                                          const Eigen::MatrixXd& V, const AffineCamera& camera, int width,
                                          int height) {
  return contour_vertices(F, edges, V, nullptr, camera, width, height);
}

std::vector<int> outline_contour_vertices(const Eigen::MatrixXi& F, const std::vector<Eigen::Vector4i>& edges,
                                          const Eigen::MatrixXd& V, const Eigen::MatrixXd& normals,
                                          const AffineCamera& camera, int width, int height) {
  return contour_vertices(F, edges, V, &normals, camera, width, height);
}

std::optional<Eigen::Vector2d> outline_crossing(const std::vector<std::uint8_t>& alpha, int width, int height,
                                                const Eigen::Vector2d& p, const Eigen::Vector2d& d, double reach) {
  const auto inside = [&](double t) {
    // Beyond the frame is more of the subject, as in SubjectOutline::build.
    const Eigen::Vector2d q = p + t * d;
    const int x = static_cast<int>(std::clamp(q.x(), 0.0, width - 1.0)), y = static_cast<int>(std::clamp(q.y(), 0.0, height - 1.0));
    return alpha[static_cast<std::size_t>(y) * width + x] >= 128;
  };
  // Half-pixel steps outwards from p, both ways at once: the first crossing found is the nearest.
  constexpr double kStep = 0.5;
  for (double t = 0; t <= reach; t += kStep) {
    if (inside(t) && !inside(t + kStep)) return p + (t + 0.5 * kStep) * d;
    if (t > 0 && inside(-t - kStep) && !inside(-t)) return p + (-t - 0.5 * kStep) * d;
  }
  return std::nullopt;
}

std::optional<OutlineTarget> outline_target(const SubjectOutline& outline, const std::vector<std::uint8_t>& alpha,
                                            const Eigen::Vector2d& p, const Eigen::Vector2d& rim_out, double reach,
                                            bool search_along_rim) {
  const int W = outline.width, H = outline.height;
  const auto pixel_at = [&](const Eigen::Vector2d& x) {
    const int px = std::clamp(static_cast<int>(x.x()), 0, W - 1), py = std::clamp(static_cast<int>(x.y()), 0, H - 1);
    return static_cast<std::size_t>(py) * W + px;
  };
  const int source = outline.nearest.source[pixel_at(p)];
  if (source < 0) return std::nullopt;
  const auto normal_of = [&](int pixel) { return Eigen::Vector2d(outline.normal[static_cast<std::size_t>(pixel)].cast<double>()); };
  OutlineTarget target{Eigen::Vector2d((source % W) + 0.5, (source / W) + 0.5), normal_of(source)};
  const double length = rim_out.norm();
  const bool facing = !(length > 0) || rim_out.dot(target.normal) >= 0.5 * length;
  if (!facing && !search_along_rim) return std::nullopt;
  if (!facing) {
    const Eigen::Vector2d out = rim_out / length;
    const auto crossing = outline_crossing(alpha, W, H, p, out, reach);
    if (!crossing) return std::nullopt;
    // The outline pixel there (a subject pixel beside the background), as on the direct path.
    const int near = outline.nearest.source[pixel_at(*crossing)];
    if (near < 0 || normal_of(near).dot(out) < 0.5) return std::nullopt; // a corner or a sliver: no clear line
    target = {Eigen::Vector2d((near % W) + 0.5, (near / W) + 0.5), normal_of(near)};
  }
  if (target.normal.squaredNorm() == 0 || (p - target.pixel).norm() > reach) return std::nullopt;
  return target;
}

std::vector<OutlineSuggestion>
suggest_outline_pairs(const Eigen::MatrixXi& F, const Eigen::MatrixXd& V, const AffineCamera& camera,
                      const std::vector<std::uint8_t>& alpha, int width, int height,
                      const std::vector<Eigen::Vector2d>& existing_pixels, int count, double min_gap, double reach,
                      double spacing) {
  if (alpha.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) || count <= 0) return {};
  const SubjectOutline outline = SubjectOutline::build(alpha, width, height);
  std::vector<OutlineSuggestion> candidates;
  const Eigen::MatrixXd normals = vertex_normals(V, F);
  for (int i : outline_contour_vertices(F, edge_faces(F), V, normals, camera, width, height)) {
    const Eigen::Vector2d p = camera.project(V.row(i).transpose());
    // Nearest outline pixels that face the rim's way only: a feature pins a
    // point, and the nearest is where the user would put it.
    const auto target = outline_target(outline, alpha, p, camera.M * normals.row(i).transpose(), reach, false);
    if (!target) continue;
    const Eigen::Vector2d q = target->pixel;
    const double gap = (p - q).norm();
    if (gap <= min_gap) continue;
    const bool crowded = std::any_of(existing_pixels.begin(), existing_pixels.end(),
                                     [&](const Eigen::Vector2d& e) { return (e - q).norm() < spacing; });
    if (!crowded) candidates.push_back({i, q, gap});
  }
  if (candidates.empty()) return {};
  // Spread along the outline: farthest points among the targets, seeded by the widest gap.
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.gap > b.gap; });
  Eigen::MatrixXd at(static_cast<Eigen::Index>(candidates.size()), 3);
  for (std::size_t k = 0; k < candidates.size(); ++k) at.row(k) << candidates[k].pixel.transpose(), 0.0;
  std::vector<int> all(candidates.size());
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
  std::vector<OutlineSuggestion> chosen;
  for (int k : farthest_point_samples(at, all, std::min(count, static_cast<int>(all.size())))) {
    const auto near_chosen = std::any_of(chosen.begin(), chosen.end(), [&](const OutlineSuggestion& c) {
      return (c.pixel - candidates[k].pixel).norm() < spacing;
    });
    if (!near_chosen) chosen.push_back(candidates[k]);
  }
  std::sort(chosen.begin(), chosen.end(), [](const auto& a, const auto& b) { return a.gap > b.gap; });
  return chosen;
}

} // namespace morphotex::core
