#include "calibration/simulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <string_view>

#include "core/error.hpp"
#include "core/piecewise_linear.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

namespace {

constexpr double kGravity = 9.81;                // [m/s^2]
constexpr double kSupportContactStiffness = 2e8;  // [N/m] steel on wood, stiff
constexpr double kTurningFraction = 0.02;        // of the largest displacement: a reversal
constexpr double kQuasiStaticLocalDamping = 0.2;  // Cundall lambda, quasi-static runs


// The nose displacement at the end of each monotone leg of the measured path, and the index of
// the last sample of each leg.
struct Legs {
  std::vector<double> end_displacement;  // [m]
  std::vector<std::size_t> last_sample;
};

Legs split_into_legs(const std::vector<double>& d) {
  Legs legs;
  double largest = 0.0;
  for (const double x : d) largest = std::max(largest, std::abs(x));
  const double h = kTurningFraction * largest;
  int direction = +1;
  std::size_t extreme = 0;
  for (std::size_t k = 1; k < d.size(); ++k) {
    const bool further = direction > 0 ? d[k] > d[extreme] : d[k] < d[extreme];
    if (further) {
      extreme = k;
    } else if (std::abs(d[k] - d[extreme]) > h) {  // a reversal
      legs.end_displacement.push_back(d[extreme]);
      legs.last_sample.push_back(extreme);
      direction = -direction;
      extreme = k;
    }
  }
  legs.end_displacement.push_back(d.back());
  legs.last_sample.push_back(d.size() - 1);
  return legs;
}

// Nose displacement (downward positive) at time t of a velocity_z history.
double nose_displacement(const PiecewiseLinear& velocity_z, double t) {
  return -velocity_z.integral(t);
}


}  // namespace

double first_period(const ExperimentSpec& e, double youngs_modulus) {
  const double d = e.mean_diameter();
  // f1 = pi / (2 L^2) sqrt(E I / (rho A)), sqrt(I / A) = d / 4 for a circle.
  const double f1 = std::numbers::pi / (2.0 * e.span * e.span) *
                    std::sqrt(youngs_modulus / e.density) * d / 4.0;
  return 1.0 / f1;
}

PreparedExperiment prepare_experiment(const ExperimentSpec& e, const ParamValues& start,
                                      const SimulationSettings& settings) {
  PreparedExperiment prep;
  prep.experiment = e;
  prep.time_step_safety = settings.time_step_safety;
  prep.segments = settings.segments > 0
                      ? settings.segments
                      : std::max(12, static_cast<int>(std::lround(25.0 * e.length / e.span)));
  const MeasuredCurve& c = e.curve;
  if (e.kind == ExperimentKind::Impact) {
    prep.impact_velocity =
        e.impact_velocity ? *e.impact_velocity : std::sqrt(2.0 * kGravity * e.drop_height.value_or(0.0));
    prep.sample_time = c.time;
    prep.duration = c.time.back();
    prep.history_interval = prep.duration / 4000.0;
    prep.measured_failure_time = e.failure_time.value_or(-1.0);
    prep.intact_until = e.failure_time.value_or(prep.duration);
    return prep;
  }

  // Quasi-static: the speed. Elastic-limit displacement of the beam-theory start:
  // K = 3 E I L / (a^2 b^2), F_el = sigma_el W L / (a b).
  const double d = e.diameter_at(e.load_x());
  const double I = circle_second_moment(d);
  const double W = circle_section_modulus(d);
  const double a = e.load_position * e.span, b = e.span - a;
  const double E = start[Param::YoungsModulus];
  const double stiffness = 3.0 * E * I * e.span / (a * a * b * b);
  const double elastic_force = start[Param::ElasticLimit] * W * e.span / (a * b);
  const double period = first_period(e, E);
  const double quasi_static_speed = elastic_force / stiffness / (settings.quasi_static_periods * period);
  prep.nose_speed = std::max(e.rate, quasi_static_speed);

  // The legs, each a trapezoid of speed: ramps of t_r at both ends.
  const Legs legs = split_into_legs(c.displacement);
  const double v = prep.nose_speed;
  std::vector<double> times = {0.0}, values = {0.0};
  std::vector<double> leg_start, leg_end;
  double t = 0.0, from = 0.0;
  prep.turning_displacement.push_back(0.0);
  for (const double to : legs.end_displacement) {
    const double travel = std::abs(to - from);
    const double sign = to >= from ? 1.0 : -1.0;
    leg_start.push_back(t);
    if (travel > 0.0) {
      const double ramp = std::min(period, 0.1 * travel / v);
      const double duration = travel / v + ramp;  // the two half-ramps lose one ramp of travel
      times.insert(times.end(), {t + ramp, t + duration - ramp, t + duration});
      values.insert(values.end(), {-sign * v, -sign * v, 0.0});
      t += duration;
    }
    leg_end.push_back(t);
    prep.turning_displacement.push_back(to);
    from = to;
  }
  prep.nose_velocity_z.times = times;
  prep.nose_velocity_z.values = values;
  prep.duration = t + period;  // and a period at rest
  prep.solver = settings.quasi_static_solver;
  prep.history_interval =
      prep.duration / (prep.solver == SolverKind::Static ? kStaticLoadSteps : 4000.0);

  // The time at which the nose passes each measured displacement (bisection in its leg).
  const PiecewiseLinear velocity(times, values);
  prep.sample_time.resize(c.size());
  std::size_t leg = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    while (leg + 1 < legs.last_sample.size() && k > legs.last_sample[leg]) ++leg;
    double lo = leg_start[leg], hi = leg_end[leg];
    const double x0 = nose_displacement(velocity, lo), x1 = nose_displacement(velocity, hi);
    const double target = std::clamp(c.displacement[k], std::min(x0, x1), std::max(x0, x1));
    const bool rising = x1 >= x0;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double x = nose_displacement(velocity, mid);
      if ((x < target) == rising)
        lo = mid;
      else
        hi = mid;
    }
    prep.sample_time[k] = 0.5 * (lo + hi);
  }
  // The failure: the first fall below half the peak force after the peak, in a leg where the
  // nose advances (or holds). An unloading leg drops the force as far without breaking anything,
  // and a reload starts below half the peak: neither is a fall through that level at
  // non-decreasing displacement.
  prep.intact_until = prep.sample_time.back();
  const auto peak = static_cast<std::size_t>(
      std::max_element(c.force.begin(), c.force.end()) - c.force.begin());
  const double half_peak = 0.5 * c.force[peak];
  std::size_t leg_of_k = 0;
  for (std::size_t k = 1; k < c.size(); ++k) {
    while (leg_of_k + 1 < legs.last_sample.size() && k > legs.last_sample[leg_of_k]) ++leg_of_k;
    if (k <= peak) continue;
    const bool advancing =
        prep.turning_displacement[leg_of_k + 1] >= prep.turning_displacement[leg_of_k];
    if (advancing && c.force[k] < half_peak && c.force[k - 1] >= half_peak) {
      prep.measured_failure_time = 0.5 * (prep.sample_time[k - 1] + prep.sample_time[k]);
      prep.intact_until = prep.sample_time[k - 1];
      break;
    }
  }
  return prep;
}

ScenarioSpec experiment_scenario(const PreparedExperiment& prep, const ParamValues& p,
                                 bool allow_failure) {
  const ExperimentSpec& e = prep.experiment;
  const bool impact = e.kind == ExperimentKind::Impact;
  ScenarioSpec spec;
  spec.file = e.file;
  spec.name = e.name;
  spec.description = fmt::format("{} test of experiment file {}, calibrated parameters",
                                 impact ? "drop-weight impact" : "quasi-static three-point bending",
                                 e.file);
  spec.simulation.duration = prep.duration;
  spec.simulation.time_step_safety = prep.time_step_safety;
  spec.simulation.solver = prep.solver;
  spec.simulation.gravity = impact ? Vec3(0.0, 0.0, -kGravity) : Vec3::Zero();
  spec.simulation.local_damping = impact ? 0.0 : kQuasiStaticLocalDamping;
  if (!impact && allow_failure) spec.simulation.stop_after_failure = 0.002;
  if (!allow_failure && prep.measured_failure_time >= 0.0)
    spec.simulation.duration = std::min(prep.duration, prep.measured_failure_time * 1.05);

  const double rate_factor = impact ? p[Param::StrainRateFactor] : 1.0;
  MaterialSpec wood;
  wood.name = "wood";
  wood.youngs_modulus = rate_factor * p[Param::YoungsModulus];
  wood.density = e.density;
  wood.modulus_of_rupture = rate_factor * p[Param::ModulusOfRupture] * (allow_failure ? 1.0 : 1e6);
  wood.elastic_limit = rate_factor * p[Param::ElasticLimit];
  wood.alpha_nl = p[Param::AlphaNl];
  wood.alpha_unld = p[Param::AlphaUnld];
  wood.damping.bending = p[Param::DampingRatio];
  spec.materials.push_back(wood);

  StemSpec stem;
  stem.name = "stem";
  stem.material = "wood";
  stem.start = Vec3::Zero();
  stem.end = Vec3(e.length, 0.0, 0.0);
  stem.diameter = e.diameter;
  stem.base_diameter = e.base_diameter;
  stem.top_diameter = e.top_diameter;
  stem.segments = prep.segments;
  spec.stems.push_back(stem);

  const double x_load = e.load_x();
  SupportSpec hold;  // rigid-body modes the frictionless supports leave free
  hold.node.stem = "stem";
  hold.node.at = x_load / e.length;
  hold.fixed = {Dof::X, Dof::Y, Dof::RX};
  spec.supports.push_back(hold);

  for (const auto& [name, x] : {std::pair{"support_1", e.first_support_x()},
                                std::pair{"support_2", e.first_support_x() + e.span}}) {
    BodySpec s;
    s.name = name;
    s.shape = BodyShapeSpec::Cylinder;
    s.material = "steel";
    s.position = Vec3(x, 0.0, -(0.5 * e.diameter_at(x) + e.support_radius));
    s.radius = e.support_radius;
    s.axis = Vec3::UnitY();
    s.length = 3.0 * e.mean_diameter();
    spec.bodies.push_back(s);
  }
  ContactLawSpec steel;
  steel.material_a = "steel";
  steel.material_b = "wood";
  steel.stiffness = kSupportContactStiffness;
  steel.restitution = 0.5;
  spec.contact_laws.push_back(steel);

  const double r_load = 0.5 * e.diameter_at(x_load);
  BodySpec loader;
  loader.axis = Vec3::UnitY();
  if (impact) {
    loader.name = "impactor";
    loader.material = "impactor";
    loader.shape =
        e.impactor_shape == ImpactorShape::Sphere ? BodyShapeSpec::Sphere : BodyShapeSpec::Cylinder;
    loader.radius = e.impactor_radius;
    loader.position = Vec3(x_load, 0.0, r_load + e.impactor_radius);
    if (loader.shape == BodyShapeSpec::Cylinder) {
      loader.length = e.impactor_length;
      loader.fixed = {Dof::X, Dof::Y};
    } else {
      loader.axis.reset();
      loader.fixed = {Dof::X, Dof::Y, Dof::RX, Dof::RY, Dof::RZ};
    }
    loader.motion = BodyMotionSpec::Free;
    loader.mass = e.impactor_mass;
    loader.velocity = Vec3(0.0, 0.0, -prep.impact_velocity);
    ContactLawSpec hit;
    hit.material_a = "impactor";
    hit.material_b = "wood";
    hit.stiffness = p[Param::ContactStiffness];
    hit.restitution = p[Param::ContactRestitution];
    spec.contact_laws.push_back(hit);
  } else {
    loader.name = "nose";
    loader.material = "steel";
    loader.shape = BodyShapeSpec::Cylinder;
    loader.radius = e.nose_radius;
    loader.length = 3.0 * e.mean_diameter();
    loader.position = Vec3(x_load, 0.0, r_load + e.nose_radius);
    loader.motion = BodyMotionSpec::Prescribed;
    loader.velocity_z = prep.nose_velocity_z;
  }
  spec.bodies.push_back(loader);

  spec.output.history_interval = prep.history_interval;
  ProbeSpec probe;
  probe.body = loader.name;
  probe.direction = Vec3(0.0, 0.0, -1.0);
  spec.output.probe = probe;
  return spec;
}

double SimulatedCurve::force_at(double t) const {
  if (broke && t > time.back()) return 0.0;
  return interpolate_linear(time, force, t);
}

double SimulatedCurve::displacement_at(double t) const { return interpolate_linear(time, displacement, t); }

namespace {

// The experiment's keys (and options) behind a key of the scenario built from it: an error in
// the generated scenario must send the user to what they wrote.
std::string experiment_keys_behind(const ExperimentSpec& e, std::string_view scenario_key) {
  const bool impact = e.kind == ExperimentKind::Impact;
  const std::string diameter =
      e.diameter ? "stem.diameter" : "stem.base_diameter, stem.top_diameter";
  const std::string loader = impact ? "setup.impactor_radius, setup.impactor_mass" : "setup.nose_radius";
  if (scenario_key.starts_with("stems") || scenario_key.starts_with("supports"))
    return fmt::format("stem.length, {}, setup.span, setup.load_position (and --segments)", diameter);
  if (scenario_key.starts_with("bodies"))
    return fmt::format("setup.span, setup.support_radius, {}, {}", loader, diameter);
  if (scenario_key.starts_with("contact_laws"))
    return impact ? "the contact parameters (contact_stiffness, contact_restitution)"
                  : "setup.support_radius, setup.nose_radius";
  if (scenario_key.starts_with("materials"))
    return "stem.density and the parameters (youngs_modulus, elastic_limit, modulus_of_rupture, "
           "alpha_nl, alpha_unld, damping_ratio)";
  return fmt::format("stem.length, {}, stem.density, setup.span, {}{} and the parameters "
                     "(youngs_modulus first)",
                     diameter, loader, impact ? "" : ", setup.rate");
}

std::string parameters_tried(const ParamValues& p, bool impact) {
  std::string out = fmt::format("MOE {:.4g} GPa, sigma_el {:.4g} MPa, MOR {:.4g} MPa",
                                1e-9 * p[Param::YoungsModulus], 1e-6 * p[Param::ElasticLimit],
                                1e-6 * p[Param::ModulusOfRupture]);
  if (impact)
    out += fmt::format(", contact stiffness {:.4g} MN/m", 1e-6 * p[Param::ContactStiffness]);
  return out;
}

// The message of e without its location and key prefix ("file:line:column: key 'k': ").
std::string bare_message(const InputError& err) {
  std::string prefix = format_location(err.where()) + ": ";
  if (!err.key().empty()) prefix += fmt::format("key '{}': ", err.key());
  const std::string text = err.what();
  return text.starts_with(prefix) ? text.substr(prefix.size()) : text;
}

}  // namespace

SimulatedCurve simulate(const PreparedExperiment& prep, const ParamValues& p, bool allow_failure) {
  const ExperimentSpec& e = prep.experiment;
  const bool impact = e.kind == ExperimentKind::Impact;
  // The scenario is generated: its errors are reported at the experiment file, in its keys.
  const CompiledScenario sc = [&] {
    try {
      return compile(experiment_scenario(prep, p, allow_failure));
    } catch (const InputError& err) {
      throw InputError(e.where, "",
                       fmt::format("experiment '{}' cannot be simulated ({}): {}; check {}", e.name,
                                   parameters_tried(p, impact), bare_message(err),
                                   experiment_keys_behind(e, err.key())));
    }
  }();
  RunResult r = [&] {
    try {
      return run(sc);
    } catch (const SimulationError& err) {
      // The calibration sets the time step itself: the runner's hint (simulation.time_step)
      // names keys the experiment file does not have.
      std::string what = err.what();
      const std::string_view scenario_hint = " Reduce simulation.time_step or time_step_safety.";
      if (what.ends_with(scenario_hint)) what.resize(what.size() - scenario_hint.size());
      throw SimulationError(fmt::format(
          "{}: experiment '{}' ({}): {} The calibration chooses the time step ({} of the stability "
          "limit): check {}",
          e.file, e.name, parameters_tried(p, impact), what, prep.time_step_safety,
          experiment_keys_behind(e, "")));
    }
  }();
  SimulatedCurve out;
  out.broke = !r.final_state.failures.empty();
  if (out.broke) out.failure_time = r.final_state.failures.front().time;
  out.time = std::move(r.curves.time);
  out.force = std::move(r.curves.load);
  out.displacement = std::move(r.curves.deflection);
  out.max_stress = std::move(r.curves.max_utilisation);
  const double mor = sc.spec.materials.front().modulus_of_rupture;
  for (double& s : out.max_stress) s *= mor;
  for (const double f : out.force) out.peak_force = std::max(out.peak_force, f);
  const std::size_t n = prep.sample_time.size();
  out.sample_force.resize(n);
  out.sample_displacement.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    out.sample_force[k] = out.force_at(prep.sample_time[k]);
    out.sample_displacement[k] = out.displacement_at(prep.sample_time[k]);
  }
  return out;
}

}  // namespace stemdem
