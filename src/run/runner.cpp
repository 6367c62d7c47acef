#include "run/runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "physics/step.hpp"

namespace stemdem {

std::size_t HistoryTable::column(const std::string& name) const {
  for (std::size_t c = 0; c < names.size(); ++c)
    if (names[c] == name) return c;
  throw std::out_of_range("no history column '" + name + "'");
}

std::vector<double> HistoryTable::series(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<double> out(row_count());
  for (std::size_t r = 0; r < out.size(); ++r) out[r] = at(r, c);
  return out;
}

double energy_balance_scale(const State& s) {
  const EnergyLedger& e = s.energy;
  return std::abs(s.initial_energy) + std::abs(e.work_external_loads) + std::abs(e.work_gravity) +
         std::abs(e.work_prescribed);
}

double energy_balance_error(const State& s) {
  const EnergyLedger& e = s.energy;
  const double imbalance = e.stored() + e.dissipated() - s.initial_energy - e.work_in();
  const double scale = energy_balance_scale(s);
  return scale > 0.0 ? std::abs(imbalance) / scale : std::abs(imbalance);
}

double probe_load(const CompiledScenario& sc, const State& s) {
  if (!sc.probe) return 0.0;
  const Probe& p = *sc.probe;
  Vec3 f = Vec3::Zero();
  if (p.constrained_index >= 0) f += s.reaction_force[static_cast<std::size_t>(p.constrained_index)];
  for (int l : p.loads) f += s.load_force[static_cast<std::size_t>(l)];
  return f.dot(p.direction);
}

double probe_deflection(const CompiledScenario& sc, const State& s) {
  if (!sc.probe) return 0.0;
  const Probe& p = *sc.probe;
  return (s.position[p.node] - sc.model.node_initial_position[p.node]).dot(p.direction);
}

namespace {

class HistoryRecorder {
 public:
  explicit HistoryRecorder(const CompiledScenario& sc) : sc_(sc) {
    add("time", "s");
    add("load", "N");
    add("deflection", "m");
    const Model& m = sc.model;
    for (const ConstrainedNode& c : m.constrained_nodes) {
      const StemInfo& stem = m.stems[m.node_stem[c.node]];
      const int local = c.node - stem.first_node;
      for (const char* axis : {"x", "y", "z"})
        add(fmt::format("reaction_{}_node{}_{}", stem.name, local, axis), "N");
    }
    for (const char* name : {"kinetic_translation", "kinetic_rotation", "elastic_normal",
                             "elastic_shear", "elastic_twist", "elastic_bending", "plastic_work",
                             "bond_damping", "local_damping", "fracture_released",
                             "work_external_loads", "work_gravity", "work_prescribed"})
      add(fmt::format("energy_{}", name), "J");
    add("energy_balance_error", "-");
    add("broken_bonds", "-");
  }

  void record(const State& s) {
    push(s.time);
    push(probe_load(sc_, s));
    push(probe_deflection(sc_, s));
    for (const Vec3& r : s.reaction_force)
      for (int d = 0; d < 3; ++d) push(r(d));
    const EnergyLedger& e = s.energy;
    for (double v : {e.kinetic_translation, e.kinetic_rotation, e.elastic_normal, e.elastic_shear,
                     e.elastic_twist, e.elastic_bending, e.plastic_work, e.bond_damping,
                     e.local_damping, e.fracture_released, e.work_external_loads, e.work_gravity,
                     e.work_prescribed})
      push(v);
    push(energy_balance_error(s));
    push(static_cast<double>(s.failures.size()));
  }

  HistoryTable take() { return std::move(table_); }

 private:
  void add(std::string name, std::string unit) {
    table_.names.push_back(std::move(name));
    table_.units.push_back(std::move(unit));
  }
  void push(double v) { table_.values.push_back(v); }

  const CompiledScenario& sc_;
  HistoryTable table_;
};

void check_stability(const State& s) {
  const EnergyLedger& e = s.energy;
  const double total = e.stored() + e.dissipated();
  if (!std::isfinite(total) || !std::isfinite(e.work_in()))
    throw SimulationError(fmt::format(
        "the run became unstable at t = {:.6g} s (step {}): the energy is not finite (NaN). "
        "Reduce simulation.time_step or time_step_safety.", s.time, s.step));
  const double imbalance = std::abs(total - s.initial_energy - e.work_in());
  const double scale = energy_balance_scale(s);
  if (imbalance > 0.5 * scale + 1e-9 && imbalance > 1e-6)
    throw SimulationError(fmt::format(
        "the run became unstable at t = {:.6g} s (step {}): {:.6g} J of energy appeared that no "
        "load put in (input energy {:.6g} J). Reduce simulation.time_step or time_step_safety.",
        s.time, s.step, imbalance, scale));
}

// Least-squares slope of load against deflection over the first loading (rows before end_row):
// the rows whose deflection lies between 5% and 50% of the deflection at the end of the first
// loading. Selecting by deflection keeps out the start-up impulse of a drive (a load at zero
// deflection) and whatever happens after the first loading.
double initial_slope(const std::vector<double>& load, const std::vector<double>& deflection,
                     std::size_t end_row) {
  if (end_row == 0) return 0.0;
  const double end_deflection = deflection[end_row - 1];
  if (!(end_deflection > 0.0)) return 0.0;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int count = 0;
  for (std::size_t r = 0; r < end_row; ++r) {
    if (deflection[r] < 0.05 * end_deflection || deflection[r] > 0.5 * end_deflection) continue;
    sx += deflection[r];
    sy += load[r];
    sxx += deflection[r] * deflection[r];
    sxy += deflection[r] * load[r];
    ++count;
  }
  if (count < 3) return 0.0;
  const double denom = count * sxx - sx * sx;
  return denom > 0.0 ? (count * sxy - sx * sy) / denom : 0.0;
}

}  // namespace

RunResult run(const CompiledScenario& sc, const RunOptions& options) {
  using clock = std::chrono::steady_clock;
  const auto wall_start = clock::now();
  const Model& m = sc.model;
  RunResult result;
  State& s = result.final_state;
  s = sc.initial_state;
  HistoryRecorder recorder(sc);
  recorder.record(s);
  double next_sample = sc.history_interval;
  std::int64_t end_step = sc.step_count;
  auto next_progress = wall_start + std::chrono::seconds(1);
  bool any_yield = false;
  std::size_t failures_seen = 0;

  // The state at t = 0 is left out of the peak: a drive that starts at speed needs an impulsive
  // reaction m v / dt there, which is no load the specimen carries.
  double peak_load = -std::numeric_limits<double>::infinity(), deflection_at_peak = 0.0;
  while (s.step < end_step) {
    step(m, s);
    if (sc.probe && s.failures.empty()) {  // the peak a press reads: before the stem breaks
      const double load = probe_load(sc, s);
      if (load > peak_load) {
        peak_load = load;
        deflection_at_peak = probe_deflection(sc, s);
      }
    }
    if (!any_yield) {
      for (const BondState& b : s.bonds)
        if (b.bending.yielded) {
          any_yield = true;
          result.first_yield_time = s.time;
          result.first_yield_load = probe_load(sc, s);
          break;
        }
    }
    if (s.failures.size() != failures_seen) {
      if (failures_seen == 0 && sc.stop_after_failure) {
        const auto extra = static_cast<std::int64_t>(std::ceil(*sc.stop_after_failure / m.time_step));
        if (s.step + extra < end_step) {
          end_step = s.step + extra;
          result.stopped_after_failure = true;
        }
      }
      failures_seen = s.failures.size();
    }
    const bool last = s.step >= end_step;
    if (s.time >= next_sample - 1e-12 * sc.history_interval || last) {
      check_stability(s);
      recorder.record(s);
      while (next_sample <= s.time + 1e-12 * sc.history_interval) next_sample += sc.history_interval;
    }
    if ((s.step & 1023) == 0 && options.on_progress) {
      const auto now = clock::now();
      if (now >= next_progress) {
        Progress p;
        p.time = s.time;
        p.end_time = static_cast<double>(end_step) * m.time_step;
        p.step = s.step;
        p.wall_seconds = std::chrono::duration<double>(now - wall_start).count();
        p.steps_per_second = static_cast<double>(s.step) / p.wall_seconds;
        options.on_progress(p);
        next_progress = now + std::chrono::seconds(1);
      }
    }
  }
  check_stability(s);
  result.steps = s.step;
  result.end_time = s.time;
  result.wall_seconds = std::chrono::duration<double>(clock::now() - wall_start).count();
  result.history = recorder.take();

  if (sc.probe) {
    const std::vector<double> load = result.history.series("load");
    const std::vector<double> deflection = result.history.series("deflection");
    std::size_t peak_row = 0;
    for (std::size_t r = 0; r < load.size(); ++r)
      if (load[r] > load[peak_row]) peak_row = r;
    result.peak_load = std::isfinite(peak_load) ? peak_load : 0.0;
    result.deflection_at_peak = deflection_at_peak;
    // The first loading ends at the first yield, else at the peak.
    std::size_t end_row = peak_row + 1;
    if (result.first_yield_time >= 0.0) {
      const std::vector<double> time = result.history.series("time");
      end_row = static_cast<std::size_t>(
          std::lower_bound(time.begin(), time.end(), result.first_yield_time) - time.begin());
    }
    result.elastic_stiffness = initial_slope(load, deflection, std::min(end_row, load.size()));
  }
  return result;
}

}  // namespace stemdem
