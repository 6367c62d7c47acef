// stemdem._run: a whole run, in memory or into a folder as `stemdem run --out DIR` does it
// (io/run_folder.hpp), with the GIL released; stemdem.Progress; stemdem._modes: the modal
// analysis of `stemdem modes` (run/modes.hpp), its files too when given a folder.
#include <fmt/format.h>

#include "core/names.hpp"
#include "io/mode_outputs.hpp"
#include "io/run_folder.hpp"
#include "run/modes.hpp"
#include "python/bindings.hpp"

namespace stemdem::python {
namespace {

py::dict run_scenario(const Scenario& scenario, const py::object& out, const py::object& progress,
                      const py::object& checkpoint_interval) {
  ProgressBridge bridge(progress);
  const InterruptScope interrupts;
  if (out.is_none()) {
    const ScenarioSpec spec = scenario.spec();
    std::optional<CompiledScenario> compiled;
    RunResult result;
    RunOptions options;
    options.on_progress = bridge.callback();
    options.stop_requested = bridge.stop_flag();
    {
      const py::gil_scoped_release release;
      compiled.emplace(compile(spec));
      result = run(*compiled, options);
    }
    bridge.rethrow();
    return result_dict(*compiled, result);
  }
  FolderRunRequest request;
  request.dir = path_text(out);
  request.scenario_text = scenario.text();
  request.scenario_file = scenario.name();
  if (!checkpoint_interval.is_none()) request.checkpoint_interval = checkpoint_interval.cast<double>();
  request.command_line = fmt::format("python: stemdem.run('{}', out='{}')", scenario.name(), request.dir);
  std::optional<FolderRun> folder;
  FolderRunResult outcome;
  {
    const py::gil_scoped_release release;
    folder.emplace(request);
    outcome = folder->run(bridge.callback(), bridge.stop_flag());
  }
  bridge.rethrow();
  return result_dict(folder->scenario(), outcome.result, request.dir, outcome.written);
}

py::dict modes_of(const Scenario& scenario, int count, const py::object& out) {
  const ScenarioSpec spec = scenario.spec();
  std::optional<CompiledScenario> compiled;
  ModalResult result;
  std::vector<std::string> written;
  const std::string dir =
      out.is_none() ? std::string() : path_text(out);
  {
    const py::gil_scoped_release release;
    compiled.emplace(compile(spec));
    result = modal_analysis(*compiled, count);
    if (!dir.empty()) written = write_modal_outputs(dir, *compiled, result);
  }
  const auto nodes = static_cast<py::ssize_t>(compiled->model.node_count());
  py::list modes;
  for (const Mode& mode : result.modes) {
    py::dict d;
    d["frequency"] = mode.frequency;
    d["period"] = mode.period;
    d["motion"] = std::string(name_of(kModeMotionNames, mode.motion));
    py::dict shares;
    for (const NamedValue<ModeMotion>& motion : kModeMotionNames)
      shares[py::str(std::string(motion.name))] = mode.shares[static_cast<std::size_t>(motion.value)];
    d["shares"] = shares;
    py::array_t<double> shape({nodes, static_cast<py::ssize_t>(6)});
    auto view = shape.mutable_unchecked<2>();
    for (py::ssize_t n = 0; n < nodes; ++n)
      for (py::ssize_t k = 0; k < 6; ++k) view(n, k) = mode.shape(6 * n + k);
    d["shape"] = shape;
    modes.append(d);
  }
  py::dict d;
  d["modes"] = modes;
  d["free_dofs"] = result.free_dofs;
  d["held_dofs"] = result.held_dofs;
  d["out"] = dir.empty() ? py::object(py::none()) : py::object(py::str(dir));
  py::list files;
  for (const std::string& f : written) files.append(f);
  d["files"] = files;
  return d;
}

}  // namespace

void bind_run(py::module_& m) {
  py::class_<Progress>(m, "Progress", "How far a run is: what a progress callable receives.")
      .def_readonly("time", &Progress::time, "[s] simulated")
      .def_readonly("end_time", &Progress::end_time, "[s]")
      .def_readonly("step", &Progress::step)
      .def_readonly("steps_per_second", &Progress::steps_per_second)
      .def_readonly("wall_seconds", &Progress::wall_seconds, "[s] since the run started")
      .def_readonly("seconds_left", &Progress::seconds_left, "[s] wall time left at the current rate")
      .def("__repr__", [](const Progress& p) {
        return fmt::format("<stemdem.Progress t = {:.4g}/{:.4g} s, step {}, {:.3g} steps/s, {:.1f} s left>",
                           p.time, p.end_time, p.step, p.steps_per_second, p.seconds_left);
      });
  m.def("_run", &run_scenario, py::arg("scenario"), py::arg("out") = py::none(),
        py::arg("progress") = py::none(), py::arg("checkpoint_interval") = py::none());
  m.def("_modes", &modes_of, py::arg("scenario"), py::arg("count"), py::arg("out") = py::none());
}

}  // namespace stemdem::python
