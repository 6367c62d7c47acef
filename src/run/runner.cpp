#include "run/runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/error.hpp"
#include "physics/step.hpp"
#include "run/equilibrium.hpp"
#include "run/recorders.hpp"
#include "run/verdict.hpp"

namespace stemdem {

double energy_balance_scale(const State& s) {
  const EnergyLedger& e = s.energy;
  return std::abs(s.initial_energy) + std::abs(e.work_external_loads) + std::abs(e.work_gravity) +
         std::abs(e.work_prescribed);
}

double energy_balance_error(const State& s) {
  const EnergyLedger& e = s.energy;
  const double imbalance = e.stored() + e.dissipated() - s.initial_energy - e.work_in();
  const double scale = energy_balance_scale(s);
  return scale > 0.0 ? std::abs(imbalance) / scale : std::abs(imbalance);
}

// Summing the reactions of several nodes gives the force that crosses a cut around them (both
// supports of a beam: the whole load it carries), in the order reactions, then point loads, so
// that a one-node probe adds what it always added.
double probe_load(const Probe& p, const State& s) {
  if (p.body >= 0)  // what the body pushes on the rest with
    return -s.body_contact_force[static_cast<std::size_t>(p.body)].dot(p.direction);
  Vec3 f = Vec3::Zero();
  for (int c : p.constrained) f += s.reaction_force[static_cast<std::size_t>(c)];
  for (int l : p.loads) f += s.load_force[static_cast<std::size_t>(l)];
  return f.dot(p.direction);
}

double probe_deflection(const Model& m, const Probe& p, const State& s) {
  if (p.body >= 0) {
    const auto b = static_cast<std::size_t>(p.body);
    return (s.body_position[b] - m.body_initial_position[b]).dot(p.direction);
  }
  // Begun at the first node, not at 0: a one-node probe keeps the sign of a zero (-0 at rest).
  auto along = [&](NodeIndex n) { return (s.position[n] - m.node_initial_position[n]).dot(p.direction); };
  double sum = along(p.nodes.front());  // [m]
  for (std::size_t k = 1; k < p.nodes.size(); ++k) sum += along(p.nodes[k]);
  return sum / static_cast<double>(p.nodes.size());
}

double probe_load(const CompiledScenario& sc, const State& s) {
  return sc.probe ? probe_load(*sc.probe, s) : 0.0;
}

double probe_deflection(const CompiledScenario& sc, const State& s) {
  return sc.probe ? probe_deflection(sc.model, *sc.probe, s) : 0.0;
}

namespace {

using clock = std::chrono::steady_clock;

void check_stability(const State& s) {
  const EnergyLedger& e = s.energy;
  const double total = e.stored() + e.dissipated();
  if (!std::isfinite(total) || !std::isfinite(e.work_in()))
    throw SimulationError(fmt::format(
        "the run became unstable at t = {:.6g} s (step {}): the energy is not finite (NaN). "
        "Reduce simulation.time_step or time_step_safety.", s.time, s.step));
  const double imbalance = std::abs(total - s.initial_energy - e.work_in());
  const double scale = energy_balance_scale(s);
  if (imbalance > 0.5 * scale + 1e-9 && imbalance > 1e-6)
    throw SimulationError(fmt::format(
        "the run became unstable at t = {:.6g} s (step {}): {:.6g} J of energy appeared that no "
        "load put in (input energy {:.6g} J). Reduce simulation.time_step or time_step_safety.",
        s.time, s.step, imbalance, scale));
}

// Saves the run at the multiples of the interval (where they fall changes nothing in the run),
// at the end of a run with an interval, and where an interrupted run stopped. Last of the step
// recorders, so that a checkpoint holds what every other recorder did at that step; first at the
// end (reverse order), so that it holds nothing of where an interrupted run stopped.
class CheckpointRecorder final : public Recorder {
 public:
  CheckpointRecorder(const RunOptions& options, std::function<void()> save)
      : enabled_(static_cast<bool>(options.on_checkpoint)),
        interval_(enabled_ ? options.checkpoint_interval : 0.0), save_(std::move(save)) {}
  void on_start(const State& s, bool) override {
    next_ = interval_ > 0.0 ? next_multiple(s.time) : std::numeric_limits<double>::infinity();
  }
  void on_step(const StepView& v) override {
    if (v.state.time >= next_ && !v.last) {
      save_();
      next_ = next_multiple(v.state.time);
    }
  }
  void on_end(const State&, bool interrupted) override {
    if (enabled_ && (interrupted || interval_ > 0.0)) save_();
  }

 private:
  double next_multiple(double t) const { return (std::floor(t / interval_) + 1.0) * interval_; }
  bool enabled_;
  double interval_;  // [s], 0: none
  double next_ = std::numeric_limits<double>::infinity();
  std::function<void()> save_;
};

// Calls on_progress about once per second of wall time, with the time left at the step rate
// smoothed over the last few reports.
class ProgressRecorder final : public Recorder {
 public:
  ProgressRecorder(const RunOptions& options, clock::time_point wall_start, double time_step,
                   std::int64_t end_step)
      : on_progress_(options.on_progress), wall_start_(wall_start), rate_wall_(wall_start),
        next_(wall_start + std::chrono::seconds(1)), time_step_(time_step), end_step_(end_step) {}
  void on_start(const State& s, bool) override {
    start_step_ = rate_step_ = check_step_ = s.step;
    next_check_ = s.step + 1;
    check_wall_ = clock::now();
  }
  void on_step(const StepView& v) override {
    const State& s = v.state;
    if (s.step < next_check_ || !on_progress_) return;
    const auto now = clock::now();
    // The next look at the clock about 10 ms of steps later: every step of a large model, every
    // thousand of a small one (where reading the clock each step would cost a few per cent).
    const double since = std::chrono::duration<double>(now - check_wall_).count();
    const double steps = static_cast<double>(s.step - check_step_);
    stride_ = static_cast<std::int64_t>(std::clamp(0.01 * steps / std::max(since, 1e-9), 1.0, 1024.0));
    check_step_ = s.step;
    check_wall_ = now;
    next_check_ = s.step + stride_;
    if (now < next_) return;
    const double recent = static_cast<double>(s.step - rate_step_) /
                          std::chrono::duration<double>(now - rate_wall_).count();
    rate_ = rate_ > 0.0 ? 0.7 * rate_ + 0.3 * recent : recent;
    rate_step_ = s.step;
    rate_wall_ = now;
    Progress p;
    p.time = s.time;
    p.end_time = load_times_ && end_step_ > 0
                     ? (*load_times_)[static_cast<std::size_t>(end_step_ - 1)]
                     : static_cast<double>(end_step_) * time_step_;
    p.step = s.step;
    p.wall_seconds = std::chrono::duration<double>(now - wall_start_).count();
    p.steps_per_second = static_cast<double>(s.step - start_step_) / p.wall_seconds;
    p.seconds_left = static_cast<double>(end_step_ - s.step) / rate_;
    on_progress_(p);
    next_ = now + std::chrono::seconds(1);
  }
  void set_end_step(std::int64_t end_step) { end_step_ = end_step; }
  // A static run's steps are its load times (equilibrium.hpp), not multiples of the time step.
  void use_load_times(const std::vector<double>* times) { load_times_ = times; }

 private:
  std::function<void(const Progress&)> on_progress_;
  clock::time_point wall_start_, rate_wall_, next_;
  double time_step_;      // [s]
  std::int64_t end_step_;
  const std::vector<double>* load_times_ = nullptr;
  std::int64_t start_step_ = 0, rate_step_ = 0;
  std::int64_t check_step_ = 0, next_check_ = 0, stride_ = 1;  // when to read the clock
  clock::time_point check_wall_;
  double rate_ = 0.0;  // [steps/s]
};

}  // namespace

RunSnapshot initial_snapshot(const CompiledScenario& sc) {
  RunSnapshot start;
  start.state = sc.initial_state;
  start.runner.next_sample = sc.history_interval;
  start.runner.end_step = sc.step_count;
  if (sc.solver == SolverKind::Static) {
    // A static run's steps are its load times; it starts from the unloaded configuration, with
    // no reaction yet (initialize_dynamics gave the drives their impulsive start).
    start.runner.end_step = static_cast<std::int64_t>(static_load_times(sc).times.size());
    State& s = start.state;
    std::fill(s.reaction_force.begin(), s.reaction_force.end(), Vec3::Zero());
    std::fill(s.reaction_torque.begin(), s.reaction_torque.end(), Vec3::Zero());
    std::fill(s.body_contact_force.begin(), s.body_contact_force.end(), Vec3::Zero());
    std::fill(s.body_force.begin(), s.body_force.end(), Vec3::Zero());
    // At rest: a drive that starts at speed gave its node a velocity, which no equilibrium has.
    std::fill(s.velocity.begin(), s.velocity.end(), Vec3::Zero());
    std::fill(s.angular_velocity.begin(), s.angular_velocity.end(), Vec3::Zero());
    std::fill(s.angular_momentum.begin(), s.angular_momentum.end(), Vec3::Zero());
    std::fill(s.body_velocity.begin(), s.body_velocity.end(), Vec3::Zero());
    s.initial_energy -= s.energy.kinetic();
    s.energy.kinetic_translation = s.energy.kinetic_rotation = s.energy.kinetic_bodies = 0.0;
    for (std::size_t l = 0; l < sc.model.loads.size(); ++l) {
      s.load_force[l] = sc.model.loads[l].factor(0.0) * sc.model.loads[l].force;
      s.load_moment[l] = sc.model.loads[l].factor(0.0) * sc.model.loads[l].moment;
    }
  }
  return start;
}

RunResult run(const CompiledScenario& sc, const RunOptions& options) {
  return run(sc, initial_snapshot(sc), options);
}

RunResult run(const CompiledScenario& sc, RunSnapshot from, const RunOptions& options) {
  Runner runner(sc, std::move(from), options);
  runner.advance(std::numeric_limits<std::int64_t>::max());
  return runner.finish();
}

struct Runner::Parts {
  Parts(const CompiledScenario& scenario, RunSnapshot snapshot, const RunOptions& run_options)
      : sc(scenario), options(run_options), wall_start(clock::now()), from(std::move(snapshot)),
        wall_before(from.runner.wall_seconds), start_step(from.state.step),
        resumed(!from.sections.empty()), history(sc),
        bond_samples(sc), probe(sc), impacts(sc), trajectories(sc),
        checkpoints(options, [this] { options.on_checkpoint(take_snapshot()); }),
        progress(options, wall_start, sc.model.time_step, from.runner.end_step) {}

  double wall_now() const {
    return wall_before + std::chrono::duration<double>(clock::now() - wall_start).count();
  }
  // The state, the runner's variables and every recorder's part, as they are now.
  RunSnapshot take_snapshot() {
    RunSnapshot snapshot;
    snapshot.state = from.state;
    snapshot.runner = from.runner;
    snapshot.runner.wall_seconds = wall_now();
    for (Recorder* r : recorders) {
      const std::string name = r->name();
      if (name.empty()) continue;
      ByteWriter w;
      Saver ar(w);
      r->save(ar);
      snapshot.sections.push_back({name, w.take()});
    }
    return snapshot;
  }

  const CompiledScenario& sc;
  RunOptions options;  // a copy: a caller may pass a temporary
  clock::time_point wall_start;
  RunSnapshot from;  // from.state is the state being stepped, from.runner the loop variables
  double wall_before;
  std::int64_t start_step;  // the step it started from (> 0: a resumed run)
  bool resumed;
  bool interrupted = false;
  bool finished = false;
  // The recorders, in the order they see each step.
  HistoryRecorder history;
  BondSampleRecorder bond_samples;
  ProbeRecorder probe;
  BodyImpactRecorder impacts;
  TrajectoryRecorder trajectories;
  CheckpointRecorder checkpoints;
  ProgressRecorder progress;
  std::vector<Recorder*> recorders;
  // The static solver (solver = "static") and its load times.
  std::unique_ptr<EquilibriumSolver> equilibrium;
  LoadTimes load_times;
};

Runner::Runner(const CompiledScenario& sc, RunSnapshot from, const RunOptions& options)
    : parts_(std::make_unique<Parts>(sc, std::move(from), options)) {
  Parts& r = *parts_;
  r.recorders = {&r.history, &r.probe, &r.bond_samples, &r.impacts, &r.trajectories};
  r.recorders.insert(r.recorders.end(), options.recorders.begin(), options.recorders.end());
  r.recorders.push_back(&r.checkpoints);
  r.recorders.push_back(&r.progress);
  if (r.resumed) {
    for (Recorder* rec : r.recorders) {
      const std::string name = rec->name();
      if (name.empty()) continue;
      const RecorderSection* section = r.from.section(name);
      if (!section)
        throw InputError(SourceLocation{}, "",
                         fmt::format("cannot resume: the checkpoint has no '{}' part (was it "
                                     "written by a run with other outputs?)", name));
      try {
        ByteReader reader(section->bytes);
        Loader ar(reader);
        rec->load(ar);
        if (reader.remaining() != 0)
          throw DecodeError(fmt::format("{} bytes left over", reader.remaining()));
      } catch (const DecodeError& e) {
        throw InputError(SourceLocation{}, "",
                         fmt::format("corrupted checkpoint: its '{}' part does not decode ({})",
                                     name, e.what()));
      }
    }
  }
  if (sc.solver == SolverKind::Static) {
    r.equilibrium = std::make_unique<EquilibriumSolver>(sc);
    r.load_times = static_load_times(sc);
    r.progress.use_load_times(&r.load_times.times);
    if (!r.resumed && r.from.state.step == 0) r.equilibrium->start(r.from.state);
  }
  for (Recorder* rec : r.recorders) rec->on_start(r.from.state, r.resumed);
}

Runner::~Runner() = default;

std::int64_t Runner::advance(std::int64_t target_step) {
  Parts& r = *parts_;
  const CompiledScenario& sc = r.sc;
  const Model& m = sc.model;
  State& s = r.from.state;
  RunnerProgress& p = r.from.runner;
  const std::int64_t first = s.step;
  if (r.equilibrium) {
    // Static: one equilibrium per load time, the recorders also called at the equilibria of the
    // events between them (first yields, a bond reaching M_Rupt).
    const auto on_event = [&r](const State& at) {
      const StepView view{at, false, false};
      for (Recorder* rec : r.recorders) rec->on_step(view);
    };
    while (!r.interrupted && !r.finished && s.step < p.end_step && s.step < target_step) {
      const auto k = static_cast<std::size_t>(s.step);
      const std::string reason = r.equilibrium->advance(s, r.load_times.times[k], on_event);
      s.step += 1;
      if (!reason.empty()) {
        p.stop_reason = reason;
        p.end_step = s.step;
        p.stopped_after_failure = true;
      } else if (s.failures.size() != p.failures_seen && p.failures_seen == 0 && sc.stop_after_failure) {
        const double t_end = s.failures.front().time + *sc.stop_after_failure;
        const auto& times = r.load_times.times;
        const auto end = static_cast<std::int64_t>(
            std::lower_bound(times.begin(), times.end(), t_end - 1e-12 * sc.duration) - times.begin()) + 1;
        if (end < p.end_step) {
          p.end_step = std::max(end, s.step);
          p.stopped_after_failure = true;
          r.progress.set_end_step(p.end_step);
        }
      }
      p.failures_seen = s.failures.size();
      const bool last = s.step >= p.end_step;
      const bool sample = r.load_times.row[k] != 0 || last;
      if (sample) check_stability(s);
      const StepView view{s, sample, last};
      for (Recorder* rec : r.recorders) rec->on_step(view);
      if (r.options.stop_requested && *r.options.stop_requested != 0 && !last) r.interrupted = true;
    }
    return s.step - first;
  }
  while (!r.interrupted && !r.finished && s.step < p.end_step && s.step < target_step) {
    step(m, s, r.options.profile);
    if (s.failures.size() != p.failures_seen) {
      if (p.failures_seen == 0 && sc.stop_after_failure) {
        // Compared as doubles: a huge stop_after_failure must not overflow the step count.
        const double extra_steps = std::ceil(*sc.stop_after_failure / m.time_step);
        if (extra_steps < static_cast<double>(p.end_step - s.step)) {
          const auto extra = static_cast<std::int64_t>(extra_steps);
          p.end_step = s.step + extra;
          p.stopped_after_failure = true;
          r.progress.set_end_step(p.end_step);
        }
      }
      p.failures_seen = s.failures.size();
    }
    const bool last = s.step >= p.end_step;
    const bool sample = s.time >= p.next_sample - 1e-12 * sc.history_interval || last;
    if (sample) {
      check_stability(s);
      const double tolerance = 1e-12 * sc.history_interval;
      if (s.time + tolerance - p.next_sample <= 2.0 * sc.history_interval) {
        while (p.next_sample <= s.time + tolerance) p.next_sample += sc.history_interval;
      } else {
        // An interval shorter than the step (a row every step) or too small to add to the time:
        // the next multiple, counted, so that the sampling always moves past this step.
        p.next_sample = (std::floor((s.time + tolerance) / sc.history_interval) + 1.0) *
                        sc.history_interval;
        if (!(p.next_sample > s.time) || !std::isfinite(p.next_sample))
          p.next_sample = std::nextafter(s.time, std::numeric_limits<double>::infinity());
      }
    }
    const StepView view{s, sample, last};
    for (Recorder* rec : r.recorders) rec->on_step(view);
    // Read at every step (one load): a stop is immediate even when a step takes seconds.
    if (r.options.stop_requested && *r.options.stop_requested != 0 && !last)
      r.interrupted = true;
  }
  return s.step - first;
}

bool Runner::done() const {
  return parts_->interrupted || parts_->finished || parts_->from.state.step >= parts_->from.runner.end_step;
}
bool Runner::interrupted() const { return parts_->interrupted; }
std::int64_t Runner::end_step() const { return parts_->from.runner.end_step; }
const State& Runner::state() const { return parts_->from.state; }
RunSnapshot Runner::snapshot() const { return parts_->take_snapshot(); }

RunResult Runner::finish() {
  Parts& r = *parts_;
  if (r.finished) throw std::logic_error("Runner::finish called twice");
  r.finished = true;
  const Model& m = r.sc.model;
  State& s = r.from.state;
  const RunnerProgress& p = r.from.runner;
  // A run ended before its last step (stopped, or a step-by-step run ended early) ends as an
  // interrupted one.
  const bool interrupted = r.interrupted || s.step < p.end_step;
  check_stability(s);
  for (auto rec = r.recorders.rbegin(); rec != r.recorders.rend(); ++rec) (*rec)->on_end(s, interrupted);

  RunResult result;
  result.start_step = r.start_step;
  result.interrupted = interrupted;
  result.steps = s.step;
  result.end_time = s.time;
  result.stopped_after_failure = p.stopped_after_failure;
  result.stop_reason = p.stop_reason;
  result.wall_seconds = r.wall_now();
  result.final_state = std::move(s);
  result.stems = stem_energies(m, result.final_state);
  for (Recorder* rec : r.recorders) rec->finish(result);
  if (r.sc.verdict) result.verdicts = judge_rocks(*r.sc.verdict, result.trajectories);
  return result;
}

}  // namespace stemdem
