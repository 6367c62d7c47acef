#include "io/vtk_recorder.hpp"

#include <optional>

namespace stemdem {

VtkRecorder::VtkRecorder(const CompiledScenario& sc, std::string output_dir, double interval)
    : sc_(sc), output_dir_(std::move(output_dir)), interval_(interval) {}

void VtkRecorder::on_start(const State& s, bool resumed) {
  series_ = std::make_unique<VtkSeries>(output_dir_, interval_, sc_.spec.output.vtk_format,
                                        sc_.model, s,
                                        resumed ? frame_times_ : std::vector<double>{});
}

void VtkRecorder::on_step(const StepView& v) { series_->sample(sc_.model, v.state, v.last); }

void VtkRecorder::on_end(const State& s, bool) {
  series_->sample(sc_.model, s, /*last=*/true);  // also where an interrupted run stopped
  series_->finish();
}

void VtkRecorder::finish(RunResult& r) {
  r.paraview_collections = series_->collections();
  r.paraview_frames = series_->frame_times().size();
}

RunResult run_with_paraview(const CompiledScenario& sc, const std::string& output_dir,
                            RunSnapshot from, RunOptions options) {
  std::optional<VtkRecorder> paraview;
  if (sc.spec.output.vtk_interval) {
    paraview.emplace(sc, output_dir, *sc.spec.output.vtk_interval);
    options.recorders.push_back(&*paraview);
  }
  return run(sc, std::move(from), options);
}

RunResult run_with_paraview(const CompiledScenario& sc, const std::string& output_dir,
                            RunOptions options) {
  return run_with_paraview(sc, output_dir, initial_snapshot(sc), std::move(options));
}

}  // namespace stemdem
