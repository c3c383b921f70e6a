#include "app/solver_worker.h"

#include "core/error.h"
#include "core/raster.h"

#include <sys/resource.h>
#include <unistd.h>

namespace morphotex::app {

SolverWorker::SolverWorker() : thread_([this](std::stop_token stop) { loop(stop); }) {}

SolverWorker::~SolverWorker() {
  {
    std::lock_guard lock(mutex_);
    cancel_step_locked();
  }
  thread_.request_stop();
  wake_.notify_all();
}

void SolverWorker::cancel_step_locked() {
  step_stop_.request_stop();
  step_stop_ = std::stop_source();
}

std::uint64_t SolverWorker::set_problem(core::Problem problem, const core::SolverParams& params, bool from_original) {
  std::lock_guard lock(mutex_);
  pending_problem_ = std::move(problem);
  params_ = params;
  rebuild_ = true;
  from_original_ = from_original;
  pending_features_.clear();
  latest_.reset(); // of another problem: never to be shown again
  cancel_step_locked();
  wake_.notify_all();
  return ++generation_;
}

std::uint64_t SolverWorker::set_features(std::vector<core::Feature> features, int photo) {
  std::lock_guard lock(mutex_);
  if (pending_problem_ && photo < pending_problem_->photo_count()) pending_problem_->photo(photo).features = std::move(features);
  else pending_features_[photo] = std::move(features);
  rebuild_ = true;
  cancel_step_locked();
  wake_.notify_all();
  return ++generation_;
}

std::uint64_t SolverWorker::set_params(const core::SolverParams& params, bool from_original) {
  std::lock_guard lock(mutex_);
  params_ = params;
  rebuild_ = true;
  from_original_ = from_original_ || from_original;
  cancel_step_locked();
  wake_.notify_all();
  return ++generation_;
}

void SolverWorker::set_on_publish(std::function<void()> callback) {
  std::lock_guard lock(mutex_);
  on_publish_ = std::move(callback);
}

void SolverWorker::run() {
  std::lock_guard lock(mutex_);
  running_ = true;
  wake_.notify_all();
}

void SolverWorker::pause() {
  std::lock_guard lock(mutex_);
  running_ = false;
  steps_requested_ = 0;
}

void SolverWorker::step() {
  std::lock_guard lock(mutex_);
  running_ = false;
  if (steps_generation_ != generation_) steps_requested_ = 0;
  steps_generation_ = generation_;
  // A converged solve takes no step: one asked for now must not run after the next edit.
  if ((status_.converged || status_.iteration >= params_.iterations) && !rebuild_ && status_.generation == generation_)
    return;
  ++steps_requested_;
  wake_.notify_all();
}

std::uint64_t SolverWorker::reset() {
  std::lock_guard lock(mutex_);
  // The solver keeps its caches: back to the original shape, nothing refactored.
  running_ = false;
  steps_requested_ = 0;
  rebuild_ = true;
  from_original_ = true;
  latest_.reset();
  cancel_step_locked();
  wake_.notify_all();
  return ++generation_;
}

std::shared_ptr<const core::Snapshot> SolverWorker::latest() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

std::vector<core::StepStats> SolverWorker::steps(std::uint64_t generation) const {
  std::lock_guard lock(mutex_);
  if (!latest_ || latest_->generation != generation) return {};
  return steps_;
}

SolverWorker::Status SolverWorker::status() const {
  std::lock_guard lock(mutex_);
  Status s = status_;
  s.running = running_;
  return s;
}

namespace {

bool same_mesh(const core::Mesh& a, const core::Mesh& b) {
  return a.V.rows() == b.V.rows() && a.F.rows() == b.F.rows() && a.V == b.V && a.F == b.F;
}

} // namespace

std::string SolverWorker::apply(Edit edit, std::unique_ptr<core::Solver>& solver, core::Problem& problem,
                                bool& usable, bool& photo_pending, std::set<int>& features_pending) {
  try {
    // `problem` is always the latest asked for; what the solver has not taken
    // of it yet (a photo it refused) stays pending and goes with the next edit.
    if (edit.problem) {
      // The living solver takes photo 0's new subject (set_photo); another
      // photo's new subject, or another count of photos, needs a new solver.
      bool keep = solver && same_mesh(solver->problem().mesh, edit.problem->mesh) &&
                  solver->problem().photo_count() == edit.problem->photo_count();
      for (int k = 1; keep && k < edit.problem->photo_count(); ++k) {
        const core::Photo& now = edit.problem->photo(k);
        const core::Photo& was = solver->problem().photo(k);
        keep = now.image_width == was.image_width && now.image_height == was.image_height && now.alpha == was.alpha &&
               now.alpha_from_mask == was.alpha_from_mask;
      }
      problem = std::move(*edit.problem);
      if (!keep) {
        usable = false;
        photo_pending = false;
        solver.reset(); // free its memory before the next one takes as much
        solver = std::make_unique<core::Solver>(problem, edit.params, edit.generation);
        features_pending.clear();
        usable = true;
        return {};
      }
      photo_pending = true; // the same mesh: a photo or feature edit of the scene, kept in the living solver
    } else {
      for (auto& [k, features] : edit.features)
        if (k < problem.photo_count()) problem.photo(k).features = features;
    }
    if (!solver) {
      // The last problem was refused: try again with the edit applied.
      solver = std::make_unique<core::Solver>(problem, edit.params, edit.generation);
      photo_pending = false;
      features_pending.clear();
      usable = true;
      return {};
    }
    usable = false; // until every part of the edit is taken
    if (photo_pending) {
      solver->set_photo(problem.image_width, problem.image_height, problem.alpha, problem.features,
                        problem.alpha_from_mask);
      photo_pending = false;
      for (int k = 1; k < problem.photo_count(); ++k) features_pending.insert(k);
    } else {
      for (const auto& [k, features] : edit.features) features_pending.insert(k);
    }
    // Every photo whose features the solver has not taken yet, this edit's
    // and any it refused before: never a step on another photo's stale pairs.
    while (!features_pending.empty()) {
      const int k = *features_pending.begin();
      if (k < problem.photo_count()) solver->set_photo_features(k, problem.photo(k).features);
      features_pending.erase(features_pending.begin());
    }
    solver->set_params(edit.params);
    if (edit.from_original) solver->restart_from(problem.mesh.V);
    solver->set_generation(edit.generation);
    usable = true;
  } catch (const std::exception& e) { // bad_alloc too: the viewer says it and lives on
    return describe(e);
  }
  return {};
}

void SolverWorker::loop(std::stop_token stop) {
  // Below the render loop: a frame must never wait for a step.
  setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), 10);
  std::unique_ptr<core::Solver> solver;
  core::Problem problem; // the last problem asked for, with its latest features
  bool usable = false;   // the solver holds the latest edit and may step
  bool photo_pending = false; // `problem`'s photo is not yet the solver's (it refused it)
  std::set<int> features_pending; // photos whose features are not yet the solver's (it refused them)
  core::DrawArrays previous_draw; // what the last step's snapshot drew: unchanged arrays are shared
  while (!stop.stop_requested()) {
    std::stop_token step_token;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, stop, [&] {
        const bool can_step =
            usable && solver && !solver->converged() && solver->iteration() < params_.iterations;
        return rebuild_ || ((running_ || steps_requested_ > 0) && (can_step || !usable));
      });
      if (stop.stop_requested()) return;
      if (rebuild_) {
        Edit edit;
        edit.problem = std::move(pending_problem_);
        edit.features = std::move(pending_features_);
        pending_problem_.reset();
        pending_features_.clear();
        edit.params = params_;
        edit.from_original = from_original_;
        edit.generation = generation_; // bumped by the command that asked for this rebuild
        rebuild_ = false;
        from_original_ = false;
        // Steps asked for before this edit were for the solve it replaces.
        if (steps_generation_ != edit.generation) steps_requested_ = 0;
        lock.unlock();
        // Outside the lock: a new mesh builds its solver here (the factorisations wait for the first step).
        const std::string error = apply(std::move(edit), solver, problem, usable, photo_pending, features_pending);
        lock.lock();
        status_.error = error;
        status_.generation = generation_;
        status_.iteration = 0;
        status_.converged = false;
        if (!usable) running_ = false;
        continue;
      }
      if (!usable) {
        running_ = false;
        steps_requested_ = 0;
        continue;
      }
      if (steps_requested_ > 0) --steps_requested_;
      step_token = step_stop_.get_token();
      status_.busy = true;
      status_.phase = core::to_string(core::Phase::Geodesics);
      status_.step_started = std::chrono::steady_clock::now();
    }
    std::optional<core::Snapshot> snap;
    std::string error;
    try {
      // The phase in flight, for the status bar: a first step on a large mesh takes a while.
      snap = solver->step(step_token, [this](core::Phase done) {
        std::lock_guard lock(mutex_);
        status_.phase = done == core::Phase::Visibility ? nullptr : core::to_string(static_cast<core::Phase>(static_cast<int>(done) + 1));
      });
      // What the viewer draws from a snapshot is made here, not on its UI thread
      // (15 ms for the 30 k lion: a dropped frame at every step).
      if (snap) {
        snap->textured_outline = core::textured_region_outline(problem.mesh.F, snap->uv, snap->textured,
                                                               problem.image_width, problem.image_height);
        snap->draw = core::DrawArrays::make(snap->V, snap->normals, snap->cameras, snap->textured, snap->stretch,
                                            &previous_draw);
        previous_draw = snap->draw;
      }
    } catch (const std::bad_alloc&) {
      error = "not enough memory for this step";
    } catch (const std::exception& e) {
      error = describe(e);
    }
    std::function<void()> notify;
    {
      std::lock_guard lock(mutex_);
      status_.busy = false;
      status_.phase = nullptr;
      if (!error.empty()) {
        status_.error = error;
        running_ = false;
      }
      // A command since the step began bumped the generation: the step is stale.
      if (snap && snap->generation == generation_) {
        status_.iteration = snap->iteration;
        status_.converged = snap->converged;
        // A solve restarts at iteration 1 (every edit restarts it): its steps start again.
        if (snap->iteration == 1 || !latest_ || latest_->generation != snap->generation) steps_.clear();
        steps_.push_back(core::StepStats::of(*snap));
        latest_ = std::make_shared<const core::Snapshot>(std::move(*snap));
        if (solver->converged() || solver->iteration() >= params_.iterations) running_ = false;
      }
      notify = on_publish_;
    }
    if (notify) notify(); // outside the lock: the callback may read the worker
  }
}

bool should_adopt(const std::shared_ptr<const core::Snapshot>& offered,
                  const std::shared_ptr<const core::Snapshot>& shown, std::uint64_t requested_generation,
                  const core::Mesh& mesh) {
  return offered && offered != shown && offered->generation >= requested_generation &&
         offered->V.rows() == mesh.V.rows() && offered->uv.rows() == mesh.V.rows() &&
         offered->cameras.rows() == mesh.V.rows() &&
         offered->textured.size() == static_cast<std::size_t>(mesh.F.rows()) &&
         offered->stretch.size() == static_cast<std::size_t>(mesh.F.rows());
}

} // namespace morphotex::app
