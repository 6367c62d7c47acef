#pragma once
// The typed results of a run: what the writers of io serialise, what the command line prints,
// what the calibration, campaigns and the Python API read. Every number here is computed once,
// by the recorder that owns it (run/recorders.hpp).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/names.hpp"
#include "physics/state.hpp"
#include "physics/stem_impacts.hpp"
#include "run/history_table.hpp"

namespace stemdem {

// The probe's curve at the history rows, with the largest utilisation of the intact bonds.
struct SampledCurves {
  std::vector<double> time;             // [s]
  std::vector<double> load;             // [N] probe load (0 without a probe)
  std::vector<double> deflection;       // [m] probe deflection (0 without a probe)
  std::vector<double> max_utilisation;  // [-] largest |M| / M_Rupt of the intact bonds
};

// What a free rigid body did (a drop weight, a rock), measured at the history rows.
struct BodyImpact {
  int body = 0;                        // index in Model::bodies
  std::string name;
  double mass = 0.0;                   // [kg]
  Vec3 impact_velocity = Vec3::Zero(); // [m/s] at the start
  Vec3 final_velocity = Vec3::Zero();  // [m/s] at the end
  double peak_contact_force = 0.0;     // [N] largest |contact force| on it
  double contact_start = -1.0;         // [s] first step with a contact force, -1: none
  double contact_end = -1.0;           // [s] first step without one after the last contact
                                       // (the last step of a run that ends touching)
  double contact_duration = 0.0;       // [s] end - start
  double max_stem_deflection_under = 0.0;  // [m] of the stem node nearest to its start, along gravity
  double kinetic_energy_initial = 0.0;     // [J]
  double kinetic_energy_final = 0.0;       // [J]
  double energy_transferred = 0.0;  // [J] what it gave to what it hit: kinetic energy lost plus gravity's work
};

// The path of a rock (a free body that turns: a sphere or a clump) at the history rows.
struct RockTrajectory {
  int body = 0;  // index in Model::bodies
  std::string name;
  std::vector<double> time;              // [s]
  std::vector<Vec3> position;            // [m] centre of mass
  std::vector<Vec3> velocity;            // [m/s]
  std::vector<Vec3> angular_velocity;    // [rad/s] world
  std::vector<double> kinetic_translation;  // [J]
  std::vector<double> kinetic_rotation;     // [J]
  std::vector<int> contacts;             // contacts on it then
  // [m] height of the ground (the highest plane or terrain) under the centre; NaN where there is
  // none (off the terrain, over a hole, no ground): the slope profile along the path.
  std::vector<double> ground_height;
};

// How a rock's run ended against the structure (run/verdict.hpp, docs/model.md section 12).
enum class RockOutcome { Stopped, Passed, LeftDomain, Undecided };

inline constexpr std::array<NamedValue<RockOutcome>, 4> kRockOutcomeNames{{
    {RockOutcome::Stopped, "stopped"},
    {RockOutcome::Passed, "passed"},
    {RockOutcome::LeftDomain, "left_domain"},
    {RockOutcome::Undecided, "undecided"},
}};

struct RockVerdict {
  int body = 0;  // index in Model::bodies
  std::string name;
  RockOutcome outcome = RockOutcome::Undecided;
  double decided_time = -1.0;   // [s] when it was decided (undecided: the last row)
  double crossing_time = -1.0;  // [s] passed: its centre crossed the line (between rows, linear); -1: not
  double exit_time = -1.0;      // [s] left_domain: its centre left the domain (likewise); -1: not
  double rest_time = -1.0;      // [s] stopped, or undecided at rest: the first row of its last rest; -1: not
  Vec3 final_position = Vec3::Zero();  // [m] centre at the last row
  double final_speed = 0.0;            // [m/s] at the last row
  double upslope_distance = 0.0;  // [m] of the final centre from the line, upslope (< 0: downhill of it)
};

// The peak of one of [[output.probes]]: as the main probe's (before the first failure, after t = 0).
struct ProbePeak {
  std::string name;
  double peak_load = 0.0;           // [N]
  double deflection_at_peak = 0.0;  // [m]
};

struct RunResult {
  State final_state;           // failures and yields: final_state.failures, final_state.yields
  HistoryTable history;        // history.csv
  HistoryTable bond_history;   // bond_history.csv: time, M_k, theta_k (run/bond_history.hpp)
  SampledCurves curves;        // the probe curve at the history rows
  std::vector<BodyImpact> bodies;  // every free body, in model order
  std::vector<RockTrajectory> trajectories;  // every rock, in model order (trajectory.csv)
  std::vector<RockVerdict> verdicts;  // every rock, when the scenario has a verdict (else empty)
  // What the rocks did to each stem, in model order; empty without a rock (summary.json "stems").
  std::vector<StemEnergy> stems;
  std::int64_t steps = 0;
  std::int64_t start_step = 0;  // the step it started from (> 0: a resumed run)
  double wall_seconds = 0.0;    // [s] the whole run, earlier parts of a resumed run included
  double end_time = 0.0;        // [s]
  bool stopped_after_failure = false;
  // Why the run ended before its duration when no option asked for it: the static solver's "no
  // equilibrium after the failure of bond B at t = ..." (stopped_after_failure is then true);
  // "" otherwise.
  std::string stop_reason;
  bool interrupted = false;     // stopped by RunOptions::stop_requested before the end
  // Probe curve summaries (zero without a probe).
  double peak_load = 0.0;           // [N] largest load before the first failure
  double deflection_at_peak = 0.0;  // [m]
  double elastic_stiffness = 0.0;   // [N/m] slope of load against deflection over 5-50% of the
                                    // deflection of the first loading (to first yield)
  double first_yield_load = 0.0;    // [N] probe load when the first bond first yielded (0: never)
  double first_yield_deflection = 0.0;  // [m] probe deflection then (0: never)
  double first_yield_time = -1.0;   // [s], -1: never
  std::vector<Vec3> positions_at_peak;  // [m] node positions at the peak load (empty: no probe)
  std::vector<ProbePeak> probes;        // [[output.probes]], in file order
  // The events and the energy ledger, as the step reported them (in final_state).
  const std::vector<FailureEvent>& failures() const { return final_state.failures; }
  const std::vector<YieldEvent>& yields() const { return final_state.yields; }
  const EnergyLedger& energy() const { return final_state.energy; }
  // Files written during the run by recorders of io (the ParaView series).
  std::vector<std::string> paraview_collections;  // relative to the output folder
  std::size_t paraview_frames = 0;                // frames in each of them
};

}  // namespace stemdem
