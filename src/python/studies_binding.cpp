// stemdem._validate, _calibrate, _campaign: the studies of the command line, called as it calls
// them, with the GIL released (src/python/stemdem/__init__.py shapes what they return).
#include <fmt/format.h>

#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>

#include "calibration/calibrate.hpp"
#include "calibration/experiment.hpp"
#include "calibration/parameters.hpp"
#include "calibration/report.hpp"
#include "campaign/campaign.hpp"
#include "campaign/execute.hpp"
#include "campaign/parse.hpp"
#include <pybind11/stl.h>

#include "python/bindings.hpp"
#include "scenario/toml_reader.hpp"
#include "validation/cases.hpp"

namespace stemdem::python {
namespace {

py::list validate(const py::object& group) {
  std::vector<ValidationCase> cases;
  {
    const std::string name = group.is_none() ? std::string() : group.cast<std::string>();
    const py::gil_scoped_release release;
    if (!name.empty()) {
      const auto groups = validation_case_groups();
      if (std::find(groups.begin(), groups.end(), name) == groups.end())
        throw InputError({}, "--group", fmt::format("got '{}', expected one of {}", name, fmt::join(groups, ", ")));
      cases = run_validation_group(name);
    } else {
      cases = run_validation_suite();
    }
  }
  py::list out;
  for (const ValidationCase& c : cases) {
    py::dict d;
    d["name"] = c.name;
    d["model"] = c.model;
    d["reference"] = c.reference;
    d["rel_error"] = c.rel_error;
    d["tolerance"] = c.tolerance;
    d["passed"] = c.passed;
    d["unit"] = c.unit;
    d["note"] = c.note;
    out.append(d);
  }
  return out;
}

py::dict calibrate_experiments(const py::list& experiments, const py::object& out, const py::list& fix,
                               bool strain_rate_factor, int segments, const std::string& solver,
                               int starts, int threads, const py::object& progress) {
  std::vector<ExperimentSpec> specs;
  for (const py::handle e : experiments) specs.push_back(parse_experiment_file(path_text(e)));
  CalibrationOptions options;
  for (const py::handle item : fix) options.fixed.push_back(parse_fixed_parameter(item.cast<std::string>()));
  options.fit_strain_rate_factor = strain_rate_factor;
  options.simulation.segments = segments;
  const std::optional<SolverKind> kind = value_of(kSolverNames, solver);
  if (!kind)
    throw InputError({}, "solver", fmt::format("got '{}', expected one of {}", solver, fmt::join(names_of(kSolverNames), ", ")));
  options.simulation.quasi_static_solver = *kind;
  options.starts = starts;
  options.threads = threads;
  std::optional<py::error_already_set> error;
  const InterruptScope interrupts;
  // Ctrl-C, or an exception of the progress callable, stops the search.
  volatile std::sig_atomic_t stop = 0;
  options.stop_requested = progress.is_none() ? interrupt_flag() : &stop;
  if (!progress.is_none()) {
    options.on_progress = [&](int evaluations, double best) {
      if (interrupt_requested()) stop = 1;
      const py::gil_scoped_acquire gil;
      if (error) return;
      try {
        progress(evaluations, best);
      } catch (py::error_already_set& e) {
        error.emplace(std::move(e));
        stop = 1;
      }
    };
  }
  std::optional<CalibrationResult> result;
  std::vector<std::string> written;
  const std::string dir = out.is_none() ? std::string() : path_text(out);
  {
    const py::gil_scoped_release release;
    try {
      result.emplace(calibrate(specs, options));
    } catch (const CalibrationInterrupted&) {
    }
    if (result && !dir.empty()) written = write_calibration_outputs(dir, *result);
  }
  if (error) throw std::move(*error);
  raise_if_interrupted();
  py::dict d;
  d["calibration"] = to_python(calibration_json(*result));
  py::list files;
  for (const std::string& f : written) files.append(f);
  d["files"] = files;
  d["out"] = dir.empty() ? py::object(py::none()) : py::object(py::str(dir));
  return d;
}

py::dict run_campaign_file(const py::object& file, const py::object& out, int jobs, const std::string& shard_text,
                           const py::object& progress) {
  const std::string path = path_text(file);
  const std::string text = toml_reader::read_text_file(path, "campaign file", "a TOML file", SourceLocation{path, 0, 0});
  auto prepared = prepare_campaign(parse_campaign(text, path), text);
  PreparedCampaign& c = *prepared;
  const ShardSelection shard = parse_shard(shard_text);
  const std::string base = out.is_none() ? "out/" + c.spec.name : path_text(out);
  CampaignOptions options;
  options.folder = shard.active() ? (std::filesystem::path(base) / shard_folder_name(shard)).string() : base;
  options.shard = shard;
  options.jobs = jobs > 0 ? jobs : available_cores();
  const InterruptScope interrupts;
  options.stop_requested = interrupt_flag();
  std::optional<py::error_already_set> error;
  if (!progress.is_none()) {
    options.on_progress = [&](const CampaignProgress& p) {
      const py::gil_scoped_acquire gil;
      if (error) return;
      try {
        py::dict d;
        d["total"] = p.total;
        d["done"] = p.done;
        d["failed"] = p.failed;
        d["ran_now"] = p.ran_now;
        d["wall_seconds"] = p.wall_seconds;
        d["seconds_left"] = p.seconds_left;
        progress(d);
      } catch (py::error_already_set& e) {
        error.emplace(std::move(e));
      }
    };
  }
  CampaignOutcome outcome;
  {
    const py::gil_scoped_release release;
    outcome = run_campaign(c, options);
  }
  if (error) throw std::move(*error);
  raise_if_interrupted();
  py::dict d;
  d["out"] = options.folder;
  py::dict counts;
  counts["recorded"] = outcome.counts.recorded;
  counts["ok"] = outcome.counts.ok;
  counts["failed"] = outcome.counts.failed;
  counts["already_recorded"] = outcome.already_recorded;
  counts["ran_now"] = outcome.ran_now;
  d["counts"] = counts;
  return d;
}

}  // namespace

void bind_studies(py::module_& m) {
  m.def("_validate", &validate, py::arg("group") = py::none());
  m.def("_calibrate", &calibrate_experiments, py::arg("experiments"), py::arg("out"), py::arg("fix"),
        py::arg("strain_rate_factor"), py::arg("segments"), py::arg("solver"), py::arg("starts"), py::arg("threads"),
        py::arg("progress"));
  m.def("_campaign", &run_campaign_file, py::arg("file"), py::arg("out"), py::arg("jobs"), py::arg("shard"),
        py::arg("progress"));
  m.def("validation_groups", &validation_case_groups, "The groups of stemdem.validate(group=...).");
}

}  // namespace stemdem::python
