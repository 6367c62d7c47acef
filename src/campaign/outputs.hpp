#pragma once
// The outputs a campaign records of each run, by name (docs/campaigns.md, "Outputs"): values of
// the typed results (run/results.hpp), numbers or words.
//   verdict, verdict.ROCK                       stopped | passed | left_domain | undecided
//   failure                                     broken | intact (a bond broke or none did)
//   broken_bonds, first_failure_time [s]        (NaN: none broke)
//   peak_load [N], deflection_at_peak [m], elastic_stiffness [N/m], first_yield_load [N]  (a probe)
//   end_time [s], energy.TERM [J] (work_in, kinetic, elastic, plastic, damping, fracture,
//     friction, contact, balance_error [-])
//   bodies.BODY.FIELD: peak_contact_force [N], energy_transferred [J], final_speed [m/s],
//     kinetic_energy_initial [J], kinetic_energy_final [J], contact_duration [s],
//     max_stem_deflection_under [m], upslope_distance [m] (a rock with a verdict)
//   stems.STEM.FIELD: rock_energy_lost, plastic, damping, fracture, elastic_peak [J],
//     broken_bonds, peak_contact_force [N], peak_utilisation [-], impact_count (with a rock)
#include <functional>
#include <string>
#include <vector>

#include "campaign/spec.hpp"
#include "run/results.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

using OutputReader = std::function<CampaignValue(const CompiledScenario&, const RunResult&)>;

// The reader of an output, checked against a compiled scenario (its stems, bodies, rocks,
// probe and verdict); throws std::invalid_argument with what names there are otherwise.
OutputReader output_reader(const std::string& name, const CompiledScenario& scenario);

// Whether an output is a word (the verdicts) rather than a number.
bool output_is_word(const std::string& name);

}  // namespace stemdem
