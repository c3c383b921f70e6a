#include "core/heat_geodesics.h"

#include "core/error.h"
#include "core/intrinsic_triangulation.h"
#include "core/mesh.h"
#include "core/operators.h"
#include "core/parallel.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>

namespace morphotex::core {

namespace {

/// One face's share of the integrated divergence of X = -grad u / |grad u|,
/// for `Lanes` sources side by side (SIMD where Lanes > 1). g: the face's
/// three hat gradients (x0 y0 x1 y1 x2 y2), a: its area; u*: the heat at
/// its corners, d*: their divergence sums. Corners are distinct vertices.
template <int Lanes>
void add_face_divergence(const double* g, double a, const double* u0, const double* u1, const double* u2,
                         double* d0, double* d1, double* d2) {
  using Lane = Eigen::Array<double, Lanes, 1>;
  const Eigen::Map<const Lane> U0(u0), U1(u1), U2(u2);
  const Lane gx = U0 * g[0] + U1 * g[2] + U2 * g[4];
  const Lane gy = U0 * g[1] + U1 * g[3] + U2 * g[5];
  const Lane len2 = gx * gx + gy * gy;
  // Times the area; a flat heat (len2 = 0) adds nothing.
  const Lane k = (len2 > 0).select(-a / (len2 > 0).select(len2, 1.0).sqrt(), 0.0);
  const Lane X0 = k * gx, X1 = k * gy;
  Eigen::Map<Lane>(d0) += X0 * g[0] + X1 * g[1];
  Eigen::Map<Lane>(d1) += X0 * g[2] + X1 * g[3];
  Eigen::Map<Lane>(d2) += X0 * g[4] + X1 * g[5];
}

} // namespace

struct HeatGeodesics::Factors {
  std::unique_ptr<LinearSolver> heat;    // M + t K
  std::unique_ptr<LinearSolver> poisson; // K + tiny I
  Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> grad; // #F by 6: 2D gradients of the three hat functions
  Eigen::VectorXd area;   // #F
  /// The union of the sparsity patterns factored so far (values 0): a shape
  /// whose triangulation flips edges seen before keeps CHOLMOD's ordering.
  Eigen::SparseMatrix<double> pattern;
};

HeatGeodesics::HeatGeodesics(LinearSolverKind solver) : factors_(std::make_unique<Factors>()) {
  factors_->heat = make_linear_solver(solver);
  factors_->poisson = make_linear_solver(solver);
}
HeatGeodesics::~HeatGeodesics() = default;

void HeatGeodesics::factor(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                           const std::vector<int>& vertex_component) {
  limit_blas_threads();
  vertex_component_ = vertex_component;
  V_ = V;
  // On the intrinsic Delaunay triangulation: every cotangent weight >= 0, so
  // that the heat and the Poisson solve have no negative lobes, and zero-area
  // faces (mollified) are harmless.
  const IntrinsicTriangulation intrinsic = IntrinsicTriangulation::build(V, F);
  F_ = intrinsic.F;
  const Eigen::Index nv = V.rows();
  const Eigen::SparseMatrix<double> K = intrinsic.cotan_stiffness(nv);
  const Eigen::VectorXd mass = intrinsic.vertex_areas(nv);
  const double h = intrinsic.lengths.mean();
  const double t = h * h;

  // Another shape flips other edges: its pattern is laid over the union of
  // the earlier ones (explicit zeros), so that only an edge never seen
  // before asks for a new ordering; the union is dropped when it grows 25 %
  // past the pattern itself (fill the factor would pay for on every solve).
  auto& fac = *factors_;
  // A grown union is ordered again: kept, the old ordering gave the 30 k
  // lion's factor 15 times the flops for 2 % more edges (a flipped edge can
  // join two vertices on either side of one of the ordering's separators).
  Eigen::SparseMatrix<double> structure = K;
  structure.coeffs().setZero();
  bool same_pattern = false;
  if (fac.pattern.rows() == nv) {
    Eigen::SparseMatrix<double> grown = fac.pattern + structure;
    same_pattern = grown.nonZeros() == fac.pattern.nonZeros();
    if (!same_pattern) fac.pattern = grown.nonZeros() <= 1.25 * structure.nonZeros() ? grown : structure;
  } else {
    fac.pattern = structure;
  }
  Eigen::SparseMatrix<double> heat = fac.pattern + t * K;
  Eigen::SparseMatrix<double> poisson = fac.pattern + K;
  const double shift = 1e-10 * std::max(1e-300, K.diagonal().mean());
  for (Eigen::Index v = 0; v < nv; ++v) {
    // A vertex of no face (no mass, no stiffness) is pinned: its row is the identity.
    heat.coeffRef(v, v) += mass(v) <= 1e-200 ? 1.0 : mass(v);
    poisson.coeffRef(v, v) += shift + (mass(v) <= 1e-200 ? 1.0 : 0.0);
  }
  factored_ = false;
  fac.heat->factor(heat, same_pattern, "heat geodesics (heat flow)");
  // Both systems have one pattern: one ordering serves them.
  if (!same_pattern) fac.poisson->set_ordering(fac.heat->ordering());
  fac.poisson->factor(poisson, same_pattern, "heat geodesics (the cotangent Laplacian)");

  // Gradients of the hat functions in each face's own plane (2D layout).
  fac.area = intrinsic.face_areas();
  const Eigen::MatrixXd layout = intrinsic.layouts();
  fac.grad.resize(F_.rows(), 6);
  for (Eigen::Index f = 0; f < F_.rows(); ++f) {
    const Eigen::Vector2d p0 = layout.block<1, 2>(f, 0).transpose(), p1 = layout.block<1, 2>(f, 2).transpose(),
                          p2 = layout.block<1, 2>(f, 4).transpose();
    const double twice_area = 2 * fac.area(f);
    if (!(twice_area > 0)) {
      fac.grad.row(f).setZero();
      continue;
    }
    // grad phi_k = perp(edge opposite k, counter-clockwise) / (2A), perp(x, y) = (-y, x)
    const auto perp = [](const Eigen::Vector2d& e) { return Eigen::Vector2d(-e.y(), e.x()); };
    fac.grad.row(f) << (perp(p2 - p1) / twice_area).transpose(), (perp(p0 - p2) / twice_area).transpose(),
        (perp(p1 - p0) / twice_area).transpose();
  }
  factored_ = true;
}

int HeatGeodesics::pattern_analyses() const { return factors_->heat->analyses(); }
int HeatGeodesics::orderings() const { return factors_->heat->orderings() + factors_->poisson->orderings(); }

Eigen::MatrixXd HeatGeodesics::distances(const std::vector<SurfacePoint>& sources, std::stop_token stop) const {
  assert(factored_);
  const Eigen::Index nv = static_cast<Eigen::Index>(vertex_component_.size()), nf = F_.rows();
  const Eigen::Index ns = static_cast<Eigen::Index>(sources.size());
  Eigen::MatrixXd D(nv, ns);
  const auto& fac = *factors_;
  constexpr Eigen::Index chunk = 32; // bounds the temporary memory to 32 columns
  for (Eigen::Index begin = 0; begin < ns; begin += chunk) {
    throw_if_cancelled(stop);
    const Eigen::Index cols = std::min(chunk, ns - begin);
    // Each #V-tall temporary is freed once the next is made (a solve's input and output are alive together).
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    RowMajor heat;
    {
      Eigen::MatrixXd delta = Eigen::MatrixXd::Zero(nv, cols);
      for (Eigen::Index s = 0; s < cols; ++s)
        for (int k = 0; k < 3; ++k) delta(sources[begin + s].vertices(k), s) += sources[begin + s].bary(k);
      Eigen::MatrixXd u = fac.heat->solve(delta);
      delta.resize(0, 0);
      heat = u;
    }

    // Normalised negative gradient per face, integrated divergence per vertex.
    // Faces outside, sources inside: each face's data is read once per chunk,
    // and the sources of a vertex sit next to each other (row-major).
    RowMajor div_rows = RowMajor::Zero(nv, cols);
    parallel_for(
        cols,
        [&](std::size_t c0, std::size_t c1) {
          for (Eigen::Index f = 0; f < nf; ++f) {
            const double a = fac.area(f);
            if (a <= 0) continue;
            const double* g = fac.grad.row(f).data();
            const Eigen::Index r0 = F_(f, 0), r1 = F_(f, 1), r2 = F_(f, 2);
            Eigen::Index s = c0;
            for (; s + 4 <= static_cast<Eigen::Index>(c1); s += 4)
              add_face_divergence<4>(g, a, &heat(r0, s), &heat(r1, s), &heat(r2, s), &div_rows(r0, s),
                                     &div_rows(r1, s), &div_rows(r2, s));
            for (; s < static_cast<Eigen::Index>(c1); ++s)
              add_face_divergence<1>(g, a, &heat(r0, s), &heat(r1, s), &heat(r2, s), &div_rows(r0, s),
                                     &div_rows(r1, s), &div_rows(r2, s));
          }
        },
        8);
    heat.resize(0, 0);
    Eigen::MatrixXd divergence = div_rows;
    div_rows.resize(0, 0);
    const Eigen::MatrixXd phi = fac.poisson->solve(divergence);
    divergence.resize(0, 0);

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
            // A point inside a face: its own corners are at their straight
            // distance (the geodesic inside the face), not at a blurred one.
            if ((src.bary.array() != 0).count() > 1) {
              const Eigen::RowVector3d x = src.bary(0) * V_.row(src.vertices(0)) +
                                           src.bary(1) * V_.row(src.vertices(1)) +
                                           src.bary(2) * V_.row(src.vertices(2));
              for (int k = 0; k < 3; ++k) D(src.vertices(k), begin + s) = (V_.row(src.vertices(k)) - x).norm();
            }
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
