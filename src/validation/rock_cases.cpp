// The rock validation cases of rock_cases.hpp: bodies-only scenarios built in code, compiled with
// compile() and stepped with step(), against the closed forms of rigid-body mechanics:
//   sphere on a slope (Coulomb friction mu, inertia 2/5 m R^2): rolls without slip when
//     mu >= 2/7 tan(theta), a = 5/7 g sin(theta); else slides, a = g (sin(theta) - mu cos(theta)),
//     d(omega)/dt = mu N R / I = 5/2 mu g cos(theta) / R;
//   oblique impact of a sliding sphere: the friction impulse is mu times the normal impulse, so
//     Delta v_t = mu (1 + e) v_n and Delta omega = R Delta(m v_t) / I = 5/2 Delta v_t / R;
//   rolling resistance: the torque mu_r R N spends the rolling energy 1/2 (m + I/R^2) v^2 =
//     0.7 m v^2 at mu_r m g per metre: d = 0.7 v0^2 / (mu_r g);
//   torque-free motion (Euler's equations): |L| and E are invariants, the body-frame components
//     move with the period 4 K(k) / omega_p (Landau & Lifshitz, Mechanics, section 37), rotation
//     about the intermediate axis is unstable (it turns over), about the others it nutates within
//     the cone the two invariants allow.
#include "validation/rock_cases.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>

#include "core/error.hpp"
#include "physics/clump.hpp"
#include "physics/step.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kGravity = 9.81;          // [m/s^2]
constexpr double kRockRadius = 0.5;        // [m]
constexpr double kRockDensity = 2650.0;    // [kg/m^3] granite, limestone
constexpr double kStiffness = 1e8;         // [N/m] linear law: overlap m g / k = 0.14 mm at rest
constexpr double kSlopeAngle = 30.0 * kPi / 180.0;  // [rad]
// [m] between the sphere and the ground at the start: it settles into contact at once (the
// static overlap is 0.14 mm).
constexpr double kStartGap = 1e-6;
// Restitution of the rolling cases: the dashpot damps the normal oscillation of the settling
// sphere to 5% within 0.05 s (e^(-zeta omega t), zeta = 0.22, omega = 269 rad/s), so that the
// second half of the run is free of it.
constexpr double kRollingRestitution = 0.5;
// [m] y of the rock in the slope cases, off the grid lines of the terrain cases.
constexpr double kOffsetY = 0.37;

Vec3 slope_normal() { return {std::sin(kSlopeAngle), 0.0, std::cos(kSlopeAngle)}; }
Vec3 slope_down() { return {std::cos(kSlopeAngle), 0.0, -std::sin(kSlopeAngle)}; }
// The spin axis of rolling down the slope: n x down (= +y); rolling means v = omega R.
Vec3 rolling_axis() { return slope_normal().cross(slope_down()); }

ScenarioSpec rock_scenario(double duration, const Vec3& gravity) {
  ScenarioSpec spec;
  spec.file = "<validation>";
  spec.name = "rock validation";
  spec.simulation.duration = duration;
  spec.simulation.gravity = gravity;
  return spec;
}

BodySpec rock_sphere(const Vec3& at, const Vec3& velocity, const Vec3& angular_velocity) {
  BodySpec b;
  b.name = "rock";
  b.shape = BodyShapeSpec::Sphere;
  b.material = "rock";
  b.position = at;
  b.radius = kRockRadius;
  b.density = kRockDensity;
  b.motion = BodyMotionSpec::Free;
  b.velocity = velocity;
  b.angular_velocity = angular_velocity;
  return b;
}

BodySpec ground_plane(const Vec3& normal) {
  BodySpec b;
  b.name = "ground";
  b.shape = BodyShapeSpec::Plane;
  b.material = "ground";
  b.normal = normal;
  return b;
}

BodySpec ground_terrain(const std::string& path) {
  BodySpec b;
  b.name = "ground";
  b.shape = BodyShapeSpec::Terrain;
  b.material = "ground";
  b.grid = path;
  b.grid_path = path;
  return b;
}

ContactLawSpec rock_law(double restitution, double friction, double rolling_resistance) {
  ContactLawSpec l;
  l.material_a = "rock";
  l.material_b = "ground";
  l.law = NormalLawSpec::Linear;
  l.stiffness = kStiffness;
  l.restitution = restitution;
  l.friction = friction;
  if (rolling_resistance > 0.0) l.rolling_resistance = rolling_resistance;
  return l;
}

// A file in the system's temporary folder, with a name of its own, removed when this goes.
class TemporaryFile {
 public:
  TemporaryFile(const std::string& stem, const std::string& text) {
    std::random_device random;
    const std::uint64_t tag = (static_cast<std::uint64_t>(random()) << 32) ^ random();
    path_ = (std::filesystem::temp_directory_path() / fmt::format("stemdem_{}_{:016x}.asc", stem, tag))
                .string();
    std::ofstream out(path_);
    out << text;
    if (!out) throw std::runtime_error("cannot write the temporary grid file " + path_);
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// An ESRI ASCII grid of columns x rows vertices from (x0, y0) [m], spacing [m], heights z(x, y)
// [m] written to round-trip (17 digits), rows from the north.
template <class Height>
std::string esri_grid_text(int columns, int rows, double x0, double y0, double spacing, Height z) {
  std::string text = fmt::format("ncols {}\nnrows {}\nxllcenter {:.17g}\nyllcenter {:.17g}\ncellsize {:.17g}\n",
                                 columns, rows, x0, y0, spacing);
  for (int j = rows - 1; j >= 0; --j) {
    for (int i = 0; i < columns; ++i)
      text += fmt::format("{}{:.17g}", i == 0 ? "" : " ", z(x0 + i * spacing, y0 + j * spacing));
    text += '\n';
  }
  return text;
}

// A plane through the origin as a height grid over x in [-1, 5] m, y in [-1.5, 1.5] m, 0.25 m
// cells (the rock, 1 m across, covers several triangles and moves across dozens).
std::string plane_grid_text(double tan_slope) {
  return esri_grid_text(25, 13, -1.0, -1.5, 0.25, [&](double x, double) { return -tan_slope * x; });
}

// Steps sc until the free body 0 has touched and left the ground (throws if it does not); counts
// the steps it spent in contact.
State step_through_impact(const CompiledScenario& sc, int& steps_in_contact) {
  State s = sc.initial_state;
  steps_in_contact = 0;
  while (s.step < sc.step_count) {
    step(sc.model, s);
    const bool touching = !s.contacts.active.empty();
    if (touching) ++steps_in_contact;
    if (steps_in_contact > 0 && !touching) return s;
  }
  throw SimulationError("the rock did not hit and leave the plane within the run");
}

// A case whose value should be zero (a drift, an error): passed when it is at most `tolerance`.
ValidationCase zero_case(std::string name, double value, double tolerance, std::string unit,
                         std::string note) {
  ValidationCase c = make_case(std::move(name), value, 0.0, tolerance, std::move(unit), std::move(note));
  c.rel_error = std::abs(value);
  c.passed = std::isfinite(value) && std::abs(value) <= tolerance;
  return c;
}

// Gauss-Legendre, 3 points on [a, b]: exact for polynomials up to degree 5.
template <class F>
double gauss3(double a, double b, F f) {
  const double h = 0.5 * (b - a), m = 0.5 * (a + b), x = std::sqrt(0.6);
  return h * (5.0 / 9.0 * f(m - h * x) + 8.0 / 9.0 * f(m) + 5.0 / 9.0 * f(m + h * x));
}

// --- Clumps compiled through the scenario path ---------------------------------------------------

struct CompiledClump {
  double mass = 0.0;            // [kg]
  Vec3 inertia = Vec3::Zero();  // [kg·m^2] principal, ascending
  Vec3 position = Vec3::Zero(); // [m] centre of mass
};

BodySpec clump_body(const std::vector<ClumpSphere>& spheres) {
  BodySpec b;
  b.name = "clump";
  b.shape = BodyShapeSpec::Clump;
  b.material = "rock";
  b.spheres = spheres;
  b.density = kRockDensity;
  b.motion = BodyMotionSpec::Free;
  return b;
}

// No contact law: the step is the user's (the automatic one would be unbounded).
CompiledScenario compile_alone(const BodySpec& body, double duration, double time_step) {
  ScenarioSpec spec = rock_scenario(duration, Vec3::Zero());
  spec.simulation.time_step = time_step;
  spec.bodies.push_back(body);
  return compile(spec);
}

CompiledClump compiled_clump(const BodySpec& body) {
  const CompiledScenario sc = compile_alone(body, 1e-3, 1e-3);
  CompiledClump c;
  c.mass = sc.model.bodies[0].mass;
  c.inertia = sc.model.bodies[0].inertia;
  c.position = sc.model.body_initial_position[0];
  return c;
}

// --- Terrain with relief -------------------------------------------------------------------------

// The steep part of the rockfall examples' terrain (scripts/make_terrain.py): a 35 deg slope down
// towards +x with its sinusoidal bumps of up to 0.15 m, 1 m cells, x in [0.5, 27.5] m,
// y in [0.5, 15.5] m.
double bumpy_slope_height(double x, double y) {
  const double bumps = 0.10 * std::sin(2.0 * kPi * x / 6.5 + 0.3) * std::sin(2.0 * kPi * y / 5.0 + 1.2) +
                       0.05 * std::sin(2.0 * kPi * (x + 0.6 * y) / 9.0);
  return std::tan(35.0 * kPi / 180.0) * (28.0 - x) + bumps;
}

struct TerrainRun {
  double max_balance_error = 0.0;  // max over the steps of energy_balance_error
  double work_gravity = 0.0;       // [J] at the end
  double dissipated = 0.0;         // [J] at the end
  double friction = 0.0;           // [J] of which friction and rolling slip
  double travel = 0.0;             // [m] along x
  int impacts = 0;                 // times the rock came into contact after a flight
};

// A rock (sphere, or a three-sphere clump with rolling resistance 0.2) thrown at 4 m/s along x
// from 1 m above the bumpy slope, 2 s, linear law e = 0.3, mu = 0.6, at the given fraction of the
// stability limit.
TerrainRun rock_down_bumpy_slope(bool clump, double time_step_safety) {
  const TemporaryFile grid("bumpy_slope", esri_grid_text(28, 16, 0.5, 0.5, 1.0, bumpy_slope_height));
  ScenarioSpec spec = rock_scenario(2.0, Vec3(0.0, 0.0, -kGravity));
  spec.simulation.time_step_safety = time_step_safety;
  spec.bodies.push_back(ground_terrain(grid.path()));
  const double x0 = 3.0, y0 = 8.0;
  const Vec3 start(x0, y0, bumpy_slope_height(x0, y0) + kRockRadius + 1.0);
  const Vec3 throw_velocity(4.0, 0.0, 0.0);
  if (clump) {
    BodySpec b = clump_body({{Vec3(-0.35, 0.0, 0.0), 0.35}, {Vec3(0.35, 0.0, 0.0), 0.35},
                             {Vec3(0.0, 0.3, 0.1), 0.3}});
    b.position = start;
    b.velocity = throw_velocity;
    b.angular_velocity = Vec3(0.0, 2.0, 1.0);
    spec.bodies.push_back(b);
  } else {
    spec.bodies.push_back(rock_sphere(start, throw_velocity, Vec3::Zero()));
  }
  spec.contact_laws.push_back(rock_law(0.3, 0.6, clump ? 0.2 : 0.0));
  const CompiledScenario sc = compile(spec);
  State s = sc.initial_state;
  TerrainRun r;
  bool touching = false;
  while (s.step < sc.step_count) {
    step(sc.model, s);
    r.max_balance_error = std::max(r.max_balance_error, energy_balance_error(s));
    const bool now = !s.contacts.active.empty();
    if (now && !touching) ++r.impacts;
    touching = now;
  }
  r.work_gravity = s.energy.work_gravity;
  r.dissipated = s.energy.dissipated();
  r.friction = s.energy.friction;
  r.travel = s.body_position[1].x() - sc.model.body_initial_position[1].x();
  return r;
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Closed forms.

double least_squares_slope(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  double mx = 0.0, my = 0.0;
  for (std::size_t k = 0; k < n; ++k) mx += x[k], my += y[k];
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    sxx += (x[k] - mx) * (x[k] - mx);
    sxy += (x[k] - mx) * (y[k] - my);
  }
  return sxx > 0.0 ? sxy / sxx : std::numeric_limits<double>::quiet_NaN();
}

double two_sphere_union_volume(double r, double d) {
  const double sphere = 4.0 / 3.0 * kPi * r * r * r;
  if (d >= 2.0 * r) return 2.0 * sphere;
  return 2.0 * sphere - kPi * (4.0 * r + d) * (2.0 * r - d) * (2.0 * r - d) / 12.0;
}

SphereUnion two_sphere_union(double r, double d, double density) {
  SphereUnion u;
  const double sphere_mass = density * 4.0 / 3.0 * kPi * r * r * r;
  if (d >= 2.0 * r) {
    u.volume = 2.0 * 4.0 / 3.0 * kPi * r * r * r;
    u.axial = 2.0 * 0.4 * sphere_mass * r * r;
    u.transverse = 2.0 * (0.4 * sphere_mass * r * r + sphere_mass * 0.25 * d * d);
    return u;
  }
  // Centres at -+c, c = d/2. For x >= 0 the union is the sphere at +c (it is the nearer centre),
  // so the union is twice that sphere's slices over [0, c + r], radius^2 = r^2 - (x - c)^2: discs
  // of area pi rho^2, axial moment pi rho^4 / 2, transverse pi rho^4 / 4 + pi rho^2 x^2 (about
  // the union's centre, the origin). Each integrand is a polynomial of degree 4 in x.
  const double c = 0.5 * d;
  auto rho2 = [&](double x) { return r * r - (x - c) * (x - c); };
  u.volume = 2.0 * gauss3(0.0, c + r, [&](double x) { return kPi * rho2(x); });
  u.axial = 2.0 * density * gauss3(0.0, c + r, [&](double x) { return 0.5 * kPi * rho2(x) * rho2(x); });
  u.transverse = 2.0 * density * gauss3(0.0, c + r, [&](double x) {
    return kPi * (0.25 * rho2(x) * rho2(x) + rho2(x) * x * x);
  });
  return u;
}

double polhode_period(const Vec3& inertia, double angular_momentum, double energy) {
  double i1 = inertia(0), i2 = inertia(1), i3 = inertia(2);
  const double l2 = angular_momentum * angular_momentum, twice_e = 2.0 * energy;
  // Below the separatrix the motion circles axis 1 instead of axis 3: Landau's formulas with the
  // indices 1 and 3 exchanged.
  if (l2 < twice_e * i2) std::swap(i1, i3);
  const double k2 = (i2 - i1) * (twice_e * i3 - l2) / ((i3 - i2) * (l2 - twice_e * i1));
  const double omega_p = std::sqrt((i3 - i2) * (l2 - twice_e * i1) / (i1 * i2 * i3));
  return 4.0 * std::comp_ellint_1(std::sqrt(k2)) / omega_p;
}

double nutation_bound(const Vec3& inertia, double angular_momentum, double energy, int axis) {
  const double i1 = inertia(0), i2 = inertia(1), i3 = inertia(2);
  const double l2 = angular_momentum * angular_momentum, twice_e = 2.0 * energy;
  // The farthest point of the polhode from the axis lies where the component along the other
  // transverse axis vanishes (the constraint ellipse is longest along the intermediate axis).
  double sin2 = 0.0;
  if (axis == 2) sin2 = (twice_e - l2 / i3) / (l2 * (1.0 / i2 - 1.0 / i3));
  else if (axis == 0) sin2 = (l2 / i1 - twice_e) / (l2 * (1.0 / i1 - 1.0 / i2));
  else throw std::invalid_argument("nutation_bound: axis 0 or 2 (about the intermediate axis the motion is unstable)");
  return std::asin(std::sqrt(std::clamp(sin2, 0.0, 1.0)));
}

// ------------------------------------------------------------------------------------------------
// Cases.

SlopeRun sphere_on_slope(double mu, double duration, bool on_grid) {
  const Vec3 n = slope_normal(), down = slope_down(), axis = rolling_axis();
  ScenarioSpec spec = rock_scenario(duration, Vec3(0.0, 0.0, -kGravity));
  spec.bodies.push_back(rock_sphere((kRockRadius + kStartGap) * n + Vec3(0.0, kOffsetY, 0.0),
                                    Vec3::Zero(), Vec3::Zero()));
  std::optional<TemporaryFile> grid;
  if (on_grid) {
    grid.emplace("slope", plane_grid_text(std::tan(kSlopeAngle)));
    spec.bodies.push_back(ground_terrain(grid->path()));
  } else {
    spec.bodies.push_back(ground_plane(n));
  }
  spec.contact_laws.push_back(rock_law(kRollingRestitution, mu, 0.0));
  const CompiledScenario sc = compile(spec);
  grid.reset();  // compile has read it
  State s = sc.initial_state;
  std::vector<double> t, v, w;
  t.reserve(static_cast<std::size_t>(sc.step_count));
  v.reserve(t.capacity());
  w.reserve(t.capacity());
  while (s.step < sc.step_count) {
    step(sc.model, s);
    if (s.time < 0.5 * duration) continue;
    t.push_back(s.time);
    v.push_back(s.body_velocity[0].dot(down));
    w.push_back(s.body_angular_velocity[0].dot(axis));
  }
  SlopeRun r;
  r.acceleration = least_squares_slope(t, v);
  r.spin_rate = least_squares_slope(t, w);
  r.speed = v.back();
  r.slip = v.back() - w.back() * kRockRadius;
  r.final_position = s.body_position[0];
  r.travel = (s.body_position[0] - sc.model.body_initial_position[0]).norm();
  return r;
}

BounceResult oblique_bounce(double mu, double restitution, double time_step_safety) {
  const Vec3 n = slope_normal(), down = slope_down(), axis = rolling_axis();
  const double speed = 5.0, incidence = 30.0 * kPi / 180.0;  // [m/s], [rad] from the surface
  const Vec3 v_in = speed * (std::cos(incidence) * down - std::sin(incidence) * n);
  ScenarioSpec spec = rock_scenario(0.1, Vec3::Zero());
  spec.simulation.time_step_safety = time_step_safety;
  // 1 mm off the plane: a couple of steps of flight before the contact.
  spec.bodies.push_back(rock_sphere((kRockRadius + 1e-3) * n, v_in, Vec3::Zero()));
  spec.bodies.push_back(ground_plane(n));
  spec.contact_laws.push_back(rock_law(restitution, mu, 0.0));
  const CompiledScenario sc = compile(spec);
  BounceResult r;
  const State s = step_through_impact(sc, r.steps_in_contact);
  r.normal_in = -v_in.dot(n);
  r.tangential_in = v_in.dot(down);
  r.normal_out = s.body_velocity[0].dot(n);
  r.tangential_out = s.body_velocity[0].dot(down);
  r.spin_change = s.body_angular_velocity[0].dot(axis);
  return r;
}

RollingStop rolling_resistance_stop(double mu_r, bool on_grid) {
  const double v0 = 2.0;  // [m/s]
  // Twice the closed-form stopping time v0 / a, a = mu_r g / 1.4, as the run's limit.
  const double duration = 2.0 * v0 * 1.4 / (mu_r * kGravity);
  ScenarioSpec spec = rock_scenario(duration, Vec3(0.0, 0.0, -kGravity));
  spec.bodies.push_back(rock_sphere(Vec3(0.0, kOffsetY, kRockRadius + kStartGap), Vec3(v0, 0.0, 0.0),
                                    Vec3(0.0, v0 / kRockRadius, 0.0)));
  std::optional<TemporaryFile> grid;
  if (on_grid) {
    grid.emplace("level", plane_grid_text(0.0));
    spec.bodies.push_back(ground_terrain(grid->path()));
  } else {
    spec.bodies.push_back(ground_plane(Vec3::UnitZ()));
  }
  spec.contact_laws.push_back(rock_law(kRollingRestitution, 0.8, mu_r));
  const CompiledScenario sc = compile(spec);
  grid.reset();
  State s = sc.initial_state;
  const double x0 = s.body_position[0].x();
  double x_previous = x0, v_previous = v0, t_previous = 0.0;
  while (s.step < sc.step_count) {
    step(sc.model, s);
    const double v = s.body_velocity[0].x(), x = s.body_position[0].x();
    if (v <= 0.0) {
      // Where the speed crossed zero, interpolated between the two steps.
      const double f = v_previous / (v_previous - v);
      RollingStop stop;
      stop.distance = x_previous + f * (x - x_previous) - x0;
      stop.time = t_previous + f * (s.time - t_previous);
      stop.dissipated = s.energy.dissipated();
      stop.initial_kinetic = sc.initial_state.energy.kinetic_bodies;
      stop.balance_error = energy_balance_error(s);
      return stop;
    }
    x_previous = x;
    v_previous = v;
    t_previous = s.time;
  }
  throw SimulationError("the rolling sphere did not stop within twice its closed-form stopping time");
}

TorqueFreeRun torque_free_spin(int axis) {
  // Three separate spheres (exact mass properties): 562 kg, principal moments 36.3, 78.2 and
  // 97.9 kg·m^2.
  BodySpec body = clump_body({{Vec3(0.0, 0.0, 0.0), 0.3}, {Vec3(0.7, 0.0, 0.0), 0.25},
                              {Vec3(0.0, 0.55, 0.0), 0.2}});
  const double dt = 1e-3;  // [s] 1000 steps per turn at 2 pi rad/s
  const CompiledScenario sc = compile_alone(body, dt, dt);
  const BodyParams& b = sc.model.bodies[0];
  State s = sc.initial_state;
  const double spin = 2.0 * kPi, perturbation = 1e-3;  // [rad/s], [-]
  Vec3 omega_body = Vec3::Constant(perturbation * spin);
  omega_body(axis) = spin;
  const Quat q0 = s.body_orientation[0];
  s.body_angular_velocity[0] = q0 * omega_body;
  initialize_dynamics(sc.model, s);

  TorqueFreeRun r;
  r.inertia = b.inertia;
  const double e0 = s.energy.kinetic_bodies;
  const Vec3 l0 = s.body_angular_momentum[0];
  const double l0_norm = l0.norm();
  r.period_theory = polhode_period(b.inertia, l0_norm, e0);
  if (axis != 1) r.max_angle_theory = nutation_bound(b.inertia, l0_norm, e0, axis);
  auto alignment = [&](const State& st) {
    Vec3 unit = Vec3::Zero();
    unit(axis) = 1.0;
    return (st.body_orientation[0] * unit).dot(st.body_angular_momentum[0]) / st.body_angular_momentum[0].norm();
  };
  auto angle = [&](const State& st) {
    Vec3 unit = Vec3::Zero();
    unit(axis) = 1.0;
    const Vec3 e = st.body_orientation[0] * unit, l = st.body_angular_momentum[0];
    return std::atan2(e.cross(l).norm(), e.dot(l));
  };
  r.start_alignment = r.min_alignment = alignment(s);
  // 2.3 polhode periods: four or five zero crossings of the intermediate component.
  const auto steps = static_cast<std::int64_t>(std::ceil(2.3 * r.period_theory / dt));
  std::vector<double> t, x;
  t.reserve(static_cast<std::size_t>(steps));
  x.reserve(t.capacity());
  double amplitude = 0.0;
  for (std::int64_t k = 0; k < steps; ++k) {
    step(sc.model, s);
    const Vec3& l = s.body_angular_momentum[0];
    r.energy_drift = std::max(r.energy_drift, std::abs(s.energy.kinetic_bodies - e0) / e0);
    r.momentum_drift = std::max(r.momentum_drift, std::abs(l.norm() - l0_norm) / l0_norm);
    r.min_alignment = std::min(r.min_alignment, alignment(s));
    r.max_angle = std::max(r.max_angle, angle(s));
    t.push_back(s.time);
    x.push_back((s.body_orientation[0].conjugate() * l).y() / l0_norm);
    amplitude = std::max(amplitude, std::abs(x.back()));
  }
  r.period = period_from_zero_crossings(t, x, 0.5 * amplitude);
  return r;
}

std::vector<std::string> rock_validation_groups() {
  return {"rolling", "bounce", "clump_inertia", "torque_free", "rolling_resistance",
          "terrain_plane", "terrain_energy"};
}

std::vector<ValidationCase> rock_validation_group(const std::string& group) {
  std::vector<ValidationCase> out;
  const double sin_t = std::sin(kSlopeAngle), cos_t = std::cos(kSlopeAngle);
  const double automatic = SimulationSpec{}.time_step_safety;  // the step users get
  if (group == "rolling") {
    const double threshold = 2.0 / 7.0 * std::tan(kSlopeAngle);  // 0.165
    const double rolling = 5.0 / 7.0 * kGravity * sin_t;
    // Rolling, 2e-3: the tangential spring has no dashpot, so the sphere rolls with an undamped
    // tangential oscillation (k_t = k/2 on the reduced mass 2m/7: 18 ms, about 0.01 m/s) that
    // a fit over 0.25 s (14 periods) follows by up to about 1e-3 of the slope.
    for (double mu : {0.8, 0.2}) {
      const SlopeRun r = sphere_on_slope(mu, 0.5);
      const std::string slip = fmt::format("; (v - omega R) / v at 0.5 s: {:.1e}", r.slip / r.speed);
      out.push_back(make_case(fmt::format("sphere on 30 deg slope, mu = {} (> {:.3f}): rolls, acceleration", mu, threshold),
                              r.acceleration, rolling, 2e-3, "m/s^2", "5/7 g sin(theta)" + slip));
      out.push_back(make_case(fmt::format("sphere on 30 deg slope, mu = {}: spin rate", mu), r.spin_rate,
                              rolling / kRockRadius, 2e-3, "rad/s^2", "5/7 g sin(theta) / R, no slip"));
    }
    // Sliding, 1e-3: the friction force is constant (mu times the settled normal force), so the
    // acceleration is exact to round-off; the spin rate has the contact point's lever R - delta/2,
    // delta = m g cos(theta) / k = 0.12 mm: 1.2e-4 below the rigid sphere's.
    for (double mu : {0.1, 0.13}) {
      const SlopeRun r = sphere_on_slope(mu, 0.5);
      out.push_back(make_case(fmt::format("sphere on 30 deg slope, mu = {} (< {:.3f}): slides, acceleration", mu, threshold),
                              r.acceleration, kGravity * (sin_t - mu * cos_t), 1e-3, "m/s^2",
                              "g (sin(theta) - mu cos(theta))"));
      out.push_back(make_case(fmt::format("sphere on 30 deg slope, mu = {}: spin rate", mu), r.spin_rate,
                              2.5 * mu * kGravity * cos_t / kRockRadius, 1e-3, "rad/s^2",
                              "5/2 mu g cos(theta) / R"));
    }
  } else if (group == "bounce") {
    const double e = 0.4, mu = 0.1;
    // Sliding throughout: the slip speed v_t - omega R falls by 7/2 mu (1 + e) v_n = 1.2 m/s of its
    // 4.3 m/s, and the spring's first increment k_t v_t dt exceeds the cap's, mu k v_n dt.
    // The friction cap is mu times the elastic force k delta alone, but for the linear law the
    // dashpot's impulse is c (delta_end - delta_start) = 0 (the force is not clipped, the
    // contact ends at delta = 0), so the elastic impulse is the whole normal impulse,
    // m (1 + e) v_n, and the closed form holds as it is.
    // Tolerances: restitution 1%; Delta v_t and Delta omega 2%: the contact point sits at
    // R - delta/2 from the centre (delta_max = v_n sqrt(m/k) = 9.3 mm: the torque's lever is
    // about 0.7% short of R), and the onset of the contact falls within a step.
    auto cases = [&](double safety, const std::string& tag) {
      const BounceResult smooth = oblique_bounce(0.0, e, safety);
      const BounceResult rough = oblique_bounce(mu, e, safety);
      const std::string steps = fmt::format("; {} steps in contact", smooth.steps_in_contact);
      out.push_back(make_case("oblique impact on 30 deg slope, frictionless, " + tag + ": normal restitution",
                              smooth.normal_out / smooth.normal_in, e, 0.01, "-", "v_n,out / v_n,in = e" + steps));
      out.push_back(make_case("oblique impact, frictionless, " + tag + ": tangential restitution",
                              smooth.tangential_out / smooth.tangential_in, 1.0, 1e-6, "-", "v_t,out / v_t,in = 1"));
      out.push_back(make_case("oblique impact, mu = 0.1, " + tag + ": normal restitution",
                              rough.normal_out / rough.normal_in, e, 0.01, "-", "v_n,out / v_n,in = e"));
      out.push_back(make_case("oblique impact, mu = 0.1, sliding, " + tag + ": tangential velocity change",
                              rough.tangential_in - rough.tangential_out, mu * (1.0 + e) * rough.normal_in,
                              0.02, "m/s", "mu (1 + e) v_n,in"));
      out.push_back(make_case("oblique impact, mu = 0.1, sliding, " + tag + ": spin change", rough.spin_change,
                              2.5 * mu * (1.0 + e) * rough.normal_in / kRockRadius, 0.02, "rad/s",
                              "5/2 mu (1 + e) v_n,in / R"));
    };
    // A finely resolved contact (a twentieth of the stability-based step: about 280 steps), where
    // the laws themselves are compared; then the automatic step, what a rockfall run gets: at most
    // 1/200 of the contact's duration (kStepsPerContact, physics/contact.hpp). The dashpot
    // force jumps at the first and the last step of a contact, an error of first order in the step
    // that the stability bound alone (about 14 steps per contact) left at 7%.
    cases(0.05 * automatic, fmt::format("step {:g} x limit", 0.05 * automatic));
    cases(automatic, "automatic step");
  } else if (group == "clump_inertia") {
    {
      // Two separate spheres, turned and moved: the compiled body sits at the centre of mass.
      // Closed forms on both sides: round-off only (1e-12).
      const double r1 = 0.3, r2 = 0.2, x1 = -0.4, x2 = 0.5;  // [m]
      BodySpec body = clump_body({{Vec3(x1, 0.0, 0.0), r1}, {Vec3(x2, 0.0, 0.0), r2}});
      body.position = Vec3(1.0, -2.0, 3.0);
      body.rotation_axis = Vec3(0.0, 0.0, 1.0);
      body.rotation_angle = 40.0;
      const CompiledClump c = compiled_clump(body);
      const double m1 = kRockDensity * 4.0 / 3.0 * kPi * std::pow(r1, 3);
      const double m2 = kRockDensity * 4.0 / 3.0 * kPi * std::pow(r2, 3);
      const double xc = (m1 * x1 + m2 * x2) / (m1 + m2);
      const double axial = 0.4 * (m1 * r1 * r1 + m2 * r2 * r2);
      const double transverse = axial + m1 * (x1 - xc) * (x1 - xc) + m2 * (x2 - xc) * (x2 - xc);
      const double turn = 40.0 * kPi / 180.0;
      const Vec3 centre = body.position + xc * Vec3(std::cos(turn), std::sin(turn), 0.0);
      out.push_back(make_case("clump of two separate spheres: mass", c.mass, m1 + m2, 1e-12, "kg",
                              "rho 4/3 pi (r1^3 + r2^3)"));
      out.push_back(make_case("clump of two separate spheres: axial moment I1", c.inertia(0), axial, 1e-12,
                              "kg*m^2", "2/5 (m1 r1^2 + m2 r2^2)"));
      for (int k : {1, 2})
        out.push_back(make_case(fmt::format("clump of two separate spheres: transverse moment I{}", k + 1),
                                c.inertia(k), transverse, 1e-12, "kg*m^2",
                                "I1 + m1 d1^2 + m2 d2^2 (Steiner)"));
      out.push_back(zero_case("clump of two separate spheres: centre of mass, turned 40 deg",
                              (c.position - centre).norm(), 1e-12, "m",
                              "position + R(40 deg) (m1 x1 + m2 x2) / m"));
    }
    {
      // Two equal overlapping spheres, by the integration of the union: 1e-3, its requirement on
      // a single sphere's tensor (clump.hpp).
      const double r = 0.4, d = 0.5;  // [m]
      const CompiledClump c =
          compiled_clump(clump_body({{Vec3(-0.5 * d, 0.0, 0.0), r}, {Vec3(0.5 * d, 0.0, 0.0), r}}));
      const SphereUnion u = two_sphere_union(r, d, kRockDensity);
      out.push_back(make_case("clump of two overlapping spheres (d = 1.25 r): mass", c.mass,
                              kRockDensity * two_sphere_union_volume(r, d), 1e-3, "kg",
                              "rho (2 spheres - lens), lens pi (4r + d)(2r - d)^2 / 12"));
      out.push_back(make_case("clump of two overlapping spheres: axial moment I1", c.inertia(0), u.axial, 1e-3,
                              "kg*m^2", "disc slices pi rho^4 / 2, exact quadrature"));
      for (int k : {1, 2})
        out.push_back(make_case(fmt::format("clump of two overlapping spheres: transverse moment I{}", k + 1),
                                c.inertia(k), u.transverse, 1e-3, "kg*m^2",
                                "disc slices pi rho^4 / 4 + pi rho^2 x^2"));
    }
    {
      // The box preset fills a box with overlapping spheres: its rounded edges and corners miss
      // mass far from the axes. Its moment ratios come within 2% of the box's (measured 1.7% for
      // I1/I3 here, the ratio the missing edges change most): the tolerance is what it achieves.
      const Vec3 h(0.6, 0.4, 0.25);  // [m] half-sides a, b, c
      BodySpec body = clump_body({});
      body.preset = ClumpPreset::Box;
      body.semi_axes = h;
      const CompiledClump c = compiled_clump(body);
      // The box: I_x : I_y : I_z = (b^2 + c^2) : (a^2 + c^2) : (a^2 + b^2), ascending here.
      const double ix = h.y() * h.y() + h.z() * h.z(), iy = h.x() * h.x() + h.z() * h.z(),
                   iz = h.x() * h.x() + h.y() * h.y();
      out.push_back(make_case("box preset clump (half-sides 0.6, 0.4, 0.25 m): I1 / I3", c.inertia(0) / c.inertia(2),
                              ix / iz, 0.02, "-", "(b^2 + c^2) / (a^2 + b^2) of the box"));
      out.push_back(make_case("box preset clump: I2 / I3", c.inertia(1) / c.inertia(2), iy / iz, 0.02, "-",
                              "(a^2 + c^2) / (a^2 + b^2) of the box"));
    }
  } else if (group == "torque_free") {
    // The world angular momentum changes only by torque kicks: |L| is kept exactly. The splitting
    // is second order and symplectic: its energy error stays bounded at the scale of
    // (omega dt)^2 = 4e-5 (1e-5 allowed; measured 4e-7). The polhode period and the nutation
    // bound follow from the invariants: 1e-3.
    const TorqueFreeRun mid = torque_free_spin(1);
    out.push_back(zero_case("free clump about its intermediate axis: energy drift", mid.energy_drift, 1e-5, "-",
                            fmt::format("max |E - E0| / E0 over {:.1f} s, dt 1 ms", 2.3 * mid.period_theory)));
    out.push_back(zero_case("free clump about its intermediate axis: drift of the norm of L", mid.momentum_drift,
                            1e-12, "-", "max (norm(L) - norm(L0)) / norm(L0)"));
    out.push_back(make_case("free clump about its intermediate axis: turns over", mid.min_alignment, -1.0, 1e-2, "-",
                            fmt::format("least e2 . L / |L| (start {:.6f}); Dzhanibekov", mid.start_alignment)));
    out.push_back(make_case("free clump about its intermediate axis: flip period", mid.period, mid.period_theory,
                            1e-3, "s", "polhode period 4 K(k) / omega_p, L^2 near 2 E I2"));
    for (int axis : {2, 0}) {
      const TorqueFreeRun r = torque_free_spin(axis);
      const std::string which = axis == 2 ? "largest" : "smallest";
      out.push_back(make_case(fmt::format("free clump about its {} axis: largest nutation angle", which),
                              r.max_angle, r.max_angle_theory, 1e-3, "rad",
                              fmt::format("from |L| and E; least e . L / |L| {:.6f}", r.min_alignment)));
      out.push_back(make_case(fmt::format("free clump about its {} axis: polhode period", which), r.period,
                              r.period_theory, 1e-3, "s", "4 K(k) / omega_p"));
    }
  } else if (group == "rolling_resistance") {
    // 1%: the start (the sphere settles onto the ground within 0.05 s, and the rolling spring loads
    // over M / k_r = N / (2.25 k mu_r R) = 1.2e-3 rad at mu_r = 0.1, 0.6 mm of the 2.85 m) and
    // the undamped tangential oscillation (it moves the zero of the speed by about 0.01 m/s /
    // 0.7 m/s^2 = 0.01 s of the 2.85 s) stay below 1e-3.
    for (double mu_r : {0.1, 0.3}) {
      const RollingStop stop = rolling_resistance_stop(mu_r);
      out.push_back(make_case(fmt::format("sphere rolling on level ground at 2 m/s, mu_r = {}: stopping distance", mu_r),
                              stop.distance, 0.7 * 4.0 / (mu_r * kGravity), 0.01, "m", "0.7 v0^2 / (mu_r g)"));
      out.push_back(make_case(fmt::format("sphere rolling, mu_r = {}: stopping time", mu_r), stop.time,
                              2.0 * 1.4 / (mu_r * kGravity), 0.01, "s", "v0 / (mu_r g / 1.4)"));
      out.push_back(make_case(fmt::format("sphere rolling, mu_r = {}: dissipated on stopping", mu_r),
                              stop.dissipated, stop.initial_kinetic, 0.01, "J",
                              fmt::format("0.7 m v0^2 (friction + dashpot); energy balance {:.1e}", stop.balance_error)));
    }
  } else if (group == "terrain_plane") {
    // The grid's triangles are one patch, whose face contact is the plane's to round-off: 1e-9 m.
    const SlopeRun plane = sphere_on_slope(0.8, 1.0, false), grid = sphere_on_slope(0.8, 1.0, true);
    out.push_back(zero_case("sphere rolling 1 s down a 30 deg planar grid: position against the plane",
                            (grid.final_position - plane.final_position).norm(), 1e-9, "m",
                            fmt::format("|x_grid - x_plane|, after {:.3f} m of rolling over 0.25 m cells", plane.travel)));
    const RollingStop level_plane = rolling_resistance_stop(0.1, false);
    const RollingStop level_grid = rolling_resistance_stop(0.1, true);
    out.push_back(zero_case("sphere rolling to rest on a level grid, mu_r = 0.1: distance against the plane",
                            level_grid.distance - level_plane.distance, 1e-9, "m",
                            fmt::format("the rolling spring kept across triangles; plane {:.6f} m", level_plane.distance)));
  } else if (group == "terrain_energy") {
    // 1% of the initial energy plus the work of gravity, at the automatic step (kStepsPerContact
    // steps per contact) and at a tenth of the stability-based step. The ledger counts the
    // dashpot's dissipation to first order in the step: the stability bound alone (about 14
    // steps per contact) left 3.8% (sphere) and 4.9% (clump) here.
    for (double safety : {automatic, 0.1 * automatic})
      for (bool clump : {false, true}) {
        const TerrainRun r = rock_down_bumpy_slope(clump, safety);
        out.push_back(zero_case(
            fmt::format("{} bouncing down a bumpy 35 deg grid, {}: energy balance",
                        clump ? "clump (mu_r = 0.2)" : "sphere",
                        safety == automatic ? "automatic step" : fmt::format("step {:g} x limit", safety)),
            r.max_balance_error, 0.01, "-",
            fmt::format("max |E + D - E0 - W| / (E0 + W) over 2 s; {} impacts, {:.1f} m, W_gravity {:.0f} J, "
                        "dissipated {:.0f} J (friction {:.0f} J)",
                        r.impacts, r.travel, r.work_gravity, r.dissipated, r.friction)));
      }
  } else {
    throw std::invalid_argument("unknown validation group '" + group + "'");
  }
  return out;
}

}  // namespace stemdem
