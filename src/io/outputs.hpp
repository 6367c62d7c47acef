#pragma once
// The files of a run directory: summary.json, history.csv, bonds.csv, bond_history.csv,
// shape_at_peak.csv, trajectory.csv.
#include <array>
#include <string>

#include <nlohmann/json.hpp>

#include "run/results.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

// history.csv: header "name [unit]", one row per sample.
std::string history_csv(const HistoryTable& table);
// trajectory.csv: time, body name, position, velocity, speed, angular velocity, kinetic
// energies, contact count and the ground's height under it of every rock at the history rows.
std::string trajectory_csv(const std::vector<RockTrajectory>& rocks);
// A row of bonds.csv: the state of one bond.
struct BondRow {
  std::string stem;
  int bond = 0, node_i = 0, node_j = 0;  // in the stem
  Vec3 midpoint = Vec3::Zero();          // [m]
  double normal_force = 0.0;             // [N] tension positive
  Vec2 shear_force = Vec2::Zero();       // [N] bond frame y, z
  double twist_moment = 0.0;             // [N*m]
  double bending_moment = 0.0;           // [N*m] |M|
  Vec2 bending_moment_yz = Vec2::Zero(); // [N*m] bond frame y, z
  double envelope = 0.0, m_elast = 0.0, m_rupt = 0.0;  // [N*m]
  double utilisation = 0.0;              // [-] |M| / M_Rupt
  bool yielded = false, broken = false;
  double broken_time = -1.0;             // [s]
  double plastic_work = 0.0;             // [J]
};
std::vector<BondRow> bond_rows(const CompiledScenario& scenario, const State& state);
// bonds.csv: the final state of every bond (bond_rows).
std::string bonds_csv(const CompiledScenario& scenario, const State& state);
// shape_at_peak.csv: stem, node (in the stem), initial and current position [m] of every node.
std::string shape_csv(const Model& model, const std::vector<Vec3>& positions);
// summary.json: resolved inputs, time step, steps, wall time, curve summaries, failures, final
// energies, version; "anchors" and "cables" only when the scenario has some.
nlohmann::json summary_json(const CompiledScenario& scenario, const RunResult& result);
// Impact measures of each free rigid body (peak contact force, contact duration, rebound, the
// stem's deflection under it, the energy it gave).
nlohmann::json bodies_summary_json(const std::vector<BodyImpact>& bodies);
// What each anchor did: its node, peak moment and rotation, yield (time), plastic rotation and
// work, release (time, -1: never).
nlohmann::json anchors_summary_json(const Model& model, const State& state);
// What each cable did: its node, peak force, break (time, -1: never).
nlohmann::json cables_summary_json(const Model& model, const State& state);
// The final energy ledger (every term of physics/energy_terms.hpp), what the stems absorbed, the
// initial energy and the balance error.
nlohmann::json energy_json(const State& state);
// The verdict (docs/model.md section 12), added to `summary` only when the scenario has one:
// "verdict" (the scenario's: a string), "verdict_rule" (the line and thresholds) and "verdicts"
// (one object per rock).
void add_verdict_summary(nlohmann::json& summary, const CompiledScenario& scenario,
                         const RunResult& result);
// The resolved model inputs (materials with defaults, stem geometry, supports, loads).
nlohmann::json resolved_inputs_json(const CompiledScenario& scenario);

// The scenario with its [[structures]] expanded (CompiledScenario::spec) as a TOML file to be
// written into the folder `dir`: a terrain's grid path is rewritten relative to dir (absolute when
// there is no relative path), so that the file runs from there as it is.
std::string generated_scenario_toml(const CompiledScenario& scenario, const std::string& dir);
// How the settling ended ([simulation] settling_time).
nlohmann::json settling_json(const SettleReport& settling);

// Every file a run may leave in its folder (outputs, manifest, checkpoint, the figures of
// `stemdem plot`) but the ParaView folder `paraview/`: what a new run into the folder removes
// first, so that nothing of an earlier run is left beside its results.
inline constexpr std::array<const char*, 16> kRunFolderFiles{
    "history.csv", "bonds.csv", "bond_history.csv", "shape_at_peak.csv", "trajectory.csv",
    "generated_scenario.toml", "summary.json", "manifest.json", "checkpoint.bin",
    "load_deflection.png", "load_deflection_time.png", "energy_budget.png", "moment_rotation.png",
    "shape_at_peak.png", "trajectory.png", "stem_energy.png"};

// Creates dir if needed and writes the files atomically: history.csv, bonds.csv, bond_history.csv
// (RunResult::bond_history), when there is a peak shape_at_peak.csv, when there are rocks
// trajectory.csv, when the scenario has [[structures]] generated_scenario.toml, and last
// summary.json (with "settling" when the scenario settles).
// Returns the names of the files written, in that order.
std::vector<std::string> write_run_outputs(const std::string& dir, const CompiledScenario& scenario,
                       const RunResult& result);

}  // namespace stemdem
