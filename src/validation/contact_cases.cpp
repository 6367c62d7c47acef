#include "validation/contact_cases.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "physics/step.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kSphereRadius = 0.05;     // [m]
constexpr double kSteelDensity = 7850.0;   // [kg/m^3]
constexpr double kHertzModulus = 2e9;      // [Pa] E*

double sphere_mass() { return kSteelDensity * 4.0 / 3.0 * kPi * std::pow(kSphereRadius, 3); }

BodySpec sphere(const std::string& name, const Vec3& at, const Vec3& velocity) {
  BodySpec b;
  b.name = name;
  b.shape = BodyShapeSpec::Sphere;
  b.material = "steel";
  b.position = at;
  b.radius = kSphereRadius;
  b.density = kSteelDensity;
  b.motion = BodyMotionSpec::Free;
  b.velocity = velocity;
  return b;
}

BodySpec ground() {
  BodySpec b;
  b.name = "ground";
  b.shape = BodyShapeSpec::Plane;
  b.material = "ground";
  b.normal = Vec3::UnitZ();
  return b;
}

ContactLawSpec law(const std::string& a, const std::string& b, NormalLawSpec kind) {
  ContactLawSpec l;
  l.material_a = a;
  l.material_b = b;
  l.law = kind;
  return l;
}

// A scenario with no stems is not allowed; the body tests carry a tiny far-away stem that touches
// nothing (its material has no contact law).
ScenarioSpec bodies_only(double duration) {
  StemSpec stem = straight_stem("idle", 0.1, 0.01, 1);
  stem.start = Vec3(100.0, 100.0, 100.0);
  stem.end = Vec3(100.1, 100.0, 100.0);
  ScenarioSpec spec = beam_scenario(validation_wood(), stem, duration);
  spec.supports.push_back(fixed_dofs("idle", 0, {Dof::X, Dof::Y, Dof::Z, Dof::RX, Dof::RY, Dof::RZ}));
  return spec;
}

// Steps until the bodies separate, measuring the contact by the overlap `gap(state)` (> 0 in
// contact), with its start and end interpolated between steps.
template <class Gap>
ImpactMeasure measure_impact(const CompiledScenario& sc, Gap gap, int body_for_force) {
  State s = sc.initial_state;
  ImpactMeasure out;
  double previous = gap(s), start = -1.0, end = -1.0, previous_time = 0.0;
  while (s.step < sc.step_count && end < 0.0) {
    step(sc.model, s);
    const double g = gap(s);
    if (previous <= 0.0 && g > 0.0 && start < 0.0)
      start = previous_time + (s.time - previous_time) * (-previous) / (g - previous);
    if (previous > 0.0 && g <= 0.0 && start >= 0.0)
      end = previous_time + (s.time - previous_time) * previous / (previous - g);
    out.peak_force = std::max(out.peak_force,
                              s.body_contact_force[static_cast<std::size_t>(body_for_force)].norm());
    previous = g;
    previous_time = s.time;
  }
  if (start < 0.0 || end < 0.0) throw SimulationError("the impact did not start and end within the run");
  // Let the bodies fly apart a little, then read the velocities.
  for (int k = 0; k < 20; ++k) step(sc.model, s);
  out.duration = end - start;
  const Vec3 v_in = sc.initial_state.body_velocity[static_cast<std::size_t>(body_for_force)];
  const Vec3 v_out = s.body_velocity[static_cast<std::size_t>(body_for_force)];
  out.rebound_ratio = v_out.norm() / v_in.norm();
  Vec3 p0 = Vec3::Zero(), p1 = Vec3::Zero();
  for (std::size_t b = 0; b < sc.model.bodies.size(); ++b) {
    if (!sc.model.bodies[b].free) continue;
    p0 += sc.model.bodies[b].mass * sc.initial_state.body_velocity[b];
    p1 += sc.model.bodies[b].mass * s.body_velocity[b];
  }
  out.momentum_error = p0.norm() > 0 ? (p1 - p0).norm() / (sc.model.bodies[0].mass * v_in.norm()) : 0.0;
  const double e0 = sc.initial_state.energy.kinetic_bodies;
  out.energy_error = std::abs(s.energy.kinetic_bodies - e0) / e0;
  return out;
}

// Hertz: delta_max = (5 m* v^2 / (4 k_h))^(2/5), k_h = 4/3 E* sqrt(R*); F_max = k_h delta^(3/2);
// t_c = 2 I delta_max / v with I = int_0^1 (1 - x^(5/2))^(-1/2) dx = sqrt(pi) G(1.4)/G(0.9).
double hertz_delta(double m, double r, double v) {
  const double k = 4.0 / 3.0 * kHertzModulus * std::sqrt(r);
  return std::pow(5.0 * m * v * v / (4.0 * k), 0.4);
}
double hertz_time(double m, double r, double v) {
  const double integral = std::sqrt(kPi) * std::tgamma(1.4) / std::tgamma(0.9);
  return 2.0 * integral * hertz_delta(m, r, v) / v;
}
double hertz_force(double m, double r, double v) {
  return 4.0 / 3.0 * kHertzModulus * std::sqrt(r) * std::pow(hertz_delta(m, r, v), 1.5);
}

}  // namespace

double hertz_duration_theory_plane() { return hertz_time(sphere_mass(), kSphereRadius, 1.0); }
double hertz_peak_force_theory_plane() { return hertz_force(sphere_mass(), kSphereRadius, 1.0); }
double hertz_duration_theory_spheres() { return hertz_time(0.5 * sphere_mass(), 0.5 * kSphereRadius, 1.0); }
double hertz_peak_force_theory_spheres() { return hertz_force(0.5 * sphere_mass(), 0.5 * kSphereRadius, 1.0); }

ImpactMeasure hertz_sphere_on_plane() {
  ScenarioSpec spec = bodies_only(0.02);
  spec.bodies.push_back(sphere("ball", Vec3(0.0, 0.0, kSphereRadius + 1e-4), Vec3(0.0, 0.0, -1.0)));
  spec.bodies.push_back(ground());
  ContactLawSpec hertz = law("steel", "ground", NormalLawSpec::Hertz);
  hertz.effective_modulus = kHertzModulus;
  spec.contact_laws.push_back(hertz);
  const CompiledScenario sc = compile(spec);
  return measure_impact(sc, [](const State& s) { return kSphereRadius - s.body_position[0].z(); }, 0);
}

ImpactMeasure hertz_sphere_on_sphere() {
  ScenarioSpec spec = bodies_only(0.02);
  spec.bodies.push_back(sphere("a", Vec3(-kSphereRadius - 5e-5, 0.0, 0.0), Vec3(0.5, 0.0, 0.0)));
  spec.bodies.push_back(sphere("b", Vec3(kSphereRadius + 5e-5, 0.0, 0.0), Vec3(-0.5, 0.0, 0.0)));
  ContactLawSpec hertz = law("steel", "steel", NormalLawSpec::Hertz);
  hertz.effective_modulus = kHertzModulus;
  spec.contact_laws.push_back(hertz);
  const CompiledScenario sc = compile(spec);
  return measure_impact(
      sc, [](const State& s) { return 2.0 * kSphereRadius - (s.body_position[1] - s.body_position[0]).norm(); }, 0);
}

ImpactMeasure linear_restitution(double e) {
  ScenarioSpec spec = bodies_only(0.05);
  spec.bodies.push_back(sphere("ball", Vec3(0.0, 0.0, kSphereRadius + 1e-4), Vec3(0.0, 0.0, -1.0)));
  spec.bodies.push_back(ground());
  ContactLawSpec linear = law("steel", "ground", NormalLawSpec::Linear);
  linear.stiffness = 1e7;
  linear.restitution = e;
  spec.contact_laws.push_back(linear);
  const CompiledScenario sc = compile(spec);
  return measure_impact(sc, [](const State& s) { return kSphereRadius - s.body_position[0].z(); }, 0);
}

HeavyImpactResult heavy_impactor_on_stem() {
  const MaterialSpec mat = validation_wood();
  const int segments = 20;
  const double length = 1.0, diameter = 0.08;
  ScenarioSpec spec = beam_scenario(mat, straight_stem("stem", length, diameter, segments), 0.05);
  spec.supports = {fixed_dofs("stem", 0, {Dof::X, Dof::Y, Dof::Z, Dof::RX}),  // pinned
                   fixed_dofs("stem", segments, {Dof::Y, Dof::Z})};         // roller
  const double r = 0.5 * diameter;
  const double stem_mass = mat.density * kPi * r * r * length;
  const double mass = 12.0 * stem_mass;  // "at least ten times the stem's mass"
  const double v = 0.5;                  // [m/s]
  BodySpec impactor = sphere("impactor", Vec3(0.5 * length, 0.0, r + kSphereRadius + 1e-5),
                             Vec3(0.0, 0.0, -v));
  impactor.density.reset();
  impactor.mass = mass;
  spec.bodies.push_back(impactor);
  // Contact much stiffer than the beam, so the beam's spring is what the impactor feels.
  const double inertia = kPi * std::pow(r, 4) / 4.0, area = kPi * r * r;
  const double k_beam = 1.0 / (std::pow(length, 3) / (48.0 * mat.youngs_modulus * inertia) +
                               length / (4.0 * mat.shear_factor * *mat.shear_modulus * area));
  ContactLawSpec contact = law("steel", "wood", NormalLawSpec::Linear);
  contact.stiffness = 200.0 * k_beam;
  spec.contact_laws.push_back(contact);
  ProbeSpec probe;
  probe.node = node_of("stem", segments / 2);
  spec.output.probe = probe;
  const CompiledScenario sc = compile(spec);
  State s = sc.initial_state;
  HeavyImpactResult out;
  out.impactor_mass = mass;
  out.stem_mass = stem_mass;
  out.deflection_theory = v * std::sqrt(mass / k_beam);
  out.duration_theory = kPi * std::sqrt(mass / k_beam);
  double first = -1.0, last = -1.0;
  while (s.step < sc.step_count) {
    step(sc.model, s);
    out.peak_deflection = std::max(out.peak_deflection, probe_deflection(sc, s));
    if (s.body_contact_force[0].norm() > 0.0) {
      if (first < 0.0) first = s.time;
      last = s.time;
    }
    if (first >= 0.0 && s.time > last + 0.01) break;  // separated for good
  }
  out.duration = last - first;
  return out;
}

PressResult press_three_point() {
  const MaterialSpec mat = validation_wood();
  const double length = 1.2, span = 1.0, diameter = 0.08, r = 0.5 * diameter;
  const double support_radius = 0.02;
  const int segments = 24;
  ScenarioSpec spec = beam_scenario(mat, straight_stem("stem", length, diameter, segments), 0.25);
  spec.simulation.gravity = Vec3(0.0, 0.0, -9.81);
  spec.materials[0].damping.bending = 0.05;
  auto cylinder = [&](const std::string& name, double x, double z) {
    BodySpec b;
    b.name = name;
    b.shape = BodyShapeSpec::Cylinder;
    b.material = "steel";
    b.position = Vec3(x, 0.0, z);
    b.radius = support_radius;
    b.axis = Vec3::UnitY();
    b.length = 0.2;
    return b;
  };
  const double x0 = 0.5 * (length - span);
  spec.bodies.push_back(cylinder("support_left", x0, -(r + support_radius)));
  spec.bodies.push_back(cylinder("support_right", x0 + span, -(r + support_radius)));
  BodySpec nose = cylinder("nose", 0.5 * length, r + support_radius);
  nose.motion = BodyMotionSpec::Prescribed;
  HistorySpec down;
  down.times = {0.0, 0.02};
  down.values = {0.0, -0.02};  // [m/s] 20 mm/s after a 20 ms ramp
  nose.velocity_z = down;
  spec.bodies.push_back(nose);
  const double k_contact = 2e8;  // [N/m] stiff: indentation a few % of the deflection
  ContactLawSpec contact = law("steel", "wood", NormalLawSpec::Linear);
  contact.stiffness = k_contact;
  contact.restitution = 0.5;
  // Frictionless, as the rollers of a test rig: friction at the supports acts on the bottom
  // fibres, r below the axis, and restrains the bending (6% stiffer with mu = 0.5 here).
  contact.friction = 0.0;
  spec.contact_laws.push_back(contact);
  ProbeSpec probe;
  probe.body = "nose";
  probe.direction = Vec3(0.0, 0.0, -1.0);
  spec.output.probe = probe;
  spec.output.history_interval = 1e-4;
  const CompiledScenario sc = compile(spec);
  const RunResult run_result = run(sc);
  const double inertia = kPi * std::pow(r, 4) / 4.0, area = kPi * r * r;
  PressResult out;
  out.slope = run_result.elastic_stiffness;
  // Beam, nose indentation F/k_c, and the two supports each sinking (F/2)/k_c.
  out.slope_theory = 1.0 / (std::pow(span, 3) / (48.0 * mat.youngs_modulus * inertia) +
                            span / (4.0 * mat.shear_factor * *mat.shear_modulus * area) +
                            1.0 / k_contact + 0.5 / k_contact);
  return out;
}

std::vector<std::string> contact_validation_groups() {
  return {"hertz", "restitution", "heavy_impactor", "press"};
}

std::vector<ValidationCase> contact_validation_group(const std::string& group) {
  std::vector<ValidationCase> out;
  if (group == "hertz") {
    const ImpactMeasure plane = hertz_sphere_on_plane();
    out.push_back(make_case("Hertz sphere on plane: contact duration", plane.duration,
                            hertz_duration_theory_plane(), 0.02, "s", "2.943 delta_max / v"));
    out.push_back(make_case("Hertz sphere on plane: peak force", plane.peak_force,
                            hertz_peak_force_theory_plane(), 0.02, "N", "4/3 E* sqrt(R) delta_max^1.5"));
    const ImpactMeasure pair = hertz_sphere_on_sphere();
    out.push_back(make_case("Hertz sphere on sphere: contact duration", pair.duration,
                            hertz_duration_theory_spheres(), 0.02, "s", "m* = m/2, R* = R/2"));
    out.push_back(make_case("Hertz sphere on sphere: peak force", pair.peak_force,
                            hertz_peak_force_theory_spheres(), 0.02, "N", "m* = m/2, R* = R/2"));
    ValidationCase momentum = make_case("free collision: momentum conserved", pair.momentum_error,
                                        0.0, 1e-9, "-", "|P_end - P_0| / (m v)");
    momentum.rel_error = pair.momentum_error;
    momentum.passed = pair.momentum_error <= 1e-9;
    out.push_back(momentum);
    ValidationCase energy = make_case("elastic collision: kinetic energy conserved", pair.energy_error,
                                      0.0, 1e-3, "-", "|E_end - E_0| / E_0");
    energy.rel_error = pair.energy_error;
    energy.passed = pair.energy_error <= 1e-3;
    out.push_back(energy);
  } else if (group == "restitution") {
    for (double e : {0.3, 0.6, 0.9}) {
      const ImpactMeasure m = linear_restitution(e);
      out.push_back(make_case(fmt::format("linear law restitution e = {}", e), m.rebound_ratio, e,
                              0.01, "-", "rebound / impact speed"));
    }
  } else if (group == "heavy_impactor") {
    const HeavyImpactResult r = heavy_impactor_on_stem();
    out.push_back(make_case(fmt::format("heavy impactor ({:.0f} kg, {:.0f}x the stem): peak deflection",
                                        r.impactor_mass, r.impactor_mass / r.stem_mass),
                            r.peak_deflection, r.deflection_theory, 0.05, "m", "v sqrt(m/k), k = 48EI/L^3 with shear"));
    out.push_back(make_case("heavy impactor: contact duration", r.duration, r.duration_theory, 0.05,
                            "s", "pi sqrt(m/k)"));
  } else if (group == "press") {
    const PressResult r = press_three_point();
    out.push_back(make_case("press three-point test (cylinders): elastic slope", r.slope,
                            r.slope_theory, 0.02, "N/m",
                            "48EI/L^3 with shear, in series with nose and support indentation"));
    const ThreePointResult nodes = three_point_bending(20, 0.02);
    out.push_back(make_case("press against node-driven three-point test: elastic slope", r.slope,
                            nodes.slope, 0.02, "N/m", "same stem; stiff contacts"));
  } else {
    throw std::invalid_argument("unknown validation group '" + group + "'");
  }
  return out;
}

}  // namespace stemdem
