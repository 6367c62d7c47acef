#include "run/runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "io/vtk.hpp"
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
  if (p.body >= 0)  // what the body pushes on the rest with
    return -s.body_contact_force[static_cast<std::size_t>(p.body)].dot(p.direction);
  Vec3 f = Vec3::Zero();
  if (p.constrained_index >= 0) f += s.reaction_force[static_cast<std::size_t>(p.constrained_index)];
  for (int l : p.loads) f += s.load_force[static_cast<std::size_t>(l)];
  return f.dot(p.direction);
}

double probe_deflection(const CompiledScenario& sc, const State& s) {
  if (!sc.probe) return 0.0;
  const Probe& p = *sc.probe;
  if (p.body >= 0) {
    const auto b = static_cast<std::size_t>(p.body);
    return (s.body_position[b] - sc.model.body_initial_position[b]).dot(p.direction);
  }
  return (s.position[p.node] - sc.model.node_initial_position[p.node]).dot(p.direction);
}

namespace {

// The stem node nearest to where body b started: the impact point, found once per run.
NodeIndex node_under_body(const Model& m, std::size_t b) {
  const Vec3& start = m.body_initial_position[b];
  NodeIndex nearest = 0;
  for (NodeIndex n = 1; n < m.node_count(); ++n)
    if ((m.node_initial_position[n] - start).squaredNorm() <
        (m.node_initial_position[nearest] - start).squaredNorm())
      nearest = n;
  return nearest;
}

// Displacement of a node along gravity (or -z without gravity): the stem's deflection there.
double deflection_along_gravity(const Model& m, const State& s, NodeIndex n) {
  const Vec3 down = m.gravity.norm() > 0.0 ? Vec3(m.gravity.normalized()) : Vec3(-Vec3::UnitZ());
  return (s.position[n] - m.node_initial_position[n]).dot(down);
}

// The columns of history.csv and one row of them per sample.
class HistoryRecorder {
 public:
  explicit HistoryRecorder(const CompiledScenario& sc) : sc_(sc) {
    if (sc.model.node_count() > 0)
      for (std::size_t b = 0; b < sc.model.bodies.size(); ++b)
        if (sc.model.bodies[b].free) nodes_under_free_bodies_.push_back(node_under_body(sc.model, b));
  }

  // The table with its columns and no rows.
  HistoryTable empty_table() {
    table_ = {};
    add("time", "s");
    add("load", "N");
    add("deflection", "m");
    const Model& m = sc_.model;
    for (const ConstrainedNode& c : m.constrained_nodes) {
      const StemInfo& stem = m.stems[m.node_stem[c.node]];
      const int local = c.node - stem.first_node;
      for (const char* axis : {"x", "y", "z"})
        add(fmt::format("reaction_{}_node{}_{}", stem.name, local, axis), "N");
    }
    for (const char* name : {"kinetic_translation", "kinetic_rotation", "elastic_normal",
                             "elastic_shear", "elastic_twist", "elastic_bending", "plastic_work",
                             "bond_damping", "local_damping", "fracture_released",
                             "work_external_loads", "work_gravity", "work_prescribed",
                             "kinetic_bodies", "contact_elastic", "contact_damping",
                             "contact_plastic", "friction"})
      add(fmt::format("energy_{}", name), "J");
    // Every rigid body: the contact force on it, its displacement and velocity.
    for (const BodyParams& b : sc_.model.bodies)
      for (const char* what : {"force", "displacement", "velocity"})
        for (const char* axis : {"x", "y", "z"})
          add(fmt::format("body_{}_{}_{}", b.name, what, axis),
              what[0] == 'f' ? "N" : (what[0] == 'd' ? "m" : "m/s"));
    // Under every free body: the stem's deflection at the impact point (the node nearest to the
    // body's start), along gravity.
    for (const BodyParams& b : sc_.model.bodies)
      if (b.free) add(fmt::format("deflection_under_{}", b.name), "m");
    add("energy_balance_error", "-");
    add("broken_bonds", "-");
    add("max_utilisation", "-");  // largest |M| / M_Rupt of the intact bonds
    return std::move(table_);
  }

  void record(const State& s, HistoryTable& into) {
    std::vector<double>& row = into.values;
    auto push = [&row](double v) { row.push_back(v); };
    push(s.time);
    push(probe_load(sc_, s));
    push(probe_deflection(sc_, s));
    for (const Vec3& r : s.reaction_force)
      for (int d = 0; d < 3; ++d) push(r(d));
    const EnergyLedger& e = s.energy;
    for (double v : {e.kinetic_translation, e.kinetic_rotation, e.elastic_normal, e.elastic_shear,
                     e.elastic_twist, e.elastic_bending, e.plastic_work, e.bond_damping,
                     e.local_damping, e.fracture_released, e.work_external_loads, e.work_gravity,
                     e.work_prescribed, e.kinetic_bodies, e.contact_elastic, e.contact_damping,
                     e.contact_plastic, e.friction})
      push(v);
    for (std::size_t b = 0; b < s.body_position.size(); ++b) {
      const Vec3 displacement = s.body_position[b] - sc_.model.body_initial_position[b];
      for (const Vec3* v : {&s.body_contact_force[b], &displacement, &s.body_velocity[b]})
        for (int d = 0; d < 3; ++d) push((*v)(d));
    }
    for (NodeIndex n : nodes_under_free_bodies_) push(deflection_along_gravity(sc_.model, s, n));
    push(energy_balance_error(s));
    push(static_cast<double>(s.failures.size()));
    double utilisation = 0.0;
    for (std::size_t b = 0; b < s.bonds.size(); ++b)
      if (!s.bonds[b].bending.broken)
        utilisation = std::max(utilisation, s.bonds[b].bending.moment.norm() / sc_.model.bonds[b].bending.m_rupt);
    push(utilisation);
  }

 private:
  void add(std::string name, std::string unit) {
    table_.names.push_back(std::move(name));
    table_.units.push_back(std::move(unit));
  }

  const CompiledScenario& sc_;
  std::vector<NodeIndex> nodes_under_free_bodies_;  // one per free body, in body order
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

RunSnapshot initial_snapshot(const CompiledScenario& sc) {
  RunSnapshot start;
  start.state = sc.initial_state;
  RunProgress& p = start.progress;
  HistoryRecorder recorder(sc);
  p.history = recorder.empty_table();
  recorder.record(start.state, p.history);
  p.bond_samples.record(start.state, /*last=*/false);
  p.next_sample = sc.history_interval;
  p.end_step = sc.step_count;
  return start;
}

RunResult run(const CompiledScenario& sc, const RunOptions& options) {
  return run(sc, initial_snapshot(sc), options);
}

RunResult run(const CompiledScenario& sc, RunSnapshot from, const RunOptions& options) {
  using clock = std::chrono::steady_clock;
  const auto wall_start = clock::now();
  const Model& m = sc.model;
  State& s = from.state;
  RunProgress& p = from.progress;
  RunResult result;
  result.start_step = s.step;
  const double wall_before = p.wall_seconds;
  auto wall_now = [&] {
    return wall_before + std::chrono::duration<double>(clock::now() - wall_start).count();
  };
  HistoryRecorder recorder(sc);
  auto next_progress = wall_start + std::chrono::seconds(1);
  // Checkpoints at the multiples of the interval: where they fall changes nothing in the run.
  const double checkpoint_interval = options.on_checkpoint ? options.checkpoint_interval : 0.0;
  auto next_multiple = [checkpoint_interval](double t) {
    return (std::floor(t / checkpoint_interval) + 1.0) * checkpoint_interval;
  };
  double next_checkpoint = checkpoint_interval > 0.0 ? next_multiple(s.time)
                                                     : std::numeric_limits<double>::infinity();
  std::optional<VtkSeries> vtk;  // (constructed below, read when saving)
  auto save_checkpoint = [&] {
    p.wall_seconds = wall_now();
    if (vtk) p.vtk_frame_times = vtk->frame_times();
    options.on_checkpoint(from);
    p.wall_seconds = wall_before;
  };
  // For the time left: the step rate smoothed over the last few reports, not since the start.
  std::int64_t rate_step = s.step;
  auto rate_wall = wall_start;
  double rate = 0.0;  // [steps/s]
  // ParaView frames: at the start, every vtk_interval and at the last step (io/vtk.hpp).
  if (sc.spec.output.vtk_interval && !options.output_dir.empty())
    vtk.emplace(options.output_dir, *sc.spec.output.vtk_interval, sc.spec.output.vtk_format, m, s,
                p.vtk_frame_times);

  // The state at t = 0 is left out of the peak: a drive that starts at speed needs an impulsive
  // reaction m v / dt there, which is no load the specimen carries.
  while (s.step < p.end_step) {
    step(m, s);
    if (sc.probe && s.failures.empty()) {  // the peak a press reads: before the stem breaks
      const double load = probe_load(sc, s);
      if (load > p.peak_load) {
        p.peak_load = load;
        p.deflection_at_peak = probe_deflection(sc, s);
        p.positions_at_peak = s.position;
      }
    }
    if (!p.yielded) {
      for (const BondState& b : s.bonds)
        if (b.bending.yielded) {
          p.yielded = true;
          p.first_yield_time = s.time;
          p.first_yield_load = probe_load(sc, s);
          break;
        }
    }
    if (s.failures.size() != p.failures_seen) {
      if (p.failures_seen == 0 && sc.stop_after_failure) {
        const auto extra = static_cast<std::int64_t>(std::ceil(*sc.stop_after_failure / m.time_step));
        if (s.step + extra < p.end_step) {
          p.end_step = s.step + extra;
          p.stopped_after_failure = true;
        }
      }
      p.failures_seen = s.failures.size();
    }
    const bool last = s.step >= p.end_step;
    if (s.time >= p.next_sample - 1e-12 * sc.history_interval || last) {
      check_stability(s);
      recorder.record(s, p.history);
      p.bond_samples.record(s, last);
      while (p.next_sample <= s.time + 1e-12 * sc.history_interval) p.next_sample += sc.history_interval;
    }
    if (vtk) vtk->sample(m, s, last);
    if (s.time >= next_checkpoint && !last) {
      save_checkpoint();
      next_checkpoint = next_multiple(s.time);
    }
    if ((s.step & 1023) == 0) {
      if (options.stop_requested && *options.stop_requested != 0 && !last) {
        result.interrupted = true;
        break;
      }
      if (options.on_progress) {
        const auto now = clock::now();
        if (now >= next_progress) {
          const double recent = static_cast<double>(s.step - rate_step) /
                                std::chrono::duration<double>(now - rate_wall).count();
          rate = rate > 0.0 ? 0.7 * rate + 0.3 * recent : recent;
          rate_step = s.step;
          rate_wall = now;
          Progress pr;
          pr.time = s.time;
          pr.end_time = static_cast<double>(p.end_step) * m.time_step;
          pr.step = s.step;
          pr.wall_seconds = std::chrono::duration<double>(now - wall_start).count();
          pr.steps_per_second = static_cast<double>(s.step - result.start_step) / pr.wall_seconds;
          pr.seconds_left = static_cast<double>(p.end_step - s.step) / rate;
          options.on_progress(pr);
          next_progress = now + std::chrono::seconds(1);
        }
      }
    }
  }
  check_stability(s);
  // The checkpoint first: a frame written below where an interrupted run stopped is one the
  // uninterrupted run does not have, so it is not in the checkpoint's list of frames.
  if (options.on_checkpoint && (result.interrupted || checkpoint_interval > 0.0)) save_checkpoint();
  if (vtk) {
    vtk->sample(m, s, /*last=*/true);  // also where an interrupted run stopped
    vtk->finish();
    result.paraview_collections = vtk->collections();
    result.paraview_frames = vtk->frame_times().size();
  }
  result.steps = s.step;
  result.end_time = s.time;
  result.stopped_after_failure = p.stopped_after_failure;
  result.first_yield_time = p.first_yield_time;
  result.first_yield_load = p.first_yield_load;
  result.history = std::move(p.history);
  // An interrupted run reports its curve up to where it stopped.
  if (result.interrupted && result.history.at(result.history.row_count() - 1, 0) < s.time)
    recorder.record(s, result.history);
  result.wall_seconds = wall_now();

  if (sc.probe) {
    const std::vector<double> load = result.history.series("load");
    const std::vector<double> deflection = result.history.series("deflection");
    std::size_t peak_row = 0;
    for (std::size_t r = 0; r < load.size(); ++r)
      if (load[r] > load[peak_row]) peak_row = r;
    result.peak_load = std::isfinite(p.peak_load) ? p.peak_load : 0.0;
    result.deflection_at_peak = p.deflection_at_peak;
    // The first loading ends at the first yield, else at the peak.
    std::size_t end_row = peak_row + 1;
    if (result.first_yield_time >= 0.0) {
      const std::vector<double> time = result.history.series("time");
      end_row = static_cast<std::size_t>(
          std::lower_bound(time.begin(), time.end(), result.first_yield_time) - time.begin());
    }
    result.elastic_stiffness = initial_slope(load, deflection, std::min(end_row, load.size()));
  }
  result.bond_history = bond_history_table(m, s, p.bond_samples);
  result.positions_at_peak = std::move(p.positions_at_peak);
  result.final_state = std::move(s);
  return result;
}

}  // namespace stemdem
