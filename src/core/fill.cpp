#include "core/fill.h"

#include "core/error.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <queue>

namespace morphotex::core {

Eigen::Vector3f sample_photo(const PhotoPixels& photo, const Eigen::Vector2d& pixel) {
  if (photo.width <= 0 || photo.height <= 0 || !photo.rgba) return Eigen::Vector3f::Constant(0.5f);
  const double x = std::clamp(pixel.x() - 0.5, 0.0, photo.width - 1.0);
  const double y = std::clamp(pixel.y() - 0.5, 0.0, photo.height - 1.0);
  if (!std::isfinite(x) || !std::isfinite(y)) return Eigen::Vector3f::Constant(0.5f);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, photo.width - 1), y1 = std::min(y0 + 1, photo.height - 1);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const auto at = [&](int px, int py) -> Eigen::Vector3f { // a value: an Eigen expression would outlive its operand
    const std::uint8_t* p = photo.rgba + (static_cast<std::size_t>(py) * photo.width + px) * 4;
    return Eigen::Vector3f(p[0], p[1], p[2]) / 255.0f;
  };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) + fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
}

SurfaceFill fill_surface(const Eigen::MatrixXi& F, Eigen::Index vertex_count, const std::vector<std::int8_t>& face_photo,
                         const std::vector<const Eigen::MatrixXd*>& uvs, const std::vector<PhotoPixels>& photos,
                         const std::vector<Eigen::Array3f>& gains, const std::vector<Eigen::Array3f>& offsets) {
  const Eigen::Index n = vertex_count;
  SurfaceFill out;
  out.colour = Eigen::MatrixXf::Zero(n, 3);
  out.coloured.assign(static_cast<std::size_t>(n), 0);
  out.filled.assign(static_cast<std::size_t>(F.rows()), 0);

  // The photos' colours at the vertices of the faces that wear them.
  Eigen::VectorXf count = Eigen::VectorXf::Zero(n);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int k = face_photo[static_cast<std::size_t>(f)];
    if (k < 0 || static_cast<std::size_t>(k) >= uvs.size() || static_cast<std::size_t>(k) >= photos.size()) continue;
    for (int c = 0; c < 3; ++c) {
      const int v = F(f, c);
      Eigen::Array3f colour =
          sample_photo(photos[static_cast<std::size_t>(k)], uvs[static_cast<std::size_t>(k)]->row(v).transpose()).array();
      if (static_cast<std::size_t>(k) < gains.size() && static_cast<std::size_t>(k) < offsets.size())
        colour = (gains[static_cast<std::size_t>(k)] * colour + offsets[static_cast<std::size_t>(k)]).max(0.0f).min(1.0f);
      out.colour.row(v) += colour.matrix().transpose();
      count(v) += 1;
    }
  }
  std::vector<int> unknown_index(static_cast<std::size_t>(n), -1);
  for (Eigen::Index v = 0; v < n; ++v)
    if (count(v) > 0) {
      out.colour.row(v) /= count(v);
      out.coloured[static_cast<std::size_t>(v)] = 1;
    }

  // Neighbours by edge, and which uncoloured vertices a coloured one reaches
  // (the others have nothing to take a colour from: their part of the mesh
  // wears no photo, and the system would be singular there).
  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(n));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = F(f, c), b = F(f, (c + 1) % 3);
      neighbours[static_cast<std::size_t>(a)].push_back(b);
      neighbours[static_cast<std::size_t>(b)].push_back(a);
    }
  for (auto& list : neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  std::vector<std::uint8_t> reached(out.coloured);
  std::queue<int> front;
  for (Eigen::Index v = 0; v < n; ++v)
    if (reached[static_cast<std::size_t>(v)]) front.push(static_cast<int>(v));
  while (!front.empty()) {
    const int v = front.front();
    front.pop();
    for (const int w : neighbours[static_cast<std::size_t>(v)])
      if (!reached[static_cast<std::size_t>(w)]) reached[static_cast<std::size_t>(w)] = 1, front.push(w);
  }
  int unknowns = 0;
  for (Eigen::Index v = 0; v < n; ++v)
    if (reached[static_cast<std::size_t>(v)] && !out.coloured[static_cast<std::size_t>(v)])
      unknown_index[static_cast<std::size_t>(v)] = unknowns++;

  if (unknowns > 0) {
    // The graph Laplacian on the unknowns: degree x_u - sum of neighbours = 0,
    // the coloured neighbours on the right-hand side.
    std::vector<Eigen::Triplet<double>> entries;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns, 3);
    for (Eigen::Index v = 0; v < n; ++v) {
      const int u = unknown_index[static_cast<std::size_t>(v)];
      if (u < 0) continue;
      const auto& list = neighbours[static_cast<std::size_t>(v)];
      entries.emplace_back(u, u, static_cast<double>(list.size()));
      for (const int w : list) {
        const int j = unknown_index[static_cast<std::size_t>(w)];
        if (j >= 0)
          entries.emplace_back(u, j, -1.0);
        else
          rhs.row(u) += out.colour.row(w).cast<double>();
      }
    }
    Eigen::SparseMatrix<double> L(unknowns, unknowns);
    L.setFromTriplets(entries.begin(), entries.end());
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
    if (solver.info() != Eigen::Success) throw SolverError("fill: the diffusion's matrix could not be factored");
    const Eigen::MatrixXd x = solver.solve(rhs);
    for (Eigen::Index v = 0; v < n; ++v)
      if (const int u = unknown_index[static_cast<std::size_t>(v)]; u >= 0) {
        out.colour.row(v) = x.row(u).cast<float>().cwiseMax(0.0f).cwiseMin(1.0f);
        out.coloured[static_cast<std::size_t>(v)] = 1;
      }
  }
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    out.filled[static_cast<std::size_t>(f)] = face_photo[static_cast<std::size_t>(f)] < 0 &&
                                              out.coloured[static_cast<std::size_t>(F(f, 0))] &&
                                              out.coloured[static_cast<std::size_t>(F(f, 1))] &&
                                              out.coloured[static_cast<std::size_t>(F(f, 2))];
  return out;
}

} // namespace morphotex::core
