#pragma once

#include "core/solver.h"

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

namespace morphotex::app {

/// Runs the alternation on a background thread and publishes every step.
/// The UI thread posts commands (never blocks on a step) and picks up the
/// newest snapshot with latest(). Every command cancels the step in flight;
/// the worker keeps one core::Solver per mesh and forwards edits to it, so
/// that a feature edit or a slider move keeps the factorisations and the
/// distances that still hold (docs/architecture.md).
class SolverWorker {
public:
  SolverWorker();
  ~SolverWorker(); ///< cancels and joins
  SolverWorker(const SolverWorker&) = delete;
  SolverWorker& operator=(const SolverWorker&) = delete;

  /// New features or parameters: restart from the current shape (or the
  /// original when `from_original`). Does not start running by itself.
  /// Every command that invalidates the solve returns the generation its
  /// snapshots will carry: nothing of an earlier generation is published
  /// after it, and a new problem or a reset also withdraws the latest snapshot.
  std::uint64_t set_problem(core::Problem problem, const core::SolverParams& params, bool from_original = false);
  /// New features of photo `photo` (0: the problem's own) on the current
  /// problem's mesh and photos: restart from the current shape.
  std::uint64_t set_features(std::vector<core::Feature> features, int photo = 0);
  /// New parameters: restart from the current shape, or from the original
  /// when `from_original` (then the same parameters always give the same result).
  std::uint64_t set_params(const core::SolverParams& params, bool from_original = false);
  /// Called on the worker's thread after each published step or failure, for
  /// instance to wake a UI that sleeps until something changes. Set it before run().
  void set_on_publish(std::function<void()> callback);
  void run();   ///< step until converged or the iteration limit
  void pause();
  void step();  ///< one step, then pause
  std::uint64_t reset(); ///< back to the original shape, paused

  /// The newest snapshot, or null before the first step. Cheap: a shared pointer copy.
  [[nodiscard]] std::shared_ptr<const core::Snapshot> latest() const;
  /// Every published step of the solve of `generation`, first to latest (a
  /// report's iterations; the viewer may have shown only some of them).
  [[nodiscard]] std::vector<core::StepStats> steps(std::uint64_t generation) const;

  struct Status {
    bool running = false;
    bool busy = false; ///< a step is in flight
    bool converged = false;
    int iteration = 0;
    std::uint64_t generation = 0;
    std::string error; ///< the last failure (bad features, ...), empty if none
    /// While busy: the phase in flight ("geodesics", ...) and when the step began.
    const char* phase = nullptr;
    std::chrono::steady_clock::time_point step_started;
  };
  [[nodiscard]] Status status() const;

private:
  void loop(std::stop_token stop);
  void cancel_step_locked();

  /// What the loop applies before its next step, taken from the inbox at once.
  struct Edit {
    std::optional<core::Problem> problem;
    std::map<int, std::vector<core::Feature>> features; ///< by photo
    core::SolverParams params;
    bool from_original = false;
    std::uint64_t generation = 0;
  };
  /// Applies an edit to the solver (or builds one); returns the error, empty if none.
  /// \param features_pending the photos whose features the solver has not taken yet (it refused them)
  std::string apply(Edit edit, std::unique_ptr<core::Solver>& solver, core::Problem& problem, bool& usable,
                    bool& photo_pending, std::set<int>& features_pending);

  mutable std::mutex mutex_;
  std::condition_variable_any wake_;
  // Inbox, under mutex_.
  std::optional<core::Problem> pending_problem_;
  std::map<int, std::vector<core::Feature>> pending_features_; ///< by photo
  core::SolverParams params_;
  bool rebuild_ = false, from_original_ = false;
  bool running_ = false;
  int steps_requested_ = 0;
  std::uint64_t steps_generation_ = 0; ///< the generation the requested steps are for
  std::stop_source step_stop_;
  // Published, under mutex_.
  std::shared_ptr<const core::Snapshot> latest_;
  std::vector<core::StepStats> steps_; ///< of the solve that latest_ belongs to
  std::function<void()> on_publish_;
  Status status_;
  std::uint64_t generation_ = 0;
  std::jthread thread_; // last: starts after everything above exists
};

/// The viewer's rule for taking the worker's newest snapshot: one it does not
/// show yet, of the generation it last asked for or a later one, and of the
/// mesh it shows (same vertex and face counts), so that a stale step of an
/// earlier scene or a reset solve never reaches the screen.
[[nodiscard]] bool should_adopt(const std::shared_ptr<const core::Snapshot>& offered,
                                const std::shared_ptr<const core::Snapshot>& shown, std::uint64_t requested_generation,
                                const core::Mesh& mesh);

} // namespace morphotex::app
