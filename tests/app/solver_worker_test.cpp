// Also built with ThreadSanitizer (worker_tsan_test): the UI thread posts
// commands and reads snapshots while the worker steps.
#include "app/solver_worker.h"
#include "app/wait_for.h"
#include "core/raster.h"
#include "core/synthetic_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>

using namespace morphotex;
using namespace std::chrono_literals;
using morphotex::testing::wait_for;

namespace {

core::Problem small_problem() {
  core::SyntheticSceneOptions o;
  o.segments = 24;
  o.rings = 24;
  o.width = 320;
  o.height = 240;
  return core::make_bent_tube_scene(o).problem;
}

} // namespace

TEST(SolverWorker, StreamsSnapshotsWhileTheUiReadsAndEdits) {
  app::SolverWorker worker;
  const core::Problem problem = small_problem();
  core::SolverParams params;
  params.iterations = 30;
  worker.set_problem(problem, params, true);
  worker.run();
  // The "UI": reads snapshots and moves a slider while the worker runs.
  int seen = 0;
  std::shared_ptr<const core::Snapshot> last;
  const auto give_up = std::chrono::steady_clock::now() + 20s;
  for (int frame = 0; (frame < 200 || seen < 2) && std::chrono::steady_clock::now() < give_up; ++frame) {
    auto snap = worker.latest();
    if (snap && snap != last) {
      ++seen;
      ASSERT_EQ(snap->V.rows(), problem.mesh.V.rows());
      ASSERT_TRUE(snap->V.allFinite());
      last = snap;
    }
    if (frame == 50) {
      params.alpha = 0.7;
      worker.set_params(params);
      worker.run();
    }
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_TRUE(wait_for([&] { return !worker.status().running && !worker.status().busy; }));
  EXPECT_GE(seen, 2);
  const auto status = worker.status();
  EXPECT_TRUE(status.error.empty()) << status.error;
  EXPECT_GE(status.generation, 2u);
  ASSERT_TRUE(worker.latest());
  EXPECT_EQ(worker.latest()->generation, status.generation);
}

TEST(SolverWorker, StepAndResetAndBadFeaturesReportAnError) {
  app::SolverWorker worker;
  core::Problem problem = small_problem();
  worker.set_problem(problem, core::SolverParams{}, true);
  worker.step();
  ASSERT_TRUE(wait_for([&] { return worker.latest() != nullptr; }));
  EXPECT_EQ(worker.latest()->iteration, 1);
  worker.reset();
  problem.features.resize(2);
  worker.set_problem(problem, core::SolverParams{}, true);
  worker.run();
  ASSERT_TRUE(wait_for([&] { return !worker.status().error.empty(); }));
  EXPECT_NE(worker.status().error.find("at least 4 features"), std::string::npos);
}

// What the viewer draws from a snapshot comes made with it, off the UI
// thread: the outline of the textured region on the photo.
TEST(SolverWorker, SnapshotsComeWithTheTexturedRegionsOutline) {
  app::SolverWorker worker;
  const core::Problem problem = small_problem();
  worker.set_problem(problem, core::SolverParams{}, true);
  worker.step();
  ASSERT_TRUE(wait_for([&] { return worker.latest() != nullptr; }));
  const auto snap = worker.latest();
  ASSERT_FALSE(snap->textured_outline.empty());
  const auto expected = core::textured_region_outline(problem.mesh.F, snap->uv, snap->textured, problem.image_width,
                                                      problem.image_height);
  ASSERT_EQ(snap->textured_outline.size(), expected.size());
  EXPECT_EQ(snap->textured_outline.front().first, expected.front().first);
  // Every segment on the photo.
  for (const auto& [p, q] : snap->textured_outline)
    for (const auto& x : {p, q})
      EXPECT_TRUE(x.x() >= 0 && x.y() >= 0 && x.x() <= problem.image_width && x.y() <= problem.image_height);
}

// The float copies the viewer uploads come made with each snapshot, and an
// array that a step left as it was is the one of the step before (the
// upload skips it): texture only, the shape never changes.
TEST(SolverWorker, SnapshotsComeWithTheirDrawArraysSharedWhereUnchanged) {
  app::SolverWorker worker;
  const core::Problem problem = small_problem();
  core::SolverParams params;
  params.deform = false;
  worker.set_problem(problem, params, true);
  worker.step();
  ASSERT_TRUE(wait_for([&] { return worker.latest() && !worker.status().busy; }));
  const auto first = worker.latest();
  ASSERT_FALSE(first->draw.empty());
  const auto rows = static_cast<std::size_t>(problem.mesh.V.rows());
  ASSERT_EQ(first->draw.positions->size(), 3 * rows);
  ASSERT_EQ(first->draw.cameras->size(), 8 * rows);
  EXPECT_EQ((*first->draw.positions)[3 * 5 + 1], static_cast<float>(first->V(5, 1)));
  EXPECT_EQ((*first->draw.cameras)[8 * 7 + 3], static_cast<float>(first->cameras(7, 3)));
  // A slider moved: a new solve from the same shape, which texture only keeps.
  params.beta = 2 * params.beta;
  worker.set_params(params);
  worker.step();
  ASSERT_TRUE(wait_for([&] { return worker.latest() != first && !worker.status().busy; }));
  const auto second = worker.latest();
  EXPECT_NE(second->draw.cameras, first->draw.cameras) << "new weights, new cameras";
  EXPECT_EQ(second->draw.positions, first->draw.positions) << "the same shape: the same array";
  EXPECT_EQ(second->draw.normals, first->draw.normals);

  // Deforming: the shape moves, so its positions are new.
  params.deform = true;
  worker.set_params(params, true);
  worker.step();
  ASSERT_TRUE(wait_for([&] { return worker.latest() && worker.latest()->generation == worker.status().generation &&
                                    !worker.status().busy; }));
  worker.step();
  ASSERT_TRUE(wait_for([&] { return worker.latest()->iteration == 2 && !worker.status().busy; }));
  const auto deformed = worker.latest();
  EXPECT_NE(deformed->draw.positions, second->draw.positions);
  EXPECT_NE(*deformed->draw.positions, *second->draw.positions);
}

// The hand-off the viewer relies on: after a new problem or a reset, nothing
// of the earlier solve is offered again, and every step that is offered
// belongs to the generation the last command returned.
TEST(SolverWorker, ANewProblemOrAResetWithdrawsTheEarlierSnapshot) {
  app::SolverWorker worker;
  core::SolverParams params;
  params.iterations = 3;
  const core::Problem first = small_problem();
  const std::uint64_t g1 = worker.set_problem(first, params, true);
  worker.step();
  ASSERT_TRUE(wait_for([&] { return worker.latest() != nullptr; }));
  EXPECT_EQ(worker.latest()->generation, g1);

  core::SyntheticSceneOptions o;
  o.segments = 16;
  o.rings = 12;
  o.width = 320;
  o.height = 240;
  const core::Problem second = core::make_bent_tube_scene(o).problem;
  ASSERT_NE(second.mesh.V.rows(), first.mesh.V.rows());
  const std::uint64_t g2 = worker.set_problem(second, params, true);
  EXPECT_GT(g2, g1);
  EXPECT_EQ(worker.latest(), nullptr) << "a snapshot of the earlier mesh is still offered";
  worker.step();
  ASSERT_TRUE(wait_for([&] { return worker.latest() != nullptr; }));
  EXPECT_EQ(worker.latest()->generation, g2);
  EXPECT_EQ(worker.latest()->V.rows(), second.mesh.V.rows());

  const std::uint64_t g3 = worker.reset();
  EXPECT_GT(g3, g2);
  EXPECT_EQ(worker.latest(), nullptr) << "Reset must not leave the solved shape on offer";
}

TEST(SolverWorker, StepsOfAnEarlierGenerationAreNeverPublished) {
  app::SolverWorker worker;
  core::SolverParams params;
  params.iterations = 1000;
  params.tolerance = 0;
  std::uint64_t generation = worker.set_problem(small_problem(), params, true);
  worker.run();
  // Slider moves while steps are in flight: whatever is offered afterwards
  // is of the latest move.
  for (int move = 0; move < 40; ++move) {
    ASSERT_TRUE(wait_for([&] { return worker.status().busy; }));
    params.alpha = 0.3 + 0.01 * move;
    generation = worker.set_params(params);
    const auto before = worker.latest(); // published before the move: may be older
    worker.run();
    ASSERT_TRUE(wait_for([&] {
      const auto snap = worker.latest();
      if (snap && snap != before) {
        EXPECT_EQ(snap->generation, generation) << "a stale step was published";
      }
      return snap && snap->generation >= generation;
    }));
  }
}

TEST(SnapshotAdoption, TakesOnlyANewSnapshotOfTheRequestedSolveAndMesh) {
  const core::Problem problem = small_problem();
  const auto& mesh = problem.mesh;
  auto make = [&](std::uint64_t generation, Eigen::Index vertices, Eigen::Index faces) {
    auto snap = std::make_shared<core::Snapshot>();
    snap->generation = generation;
    snap->V = Eigen::MatrixXd::Zero(vertices, 3);
    snap->uv = Eigen::MatrixXd::Zero(vertices, 2);
    snap->cameras = Eigen::MatrixXd::Zero(vertices, 8);
    snap->textured.assign(faces, 0);
    snap->stretch.assign(faces, 0);
    return std::shared_ptr<const core::Snapshot>(snap);
  };
  const auto good = make(5, mesh.V.rows(), mesh.F.rows());
  EXPECT_TRUE(app::should_adopt(good, nullptr, 5, mesh));
  EXPECT_TRUE(app::should_adopt(make(6, mesh.V.rows(), mesh.F.rows()), good, 5, mesh)); // a later restart
  EXPECT_FALSE(app::should_adopt(good, good, 5, mesh)) << "already shown";
  EXPECT_FALSE(app::should_adopt(nullptr, good, 5, mesh));
  EXPECT_FALSE(app::should_adopt(make(4, mesh.V.rows(), mesh.F.rows()), nullptr, 5, mesh)) << "stale: before a reset";
  // The elephant's snapshot offered to the bull's faces (the heap overflow).
  EXPECT_FALSE(app::should_adopt(make(5, mesh.V.rows() / 2, mesh.F.rows() / 2), nullptr, 5, mesh));
  EXPECT_FALSE(app::should_adopt(make(5, mesh.V.rows(), mesh.F.rows() + 1), nullptr, 5, mesh));
}

TEST(SolverWorker, AFeatureEditGoesToTheLivingSolverAndSolvesAsAFreshOne) {
  app::SolverWorker worker;
  const core::Problem problem = small_problem();
  core::SolverParams params;
  params.outline = 0; // exact to rounding without the outline term (tests/core/solver_edit_test.cpp says why)
  worker.set_problem(problem, params, true);
  worker.step();
  ASSERT_TRUE(wait_for([&] { return worker.latest() && worker.latest()->iteration == 1; }));
  std::vector<core::Feature> edited = problem.features;
  edited[2].pixel += Eigen::Vector2d(3, -2);
  edited.erase(edited.begin() + 5);
  worker.set_features(edited);
  const std::uint64_t generation = worker.reset(); // the original shape, the edited features
  for (int k = 0; k < 3; ++k) worker.step();
  ASSERT_TRUE(wait_for([&] {
    const auto s = worker.latest();
    return s && s->generation == generation && s->iteration == 3 && !worker.status().busy;
  }));
  EXPECT_TRUE(worker.status().error.empty()) << worker.status().error;

  core::Problem fresh_problem = problem;
  fresh_problem.features = edited;
  core::Solver fresh(fresh_problem, params);
  std::optional<core::Snapshot> want;
  for (int k = 0; k < 3; ++k) want = fresh.step();
  const double size = (problem.mesh.V.colwise().maxCoeff() - problem.mesh.V.colwise().minCoeff()).norm();
  EXPECT_LT((worker.latest()->V - want->V).cwiseAbs().maxCoeff(), 1e-7 * size);
}

// The viewer's default for slider moves: a restart from the original shape,
// so that arap -> laplacian -> arap ends where a fresh arap solve does.
TEST(SolverWorker, ParametersSetFromTheOriginalGiveTheResultOfAFreshSolve) {
  app::SolverWorker worker;
  const core::Problem problem = small_problem();
  core::SolverParams params;
  params.iterations = 6;
  params.outline = 0; // exact to rounding without the outline term (tests/core/solver_edit_test.cpp says why)
  worker.set_problem(problem, params, true);
  worker.run();
  ASSERT_TRUE(wait_for([&] { return worker.latest() && worker.latest()->iteration == 6 && !worker.status().busy; }));
  core::SolverParams other = params;
  other.deform_mode = core::DeformMode::Laplacian;
  other.alpha = 0.8;
  std::uint64_t generation = worker.set_params(other, true);
  worker.run();
  ASSERT_TRUE(wait_for([&] {
    const auto s = worker.latest();
    return s && s->generation == generation && s->iteration == 6 && !worker.status().busy;
  }));
  generation = worker.set_params(params, true);
  worker.run();
  ASSERT_TRUE(wait_for([&] {
    const auto s = worker.latest();
    return s && s->generation == generation && s->iteration == 6 && !worker.status().busy;
  }));
  EXPECT_TRUE(worker.status().error.empty()) << worker.status().error;

  core::Solver fresh(problem, params);
  std::optional<core::Snapshot> want;
  for (int k = 0; k < 6; ++k) want = fresh.step();
  const double size = (problem.mesh.V.colwise().maxCoeff() - problem.mesh.V.colwise().minCoeff()).norm();
  EXPECT_LT((worker.latest()->V - want->V).cwiseAbs().maxCoeff(), 1e-7 * size);
  EXPECT_NEAR(worker.latest()->energy, want->energy, 1e-7 * want->energy);

  // From the current shape (the other choice), the detour leaves its mark.
  generation = worker.set_params(other, false);
  worker.run();
  ASSERT_TRUE(wait_for([&] {
    const auto s = worker.latest();
    return s && s->generation == generation && s->iteration == 6 && !worker.status().busy;
  }));
  generation = worker.set_params(params, false);
  worker.run();
  ASSERT_TRUE(wait_for([&] {
    const auto s = worker.latest();
    return s && s->generation == generation && s->iteration == 6 && !worker.status().busy;
  }));
  EXPECT_GT((worker.latest()->V - want->V).cwiseAbs().maxCoeff(), 1e-5 * size);
}

TEST(SolverWorker, ARefusedEditIsSaidAndTheNextGoodOneSolvesAgain) {
  app::SolverWorker worker;
  const core::Problem problem = small_problem();
  worker.set_problem(problem, core::SolverParams{}, true);
  worker.step();
  ASSERT_TRUE(wait_for([&] { return worker.latest() != nullptr; }));
  worker.set_features({problem.features.begin(), problem.features.begin() + 3});
  worker.step();
  ASSERT_TRUE(wait_for([&] { return !worker.status().error.empty(); }));
  EXPECT_NE(worker.status().error.find("at least 4 features"), std::string::npos);
  const std::uint64_t generation = worker.set_features(problem.features);
  worker.step();
  ASSERT_TRUE(wait_for([&] {
    const auto s = worker.latest();
    return s && s->generation == generation;
  }));
  EXPECT_TRUE(worker.status().error.empty()) << worker.status().error;
}

// A photo edit refused (three pairs) once overwrote the worker's copy of the
// problem; the next feature edit then solved on the old photo's alpha.
TEST(SolverWorker, ARefusedPhotoEditIsTakenWithTheNextGoodEdit) {
  app::SolverWorker worker;
  const core::Problem problem = small_problem();
  ASSERT_FALSE(problem.alpha.empty());
  worker.set_problem(problem, core::SolverParams{}, true);
  worker.step();
  ASSERT_TRUE(wait_for([&] { return worker.latest() != nullptr; }));
  const auto textured = [](const core::Snapshot& s) {
    return std::count(s.textured.begin(), s.textured.end(), std::uint8_t{1});
  };
  ASSERT_GT(textured(*worker.latest()), 0);
  // Another subject (none: transparent everywhere) with three pairs: refused.
  core::Problem edited = problem;
  std::fill(edited.alpha.begin(), edited.alpha.end(), std::uint8_t{0});
  edited.features.resize(3);
  worker.set_problem(edited, core::SolverParams{});
  worker.step();
  ASSERT_TRUE(wait_for([&] { return !worker.status().error.empty(); }));
  // The fourth pair: the photo edit is taken with it.
  const std::uint64_t generation = worker.set_features(problem.features);
  worker.step();
  ASSERT_TRUE(wait_for([&] {
    const auto s = worker.latest();
    return s && s->generation == generation;
  }));
  EXPECT_TRUE(worker.status().error.empty()) << worker.status().error;
  EXPECT_EQ(textured(*worker.latest()), 0) << "solved on the earlier photo's subject";
}

// Step pressed when the solve can take no step (converged, or at its limit)
// was remembered and ran after the next edit, while paused.
TEST(SolverWorker, AStepAskedOfAFinishedSolveIsForgotten) {
  app::SolverWorker worker;
  const core::Problem problem = small_problem();
  core::SolverParams params;
  params.iterations = 2;
  worker.set_problem(problem, params, true);
  worker.run();
  ASSERT_TRUE(wait_for([&] {
    const auto s = worker.status();
    return s.iteration == 2 && !s.running && !s.busy;
  }));
  worker.step(); // nothing to do
  const std::uint64_t generation = worker.set_features(problem.features); // an edit while paused
  std::this_thread::sleep_for(1500ms);
  const auto latest = worker.latest();
  EXPECT_TRUE(!latest || latest->generation < generation) << "a step ran after the edit without Run or Step";
  EXPECT_FALSE(worker.status().busy);
  // Step now asked for is for this edit: it runs.
  worker.step();
  ASSERT_TRUE(wait_for([&] {
    const auto s = worker.latest();
    return s && s->generation == generation;
  }));
}

// The viewer's exported report.json kept one iteration: the worker keeps every
// published step of the current solve, for the report.
TEST(SolverWorker, EveryStepOfTheCurrentSolveIsKeptForTheReport) {
  app::SolverWorker worker;
  const core::Problem problem = small_problem();
  core::SolverParams params;
  params.iterations = 5;
  params.tolerance = 0;
  const std::uint64_t generation = worker.set_problem(problem, params, true);
  worker.run();
  ASSERT_TRUE(wait_for([&] {
    const auto s = worker.status();
    return s.iteration == 5 && !s.running && !s.busy;
  }));
  const std::vector<core::StepStats> steps = worker.steps(generation);
  ASSERT_EQ(steps.size(), 5u);
  for (std::size_t k = 0; k < steps.size(); ++k) EXPECT_EQ(steps[k].iteration, static_cast<int>(k + 1));
  EXPECT_DOUBLE_EQ(steps.back().energy, worker.latest()->energy);
  // Another solve (a slider): its steps alone.
  params.alpha = 0.6;
  const std::uint64_t next = worker.set_params(params);
  EXPECT_TRUE(worker.steps(next).empty());
  worker.step();
  ASSERT_TRUE(wait_for([&] { return worker.steps(next).size() == 1; }));
  EXPECT_TRUE(worker.steps(generation).empty()) << "the earlier solve's steps are gone with it";
}
