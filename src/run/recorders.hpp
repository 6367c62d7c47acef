#pragma once
// The built-in recorders of every run (run/recorder.hpp), in the order the runner calls them.
#include <limits>
#include <vector>

#include "physics/model.hpp"
#include "run/bond_history.hpp"
#include "run/recorder.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

// history.csv: one row of named columns per history row (time, probe, reactions, energies,
// bodies, anchors, cables, balance, broken bonds, utilisation), and the typed curves taken from the same values.
class HistoryRecorder final : public SavedRecorder<HistoryRecorder> {
 public:
  explicit HistoryRecorder(const CompiledScenario& scenario);
  std::string name() const override { return "history"; }
  template <class Ar>
  void describe_saved(Ar& ar) { ar(table_); }
  void on_start(const State& state, bool resumed) override;
  void on_step(const StepView& view) override;
  void on_end(const State& state, bool interrupted) override;
  void finish(RunResult& result) override;

 private:
  void add_column(std::string name, std::string unit);
  void record(const State& state);

  const CompiledScenario& sc_;
  std::vector<NodeIndex> nodes_under_free_bodies_;  // one per free body, in body order
  HistoryTable table_;
  // Where the typed curves are in a row (the columns this recorder laid out).
  std::size_t max_utilisation_column_ = 0;
};

// bond_history.csv: |M| and |theta| of every bond at the history rows (thinned for long runs);
// with [output] bond_history_interval at the first history row at or after each multiple of it
// (and the last row), none with bond_history = false.
class BondSampleRecorder final : public SavedRecorder<BondSampleRecorder> {
 public:
  explicit BondSampleRecorder(const CompiledScenario& scenario)
      : model_(scenario.model), enabled_(scenario.bond_history),
        interval_(scenario.bond_history_interval) {}
  std::string name() const override { return "bond_samples"; }
  template <class Ar>
  void describe_saved(Ar& ar) {
    ar(samples_.values, samples_.stride, samples_.offered, next_);
    ar.check(samples_.stride >= 1, "bond sample stride " + std::to_string(samples_.stride));
  }
  void on_start(const State& state, bool resumed) override;
  void on_step(const StepView& view) override;
  void finish(RunResult& result) override;

 private:
  const Model& model_;
  bool enabled_;
  double interval_;     // [s], 0: every history row
  double next_ = 0.0;   // [s] the time from which the next sample is taken (with an interval)
  BondSamples samples_;
};

// The peak a press reads (the largest probe load after t = 0 and before the first failure, the
// deflection and node positions then) and the first yield (from the step's yield events, with
// the probe load then); the peak of each of [[output.probes]] likewise. Nothing without a probe
// but the first yield.
class ProbeRecorder final : public SavedRecorder<ProbeRecorder> {
 public:
  explicit ProbeRecorder(const CompiledScenario& scenario)
      : sc_(scenario),
        extra_peak_load_(scenario.extra_probes.size(), -std::numeric_limits<double>::infinity()),
        extra_deflection_at_peak_(scenario.extra_probes.size(), 0.0) {}
  std::string name() const override { return "probe"; }
  template <class Ar>
  void describe_saved(Ar& ar) {
    ar(peak_load_, deflection_at_peak_, positions_at_peak_, yielded_, first_yield_time_,
       first_yield_load_, first_yield_deflection_, extra_peak_load_, extra_deflection_at_peak_);
    ar.check(extra_peak_load_.size() == sc_.extra_probes.size() &&
                 extra_deflection_at_peak_.size() == sc_.extra_probes.size(),
             "the checkpoint has " + std::to_string(extra_peak_load_.size()) +
                 " extra probes, the scenario " + std::to_string(sc_.extra_probes.size()));
  }
  void on_step(const StepView& view) override;
  void finish(RunResult& result) override;

 private:
  const CompiledScenario& sc_;
  double peak_load_ = -std::numeric_limits<double>::infinity();  // [N], -inf: none yet
  double deflection_at_peak_ = 0.0;                              // [m]
  std::vector<Vec3> positions_at_peak_;                          // [m]
  bool yielded_ = false;
  double first_yield_time_ = -1.0;  // [s]
  double first_yield_load_ = 0.0;   // [N]
  double first_yield_deflection_ = 0.0;  // [m]
  std::vector<double> extra_peak_load_;           // [N] of each of extra_probes, -inf: none yet
  std::vector<double> extra_deflection_at_peak_;  // [m]
};

// The impact measures of every free body: the peak force and the deflection under it at the
// history rows; when its contact started and ended at every step (a contact shorter than the
// history interval is timed to the step: start at the first step with a contact force, end at the
// first step without one after the last contact, or at the last step of a run that ends touching).
class BodyImpactRecorder final : public SavedRecorder<BodyImpactRecorder> {
 public:
  explicit BodyImpactRecorder(const CompiledScenario& scenario);
  std::string name() const override { return "body_impacts"; }
  template <class Ar>
  void describe_saved(Ar& ar) {
    for (Track& t : tracks_) ar(t.peak, t.start, t.end, t.max_deflection, t.last_time, t.touching);
  }
  void on_start(const State& state, bool resumed) override;
  void on_step(const StepView& view) override;
  void on_end(const State& state, bool interrupted) override;
  void finish(RunResult& result) override;

 private:
  struct Track {
    int body = 0;
    NodeIndex node_under = 0;  // the stem node nearest to where it started
    double peak = 0.0, start = -1.0, end = -1.0, max_deflection = 0.0;
    double last_time = -1.0;  // [s] of the last row seen
    bool touching = false;    // a contact force at the last step seen
  };
  void record(const State& state);
  void observe(const State& state);  // every step: the contact timing

  const CompiledScenario& sc_;
  std::vector<Track> tracks_;
};

// The trajectory of every rock (a free body that turns), at the history rows.
class TrajectoryRecorder final : public SavedRecorder<TrajectoryRecorder> {
 public:
  explicit TrajectoryRecorder(const CompiledScenario& scenario);
  std::string name() const override { return "trajectories"; }
  template <class Ar>
  void describe_saved(Ar& ar) {
    for (RockTrajectory& t : tracks_)
      ar(t.time, t.position, t.velocity, t.angular_velocity, t.kinetic_translation,
         t.kinetic_rotation, t.contacts, t.ground_height);
  }
  void on_start(const State& state, bool resumed) override;
  void on_step(const StepView& view) override;
  void on_end(const State& state, bool interrupted) override;
  void finish(RunResult& result) override;

 private:
  void record(const State& state);
  const CompiledScenario& sc_;
  std::vector<RockTrajectory> tracks_;
};

// Kinetic energies [J] of translation and rotation of free body b.
double body_kinetic_translation(const Model& model, const State& state, std::size_t body);
double body_kinetic_rotation(const Model& model, const State& state, std::size_t body);
// Height [m] of the highest ground (plane or terrain) under (x, y); NaN when there is none.
double ground_height_at(const Model& model, double x, double y);
// How many active contacts involve one of body b's colliders.
int body_contact_count(const Model& model, const State& state, std::size_t body);

// The stem node nearest to where body b started: the impact point, found once per run.
NodeIndex node_under_body(const Model& model, std::size_t body);
// Displacement of a node along gravity (or -z without gravity): the stem's deflection there.
double deflection_along_gravity(const Model& model, const State& state, NodeIndex node);
// Least-squares slope of load against deflection over the first loading (rows before end_row),
// over the rows whose deflection lies between 5% and 50% of the deflection at its end.
double initial_slope(const std::vector<double>& load, const std::vector<double>& deflection,
                     std::size_t end_row);

}  // namespace stemdem
