#pragma once
// Runs a compiled scenario: steps the state, samples the history, detects instabilities and
// failures. The library entry point shared by the command line, validation and calibration.
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "physics/state.hpp"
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

struct Progress {
  double time = 0.0;           // [s] simulated
  double end_time = 0.0;       // [s]
  std::int64_t step = 0;
  double steps_per_second = 0.0;
  double wall_seconds = 0.0;
};

struct RunOptions {
  // Called about once per second of wall time; may be empty.
  std::function<void(const Progress&)> on_progress;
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
};

// Throws SimulationError if the run becomes unstable (NaN, or energy appearing from nowhere).
RunResult run(const CompiledScenario& scenario, const RunOptions& options = {});

// Relative energy balance error |stored + dissipated - initial - work_in| / scale, with scale the
// largest of the input energies seen (used by the instability check and reported in summaries).
double energy_balance_error(const State& state);
double energy_balance_scale(const State& state);

// Probe load [N] and deflection [m] of a state.
double probe_load(const CompiledScenario& scenario, const State& state);
double probe_deflection(const CompiledScenario& scenario, const State& state);

}  // namespace stemdem
