// The status bar says when a solve stops without converging, and why.
#include "app/progress.h"

#include "core/synthetic_scene.h"

#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>

using namespace morphotex::app;

namespace {
SolverWorker::Status status(bool running, int iteration, bool converged = false) {
  SolverWorker::Status s;
  s.running = running;
  s.iteration = iteration;
  s.converged = converged;
  return s;
}
} // namespace

TEST(Progress, RunningShowsTheIterationOfTheLimit) {
  EXPECT_EQ(describe_progress(status(true, 7), 100, {3, 2, 1}), "running | iteration 7 of 100");
  EXPECT_EQ(describe_progress(status(false, 7), 100, {3, 2, 1}), "paused | iteration 7 of 100");
}

TEST(Progress, ConvergedIsSaid) {
  EXPECT_EQ(describe_progress(status(false, 45, true), 100, {}), "converged | iteration 45");
  EXPECT_EQ(describe_progress(status(false, 45, true), 100, {}, 1.2), "converged | iteration 45");
  // A converged solve far from its features (laplacian on a pose change) is not passed off as fine.
  EXPECT_EQ(describe_progress(status(false, 11, true), 100, {}, 9.26),
            "converged | iteration 11, but the features are 9.3 px off on average");
}

TEST(Progress, TheIterationLimitIsNotConvergence) {
  EXPECT_EQ(describe_progress(status(false, 100), 100, {5, 4, 3}),
            "stopped at the iteration limit (100), not converged");
  EXPECT_EQ(describe_progress(status(false, 100), 100, {1, 2, 3, 4, 5, 6, 7}),
            "stopped at the iteration limit (100), not converged: the energy was rising");
}

TEST(Progress, ARisingEnergyIsSaidWhileRunning) {
  EXPECT_NE(describe_progress(status(true, 30), 100, {1, 2, 3, 4, 5, 6}).find("the energy is rising"),
            std::string::npos);
  // One step up among steps down is not a trend.
  EXPECT_EQ(describe_progress(status(true, 30), 100, {6, 5, 4, 5, 3, 2}), "running | iteration 30 of 100");
}

TEST(Progress, ALongStepNamesItsPhase) {
  SolverWorker::Status s = status(true, 0);
  s.busy = true;
  s.phase = "geodesics";
  s.step_started = std::chrono::steady_clock::now() - std::chrono::seconds(3);
  EXPECT_EQ(describe_progress(s, 100, {}), "solving | iteration 0 of 100 | geodesics, 3 s");
  s.step_started = std::chrono::steady_clock::now(); // a quick step: no flicker of phase names
  EXPECT_EQ(describe_progress(s, 100, {}), "solving | iteration 0 of 100");
}

// The worker says which phase is in flight while it steps, and clears it after.
TEST(Progress, TheWorkerReportsThePhaseInFlight) {
  SolverWorker worker;
  morphotex::core::SyntheticSceneOptions o;
  o.segments = 48;
  o.rings = 48;
  worker.set_problem(morphotex::core::make_bent_tube_scene(o).problem, {}, true);
  worker.step();
  std::set<std::string> seen;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < end) {
    const auto st = worker.status();
    if (st.phase) seen.insert(st.phase);
    if (worker.latest() && !st.busy) break;
    std::this_thread::yield();
  }
  ASSERT_TRUE(worker.latest());
  EXPECT_FALSE(worker.status().phase) << "no phase once the step is done";
  EXPECT_TRUE(seen.count("geodesics")) << "the first phase is seen";
  EXPECT_GE(seen.size(), 2u) << "and a later one";
}
