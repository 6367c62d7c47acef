#pragma once
// The ParaView series of a run as a recorder (run/recorder.hpp): frames at t = 0, every
// [output] vtk_interval of simulated time and at the last step, in OUTPUT_DIR/paraview
// (io/vtk.hpp). Its part of a checkpoint is the list of frame times, so that a resumed series
// numbers on and ends up byte for byte that of the uninterrupted run.
#include <memory>
#include <string>
#include <vector>

#include "io/vtk.hpp"
#include "run/recorder.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

class VtkRecorder final : public SavedRecorder<VtkRecorder> {
 public:
  VtkRecorder(const CompiledScenario& scenario, std::string output_dir, double interval);
  std::string name() const override { return "paraview"; }
  template <class Ar>
  void describe_saved(Ar& ar) {
    if constexpr (!Ar::loading) frame_times_ = series_->frame_times();
    ar(frame_times_);
  }
  void on_start(const State& state, bool resumed) override;
  void on_step(const StepView& view) override;
  void on_end(const State& state, bool interrupted) override;
  void finish(RunResult& result) override;

 private:
  const CompiledScenario& sc_;
  std::string output_dir_;
  double interval_;  // [s]
  std::vector<double> frame_times_;  // [s] saved, or restored for a resumed run
  std::unique_ptr<VtkSeries> series_;
};

// run() with the ParaView series of [output] vtk_interval (when the scenario sets one) in
// OUTPUT_DIR/paraview, after the recorders of `options`.
RunResult run_with_paraview(const CompiledScenario& scenario, const std::string& output_dir,
                            RunOptions options = {});
RunResult run_with_paraview(const CompiledScenario& scenario, const std::string& output_dir,
                            RunSnapshot from, RunOptions options = {});

}  // namespace stemdem
