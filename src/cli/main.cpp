// stemdem command line: run a scenario, run the validation suite.
// Exit codes: 0 success, 1 simulation failure (or a failed validation case), 2 bad input.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/version.hpp"
#include "io/outputs.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/default_scenario.hpp"
#include "scenario/parse.hpp"
#include "validation/cases.hpp"

namespace {

using namespace stemdem;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

// Progress on stderr: a bar redrawn in place on a terminal, a plain line every 5 s otherwise;
// nothing for runs shorter than 2 s.
std::function<void(const Progress&)> progress_printer(bool quiet) {
  if (quiet) return {};
  const bool tty = ::isatty(::fileno(stderr)) != 0;
  auto last_line = std::make_shared<double>(0.0);
  return [tty, last_line](const Progress& p) {
    if (p.wall_seconds < 2.0) return;
    const double fraction = p.end_time > 0 ? std::min(1.0, p.time / p.end_time) : 0.0;
    const double left = fraction > 0 ? p.wall_seconds * (1.0 - fraction) / fraction : 0.0;
    if (tty) {
      const int width = 30;
      const int filled = static_cast<int>(fraction * width);
      fmt::print(stderr, "\r[{}{}] {:5.1f}%  t = {:.4g}/{:.4g} s  {:.3g} steps/s  {:.0f} s left   ",
                 std::string(static_cast<std::size_t>(filled), '#'),
                 std::string(static_cast<std::size_t>(width - filled), '.'), 100.0 * fraction,
                 p.time, p.end_time, p.steps_per_second, left);
    } else if (p.wall_seconds - *last_line >= 5.0) {
      *last_line = p.wall_seconds;
      fmt::print(stderr, "progress: {:.1f}% t = {:.4g}/{:.4g} s, {:.3g} steps/s, about {:.0f} s left\n",
                 100.0 * fraction, p.time, p.end_time, p.steps_per_second, left);
    }
    std::fflush(stderr);
  };
}

int command_run(const std::string& scenario_path, const std::string& out_dir, bool quiet) {
  const ScenarioSpec spec = scenario_path.empty()
                                ? parse_scenario(default_scenario_toml(), kDefaultScenarioName)
                                : parse_scenario_file(scenario_path);
  const CompiledScenario sc = compile(spec);
  const Model& m = sc.model;
  if (!quiet)
    fmt::print("stemdem {}: {}\n  {} stem(s), {} nodes, {} bonds; dt = {:.4g} s ({}, stability limit "
               "{:.4g} s); {} steps planned\n",
               kVersion, spec.name.empty() ? spec.file : spec.name, m.stems.size(), m.node_count(),
               m.bond_count(), m.time_step, sc.automatic_time_step ? "automatic" : "user",
               sc.stability.critical_time_step, sc.step_count);
  RunOptions options;
  options.on_progress = progress_printer(quiet);
  const RunResult r = run(sc, options);
  if (!quiet && ::isatty(::fileno(stderr)) && r.wall_seconds >= 2.0) fmt::print(stderr, "\n");
  write_run_outputs(out_dir, sc, r);
  if (!quiet) {
    const EnergyLedger& e = r.final_state.energy;
    fmt::print("  ran {} steps to t = {:.4g} s in {:.2f} s ({:.3g} node-steps/s){}\n", r.steps,
               r.end_time, r.wall_seconds,
               r.wall_seconds > 0 ? static_cast<double>(r.steps) * m.node_count() / r.wall_seconds : 0.0,
               r.stopped_after_failure ? ", stopped after failure" : "");
    if (sc.probe)
      fmt::print("  peak load {:.4g} N at deflection {:.4g} mm; elastic stiffness {:.4g} N/mm; "
                 "first yield at {:.4g} N\n",
                 r.peak_load, 1e3 * r.deflection_at_peak, 1e-3 * r.elastic_stiffness,
                 r.first_yield_load);
    for (const FailureEvent& f : r.final_state.failures)
      fmt::print("  failure: stem '{}' bond {} at t = {:.5g} s, x = ({:.3f}, {:.3f}, {:.3f}) m\n",
                 m.stems[static_cast<std::size_t>(f.stem)].name, f.bond_in_stem, f.time,
                 f.position.x(), f.position.y(), f.position.z());
    fmt::print("  energy [J]: work in {:.4g}, kinetic {:.4g}, elastic {:.4g}, plastic {:.4g}, "
               "damping {:.4g}, released at failure {:.4g}; balance error {:.2e}\n",
               e.work_in(), e.kinetic(), e.elastic(), e.plastic_work,
               e.bond_damping + e.local_damping, e.fracture_released,
               energy_balance_error(r.final_state));
    fmt::print("  wrote {}/summary.json, history.csv, bonds.csv\n", out_dir);
  }
  return kExitOk;
}

int command_validate(bool json, const std::string& group) {
  std::vector<ValidationCase> cases;
  if (group.empty()) {
    cases = run_validation_suite([json](const ValidationCase& c) {
      if (!json) fmt::print(stderr, "  {} {}\n", c.passed ? "ok  " : "FAIL", c.name);
    });
  } else {
    cases = run_validation_group(group);
  }
  bool all = true;
  for (const ValidationCase& c : cases) all = all && c.passed;
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const ValidationCase& c : cases)
      out.push_back({{"name", c.name}, {"model", c.model}, {"reference", c.reference},
                     {"rel_error", c.rel_error}, {"tolerance", c.tolerance}, {"passed", c.passed},
                     {"unit", c.unit}, {"note", c.note}});
    fmt::print("{}\n", out.dump(2));
  } else {
    fmt::print("| case | model | theory | rel. error | tolerance | result |\n");
    fmt::print("|---|---|---|---|---|---|\n");
    for (const ValidationCase& c : cases)
      fmt::print("| {} | {:.6g} {} | {:.6g} {} | {:.2e} | {:.1e} | {} |\n", c.name, c.model, c.unit,
                 c.reference, c.unit, c.rel_error, c.tolerance, c.passed ? "pass" : "FAIL");
    fmt::print("\n{} of {} cases passed\n",
               std::count_if(cases.begin(), cases.end(), [](const ValidationCase& c) { return c.passed; }),
               cases.size());
  }
  return all ? kExitOk : kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stemdem: discrete element simulation of fresh wood stems (Olmedo et al. 2016 model)"};
  app.set_version_flag("--version", std::string(stemdem::kVersion));
  app.require_subcommand(1);

  std::string scenario, out_dir = "out", group;
  bool quiet = false, json = false;
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Run a scenario (default: the built-in three-point bending test of a fresh stem)");
  run_cmd->add_option("scenario", scenario, "Scenario file (TOML); omit for the built-in default");
  run_cmd->add_option("--out,-o", out_dir, "Output folder for summary.json, history.csv, bonds.csv")
      ->capture_default_str();
  run_cmd->add_flag("--quiet,-q", quiet, "Print nothing but errors");

  CLI::App* validate_cmd = app.add_subcommand(
      "validate", "Run the validation suite against beam theory and exact expectations");
  validate_cmd->add_flag("--json", json, "Print the cases as a JSON array");
  validate_cmd->add_option("--group", group, "Run one group only")
      ->check(CLI::IsMember(stemdem::validation_case_groups()));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  try {
    if (*run_cmd) return command_run(scenario, out_dir, quiet);
    if (*validate_cmd) return command_validate(json, group);
  } catch (const stemdem::InputError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitBadInput;
  } catch (const stemdem::SimulationError& e) {
    fmt::print(stderr, "simulation failed: {}\n", e.what());
    return kExitFailure;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitFailure;
  }
  return kExitOk;
}
