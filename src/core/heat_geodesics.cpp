#include "core/heat_geodesics.h"

#include "core/error.h"
#include "core/mesh.h"
#include "core/operators.h"
#include "core/parallel.h"
#include "core/sparse_cholesky.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>

namespace morphotex::core {

struct HeatGeodesics::Factors {
  SparseCholesky heat;    // M + t K
  SparseCholesky poisson; // K + tiny I
  Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor> grad; // #F by 9: gradients of the three hat functions
  Eigen::VectorXd area;   // #F
  bool analyzed = false;
};

HeatGeodesics::HeatGeodesics() : factors_(std::make_unique<Factors>()) {}
HeatGeodesics::~HeatGeodesics() = default;

void HeatGeodesics::factor(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                           const std::vector<int>& vertex_component) {
  limit_blas_threads();
  F_ = F;
  vertex_component_ = vertex_component;
  const Eigen::SparseMatrix<double> K = cotan_stiffness(V, F);
  const Eigen::VectorXd mass = vertex_areas(V, F);
  const double h = mean_edge_length(V, F);
  const double t = h * h;

  Eigen::SparseMatrix<double> heat = t * K;
  Eigen::SparseMatrix<double> poisson = K;
  const double shift = 1e-10 * std::max(1e-300, K.diagonal().mean());
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    heat.coeffRef(v, v) += mass(v);
    poisson.coeffRef(v, v) += shift + (mass(v) <= 1e-200 ? 1.0 : 0.0);
  }
  auto& fac = *factors_;
  if (!fac.analyzed || fac.heat.rows() != heat.rows()) {
    fac.heat.analyzePattern(heat);
    fac.poisson.analyzePattern(poisson);
    fac.analyzed = true;
  }
  fac.heat.factorize(heat);
  fac.poisson.factorize(poisson);
  if (fac.heat.info() != Eigen::Success || fac.poisson.info() != Eigen::Success)
    throw SolverError("heat geodesics: the cotangent Laplacian could not be factored");

  fac.area = face_areas(V, F);
  fac.grad.resize(F.rows(), 9);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
    const Eigen::Vector3d n = (p1 - p0).cross(p2 - p0);
    const double twice_area = n.norm();
    if (twice_area <= 0) {
      fac.grad.row(f).setZero();
      continue;
    }
    const Eigen::Vector3d unit = n / twice_area;
    // grad phi_k = n x (edge opposite k, counter-clockwise) / (2A)
    const Eigen::Vector3d g0 = unit.cross(p2 - p1) / twice_area;
    const Eigen::Vector3d g1 = unit.cross(p0 - p2) / twice_area;
    const Eigen::Vector3d g2 = unit.cross(p1 - p0) / twice_area;
    fac.grad.row(f) << g0.transpose(), g1.transpose(), g2.transpose();
  }
  factored_ = true;
}

Eigen::MatrixXd HeatGeodesics::distances(const std::vector<SurfacePoint>& sources) const {
  assert(factored_);
  const Eigen::Index nv = static_cast<Eigen::Index>(vertex_component_.size()), nf = F_.rows();
  const Eigen::Index ns = static_cast<Eigen::Index>(sources.size());
  Eigen::MatrixXd D(nv, ns);
  const auto& fac = *factors_;
  constexpr Eigen::Index chunk = 32; // bounds the temporary memory to 32 columns
  for (Eigen::Index begin = 0; begin < ns; begin += chunk) {
    const Eigen::Index cols = std::min(chunk, ns - begin);
    Eigen::MatrixXd delta = Eigen::MatrixXd::Zero(nv, cols);
    for (Eigen::Index s = 0; s < cols; ++s)
      for (int k = 0; k < 3; ++k) delta(sources[begin + s].vertices(k), s) += sources[begin + s].bary(k);
    const Eigen::MatrixXd u = fac.heat.solve(delta);

    // Normalised negative gradient per face, integrated divergence per vertex.
    // Faces outside, sources inside: each face's data is read once per chunk,
    // and the sources of a vertex sit next to each other (row-major).
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const RowMajor heat = u;
    RowMajor div_rows = RowMajor::Zero(nv, cols);
    parallel_for(
        cols,
        [&](std::size_t c0, std::size_t c1) {
          const Eigen::Index width = static_cast<Eigen::Index>(c1 - c0);
          for (Eigen::Index f = 0; f < nf; ++f) {
            const double a = fac.area(f);
            if (a <= 0) continue;
            const double* g = fac.grad.row(f).data();
            const double* u0 = &heat(F_(f, 0), c0);
            const double* u1 = &heat(F_(f, 1), c0);
            const double* u2 = &heat(F_(f, 2), c0);
            double* d0 = &div_rows(F_(f, 0), c0);
            double* d1 = &div_rows(F_(f, 1), c0);
            double* d2 = &div_rows(F_(f, 2), c0);
            for (Eigen::Index s = 0; s < width; ++s) {
              const double gx = u0[s] * g[0] + u1[s] * g[3] + u2[s] * g[6];
              const double gy = u0[s] * g[1] + u1[s] * g[4] + u2[s] * g[7];
              const double gz = u0[s] * g[2] + u1[s] * g[5] + u2[s] * g[8];
              const double len2 = gx * gx + gy * gy + gz * gz;
              if (len2 <= 0) continue;
              const double k = -a / std::sqrt(len2); // X = -grad / |grad|, times the area
              const double X0 = k * gx, X1 = k * gy, X2 = k * gz;
              d0[s] += X0 * g[0] + X1 * g[1] + X2 * g[2];
              d1[s] += X0 * g[3] + X1 * g[4] + X2 * g[5];
              d2[s] += X0 * g[6] + X1 * g[7] + X2 * g[8];
            }
          }
        },
        8);
    const Eigen::MatrixXd divergence = div_rows;
    const Eigen::MatrixXd phi = fac.poisson.solve(divergence);

    parallel_for(
        cols,
        [&](std::size_t c0, std::size_t c1) {
          for (std::size_t s = c0; s < c1; ++s) {
            const SurfacePoint& src = sources[begin + s];
            const double at_source = src.bary(0) * phi(src.vertices(0), s) + src.bary(1) * phi(src.vertices(1), s) +
                                     src.bary(2) * phi(src.vertices(2), s);
            const int component = vertex_component_[src.vertices(0)];
            for (Eigen::Index v = 0; v < nv; ++v)
              D(v, begin + s) = vertex_component_[v] == component ? std::max(0.0, phi(v, s) - at_source)
                                                                  : std::numeric_limits<double>::infinity();
          }
        },
        1);
  }
  return D;
}

Eigen::MatrixXd heat_geodesic_distances(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                        const std::vector<SurfacePoint>& sources) {
  HeatGeodesics heat;
  heat.factor(V, F, connected_components(Mesh{V, F}).vertex_component);
  return heat.distances(sources);
}

} // namespace morphotex::core
