// stemdem command line: run a scenario, run the validation suite, draw the figures of a run, the
// natural modes of a scenario's stems.
// Exit codes: 0 success, 1 simulation failure (or a failed validation case), 2 bad input,
// 130 / 143 a run interrupted by SIGINT / SIGTERM (it wrote a checkpoint to resume from).
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "calibration/calibrate.hpp"
#include "calibration/experiment.hpp"
#include "calibration/report.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "io/checkpoint.hpp"
#include "io/mode_outputs.hpp"
#include "io/run_folder.hpp"
#include "physics/contact.hpp"
#include "run/modes.hpp"
#include "run/runner.hpp"
#include "run/verdict.hpp"
#include "scenario/compile.hpp"
#include "scenario/default_scenario.hpp"
#include "scenario/parse.hpp"
#include "scenario/sanity.hpp"
#include "validation/cases.hpp"
#include "cli/common.hpp"
#include "cli/campaign_command.hpp"

namespace {

using namespace stemdem;

// Checks of numeric option values that say what was got and expected (cli/common.hpp), with the
// descriptions of CLI11's own in --help.
CLI::Validator whole_number(long long lo, long long hi) {
  return CLI::Validator([lo, hi](std::string& text) { return check_whole_number(text, lo, hi); },
                        fmt::format("INT in [{} - {}]", lo, hi));
}
CLI::Validator positive_number(std::string unit) {
  return CLI::Validator([unit](std::string& text) { return check_positive_number(text, unit); },
                        "POSITIVE");
}

// One line per rock: its verdict (run/verdict.hpp), when and where; the scenario's with several.
void print_verdicts(const CompiledScenario& sc, const RunResult& r) {
  if (!sc.verdict) return;
  for (const RockVerdict& v : r.verdicts) {
    const std::string_view outcome = name_of(kRockOutcomeNames, v.outcome);
    const double d = v.upslope_distance;
    const std::string where = fmt::format("{:.3g} m {} of the structure's downhill line", std::abs(d),
                                          d >= 0.0 ? "upslope" : "downhill");
    switch (v.outcome) {
      case RockOutcome::Stopped:
        fmt::print("  verdict: rock '{}' {}: below {:.3g} m/s from t = {:.4g} s (for {:.3g} s by "
                   "t = {:.4g} s), {}\n",
                   v.name, outcome, sc.verdict->stop_speed, v.rest_time, sc.verdict->stop_time,
                   v.decided_time, where);
        break;
      case RockOutcome::Passed:
        fmt::print("  verdict: rock '{}' {}: crossed the structure's downhill line at t = {:.4g} s; "
                   "at the end {}, at {:.3g} m/s\n",
                   v.name, outcome, v.crossing_time, where, v.final_speed);
        break;
      case RockOutcome::LeftDomain:
        fmt::print("  verdict: rock '{}' {}: left the domain at t = {:.4g} s; at the end {}\n",
                   v.name, outcome, v.exit_time, where);
        break;
      case RockOutcome::Undecided:
        if (v.rest_time >= 0.0)
          fmt::print("  verdict: rock '{}' {}: below {:.3g} m/s only from t = {:.4g} s to the end "
                     "(t = {:.4g} s), less than {:.3g} s; {}\n",
                     v.name, outcome, sc.verdict->stop_speed, v.rest_time, v.decided_time,
                     sc.verdict->stop_time, where);
        else
          fmt::print("  verdict: rock '{}' {}: at the end (t = {:.4g} s) still moving at {:.3g} m/s, "
                     "{}\n",
                     v.name, outcome, v.decided_time, v.final_speed, where);
        break;
    }
  }
  if (r.verdicts.size() > 1)
    fmt::print("  verdict: {}\n", name_of(kRockOutcomeNames, scenario_verdict(r.verdicts)));
}

// An undecided rock means the run ended too soon to judge it: said even with --quiet.
void warn_undecided(const CompiledScenario& sc, const RunResult& r) {
  if (!sc.verdict || r.interrupted) return;
  for (const RockVerdict& v : r.verdicts)
    if (v.outcome == RockOutcome::Undecided)
      fmt::print(stderr,
                 "warning: rock '{}' is undecided: at the end of the run (t = {:.4g} s) it is "
                 "upslope of the structure's downhill line and {}; the duration is too short to "
                 "tell: make simulation.duration longer\n",
                 v.name, v.decided_time,
                 v.rest_time >= 0.0
                     ? fmt::format("has been below {:.3g} m/s for {:.3g} s only (stop_time {:.3g} s)",
                                   sc.verdict->stop_speed, v.decided_time - v.rest_time,
                                   sc.verdict->stop_time)
                     : fmt::format("still moving at {:.3g} m/s", v.final_speed));
}

// Progress on stderr: a bar redrawn in place on a terminal, a plain line every 5 s otherwise;
// nothing for runs shorter than 2 s. The caller ends the bar's line (status->end()).
std::function<void(const Progress&)> progress_printer(bool quiet, std::shared_ptr<StatusLine> status) {
  if (quiet) return {};
  return [status](const Progress& p) {
    if (p.wall_seconds < 2.0) return;
    const double fraction = p.end_time > 0 ? std::min(1.0, p.time / p.end_time) : 0.0;
    const std::string left = format_duration(p.seconds_left);
    if (status->on_terminal()) {
      const int width = 30;
      const int filled = static_cast<int>(fraction * width);
      status->show(p.wall_seconds,
                   fmt::format("[{}{}] {:5.1f}%  t = {:.4g}/{:.4g} s  {:.3g} steps/s  {} left",
                               std::string(static_cast<std::size_t>(filled), '#'),
                               std::string(static_cast<std::size_t>(width - filled), '.'),
                               100.0 * fraction, p.time, p.end_time, p.steps_per_second, left));
    } else {
      status->show(p.wall_seconds,
                   fmt::format("progress: {:.1f}% t = {:.4g}/{:.4g} s, {:.3g} steps/s, about {} left",
                               100.0 * fraction, p.time, p.end_time, p.steps_per_second, left));
    }
  };
}

struct RunCommand {
  std::string scenario;     // file, or "" for the built-in default
  std::string out_dir;
  std::string resume_dir;   // "" unless --resume DIR
  bool quiet = false;
  bool profile = false;     // --profile: the wall time of each stage of the step
  bool checkpoint_interval_given = false;
  double checkpoint_interval = 0.0;  // [s] --checkpoint-interval
  std::string max_memory;            // --max-memory BYTES, "" : the machine's available memory
  std::string command_line;
};

// --max-memory: bytes with an optional K, M, G, T suffix; "" : none given.
std::optional<double> max_memory_option(const std::string& text) {
  if (text.empty()) return std::nullopt;
  return parse_memory_size(text, "--max-memory");
}

// Warnings of the compiled scenario (scenario/sanity.hpp), said even with --quiet.
void print_warnings(const CompiledScenario& sc) {
  for (const std::string& w : sc.warnings) fmt::print(stderr, "warning: {}\n", w);
}

int command_run(const RunCommand& cmd) {
  // Before the set-up: a stop while a large model compiles ends the command cleanly too.
  install_stop_handlers();
  FolderRunRequest request;
  request.resume = !cmd.resume_dir.empty();
  request.dir = request.resume ? cmd.resume_dir : cmd.out_dir;
  if (!request.resume && cmd.scenario.empty()) {
    request.scenario_text = std::string(default_scenario_toml());
    request.scenario_file = kDefaultScenarioName;
  } else if (!request.resume) {
    request.scenario_text = read_scenario_text(cmd.scenario);
    request.scenario_file = cmd.scenario;
  }
  if (cmd.checkpoint_interval_given) request.checkpoint_interval = cmd.checkpoint_interval;
  request.max_memory = max_memory_option(cmd.max_memory);
  request.command_line = cmd.command_line;
  FolderRun folder(std::move(request));
  if (g_stop_signal != 0) {
    fmt::print(stderr, "stopped by signal {} before the run started: nothing written\n",
               static_cast<int>(g_stop_signal));
    return 128 + g_stop_signal;
  }
  const CompiledScenario& sc = folder.scenario();
  const Checkpoint* checkpoint = folder.checkpoint();
  const std::string& dir = folder.request().dir;
  const bool quiet = cmd.quiet;
  const Model& m = sc.model;
  print_warnings(sc);
  if (!quiet) {
    fmt::print("stemdem {}: {}\n  {} stem(s), {} nodes, {} bonds; dt = {:.4g} s ({}, stability limit "
               "{:.4g} s); {} steps planned\n",
               kVersion, sc.spec.name.empty() ? sc.spec.file : sc.spec.name, m.stems.size(),
               m.node_count(), m.bond_count(), m.time_step,
               !sc.automatic_time_step ? "user"
               : sc.step_set_by_contacts ? fmt::format("automatic, {:.0f} steps per contact", kStepsPerContact)
                                         : std::string("automatic"),
               sc.stability.critical_time_step,
               sc.step_count);
    if (sc.structure_count > 0)
      fmt::print("  {} structure(s) laid out: written to {}/generated_scenario.toml at the end\n",
                 sc.structure_count, dir);
    if (sc.settling)
      fmt::print("  settled for {:.4g} s before t = 0 ({} steps, damping {:.3g}, {:.2f} s wall): "
                 "residual kinetic energy {:.3g} J, fastest node {:.3g} m/s\n",
                 sc.settling->duration, sc.settling->steps, sc.settling->damping,
                 sc.settling->wall_seconds, sc.settling->kinetic_energy, sc.settling->max_speed);
    if (checkpoint)
      fmt::print("  resuming from {} at step {}, t = {:.6g} s\n", folder.checkpoint_path(),
                 checkpoint->snapshot.state.step, checkpoint->snapshot.state.time);
  }
  const double wall_before = checkpoint ? checkpoint->snapshot.runner.wall_seconds : 0.0;

  // The runner reports about once a second: the bar is redrawn at each report.
  auto status = std::make_shared<StatusLine>(0.0, 5.0);
  StepProfile profile;
  FolderRunResult outcome;
  try {
    outcome = folder.run(progress_printer(quiet, status), &g_stop_signal,
                         cmd.profile ? &profile : nullptr);
  } catch (const std::exception&) {
    status->end();
    throw;
  }
  status->end();
  const RunResult& r = outcome.result;
  if (!quiet) {
    const EnergyLedger& e = r.energy();
    const double segment_wall = r.wall_seconds - wall_before;
    // The speed of a run of rigid bodies alone is in steps per second (it has no node).
    const double steps_per_second =
        segment_wall > 0 ? static_cast<double>(r.steps - r.start_step) / segment_wall : 0.0;
    fmt::print("  ran {} steps to t = {:.4g} s in {:.2f} s ({:.3g} {}){}\n", r.steps, r.end_time,
               r.wall_seconds, steps_per_second * std::max(1, m.node_count()),
               m.node_count() > 0 ? "node-steps/s" : "steps/s",
               r.interrupted ? ", interrupted" : r.stopped_after_failure ? ", stopped after failure" : "");
    if (!r.stop_reason.empty()) fmt::print("  stopped: {}\n", r.stop_reason);
    for (const BodyImpact& b : r.bodies) {
      const auto rock = std::find_if(r.trajectories.begin(), r.trajectories.end(),
                                     [&](const RockTrajectory& t) { return t.body == b.body; });
      if (rock != r.trajectories.end()) {  // a rock: where it went
        const Vec3& x = rock->position.back();
        fmt::print("  rock '{}': peak contact force {:.4g} N, final position ({:.4g}, {:.4g}, {:.4g}) m, "
                   "final speed {:.3g} m/s, kinetic energy {:.4g} J at the start, {:.4g} J at the end\n",
                   b.name, b.peak_contact_force, x.x(), x.y(), x.z(), b.final_velocity.norm(),
                   b.kinetic_energy_initial, b.kinetic_energy_final);
        continue;
      }
      fmt::print("  body '{}': peak contact force {:.4g} N, contact {:.4g} ms, stem deflection under "
                 "it {:.4g} mm, rebound {:.3g} m/s, energy given {:.4g} J\n",
                 b.name, b.peak_contact_force, 1e3 * b.contact_duration,
                 1e3 * b.max_stem_deflection_under, b.final_velocity.z(), b.energy_transferred);
    }
    if (sc.probe) {
      fmt::print("  peak load {:.4g} N at deflection {:.4g} mm", r.peak_load, 1e3 * r.deflection_at_peak);
      if (r.elastic_stiffness > 0.0)  // a quasi-static curve's initial slope
        fmt::print("; elastic stiffness {:.4g} N/mm", 1e-3 * r.elastic_stiffness);
      if (r.first_yield_time >= 0.0)
        fmt::print("; first yield at {:.4g} N, deflection {:.4g} mm", r.first_yield_load,
                   1e3 * r.first_yield_deflection);
      fmt::print("\n");
    }
    for (const FailureEvent& f : r.failures())
      fmt::print("  failure: stem '{}' bond {} at t = {:.5g} s, x = ({:.3f}, {:.3f}, {:.3f}) m\n",
                 m.stems[static_cast<std::size_t>(f.stem)].name, f.bond_in_stem, f.time,
                 f.position.x(), f.position.y(), f.position.z());
    print_verdicts(sc, r);
    fmt::print("  energy [J]: work in {:.4g}, kinetic {:.4g}, elastic {:.4g}, plastic {:.4g}, "
               "damping {:.4g}, released at failure {:.4g}; balance error {:.2e}\n",
               e.work_in(), e.kinetic(), e.elastic(), e.plastic_work,
               e.bond_damping + e.local_damping, e.fracture_released,
               energy_balance_error(r.final_state));
    fmt::print("  wrote in {}/: {}\n", dir, fmt::join(outcome.written, ", "));
    if (!r.paraview_collections.empty())
      fmt::print("  ParaView: {} frames in {} (open the .pvd files in ParaView)\n",
                 r.paraview_frames, fmt::join(r.paraview_collections, ", "));
  }
  warn_undecided(sc, r);
  if (cmd.profile)  // asked for: printed even with --quiet
    fmt::print("  step profile ({} steps):\n{}", profile.step.calls, format_profile(profile));
  std::fflush(stdout);
  if (r.interrupted) {
    const int sig = static_cast<int>(g_stop_signal);
    fmt::print(stderr,
               "interrupted by {} at t = {:.6g} s (step {} of {}); wrote {} and the outputs so far\n"
               "resume with: stemdem run --resume {}\n",
               sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : fmt::format("signal {}", sig),
               r.end_time, r.steps, sc.step_count, folder.checkpoint_path(), dir);
    return 128 + sig;
  }
  return kExitOk;
}

// A script of scripts/: next to the executable (build/<preset>/stemdem: ../../scripts;
// installed bin/stemdem: ../share/stemdem), else in the source tree this was built from.
std::filesystem::path find_script(const char* name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<fs::path> candidates;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (const char* rel : {"../../scripts", "../scripts", "../share/stemdem"})
      candidates.push_back(exe.parent_path() / rel / name);
  candidates.push_back(fs::path(STEMDEM_SOURCE_DIR) / "scripts" / name);
  for (const fs::path& c : candidates)
    if (fs::is_regular_file(c, ec)) return fs::weakly_canonical(c, ec);
  return {};
}

constexpr const char* kPython = "/usr/bin/python3";  // Debian's, with python3-matplotlib

// Runs `/usr/bin/python3 scripts/NAME DIR` and returns its exit code (kExitBadInput when python
// or the script is missing, with the message printed).
int run_script(const char* name, const std::string& dir) {
  if (::access(kPython, X_OK) != 0) {
    fmt::print(stderr, "error: {} not found; the figures need Debian's python3 and python3-matplotlib "
               "(apt-get install python3-matplotlib, or scripts/setup.sh)\n", kPython);
    return kExitBadInput;
  }
  const std::filesystem::path script = find_script(name);
  if (script.empty()) {
    fmt::print(stderr, "error: scripts/{} not found next to the stemdem executable nor in {}\n", name,
               STEMDEM_SOURCE_DIR);
    return kExitFailure;
  }
  std::string python = kPython, script_arg = script.string(), dir_arg = dir;
  char* argv[] = {python.data(), script_arg.data(), dir_arg.data(), nullptr};
  std::fflush(stdout);
  pid_t pid = 0;
  if (const int err = ::posix_spawn(&pid, kPython, nullptr, nullptr, argv, environ); err != 0) {
    fmt::print(stderr, "error: cannot start {}: {}\n", kPython, std::strerror(err));
    return kExitFailure;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return kExitFailure;
  if (!WIFEXITED(status)) return kExitFailure;
  const int code = WEXITSTATUS(status);
  return code == 0 ? kExitOk : code == kExitBadInput ? kExitBadInput : kExitFailure;
}

// stemdem plot DIR: the figures of a run folder, or of a campaign folder (results.csv and
// campaign.json), drawn by scripts/plot_run.py with Debian's Python and matplotlib. The script's
// exit code is passed on (2: no matplotlib, or neither a run nor a campaign).
int command_plot(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path folder(dir);
  const bool campaign = fs::is_regular_file(folder / "results.csv", ec) &&
                        fs::is_regular_file(folder / "campaign.json", ec);
  if (!campaign && !fs::is_regular_file(folder / "history.csv", ec)) {
    fmt::print(stderr, "error: '{}' has no history.csv: give the folder of a run (stemdem run --out DIR), "
               "or of a campaign (results.csv and campaign.json)\n", dir);
    return kExitBadInput;
  }
  return run_script("plot_run.py", dir);
}

struct CalibrateCommand {
  std::vector<std::string> experiments;
  std::string out_dir = "calibration";
  std::vector<std::string> fix;  // NAME=VALUE
  bool strain_rate_factor = false;
  int segments = 0;
  std::string solver = "static";  // of the quasi-static experiments
  int starts = 0;
  int threads = 0;
  bool quiet = false;
};

// stemdem calibrate EXPERIMENT.toml... : the calibrated parameters (calibration/calibrate.hpp)
// and their report (calibration/report.hpp), the figure by scripts/plot_calibration.py.
int command_calibrate(const CalibrateCommand& c) {
  std::vector<ExperimentSpec> experiments;
  for (const std::string& file : c.experiments) experiments.push_back(parse_experiment_file(file));
  CalibrationOptions options;
  for (const std::string& item : c.fix) options.fixed.push_back(parse_fixed_parameter(item));
  options.fit_strain_rate_factor = c.strain_rate_factor;
  options.simulation.segments = c.segments;
  options.simulation.quasi_static_solver = *value_of(kSolverNames, c.solver);  // checked by the option
  options.starts = c.starts;
  options.threads = c.threads;
  StatusLine status(1.0, 5.0);
  const auto start = std::chrono::steady_clock::now();
  if (!c.quiet) {
    options.on_progress = [&](int evaluations, double best) {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      status.show(wall, fmt::format("  calibrating: {} simulations, best J = {:.4g}, {:.0f} s",
                                    evaluations, best, wall));
    };
    fmt::print("stemdem {}: calibrating on {} experiment(s)\n", kVersion, experiments.size());
  }
  const CalibrationResult r = calibrate(experiments, options);
  status.end();
  // The results first, then what was written (the figure script prints its own "wrote" line).
  if (!c.quiet) {
    fmt::print("  {} simulations on {} thread(s) in {:.1f} s; J = {:.4g}\n", r.evaluations, r.threads,
               r.wall_seconds, r.objective);
    for (const Param q : r.fitted) {
      const ParamInfo& info = param_info(q);
      const double se = r.standard_error[q];
      fmt::print("  {:<20} {:>10.4g} {:<5} +- {}\n", info.name, r.best[q] * info.display_scale,
                 info.display_unit,
                 std::isfinite(se) ? fmt::format("{:.2g}", se * info.display_scale) : std::string("(not determined)"));
    }
    for (const ExperimentFit& f : r.fits) {
      // The fit before the failure and the failure's own error apart (calibration/misfit.hpp).
      std::string failure;
      if (f.prepared.measured_failure_time >= 0.0) {
        failure = fmt::format(" ({:.3g} before the failure", f.misfit.force_nrmse_before_failure);
        if (!std::isfinite(f.misfit.failure_error))
          failure += f.curve.broke ? ")" : "; the calibrated stem does not break)";
        else if (f.prepared.experiment.kind == ExperimentKind::Impact)
          failure += fmt::format("; it breaks {:+.3g} ms from the measured time)", 1e3 * f.misfit.failure_error);
        else
          failure += fmt::format("; it breaks at {:+.2f} % of the measured displacement)", 100.0 * f.misfit.failure_error);
      }
      fmt::print("  {}: force NRMSE {:.3g}{}{}, peak force {:.4g} kN measured, {:.4g} kN calibrated ({:+.1f} %)\n",
                 f.prepared.experiment.name, f.misfit.force_nrmse, failure,
                 f.misfit.displacement_nrmse >= 0.0 ? fmt::format(", displacement NRMSE {:.3g}", f.misfit.displacement_nrmse) : "",
                 1e-3 * f.misfit.peak_force_measured, 1e-3 * f.misfit.peak_force_simulated,
                 100.0 * f.misfit.peak_force_error);
    }
  }
  std::vector<std::string> written = write_calibration_outputs(c.out_dir, r);
  const int figure = run_script("plot_calibration.py", c.out_dir);
  if (figure == kExitOk) written.emplace_back("calibration.png");
  if (!c.quiet) fmt::print("  wrote in {}/: {}\n", c.out_dir, fmt::join(written, ", "));
  for (const std::string& w : r.warnings) fmt::print(stderr, "warning: {}\n", w);
  return kExitOk;
}

struct ModesCommand {
  std::string scenario;
  std::string out_dir = "out";
  int count = 10;
  std::string max_memory;  // --max-memory BYTES
  bool quiet = false;
};

// stemdem modes SCENARIO.toml: the natural frequencies and shapes of the stems about the
// scenario's initial state (run/modes.hpp), their files (io/mode_outputs.hpp) and a table.
int command_modes(const ModesCommand& c) {
  const CompiledScenario sc = compile(parse_scenario(read_scenario_text(c.scenario), c.scenario),
                                      CompileOptions{max_memory_option(c.max_memory)});
  print_warnings(sc);
  const ModalResult r = modal_analysis(sc, c.count);
  const std::vector<std::string> written = write_modal_outputs(c.out_dir, sc, r);
  if (c.quiet) return kExitOk;
  const Model& m = sc.model;
  fmt::print("stemdem {}: modes of {}\n  {} stem(s), {} nodes; {} free DOFs, {} held (fixed, "
             "prescribed, anchored translations){}\n",
             kVersion, sc.spec.name.empty() ? sc.spec.file : sc.spec.name, m.stems.size(),
             m.node_count(), r.free_dofs, r.held_dofs,
             m.body_count() > 0 ? fmt::format("; {} rigid bod{} and contacts left out", m.body_count(),
                                              m.body_count() == 1 ? "y" : "ies")
                                : std::string());
  if (static_cast<int>(r.modes.size()) < c.count)
    fmt::print("  only {} modes: the stems have {} free DOFs\n", r.modes.size(), r.free_dofs);
  fmt::print("| mode | frequency [Hz] | period [s] | motion | axial | bending_vertical | "
             "bending_horizontal | twist |\n|---|---|---|---|---|---|---|---|\n");
  for (std::size_t k = 0; k < r.modes.size(); ++k) {
    const Mode& mode = r.modes[k];
    fmt::print("| {} | {:.6g} | {:.6g} | {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} |\n", k + 1,
               mode.frequency, mode.period, name_of(kModeMotionNames, mode.motion), mode.shares[0],
               mode.shares[1], mode.shares[2], mode.shares[3]);
  }
  fmt::print("  wrote in {}/: {}\n", c.out_dir, fmt::join(written, ", "));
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
  RunCommand run_args;
  for (int k = 0; k < argc; ++k) run_args.command_line += fmt::format("{}{}", k ? " " : "", argv[k]);
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Run a scenario (default: the built-in rock stopped by three felled logs on a terrain, examples/rockfall/felled_logs_stop.toml)");
  CLI::Option* scenario_option =
      run_cmd->add_option("scenario", scenario, "Scenario file (TOML); omit for the built-in default");
  CLI::Option* out_option =
      run_cmd->add_option("--out,-o", out_dir, "Output folder for summary.json, history.csv, bonds.csv")
          ->capture_default_str();
  run_cmd->add_flag("--quiet,-q", quiet, "Print nothing but errors");
  run_cmd->add_flag("--profile", run_args.profile,
                    "Print the wall time of each stage of the step (gravity, bonds, contacts, ...)");
  CLI::Option* interval_option = run_cmd->add_option(
      "--checkpoint-interval", run_args.checkpoint_interval,
      "Simulated time [s] between checkpoints (DIR/checkpoint.bin); overrides [output] "
      "checkpoint_interval");
  interval_option->check(positive_number("s"));
  run_cmd->add_option("--resume", run_args.resume_dir,
                      "Continue the run in DIR from DIR/checkpoint.bin, with DIR/scenario.toml")
      ->excludes(scenario_option)
      ->excludes(out_option);
  const char* max_memory_help =
      "Memory the model may need, in bytes with an optional K, M, G or T suffix (powers of 1024), "
      "e.g. 8G; default: the machine's available memory (a model estimated to need more is refused)";
  run_cmd->add_option("--max-memory", run_args.max_memory, max_memory_help)->type_name("BYTES");

  CLI::App* validate_cmd = app.add_subcommand(
      "validate", "Run the validation suite against beam theory and exact expectations");
  validate_cmd->add_flag("--json", json, "Print the cases as a JSON array");
  validate_cmd->add_option("--group", group, "Run one group only")
      ->check(CLI::IsMember(stemdem::validation_case_groups()));

  ModesCommand modes_args;
  CLI::App* modes_cmd = app.add_subcommand(
      "modes", "Natural frequencies and mode shapes of the stems about the scenario's initial state "
               "(linearised bonds, lumped masses; docs/modes.md)");
  modes_cmd->add_option("scenario", modes_args.scenario, "Scenario file (TOML)")
      ->required()
      ->check(CLI::ExistingFile);
  modes_cmd->add_option("--count,-n", modes_args.count, "Number of modes, the lowest")
      ->capture_default_str()
      ->check(whole_number(1, stemdem::kMaxModalDofs));
  modes_cmd->add_option("--out,-o", modes_args.out_dir, "Output folder for modes.csv, mode_shapes.csv, "
                        "paraview/modes.pvd")
      ->capture_default_str();
  modes_cmd->add_flag("--quiet,-q", modes_args.quiet, "Print nothing but errors");
  modes_cmd->add_option("--max-memory", modes_args.max_memory, max_memory_help)->type_name("BYTES");

  std::string plot_dir;
  CLI::App* plot_cmd = app.add_subcommand(
      "plot", "Draw the figures of a run or campaign folder into DIR/figures/ (PNG; needs python3-matplotlib)");
  plot_cmd->add_option("dir", plot_dir, "Run folder (the --out DIR of stemdem run), or a campaign's folder "
                       "(results.csv and campaign.json)")->required();

  CalibrateCommand calibrate_args;
  CLI::App* calibrate_cmd = app.add_subcommand(
      "calibrate", "Calibrate the stem model on laboratory curves (experiment files, docs/calibration.md)");
  calibrate_cmd->add_option("experiments", calibrate_args.experiments,
                            "Experiment files (TOML), fitted jointly")
      ->required()
      ->check(CLI::ExistingFile);
  calibrate_cmd->add_option("--out,-o", calibrate_args.out_dir,
                            "Output folder for calibration.json, the fits, the calibrated scenarios, the figure")
      ->capture_default_str();
  calibrate_cmd->add_option("--fix", calibrate_args.fix,
                            "Hold a parameter at a value instead of fitting it: NAME=VALUE in SI units or "
                            "with a unit (e.g. alpha_unld=1.2, youngs_modulus=12GPa); repeatable");
  calibrate_cmd->add_flag("--strain-rate-factor", calibrate_args.strain_rate_factor,
                          "Also fit a factor on MOE, sigma_el and MOR of impacts (needs quasi-static and impact experiments)");
  calibrate_cmd->add_option("--segments", calibrate_args.segments,
                            "Segments of the simulated stems (default: about span / 25)")
      ->check(whole_number(2, 1000));
  calibrate_cmd->add_option("--solver", calibrate_args.solver,
                            "How the quasi-static experiments are simulated: static (equilibria along "
                            "the nose's path, the default) or dynamic (explicit dynamics at a quasi-static speed)")
      ->check(CLI::IsMember(names_of(kSolverNames)))
      ->capture_default_str();
  calibrate_cmd->add_option("--starts", calibrate_args.starts, "Local searches (default: 2; 16 for impacts alone)")
      ->check(whole_number(1, 64));
  calibrate_cmd->add_option("--threads", calibrate_args.threads, "Simulations at once (default: all cores)")
      ->check(whole_number(1, 1024));
  calibrate_cmd->add_flag("--quiet,-q", calibrate_args.quiet, "Print nothing but errors and warnings");

  CampaignCommand campaign_args;
  CLI::App* campaign_cmd = app.add_subcommand(
      "campaign", "Run many samples of a scenario with inputs drawn or gridded (docs/campaigns.md); "
                  "resumable, on all cores, over MPI ranks under mpirun, or one --shard I/N");
  campaign_cmd->add_option("campaign", campaign_args.file, "Campaign file (TOML)");
  campaign_cmd->add_option("--out,-o", campaign_args.out_dir,
                           "Output folder (default: out/NAME); rerunning into it runs only what is missing");
  campaign_cmd->add_option("--jobs,-j", campaign_args.jobs,
                           "Samples run at once (default: the cores this process may use; 1 per MPI rank under mpirun)")
      ->check(whole_number(1, 4096));
  campaign_cmd->add_option("--shard", campaign_args.shard,
                           "Run only shard I of N (samples with index mod N = I - 1), into OUT/shard-I-of-N");
  campaign_cmd->add_flag("--quiet,-q", campaign_args.quiet, "Print nothing but errors and warnings");
  std::string merge_file, merge_out;
  CLI::App* merge_cmd = campaign_cmd->add_subcommand(
      "merge", "Join the shards in OUT/shard-I-of-N/ into OUT/ (results.csv, campaign.json)");
  merge_cmd->add_option("campaign", merge_file, "Campaign file (TOML) the shards ran")->required();
  merge_cmd->add_option("--out,-o", merge_out, "The campaign folder holding the shards (default: out/NAME)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  try {
    if (*run_cmd) {
      run_args.scenario = scenario;
      run_args.out_dir = out_dir;
      run_args.quiet = quiet;
      run_args.checkpoint_interval_given = interval_option->count() > 0;
      return command_run(run_args);
    }
    if (*modes_cmd) return command_modes(modes_args);
    if (*validate_cmd) return command_validate(json, group);
    if (*plot_cmd) return command_plot(plot_dir);
    if (*calibrate_cmd) return command_calibrate(calibrate_args);
    if (*campaign_cmd) {
      if (*merge_cmd) {
        campaign_args.merge = true;
        campaign_args.file = merge_file;
        campaign_args.out_dir = merge_out;
      } else if (campaign_args.file.empty()) {
        throw InputError({}, "campaign", "no campaign file given: stemdem campaign CAMPAIGN.toml [--out DIR]");
      }
      return command_campaign(campaign_args);
    }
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
