// Tests of the static solver (run/equilibrium.hpp, [simulation] solver = "static"):
//  - a simply supported discrete chain loaded at a node by a prescribed displacement (beyond the
//    first yield, back to zero load, again to failure) against its exact discrete solution,
//    derived here: statically determinate, so a load P at x_p gives the reactions P (L - x_p) / L
//    and P x_p / L, bond k (midpoint x_k) the moment M_k = a_k P and the shear S_k = b_k P, with
//    a_k = (1 - x_p/L) x_k left of the load, (x_p/L) (L - x_k) right of it, b_k = 1 - x_p/L or x_p/L;
//    each bond's relative rotation follows from M_k by the trilinear rules (elastic k_Elast to
//    M_Elast, then k_NL; unloading k_Unld), its shear slip is S_k / k_s, and the deflection under
//    the load is, by virtual work, delta = sum_k a_k theta_k + sum_k b_k^2 P / k_s. A stiff
//    fictitious material (E = 1e12 Pa, MOR 50 MPa: rotations ~1e-4 rad) makes the geometric
//    nonlinearity negligible (~1e-8), so the agreement is meaningful to 1e-6 (stiffer, the round-off
//    of the positions, 1e-16 m, would be felt in the deflections);
//  - the same chain under a point load past failure stops with the reason, no error;
//  - a loaded mechanism gives a clear SimulationError; the key's parsing and the refusals;
//  - three_point_bending.toml: the static peak against the dynamic run's, within 0.1 %;
//  - a rigid straight stem pressed by a cylinder: the contact force is the law's k delta, once,
//    whether the cylinder is over a node (two segments and their joint) or over a segment;
//  - press_three_point.toml (cylinder supports and nose): the static peak against the dynamic
//    run's, within 0.1 %, and the failure under the nose.
#include "run/equilibrium.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"

namespace stemdem {
namespace {

using ::testing::HasSubstr;

constexpr int kSegments = 10;
constexpr int kLoadNode = 4;  // x_p = 0.4 m: bond 4 (x = 0.45 m) carries the largest moment
constexpr double kLength = 1.0;          // [m]
constexpr double kDiameter = 0.08;       // [m]
constexpr double kE = 1e12;              // [Pa]
constexpr double kG = kE / 16.0;         // [Pa]
constexpr double kMor = 50e6;            // [Pa]
constexpr double kElasticRatio = 0.6;
constexpr double kAlphaNl = 0.2;
constexpr double kAlphaUnld = 1.2;
constexpr double kShearFactor = 0.89;

// The exact discrete chain (independent of the code: its own constants).
struct Chain {
  double l0 = kLength / kSegments;
  double r = 0.5 * kDiameter;
  double area = std::numbers::pi * r * r;
  double inertia = std::numbers::pi * r * r * r * r / 4.0;
  double k_el = kE * inertia / l0;
  double k_nl = kAlphaNl * k_el;
  double k_un = kAlphaUnld * k_el;
  double k_s = kShearFactor * kG * area / l0;
  double m_el = kElasticRatio * kMor * inertia / r;
  double m_rupt = kMor * inertia / r;
  double xp = kLoadNode * kLength / kSegments;
  double a(int k) const {
    const double x = (k + 0.5) * l0;
    return x < xp ? (1.0 - xp / kLength) * x : (xp / kLength) * (kLength - x);
  }
  double b(int k) const { return (k + 0.5) * l0 < xp ? 1.0 - xp / kLength : xp / kLength; }
  double shear_compliance() const {
    double c = 0.0;
    for (int k = 0; k < kSegments; ++k) c += b(k) * b(k) / k_s;
    return c;
  }
  // Rotation of bond k on the virgin loading path (also the reloading path beyond the earlier peak).
  double theta_loading(int k, double p) const {
    const double m = a(k) * p;
    return m <= m_el ? m / k_el : m_el / k_el + (m - m_el) / k_nl;
  }
  double deflection_loading(double p) const {
    double d = shear_compliance() * p;
    for (int k = 0; k < kSegments; ++k) d += a(k) * theta_loading(k, p);
    return d;
  }
  // Unloading from p1 to p: each bond back with k_Unld if it yielded by p1, else k_Elast.
  double deflection_unloading(double p1, double p) const {
    double d = deflection_loading(p1) - shear_compliance() * (p1 - p);
    for (int k = 0; k < kSegments; ++k)
      d -= a(k) * a(k) * (p1 - p) / (a(k) * p1 > m_el ? k_un : k_el);
    return d;
  }
  double max_a() const {
    double best = 0.0;
    for (int k = 0; k < kSegments; ++k) best = std::max(best, a(k));
    return best;
  }
  double yield_load() const { return m_el / max_a(); }
  double failure_load() const { return m_rupt / max_a(); }
};

// Pinned at node 0 (x, y, z; twist held), roller at the last node (y, z); the stem is along x.
std::string chain_toml(const std::string& drive) {
  return fmt::format(R"(
[simulation]
duration = 3.5
solver = "static"
gravity = [0, 0, 0]

[materials.stiff]
youngs_modulus = {}
shear_modulus = {}
density = 900
modulus_of_rupture = {}
elastic_limit_ratio = {}
alpha_nl = {}
alpha_unld = {}
shear_factor = {}

[[stems]]
name = "stem"
material = "stiff"
start = [0, 0, 0]
end = [{}, 0, 0]
diameter = {}
segments = {}

[[supports]]
stem = "stem"
node = 0
fixed = ["x", "y", "z", "rx"]

[[supports]]
stem = "stem"
node = -1
fixed = ["y", "z"]

{}

[output]
history_interval = 0.01
probe = {{ stem = "stem", node = {}, direction = [0, 0, -1] }}
)",
                     kE, kG, kMor, kElasticRatio, kAlphaNl, kAlphaUnld, kShearFactor, kLength,
                     kDiameter, kSegments, drive, kLoadNode);
}

CompiledScenario compile_text(const std::string& text) {
  return compile(parse_scenario(text, "test.toml"));
}

double load_at(const RunResult& r, double t) {
  const std::vector<double>& time = r.curves.time;
  for (std::size_t k = 0; k < time.size(); ++k)
    if (std::abs(time[k] - t) < 1e-9) return r.curves.load[k];
  ADD_FAILURE() << "no history row at t = " << t;
  return 0.0;
}

TEST(Equilibrium, ChainUnderPrescribedDisplacementMatchesTheExactDiscreteSolution) {
  const Chain c;
  const double p1 = 9000.0;  // [N] beyond the first yield (6854 N), below failure (11424 N)
  ASSERT_GT(p1, c.yield_load());
  ASSERT_LT(p1, c.failure_load());
  const double d1 = c.deflection_loading(p1);
  const double d_res = c.deflection_unloading(p1, 0.0);
  const double d_end = 1.5 * c.deflection_loading(c.failure_load());
  const std::string motion = fmt::format(R"(
[[motions]]
stem = "stem"
node = {}
dof = "z"
displacement = {{ times = [0, 1, 2, 3.5], values = [0, {:.17g}, {:.17g}, {:.17g}] }}
)",
                                         kLoadNode, -d1, -d_res, -d_end);
  const CompiledScenario sc = compile_text(chain_toml(motion));
  const RunResult r = run(sc);

  // Elastic slope and first yield.
  const double k_elastic = c.yield_load() / c.deflection_loading(c.yield_load());
  EXPECT_NEAR(r.elastic_stiffness, k_elastic, 1e-6 * k_elastic);
  EXPECT_NEAR(r.first_yield_load, c.yield_load(), 1e-6 * c.yield_load());
  EXPECT_NEAR(r.first_yield_deflection, c.deflection_loading(c.yield_load()),
              1e-6 * c.deflection_loading(c.yield_load()));
  ASSERT_FALSE(r.yields().empty());
  EXPECT_EQ(r.yields().front().bond, 4);
  // The load at the end of the first loading, half-way down the unloading line (its slope) and
  // at the residual deflection (zero).
  EXPECT_NEAR(load_at(r, 1.0), p1, 1e-6 * p1);
  const double d_half = 0.5 * (d1 + d_res);
  const double p_half = p1 * (d_half - d_res) / (d1 - d_res);
  EXPECT_NEAR(load_at(r, 1.5), p_half, 1e-6 * p1);
  EXPECT_NEAR(load_at(r, 2.0), 0.0, 1e-6 * p1);
  // Reloaded to failure: the peak is the failure load, at bond 4.
  EXPECT_NEAR(r.peak_load, c.failure_load(), 1e-6 * c.failure_load());
  EXPECT_NEAR(r.deflection_at_peak, c.deflection_loading(c.failure_load()),
              1e-6 * c.deflection_loading(c.failure_load()));
  ASSERT_EQ(r.failures().size(), 1u);
  EXPECT_EQ(r.failures().front().bond, 4);
  EXPECT_NEAR(r.failures().front().moment, c.m_rupt, 1e-12 * c.m_rupt);
  EXPECT_LT(energy_balance_error(r.final_state), 1e-3);
}

TEST(Equilibrium, LoadControlledChainPastFailureStopsWithTheReason) {
  const Chain c;
  const double p_max = 1.2 * c.failure_load();
  const std::string load = fmt::format(R"(
[[loads]]
stem = "stem"
node = {}
force = [0, 0, {:.17g}]
ramp = {{ times = [0, 3.5], values = [0, 1] }}
)",
                                       kLoadNode, -p_max);
  const CompiledScenario sc = compile_text(chain_toml(load));
  const RunResult r = run(sc);
  EXPECT_THAT(r.stop_reason, HasSubstr("no equilibrium after the failure of bond 4"));
  EXPECT_TRUE(r.stopped_after_failure);
  EXPECT_FALSE(r.interrupted);
  EXPECT_NEAR(r.peak_load, c.failure_load(), 1e-6 * c.failure_load());
  ASSERT_EQ(r.failures().size(), 1u);
  EXPECT_EQ(r.failures().front().bond, 4);
  // Stopped at the failure: t = 3.5 s * P_f / P_max.
  EXPECT_NEAR(r.end_time, 3.5 / 1.2, 1e-6);
}

// The reason is part of the run's checkpoint: resumed from the one written at its end, the run
// reports it again (it ran no step and found no failure of its own).
TEST(Equilibrium, AResumedRunKeepsItsStopReason) {
  const Chain c;
  const std::string load = fmt::format(R"(
[[loads]]
stem = "stem"
node = {}
force = [0, 0, {:.17g}]
ramp = {{ times = [0, 3.5], values = [0, 1] }}
)",
                                       kLoadNode, -1.2 * c.failure_load());
  const CompiledScenario sc = compile_text(chain_toml(load));
  std::optional<RunSnapshot> last;
  RunOptions options;
  options.checkpoint_interval = 0.5;
  options.on_checkpoint = [&last](const RunSnapshot& snapshot) { last = snapshot; };
  const RunResult first = run(sc, options);
  ASSERT_FALSE(first.stop_reason.empty());
  ASSERT_TRUE(last.has_value());
  const RunResult resumed = run(sc, *last);
  EXPECT_EQ(resumed.stop_reason, first.stop_reason);
  EXPECT_EQ(resumed.end_time, first.end_time);
}

TEST(Equilibrium, ALoadedMechanismIsAClearError) {
  // Pinned at one end only (rotations free), a load at the other: no equilibrium.
  const std::string text = R"(
[simulation]
duration = 1
solver = "static"
gravity = [0, 0, 0]
[materials.wood]
youngs_modulus = 1e10
shear_modulus = 6e8
density = 900
modulus_of_rupture = 5e7
elastic_limit_ratio = 0.6
[[stems]]
name = "stem"
material = "wood"
start = [0, 0, 0]
end = [1, 0, 0]
diameter = 0.08
segments = 4
[[supports]]
stem = "stem"
node = 0
fixed = ["x", "y", "z"]
[[loads]]
stem = "stem"
node = -1
force = [0, 0, -100]
ramp = { times = [0, 1], values = [0, 1] }
)";
  const CompiledScenario sc = compile_text(text);
  try {
    run(sc);
    FAIL() << "expected a SimulationError";
  } catch (const SimulationError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no equilibrium at t ="));
    EXPECT_THAT(e.what(), HasSubstr("residual"));
    EXPECT_THAT(e.what(), HasSubstr("Newton iterations"));
  }
}

TEST(Equilibrium, TheSolverKeyIsReadAndCheckedByName) {
  const Chain c;
  const std::string base = chain_toml("");
  std::string text = base;
  text.replace(text.find("solver = \"static\""), 17, "solver = \"quasi\"");
  try {
    parse_scenario(text, "test.toml");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("\"quasi\""));
    EXPECT_THAT(e.what(), HasSubstr("\"dynamic\""));
    EXPECT_THAT(e.what(), HasSubstr("\"static\""));
  }
  EXPECT_EQ(parse_scenario(base, "test.toml").simulation.solver, SolverKind::Static);
  std::string dynamic = base;
  dynamic.replace(dynamic.find("solver = \"static\"\n"), 18, "");
  EXPECT_EQ(parse_scenario(dynamic, "test.toml").simulation.solver, SolverKind::Dynamic);
}

TEST(Equilibrium, FreeBodiesAndInitialVelocitiesAreRefused) {
  const std::string body = chain_toml(R"(
[[bodies]]
name = "weight"
shape = "sphere"
material = "steel"
position = [0.5, 0, 0.2]
radius = 0.05
motion = "free"
density = 7800
)");
  try {
    compile_text(body);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("free body 'weight'"));
    EXPECT_THAT(e.what(), HasSubstr("solver"));
  }
  const std::string velocity = chain_toml(R"(
[[initial_velocities]]
stem = "stem"
velocity = [0, 0, -1]
)");
  try {
    compile_text(velocity);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("initial_velocities"));
  }
}

TEST(Equilibrium, ThreePointBendingPeakMatchesTheDynamicRun) {
  ScenarioSpec spec = parse_scenario_file(std::string(STEMDEM_SOURCE_DIR) + "/examples/three_point_bending.toml");
  spec.output.vtk_interval.reset();
  const RunResult dynamic = run(compile(spec));
  spec.simulation.solver = SolverKind::Static;
  const RunResult stat = run(compile(spec));
  ASSERT_GT(dynamic.peak_load, 0.0);
  EXPECT_NEAR(stat.peak_load, dynamic.peak_load, 1e-3 * dynamic.peak_load);
  // The driven node is at mid-span (x = 0.5 m, node 10 of 20): the stem breaks in one of the two
  // segments there (which one first is a tie that round-off decides).
  ASSERT_FALSE(stat.failures().empty());
  ASSERT_FALSE(dynamic.failures().empty());
  for (const RunResult* r : {&stat, &dynamic})
    EXPECT_THAT(r->failures().front().bond_in_stem, ::testing::AnyOf(9, 10));
}

// A stem made rigid (E = 1e15 Pa) and held at both ends, with a cylinder across it pushed down by
// delta = 1 mm: the stem's surface is the union of its capsules, so the contact force is
// k delta, at a node (two segments and the sphere they share) as between nodes.
TEST(Equilibrium, ACylinderOverANodePushesOnceWithTheLawsForce) {
  for (const double x_nose : {0.5, 0.55}) {  // over node 5; over the middle of segment 5
    const std::string text = fmt::format(R"(
[simulation]
duration = 1.0
solver = "static"
gravity = [0, 0, 0]
[materials.wood]
youngs_modulus = 1e15
density = 500
modulus_of_rupture = 1e12
elastic_limit_ratio = 0.6
[[stems]]
name = "s"
material = "wood"
start = [0, 0, 0]
end = [1, 0, 0]
diameter = 0.1
segments = 10
[[supports]]
stem = "s"
node = 0
fixed = ["x", "y", "z", "rx", "ry", "rz"]
[[supports]]
stem = "s"
node = -1
fixed = ["x", "y", "z", "rx", "ry", "rz"]
[[bodies]]
name = "nose"
shape = "cylinder"
material = "steel"
position = [{}, 0, 0.07]
radius = 0.02
axis = [0, 1, 0]
length = 0.2
motion = "prescribed"
velocity_z = {{ times = [0, 1], values = [-0.001, -0.001] }}
[[contact_laws]]
materials = ["steel", "wood"]
law = "linear"
stiffness = 1e6
restitution = 0.5
friction = 0.0
[output]
history_interval = 0.5
probe = {{ body = "nose", direction = [0, 0, -1] }}
)",
                                         x_nose);
    const RunResult r = run(compile_text(text));
    // delta = 1 mm less the stem's deflection under 1 kN: P L^3 / (192 E I) = 1.1e-9 m in bending
    // and about as much in shear, 1e-6 of delta at most; counted twice at the node it would be 2 kN.
    EXPECT_NEAR(load_at(r, 1.0), 1e6 * 1e-3, 1e-5 * 1e3) << "nose at x = " << x_nose;
  }
}

// The press: supports and nose are cylinders, the stem held only by the contacts along z (the
// load node is held along x and y, as calibration/simulate.cpp does, to take out the rigid
// motions the frictionless rollers leave free).
TEST(Equilibrium, PressThreePointPeakMatchesTheDynamicRun) {
  ScenarioSpec spec = parse_scenario_file(std::string(STEMDEM_SOURCE_DIR) + "/examples/press_three_point.toml");
  spec.output.vtk_interval.reset();
  const RunResult dynamic = run(compile(spec));
  spec.simulation.solver = SolverKind::Static;
  const RunResult stat = run(compile(spec));
  ASSERT_GT(dynamic.peak_load, 0.0);
  EXPECT_NEAR(stat.peak_load, dynamic.peak_load, 1e-3 * dynamic.peak_load);
  // The largest moment is under the nose (x = 0.6 m, node 12): the stem breaks in one of the
  // two segments there (which one first is a tie that round-off decides).
  ASSERT_FALSE(stat.failures().empty());
  ASSERT_FALSE(dynamic.failures().empty());
  for (const RunResult* r : {&stat, &dynamic})
    EXPECT_THAT(r->failures().front().bond_in_stem, ::testing::AnyOf(11, 12));
}

}  // namespace
}  // namespace stemdem
