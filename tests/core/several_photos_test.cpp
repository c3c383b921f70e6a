// Several photos in one solve: each photo a term of its own, one shape that all of them agree on.
#include "core/error.h"
#include "core/operators.h"
#include "core/shapes.h"
#include "core/solver.h"
#include "core/synthetic_scene.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <numbers>
#include <random>

#include <unistd.h>

using namespace morphotex::core;
using morphotex::InputError;

namespace {

/// The capsule bent by `degrees` in depth (in its x-z plane): a front view
/// sees the bend only as a shorter tube, a side view sees it whole.
Eigen::MatrixXd bend_in_depth(const Eigen::MatrixXd& V, double degrees) {
  Eigen::MatrixXd swapped = V;
  swapped.col(1) = V.col(2);
  swapped.col(2) = V.col(1);
  Eigen::MatrixXd bent = bend_about_z(swapped, degrees * std::numbers::pi / 180.0, 0.25, 0.3);
  Eigen::MatrixXd out = bent;
  out.col(1) = bent.col(2);
  out.col(2) = bent.col(1);
  return out;
}

struct TwoViews {
  SyntheticScene front, side;
};

TwoViews two_views(double degrees, int features) {
  const Mesh mesh = capsule(1.0, 0.25, 48, 64);
  const Eigen::MatrixXd posed = bend_in_depth(mesh.V, degrees);
  SyntheticSceneOptions options;
  options.features = features;
  options.noise_pixels = 0.3;
  TwoViews views;
  views.front = make_posed_scene(mesh, posed, options);
  options.yaw_degrees = 90;
  options.seed = 2;
  views.side = make_posed_scene(mesh, posed, options);
  return views;
}

Photo photo_of(const SyntheticScene& scene) { return static_cast<const Photo&>(scene.problem); }

/// Median distance of V to the truth after the best similarity transform, in the truth's diagonals.
double shape_error(const Eigen::MatrixXd& V, const Eigen::MatrixXd& truth) {
  const Eigen::Matrix4d T = Eigen::umeyama(V.transpose(), truth.transpose(), true);
  const Eigen::MatrixXd aligned =
      ((T.topLeftCorner<3, 3>() * V.transpose()).colwise() + T.topRightCorner<3, 1>()).transpose();
  std::vector<double> d(static_cast<std::size_t>(V.rows()));
  for (Eigen::Index v = 0; v < V.rows(); ++v) d[v] = (aligned.row(v) - truth.row(v)).norm();
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2] / bounding_box_diagonal(truth);
}

Snapshot solve(Problem problem, int iterations = 40) {
  SolverParams params;
  params.iterations = iterations;
  Solver solver(std::move(problem), params);
  std::optional<Snapshot> last;
  while (!solver.converged() && solver.iteration() < params.iterations) last = solver.step();
  return *last;
}

} // namespace

TEST(SeveralPhotos, ASideViewPinsTheDepthTheFrontViewLeavesOpen) {
  const TwoViews views = two_views(50, 16);
  const Snapshot front = solve(views.front.problem);
  Problem both = views.front.problem;
  both.more_photos.push_back(photo_of(views.side));
  const Snapshot two = solve(both);
  ASSERT_EQ(two.photo_count(), 2);

  const double front_error = shape_error(front.V, views.front.bent);
  const double two_error = shape_error(two.V, views.front.bent);
  RecordProperty("front_error", std::to_string(front_error));
  RecordProperty("two_view_error", std::to_string(two_error));
  EXPECT_LE(two_error, 0.6 * front_error) << "front only " << front_error << ", both " << two_error;

  // Every face that either view sees (all three corners seen in the truth) is
  // textured, and by a photo that sees it.
  const Eigen::MatrixXi& F = views.front.problem.mesh.F;
  const std::vector<std::uint8_t>* seen[2] = {&views.front.seen, &views.side.seen};
  const auto sees = [&](int photo, Eigen::Index f) {
    return (*seen[photo])[F(f, 0)] && (*seen[photo])[F(f, 1)] && (*seen[photo])[F(f, 2)];
  };
  const Eigen::VectorXd area = face_areas(views.front.bent, F);
  double visible = 0, covered = 0, by_a_photo_that_sees = 0, front_covered = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (!sees(0, f) && !sees(1, f)) continue;
    visible += area(f);
    const int p = two.face_photo[static_cast<std::size_t>(f)];
    if (p >= 0) covered += area(f);
    if (p >= 0 && sees(p, f)) by_a_photo_that_sees += area(f);
    if (front.textured[static_cast<std::size_t>(f)]) front_covered += area(f);
  }
  RecordProperty("front_covered", std::to_string(front_covered / visible));
  RecordProperty("two_view_covered", std::to_string(covered / visible));
  EXPECT_GE(covered / visible, 0.97) << "front alone covers " << front_covered / visible;
  EXPECT_GE(by_a_photo_that_sees / visible, 0.95);
  EXPECT_GT(covered, front_covered * 1.2);
}

TEST(SeveralPhotos, EachPhotoHasItsOwnTermsCamerasAndFaces) {
  const TwoViews views = two_views(40, 12);
  Problem both = views.front.problem;
  both.more_photos.push_back(photo_of(views.side));
  Solver solver(both, SolverParams{});
  const auto first = solver.step();
  ASSERT_TRUE(first);
  ASSERT_EQ(first->more_photos.size(), 1u);
  const PhotoView side = first->photo(1), front = first->photo(0);
  EXPECT_EQ(side.uv.rows(), both.mesh.V.rows());
  EXPECT_EQ(front.uv, first->uv);
  // The photo term sums both photos; Eq. 1 is their sum with the detail term.
  EXPECT_NEAR(first->photo_term, front.photo_term + side.photo_term, 1e-12 * first->photo_term);
  EXPECT_GT(side.photo_term, 0);
  EXPECT_NEAR(first->energy,
              0.5 * first->detail_term + 0.5 * (first->photo_term + first->outline_term), 1e-12 * first->energy);
  // The two global cameras look about 90 degrees apart.
  const Eigen::Vector3d a = front.global_camera.view_direction(), b = side.global_camera.view_direction();
  EXPECT_LT(std::abs(a.dot(b)), 0.2);
  // Both photos texture faces, and a face is given only to a photo that textures it.
  int by[2] = {0, 0};
  for (std::size_t f = 0; f < first->face_photo.size(); ++f) {
    const int p = first->face_photo[f];
    if (p < 0) continue;
    ++by[p];
    EXPECT_TRUE((p == 0 ? front : side).textured[f]) << "face " << f;
  }
  EXPECT_GT(by[0], 100);
  EXPECT_GT(by[1], 100);
}

TEST(SeveralPhotos, SharedFeaturePointsHaveTheirDistancesComputedOnce) {
  const TwoViews views = two_views(40, 12);
  Problem both = views.front.problem;
  Photo side = photo_of(views.side);
  // Half the side photo's features on the front photo's points (their true pixels in the side view).
  for (std::size_t j = 0; j < 6; ++j) {
    const int v = views.front.problem.features[j].point.vertices(0);
    side.features[j].point = SurfacePoint::at_vertex(v);
    side.features[j].pixel = views.side.true_uv.row(v).transpose().cwiseMax(Eigen::Vector2d(0, 0)).cwiseMin(
        Eigen::Vector2d(side.image_width, side.image_height));
  }
  both.more_photos.push_back(side);
  std::vector<SurfacePoint> points;
  for (int k = 0; k < 2; ++k)
    for (const auto& f : both.photo(k).features) points.push_back(f.point);
  std::sort(points.begin(), points.end(), SurfacePointLess{});
  const auto distinct = std::unique(points.begin(), points.end()) - points.begin();
  ASSERT_LT(distinct, 24);
  Solver solver(both, SolverParams{});
  ASSERT_TRUE(solver.step());
  EXPECT_EQ(solver.cache_counters().distance_columns, distinct);
}

TEST(SeveralPhotos, ErrorsNameThePhoto) {
  const TwoViews views = two_views(40, 12);
  Problem both = views.front.problem;
  Photo side = photo_of(views.side);
  side.features[3].point = SurfacePoint::at_vertex(both.mesh.vertex_count() + 5);
  both.more_photos.push_back(side);
  try {
    Solver solver(both, SolverParams{});
    FAIL() << "a feature off the mesh was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("photo 1, feature 3: vertex"), std::string::npos) << e.what();
  }
  // A bad photo 1 setting is named too, and a good solver refuses bad features for photo 1 and keeps its own.
  SolverParams params;
  params.more_photos.push_back(PhotoParams{});
  params.more_photos[0].beta = -1;
  both.more_photos[0] = photo_of(views.side);
  EXPECT_THROW(
      {
        try {
          Solver solver(both, params);
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("photo 1: beta"), std::string::npos) << e.what();
          throw;
        }
      },
      InputError);
  Solver solver(both, SolverParams{});
  std::vector<Feature> bad = photo_of(views.side).features;
  bad.resize(2);
  EXPECT_THROW(solver.set_photo_features(1, bad), InputError);
  EXPECT_EQ(solver.problem().photo(1).features.size(), photo_of(views.side).features.size());
  EXPECT_THROW(solver.set_photo_features(2, bad), InputError);
}

TEST(SeveralPhotos, PhotosThatFitAloneButNotTogetherAreRefusedBeforeAnyWork) {
  // 9,000 features on 5,000 vertices need about 10 GB of dense matrices, two
  // such photos about 36 GB: taken alone on a 24 GB machine, refused together.
  const double memory = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (memory < 16e9 || memory > 44e9) GTEST_SKIP() << "made for a machine of 16 to 44 GB, this one has " << memory / 1e9;
  Problem problem;
  problem.mesh = grid_plane(50, 100, 1.0, 2.0);
  problem.image_width = problem.image_height = 1000;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pixel(0, 1000);
  for (int j = 0; j < 9000; ++j) {
    Feature f;
    const auto face = j % problem.mesh.face_count();
    const double t = 0.1 + 0.8 * (j / problem.mesh.face_count()) / 2.0;
    f.point.vertices = problem.mesh.F.row(face).transpose();
    f.point.bary = Eigen::Vector3d(t, (1 - t) / 2, (1 - t) / 2);
    f.pixel = Eigen::Vector2d(pixel(rng), pixel(rng));
    problem.features.push_back(f);
  }
  ASSERT_NO_THROW(check_features(problem));
  problem.more_photos.push_back(static_cast<const Photo&>(problem));
  try {
    check_features(problem);
    FAIL() << "two photos of 9,000 features were taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the photos together: 18000 features"), std::string::npos) << e.what();
  }
}
