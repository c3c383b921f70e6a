#include "core/error.h"
#include "core/shapes.h"
#include "core/solver.h"
#include "core/synthetic_scene.h"
#include "test_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>

using namespace morphotex;
using namespace morphotex::core;

namespace {

using morphotex::testing::bent_tube;

Snapshot solve(const Problem& problem, const SolverParams& params, std::vector<Snapshot>* steps = nullptr) {
  Solver solver(problem, params);
  std::optional<Snapshot> last;
  while (!solver.converged() && solver.iteration() < params.iterations) {
    last = solver.step();
    if (steps) steps->push_back(*last);
  }
  return *last;
}

/// Median photo-coordinate error over the vertices the photo shows, in pixels.
double median_error(const SyntheticScene& scene, const Snapshot& snap) {
  std::vector<double> errors;
  for (Eigen::Index v = 0; v < snap.uv.rows(); ++v)
    if (scene.seen[v]) errors.push_back((snap.uv.row(v) - scene.true_uv.row(v)).norm());
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  return errors[errors.size() / 2];
}

} // namespace

TEST(Solver, DeformationBeatsTextureOnlyOnKnownBend) {
  const SyntheticScene& scene = bent_tube();
  SolverParams params;
  params.iterations = 60; // asap's scales settle slowly: about 47 steps on this tube (arap: 18)
  const Snapshot deformed = solve(scene.problem, params);
  params.deform = false;
  const Snapshot texture_only = solve(scene.problem, params);
  const double with = median_error(scene, deformed), without = median_error(scene, texture_only);
  EXPECT_GT(without / with, 4.0) << "median error " << with << " px with deformation, " << without << " px without";
  EXPECT_TRUE(deformed.converged);
}

TEST(Solver, LaplacianModeRunsAndKeepsShapeCloseWithoutRotations) {
  const SyntheticScene& scene = bent_tube();
  SolverParams params;
  params.deform_mode = DeformMode::Laplacian;
  params.iterations = 5;
  std::vector<Snapshot> steps;
  const Snapshot snap = solve(scene.problem, params, &steps);
  ASSERT_TRUE(snap.V.allFinite());
  EXPECT_GT(snap.detail_term, 0.0);
  // It deforms towards the photo: the features' reprojection falls (by about
  // 10 %: without rotations the bend is mostly left to the local cameras) ...
  EXPECT_LT(snap.photo_term, 0.95 * steps.front().photo_term)
      << "photo term " << steps.front().photo_term << " -> " << snap.photo_term;
  // ... and keeps the shape close: no vertex moves more than the tube's length.
  const double diagonal = (scene.problem.mesh.V.colwise().maxCoeff() - scene.problem.mesh.V.colwise().minCoeff()).norm();
  EXPECT_LT((snap.V - scene.problem.mesh.V).rowwise().norm().maxCoeff(), 0.5 * diagonal);
}

// One vertex of no face once made every solve fail ("heat geodesics (heat
// flow): the system matrix is not positive definite").
TEST(Solver, AnIsolatedVertexIsPinnedAndNamed) {
  Problem problem = bent_tube().problem;
  const Eigen::Index nv = problem.mesh.V.rows();
  problem.mesh.V.conservativeResize(nv + 1, 3);
  problem.mesh.V.row(nv) = problem.mesh.V.topRows(nv).colwise().mean(); // inside the box: the same normalisation
  SolverParams params;
  params.iterations = 3;
  Solver solver(problem, params);
  const auto& warnings = solver.warnings();
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings.front().find("1 vertex belongs to no face (vertex " + std::to_string(nv) + ")"), std::string::npos)
      << warnings.front();
  std::optional<Snapshot> last;
  for (int k = 0; k < 3; ++k) last = solver.step();
  ASSERT_TRUE(last);
  ASSERT_EQ(last->V.rows(), nv + 1);
  EXPECT_TRUE(last->V.allFinite());
  EXPECT_NEAR((last->V.row(nv) - problem.mesh.V.row(nv)).norm(), 0.0, 1e-9);
  const Snapshot without = solve(bent_tube().problem, params);
  EXPECT_LT((last->V.topRows(nv) - without.V).norm(), 1e-4 * without.V.norm()) << "the other vertices solve as before";
}

TEST(Solver, LocalDeformCameraEnergyNeverRises) {
  SolverParams params;
  params.deform_camera = DeformCamera::Local;
  params.tolerance = 0; // run every step
  params.iterations = 15;
  std::vector<Snapshot> steps;
  (void)solve(bent_tube().problem, params, &steps);
  ASSERT_EQ(steps.size(), 15u);
  for (std::size_t k = 1; k < steps.size(); ++k)
    EXPECT_LE(steps[k].energy, steps[k - 1].energy * (1 + 1e-9)) << "step " << k + 1;
  EXPECT_LT(steps.back().energy, 0.5 * steps.front().energy);
}

TEST(Solver, AlphaZeroKeepsTheShape) {
  SolverParams params;
  params.alpha = 0;
  const Snapshot snap = solve(bent_tube().problem, params);
  EXPECT_LT((snap.V - bent_tube().problem.mesh.V).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(Solver, BackFacesStayUntextured) {
  const Snapshot snap = solve(bent_tube().problem, SolverParams{});
  const auto textured = std::count(snap.textured.begin(), snap.textured.end(), 1);
  // About half of a tube faces the camera; none of the far side may get the photo.
  EXPECT_GT(textured, static_cast<long>(snap.textured.size() * 0.3));
  EXPECT_LT(textured, static_cast<long>(snap.textured.size() * 0.6));
}

TEST(Solver, CancelledStepChangesNothing) {
  Solver solver(bent_tube().problem, SolverParams{});
  std::stop_source source;
  source.request_stop();
  EXPECT_FALSE(solver.step(source.get_token()).has_value());
  EXPECT_EQ(solver.iteration(), 0);
  EXPECT_LT((solver.positions() - bent_tube().problem.mesh.V).cwiseAbs().maxCoeff(), 1e-12);
  const auto snap = solver.step();
  ASSERT_TRUE(snap.has_value());
  EXPECT_EQ(snap->iteration, 1);
}

TEST(Solver, ComponentWithoutFeaturesKeepsShapeAndStaysUntextured) {
  Problem problem = bent_tube().problem;
  const Mesh ball = icosphere(2);
  const Eigen::Index n0 = problem.mesh.V.rows(), f0 = problem.mesh.F.rows();
  problem.mesh.V.conservativeResize(n0 + ball.V.rows(), 3);
  problem.mesh.V.bottomRows(ball.V.rows()) = (0.2 * ball.V).rowwise() + Eigen::RowVector3d(0, 0, 3);
  problem.mesh.F.conservativeResize(f0 + ball.F.rows(), 3);
  problem.mesh.F.bottomRows(ball.F.rows()) = ball.F.array() + static_cast<int>(n0);
  Solver solver(problem, SolverParams{});
  ASSERT_EQ(solver.warnings().size(), 1u);
  EXPECT_NE(solver.warnings()[0].find("1 of 2 mesh components have no feature"), std::string::npos);
  std::optional<Snapshot> snap;
  for (int k = 0; k < 3; ++k) snap = solver.step();
  EXPECT_LT((snap->V.bottomRows(ball.V.rows()) - problem.mesh.V.bottomRows(ball.V.rows())).cwiseAbs().maxCoeff(),
            1e-9);
  for (Eigen::Index f = f0; f < problem.mesh.F.rows(); ++f) ASSERT_EQ(snap->textured[f], 0) << "face " << f;
}

TEST(CheckFeatures, NamesTheBadFeature) {
  Problem problem = bent_tube().problem;
  auto message = [](const Problem& p) {
    try {
      check_features(p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(problem), "");
  Problem p = problem;
  p.features[3].pixel.x() = -4;
  EXPECT_NE(message(p).find("feature 3: pixel"), std::string::npos);
  p = problem;
  p.features[2].point.bary = Eigen::Vector3d(0.5, 0.2, 0.2);
  EXPECT_NE(message(p).find("feature 2: barycentric coordinates sum to"), std::string::npos);
  p = problem;
  p.features[5] = p.features[1];
  EXPECT_NE(message(p).find("features 1 and 5 are duplicates"), std::string::npos);
  p = problem;
  p.features.resize(3);
  EXPECT_NE(message(p).find("at least 4 features"), std::string::npos);
  p = problem;
  p.features[0].pixel.y() = std::nan("");
  EXPECT_NE(message(p).find("feature 0: NaN"), std::string::npos);
}
