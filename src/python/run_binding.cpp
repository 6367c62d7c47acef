// stemdem._run: a whole run, in memory or into a folder as `stemdem run --out DIR` does it
// (io/run_folder.hpp), with the GIL released; stemdem.Progress.
#include <fmt/format.h>

#include "io/run_folder.hpp"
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
  request.dir = py::str(py::module_::import("os").attr("fspath")(out)).cast<std::string>();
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
}

}  // namespace stemdem::python
