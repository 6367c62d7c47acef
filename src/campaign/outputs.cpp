// The named outputs of a campaign (campaign/outputs.hpp).
#include "campaign/outputs.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/format.hpp"
#include "core/names.hpp"
#include "physics/energy_terms.hpp"
#include "run/runner.hpp"
#include "run/verdict.hpp"

namespace stemdem {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class Field>
struct NamedField {
  const char* name;
  Field field;
};

using BodyField = double (*)(const BodyImpact&);
const std::array<NamedField<BodyField>, 7> kBodyFields{{
    {"peak_contact_force", [](const BodyImpact& b) { return b.peak_contact_force; }},
    {"energy_transferred", [](const BodyImpact& b) { return b.energy_transferred; }},
    {"final_speed", [](const BodyImpact& b) { return b.final_velocity.norm(); }},
    {"kinetic_energy_initial", [](const BodyImpact& b) { return b.kinetic_energy_initial; }},
    {"kinetic_energy_final", [](const BodyImpact& b) { return b.kinetic_energy_final; }},
    {"contact_duration", [](const BodyImpact& b) { return b.contact_duration; }},
    {"max_stem_deflection_under", [](const BodyImpact& b) { return b.max_stem_deflection_under; }},
}};

using StemField = double (*)(const StemEnergy&);
const std::array<NamedField<StemField>, 9> kStemFields{{
    {"rock_energy_lost", [](const StemEnergy& s) { return s.rock_energy_lost; }},
    {"plastic", [](const StemEnergy& s) { return s.plastic; }},
    {"damping", [](const StemEnergy& s) { return s.damping; }},
    {"fracture", [](const StemEnergy& s) { return s.fracture; }},
    {"elastic_peak", [](const StemEnergy& s) { return s.elastic_peak; }},
    {"broken_bonds", [](const StemEnergy& s) { return static_cast<double>(s.broken_bonds); }},
    {"peak_contact_force", [](const StemEnergy& s) { return s.peak_contact_force; }},
    {"peak_utilisation", [](const StemEnergy& s) { return s.peak_utilisation; }},
    {"impact_count", [](const StemEnergy& s) { return static_cast<double>(s.impact_count); }},
}};

using EnergyField = double (*)(const State&);
const std::array<NamedField<EnergyField>, 6> kEnergySums{{
    {"work_in", [](const State& s) { return s.energy.work_in(); }},
    {"kinetic", [](const State& s) { return s.energy.kinetic(); }},
    {"elastic", [](const State& s) { return s.energy.elastic(); }},
    {"dissipated", [](const State& s) { return s.energy.dissipated(); }},
    {"absorbed_by_stems", [](const State& s) { return absorbed_by_stems(s.energy); }},
    {"balance_error", [](const State& s) { return energy_balance_error(s); }},
}};

template <class Table>
std::vector<std::string> field_names(const Table& table) {
  std::vector<std::string> out;
  for (const auto& f : table) out.emplace_back(f.name);
  return out;
}

template <class Table>
const auto* find_field(const Table& table, const std::string& name) {
  for (const auto& f : table)
    if (name == f.name) return &f;
  return static_cast<const typename Table::value_type*>(nullptr);
}

[[noreturn]] void unknown(const std::string& what, const std::string& got,
                          const std::vector<std::string>& valid) {
  const std::string near = nearest_name(got, valid);
  throw std::invalid_argument(fmt::format("unknown {} '{}': {}", what, shortened(got),
                                          near.empty() ? fmt::format("expected one of {}", fmt::join(valid, ", "))
                                                       : fmt::format("did you mean '{}'?", near)));
}

std::vector<std::string> rock_names(const CompiledScenario& sc) {
  std::vector<std::string> out;
  for (const auto& b : sc.model.bodies)
    if (is_rock(b)) out.push_back(b.name);
  return out;
}

const std::array<const char*, 10> kTopNames{"verdict", "failure", "broken_bonds", "first_failure_time", "peak_load",
                                           "deflection_at_peak", "elastic_stiffness", "first_yield_load",
                                           "first_yield_deflection",
                                           "end_time"};

}  // namespace

bool output_is_word(const std::string& name) {
  return name == "verdict" || name == "failure" || name.rfind("verdict.", 0) == 0;
}

OutputReader output_reader(const std::string& name, const CompiledScenario& sc) {
  const auto dot = name.find('.');
  const std::string head = name.substr(0, dot);
  const std::string rest = dot == std::string::npos ? "" : name.substr(dot + 1);
  const auto need_verdict = [&] {
    if (!sc.verdict)
      throw std::invalid_argument(fmt::format("output '{}' needs a verdict: the base scenario has no "
                                              "[verdict] table (and no structure to judge by)", shortened(name)));
  };
  const auto need_probe = [&] {
    if (!sc.probe)
      throw std::invalid_argument(fmt::format("output '{}' needs a probe: the base scenario has none "
                                              "([output] probe)", shortened(name)));
  };
  if (dot == std::string::npos) {
    if (name == "verdict") {
      need_verdict();
      return [](const CompiledScenario&, const RunResult& r) -> CampaignValue {
        return std::string(name_of(kRockOutcomeNames, scenario_verdict(r.verdicts)));
      };
    }
    if (name == "failure")
      return [](const CompiledScenario&, const RunResult& r) -> CampaignValue {
        return std::string(r.failures().empty() ? "intact" : "broken");
      };
    if (name == "broken_bonds")
      return [](const CompiledScenario&, const RunResult& r) -> CampaignValue {
        return static_cast<double>(r.failures().size());
      };
    if (name == "first_failure_time")
      return [](const CompiledScenario&, const RunResult& r) -> CampaignValue {
        return r.failures().empty() ? kNaN : r.failures().front().time;
      };
    if (name == "end_time")
      return [](const CompiledScenario&, const RunResult& r) -> CampaignValue { return r.end_time; };
    using ResultField = double RunResult::*;
    const std::array<std::pair<const char*, ResultField>, 5> probe_fields{{
        {"peak_load", &RunResult::peak_load},
        {"deflection_at_peak", &RunResult::deflection_at_peak},
        {"elastic_stiffness", &RunResult::elastic_stiffness},
        {"first_yield_load", &RunResult::first_yield_load},
        {"first_yield_deflection", &RunResult::first_yield_deflection},
    }};
    for (const auto& [n, member] : probe_fields)
      if (name == n) {
        need_probe();
        return [member](const CompiledScenario&, const RunResult& r) -> CampaignValue { return r.*member; };
      }
    std::vector<std::string> valid(kTopNames.begin(), kTopNames.end());
    for (const char* prefix : {"verdict.ROCK", "energy.TERM", "bodies.BODY.FIELD", "stems.STEM.FIELD"})
      valid.emplace_back(prefix);
    unknown("output", name, valid);
  }

  if (head == "verdict") {
    need_verdict();
    const auto rocks = rock_names(sc);
    if (std::find(rocks.begin(), rocks.end(), rest) == rocks.end()) unknown("rock", rest, rocks);
    return [rest](const CompiledScenario&, const RunResult& r) -> CampaignValue {
      for (const auto& v : r.verdicts)
        if (v.name == rest) return std::string(name_of(kRockOutcomeNames, v.outcome));
      return std::string("undecided");
    };
  }
  if (head == "energy") {
    for (const EnergyTerm& term : kEnergyTerms)
      if (rest == term.name) {
        const auto member = term.member;
        return [member](const CompiledScenario&, const RunResult& r) -> CampaignValue {
          return r.energy().*member;
        };
      }
    if (const auto* f = find_field(kEnergySums, rest)) {
      const EnergyField read = f->field;
      return [read](const CompiledScenario&, const RunResult& r) -> CampaignValue { return read(r.final_state); };
    }
    std::vector<std::string> valid = field_names(kEnergySums);
    for (const EnergyTerm& term : kEnergyTerms) valid.emplace_back(term.name);
    unknown("energy term", rest, valid);
  }
  const auto sub = rest.find('.');
  const std::string entry = rest.substr(0, sub);
  const std::string field = sub == std::string::npos ? "" : rest.substr(sub + 1);
  if (head == "bodies") {
    std::vector<std::string> bodies;
    for (const auto& b : sc.model.bodies)
      if (b.free) bodies.push_back(b.name);
    if (std::find(bodies.begin(), bodies.end(), entry) == bodies.end()) unknown("free body", entry, bodies);
    if (field == "upslope_distance") {
      need_verdict();
      return [entry](const CompiledScenario&, const RunResult& r) -> CampaignValue {
        for (const auto& v : r.verdicts)
          if (v.name == entry) return v.upslope_distance;
        return kNaN;
      };
    }
    const auto* f = find_field(kBodyFields, field);
    if (f == nullptr) {
      auto valid = field_names(kBodyFields);
      valid.emplace_back("upslope_distance");
      unknown("body output", field, valid);
    }
    const BodyField read = f->field;
    return [entry, read](const CompiledScenario&, const RunResult& r) -> CampaignValue {
      for (const auto& b : r.bodies)
        if (b.name == entry) return read(b);
      return kNaN;
    };
  }
  if (head == "stems") {
    if (rock_names(sc).empty())
      throw std::invalid_argument(fmt::format("output '{}': the energy per stem needs a rock (a free "
                                              "sphere or clump) in the base scenario", shortened(name)));
    std::vector<std::string> stems;
    for (const auto& s : sc.model.stems) stems.push_back(s.name);
    if (std::find(stems.begin(), stems.end(), entry) == stems.end()) unknown("stem", entry, stems);
    const auto* f = find_field(kStemFields, field);
    if (f == nullptr) unknown("stem output", field, field_names(kStemFields));
    const StemField read = f->field;
    return [entry, read](const CompiledScenario&, const RunResult& r) -> CampaignValue {
      for (const auto& s : r.stems)
        if (s.name == entry) return read(s);
      return kNaN;
    };
  }
  std::vector<std::string> valid(kTopNames.begin(), kTopNames.end());
  for (const char* prefix : {"verdict", "energy", "bodies", "stems"}) valid.emplace_back(prefix);
  unknown("output", head, valid);
}

}  // namespace stemdem
