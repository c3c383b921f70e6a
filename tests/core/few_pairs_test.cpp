// Pairs that cannot pin the shape (nearly on one line, in the photo or on the
// mesh) must not wreck it: the photo's pull on the shape waits for pairs
// that spread (core::deformation_share), while the cameras are fitted.
#include "core/feature_term.h"
#include "core/solver.h"
#include "core/synthetic_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <optional>

using namespace morphotex::core;

namespace {

double diagonal(const Eigen::MatrixXd& V) { return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm(); }

/// The most any vertex moved, in diagonals of the input.
double moved(const Eigen::MatrixXd& from, const Eigen::MatrixXd& to) {
  return (to - from).rowwise().norm().maxCoeff() / diagonal(from);
}

/// Four pairs of the bent-tube scene whose pixels lie nearly on one line:
/// seen vertices of the first half (before the bend), spread along it, on
/// the side facing the camera, with the photo's true pixels.
std::vector<Feature> nearly_on_a_line(const SyntheticScene& scene) {
  const Eigen::MatrixXd& V = scene.problem.mesh.V;
  const double lo = V.col(0).minCoeff(), hi = V.col(0).maxCoeff();
  std::vector<Feature> features;
  for (const double at : {0.08, 0.18, 0.28, 0.38}) {
    int best = -1;
    double closest = 1e300;
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      if (!scene.seen[static_cast<std::size_t>(v)]) continue;
      // On the tube's top line (largest y), at that fraction of its length.
      const double d = std::abs(V(v, 0) - (lo + at * (hi - lo))) + std::abs(V(v, 1) - V.col(1).maxCoeff());
      if (d < closest) closest = d, best = static_cast<int>(v);
    }
    features.push_back({SurfacePoint::at_vertex(best), scene.true_uv.row(best).transpose()});
  }
  return features;
}

} // namespace

TEST(FewPairs, FourPairsNearlyOnOneLineLeaveTheShapeAsItIsAndTheCamerasFitted) {
  SyntheticSceneOptions o;
  o.segments = 24;
  o.rings = 32;
  const SyntheticScene scene = make_bent_tube_scene(o);
  Problem problem = scene.problem;
  problem.features = nearly_on_a_line(scene);
  SolverParams params;
  params.iterations = 20;
  Solver solver(problem, params);
  const auto& warnings = solver.warnings();
  EXPECT_TRUE(std::any_of(warnings.begin(), warnings.end(),
                          [](const std::string& w) { return w.find("the shape is held") != std::string::npos; }))
      << "the solver says why the shape does not follow";
  std::optional<Snapshot> last;
  while (!solver.converged() && solver.iteration() < params.iterations) last = solver.step();
  ASSERT_TRUE(last);
  EXPECT_LT(moved(problem.mesh.V, last->V), 0.01) << "the shape stays within 1 % of its diagonal";
  EXPECT_NE(last->shape_held.find("nearly on one line"), std::string::npos) << last->shape_held;
  // The cameras still fit the pairs: each feature's texture lands near its pixel.
  for (const Feature& f : problem.features) {
    const Eigen::Vector2d uv = last->uv.row(f.point.vertices(0)).transpose();
    EXPECT_LT((uv - f.pixel).norm(), 2.0) << "the per-vertex cameras pass through their pairs";
  }
}

TEST(FewPairs, PairsThatSpreadDeformTheShapeAndTheShareRisesSmoothly) {
  SyntheticSceneOptions o;
  o.segments = 24;
  o.rings = 32;
  const SyntheticScene scene = make_bent_tube_scene(o);
  Problem problem = scene.problem;
  std::vector<Feature> line = nearly_on_a_line(scene);
  // Four more on the bent half: now they span the photo.
  problem.features = line;
  for (std::size_t j = 0; j < scene.problem.features.size() && problem.features.size() < 8; ++j)
    if (scene.problem.mesh.V(scene.problem.features[j].point.vertices(0), 0) > 0.6 * scene.problem.mesh.V.col(0).maxCoeff())
      problem.features.push_back(scene.problem.features[j]);
  ASSERT_GE(problem.features.size(), 6u);
  SolverParams params;
  params.iterations = 20;
  Solver solver(problem, params);
  std::optional<Snapshot> last;
  while (!solver.converged() && solver.iteration() < params.iterations) last = solver.step();
  ASSERT_TRUE(last);
  EXPECT_TRUE(last->shape_held.empty()) << last->shape_held;
  EXPECT_GT(moved(problem.mesh.V, last->V), 0.05) << "the bend is followed";

  EXPECT_EQ(deformation_share(0.0), 0.0);
  EXPECT_EQ(deformation_share(kHeldSpread), 0.0);
  EXPECT_EQ(deformation_share(kFreeSpread), 1.0);
  EXPECT_EQ(deformation_share(1.0), 1.0);
  double previous = 0;
  for (double s = kHeldSpread; s <= kFreeSpread; s += 0.01) {
    EXPECT_GE(deformation_share(s), previous);
    previous = deformation_share(s);
  }
}
