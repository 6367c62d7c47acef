// The stages anchors and cables (physics/structures.hpp) in whole runs, against closed forms:
//   - a stump (a vertical stem whose base node is anchored) under a slowly ramped horizontal load
//     at its top: the base rotation and the top's deflection of statics (rotational spring plus
//     Timoshenko cantilever, with the weight's moment), the yield at M_y, the plastic slope, the
//     release at phi_f; then it falls over; its reactions balance the loads; the energy balance
//     closes through yield and release;
//   - a short stem hanging on a cable: the static stretch m g / k, a slack cable carries nothing
//     (free fall), the break at the breaking force under a ramped load with its energy released,
//     a cable between two nodes.
// The ramps are slow against the structures' own periods; what they still excite oscillates
// about the static answer, so the rotations and stretches are compared as averages over a few
// periods (a whole number of them, from the closed-form period).
#include "physics/structures.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "physics/step.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"

#include "test_support.hpp"

namespace stemdem {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;  // [m/s^2]

CompiledScenario compile_text(const std::string& text) { return compile(parse_scenario(text, "t.toml")); }

// --- The stump ------------------------------------------------------------------------------------

// A 0.3 m x 1.5 m fresh spruce stump of 6 segments, its base anchored; a horizontal force at its
// top rising at kRate until just after the quasi-static release, then taken off.
constexpr double kE = 13e9, kRho = 900.0, kRadius = 0.15, kHeight = 1.5;  // [Pa], [kg/m^3], [m]
constexpr double kRoot = 2e6, kYield = 2e4, kPlastic = 2e5, kFailure = 0.06;  // anchor
constexpr double kRate = 3125.0;  // [N/s]
constexpr double kLoadEnd = 6.45;  // [s] load taken off from here (release at about 6.4 s)

const std::string kStump = R"([simulation]
duration = 6.7
gravity = [0, 0, -9.81]

[materials.spruce]
youngs_modulus = 13e9
density = 900
modulus_of_rupture = 50e6
elastic_limit_ratio = 0.6

[[stems]]
name = "stump"
material = "spruce"
start = [0, 0, 0]
end = [0, 0, 1.5]
diameter = 0.3
segments = 6

[[anchors]]
stem = "stump"
node = 0
stiffness = 2e6
yield_moment = 2e4
plastic_stiffness = 2e5
failure_rotation = 0.06

[[loads]]
stem = "stump"
node = -1
force = [20156.25, 0, 0]
ramp = { times = [0, 6.45, 6.46], values = [0, 1, 0] }
)";

struct StumpForms {
  double area = kPi * kRadius * kRadius;
  double inertia = kPi * std::pow(kRadius, 4) / 4.0;
  double shear_stiffness = 0.89 * kE / 16.0 * area;  // kappa G A [N]
  double weight = kRho * area * kHeight * kG;       // [N]
  double yield_rotation = kYield / kRoot;            // [rad]

  // The anchor's moment along a monotonic rotation [N·m].
  double law(double phi) const {
    return phi <= yield_rotation ? kRoot * phi : kYield + kPlastic * (phi - yield_rotation);
  }
  // Statics of the stump turned by phi about its base: the anchor holds the load's moment and the
  // weight's, M(phi) = F h cos phi + W h/2 sin phi (the stem's own bending moves the load and the
  // weight by a millimetre: 1e-4 of the moment). Solved for phi by bisection.
  double rotation(double force) const {
    double lo = 0.0, hi = 0.5;
    for (int k = 0; k < 200; ++k) {
      const double mid = 0.5 * (lo + hi);
      const double held = force * kHeight * std::cos(mid) + 0.5 * weight * kHeight * std::sin(mid);
      (law(mid) > held ? hi : lo) = mid;
    }
    return 0.5 * (lo + hi);
  }
  // The force that turns it by phi.
  double force(double phi) const {
    return (law(phi) - 0.5 * weight * kHeight * std::sin(phi)) / (kHeight * std::cos(phi));
  }
  // The top's horizontal displacement: the rigid turn plus the Timoshenko cantilever.
  double top_deflection(double force) const {
    return kHeight * std::sin(rotation(force)) +
           force * std::pow(kHeight, 3) / (3.0 * kE * inertia) + force * kHeight / shear_stiffness;
  }
};

struct StumpSample {
  double time, rotation, top_x, reaction_x, reaction_z, balance_error;
  double imbalance;  // [J] stored + dissipated - initial - work in
};

struct StumpRun {
  CompiledScenario sc;
  std::vector<StumpSample> samples;  // every 8th step while the anchor holds
  State final_state;
  double released_energy = 0.0;      // [J] fracture_released just after the release
  double worst_balance_after_release = 0.0;  // largest energy_balance_error after it
  double inertia = 0.0;              // [kg m^2] of the stump about its base (the lumped model's)
};

const StumpRun& stump_run() {
  static const StumpRun run = [] {
    StumpRun r;
    r.sc = compile_text(kStump);
    const Model& m = r.sc.model;
    for (int n = 0; n < m.node_count(); ++n)
      r.inertia += m.node_mass[n] * m.node_initial_position[n].z() * m.node_initial_position[n].z() +
                   m.node_inertia_transverse[n];
    State s = r.sc.initial_state;
    const NodeIndex top = m.node_count() - 1;
    for (std::int64_t k = 0; k < r.sc.step_count; ++k) {
      step(m, s);
      const AnchorState& a = s.anchors[0];
      if (a.released_time >= 0.0 && r.released_energy == 0.0) r.released_energy = s.energy.fracture_released;
      if (a.released_time >= 0.0)
        r.worst_balance_after_release = std::max(r.worst_balance_after_release, energy_balance_error(s));
      if (k % 8 == 0 && a.released_time < 0.0)
        r.samples.push_back({s.time, a.law.rotation.norm(), s.position[top].x(), a.reaction_force.x(),
                             a.reaction_force.z(), energy_balance_error(s),
                             s.energy.stored() + s.energy.dissipated() - s.initial_energy - s.energy.work_in()});
    }
    r.final_state = s;
    return r;
  }();
  return run;
}

// Mean of a sample's field over [t - w/2, t + w/2].
template <class Field>
double window_mean(const std::vector<StumpSample>& samples, double t, double w, Field field) {
  double sum = 0.0;
  int count = 0;
  for (const StumpSample& s : samples)
    if (std::abs(s.time - t) <= 0.5 * w) {
      sum += field(s);
      ++count;
    }
  EXPECT_GT(count, 100);
  return sum / count;
}

TEST(Stump, ElasticBaseRotationAndTopDeflectionAreThoseOfStatics) {
  const StumpRun& r = stump_run();
  const StumpForms f;
  // Rocking period on the elastic spring: 2 pi sqrt(I / (k - W h/2)), about 0.04 s; 5 of them.
  const double period = 2.0 * kPi * std::sqrt(r.inertia / (kRoot - 0.5 * f.weight * kHeight));
  const double window = 5.0 * period;
  for (const double t : {1.0, 2.0, 3.0, 4.0}) {  // the yield is at 4.27 s
    SCOPED_TRACE(t);
    const double force = kRate * t;
    const double phi = f.rotation(force);
    ASSERT_LT(phi, f.yield_rotation);
    // Elastic: phi = M / k_root, M = F h (+ the weight's share).
    EXPECT_NEAR(phi, force * kHeight / (kRoot - 0.5 * f.weight * kHeight), 1e-4 * phi);
    EXPECT_NEAR(window_mean(r.samples, t, window, [](const StumpSample& s) { return s.rotation; }),
                phi, 2e-3 * phi);
    const double top = f.top_deflection(force);
    // The stem's own cantilever deflection is 16% of the top's: it is in the comparison.
    EXPECT_GT(force * std::pow(kHeight, 3) / (3.0 * kE * f.inertia), 0.15 * top);
    EXPECT_NEAR(window_mean(r.samples, t, window, [](const StumpSample& s) { return s.top_x; }), top,
                3e-3 * top);
    // The anchor holds what the load and the weight put on the stump.
    EXPECT_NEAR(window_mean(r.samples, t, window, [](const StumpSample& s) { return s.reaction_x; }),
                -force, 2e-3 * force);
  }
  // The weight, at all times: averaged over the elastic range (the stem rings along its axis
  // under its weight, applied at once at the start, undamped).
  EXPECT_NEAR(window_mean(r.samples, 2.25, 3.5, [](const StumpSample& s) { return s.reaction_z; }),
              f.weight, 2e-4 * f.weight);
}

TEST(Stump, YieldsAtTheYieldMomentThenFollowsThePlasticSlope) {
  const StumpRun& r = stump_run();
  const StumpForms f;
  const AnchorState& a = r.final_state.anchors[0];
  ASSERT_TRUE(a.law.yielded);
  // Yield where F h cos phi_y + W h/2 sin phi_y = M_y (F = M_y / h but for the weight's share).
  const double yield_time = f.force(f.yield_rotation) / kRate;
  EXPECT_NEAR(f.force(f.yield_rotation), kYield / kHeight, 2e-3 * kYield / kHeight);
  EXPECT_NEAR(a.yield_time, yield_time, 2e-3 * yield_time);
  // Past the yield: M = M_y + k_p (phi - phi_y). Rocking on the plastic slope: about 0.12 s.
  const double period = 2.0 * kPi * std::sqrt(r.inertia / (kPlastic - 0.5 * f.weight * kHeight));
  for (const double t : {4.7, 5.2, 5.7, 6.1}) {
    SCOPED_TRACE(t);
    const double phi = f.rotation(kRate * t);
    ASSERT_GT(phi, 1.2 * f.yield_rotation);
    ASSERT_LT(phi, kFailure);
    EXPECT_NEAR(window_mean(r.samples, t, 2.0 * period, [](const StumpSample& s) { return s.rotation; }),
                phi, 3e-3 * phi);
  }
}

TEST(Stump, IsUprootedAtTheFailureRotationAndFallsOver) {
  const StumpRun& r = stump_run();
  const StumpForms f;
  const AnchorState& a = r.final_state.anchors[0];
  ASSERT_TRUE(a.law.released);
  const double release_time = f.force(kFailure) / kRate;
  ASSERT_LT(release_time, kLoadEnd);
  EXPECT_NEAR(a.released_time, release_time, 3e-3 * release_time);
  EXPECT_NEAR(a.peak_rotation, kFailure, 1e-4 * kFailure);
  const double m_f = f.law(kFailure);  // 30 kN m
  EXPECT_NEAR(a.peak_moment, m_f, 1e-4 * m_f);
  // What the spring held went to fracture_released (the twist is nil: a load in one plane).
  EXPECT_NEAR(r.released_energy, m_f * m_f / (2.0 * kRoot), 1e-3 * m_f * m_f / (2.0 * kRoot));
  EXPECT_EQ(a.law.moment, Vec2::Zero());
  EXPECT_EQ(a.reaction_force, Vec3::Zero());
  // Let go: the base moves, and the stump keeps turning: it falls over.
  const Model& m = r.sc.model;
  const State& s = r.final_state;
  const NodeIndex top = m.node_count() - 1;
  EXPECT_GT((s.position[0] - m.node_initial_position[0]).norm(), 0.01);
  const Vec3 axis = s.position[top] - s.position[0];
  const double tilt = std::atan2(std::hypot(axis.x(), axis.y()), axis.z());
  EXPECT_GT(tilt, 3.0 * kFailure);
  // The plastic work of the anchor: the area of its curve less what it stored, at release.
  const double area = 0.5 * kYield * f.yield_rotation + 0.5 * (kYield + m_f) * (kFailure - f.yield_rotation);
  EXPECT_NEAR(a.law.plastic_work, area - m_f * m_f / (2.0 * kRoot), 2e-3 * area);
}

TEST(Stump, EnergyBalanceClosesThroughYieldAndRelease) {
  const StumpRun& r = stump_run();
  double worst = 0.0;
  double worst_absolute = 0.0;
  for (const StumpSample& s : r.samples) {
    worst_absolute = std::max(worst_absolute, std::abs(s.imbalance));
    if (s.time > 0.1) worst = std::max(worst, s.balance_error);
  }
  EXPECT_LT(worst_absolute, 1e-6);  // [J], of the 1.4 kJ the load put in up to the release
  EXPECT_LT(worst, 1e-5);  // relative to the work in, from when there is some (0.1 s: 0.3 J)
  // Let go at once, the base node jolts the stem's highest modes (ω dt up to 0.4): the balance
  // then carries the integrator's bounded error on their energy, about 0.1 J of the 1.4 to 21 kJ
  // put in, as after a bond's failure (docs/model.md section 6).
  EXPECT_LT(r.worst_balance_after_release, 2e-4);
  EXPECT_LT(energy_balance_error(r.final_state), 1e-5);  // at the end, 0.2 s after the release
  const EnergyLedger& e = r.final_state.energy;
  EXPECT_GT(e.plastic_work, 0.0);
  EXPECT_GT(e.fracture_released, 0.0);
  EXPECT_EQ(e.work_prescribed, 0.0);  // a node held at rest: its reaction does no work
}

// --- The cables ------------------------------------------------------------------------------------

// A 10 cm x 0.4 m stem of one segment hanging from its top node on a cable to (0, 0, 0.5);
// `extra` adds to the scenario, `duration` [s].
std::string hanging(double duration, double local_damping, const std::string& cable_keys,
                    const std::string& extra = "") {
  return fmt::format(R"([simulation]
duration = {}
local_damping = {}

[materials.spruce]
youngs_modulus = 13e9
density = 900
modulus_of_rupture = 50e6
elastic_limit_ratio = 0.6

[[stems]]
name = "mass"
material = "spruce"
start = [0, 0, 0]
end = [0, 0, -0.4]
diameter = 0.1
segments = 1

[[cables]]
stem = "mass"
node = 0
anchor_point = [0, 0, 0.5]
{}
{})",
                     duration, local_damping, cable_keys, extra);
}

constexpr double kHangingMass = kRho * kPi * 0.05 * 0.05 * 0.4;  // [kg] 2.83

// The cable's stretch [m]: its length less the rest length.
double stretch(const Model& m, const State& s, std::size_t c) {
  const CableParams& p = m.cables[c];
  const Vec3 end = p.to_node >= 0 ? s.position[p.to_node] : p.anchor_point;
  return (end - s.position[p.node]).norm() - p.rest_length;
}

TEST(Cable, AHangingMassStretchesItByMgOverK) {
  const double k = 2e4;  // [N/m]: period 2 pi sqrt(m / k) = 0.075 s
  const CompiledScenario sc = compile_text(hanging(2.0, 0.5, "stiffness = 2e4\nbreaking_force = 1e4"));
  ASSERT_EQ(sc.model.cables.size(), 1u);
  EXPECT_DOUBLE_EQ(sc.model.cables[0].rest_length, 0.5);  // the initial distance
  const RunResult r = run(sc);
  const double expected = kHangingMass * kG / k;  // 1.39 mm
  EXPECT_NEAR(stretch(sc.model, r.final_state, 0), expected, 1e-4 * expected);
  EXPECT_NEAR(r.final_state.cables[0].force, kHangingMass * kG, 1e-4 * kHangingMass * kG);
  EXPECT_FALSE(r.final_state.cables[0].broken);
  EXPECT_EQ(r.final_state.cables[0].broken_time, -1.0);
  // Its spring is counted as elastic_normal: (m g)^2 / (2 k).
  const double bond_normal = 0.5 * sc.model.bonds[0].k_normal *
                             std::pow(r.final_state.bonds[0].axial_strain * sc.model.bonds[0].rest_length, 2);
  EXPECT_NEAR(r.final_state.energy.elastic_normal - bond_normal, 0.5 * k * expected * expected,
              1e-3 * 0.5 * k * expected * expected);
  // (The energy balance of a cable is tested undamped below: Cundall damping's own accounting
  // is approximate.)
}

TEST(Cable, ReleasedUnstretchedItSwingsToTwiceTheStaticStretch) {
  // Undamped, over the first swing (half a period, 0.037 s): 2 m g / k at the bottom, as a mass
  // on a spring (the stem's own axial stiffness is 10^4 times the cable's).
  const CompiledScenario sc = compile_text(hanging(0.05, 0.0, "stiffness = 2e4\nbreaking_force = 1e4"));
  const RunResult r = run(sc);
  EXPECT_NEAR(r.final_state.cables[0].peak_force, 2.0 * kHangingMass * kG, 1e-3 * kHangingMass * kG);
  EXPECT_LT(energy_balance_error(r.final_state), 1e-6);
}

TEST(Cable, ABilateralLinkBelowAMassIsCompressedByMgOverK) {
  // The same stem standing on a link to (0, 0, -0.5) below its top node (vertical: it stays so by
  // symmetry): pushed by m g, shortened by m g / k; a tension-only cable would carry nothing.
  std::string text = hanging(2.0, 0.5, "stiffness = 2e4\nbreaking_force = 1e4\nbilateral = true");
  text.replace(text.find("anchor_point = [0, 0, 0.5]"), 26, "anchor_point = [0, 0, -0.5]");
  const CompiledScenario sc = compile_text(text);
  ASSERT_TRUE(sc.model.cables[0].bilateral);
  const RunResult r = run(sc);
  const double k = 2e4, expected = kHangingMass * kG / k;
  EXPECT_NEAR(stretch(sc.model, r.final_state, 0), -expected, 1e-4 * expected);
  EXPECT_NEAR(r.final_state.cables[0].force, -kHangingMass * kG, 1e-4 * kHangingMass * kG);
  // Released at its rest length, it overshot on the first push: at most to 2 m g (undamped).
  EXPECT_GT(r.final_state.cables[0].peak_force, kHangingMass * kG);
  EXPECT_LE(r.final_state.cables[0].peak_force, 2.0 * kHangingMass * kG * (1.0 + 1e-3));
  EXPECT_FALSE(r.final_state.cables[0].broken);
}

TEST(Cable, SlackCarriesNothing) {
  // 0.1 m of slack: the stem falls freely until t = sqrt(2 * 0.1 / g) = 0.143 s.
  const CompiledScenario sc =
      compile_text(hanging(0.12, 0.0, "stiffness = 2e4\nbreaking_force = 1e4\nrest_length = 0.6"));
  State s = sc.initial_state;
  for (std::int64_t k = 0; k < sc.step_count; ++k) {
    step(sc.model, s);
    ASSERT_EQ(s.cables[0].force, 0.0) << s.time;
  }
  EXPECT_NEAR(s.position[0].z(), -0.5 * kG * s.time * s.time, 1e-9);
  EXPECT_EQ(s.cables[0].peak_force, 0.0);
  EXPECT_LT(energy_balance_error(s), 1e-9);
}

TEST(Cable, BreaksAtItsBreakingForceUnderARampedLoad) {
  // Settled by 0.5 s, then pulled down at 100 N/s: the tension m g + F(t) reaches 100 N at
  // t = 0.5 + (100 - m g) / 100 = 1.22 s. The cable's period is 2 pi sqrt(m / k) = 0.024 s.
  const double k = 2e5, breaking = 100.0, rate = 100.0, start = 0.5;
  const CompiledScenario sc = compile_text(hanging(
      1.4, 0.3, "stiffness = 2e5\nbreaking_force = 100",
      "\n[[loads]]\nstem = \"mass\"\nnode = -1\nforce = [0, 0, -100]\n"
      "ramp = { times = [0.5, 1.5], values = [0, 1] }\n"));
  const RunResult r = run(sc);
  const CableState& c = r.final_state.cables[0];
  ASSERT_TRUE(c.broken);
  const double expected = start + (breaking - kHangingMass * kG) / rate;
  // Within a period of the quasi-static time (the ramp's start still swings it).
  EXPECT_NEAR(c.broken_time, expected, 2.0 * kPi * std::sqrt(kHangingMass / k));
  EXPECT_GE(c.peak_force, breaking);
  EXPECT_LT(c.peak_force, 1.01 * breaking);
  EXPECT_EQ(c.force, 0.0);
  // What it held went to fracture_released: F_b^2 / (2 k).
  EXPECT_NEAR(r.final_state.energy.fracture_released, breaking * breaking / (2.0 * k),
              0.02 * breaking * breaking / (2.0 * k));
  // Broken, the stem falls: it is below where it hung by far more than the stretch.
  EXPECT_LT(r.final_state.position[0].z(), -0.05);
  EXPECT_LT(energy_balance_error(r.final_state), 1e-4);
}

TEST(Cable, BetweenTwoNodesCarriesTheLowerMass) {
  // A second stem hangs from the first's bottom node on a node-to-node cable: the upper cable
  // carries both weights, the lower one the lower stem's.
  const std::string lower = R"(
[[stems]]
name = "lower"
material = "spruce"
start = [0, 0, -0.5]
end = [0, 0, -0.9]
diameter = 0.1
segments = 1

[[cables]]
stem = "lower"
node = 0
to_stem = "mass"
to_node = -1
stiffness = 1e4
breaking_force = 1e4
)";
  const CompiledScenario sc = compile_text(hanging(2.0, 0.3, "stiffness = 2e4\nbreaking_force = 1e4", lower));
  ASSERT_EQ(sc.model.cables.size(), 2u);
  EXPECT_EQ(sc.model.cables[1].to_node, 1);
  EXPECT_DOUBLE_EQ(sc.model.cables[1].rest_length, 0.1);
  const RunResult r = run(sc);
  const double w = kHangingMass * kG;
  EXPECT_NEAR(r.final_state.cables[0].force, 2.0 * w, 1e-4 * w);
  EXPECT_NEAR(r.final_state.cables[1].force, w, 1e-4 * w);
  EXPECT_NEAR(stretch(sc.model, r.final_state, 1), w / 1e4, 1e-4 * w / 1e4);
  EXPECT_LT(energy_balance_error(r.final_state), 1e-4);
}

}  // namespace
}  // namespace stemdem
