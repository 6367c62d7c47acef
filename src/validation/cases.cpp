#include "validation/cases.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "physics/bond.hpp"
#include "physics/step.hpp"
#include "run/modes.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "validation/contact_cases.hpp"
#include "validation/rock_cases.hpp"
#include "validation/static_solve.hpp"

namespace stemdem {

namespace {

constexpr double kPi = std::numbers::pi;

// Geometry of the static and three-point cases: a 1 m stem of 8 cm (the lab specimens of the
// paper are below 10 cm). The vibration cases use a slender 1 m x 1 cm rod, for which
// Euler-Bernoulli frequencies hold (shear and rotary inertia below 0.3%).
constexpr double kLength = 1.0;          // [m]
constexpr double kDiameter = 0.08;       // [m]
constexpr double kSlenderDiameter = 0.01;  // [m]

struct Section {
  double area, inertia, radius;
};
Section section(double diameter) {
  const double r = 0.5 * diameter;
  return {kPi * r * r, kPi * std::pow(r, 4) / 4.0, r};
}

const std::vector<Dof> kAll = {Dof::X, Dof::Y, Dof::Z, Dof::RX, Dof::RY, Dof::RZ};
const std::vector<Dof> kPinned = {Dof::X, Dof::Y, Dof::Z, Dof::RX};  // rx: no free twist
const std::vector<Dof> kRoller = {Dof::Y, Dof::Z};

HistorySpec history(std::vector<double> t, std::vector<double> v) {
  HistorySpec h;
  h.times = std::move(t);
  h.values = std::move(v);
  return h;
}

double relative_error(double model, double reference) {
  return std::abs(model - reference) / std::abs(reference);
}

// Mode shape of an Euler-Bernoulli beam, x in [0, L]. Cantilever: beta L = 1.8751, 4.6941.
double cantilever_beta_l(int mode) { return mode == 1 ? 1.875104068711961 : 4.694091132974175; }
double mode_shape(BeamSupport support, int mode, double x, double length) {
  if (support == BeamSupport::SimplySupported) return std::sin(mode * kPi * x / length);
  const double bl = cantilever_beta_l(mode);
  const double b = bl / length;
  const double sigma = (std::cosh(bl) + std::cos(bl)) / (std::sinh(bl) + std::sin(bl));
  return std::cosh(b * x) - std::cos(b * x) - sigma * (std::sinh(b * x) - std::sin(b * x));
}
double mode_slope(BeamSupport support, int mode, double x, double length) {
  const double h = 1e-6 * length;
  return (mode_shape(support, mode, x + h, length) - mode_shape(support, mode, x - h, length)) /
         (2.0 * h);
}

}  // namespace

ValidationCase make_case(std::string name, double model, double reference, double tolerance,
                         std::string unit, std::string note) {
  ValidationCase c;
  c.name = std::move(name);
  c.model = model;
  c.reference = reference;
  c.rel_error = relative_error(model, reference);
  c.tolerance = tolerance;
  c.passed = std::isfinite(c.rel_error) && c.rel_error <= tolerance;
  c.unit = std::move(unit);
  c.note = std::move(note);
  return c;
}

MaterialSpec validation_wood() {
  MaterialSpec m;
  m.name = "wood";
  m.youngs_modulus = 12e9;
  m.shear_modulus = 12e9 / 16.0;
  m.density = 900.0;
  m.modulus_of_rupture = 50e6;
  m.elastic_limit = 30e6;
  m.alpha_nl = 0.2;
  m.alpha_unld = 1.2;
  m.shear_factor = 0.89;
  return m;
}

StemSpec straight_stem(const std::string& name, double length, double diameter, int segments) {
  StemSpec s;
  s.name = name;
  s.material = "wood";
  s.start = Vec3::Zero();
  s.end = Vec3(length, 0.0, 0.0);
  s.diameter = diameter;
  s.segments = segments;
  return s;
}

ScenarioSpec beam_scenario(const MaterialSpec& material, const StemSpec& stem, double duration) {
  ScenarioSpec spec;
  spec.file = "<validation>";
  spec.name = "validation";
  spec.simulation.duration = duration;
  spec.simulation.gravity = Vec3::Zero();
  spec.materials.push_back(material);
  spec.stems.push_back(stem);
  return spec;
}

NodeSelectorSpec node_of(const std::string& stem, int node) {
  NodeSelectorSpec s;
  s.stem = stem;
  s.node = node;
  return s;
}

SupportSpec fixed_dofs(const std::string& stem, int node, std::vector<Dof> fixed) {
  SupportSpec s;
  s.node = node_of(stem, node);
  s.fixed = std::move(fixed);
  return s;
}

double period_from_zero_crossings(const std::vector<double>& t, const std::vector<double>& x,
                                  double threshold) {
  std::vector<double> crossings;
  int side = 0;  // sign of the last excursion past the threshold
  double last_crossing = -1.0;
  for (std::size_t k = 1; k < x.size(); ++k) {
    if ((x[k - 1] < 0.0) != (x[k] < 0.0)) {
      const double w = x[k - 1] / (x[k - 1] - x[k]);
      last_crossing = t[k - 1] + w * (t[k] - t[k - 1]);
    }
    const int now = x[k] > threshold ? 1 : (x[k] < -threshold ? -1 : 0);
    if (now != 0 && now != side) {
      if (side != 0) crossings.push_back(last_crossing);
      side = now;
    }
  }
  if (crossings.size() < 3) return std::numeric_limits<double>::quiet_NaN();
  return 2.0 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
}

// ----------------------------------------------------------------------------------------------
// Static deflections by dynamic relaxation, and by the static solver.

namespace {

// The load is ramped over 0.05 s (two periods of the slowest mode) so that no dynamic overshoot
// takes a bond past its elastic limit: the static answer must be the elastic one.
double relaxed_deflection(ScenarioSpec spec, NodeIndex node, double force) {
  spec.simulation.local_damping = 0.7;
  spec.simulation.time_step_safety = 0.5;  // a static answer needs stability, not accuracy
  for (LoadSpec& load : spec.loads) load.ramp = history({0.0, 0.05}, {0.0, 1.0});
  CompiledScenario sc = compile(spec);
  State s = sc.initial_state;
  const RelaxationResult r = relax_to_static(sc.model, s, std::abs(force), kLength, 1e-7, 20000000);
  if (!r.converged)
    throw SimulationError(fmt::format("static relaxation did not converge (residual {:.3g})", r.residual));
  return -(s.position[node] - sc.model.node_initial_position[node]).z();
}

// The deflection of `node` under the constant loads solved by the static solver (run/equilibrium.hpp):
// one equilibrium at t = 0 and one at the end of the scenario (a single history row).
double static_deflection(ScenarioSpec spec, NodeIndex node) {
  spec.simulation.solver = SolverKind::Static;
  spec.output.history_interval = spec.simulation.duration;
  const CompiledScenario sc = compile(spec);
  const RunResult r = run(sc);
  return -(r.final_state.position[node] - sc.model.node_initial_position[node]).z();
}

ScenarioSpec cantilever_spec(int segments, double shear_modulus, double force) {
  MaterialSpec mat = validation_wood();
  mat.shear_modulus = shear_modulus;
  ScenarioSpec spec = beam_scenario(mat, straight_stem("beam", kLength, kDiameter, segments), 1.0);
  spec.supports.push_back(fixed_dofs("beam", 0, kAll));
  LoadSpec load;
  load.node = node_of("beam", -1);
  load.force = Vec3(0.0, 0.0, -force);
  spec.loads.push_back(load);
  return spec;
}

ScenarioSpec simply_supported_spec(int segments, double force) {
  if (segments % 2) throw std::invalid_argument("an even number of segments puts a node at mid-span");
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("beam", kLength, kDiameter, segments), 1.0);
  spec.supports.push_back(fixed_dofs("beam", 0, kPinned));
  spec.supports.push_back(fixed_dofs("beam", segments, kRoller));
  LoadSpec load;
  load.node = node_of("beam", segments / 2);
  load.force = Vec3(0.0, 0.0, -force);
  spec.loads.push_back(load);
  return spec;
}

}  // namespace

double cantilever_tip_deflection(int segments, double shear_modulus, double force) {
  return relaxed_deflection(cantilever_spec(segments, shear_modulus, force), segments, force);
}

double simply_supported_deflection(int segments, double force) {
  return relaxed_deflection(simply_supported_spec(segments, force), segments / 2, force);
}

double static_cantilever_tip_deflection(int segments, double force) {
  return static_deflection(cantilever_spec(segments, *validation_wood().shear_modulus, force), segments);
}

double static_simply_supported_deflection(int segments, double force) {
  return static_deflection(simply_supported_spec(segments, force), segments / 2);
}

// ----------------------------------------------------------------------------------------------
// Free vibrations.

double bending_frequency_theory(BeamSupport support, int mode) {
  const MaterialSpec m = validation_wood();
  const Section sec = section(kSlenderDiameter);
  const double lambda = support == BeamSupport::SimplySupported ? mode * kPi : cantilever_beta_l(mode);
  return lambda * lambda / (2.0 * kPi * kLength * kLength) *
         std::sqrt(m.youngs_modulus * sec.inertia / (m.density * sec.area));
}

namespace {

// Runs a free vibration started with the velocity field (v_z, w_y) or v_x of a mode and returns
// the measured period of the modal coordinate.
double measured_period(ScenarioSpec spec, const std::function<double(double)>& shape,
                       const std::function<double(double)>& slope, bool axial,
                       double expected_period) {
  const int n = *spec.stems[0].segments;
  const double v0 = 1e-3;  // [m/s]: small, linear
  for (int k = 0; k <= n; ++k) {
    const double x = kLength * k / n;
    InitialVelocitySpec iv;
    iv.stem = "beam";
    iv.node = node_of("beam", k);
    if (axial) {
      iv.velocity = Vec3(v0 * shape(x), 0.0, 0.0);
    } else {
      iv.velocity = Vec3(0.0, 0.0, v0 * shape(x));
      iv.angular_velocity = Vec3(0.0, -v0 * slope(x), 0.0);  // rotation about -y lifts +x
    }
    spec.initial_velocities.push_back(iv);
  }
  spec.simulation.duration = 3.2 * expected_period;
  CompiledScenario sc = compile(spec);
  const Model& m = sc.model;
  State s = sc.initial_state;
  std::vector<double> weight(static_cast<std::size_t>(m.node_count()));
  for (int k = 0; k < m.node_count(); ++k)
    weight[k] = m.node_mass[k] * shape(m.node_initial_position[k].x());
  std::vector<double> t, q;
  t.reserve(static_cast<std::size_t>(sc.step_count));
  q.reserve(static_cast<std::size_t>(sc.step_count));
  const int axis = axial ? 0 : 2;
  // The modal coordinate is the velocity projection: it starts at its maximum, so the first
  // crossing is a quarter period in.
  while (s.step < sc.step_count) {
    step(m, s);
    double value = 0.0;
    for (int k = 0; k < m.node_count(); ++k) value += weight[k] * s.velocity[k](axis);
    t.push_back(s.time);
    q.push_back(value);
  }
  const double period = period_from_zero_crossings(t, q);
  if (!std::isfinite(period)) throw std::runtime_error("too few zero crossings to measure a period");
  return period;
}

// The slender rod of the frequency cases, clamped at x = 0 or pinned there and on a roller at
// its far end.
ScenarioSpec supported_rod(BeamSupport support, int segments) {
  ScenarioSpec spec = beam_scenario(
      validation_wood(), straight_stem("beam", kLength, kSlenderDiameter, segments), 1.0);
  if (support == BeamSupport::Cantilever) {
    spec.supports.push_back(fixed_dofs("beam", 0, kAll));
  } else {
    spec.supports.push_back(fixed_dofs("beam", 0, kPinned));
    spec.supports.push_back(fixed_dofs("beam", segments, kRoller));
  }
  return spec;
}

}  // namespace

double measured_bending_frequency(BeamSupport support, int mode, int segments) {
  const ScenarioSpec spec = supported_rod(support, segments);
  const double period = measured_period(
      spec, [=](double x) { return mode_shape(support, mode, x, kLength); },
      [=](double x) { return mode_slope(support, mode, x, kLength); }, false,
      1.0 / bending_frequency_theory(support, mode));
  return 1.0 / period;
}

double modal_bending_frequency(BeamSupport support, int mode, int segments) {
  const ScenarioSpec spec = supported_rod(support, segments);
  // Each bending frequency comes twice (both planes of the round rod) below mode 3's.
  const ModalResult r = modal_analysis(compile(spec), 4 * mode);
  int seen = 0;
  for (const Mode& m : r.modes)
    if (m.motion == ModeMotion::BendingVertical && ++seen == mode) return m.frequency;
  throw std::runtime_error("modal_bending_frequency: no such vertical bending mode");
}

double measured_axial_wave_speed(int segments) {
  ScenarioSpec spec = beam_scenario(
      validation_wood(), straight_stem("beam", kLength, kDiameter, segments), 1.0);
  spec.supports.push_back(fixed_dofs("beam", 0, kAll));
  const MaterialSpec m = validation_wood();
  const double c = std::sqrt(m.youngs_modulus / m.density);
  const auto shape = [](double x) { return std::sin(0.5 * kPi * x / kLength); };
  const double period = measured_period(spec, shape, shape, true, 4.0 * kLength / c);
  return 4.0 * kLength / period;
}

// ----------------------------------------------------------------------------------------------
// Three-point bending, node-driven.

ThreePointResult three_point_bending(int segments, double rate) {
  if (segments % 2) throw std::invalid_argument("an even number of segments puts a node at mid-span");
  const MaterialSpec mat = validation_wood();
  ScenarioSpec spec = beam_scenario(mat, straight_stem("beam", kLength, kDiameter, segments), 1.0);
  spec.materials[0].damping.bending = 0.02;
  spec.supports.push_back(fixed_dofs("beam", 0, kPinned));
  spec.supports.push_back(fixed_dofs("beam", segments, kRoller));
  const int mid = segments / 2;
  MotionSpec drive;
  drive.node = node_of("beam", mid);
  drive.dof = Dof::Z;
  const double ramp = 0.02;                    // [s] smooth start of the drive
  const double travel = 0.08;                  // [m] beyond failure for this wood
  const double duration = ramp + travel / rate;
  drive.velocity = history({0.0, ramp}, {0.0, -rate});
  spec.motions.push_back(drive);
  spec.simulation.duration = duration;
  spec.simulation.stop_after_failure = 1e-4;
  ProbeSpec probe;
  probe.node = node_of("beam", mid);
  probe.direction = Vec3(0.0, 0.0, -1.0);
  spec.output.probe = probe;
  spec.output.history_interval = duration / 4000.0;

  const CompiledScenario sc = compile(spec);
  const RunResult run_result = run(sc);
  const State& s = run_result.final_state;

  const Section sec = section(kDiameter);
  const double e = mat.youngs_modulus, g = *mat.shear_modulus;
  const double l = kLength / segments;
  const double m_elast = *mat.elastic_limit * sec.inertia / sec.radius;
  const double m_rupt = mat.modulus_of_rupture * sec.inertia / sec.radius;
  ThreePointResult r;
  r.mid_node = mid;
  r.slope = run_result.elastic_stiffness;
  r.slope_theory = 1.0 / (std::pow(kLength, 3) / (48.0 * e * sec.inertia) +
                          kLength / (4.0 * mat.shear_factor * g * sec.area));
  r.first_yield_load = run_result.first_yield_load;
  r.peak_load = run_result.peak_load;
  r.yield_theory = 4.0 * m_elast / (kLength - l);
  r.peak_theory = 4.0 * m_rupt / (kLength - l);
  r.yield_continuum = 4.0 * m_elast / kLength;
  r.peak_continuum = 4.0 * m_rupt / kLength;
  r.failed_bond = s.failures.empty() ? -1 : s.failures.front().bond_in_stem;
  r.work_in = s.energy.work_in();
  r.plastic_work = s.energy.plastic_work;
  r.energy_balance_error = energy_balance_error(s);
  return r;
}

// ----------------------------------------------------------------------------------------------
// One bond under a cyclic rotation.

namespace {

// The paper's one-dimensional rules 1-5, written independently of trilinear.cpp: each increment
// is split exactly at the envelope.
struct ScalarTrilinear {
  TrilinearParams p;
  double moment = 0.0, envelope = 0.0, plastic = 0.0;
  bool yielded = false, broken = false;

  void apply(double dtheta) {
    if (broken) return;
    const double before = moment;
    const double k = yielded ? p.k_unld : p.k_elast;
    const double energy_before = 0.5 * moment * moment / k;
    double trial = moment + k * dtheta;
    if (std::abs(trial) > envelope) {
      const double sign = trial > 0 ? 1.0 : -1.0;
      const double to_envelope = (sign * envelope - moment) / k;  // rotation that reaches it
      const double rest = dtheta - to_envelope;
      trial = sign * envelope + p.k_nl * rest;
      envelope = std::abs(trial);
      yielded = true;
    }
    moment = trial;
    const double energy_after = 0.5 * moment * moment / (yielded ? p.k_unld : p.k_elast);
    plastic += 0.5 * (before + moment) * dtheta - (energy_after - energy_before);
    if (std::abs(moment) >= p.m_rupt) {
      broken = true;
      moment = 0.0;
    }
  }
};

}  // namespace

CyclicBondResult single_bond_cyclic(double direction) {
  const MaterialSpec mat = validation_wood();
  const double l = 0.05;
  ScenarioSpec spec = beam_scenario(mat, straight_stem("beam", l, kDiameter, 1), 1.0);
  spec.supports.push_back(fixed_dofs("beam", 0, kAll));
  spec.supports.push_back(fixed_dofs("beam", 1, {Dof::X, Dof::Y, Dof::Z, Dof::RX}));
  const Section sec = section(kDiameter);
  const double k_elast = mat.youngs_modulus * sec.inertia / l;
  const double theta_el = *mat.elastic_limit * sec.inertia / sec.radius / k_elast;
  // Angle history (in units of the elastic-limit rotation): past yield (envelope 1.2 M_Elast),
  // unload, reload past the envelope (1.4 M_Elast), reverse past yield (-1.49 M_Elast), then on
  // to failure (M_Rupt = 1.67 M_Elast, near 3.6 theta_el).
  const std::vector<double> turns = {0.0, 2.0, 0.5, 3.0, 0.2, 12.0};
  std::vector<double> times, angles;
  for (std::size_t k = 0; k < turns.size(); ++k) {
    times.push_back(0.01 * static_cast<double>(k));
    angles.push_back(turns[k] * theta_el);
  }
  // The bending axis in the body y-z plane at `direction` from y; body = world for a stem on +x.
  const Vec3 axis(0.0, std::cos(direction), std::sin(direction));
  std::vector<double> ay, az;
  for (double a : angles) {
    ay.push_back(a * axis.y());
    az.push_back(a * axis.z());
  }
  MotionSpec ry, rz;
  ry.node = rz.node = node_of("beam", 1);
  ry.dof = Dof::RY;
  rz.dof = Dof::RZ;
  ry.displacement = history(times, ay);
  rz.displacement = history(times, az);
  spec.motions.push_back(ry);
  spec.motions.push_back(rz);
  spec.simulation.duration = times.back();
  spec.simulation.time_step = 2e-6;

  CompiledScenario sc = compile(spec);
  const Model& m = sc.model;
  State s = sc.initial_state;
  ScalarTrilinear expected;
  expected.p = m.bonds[0].bending;
  expected.envelope = expected.p.m_elast;
  const PiecewiseLinear angle(times, angles);
  CyclicBondResult r;
  r.m_elast = expected.p.m_elast;
  r.m_rupt = expected.p.m_rupt;
  double previous_angle = 0.0, previous_moment = 0.0;
  while (s.step < sc.step_count && !s.bonds[0].bending.broken) {
    step(m, s);
    const double a = angle(s.time);
    expected.apply(a - previous_angle);
    previous_angle = a;
    const BendingState& b = s.bonds[0].bending;
    // The model's moment along the bending axis (it should have no other component).
    const double moment = b.moment.x() * axis.y() + b.moment.y() * axis.z();
    const double off_axis = std::abs(-b.moment.x() * axis.z() + b.moment.y() * axis.y());
    r.max_rel_error = std::max({r.max_rel_error, std::abs(moment - expected.moment) / r.m_rupt,
                                off_axis / r.m_rupt});
    if (b.yielded && r.yield_moment == 0.0) r.yield_moment = std::abs(previous_moment);
    if (moment < -r.m_elast) r.yielded_in_reverse = true;
    if (b.broken) {
      r.broke = true;
      r.failure_moment = std::abs(previous_moment);
      if (!expected.broken) r.max_rel_error = std::max(r.max_rel_error, 1.0);
    }
    previous_moment = moment;
  }
  r.plastic_work = s.bonds[0].bending.plastic_work;
  r.plastic_work_expected = expected.plastic;
  return r;
}

// ----------------------------------------------------------------------------------------------
// Objectivity: a rigid motion of a loaded stem.

double rigid_motion_force_change() {
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("beam", kLength, kDiameter, 10), 1.0);
  spec.supports.push_back(fixed_dofs("beam", 0, kAll));
  LoadSpec load;
  load.node = node_of("beam", -1);
  // Bends in both planes, stretches and twists; the root moment (about 1100 N·m) stays elastic.
  load.force = Vec3(3000.0, 500.0, -1000.0);  // [N]
  load.moment = Vec3(150.0, 0.0, 0.0);        // [N·m]
  spec.loads.push_back(load);
  spec.simulation.local_damping = 0.7;
  spec.simulation.time_step_safety = 0.5;
  CompiledScenario sc = compile(spec);
  const Model& m = sc.model;
  State s = sc.initial_state;
  const RelaxationResult relaxed = relax_to_static(m, s, 3000.0, kLength, 1e-7, 2000000);
  if (!relaxed.converged || !s.failures.empty())
    throw SimulationError("the loaded cantilever of the objectivity case did not settle elastically");

  auto magnitudes = [&](const State& st) {
    std::vector<double> out;
    for (const BondState& b : st.bonds)
      for (double v : {std::abs(b.normal_force), b.shear_force.norm(), std::abs(b.twist_moment),
                       b.bending.moment.norm()})
        out.push_back(v);
    return out;
  };
  const std::vector<double> before = magnitudes(s);
  // 200 increments of a rigid rotation (0.5 rad about a skew axis, i.e. 28.6 degrees in all)
  // and a translation, each applied to positions and orientations, the bond forces re-evaluated
  // as a step would.
  const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
  const Quat increment(Eigen::AngleAxisd(0.5 / 200.0, axis));
  const Vec3 shift(0.002, -0.001, 0.003);
  std::vector<Vec3> force(static_cast<std::size_t>(m.node_count())), torque(force.size());
  for (int k = 0; k < 200; ++k) {
    for (int n = 0; n < m.node_count(); ++n) {
      s.position[n] = increment * s.position[n] + shift;
      s.orientation[n] = (increment * s.orientation[n]).normalized();
    }
    for (int b = 0; b < m.bond_count(); ++b)
      evaluate_bond(m.bonds[b], s.bonds[b], s, force.data(), torque.data(), false, 0.0);
  }
  const std::vector<double> after = magnitudes(s);
  // Each quantity relative to its own magnitude, floored at 1e-3 of the largest of its kind.
  std::array<double, 4> scale{};
  for (std::size_t k = 0; k < before.size(); ++k) scale[k % 4] = std::max(scale[k % 4], before[k]);
  double worst = 0.0;
  for (std::size_t k = 0; k < before.size(); ++k)
    worst = std::max(worst, std::abs(after[k] - before[k]) / std::max(before[k], 1e-3 * scale[k % 4]));
  return worst;
}

// ----------------------------------------------------------------------------------------------
// Energy conservation of an undamped vibration.

double free_vibration_energy_drift(int periods) {
  const int segments = 20;
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("beam", kLength, kDiameter, segments), 1.0);
  spec.supports.push_back(fixed_dofs("beam", 0, kAll));
  for (int k = 0; k <= segments; ++k) {
    const double x = kLength * k / segments;
    InitialVelocitySpec iv;
    iv.stem = "beam";
    iv.node = node_of("beam", k);
    // Mostly the first mode, with some of the second so that more than one mode takes part.
    iv.velocity = Vec3(0.0, 0.0, 0.1 * mode_shape(BeamSupport::Cantilever, 1, x, kLength) +
                                     0.03 * mode_shape(BeamSupport::Cantilever, 2, x, kLength));
    spec.initial_velocities.push_back(iv);
  }
  // First-mode period of the 8 cm beam, Euler-Bernoulli.
  const Section sec = section(kDiameter);
  const MaterialSpec mat = validation_wood();
  const double f1 = std::pow(cantilever_beta_l(1), 2) / (2.0 * kPi * kLength * kLength) *
                    std::sqrt(mat.youngs_modulus * sec.inertia / (mat.density * sec.area));
  spec.simulation.duration = periods / f1;
  CompiledScenario sc = compile(spec);
  State s = sc.initial_state;
  const double e0 = s.energy.stored();
  double worst = 0.0;
  while (s.step < sc.step_count) {
    step(sc.model, s);
    worst = std::max(worst, std::abs(s.energy.stored() - e0) / e0);
  }
  return worst;
}

// ----------------------------------------------------------------------------------------------
// The suite.

std::vector<std::string> validation_case_groups() {
  std::vector<std::string> groups = {"cantilever", "simply_supported", "frequencies", "axial_wave",
                                     "three_point", "cyclic_bond", "objectivity", "energy"};
  for (const std::string& g : contact_validation_groups()) groups.push_back(g);
  for (const std::string& g : rock_validation_groups()) groups.push_back(g);
  groups.push_back("modes");  // last: the earlier groups keep their place in the table
  groups.push_back("static_solver");
  return groups;
}

std::vector<ValidationCase> run_validation_group(const std::string& group) {
  std::vector<ValidationCase> out;
  const MaterialSpec mat = validation_wood();
  const Section sec = section(kDiameter);
  const double e = mat.youngs_modulus, g = *mat.shear_modulus, kappa = mat.shear_factor;
  // [N] small enough that the deflection is linear (tip rotation 1e-3 rad, the geometric
  // nonlinearity of the co-rotational chain then stays near 1e-6) and far below yield.
  const double force = 50.0;
  const double bending_cantilever = force * std::pow(kLength, 3) / (3.0 * e * sec.inertia);
  const double shear_cantilever = force * kLength / (kappa * g * sec.area);
  if (group == "cantilever") {
    const double stiff_g = 50.0 * e;
    out.push_back(make_case("cantilever tip deflection, Euler-Bernoulli (G = 50 E), 20 segments",
                            cantilever_tip_deflection(20, stiff_g, force),
                            bending_cantilever + force * kLength / (kappa * stiff_g * sec.area),
                            0.01, "m", "F L^3/(3EI) (+ FL/(kGA), 3e-5 of it)"));
    out.push_back(make_case("cantilever tip deflection, Timoshenko (wood G), 20 segments",
                            cantilever_tip_deflection(20, g, force),
                            bending_cantilever + shear_cantilever, 0.01, "m",
                            "F L^3/(3EI) + F L/(kappa G A)"));
    // Convergence: the error of the discrete chain falls as 1/n^2.
    std::vector<double> n_list = {5, 10, 20, 40, 80}, errors;
    for (double n : n_list)
      errors.push_back(relative_error(cantilever_tip_deflection(static_cast<int>(n), g, force),
                                      bending_cantilever + shear_cantilever));
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < n_list.size(); ++k) {
      const double x = std::log(n_list[k]), y = std::log(errors[k]);
      sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    const double count = static_cast<double>(n_list.size());
    const double order = -(count * sxy - sx * sy) / (count * sxx - sx * sx);
    ValidationCase c = make_case("cantilever convergence order over 5..80 segments", order, 2.0,
                                 0.1, "-", fmt::format("log-log slope of the error; errors {:.2e} "
                                 "{:.2e} {:.2e} {:.2e} {:.2e}", errors[0], errors[1], errors[2],
                                 errors[3], errors[4]));
    out.push_back(c);
  } else if (group == "static_solver") {
    // The static solver against the exact solution of the discrete chain (statically
    // determinate): bond k (midpoint x_k = (k + 1/2) l) carries the moment M_k, turns by
    // M_k l / (E I) and slips by S_k / k_s, k_s = kappa G A / l; by virtual work the deflection
    // under the load is sum a_k M_k l/(E I) + sum b_k S_k / k_s with a_k, b_k the moment and shear
    // of a unit load there. Cantilever (n bonds): M_k = F (L - x_k), sum (L - x_k)^2 =
    // l^2 (n^3/3 - n/12), so delta = F L^3/(3EI) (1 - 1/(4 n^2)) + F L/(kappa G A). Simply
    // supported, central load (m = n/2 bonds a side): M_k = F x_k / 2, delta =
    // F L^3/(48EI) (1 - 1/n^2) + F L/(4 kappa G A). The geometric nonlinearity of the co-rotational
    // chain at 50 N is ~1e-6 (the rotations are ~1e-3 rad).
    const int n = 20;
    const double nn = static_cast<double>(n);
    out.push_back(make_case(
        "static solver: cantilever tip deflection, 20 segments", static_cantilever_tip_deflection(n, force),
        bending_cantilever * (1.0 - 1.0 / (4.0 * nn * nn)) + shear_cantilever, 1e-5, "m",
        "discrete chain: F L^3/(3EI) (1 - 1/(4n^2)) + F L/(kappa G A)"));
    out.push_back(make_case(
        "static solver: simply supported mid-span deflection, 20 segments",
        static_simply_supported_deflection(n, force),
        force * std::pow(kLength, 3) / (48.0 * e * sec.inertia) * (1.0 - 1.0 / (nn * nn)) +
            force * kLength / (4.0 * kappa * g * sec.area),
        1e-5, "m", "discrete chain: F L^3/(48EI) (1 - 1/n^2) + F L/(4 kappa G A)"));
  } else if (group == "simply_supported") {
    out.push_back(make_case("simply supported mid-span deflection, central load, 20 segments",
                            simply_supported_deflection(20, force),
                            force * std::pow(kLength, 3) / (48.0 * e * sec.inertia) +
                                force * kLength / (4.0 * kappa * g * sec.area),
                            0.01, "m", "F L^3/(48EI) + F L/(4 kappa G A)"));
  } else if (group == "frequencies") {
    for (BeamSupport support : {BeamSupport::Cantilever, BeamSupport::SimplySupported})
      for (int mode : {1, 2})
        out.push_back(make_case(
            fmt::format("{} bending frequency, mode {}, 20 segments",
                        name_of(kBeamSupportNames, support), mode),
            measured_bending_frequency(support, mode, 20), bending_frequency_theory(support, mode),
            0.02, "Hz", "lambda^2/(2 pi L^2) sqrt(EI/(rho A)), slender rod L/D = 100"));
  } else if (group == "modes") {
    // Modal analysis (stemdem modes). Against Euler-Bernoulli at 40 segments: the chain's error
    // falls as 1/N^2 (-1.4e-3 at 20, -5.6e-4 at 40 segments for the cantilever's mode 1) towards
    // Timoshenko's beam, 3e-4 (mode 1) to 2e-3 (mode 2) below Euler-Bernoulli for L/D = 100:
    // 1 % holds both with room.
    for (BeamSupport support : {BeamSupport::Cantilever, BeamSupport::SimplySupported})
      for (int mode : {1, 2})
        out.push_back(make_case(
            fmt::format("{} modal frequency, mode {}, 40 segments", name_of(kBeamSupportNames, support),
                        mode),
            modal_bending_frequency(support, mode, 40), bending_frequency_theory(support, mode), 0.01,
            "Hz", "K phi = omega^2 M phi vs lambda^2/(2 pi L^2) sqrt(EI/(rho A)), L/D = 100"));
    // Against the dynamic solver's free vibration of the same 20-segment chain (the `frequencies`
    // cases' measurement): the same discrete system, so only the measurement's error remains
    // (zero crossings interpolated linearly over about 3 periods, and the time step's O((omega dt)^2),
    // both far below 1e-6 for these slow modes; measured 3e-8).
    for (BeamSupport support : {BeamSupport::Cantilever, BeamSupport::SimplySupported})
      out.push_back(make_case(
          fmt::format("{} modal frequency, mode 1, vs free vibration, 20 segments",
                      name_of(kBeamSupportNames, support)),
          modal_bending_frequency(support, 1, 20), measured_bending_frequency(support, 1, 20), 1e-6,
          "Hz", "modal analysis vs zero crossings of the dynamic run's modal coordinate"));
  } else if (group == "axial_wave") {
    out.push_back(make_case("axial wave speed, fixed-free bar, 20 segments",
                            measured_axial_wave_speed(20), std::sqrt(e / mat.density), 0.02, "m/s",
                            "sqrt(E/rho) = 4 L f1"));
  } else if (group == "three_point") {
    std::vector<ThreePointResult> runs;
    for (int n : {10, 20, 40}) {
      const ThreePointResult r = three_point_bending(n, 0.02);
      runs.push_back(r);
      const std::string tag = fmt::format("{} segments", n);
      if (n == 20) {
        out.push_back(make_case("three-point elastic slope, " + tag, r.slope, r.slope_theory, 0.01,
                                "N/m", "48EI/L^3 with the shear term"));
        out.push_back(make_case("three-point energy balance, " + tag, r.energy_balance_error, 0.0,
                                0.01, "-", "|work in - (stored + dissipated)| / work in"));
        out.back().rel_error = r.energy_balance_error;
        out.back().passed = r.energy_balance_error <= 0.01;
        const bool beside = r.failed_bond == r.mid_node - 1 || r.failed_bond == r.mid_node;
        ValidationCase c = make_case("three-point failure beside the load, " + tag,
                                     r.failed_bond, r.mid_node - (r.failed_bond < r.mid_node ? 1 : 0),
                                     0.0, "bond", "first bond to break is next to the loaded node");
        c.passed = beside;
        out.push_back(c);
      }
      out.push_back(make_case("three-point force at first yield, " + tag, r.first_yield_load,
                              r.yield_theory, 0.005, "N", fmt::format("4 M_Elast/(L - l); continuum "
                              "4 M_Elast/L = {:.1f} N", r.yield_continuum)));
      out.push_back(make_case("three-point peak force, " + tag, r.peak_load, r.peak_theory, 0.005,
                              "N", fmt::format("4 M_Rupt/(L - l); continuum 4 M_Rupt/L = {:.1f} N",
                                               r.peak_continuum)));
    }
    // Towards the continuum: the gap to 4M/L is l/(L - l) = 1/(n - 1), so from 10 to 40 segments
    // it shrinks by 9/39.
    const auto gap = [](double model, double continuum) { return model / continuum - 1.0; };
    out.push_back(make_case("three-point yield force approaches 4 M_Elast/L (gap 40 vs 10 segments)",
                            gap(runs[2].first_yield_load, runs[2].yield_continuum) /
                                gap(runs[0].first_yield_load, runs[0].yield_continuum),
                            9.0 / 39.0, 0.05, "-", "ratio of the gaps to the continuum value"));
    out.push_back(make_case("three-point peak force approaches 4 M_Rupt/L (gap 40 vs 10 segments)",
                            gap(runs[2].peak_load, runs[2].peak_continuum) /
                                gap(runs[0].peak_load, runs[0].peak_continuum),
                            9.0 / 39.0, 0.05, "-", "ratio of the gaps to the continuum value"));
  } else if (group == "cyclic_bond") {
    const CyclicBondResult r = single_bond_cyclic(0.0);
    ValidationCase c = make_case("single bond cyclic rotation, moment history", r.max_rel_error,
                                 0.0, 1e-9, "-", "max |M - exact piecewise-linear| / M_Rupt");
    c.rel_error = r.max_rel_error;
    c.passed = r.max_rel_error <= 1e-9 && r.broke && r.yielded_in_reverse;
    out.push_back(c);
    out.push_back(make_case("single bond plastic work", r.plastic_work, r.plastic_work_expected,
                            1e-6, "J", "integral of M dtheta minus stored energy"));
    for (double deg : {0.0, 30.0, 45.0, 72.0, 90.0, 200.0}) {
      const CyclicBondResult d = single_bond_cyclic(deg * kPi / 180.0);
      out.push_back(make_case(fmt::format("yield moment, bending direction {} deg", deg),
                              d.yield_moment, d.m_elast, 1e-3, "N*m",
                              "|M| at the first yield = M_Elast (within one step)"));
      out.push_back(make_case(fmt::format("failure moment, bending direction {} deg", deg),
                              d.failure_moment, d.m_rupt, 1e-3, "N*m",
                              "|M| just before failure = M_Rupt (within one step)"));
    }
  } else if (group == "objectivity") {
    const double change = rigid_motion_force_change();
    // Round-off bound: the stretch u = |d| - l0 is 1e-5 of l0, so 200 increments of rounded
    // positions leave about 1e-10 relative on the normal force.
    ValidationCase c = make_case("rigid rotation + translation of a loaded stem", change, 0.0, 1e-8,
                                 "-", "largest relative change of a bond force magnitude");
    c.rel_error = change;
    c.passed = change <= 1e-8;
    out.push_back(c);
  } else if (group == "energy") {
    const double drift = free_vibration_energy_drift(100);
    ValidationCase c = make_case("undamped vibration, energy over 100 periods", drift, 0.0, 0.005,
                                 "-", "max |E - E0| / E0, E = kinetic + elastic");
    c.rel_error = drift;
    c.passed = drift <= 0.005;
    out.push_back(c);
  } else {
    const std::vector<std::string> rocks = rock_validation_groups();
    if (std::find(rocks.begin(), rocks.end(), group) != rocks.end()) return rock_validation_group(group);
    return contact_validation_group(group);
  }
  return out;
}

std::vector<ValidationCase> run_validation_suite(
    const std::function<void(const ValidationCase&)>& on_case) {
  std::vector<ValidationCase> all;
  for (const std::string& group : validation_case_groups())
    for (ValidationCase& c : run_validation_group(group)) {
      if (on_case) on_case(c);
      all.push_back(std::move(c));
    }
  return all;
}

}  // namespace stemdem
