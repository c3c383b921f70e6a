#include "core/visibility.h"

#include "core/operators.h"
#include "core/parallel.h"
#include "core/raster.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <numbers>

namespace morphotex::core {

double depth_tolerance(const VisibilitySettings& settings, double mean_edge_length, double camera_scale) {
  return (settings.depth_tolerance > 0 ? settings.depth_tolerance : 2.0 * mean_edge_length) +
         2.0 * std::tan(settings.grazing_angle_degrees * std::numbers::pi / 180.0) / std::max(1e-12, camera_scale);
}

std::vector<std::uint8_t> textured_faces(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                         const Eigen::MatrixXd& cameras, const Eigen::MatrixXd& uv,
                                         const AffineCamera& global, int width, int height,
                                         const VisibilitySettings& settings, const std::vector<std::uint8_t>& alpha,
                                         const std::vector<std::uint8_t>& vertex_allowed) {
  const Eigen::Index nf = F.rows();
  const Eigen::MatrixXd N = face_normals(V, F);
  const double cos_limit = std::cos(settings.grazing_angle_degrees * std::numbers::pi / 180.0);

  // Each vertex's own camera's viewing direction, once (a vertex is in about six faces).
  std::vector<Eigen::Vector3d> vertex_view(static_cast<std::size_t>(V.rows()));
  parallel_for(vertex_view.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v)
      vertex_view[v] = AffineCamera::unpack(cameras.row(static_cast<Eigen::Index>(v))).view_direction();
  });

  // Every test but the depth, per face; a face that passes them probes the
  // depth at the pixel of its centre.
  const Eigen::Vector3d view = global.view_direction();
  constexpr int no_probe = -1;
  std::vector<int> probe_pixel(static_cast<std::size_t>(nf), no_probe);
  parallel_for(nf, [&](std::size_t begin, std::size_t end) {
    for (std::size_t f = begin; f < end; ++f) {
      const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
      if (!vertex_allowed.empty() && !(vertex_allowed[a] && vertex_allowed[b] && vertex_allowed[c])) continue;
      Eigen::Vector3d d = vertex_view[a] + vertex_view[b] + vertex_view[c];
      if (d.norm() <= 0) continue;
      d.normalize();
      if (-N.row(f).dot(d) < cos_limit) continue; // back-facing or grazing
      const Eigen::Vector3d centre = (V.row(a) + V.row(b) + V.row(c)).transpose() / 3.0;
      const Eigen::Vector2d p = global.project(centre);
      // Range first, then the cast (a far-off projection must not overflow int).
      if (!(p.x() >= 0 && p.y() >= 0 && p.x() < width && p.y() < height)) continue;
      const Eigen::Vector2d q = (uv.row(a) + uv.row(b) + uv.row(c)).transpose() / 3.0;
      if (!(q.x() >= 0 && q.y() >= 0 && q.x() < width && q.y() < height)) continue;
      const int qx = static_cast<int>(q.x()), qy = static_cast<int>(q.y());
      if (!alpha.empty() && alpha[static_cast<std::size_t>(qy) * width + qx] < 128) continue;
      // In 64 bits: DepthProbes refuses a grid whose indices do not fit an int.
      probe_pixel[f] = static_cast<int>(static_cast<std::int64_t>(p.y()) * width + static_cast<std::int64_t>(p.x()));
    }
  });

  // Depth under the global camera (distance along its viewing direction),
  // nearest of every face, read only where a face asks.
  std::vector<int> probed_faces, pixels;
  for (Eigen::Index f = 0; f < nf; ++f)
    if (probe_pixel[f] != no_probe) probed_faces.push_back(static_cast<int>(f)), pixels.push_back(probe_pixel[f]);
  if (probed_faces.empty()) return std::vector<std::uint8_t>(static_cast<std::size_t>(nf), 0);
  DepthProbes depth(width, height, pixels);
  Eigen::MatrixXd projected(V.rows(), 2);
  const Eigen::VectorXd vertex_depth = V * view;
  for (Eigen::Index v = 0; v < V.rows(); ++v) projected.row(v) = global.project(V.row(v).transpose()).transpose();
  for (Eigen::Index f = 0; f < nf; ++f)
    depth.draw(projected.row(F(f, 0)), projected.row(F(f, 1)), projected.row(F(f, 2)),
               Eigen::Vector3d(vertex_depth(F(f, 0)), vertex_depth(F(f, 1)), vertex_depth(F(f, 2))));

  const double tolerance = depth_tolerance(settings, settings.depth_tolerance > 0 ? 0.0 : mean_edge_length(V, F),
                                           global.scale());
  std::vector<std::uint8_t> textured(nf, 0);
  for (std::size_t i = 0; i < probed_faces.size(); ++i) {
    const int f = probed_faces[i];
    const Eigen::Vector3d centre = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
    if (centre.dot(view) <= depth.at(i) + tolerance) textured[f] = 1; // else hidden
  }
  return textured;
}

} // namespace morphotex::core
