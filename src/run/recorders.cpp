#include "run/recorders.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "physics/contact.hpp"
#include "physics/energy_terms.hpp"
#include "run/runner.hpp"

namespace stemdem {

double body_kinetic_translation(const Model& m, const State& s, std::size_t b) {
  return 0.5 * m.bodies[b].mass * s.body_velocity[b].squaredNorm();
}

double body_kinetic_rotation(const Model& m, const State& s, std::size_t b) {
  if (!m.bodies[b].rotates()) return 0.0;
  return 0.5 * s.body_angular_velocity[b].dot(s.body_angular_momentum[b]);
}

double ground_height_at(const Model& m, double x, double y) {
  double z = std::numeric_limits<double>::quiet_NaN();
  auto higher = [&z](double h) {
    if (!std::isnan(h) && (std::isnan(z) || h > z)) z = h;
  };
  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    const BodyParams& body = m.bodies[b];
    if (body.shape == BodyShape::Terrain) higher(surface_height(m.terrains[static_cast<std::size_t>(body.terrain)], x, y));
    if (body.shape == BodyShape::Plane && body.axis.z() > 1e-6) {  // a plane that has a height
      const Vec3& p = m.body_initial_position[b];
      higher(p.z() - (body.axis.x() * (x - p.x()) + body.axis.y() * (y - p.y())) / body.axis.z());
    }
  }
  return z;
}

int body_contact_count(const Model& m, const State& s, std::size_t b) {
  const ColliderId first = first_collider_of_body(m, static_cast<int>(b));
  const auto count = static_cast<ColliderId>(std::max<std::int32_t>(1, m.bodies[b].sphere_count));
  int n = 0;
  for (const Contact& c : s.contacts.active)
    if ((c.a >= first && c.a < first + count) || (c.b >= first && c.b < first + count)) ++n;
  return n;
}

NodeIndex node_under_body(const Model& m, std::size_t b) {
  const Vec3& start = m.body_initial_position[b];
  NodeIndex nearest = 0;
  for (NodeIndex n = 1; n < m.node_count(); ++n)
    if ((m.node_initial_position[n] - start).squaredNorm() <
        (m.node_initial_position[nearest] - start).squaredNorm())
      nearest = n;
  return nearest;
}

double deflection_along_gravity(const Model& m, const State& s, NodeIndex n) {
  const Vec3 down = m.gravity.norm() > 0.0 ? Vec3(m.gravity.normalized()) : Vec3(-Vec3::UnitZ());
  return (s.position[n] - m.node_initial_position[n]).dot(down);
}

// Selecting by deflection keeps out the start-up impulse of a drive (a load at zero deflection)
// and whatever happens after the first loading.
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

// --- HistoryRecorder ------------------------------------------------------------------------------

HistoryRecorder::HistoryRecorder(const CompiledScenario& sc) : sc_(sc) {
  const Model& m = sc.model;
  if (m.node_count() > 0)
    for (std::size_t b = 0; b < m.bodies.size(); ++b)
      if (m.bodies[b].free) nodes_under_free_bodies_.push_back(node_under_body(m, b));
  // The columns: time, load and deflection first (SampledCurves reads them at 0, 1, 2).
  add_column("time", "s");
  add_column("load", "N");
  add_column("deflection", "m");
  for (const Probe& p : sc.extra_probes) {  // [[output.probes]], beside the main probe's
    add_column("load_" + p.name, "N");
    add_column("deflection_" + p.name, "m");
  }
  for (const ConstrainedNode& c : m.constrained_nodes) {
    const StemInfo& stem = m.stems[m.node_stem[c.node]];
    const int local = c.node - stem.first_node;
    for (const char* axis : {"x", "y", "z"})
      add_column(fmt::format("reaction_{}_node{}_{}", stem.name, local, axis), "N");
  }
  for (const EnergyTerm& term : kEnergyTerms) add_column(fmt::format("energy_{}", term.name), "J");
  // Every rigid body: the contact force on it, its displacement and velocity.
  for (const BodyParams& b : m.bodies)
    for (const char* what : {"force", "displacement", "velocity"})
      for (const char* axis : {"x", "y", "z"})
        add_column(fmt::format("body_{}_{}_{}", b.name, what, axis),
                   what[0] == 'f' ? "N" : (what[0] == 'd' ? "m" : "m/s"));
  // Every rock (a free body that turns): its spin, kinetic energies and contact count.
  for (const BodyParams& b : m.bodies) {
    if (!b.rotates()) continue;
    for (const char* axis : {"x", "y", "z"})
      add_column(fmt::format("body_{}_angular_velocity_{}", b.name, axis), "rad/s");
    add_column(fmt::format("body_{}_kinetic_translation", b.name), "J");
    add_column(fmt::format("body_{}_kinetic_rotation", b.name), "J");
    add_column(fmt::format("body_{}_contacts", b.name), "-");
  }
  // Under every free body: the stem's deflection at the impact point (the node nearest to the
  // body's start), along gravity; none without stems (record() has no node to push then).
  if (!nodes_under_free_bodies_.empty())
    for (const BodyParams& b : m.bodies)
      if (b.free) add_column(fmt::format("deflection_under_{}", b.name), "m");
  // Every anchor: its overturning moment and rotation, and what holds its node (0 once released);
  // every cable: its tension (none without them: the other scenarios' columns stay the same).
  for (const AnchorParams& a : m.anchors) {
    const StemInfo& stem = m.stems[m.node_stem[a.node]];
    const std::string name = fmt::format("anchor_{}_node{}", stem.name, a.node - stem.first_node);
    add_column(name + "_moment", "N*m");
    add_column(name + "_rotation", "rad");
    for (const char* axis : {"x", "y", "z"}) add_column(fmt::format("{}_reaction_{}", name, axis), "N");
  }
  for (std::size_t c = 0; c < m.cables.size(); ++c) add_column(fmt::format("cable{}_force", c), "N");
  add_column("energy_balance_error", "-");
  add_column("broken_bonds", "-");
  max_utilisation_column_ = table_.column_count();
  add_column("max_utilisation", "-");  // largest |M| / M_Rupt of the intact bonds
}

void HistoryRecorder::add_column(std::string name, std::string unit) {
  table_.names.push_back(std::move(name));
  table_.units.push_back(std::move(unit));
}

void HistoryRecorder::record(const State& s) {
  std::vector<double>& row = table_.values;
  auto push = [&row](double v) { row.push_back(v); };
  push(s.time);
  push(probe_load(sc_, s));
  push(probe_deflection(sc_, s));
  for (const Probe& p : sc_.extra_probes) {
    push(probe_load(p, s));
    push(probe_deflection(sc_.model, p, s));
  }
  for (const Vec3& r : s.reaction_force)
    for (int d = 0; d < 3; ++d) push(r(d));
  for (const EnergyTerm& term : kEnergyTerms) push(s.energy.*term.member);
  for (std::size_t b = 0; b < s.body_position.size(); ++b) {
    const Vec3 displacement = s.body_position[b] - sc_.model.body_initial_position[b];
    for (const Vec3* v : {&s.body_contact_force[b], &displacement, &s.body_velocity[b]})
      for (int d = 0; d < 3; ++d) push((*v)(d));
  }
  for (std::size_t b = 0; b < s.body_position.size(); ++b) {
    if (!sc_.model.bodies[b].rotates()) continue;
    for (int d = 0; d < 3; ++d) push(s.body_angular_velocity[b](d));
    push(body_kinetic_translation(sc_.model, s, b));
    push(body_kinetic_rotation(sc_.model, s, b));
    push(static_cast<double>(body_contact_count(sc_.model, s, b)));
  }
  for (NodeIndex n : nodes_under_free_bodies_) push(deflection_along_gravity(sc_.model, s, n));
  for (const AnchorState& a : s.anchors) {
    push(a.law.moment.norm());
    push(a.law.rotation.norm());
    for (int d = 0; d < 3; ++d) push(a.reaction_force(d));
  }
  for (const CableState& c : s.cables) push(c.force);
  push(energy_balance_error(s));
  push(static_cast<double>(s.failures.size()));
  double utilisation = 0.0;
  for (std::size_t b = 0; b < s.bonds.size(); ++b)
    if (!s.bonds[b].bending.broken)
      utilisation = std::max(utilisation, s.bonds[b].bending.moment.norm() / sc_.model.bonds[b].bending.m_rupt);
  push(utilisation);
}

void HistoryRecorder::on_start(const State& s, bool resumed) {
  if (!resumed) record(s);
}

void HistoryRecorder::on_step(const StepView& v) {
  if (v.sample) record(v.state);
}

// An interrupted run reports its curve up to where it stopped.
void HistoryRecorder::on_end(const State& s, bool interrupted) {
  if (interrupted && table_.at(table_.row_count() - 1, 0) < s.time) record(s);
}

void HistoryRecorder::finish(RunResult& r) {
  SampledCurves& c = r.curves;
  c.time = table_.column_values(0);
  c.load = table_.column_values(1);
  c.deflection = table_.column_values(2);
  c.max_utilisation = table_.column_values(max_utilisation_column_);
  r.history = std::move(table_);
}

// --- BondSampleRecorder ---------------------------------------------------------------------------

void BondSampleRecorder::on_start(const State& s, bool resumed) {
  if (!enabled_ || resumed) return;
  samples_.record(s, /*last=*/false);
  next_ = s.time + interval_;
}

// The tolerance is the history rows' own (runner.cpp): a row that falls on a multiple of the
// interval up to rounding takes the sample.
void BondSampleRecorder::on_step(const StepView& v) {
  if (!enabled_ || !v.sample) return;
  const double t = v.state.time;  // [s]
  if (interval_ > 0.0 && t < next_ - 1e-12 * interval_ && !v.last) return;
  samples_.record(v.state, v.last);
  if (interval_ > 0.0)
    while (next_ <= t + 1e-12 * interval_) next_ += interval_;
}

// Switched off: an empty table (no columns), which write_run_outputs does not write.
void BondSampleRecorder::finish(RunResult& r) {
  if (enabled_) r.bond_history = bond_history_table(model_, r.final_state, samples_);
}

// --- ProbeRecorder --------------------------------------------------------------------------------

// The state at t = 0 is left out of the peak: a drive that starts at speed needs an impulsive
// reaction m v / dt there, which is no load the specimen carries.
void ProbeRecorder::on_step(const StepView& v) {
  const State& s = v.state;
  if (sc_.probe && s.failures.empty()) {  // the peak a press reads: before the stem breaks
    const double load = probe_load(sc_, s);
    if (load > peak_load_) {
      peak_load_ = load;
      deflection_at_peak_ = probe_deflection(sc_, s);
      positions_at_peak_ = s.position;
    }
  }
  if (s.failures.empty())
    for (std::size_t k = 0; k < sc_.extra_probes.size(); ++k) {
      const double load = probe_load(sc_.extra_probes[k], s);
      if (load > extra_peak_load_[k]) {
        extra_peak_load_[k] = load;
        extra_deflection_at_peak_[k] = probe_deflection(sc_.model, sc_.extra_probes[k], s);
      }
    }
  if (!yielded_ && !s.yields.empty()) {
    yielded_ = true;
    first_yield_time_ = s.yields.front().time;
    first_yield_load_ = probe_load(sc_, s);
    first_yield_deflection_ = probe_deflection(sc_, s);
  }
}

void ProbeRecorder::finish(RunResult& r) {
  r.first_yield_time = first_yield_time_;
  r.first_yield_load = first_yield_load_;
  r.first_yield_deflection = first_yield_deflection_;
  for (std::size_t k = 0; k < sc_.extra_probes.size(); ++k)
    r.probes.push_back({sc_.extra_probes[k].name,
                        std::isfinite(extra_peak_load_[k]) ? extra_peak_load_[k] : 0.0,
                        extra_deflection_at_peak_[k]});
  if (!sc_.probe) return;
  const SampledCurves& c = r.curves;  // (HistoryRecorder::finish ran before)
  std::size_t peak_row = 0;
  for (std::size_t k = 0; k < c.load.size(); ++k)
    if (c.load[k] > c.load[peak_row]) peak_row = k;
  r.peak_load = std::isfinite(peak_load_) ? peak_load_ : 0.0;
  r.deflection_at_peak = deflection_at_peak_;
  // The first loading ends at the first yield, else at the peak.
  std::size_t end_row = peak_row + 1;
  if (first_yield_time_ >= 0.0)
    end_row = static_cast<std::size_t>(
        std::lower_bound(c.time.begin(), c.time.end(), first_yield_time_) - c.time.begin());
  r.elastic_stiffness = initial_slope(c.load, c.deflection, std::min(end_row, c.load.size()));
  r.positions_at_peak = std::move(positions_at_peak_);
}

// --- BodyImpactRecorder ---------------------------------------------------------------------------

BodyImpactRecorder::BodyImpactRecorder(const CompiledScenario& sc) : sc_(sc) {
  const Model& m = sc.model;
  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    if (!m.bodies[b].free) continue;
    Track t;
    t.body = static_cast<int>(b);
    t.node_under = m.node_count() > 0 ? node_under_body(m, b) : -1;
    tracks_.push_back(t);
  }
}

// A force whose squares underflow counts as none, as it always did at the rows.
void BodyImpactRecorder::observe(const State& s) {
  for (Track& t : tracks_) {
    const Vec3& f = s.body_contact_force[static_cast<std::size_t>(t.body)];
    const bool touching = f.x() * f.x() + f.y() * f.y() + f.z() * f.z() > 0.0;
    if (touching && t.start < 0.0) t.start = s.time;
    if (touching || t.touching) t.end = s.time;  // still touching, or the step it let go
    t.touching = touching;
  }
}

void BodyImpactRecorder::record(const State& s) {
  for (Track& t : tracks_) {
    const Vec3& f = s.body_contact_force[static_cast<std::size_t>(t.body)];
    const double force = std::sqrt(f.x() * f.x() + f.y() * f.y() + f.z() * f.z());
    t.peak = std::max(t.peak, force);
    if (t.node_under >= 0)
      t.max_deflection = std::max(t.max_deflection, deflection_along_gravity(sc_.model, s, t.node_under));
    t.last_time = s.time;
  }
}

void BodyImpactRecorder::on_start(const State& s, bool resumed) {
  if (resumed) return;
  observe(s);
  record(s);
}

void BodyImpactRecorder::on_step(const StepView& v) {
  observe(v.state);
  if (v.sample) record(v.state);
}

void BodyImpactRecorder::on_end(const State& s, bool interrupted) {
  if (interrupted && !tracks_.empty() && tracks_.front().last_time < s.time) record(s);
}

void BodyImpactRecorder::finish(RunResult& r) {
  const Model& m = sc_.model;
  for (const Track& t : tracks_) {
    const auto b = static_cast<std::size_t>(t.body);
    const BodyParams& body = m.bodies[b];
    BodyImpact out;
    out.body = t.body;
    out.name = body.name;
    out.mass = body.mass;
    out.impact_velocity = sc_.initial_state.body_velocity[b];
    out.final_velocity = r.final_state.body_velocity[b];
    out.peak_contact_force = t.peak;
    out.contact_start = t.start;
    out.contact_end = t.end;
    out.contact_duration = t.start >= 0.0 ? t.end - t.start : 0.0;
    out.max_stem_deflection_under = t.max_deflection;
    out.kinetic_energy_initial = body_kinetic_translation(m, sc_.initial_state, b) +
                                 body_kinetic_rotation(m, sc_.initial_state, b);
    out.kinetic_energy_final = body_kinetic_translation(m, r.final_state, b) +
                               body_kinetic_rotation(m, r.final_state, b);
    const double gravity_work =
        body.mass * m.gravity.dot(r.final_state.body_position[b] - m.body_initial_position[b]);
    out.energy_transferred = out.kinetic_energy_initial - out.kinetic_energy_final + gravity_work;
    r.bodies.push_back(std::move(out));
  }
}

// --- TrajectoryRecorder --------------------------------------------------------------------------

TrajectoryRecorder::TrajectoryRecorder(const CompiledScenario& sc) : sc_(sc) {
  for (std::size_t b = 0; b < sc.model.bodies.size(); ++b) {
    if (!sc.model.bodies[b].rotates()) continue;
    RockTrajectory t;
    t.body = static_cast<int>(b);
    t.name = sc.model.bodies[b].name;
    tracks_.push_back(std::move(t));
  }
}

void TrajectoryRecorder::record(const State& s) {
  for (RockTrajectory& t : tracks_) {
    const auto b = static_cast<std::size_t>(t.body);
    t.time.push_back(s.time);
    t.position.push_back(s.body_position[b]);
    t.velocity.push_back(s.body_velocity[b]);
    t.angular_velocity.push_back(s.body_angular_velocity[b]);
    t.kinetic_translation.push_back(body_kinetic_translation(sc_.model, s, b));
    t.kinetic_rotation.push_back(body_kinetic_rotation(sc_.model, s, b));
    t.contacts.push_back(body_contact_count(sc_.model, s, b));
    t.ground_height.push_back(ground_height_at(sc_.model, s.body_position[b].x(), s.body_position[b].y()));
  }
}

void TrajectoryRecorder::on_start(const State& s, bool resumed) {
  if (!resumed) record(s);
}

void TrajectoryRecorder::on_step(const StepView& v) {
  if (v.sample) record(v.state);
}

void TrajectoryRecorder::on_end(const State& s, bool interrupted) {
  if (interrupted && !tracks_.empty() && tracks_.front().time.back() < s.time) record(s);
}

void TrajectoryRecorder::finish(RunResult& r) { r.trajectories = tracks_; }

}  // namespace stemdem
