// A solver that lives through edits: the same results as a fresh solver on
// the edited problem, only the invalidated caches rebuilt, and steps that
// change nothing when cancelled after any phase.
#include "core/error.h"
#include "core/solver.h"
#include "core/synthetic_scene.h"
#include "test_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

using namespace morphotex;
using namespace morphotex::core;

namespace {

using morphotex::testing::bent_tube;

/// The tube's bounding-box diagonal: results agree to a fraction of it.
double tube_size() {
  const Eigen::MatrixXd& V = bent_tube().problem.mesh.V;
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

/// Rounding: a factor of another sparsity pattern (the heat method keeps the
/// union of the patterns it has seen) or columns solved beside others.
const double kRounding = 1e-8;

/// The edit machinery is checked to rounding with the outline term off: its
/// stiff point-to-line pairs on top of the features amplify rounding in the
/// deformation's solve (terms equal to 1e-13 give shapes equal to about
/// 1e-6 of the tube's size, measured). OutlinedEditsAgreeAsFarAsTheTermAllows
/// checks the term's own agreement.
SolverParams exact_params() {
  SolverParams params;
  params.outline = 0;
  return params;
}

std::vector<Snapshot> steps(Solver& solver, int count) {
  std::vector<Snapshot> out;
  for (int k = 0; k < count; ++k) out.push_back(*solver.step());
  return out;
}

/// Shapes equal to `tolerance` in mesh units, photo coordinates to 1000 times that in pixels, energies relatively.
void expect_same(const Snapshot& a, const Snapshot& b, double tolerance, const std::string& what) {
  EXPECT_LT((a.V - b.V).cwiseAbs().maxCoeff(), tolerance) << what;
  EXPECT_LT((a.uv - b.uv).cwiseAbs().maxCoeff(), tolerance * 1e3) << what;
  EXPECT_NEAR(a.energy, b.energy, std::max(tolerance, 1e-9) * std::abs(b.energy)) << what;
  EXPECT_EQ(a.textured, b.textured) << what;
}

/// The tube's features with one moved to another vertex, one dropped, one pixel moved.
std::vector<Feature> edited_features() {
  std::vector<Feature> f = bent_tube().problem.features;
  const int v = f[1].point.vertices(0);
  f[1].point = SurfacePoint::at_vertex(v > 0 ? v - 1 : v + 1);
  f.erase(f.begin() + 3);
  f[0].pixel.x() += 4;
  return f;
}

} // namespace

TEST(SolverEdits, EditedFeaturesGiveTheResultOfAFreshSolver) {
  const Problem& problem = bent_tube().problem;
  Solver living(problem, exact_params());
  (void)steps(living, 1); // distances on the rest shape, the deformation factored
  living.set_features(edited_features());
  living.restart_from(problem.mesh.V);
  std::vector<Snapshot> edited = steps(living, 1);
  // Only the moved feature's distances were computed again; the factor was kept.
  const auto counters = living.cache_counters();
  EXPECT_EQ(counters.distance_columns, static_cast<int>(problem.features.size()) + 1);
  EXPECT_EQ(counters.deformation_factors, 1);
  edited.push_back(*living.step());
  edited.push_back(*living.step());

  Problem fresh_problem = problem;
  fresh_problem.features = edited_features();
  Solver fresh(fresh_problem, exact_params());
  const auto want = steps(fresh, 3);
  // The kept columns were solved beside other right-hand sides than the fresh
  // solver's (BLAS blocks round differently): equal to 1e-8 of the tube's
  // size at the first step (measured: 1.1e-9); the robust camera fit amplifies that later.
  const double size = (problem.mesh.V.colwise().maxCoeff() - problem.mesh.V.colwise().minCoeff()).norm();
  expect_same(edited[0], want[0], 1e-8 * size, "step 1");
  for (int k = 1; k < 3; ++k) expect_same(edited[k], want[k], 1e-7 * size, "step " + std::to_string(k + 1));
}

TEST(SolverEdits, EditedParamsGiveTheResultOfAFreshSolver) {
  const Problem& problem = bent_tube().problem;
  Solver living(problem, exact_params());
  (void)steps(living, 2);
  SolverParams params = exact_params();
  params.beta = 1.5;
  params.epsilon = 0.003; // weights only: distances and factor stay
  living.set_params(params);
  living.restart_from(problem.mesh.V);
  auto edited = steps(living, 2);
  Solver fresh(problem, params);
  auto want = steps(fresh, 2);
  for (int k = 0; k < 2; ++k)
    expect_same(edited[k], want[k], kRounding * tube_size(), "beta/epsilon, step " + std::to_string(k + 1));
  EXPECT_EQ(living.cache_counters().deformation_factors, 1);

  params.alpha = 0.7; // the deformation's matrix changes: factored again
  params.deform_mode = DeformMode::SrArap;
  living.set_params(params);
  living.restart_from(problem.mesh.V);
  edited = steps(living, 2);
  Solver fresh_alpha(problem, params);
  want = steps(fresh_alpha, 2);
  for (int k = 0; k < 2; ++k)
    expect_same(edited[k], want[k], kRounding * tube_size(), "alpha/mode, step " + std::to_string(k + 1));
  EXPECT_EQ(living.cache_counters().deformation_factors, 2);
}

// A beta/epsilon edit re-weights the committed distances in place: a step
// cancelled right after that, and an edit back, still give a fresh solver's results.
TEST(SolverEdits, AWeightEditCancelledMidStepAndAnEditBackGiveFreshResults) {
  const Problem& problem = bent_tube().problem;
  Solver living(problem, exact_params());
  (void)steps(living, 1);
  SolverParams edited = exact_params();
  edited.beta = 1.5;
  edited.epsilon = 0.003;
  living.set_params(edited);
  living.restart_from(problem.mesh.V);
  std::stop_source source;
  ASSERT_FALSE(living.step(source.get_token(), [&](Phase phase) {
    if (phase == Phase::Geodesics) source.request_stop();
  }));
  auto got = steps(living, 2);
  Solver fresh(problem, edited);
  auto want = steps(fresh, 2);
  for (int k = 0; k < 2; ++k)
    expect_same(got[k], want[k], kRounding * tube_size(), "after the cancel, step " + std::to_string(k + 1));

  living.set_params(exact_params());
  living.restart_from(problem.mesh.V);
  got = steps(living, 2);
  Solver fresh_default(problem, exact_params());
  want = steps(fresh_default, 2);
  for (int k = 0; k < 2; ++k)
    expect_same(got[k], want[k], kRounding * tube_size(), "edited back, step " + std::to_string(k + 1));
}

TEST(SolverEdits, BadEditsAreRefusedAndKeepTheSolverWhole) {
  const Problem& problem = bent_tube().problem;
  Solver solver(problem, exact_params());
  (void)solver.step();
  std::vector<Feature> three(problem.features.begin(), problem.features.begin() + 3);
  EXPECT_THROW(solver.set_features(three), InputError);
  SolverParams bad;
  bad.beta = -1;
  EXPECT_THROW(solver.set_params(bad), InputError);
  EXPECT_EQ(solver.params().beta, exact_params().beta);
  EXPECT_THROW(solver.set_photo(10, 10, {}, problem.features), InputError); // the pixels are outside
  EXPECT_EQ(solver.problem().features.size(), problem.features.size());
  EXPECT_TRUE(solver.step().has_value());
}

TEST(SolverEdits, ANewPhotoOfTheSameSizeKeepsEverythingButTheSilhouette) {
  const Problem& problem = bent_tube().problem;
  ASSERT_FALSE(problem.alpha.empty());
  Solver solver(problem, exact_params());
  const auto before = solver.step();
  std::vector<std::uint8_t> empty(problem.alpha.size(), 0); // no subject: nothing textured
  solver.set_photo(problem.image_width, problem.image_height, empty, problem.features);
  solver.restart_from(problem.mesh.V);
  const auto after = solver.step();
  ASSERT_TRUE(before && after);
  EXPECT_GT(std::count(before->textured.begin(), before->textured.end(), 1), 0);
  EXPECT_EQ(std::count(after->textured.begin(), after->textured.end(), 1), 0);
  EXPECT_EQ(solver.cache_counters().distance_fields, 1);
}

TEST(SolverEdits, ACancelAfterAnyPhaseChangesNothing) {
  const Problem& problem = bent_tube().problem;
  SolverParams params; // the outline term on: a cancelled step leaves its pairs' history alone too
  params.geodesic_tolerance = 0; // every step computes its distances: the geodesic phase does real work
  for (const Phase cancel_after :
       {Phase::Geodesics, Phase::Cameras, Phase::GlobalCamera, Phase::Deformation, Phase::Visibility}) {
    for (int cancelled_step = 1; cancelled_step <= 2; ++cancelled_step) {
      Solver reference(problem, params);
      const auto want = steps(reference, 3);
      Solver solver(problem, params);
      std::vector<Snapshot> got;
      for (int k = 1; k <= 3; ++k) {
        if (k == cancelled_step) {
          std::stop_source source;
          std::vector<Phase> seen;
          const auto snap = solver.step(source.get_token(), [&](Phase phase) {
            seen.push_back(phase);
            if (phase == cancel_after) source.request_stop();
          });
          ASSERT_FALSE(snap.has_value());
          ASSERT_EQ(seen.back(), cancel_after);
          ASSERT_EQ(solver.iteration(), k - 1);
        }
        got.push_back(*solver.step());
      }
      for (int k = 0; k < 3; ++k)
        expect_same(got[k], want[k], 1e-12,
                    std::string("cancelled after ") + to_string(cancel_after) + " of step " +
                        std::to_string(cancelled_step) + ", compared at step " + std::to_string(k + 1));
    }
  }
}

TEST(SolverEdits, AFeatureEditAfterACancelledRecomputationUsesTheKeptDistances) {
  // A cancelled step factored the heat systems on a new shape; the committed
  // distances are of the old one. A feature added next must be measured on
  // the old shape too, as a solver that never cancelled does.
  const Problem& problem = bent_tube().problem;
  SolverParams recompute = exact_params();
  recompute.geodesic_tolerance = 0;
  SolverParams keep = recompute;
  keep.geodesic_tolerance = 1e9;
  std::vector<Feature> more = problem.features;
  more.push_back(more[2]);
  more.back().point = SurfacePoint::at_vertex(more[2].point.vertices(0) + 2);

  Solver cancelled(problem, recompute);
  (void)cancelled.step();
  std::stop_source source;
  ASSERT_FALSE(cancelled.step(source.get_token(), [&](Phase) { source.request_stop(); }).has_value());
  cancelled.set_params(keep);
  cancelled.set_features(more);
  const auto got = steps(cancelled, 2);

  Solver straight(problem, recompute);
  (void)straight.step();
  straight.set_params(keep);
  straight.set_features(more);
  const auto want = steps(straight, 2);
  for (int k = 0; k < 2; ++k) expect_same(got[k], want[k], kRounding * tube_size(), "step " + std::to_string(k + 1));
}

TEST(SolverEdits, LinearSolversAgree) {
  const Problem& problem = bent_tube().problem;
  SolverParams params = exact_params();
  Solver cholmod(problem, params);
  params.linear_solver = LinearSolverKind::SimplicialLdlt;
  Solver ldlt(problem, params);
  const auto a = steps(cholmod, 3), b = steps(ldlt, 3);
  // Rounding differences, amplified by the robust camera fit and the rotations.
  for (int k = 0; k < 3; ++k) expect_same(a[k], b[k], 1e-5, "step " + std::to_string(k + 1));
}

// With the outline term (on by default with an alpha) an edited solver still
// gives a fresh one's result, as far as the term's conditioning allows: its
// pairs are found again from the shape each step, and only this solve's own
// steps decide which vertices carry them (not what the deformation kept).
TEST(SolverEdits, OutlinedEditsAgreeAsFarAsTheTermAllows) {
  const Problem& problem = bent_tube().problem;
  ASSERT_FALSE(problem.alpha.empty());
  Solver living(problem, SolverParams{});
  (void)steps(living, 3);
  living.set_features(edited_features());
  living.restart_from(problem.mesh.V);
  const auto edited = steps(living, 3);
  Problem fresh_problem = problem;
  fresh_problem.features = edited_features();
  Solver fresh(fresh_problem, SolverParams{});
  const auto want = steps(fresh, 3);
  ASSERT_GT(want[0].outline_pairs, 20);
  double worst = 0;
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(edited[k].outline_pairs, want[k].outline_pairs) << "step " << k + 1;
    worst = std::max(worst, (edited[k].V - want[k].V).cwiseAbs().maxCoeff() / tube_size());
    EXPECT_LT((edited[k].uv - want[k].uv).cwiseAbs().maxCoeff(), 0.05) << "pixels, step " << k + 1;
  }
  EXPECT_LT(worst, 1e-4) << "of the tube's size";
  std::printf("edited against fresh with the outline: shapes within %.1e of the tube's size\n", worst);
}
