// The status bar says when a solve stops without converging, and why.
#include "app/progress.h"

#include <gtest/gtest.h>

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
