#include "core/cameras.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <random>

using namespace morphotex::core;

namespace {

AffineCamera known_camera() {
  AffineCamera cam;
  cam.M << 210.0, -35.0, 18.0, 12.0, -190.0, 40.0;
  cam.c << 400.0, 310.0;
  return cam;
}

Eigen::MatrixXd random_points(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Eigen::MatrixXd X(n, 3);
  for (int i = 0; i < n; ++i) X.row(i) << u(rng), u(rng), u(rng);
  return X;
}

Eigen::MatrixXd project(const AffineCamera& cam, const Eigen::MatrixXd& X) {
  Eigen::MatrixXd P(X.rows(), 2);
  for (Eigen::Index j = 0; j < X.rows(); ++j) P.row(j) = cam.project(X.row(j).transpose()).transpose();
  return P;
}

} // namespace

TEST(LocalCameras, RecoverKnownAffineCameraExactly) {
  const AffineCamera truth = known_camera();
  const Eigen::MatrixXd X = random_points(9, 1);
  const Eigen::MatrixXd pixels = project(truth, X);
  // Arbitrary positive weights, as the geodesic weights would be.
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.1, 50.0);
  Eigen::MatrixXd W(300, 9);
  for (Eigen::Index k = 0; k < W.size(); ++k) W(k) = u(rng);
  const AffineCamera prior = fit_affine_camera(X, pixels, Eigen::VectorXd::Ones(9));
  Eigen::VectorXd energies;
  const Eigen::MatrixXd cameras = fit_local_cameras(W, X, pixels, prior, 1e-4, random_points(300, 7), &energies);
  for (Eigen::Index i = 0; i < cameras.rows(); ++i) {
    const AffineCamera cam = AffineCamera::unpack(cameras.row(i));
    ASSERT_LT((cam.M - truth.M).norm(), 1e-6) << "vertex " << i;
    ASSERT_LT((cam.c - truth.c).norm(), 1e-6) << "vertex " << i;
  }
  EXPECT_LT(energies.maxCoeff(), 1e-6);
}

TEST(LocalCameras, NearerFeaturesDominate) {
  // Two groups of features seen by two different cameras: a vertex that
  // weights the first group heavily gets (nearly) the first camera.
  const AffineCamera a = known_camera();
  AffineCamera b = a;
  b.c += Eigen::Vector2d(40, -25);
  const Eigen::MatrixXd X = random_points(12, 3);
  Eigen::MatrixXd pixels = project(a, X);
  pixels.bottomRows(6) = project(b, X.bottomRows(6));
  Eigen::MatrixXd W(1, 12);
  W << Eigen::RowVectorXd::Constant(6, 1e4), Eigen::RowVectorXd::Constant(6, 1e-2);
  const AffineCamera prior = fit_affine_camera(X, pixels, Eigen::VectorXd::Ones(12));
  const AffineCamera got = AffineCamera::unpack(fit_local_cameras(W, X, pixels, prior, 1e-4, X.topRows(1)).row(0));
  EXPECT_LT((got.c - a.c).norm(), 0.5);
}

TEST(LocalCameras, CoplanarFeaturesStaySolvable) {
  Eigen::MatrixXd X = random_points(6, 4);
  X.col(2).setZero(); // all in one plane: depth is undetermined by the data
  const Eigen::MatrixXd pixels = project(known_camera(), X);
  const AffineCamera prior = fit_affine_camera(X, pixels, Eigen::VectorXd::Ones(6));
  const Eigen::MatrixXd cams = fit_local_cameras(Eigen::MatrixXd::Constant(5, 6, 3.0), X, pixels, prior, 1e-4,
                                               X.row(0).replicate(5, 1));
  EXPECT_TRUE(cams.allFinite());
  const Eigen::MatrixXd uv = project_with_cameras(cams.topRows(1), X.topRows(1));
  EXPECT_LT((uv.row(0) - pixels.row(0)).norm(), 1e-6);
}

TEST(RobustCamera, IgnoresFeaturesThatMoved) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY())).toRotationMatrix();
  AffineCamera truth;
  truth.M.row(0) = 300 * R.row(0);
  truth.M.row(1) = -300 * R.row(1);
  truth.c << 320, 240;
  const Eigen::MatrixXd X = random_points(20, 5);
  Eigen::MatrixXd pixels = project(truth, X);
  pixels.topRows(5).rowwise() += Eigen::RowVector2d(60, 35); // a part that moved
  const RobustCameraFit fit = fit_robust_camera(X, pixels, CameraModel::ScaledOrthographic);
  EXPECT_LT((fit.camera.M - truth.M).norm(), 1e-3 * truth.M.norm());
  EXPECT_LT((fit.camera.c - truth.c).norm(), 0.05);
  EXPECT_LT(fit.weights.head(5).maxCoeff(), 1e-3);
  // The plain least-squares fit is pulled off by the moved part.
  const AffineCamera plain = fit_affine_camera(X, pixels, Eigen::VectorXd::Ones(20));
  EXPECT_GT((plain.c - truth.c).norm(), 5.0);
}

TEST(AffineCamera, ViewDirectionIsRightHanded) {
  AffineCamera cam;
  cam.M << 1, 0, 0, 0, 1, 0; // x right, y down: looks along +z
  EXPECT_NEAR((cam.view_direction() - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-12);
}

TEST(LocalCameras, ThePullTowardsThePriorNeverMovesAVertexOffItsFeature) {
  // A vertex on feature 0, weighting it far above the rest; the others'
  // pixels fit no affine camera, and the prior is 50 px off. The pull acts on
  // the linear part only, so the vertex's photo coordinate stays on its pixel.
  const Eigen::MatrixXd X = random_points(10, 9);
  Eigen::MatrixXd pixels = project(known_camera(), X);
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 8.0);
  for (Eigen::Index j = 1; j < pixels.rows(); ++j) pixels.row(j) += Eigen::RowVector2d(noise(rng), noise(rng));
  AffineCamera prior = fit_affine_camera(X, pixels, Eigen::VectorXd::Ones(10));
  prior.c += Eigen::Vector2d(50, -50);
  Eigen::MatrixXd W = Eigen::MatrixXd::Ones(1, 10);
  W(0, 0) = 1e6;
  const Eigen::MatrixXd cameras = fit_local_cameras(W, X, pixels, prior, 0.1, X.topRows(1));
  const Eigen::MatrixXd uv = project_with_cameras(cameras, X.topRows(1));
  EXPECT_LT((uv.row(0) - pixels.row(0)).norm(), 0.01);
}

// The energies after a deformation are evaluated term by term; the fit's come
// from its normal sums. They agree at the fit's own positions, noisy pixels,
// zero-weight rows and a regulariser included, and at moved positions they
// are the objective written out.
TEST(LocalCameras, EnergiesAtNewPositionsMatchTheObjective) {
  const Eigen::MatrixXd X = random_points(12, 3);
  Eigen::MatrixXd pixels = project(known_camera(), X);
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 3.0);
  for (Eigen::Index k = 0; k < pixels.size(); ++k) pixels(k) += noise(rng);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  Eigen::MatrixXd W(700, 12); // more rows than one block of the evaluation
  for (Eigen::Index k = 0; k < W.size(); ++k) W(k) = u(rng);
  W.row(5).setZero();
  const AffineCamera prior = fit_affine_camera(X, pixels, Eigen::VectorXd::Ones(12));
  const double tikhonov = 1e-2;
  Eigen::VectorXd fitted;
  const Eigen::MatrixXd cameras = fit_local_cameras(W, X, pixels, prior, tikhonov, random_points(700, 8), &fitted);
  const Eigen::VectorXd again = local_camera_energies(W, X, pixels, cameras, prior, tikhonov);
  ASSERT_EQ(again.size(), fitted.size());
  for (Eigen::Index i = 0; i < W.rows(); ++i)
    ASSERT_NEAR(again(i), fitted(i), 1e-9 * std::max(1.0, fitted(i))) << "vertex " << i;
  EXPECT_EQ(again(5), 0.0);

  const Eigen::MatrixXd moved = X + 0.05 * random_points(12, 9);
  const Eigen::VectorXd energies = local_camera_energies(W, moved, pixels, cameras, prior, tikhonov);
  for (const Eigen::Index i : {Eigen::Index{0}, Eigen::Index{255}, Eigen::Index{256}, Eigen::Index{699}}) {
    const AffineCamera cam = AffineCamera::unpack(cameras.row(i));
    double expected = tikhonov * W.row(i).sum() * (cam.M - prior.M).squaredNorm();
    for (Eigen::Index j = 0; j < X.rows(); ++j)
      expected += W(i, j) * (cam.project(moved.row(j).transpose()) - pixels.row(j).transpose()).squaredNorm();
    EXPECT_NEAR(energies(i), expected, 1e-9 * expected) << "vertex " << i;
  }
}
