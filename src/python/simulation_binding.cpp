// stemdem.Simulation: a run taken step by step (run/runner.hpp's Runner), with read-only numpy
// views of the state, and in-memory checkpoints. The views point into the C++ state: they hold
// the engine they point into alive, and show the state as it is, so they are valid until the
// next step (after a restore they show the abandoned state).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "io/outputs.hpp"
#include "python/bindings.hpp"

namespace stemdem::python {
namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 rows are viewed as 3 packed doubles");

// Steps are taken in chunks of about this much wall time, so that Ctrl-C is seen between them
// as soon at 200 000 segments as at 20 (a fixed count of steps took tens of seconds there).
constexpr double kChunkSeconds = 0.01;
constexpr std::int64_t kMaxChunkSteps = 1 << 20;

// A runner with the scenario and options it refers to, shared with the views into its state.
struct Engine {
  Engine(std::shared_ptr<const CompiledScenario> compiled, RunSnapshot from)
      : scenario(std::move(compiled)), runner(*scenario, std::move(from), options) {}
  std::shared_ptr<const CompiledScenario> scenario;
  RunOptions options;  // none: Ctrl-C is checked between chunks
  Runner runner;
};

struct PyCheckpoint {
  RunSnapshot snapshot;
  std::shared_ptr<const std::string> text;  // the scenario's TOML, which it belongs to
  std::string name;
};

class Simulation {
 public:
  explicit Simulation(const Scenario& scenario)
      : text_(std::make_shared<const std::string>(scenario.text())), name_(scenario.name()) {
    const ScenarioSpec spec = scenario.spec();
    const py::gil_scoped_release release;
    scenario_ = std::make_shared<const CompiledScenario>(compile(spec));
    engine_ = std::make_shared<Engine>(scenario_, initial_snapshot(*scenario_));
  }

  const State& state() const { return engine_->runner.state(); }
  const CompiledScenario& scenario() const { return *scenario_; }
  bool done() const { return engine_->runner.done(); }
  std::int64_t end_step() const { return engine_->runner.end_step(); }

  std::int64_t step(std::int64_t n) {
    if (n < 0) throw py::value_error(fmt::format("step(n): n = {}, expected >= 0", n));
    const std::int64_t start = state().step;
    const std::int64_t target = n > std::numeric_limits<std::int64_t>::max() - start
                                    ? std::numeric_limits<std::int64_t>::max()
                                    : start + n;
    advance([&] { return target; });
    return state().step - start;
  }

  std::int64_t run_until(double t) {
    if (!std::isfinite(t)) throw py::value_error(fmt::format("run_until(t): t = {}, expected a finite time [s]", t));
    const std::int64_t start = state().step;
    const double dt = scenario_->model.time_step;
    advance([&]() -> std::int64_t {
      const State& s = state();
      if (s.time >= t - 1e-9 * dt) return s.step;  // reached
      const double left = std::ceil((t - s.time) / dt);
      return s.step + static_cast<std::int64_t>(std::min(left, static_cast<double>(kMaxChunkSteps)));
    });
    return state().step - start;
  }

  py::dict result() const {
    std::optional<RunResult> r;
    {
      const py::gil_scoped_release release;
      Runner copy(*scenario_, engine_->runner.snapshot(), engine_->options);
      r.emplace(copy.finish());
    }
    return result_dict(*scenario_, *r);
  }

  PyCheckpoint checkpoint() const { return {engine_->runner.snapshot(), text_, name_}; }

  void restore(const PyCheckpoint& cp) {
    if (*cp.text != *text_)
      throw InputError({}, "", fmt::format("cannot restore: the checkpoint is of another scenario ('{}', "
                                           "this simulation runs '{}')", cp.name, name_));
    check_snapshot_fits(*scenario_, cp.snapshot, "<checkpoint>");
    const py::gil_scoped_release release;
    engine_ = std::make_shared<Engine>(scenario_, cp.snapshot);
  }

  // A read-only view of `count` rows of `columns` doubles at `data`, `stride` bytes apart,
  // keeping the engine alive.
  py::array view(const void* data, std::size_t count, std::size_t columns, std::size_t stride,
                 const py::dtype& type) const {
    auto* keep = new std::shared_ptr<Engine>(engine_);
    py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<Engine>*>(p); });
    std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(count)};
    std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(stride)};
    if (columns > 1) {
      shape.push_back(static_cast<py::ssize_t>(columns));
      strides.push_back(static_cast<py::ssize_t>(type.itemsize()));
    }
    static const double empty[3] = {0.0, 0.0, 0.0};
    py::array out(type, shape, strides, count > 0 ? data : empty, base);
    out.attr("flags").attr("writeable") = false;
    return out;
  }
  py::array vec3_view(const std::vector<Vec3>& rows) const {
    return view(rows.data(), rows.size(), 3, sizeof(Vec3), py::dtype::of<double>());
  }

  py::dict bond_states() const {
    const std::vector<BondState>& b = state().bonds;
    py::dict out;
    auto field = [&](const char* name, const auto& member, const py::dtype& type) {
      const auto* base = reinterpret_cast<const char*>(b.data());
      const std::size_t offset = b.empty() ? 0 : static_cast<std::size_t>(reinterpret_cast<const char*>(&member) - base);
      out[name] = view(b.empty() ? nullptr : base + offset, b.size(), 1, sizeof(BondState), type);
    };
    static const BondState none;
    const BondState& first = b.empty() ? none : b.front();
    const py::dtype real = py::dtype::of<double>(), flag = py::dtype::of<bool>();
    field("normal_force", first.normal_force, real);
    field("twist_moment", first.twist_moment, real);
    field("bending_moment_y", first.bending.moment.x(), real);
    field("bending_moment_z", first.bending.moment.y(), real);
    field("envelope", first.bending.envelope, real);
    field("plastic_work", first.bending.plastic_work, real);
    field("broken_time", first.broken_time, real);
    field("yielded", first.bending.yielded, flag);
    field("broken", first.bending.broken, flag);
    return out;
  }

 private:
  // Steps in chunks until target() (re-evaluated after each chunk) is reached, the run ends, or
  // Ctrl-C; the GIL is released meanwhile.
  template <class Target>
  void advance(Target&& target) {
    const InterruptScope interrupts;
    {
      const py::gil_scoped_release release;
      Runner& runner = engine_->runner;
      std::int64_t chunk = 1;  // steps, resized to kChunkSeconds by the last chunk's rate
      while (!runner.done() && !interrupt_requested()) {
        const std::int64_t now = runner.state().step;
        const std::int64_t goal = target();
        if (goal <= now) break;
        const auto start = std::chrono::steady_clock::now();
        runner.advance(goal - now > chunk ? now + chunk : goal);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double rate = static_cast<double>(runner.state().step - now) / std::max(seconds, 1e-9);
        chunk = static_cast<std::int64_t>(std::clamp(kChunkSeconds * rate, 1.0, double(kMaxChunkSteps)));
      }
    }
    raise_if_interrupted();
  }

  std::shared_ptr<const std::string> text_;
  std::string name_;
  std::shared_ptr<const CompiledScenario> scenario_;
  std::shared_ptr<Engine> engine_;
};

}  // namespace

void bind_simulation(py::module_& m) {
  py::class_<PyCheckpoint>(m, "Checkpoint",
                           "A point of a Simulation to restore() to: the whole state and what every "
                           "recorder has recorded (bit-identical continuation).")
      .def_property_readonly("time", [](const PyCheckpoint& c) { return c.snapshot.state.time; }, "[s]")
      .def_property_readonly("step", [](const PyCheckpoint& c) { return c.snapshot.state.step; })
      .def("to_bytes", [](const PyCheckpoint& c) {
             return py::bytes(encode_checkpoint(c.snapshot, *c.text, c.name));
           }, "The checkpoint file's bytes (the format of `stemdem run`'s checkpoint.bin).")
      .def_static("from_bytes", [](const py::bytes& data, const Scenario& scenario) {
             const std::string bytes = data;
             const std::string text = scenario.text();
             Checkpoint decoded = decode_checkpoint(bytes, "<bytes>", text, scenario.name());
             return PyCheckpoint{std::move(decoded.snapshot), std::make_shared<const std::string>(text),
                                 scenario.name()};
           }, py::arg("data"), py::arg("scenario"),
           "A checkpoint from to_bytes() (or a checkpoint.bin) of that scenario: checked like "
           "`stemdem run --resume` checks the file.")
      .def("__bytes__", [](const PyCheckpoint& c) {
        return py::bytes(encode_checkpoint(c.snapshot, *c.text, c.name));
      })
      .def("__repr__", [](const PyCheckpoint& c) {
        return fmt::format("<stemdem.Checkpoint step {}, t = {:.6g} s>", c.snapshot.state.step, c.snapshot.state.time);
      });

  py::class_<Simulation>(m, "Simulation", R"(A run taken step by step.

    sim = stemdem.Simulation(scenario)     # compiled, at t = 0 (after any settling)
    sim.step(1000); sim.run_until(0.01)
    sim.positions                          # (nodes, 3) read-only view [m], valid until the next step
    r = sim.run()                          # to the end: the same Result as stemdem.run
)")
      .def(py::init<const Scenario&>(), py::arg("scenario"))
      .def("step", &Simulation::step, py::arg("n") = 1,
           "Advances n steps (fewer at the end of the run); returns the steps taken.")
      .def("run_until", &Simulation::run_until, py::arg("t"),
           "Advances until the time reaches t [s] (or the run ends); returns the steps taken.")
      .def("_result", &Simulation::result)
      .def("checkpoint", &Simulation::checkpoint, "The point reached, to restore() later.")
      .def("restore", &Simulation::restore, py::arg("checkpoint"), "Goes back (or forward) to a checkpoint.")
      .def_property_readonly("time", [](const Simulation& s) { return s.state().time; }, "[s]")
      .def_property_readonly("step_count", [](const Simulation& s) { return s.state().step; }, "Steps done.")
      .def_property_readonly("steps_planned", [](const Simulation& s) { return s.scenario().step_count; })
      .def_property_readonly("end_step", &Simulation::end_step,
                             "The last step: the planned one, or earlier after a failure with stop_after_failure.")
      .def_property_readonly("end_time", [](const Simulation& s) { return s.scenario().duration; }, "[s]")
      .def_property_readonly("time_step", [](const Simulation& s) { return s.scenario().model.time_step; }, "[s]")
      .def_property_readonly("done", &Simulation::done, "The run reached its last step.")
      .def_property_readonly("positions", [](const Simulation& s) { return s.vec3_view(s.state().position); },
                             "(nodes, 3) [m], read-only, valid until the next step")
      .def_property_readonly("velocities", [](const Simulation& s) { return s.vec3_view(s.state().velocity); },
                             "(nodes, 3) [m/s], read-only, valid until the next step")
      .def_property_readonly("angular_velocities",
                             [](const Simulation& s) { return s.vec3_view(s.state().angular_velocity); },
                             "(nodes, 3) [rad/s], read-only, valid until the next step")
      .def_property_readonly("body_positions", [](const Simulation& s) { return s.vec3_view(s.state().body_position); },
                             "(bodies, 3) [m], read-only, valid until the next step")
      .def_property_readonly("body_velocities", [](const Simulation& s) { return s.vec3_view(s.state().body_velocity); },
                             "(bodies, 3) [m/s], read-only, valid until the next step")
      .def_property_readonly("bond_states", &Simulation::bond_states,
                             "dict of (bonds,) read-only views: normal_force [N], twist_moment, "
                             "bending_moment_y, bending_moment_z, envelope [N*m], plastic_work [J], "
                             "broken_time [s], yielded, broken")
      .def_property_readonly("stems", [](const Simulation& s) {
        py::list out;
        for (const StemInfo& stem : s.scenario().model.stems) {
          py::dict d;
          d["name"] = stem.name;
          d["first_node"] = stem.first_node;
          d["node_count"] = stem.node_count;
          d["first_bond"] = stem.first_bond;
          d["bond_count"] = stem.bond_count;
          d["length"] = stem.length;
          out.append(d);
        }
        return out;
      })
      .def_property_readonly("bodies", [](const Simulation& s) {
        py::list out;
        for (const BodyParams& b : s.scenario().model.bodies) out.append(b.name);
        return out;
      })
      .def_property_readonly("energy", [](const Simulation& s) { return to_python(energy_json(s.state())); },
                             "The energy terms now [J] (summary.json's 'energy').");
}

}  // namespace stemdem::python
