#pragma once
// Runs a compiled scenario: steps the state, hands every step to the recorders, detects
// instabilities and failures. The library entry point shared by the command line, validation,
// calibration, campaigns and the Python API.
#include <chrono>
#include <csignal>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "physics/state.hpp"
#include "physics/step_profile.hpp"
#include "run/recorder.hpp"
#include "run/results.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

// The start of a run: the scenario's initial state, nothing recorded yet.
RunSnapshot initial_snapshot(const CompiledScenario& scenario);

struct Progress {
  double time = 0.0;           // [s] simulated
  double end_time = 0.0;       // [s]
  std::int64_t step = 0;
  double steps_per_second = 0.0;  // of this part of the run (a resumed run: since the resume)
  double wall_seconds = 0.0;      // [s] since run() was called
  double seconds_left = 0.0;      // [s] wall time to end_time at the current rate
};

struct RunOptions {
  // Called about once per second of wall time; may be empty.
  std::function<void(const Progress&)> on_progress;
  // Simulated time between calls of on_checkpoint [s] (at the multiples of it); 0: none.
  double checkpoint_interval = 0.0;
  // Receives the snapshot to save: every checkpoint_interval, at the end of the run when
  // checkpoint_interval > 0, and when the run is stopped by stop_requested. May be empty.
  std::function<void(const RunSnapshot&)> on_checkpoint;
  // Read at every step; once it is non-zero the run stops there (after on_checkpoint) and
  // returns with RunResult::interrupted. A signal handler may set it. May be null.
  const volatile std::sig_atomic_t* stop_requested = nullptr;
  // More recorders, after the built-in ones (history, curves, bond samples, probe peak and
  // yield, body impacts) and before checkpointing and progress: e.g. the ParaView series of io.
  // Owned by the caller, alive for the call.
  std::vector<Recorder*> recorders;
  // Per-stage wall times of the steps are added to it (physics/step_profile.hpp); null: none.
  StepProfile* profile = nullptr;
};

class Runner;

// Throws SimulationError if the run becomes unstable (NaN, or energy appearing from nowhere).
RunResult run(const CompiledScenario& scenario, const RunOptions& options = {});
// Continues a run from a snapshot (initial_snapshot, or a checkpoint of the same scenario): the
// same code path as run(), which starts from initial_snapshot(scenario). Wall times add up.
// A snapshot that lacks the part of one of the recorders is refused (InputError).
RunResult run(const CompiledScenario& scenario, RunSnapshot from, const RunOptions& options = {});

// A run taken in parts (the Python API's step by step): the same loop as run(), which is
// Runner(scenario, from, options).advance(end) then finish(). The scenario must outlive it
// (the options are copied).
class Runner {
 public:
  // Loads a snapshot's recorder parts (InputError as for run()) and starts the recorders.
  Runner(const CompiledScenario& scenario, RunSnapshot from, const RunOptions& options);
  ~Runner();
  Runner(const Runner&) = delete;
  Runner& operator=(const Runner&) = delete;
  // Steps until State::step reaches `target_step` or the run's last step (the planned end, or
  // earlier after a failure with stop_after_failure), or a stop is requested. Returns the steps
  // taken. SimulationError as for run().
  std::int64_t advance(std::int64_t target_step);
  // The run reached its last step, or was stopped by stop_requested.
  bool done() const;
  bool interrupted() const;
  std::int64_t end_step() const;
  const State& state() const;
  // The point reached, to continue from (a Runner of the same scenario and options).
  RunSnapshot snapshot() const;
  // Ends the run where it is (interrupted unless the last step was reached) and returns its
  // result. Once only.
  RunResult finish();

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
};

// Relative energy balance error |stored + dissipated - initial - work_in| / scale, with scale the
// largest of the input energies seen (used by the instability check and reported in summaries).
double energy_balance_error(const State& state);
double energy_balance_scale(const State& state);

// Probe load [N] and deflection [m] of a state: of the main probe (0 without one), or of any.
double probe_load(const CompiledScenario& scenario, const State& state);
double probe_deflection(const CompiledScenario& scenario, const State& state);
double probe_load(const Probe& probe, const State& state);
double probe_deflection(const Model& model, const Probe& probe, const State& state);

}  // namespace stemdem
