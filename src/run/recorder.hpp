#pragma once
// What a run records is a list of recorders. Each one watches the steps, keeps its own part of
// a run's progress (and saves and restores exactly that part in a checkpoint), and puts what it
// measured into the typed RunResult. A new output is one new recorder: no new fields in the
// runner, the checkpoint or the writers. The built-in ones are in run/recorders.hpp; io adds the
// ParaView series (io/vtk_recorder.hpp).
//
// Order of calls, for the recorders in list order:
//   load(section)       a resumed run: the part this recorder saved (by name)
//   on_start(state)     before the first step (a new run: the state at t = 0)
//   on_step(view)       after every step; view.sample: a history row is due (the runner's
//                       sampling schedule), view.last: the last step of the run
//   on_end(state)       once, in REVERSE list order (like destructors), so that a checkpoint of
//                       an interrupted run is saved before later recorders add where it stopped
//   finish(result)      moves what it measured into the result (result.final_state is set)
// Recorders are called once per step, not per bond: a virtual call there costs nothing next to
// the step.
#include <string>
#include <vector>

#include "core/archive.hpp"
#include "physics/state.hpp"
#include "run/results.hpp"

namespace stemdem {

struct StepView {
  const State& state;
  bool sample = false;  // a history row is taken at this step
  bool last = false;    // the last step of the run
};

class Recorder {
 public:
  virtual ~Recorder() = default;
  // Name of its part of a checkpoint; empty: it keeps nothing that a resumed run needs.
  virtual std::string name() const { return {}; }
  virtual void save(Saver&) {}
  virtual void load(Loader&) {}
  virtual void on_start(const State& /*state*/, bool /*resumed*/) {}
  virtual void on_step(const StepView& /*view*/) {}
  virtual void on_end(const State& /*state*/, bool /*interrupted*/) {}
  virtual void finish(RunResult& /*result*/) {}
};

// A recorder whose saved part is described once, by `template <class Ar> void describe_saved(Ar&)`
// in the derived class (the same description writes and reads it).
template <class Derived>
class SavedRecorder : public Recorder {
 public:
  void save(Saver& ar) override { static_cast<Derived*>(this)->describe_saved(ar); }
  void load(Loader& ar) override { static_cast<Derived*>(this)->describe_saved(ar); }
};

// The runner's own loop variables (what is not a recorder's).
struct RunnerProgress {
  double next_sample = 0.0;       // [s] time of the next history row
  std::int64_t end_step = 0;      // the last step: the planned one, or earlier after a failure
  bool stopped_after_failure = false;  // end_step was brought forward by stop_after_failure
  std::uint64_t failures_seen = 0;     // size of State::failures after the previous step
  double wall_seconds = 0.0;      // [s] wall time of the earlier parts of a resumed run
  // Why the run ended early by itself (RunResult::stop_reason), "" while it has not: kept so
  // that a run resumed from its last checkpoint reports it too.
  std::string stop_reason;
};

template <class Ar>
void describe(Ar& ar, RunnerProgress& v) {
  ar(v.next_sample, v.end_step, v.stopped_after_failure, v.failures_seen, v.wall_seconds, v.stop_reason);
}

// A recorder's saved part, by name.
struct RecorderSection {
  std::string name;
  std::string bytes;
};

template <class Ar>
void describe(Ar& ar, RecorderSection& v) {
  ar(v.name, v.bytes);
}

// A point of a run that it can continue from bit-identically: the state, the runner's loop
// variables and every recorder's part. No sections: a run not started yet.
struct RunSnapshot {
  State state;
  RunnerProgress runner;
  std::vector<RecorderSection> sections;
  const RecorderSection* section(const std::string& name) const {
    for (const RecorderSection& s : sections)
      if (s.name == name) return &s;
    return nullptr;
  }
};

}  // namespace stemdem
