// The deformation's math: the detail term's invariances, the low-rank photo
// update against a dense solve of the whole 3N system, coupled image axes,
// the closest rotation, SR-ARAP's smoothed rotations.
#include "core/deformation.h"
#include "core/operators.h"
#include "core/shapes.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <random>

using namespace morphotex::core;

namespace {

/// A capsule bent by 40 degrees: enough vertices for every term, small enough for a dense 3N solve.
struct Shape {
  Eigen::MatrixXd V0, V;
  Eigen::MatrixXi F;
  ShapeOperators operators;
};

const Shape& shape() {
  static const Shape s = [] {
    Shape out;
    const Mesh mesh = capsule(1.0, 0.3, 12, 10);
    out.V0 = mesh.V;
    out.F = mesh.F;
    out.V = bend_about_z(mesh.V, 0.7, 0.0, 0.4);
    out.operators = ShapeOperators::build(out.V0, out.F);
    return out;
  }();
  return s;
}

std::vector<std::uint8_t> all_movable() { return std::vector<std::uint8_t>(shape().V0.rows(), 1); }

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

/// A random point: a vertex or a point inside a face.
SurfacePoint random_point(std::mt19937& rng, const Eigen::MatrixXi& F) {
  std::uniform_int_distribution<int> face(0, static_cast<int>(F.rows()) - 1);
  std::uniform_real_distribution<double> u(0.05, 1.0);
  const int f = face(rng);
  if (u(rng) < 0.3) return SurfacePoint::at_vertex(F(f, 0));
  Eigen::Vector3d b(u(rng), u(rng), u(rng));
  return {F.row(f).transpose(), b / b.sum()};
}

/// Random constraints: any affine camera, any target, any positive semi-definite 2x2 weight (rank 1 or 2).
ConstraintSet random_constraints(std::mt19937& rng, int count, std::vector<ProjectionConstraint>* out = nullptr) {
  std::normal_distribution<double> n;
  ConstraintSet set;
  for (int k = 0; k < count; ++k) {
    ProjectionConstraint c;
    c.point = random_point(rng, shape().F);
    c.camera.M = 100 * Eigen::Matrix<double, 2, 3>::NullaryExpr([&] { return n(rng); });
    c.camera.c = Eigen::Vector2d(n(rng), n(rng)) * 50;
    c.target = Eigen::Vector2d(n(rng), n(rng)) * 50;
    const Eigen::Vector2d a(n(rng), n(rng));
    c.weight = k % 2 ? Eigen::Matrix2d(a * a.transpose() * 1e-3)
                     : Eigen::Matrix2d(a * a.transpose() * 1e-3 + 1e-4 * Eigen::Matrix2d::Identity());
    set.add(c);
    if (out) out->push_back(c);
  }
  return set;
}

/// The deformation of the Laplacian mode (no rotations: one linear solve) by a
/// dense solve of the whole 3N system, assembled from its definition.
Eigen::MatrixXd dense_laplacian_deformation(const Eigen::MatrixXd& start, const ConstraintSet& photo,
                                            const DeformSettings& settings) {
  const Shape& s = shape();
  const Eigen::Index n = s.V0.rows();
  const Eigen::MatrixXd K = Eigen::MatrixXd(s.operators.cotan);
  const Eigen::MatrixXd detail = K * s.operators.mass.cwiseInverse().asDiagonal() * K;
  const Eigen::MatrixXd A = (1 - settings.alpha) * detail + settings.anchor * Eigen::MatrixXd(s.operators.mass.asDiagonal());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3 * n, 3 * n); // unknowns ordered x0 y0 z0 x1 ...
  Eigen::VectorXd b = Eigen::VectorXd::Zero(3 * n);
  const Eigen::MatrixXd rest = detail * s.V0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      for (Eigen::Index j = 0; j < n; ++j) H(3 * i + a, 3 * j + a) = A(i, j);
      b(3 * i + a) = (1 - settings.alpha) * rest(i, a) + settings.anchor * s.operators.mass(i) * start(i, a);
    }
  for (const auto& t : photo.terms())
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) {
        const int vp = t.point.vertices(p), vq = t.point.vertices(q);
        H.block<3, 3>(3 * vp, 3 * vq) += settings.alpha * t.point.bary(p) * t.point.bary(q) * t.Q;
      }
  for (const auto& t : photo.terms())
    for (int p = 0; p < 3; ++p) b.segment<3>(3 * t.point.vertices(p)) += settings.alpha * t.point.bary(p) * t.r;
  const Eigen::VectorXd x = H.ldlt().solve(b);
  Eigen::MatrixXd out(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) out.row(i) = x.segment<3>(3 * i).transpose();
  return out;
}

class DeformationSolvers : public ::testing::TestWithParam<LinearSolverKind> {};

} // namespace

TEST(Deformation, DetailTermIsInvariantUnderRigidMotions) {
  const Shape& s = shape();
  std::mt19937 rng(3);
  const Eigen::Matrix3d R = random_rotation(rng);
  const Eigen::MatrixXd moved = (s.V0 * R.transpose()).rowwise() + Eigen::RowVector3d(0.3, -2.0, 5.0);
  for (DeformMode mode : {DeformMode::Arap, DeformMode::SrArap}) {
    DeformSettings settings;
    settings.mode = mode;
    const Deformer deformer(s.V0, s.operators, all_movable(), settings);
    // SR-ARAP's sweep reads its neighbours' rotations: R everywhere must be its fixed point.
    const auto rotations = mode == DeformMode::Arap ? deformer.fit_rotations(moved, {})
                                                    : deformer.fit_rotations(moved, std::vector<Eigen::Matrix3d>(s.V0.rows(), R));
    EXPECT_NEAR(deformer.detail_energy(moved, rotations), 0.0, 1e-9) << "mode " << static_cast<int>(mode);
    for (const auto& r : rotations) ASSERT_LT((r - R).norm(), 1e-6);
    // And a real deformation costs something.
    EXPECT_GT(deformer.detail_energy(s.V, deformer.fit_rotations(s.V, {})), 1e-4);
  }
  DeformSettings laplacian;
  laplacian.mode = DeformMode::Laplacian;
  const Deformer deformer(s.V0, s.operators, all_movable(), laplacian);
  const Eigen::MatrixXd shifted = s.V0.rowwise() + Eigen::RowVector3d(1, 2, 3);
  EXPECT_NEAR(deformer.detail_energy(shifted, {}), 0.0, 1e-9); // Laplacian coordinates: translations only
}

TEST_P(DeformationSolvers, LowRankUpdateMatchesADenseSolveOfTheWhole3NSystem) {
  const Shape& s = shape();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 4; ++trial) {
    DeformSettings settings;
    settings.mode = DeformMode::Laplacian;
    settings.alpha = trial == 0 ? 0.2 : 0.7;
    settings.linear_solver = GetParam();
    const Deformer deformer(s.V0, s.operators, all_movable(), settings);
    const ConstraintSet photo = random_constraints(rng, 5 + 9 * trial);
    const Eigen::MatrixXd got = deformer.deform(s.V, {}, photo).V;
    const Eigen::MatrixXd want = dense_laplacian_deformation(s.V, photo, settings);
    // The random cameras make the system ill-conditioned: both solves agree to ~1e-9 relative.
    EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-8 * want.cwiseAbs().maxCoeff()) << "trial " << trial;
  }
}

TEST_P(DeformationSolvers, EditedConstraintSetsReuseColumnsAndStayExact) {
  const Shape& s = shape();
  std::mt19937 rng(5);
  DeformSettings settings;
  settings.mode = DeformMode::Laplacian;
  settings.linear_solver = GetParam();
  const Deformer deformer(s.V0, s.operators, all_movable(), settings);
  std::vector<ProjectionConstraint> constraints;
  (void)random_constraints(rng, 12, &constraints);
  for (int edit = 0; edit < 4; ++edit) {
    // Drop one, add one, move a target: the cached columns of the others must still fit.
    constraints.erase(constraints.begin() + edit);
    std::vector<ProjectionConstraint> extra;
    (void)random_constraints(rng, 1, &extra);
    constraints.push_back(extra[0]);
    constraints[0].target += Eigen::Vector2d(3, -4);
    ConstraintSet photo;
    for (const auto& c : constraints) photo.add(c);
    const Eigen::MatrixXd got = deformer.deform(s.V, {}, photo).V;
    const Eigen::MatrixXd want = dense_laplacian_deformation(s.V, photo, settings);
    EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-9 * want.cwiseAbs().maxCoeff()) << "edit " << edit;
  }
}

// The outline term's points come and go every step: a point dropped keeps its
// column for a while (no new back-substitution when it comes back), the
// columns are reused in any order, and the solve stays exact throughout.
TEST_P(DeformationSolvers, APointDroppedAndTakenAgainKeepsItsColumnAndStaysExact) {
  const Shape& s = shape();
  std::mt19937 rng(5);
  DeformSettings settings;
  settings.mode = DeformMode::Laplacian;
  settings.linear_solver = GetParam();
  const Deformer deformer(s.V0, s.operators, all_movable(), settings);
  std::vector<ProjectionConstraint> all;
  (void)random_constraints(rng, 14, &all);
  const auto solve_exactly = [&](const std::vector<ProjectionConstraint>& constraints, const char* what) {
    ConstraintSet photo;
    for (const auto& c : constraints) photo.add(c);
    const Eigen::MatrixXd got = deformer.deform(s.V, {}, photo).V;
    const Eigen::MatrixXd want = dense_laplacian_deformation(s.V, photo, settings);
    EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-9 * want.cwiseAbs().maxCoeff()) << what;
  };
  const std::vector<ProjectionConstraint> first(all.begin(), all.begin() + 10);
  solve_exactly(first, "the first 10");
  EXPECT_EQ(deformer.columns_solved(), 10u);
  // Four dropped, the rest in reverse order.
  std::vector<ProjectionConstraint> fewer(first.begin() + 4, first.end());
  std::reverse(fewer.begin(), fewer.end());
  solve_exactly(fewer, "six of them, reversed");
  EXPECT_EQ(deformer.columns_solved(), 10u) << "six known points";
  // The dropped ones back, shuffled in among new ones: more points than before.
  std::vector<ProjectionConstraint> more = fewer;
  more.insert(more.begin() + 2, first.begin(), first.begin() + 4);
  more.insert(more.begin() + 5, all.begin() + 10, all.end());
  solve_exactly(more, "the ten and four new ones");
  EXPECT_EQ(deformer.columns_solved(), 14u) << "the four dropped ones come back without a back-substitution";
}

INSTANTIATE_TEST_SUITE_P(Solvers, DeformationSolvers,
                         ::testing::Values(LinearSolverKind::Cholmod, LinearSolverKind::SimplicialLdlt),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(Deformation, APointToLineConstraintMovesThePointOnlyAcrossTheLine) {
  const Shape& s = shape();
  DeformSettings settings;
  settings.mode = DeformMode::Laplacian;
  settings.alpha = 0.9;
  const Deformer deformer(s.V0, s.operators, all_movable(), settings);
  const int v = 7;
  ProjectionConstraint c;
  c.point = SurfacePoint::at_vertex(v);
  c.camera.M << 0.6, 0.8, 0, -0.8, 0.6, 0; // a rotated frame: the image axes couple x and y
  c.camera.c = Eigen::Vector2d::Zero();
  const Eigen::Vector2d n = Eigen::Vector2d(1, 1).normalized(); // the line's normal, in the image
  const Eigen::Vector2d now = c.camera.project(s.V0.row(v).transpose());
  c.target = now + 0.2 * n + 5.0 * Eigen::Vector2d(-n.y(), n.x()); // across by 0.2, far along the line
  c.weight = 1e4 * n * n.transpose();
  ConstraintSet photo;
  photo.add(c);
  const Eigen::MatrixXd moved = deformer.deform(s.V0, {}, photo).V;
  const Eigen::Vector2d delta = c.camera.project(moved.row(v).transpose()) - now;
  EXPECT_NEAR(delta.dot(n), 0.2, 0.02);                        // pulled onto the line
  EXPECT_LT(std::abs(delta.dot(Eigen::Vector2d(-n.y(), n.x()))), 0.02); // not along it
  // The same residual as a dense solve of the coupled system.
  EXPECT_LT((moved - dense_laplacian_deformation(s.V0, photo, settings)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Deformation, ConstraintsOnOnePointAddUpToOneTermOfTheirEnergy) {
  const Shape& s = shape();
  std::mt19937 rng(2);
  std::vector<ProjectionConstraint> constraints;
  ConstraintSet set = random_constraints(rng, 3, &constraints);
  const std::vector<ProjectionConstraint> first = constraints;
  for (auto c : first) { // again, on the same points: no new terms
    c.target.x() += 1;
    set.add(c);
    constraints.push_back(c);
  }
  EXPECT_EQ(set.terms().size(), 3u);
  double direct = 0;
  for (const auto& c : constraints) {
    const Eigen::Vector2d r = c.camera.project(c.point.position(s.V)) - c.target;
    direct += r.dot(c.weight * r);
  }
  EXPECT_NEAR(set.energy(s.V), direct, 1e-9 * direct);
}

TEST(Deformation, ClosestRotationTurnsReflectionsAndSingularMatricesIntoRotations) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n;
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, 1, -1).asDiagonal();
  for (int k = 0; k < 50; ++k) {
    Eigen::Matrix3d C;
    if (k % 3 == 0) C = random_rotation(rng) * flip * Eigen::Vector3d(3, 2, 1).asDiagonal(); // a reflection
    else if (k % 3 == 1) C = Eigen::Vector3d(n(rng), n(rng), n(rng)) * Eigen::RowVector3d(n(rng), n(rng), n(rng)); // rank 1
    else C = Eigen::Matrix3d::NullaryExpr([&] { return n(rng); });
    const Eigen::Matrix3d R = closest_rotation(C);
    ASSERT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-9) << "k " << k;
    ASSERT_NEAR(R.determinant(), 1.0, 1e-9) << "k " << k;
    // No rotation nearby does better at maximising tr(R^T C).
    for (int t = 0; t < 20; ++t) {
      const Eigen::Matrix3d near = Eigen::AngleAxisd(0.05, Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized()).toRotationMatrix() * R;
      ASSERT_LE((near.transpose() * C).trace(), (R.transpose() * C).trace() + 1e-9) << "k " << k;
    }
  }
  // A rotation is its own closest rotation (the fast path).
  const Eigen::Matrix3d R = random_rotation(rng);
  EXPECT_LT((closest_rotation(2.5 * R) - R).norm(), 1e-12);
}

TEST(Deformation, SrArapRotationsAreSmootherThanAraps) {
  const Shape& s = shape();
  const auto roughness = [&](const std::vector<Eigen::Matrix3d>& rotations) {
    double sum = 0;
    for (Eigen::Index f = 0; f < s.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) sum += (rotations[s.F(f, k)] - rotations[s.F(f, (k + 1) % 3)]).squaredNorm();
    return sum;
  };
  DeformSettings arap, sr;
  arap.mode = DeformMode::Arap;
  arap.bending = 0;
  sr.mode = DeformMode::SrArap;
  sr.bending = 0.05;
  // A noisy bend: ARAP's rotations follow the noise, SR-ARAP's are smoothed.
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0, 0.01);
  const Eigen::MatrixXd noisy = s.V + Eigen::MatrixXd::NullaryExpr(s.V.rows(), 3, [&] { return n(rng); });
  const Deformer a(s.V0, s.operators, all_movable(), arap);
  const Deformer b(s.V0, s.operators, all_movable(), sr);
  std::vector<Eigen::Matrix3d> smoothed = b.fit_rotations(noisy, {});
  for (int sweep = 0; sweep < 5; ++sweep) smoothed = b.fit_rotations(noisy, smoothed);
  EXPECT_LT(roughness(smoothed), 0.7 * roughness(a.fit_rotations(noisy, {})));
  // Each sweep lowers SR-ARAP's own energy (block coordinate descent).
  const auto once = b.fit_rotations(noisy, {});
  EXPECT_LE(b.detail_energy(noisy, smoothed), b.detail_energy(noisy, once) + 1e-12);
}

// As-similar-as-possible: a part that grows uniformly costs nothing, where
// ARAP charges it as stretch; and pulled towards a larger copy of itself the
// shape gets there, keeping its proportions.
TEST(Deformation, AsapTakesAUniformlyScaledShapeAtNoDetailCost) {
  const Shape& s = shape();
  DeformSettings arap, asap;
  arap.mode = DeformMode::Arap;
  asap.mode = DeformMode::Asap;
  asap.scale_prior = 0; // nothing pulls the size back here
  std::mt19937 rng(4);
  const Eigen::Matrix3d R = random_rotation(rng);
  const Eigen::MatrixXd grown = 1.3 * s.V0 * R.transpose();
  const Deformer a(s.V0, s.operators, all_movable(), arap);
  const Deformer b(s.V0, s.operators, all_movable(), asap);
  const auto transforms = b.fit_rotations(grown, {});
  for (std::size_t i = 0; i < transforms.size(); i += 17)
    EXPECT_NEAR(std::cbrt(transforms[i].determinant()), 1.3, 1e-6) << "vertex " << i;
  const double scale = (s.V0.colwise().maxCoeff() - s.V0.colwise().minCoeff()).squaredNorm();
  EXPECT_LT(b.detail_energy(grown, transforms), 1e-9 * scale);
  EXPECT_GT(a.detail_energy(grown, a.fit_rotations(grown, {})), 1e-3 * scale) << "ARAP pays for the growth";
}

TEST(Deformation, AsapFollowsFeaturesThatAskForALargerShape) {
  const Shape& s = shape();
  const Eigen::MatrixXd target = 1.4 * s.V0;
  // Every 7th vertex seen by an orthographic camera along z, pulled to the larger copy's projection.
  ConstraintSet features;
  AffineCamera camera;
  camera.M << 1, 0, 0, 0, 1, 0;
  camera.c.setZero();
  for (Eigen::Index v = 0; v < s.V0.rows(); v += 7)
    features.add({SurfacePoint::at_vertex(static_cast<int>(v)), camera, target.row(v).head<2>().transpose()});
  const auto solve = [&](DeformMode mode) {
    DeformSettings settings;
    settings.mode = mode;
    settings.alpha = 0.8;
    const Deformer d(s.V0, s.operators, all_movable(), settings);
    Eigen::MatrixXd V = s.V0;
    std::vector<Eigen::Matrix3d> rotations;
    for (int round = 0; round < 30; ++round) {
      auto result = d.deform(V, rotations, features);
      V = std::move(result.V);
      rotations = std::move(result.rotations);
    }
    return V;
  };
  const auto error = [&](const Eigen::MatrixXd& V) { // in the image plane, over every vertex
    return (V.leftCols<2>() - target.leftCols<2>()).rowwise().norm().mean();
  };
  const double arap = error(solve(DeformMode::Arap)), asap = error(solve(DeformMode::Asap));
  EXPECT_LT(asap, 0.5 * arap) << "asap " << asap << ", arap " << arap;
}
