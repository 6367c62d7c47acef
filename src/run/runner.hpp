#pragma once
// Runs a compiled scenario: steps the state, samples the history, detects instabilities and
// failures. The library entry point shared by the command line, validation and calibration.
#include <chrono>
#include <csignal>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "physics/state.hpp"
#include "run/bond_history.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

// A table of time series: named columns with units, one row per sample.
struct HistoryTable {
  std::vector<std::string> names;  // "time", "load", ...
  std::vector<std::string> units;  // "s", "N", ...
  std::vector<double> values;      // row-major
  std::size_t column_count() const { return names.size(); }
  std::size_t row_count() const { return names.empty() ? 0 : values.size() / names.size(); }
  double at(std::size_t row, std::size_t col) const { return values[row * names.size() + col]; }
  std::size_t column(const std::string& name) const;  // index, throws std::out_of_range
  std::vector<double> series(const std::string& name) const;
};

// The runner's own loop variables. With the State they are everything a run needs to continue
// bit-identically: run() starts from both, a checkpoint (io/checkpoint.hpp) stores both.
struct RunProgress {
  HistoryTable history;             // the rows sampled so far (the first one at t = 0)
  double next_sample = 0.0;         // [s] time of the next history row
  std::int64_t end_step = 0;        // the last step: the planned one, or earlier after a failure
  bool stopped_after_failure = false;  // end_step was brought forward by stop_after_failure
  std::size_t failures_seen = 0;    // size of State::failures after the previous step
  bool yielded = false;             // a bond has yielded
  double first_yield_time = -1.0;   // [s] when the first bond first yielded, -1: never
  double first_yield_load = 0.0;    // [N] probe load then
  // The peak a press reads: the largest probe load after t = 0 and before the first failure.
  double peak_load = -std::numeric_limits<double>::infinity();  // [N], -inf: none yet
  double deflection_at_peak = 0.0;  // [m]
  double wall_seconds = 0.0;        // [s] wall time of the earlier parts of a resumed run
  BondSamples bond_samples;         // |M| and |theta| of every bond at the history rows
  std::vector<Vec3> positions_at_peak;  // [m] node positions at peak_load (empty: no peak yet)
  std::vector<double> vtk_frame_times;  // [s] of the ParaView frames written so far (io/vtk.hpp)
};

// A point of a run that it can continue from: the state and the runner's progress.
struct RunSnapshot {
  State state;
  RunProgress progress;
};

// The start of a run: the scenario's initial state and the history row of t = 0.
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
  // Read every 1024 steps; once it is non-zero the run stops there (after on_checkpoint) and
  // returns with RunResult::interrupted. A signal handler may set it. May be null.
  const volatile std::sig_atomic_t* stop_requested = nullptr;
  // Folder of the run's files, for what is written during the run (the ParaView series of
  // [output] vtk_interval, in OUTPUT_DIR/paraview). Empty: no files.
  std::string output_dir;
};

struct RunResult {
  State final_state;
  HistoryTable history;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  double end_time = 0.0;              // [s]
  bool stopped_after_failure = false;
  // Probe curve summaries (zero without a probe).
  double peak_load = 0.0;             // [N] largest load before the first failure
  double deflection_at_peak = 0.0;    // [m]
  double elastic_stiffness = 0.0;     // [N/m] slope of load against deflection over 5-50% of
                                      // the deflection of the first loading (to first yield)
  double first_yield_load = 0.0;      // [N] load when the first bond first yielded (0: never)
  double first_yield_time = -1.0;     // [s]
  bool interrupted = false;           // stopped by RunOptions::stop_requested before the end
  std::int64_t start_step = 0;        // the step it started from (> 0: a resumed run)
  HistoryTable bond_history;          // bond_history.csv: time, M_k, theta_k (bond_history.hpp)
  std::vector<Vec3> positions_at_peak;  // [m] node positions at the peak load (empty: no probe)
  std::vector<std::string> paraview_collections;  // the .pvd files written, relative to output_dir
  std::size_t paraview_frames = 0;                // frames in each of them
};

// Throws SimulationError if the run becomes unstable (NaN, or energy appearing from nowhere).
RunResult run(const CompiledScenario& scenario, const RunOptions& options = {});
// Continues a run from a snapshot (initial_snapshot, or a checkpoint of the same scenario): the
// same code path as run(), which starts from initial_snapshot(scenario). Wall times add up.
RunResult run(const CompiledScenario& scenario, RunSnapshot from, const RunOptions& options = {});

// Relative energy balance error |stored + dissipated - initial - work_in| / scale, with scale the
// largest of the input energies seen (used by the instability check and reported in summaries).
double energy_balance_error(const State& state);
double energy_balance_scale(const State& state);

// Probe load [N] and deflection [m] of a state.
double probe_load(const CompiledScenario& scenario, const State& state);
double probe_deflection(const CompiledScenario& scenario, const State& state);

}  // namespace stemdem
