#pragma once
// The files of a run directory: summary.json, history.csv, bonds.csv.
#include <string>

#include <nlohmann/json.hpp>

#include "run/runner.hpp"

namespace stemdem {

// history.csv: header "name [unit]", one row per sample.
std::string history_csv(const HistoryTable& table);
// bonds.csv: the final state of every bond.
std::string bonds_csv(const CompiledScenario& scenario, const State& state);
// summary.json: resolved inputs, time step, steps, wall time, curve summaries, failures, final
// energies, version.
nlohmann::json summary_json(const CompiledScenario& scenario, const RunResult& result);
// The resolved model inputs (materials with defaults, stem geometry, supports, loads).
nlohmann::json resolved_inputs_json(const CompiledScenario& scenario);

// Creates dir if needed and writes the three files atomically.
void write_run_outputs(const std::string& dir, const CompiledScenario& scenario,
                       const RunResult& result);

}  // namespace stemdem
