#include "io/outputs.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iterator>

#include "core/version.hpp"
#include "io/csv.hpp"
#include "physics/contact.hpp"
#include "physics/energy_terms.hpp"
#include "run/runner.hpp"
#include "run/verdict.hpp"
#include "scenario/default_scenario.hpp"
#include "scenario/write.hpp"

namespace stemdem {

namespace {

nlohmann::json vec_json(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

nlohmann::json history_json(const PiecewiseLinear& f) {
  return {{"times", f.times()}, {"values", f.values()}};
}

std::string stem_node_name(const Model& m, NodeIndex n) {
  const StemInfo& s = m.stems[m.node_stem[n]];
  return fmt::format("{}:{}", s.name, n - s.first_node);
}

}  // namespace

std::string history_csv(const HistoryTable& t) {
  std::string out;
  for (std::size_t c = 0; c < t.column_count(); ++c)
    out += fmt::format("{}{} [{}]", c ? "," : "", t.names[c], t.units[c]);
  out += '\n';
  for (std::size_t r = 0; r < t.row_count(); ++r) {
    for (std::size_t c = 0; c < t.column_count(); ++c)
      out += fmt::format("{}{}", c ? "," : "", t.at(r, c));
    out += '\n';
  }
  return out;
}

std::string trajectory_csv(const std::vector<RockTrajectory>& rocks) {
  std::string out =
      "time [s],body,x [m],y [m],z [m],vx [m/s],vy [m/s],vz [m/s],speed [m/s],wx [rad/s],"
      "wy [rad/s],wz [rad/s],kinetic_translation [J],kinetic_rotation [J],contacts [-],"
      "ground_z [m]\n";
  // Row by row in time, the rocks of a row in model order: one file a plot tool filters by body.
  const std::size_t rows = rocks.empty() ? 0 : rocks.front().time.size();
  for (std::size_t r = 0; r < rows; ++r)
    for (const RockTrajectory& t : rocks) {
      const Vec3& x = t.position[r];
      const Vec3& v = t.velocity[r];
      const Vec3& w = t.angular_velocity[r];
      out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", t.time[r], t.name,
                         x.x(), x.y(), x.z(), v.x(), v.y(), v.z(), v.norm(), w.x(), w.y(), w.z(),
                         t.kinetic_translation[r], t.kinetic_rotation[r], t.contacts[r],
                         t.ground_height[r]);
    }
  return out;
}

std::vector<BondRow> bond_rows(const CompiledScenario& sc, const State& s) {
  const Model& m = sc.model;
  std::vector<BondRow> rows;
  rows.reserve(static_cast<std::size_t>(m.bond_count()));
  for (int b = 0; b < m.bond_count(); ++b) {
    const BondParams& p = m.bonds[b];
    const BondState& st = s.bonds[b];
    const StemInfo& stem = m.stems[m.node_stem[p.node_i]];
    BondRow r;
    r.stem = stem.name;
    r.bond = b - stem.first_bond;
    r.node_i = p.node_i - stem.first_node;
    r.node_j = p.node_j - stem.first_node;
    r.midpoint = 0.5 * (s.position[p.node_i] + s.position[p.node_j]);
    r.normal_force = st.normal_force;
    r.shear_force = st.shear_force;
    r.twist_moment = st.twist_moment;
    r.bending_moment = st.bending.moment.norm();
    r.bending_moment_yz = st.bending.moment;
    r.envelope = st.bending.envelope;
    r.m_elast = p.bending.m_elast;
    r.m_rupt = p.bending.m_rupt;
    r.utilisation = r.bending_moment / p.bending.m_rupt;
    r.yielded = st.bending.yielded;
    r.broken = st.bending.broken;
    r.broken_time = st.broken_time;
    r.plastic_work = st.bending.plastic_work;
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string bonds_csv(const CompiledScenario& sc, const State& s) {
  std::string out =
      "stem,bond,node_i,node_j,midpoint_x [m],midpoint_y [m],midpoint_z [m],normal_force [N],"
      "shear_force_y [N],shear_force_z [N],twist_moment [N*m],bending_moment [N*m],"
      "bending_moment_y [N*m],bending_moment_z [N*m],envelope [N*m],m_elast [N*m],m_rupt [N*m],"
      "utilisation [-],yielded,broken,broken_time [s],plastic_work [J]\n";
  for (const BondRow& r : bond_rows(sc, s))
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                       r.stem, r.bond, r.node_i, r.node_j, r.midpoint.x(), r.midpoint.y(),
                       r.midpoint.z(), r.normal_force, r.shear_force.x(), r.shear_force.y(),
                       r.twist_moment, r.bending_moment, r.bending_moment_yz.x(),
                       r.bending_moment_yz.y(), r.envelope, r.m_elast, r.m_rupt, r.utilisation,
                       r.yielded ? 1 : 0, r.broken ? 1 : 0, r.broken_time, r.plastic_work);
  return out;
}

std::string shape_csv(const Model& m, const std::vector<Vec3>& positions) {
  std::string out = "stem,node,x0 [m],y0 [m],z0 [m],x [m],y [m],z [m]\n";
  for (std::size_t n = 0; n < positions.size(); ++n) {
    const StemInfo& stem = m.stems[m.node_stem[n]];
    const Vec3& x0 = m.node_initial_position[n];
    const Vec3& x = positions[n];
    out += fmt::format("{},{},{},{},{},{},{},{}\n", stem.name,
                       static_cast<int>(n) - stem.first_node, x0.x(), x0.y(), x0.z(), x.x(), x.y(),
                       x.z());
  }
  return out;
}

nlohmann::json resolved_inputs_json(const CompiledScenario& sc) {
  using nlohmann::json;
  const Model& m = sc.model;
  json stems = json::array();
  for (const StemInfo& s : m.stems) {
    const StemMaterial& mat = s.material;
    const BondParams& first = m.bonds[static_cast<std::size_t>(s.first_bond)];
    const BondParams& last = m.bonds[static_cast<std::size_t>(s.first_bond + s.bond_count - 1)];
    stems.push_back({
        {"name", s.name},
        {"start", vec_json(m.node_initial_position[s.first_node])},
        {"end", vec_json(m.node_initial_position[s.first_node + s.node_count - 1])},
        {"length", s.length},
        {"segments", s.bond_count},
        {"segment_length", first.rest_length},
        {"base_diameter", 2.0 * m.node_radius[s.first_node]},
        {"top_diameter", 2.0 * m.node_radius[s.first_node + s.node_count - 1]},
        {"material",
         {{"youngs_modulus", mat.youngs_modulus},
          {"shear_modulus", mat.shear_modulus},
          {"density", mat.density},
          {"modulus_of_rupture", mat.modulus_of_rupture},
          {"elastic_limit", mat.elastic_limit},
          {"alpha_nl", mat.alpha_nl},
          {"alpha_unld", mat.alpha_unld},
          {"shear_factor", mat.shear_factor},
          {"damping", {{"normal", mat.damping_normal}, {"shear", mat.damping_shear},
                       {"twist", mat.damping_twist}, {"bending", mat.damping_bending}}}}},
        {"first_bond",
         {{"k_normal", first.k_normal}, {"k_shear", first.k_shear}, {"k_twist", first.k_twist},
          {"k_elast", first.bending.k_elast}, {"k_nl", first.bending.k_nl},
          {"k_unld", first.bending.k_unld}, {"m_elast", first.bending.m_elast},
          {"m_rupt", first.bending.m_rupt}}},
        {"last_bond_m_rupt", last.bending.m_rupt},
        {"mass", [&] {
           double total = 0.0;
           for (int n = s.first_node; n < s.first_node + s.node_count; ++n) total += m.node_mass[n];
           return total;
         }()},
    });
  }
  json constraints = json::array();
  for (const ConstrainedNode& c : m.constrained_nodes) {
    json fixed = json::array(), driven = json::array();
    for (int d = 0; d < kDofCount; ++d) {
      if (!(c.mask & (1u << d))) continue;
      if (c.motion[d] < 0) {
        fixed.push_back(kDofNames[d]);
      } else {
        const PrescribedMotion& pm = m.motions[static_cast<std::size_t>(c.motion[d])];
        driven.push_back({{"dof", kDofNames[d]},
                          {pm.from_velocity ? "velocity" : "displacement", history_json(pm.history)}});
      }
    }
    constraints.push_back({{"node", stem_node_name(m, c.node)},
                           {"position", vec_json(m.node_initial_position[c.node])},
                           {"fixed", fixed},
                           {"prescribed", driven}});
  }
  json loads = json::array();
  for (const PointLoad& l : m.loads) {
    json item = {{"node", stem_node_name(m, l.node)}, {"force", vec_json(l.force)},
                 {"moment", vec_json(l.moment)}};
    if (l.ramped) item["ramp"] = history_json(l.ramp);
    loads.push_back(item);
  }
  json out = {{"scenario_file", sc.spec.file},
              {"name", sc.spec.name},
              {"description", sc.spec.description},
              {"duration", sc.duration},
              {"gravity", vec_json(m.gravity)},
              {"local_damping", m.local_damping},
              {"stems", stems},
              {"constraints", constraints},
              {"loads", loads}};
  // Only when the scenario has them: the other scenarios' summaries stay as they were.
  if (!m.anchors.empty()) {
    json anchors = json::array();
    for (const AnchorParams& a : m.anchors)
      anchors.push_back({{"node", stem_node_name(m, a.node)},
                         {"stiffness", a.law.stiffness},
                         {"yield_moment", a.law.yield_moment},
                         {"plastic_stiffness", a.law.plastic_stiffness},
                         {"failure_rotation", a.law.failure_rotation}});
    out["anchors"] = anchors;
  }
  if (!m.cables.empty()) {
    json cables = json::array();
    for (const CableParams& c : m.cables) {
      json item = {{"node", stem_node_name(m, c.node)}};
      if (c.to_node >= 0)
        item["to_node"] = stem_node_name(m, c.to_node);
      else
        item["anchor_point"] = vec_json(c.anchor_point);
      item["stiffness"] = c.stiffness;
      item["breaking_force"] = c.breaking_force;
      item["rest_length"] = c.rest_length;
      if (c.bilateral) item["bilateral"] = true;  // only then: cables' inputs stay as they were
      cables.push_back(item);
    }
    out["cables"] = cables;
  }
  const auto probe = [&m](const Probe& p) {
    json item;
    if (!p.name.empty()) item["name"] = p.name;
    if (p.body >= 0) {
      item["body"] = m.bodies[static_cast<std::size_t>(p.body)].name;
    } else if (p.nodes.size() > 1) {  // a summed probe; one node keeps today's form
      json nodes = json::array();
      for (NodeIndex n : p.nodes) nodes.push_back(stem_node_name(m, n));
      item["nodes"] = nodes;
    } else {
      item["node"] = stem_node_name(m, p.node);
    }
    item["direction"] = vec_json(p.direction);
    return item;
  };
  if (sc.probe) out["probe"] = probe(*sc.probe);
  if (!sc.extra_probes.empty()) {
    json probes = json::array();
    for (const Probe& p : sc.extra_probes) probes.push_back(probe(p));
    out["probes"] = probes;
  }
  return out;
}

nlohmann::json bodies_summary_json(const std::vector<BodyImpact>& bodies) {
  nlohmann::json out = nlohmann::json::array();
  for (const BodyImpact& b : bodies)
    out.push_back({{"name", b.name},
                   {"mass", b.mass},
                   {"impact_velocity", vec_json(b.impact_velocity)},
                   {"final_velocity", vec_json(b.final_velocity)},
                   {"peak_contact_force", b.peak_contact_force},
                   {"contact_start", b.contact_start},
                   {"contact_end", b.contact_end},
                   {"contact_duration", b.contact_duration},
                   {"max_stem_deflection_under", b.max_stem_deflection_under},
                   {"kinetic_energy_initial", b.kinetic_energy_initial},
                   {"kinetic_energy_final", b.kinetic_energy_final},
                   {"energy_transferred", b.energy_transferred}});
  return out;
}

nlohmann::json anchors_summary_json(const Model& m, const State& s) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t a = 0; a < m.anchors.size(); ++a) {
    const AnchorState& st = s.anchors[a];
    out.push_back({{"node", stem_node_name(m, m.anchors[a].node)},
                   {"peak_moment", st.peak_moment},
                   {"peak_rotation", st.peak_rotation},
                   {"yielded", st.law.yielded},
                   {"yield_time", st.yield_time},
                   {"plastic_rotation", st.law.plastic_rotation.norm()},
                   {"plastic_work", st.law.plastic_work},
                   {"released", st.law.released},
                   {"released_time", st.released_time}});
  }
  return out;
}

nlohmann::json cables_summary_json(const Model& m, const State& s) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t c = 0; c < m.cables.size(); ++c) {
    const CableState& st = s.cables[c];
    out.push_back({{"node", stem_node_name(m, m.cables[c].node)},
                   {"peak_force", st.peak_force},
                   {"broken", st.broken},
                   {"broken_time", st.broken_time}});
  }
  return out;
}

// summary.json "stems": what the rocks did to each stem (physics/stem_impacts.hpp); only in runs
// with a rock and stems (RunResult::stems empty otherwise, and the key left out).
nlohmann::json stems_summary_json(const std::vector<StemEnergy>& stems) {
  nlohmann::json out = nlohmann::json::array();
  for (const StemEnergy& e : stems)
    out.push_back({{"name", e.name},
                   {"rock_energy_lost", e.rock_energy_lost},
                   {"elastic_peak", e.elastic_peak},
                   {"elastic_now", e.elastic_now},
                   {"plastic", e.plastic},
                   {"damping", e.damping},
                   {"damping_parts",
                    {{"bond_damping", e.bond_damping},
                     {"local_damping", e.local_damping},
                     {"contact_damping", e.contact_damping},
                     {"contact_plastic", e.contact_plastic},
                     {"friction", e.friction}}},
                   {"fracture", e.fracture},
                   {"kinetic_now", e.kinetic_now},
                   {"broken_bonds", e.broken_bonds},
                   {"peak_contact_force", e.peak_contact_force},
                   {"peak_utilisation", e.peak_utilisation},
                   {"impact_count", e.impact_count},
                   {"impact_times", e.impact_times}});
  return out;
}

nlohmann::json energy_json(const State& s) {
  const EnergyLedger& e = s.energy;
  nlohmann::json out;
  for (const EnergyTerm& term : kEnergyTerms) out[term.name] = e.*term.member;
  out["absorbed_by_stems"] = absorbed_by_stems(e);
  out["initial"] = s.initial_energy;
  out["balance_error"] = energy_balance_error(s);
  return out;
}

void add_verdict_summary(nlohmann::json& out, const CompiledScenario& sc, const RunResult& r) {
  using nlohmann::json;
  if (!sc.verdict) return;  // the other scenarios' summaries stay as they were
  const VerdictRules& rule = *sc.verdict;
  auto bound = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  out["verdict"] = name_of(kRockOutcomeNames, scenario_verdict(r.verdicts));
  out["verdict_rule"] = {
      {"stop_speed", rule.stop_speed},
      {"stop_time", rule.stop_time},
      {"downhill_direction", {rule.downhill.x(), rule.downhill.y()}},
      {"downhill_from", rule.downhill_from},
      {"line_point", {rule.line_point.x(), rule.line_point.y()}},
      {"line_from", rule.line_from},
      {"domain", {bound(rule.x_min), bound(rule.x_max), bound(rule.y_min), bound(rule.y_max)}},
  };
  json rocks = json::array();
  for (const RockVerdict& v : r.verdicts)
    rocks.push_back({{"name", v.name},
                     {"verdict", name_of(kRockOutcomeNames, v.outcome)},
                     {"decided_time", v.decided_time},
                     {"crossing_time", v.crossing_time},
                     {"exit_time", v.exit_time},
                     {"rest_time", v.rest_time},
                     {"final_position", vec_json(v.final_position)},
                     {"final_speed", v.final_speed},
                     {"upslope_distance", v.upslope_distance}});
  out["verdicts"] = rocks;
}

nlohmann::json summary_json(const CompiledScenario& sc, const RunResult& r) {
  using nlohmann::json;
  const Model& m = sc.model;
  const State& s = r.final_state;
  json failures = json::array();
  for (const FailureEvent& f : s.failures)
    failures.push_back({{"stem", m.stems[static_cast<std::size_t>(f.stem)].name},
                        {"bond", f.bond_in_stem},
                        {"time", f.time},
                        {"position", vec_json(f.position)},
                        {"moment", f.moment}});
  json out = {
      {"stemdem_version", kVersion},
      {"git_revision", kGitRevision},
      {"inputs", resolved_inputs_json(sc)},
      {"time_step",
       {{"dt", m.time_step},
        {"automatic", sc.automatic_time_step},
        {"stability_limit", sc.stability.critical_time_step},
        {"omega_max", sc.stability.omega_max},
        {"governing_mode", sc.stability.governing_mode}}},
      {"steps", r.steps},
      {"end_time", r.end_time},
      {"wall_time", r.wall_seconds},
      {"node_steps_per_second",
       r.wall_seconds > 0 ? static_cast<double>(r.steps) * m.node_count() / r.wall_seconds : 0.0},
      {"stopped_after_failure", r.stopped_after_failure},
      {"interrupted", r.interrupted},
      {"peak_load", r.peak_load},
      {"deflection_at_peak", r.deflection_at_peak},
      {"elastic_stiffness", r.elastic_stiffness},
      {"first_yield", {{"time", r.first_yield_time}, {"load", r.first_yield_load},
                       {"deflection", r.first_yield_deflection}}},
      {"failures", failures},
      {"bodies", bodies_summary_json(r.bodies)},
      {"energy", energy_json(s)},
      {"units", {{"time", "s"}, {"load", "N"}, {"deflection", "m"}, {"stiffness", "N/m"},
                 {"energy", "J"}, {"moment", "N*m"}}},
  };
  if (!r.probes.empty()) {  // [[output.probes]]: by name
    json probes = json::object();
    for (const ProbePeak& p : r.probes)
      probes[p.name] = {{"peak_load", p.peak_load}, {"deflection_at_peak", p.deflection_at_peak}};
    out["probes"] = probes;
  }
  if (sc.solver == SolverKind::Static) out["solver"] = name_of(kSolverNames, sc.solver);
  if (!r.stop_reason.empty()) out["stop_reason"] = r.stop_reason;
  if (!m.anchors.empty()) out["anchors"] = anchors_summary_json(m, s);
  if (!m.cables.empty()) out["cables"] = cables_summary_json(m, s);
  if (!r.stems.empty()) out["stems"] = stems_summary_json(r.stems);
  if (sc.settling) out["settling"] = settling_json(*sc.settling);
  if (sc.step_set_by_contacts) {  // the automatic step resolves contacts (physics/contact.hpp)
    out["time_step"]["set_by"] = "contact resolution";
    out["time_step"]["steps_per_contact"] = kStepsPerContact;
  }
  add_verdict_summary(out, sc, r);
  // Only when there are some: the summaries of runs without warnings keep their bytes.
  if (!sc.warnings.empty()) out["warnings"] = sc.warnings;
  return out;
}

std::string generated_scenario_toml(const CompiledScenario& sc, const std::string& dir) {
  ScenarioSpec spec = sc.spec;
  for (BodySpec& b : spec.bodies) {
    if (b.grid.empty()) continue;
    if (built_in_file(b.grid_path)) continue;  // the default's grid: the run folder has a copy
    std::error_code ec;
    const std::filesystem::path grid = std::filesystem::absolute(b.grid_path, ec).lexically_normal();
    const std::filesystem::path folder = std::filesystem::absolute(dir, ec).lexically_normal();
    const std::filesystem::path relative = grid.lexically_relative(folder);
    // Relative when grid and folder share more than the root (a run folder beside the scenario).
    const bool shared = std::distance(grid.begin(), grid.end()) > 1 && std::distance(folder.begin(), folder.end()) > 1 &&
                        *std::next(grid.begin()) == *std::next(folder.begin());
    b.grid = !relative.empty() && shared ? relative.generic_string() : grid.generic_string();
  }
  const std::string header = fmt::format(
      "Generated by stemdem {} from\n{}:\nits structures replaced by the stems, anchors, cables and bodies they generate.\n"
      "Edit and run it as any scenario file.",
      kVersion, sc.spec.file);
  return scenario_to_toml(spec, header);
}

nlohmann::json settling_json(const SettleReport& st) {
  return {{"duration", st.duration},       {"steps", st.steps},
          {"damping", st.damping},         {"kinetic_energy", st.kinetic_energy},
          {"max_speed", st.max_speed},     {"wall_time", st.wall_seconds}};
}

std::vector<std::string> write_run_outputs(const std::string& dir, const CompiledScenario& sc,
                                           const RunResult& r) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create output folder '{}': {}", dir, ec.message()));
  const std::filesystem::path base(dir);
  std::vector<std::string> written;
  auto write = [&](const char* name, const std::string& text) {
    write_file_atomically((base / name).string(), text);
    written.emplace_back(name);
  };
  write("history.csv", history_csv(r.history));
  write("bonds.csv", bonds_csv(sc, r.final_state));
  if (!r.bond_history.names.empty()) write("bond_history.csv", history_csv(r.bond_history));  // [output] bond_history = false: none
  if (!r.positions_at_peak.empty()) write("shape_at_peak.csv", shape_csv(sc.model, r.positions_at_peak));
  if (!r.trajectories.empty()) write("trajectory.csv", trajectory_csv(r.trajectories));
  if (sc.structure_count > 0) write("generated_scenario.toml", generated_scenario_toml(sc, dir));
  write("summary.json", summary_json(sc, r).dump(2) + "\n");  // last: the run's outputs are complete
  return written;
}

}  // namespace stemdem
