// Also built with ThreadSanitizer (worker_tsan_test): the UI thread posts
// commands and reads snapshots while the worker steps.
#include "app/solver_worker.h"
#include "core/synthetic_scene.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

using namespace morphotex;
using namespace std::chrono_literals;

namespace {

core::Problem small_problem() {
  core::SyntheticSceneOptions o;
  o.segments = 24;
  o.rings = 24;
  o.width = 320;
  o.height = 240;
  return core::make_bent_tube_scene(o).problem;
}

template <typename Predicate>
bool wait_for(Predicate done, std::chrono::milliseconds limit = 20000ms) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return false;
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
