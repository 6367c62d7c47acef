// Tests of the built-in recorders (run/recorders.hpp): the history columns, the first yield from
// the step's yield events at the time beam-free arithmetic gives, the elastic slope, the body
// impact figures against the history they were sampled with.
#include "run/recorders.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "physics/energy_terms.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"

#include "physics_fixtures.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

using test::breaking_bond;
using test::clamped_beam;

ScenarioSpec cantilever(double duration, double force = 1000.0) {
  return test::probed_cantilever(duration, force);
}

TEST(HistoryRecorder, RunHistoryHasTimeProbeReactionAndEnergyColumns) {
  const CompiledScenario sc = compile(cantilever(1e-3));
  const RunResult r = run(sc);
  const HistoryTable& t = r.history;
  ASSERT_EQ(t.names.size(), t.units.size());
  EXPECT_EQ(t.names[0], "time");
  EXPECT_EQ(t.units[0], "s");
  EXPECT_EQ(t.units[t.column("load")], "N");
  EXPECT_EQ(t.units[t.column("deflection")], "m");
  for (const char* axis : {"x", "y", "z"})
    EXPECT_EQ(t.units[t.column(std::string("reaction_beam_node0_") + axis)], "N");
  for (const EnergyTerm& term : kEnergyTerms)  // every term of the ledger's table, in J
    EXPECT_EQ(t.units[t.column(std::string("energy_") + term.name)], "J") << term.name;
  EXPECT_NO_THROW(t.column("energy_balance_error"));
  EXPECT_NO_THROW(t.column("broken_bonds"));
  EXPECT_EQ(t.values.size(), t.row_count() * t.column_count());
}

// Rigid bodies alone: a rock falling onto a plane. Every row has a value for every column (there
// is no stem under the rock, so no deflection_under_ column), and the rock's columns are there.
TEST(HistoryRecorder, BodiesAloneHaveAValueInEveryColumn) {
  const CompiledScenario sc = compile(parse_scenario(R"([simulation]
duration = 0.01

[[bodies]]
name = "ground"
shape = "plane"
material = "soil"
position = [0, 0, 0]
normal = [0, 0, 1]

[[bodies]]
name = "rock"
shape = "sphere"
material = "granite"
position = [0, 0, 0.2]
radius = 0.1
motion = "free"
density = 2700
angular_velocity = [0, 1, 0]

[[contact_laws]]
materials = ["granite", "soil"]
law = "linear"
stiffness = 1e7

[output]
history_interval = 1e-3
)", "rock.toml"));
  const RunResult r = run(sc);
  const HistoryTable& t = r.history;
  EXPECT_EQ(t.values.size(), t.row_count() * t.column_count());
  ASSERT_EQ(t.row_count(), 11u);
  EXPECT_EQ(t.at(10, 0), r.final_state.time);
  EXPECT_EQ(t.at(10, t.column("energy_balance_error")), energy_balance_error(r.final_state));
  EXPECT_EQ(t.at(10, t.column("body_rock_velocity_z")), r.final_state.body_velocity[1].z());
  EXPECT_EQ(t.at(0, t.column("body_rock_angular_velocity_y")), 1.0);
  EXPECT_THROW(t.column("deflection_under_rock"), std::out_of_range);
}

TEST(HistoryRecorder, TheTypedCurvesAreTheColumnsOfTheTable) {
  const RunResult r = run(compile(cantilever(2e-3)));
  EXPECT_EQ(r.curves.time, r.history.series("time"));
  EXPECT_EQ(r.curves.load, r.history.series("load"));
  EXPECT_EQ(r.curves.deflection, r.history.series("deflection"));
  EXPECT_EQ(r.curves.max_utilisation, r.history.series("max_utilisation"));
}

// The guided bond turned at 1 rad/s: it yields when its rotation reaches M_Elast / k_Elast, so
// the first yield event comes at that time, rounded up to the step.
TEST(ProbeRecorder, FirstYieldIsTheStepWhereTheRotationReachesTheElasticLimit) {
  const CompiledScenario sc = compile(breaking_bond(0.02));
  const TrilinearParams& law = sc.model.bonds[0].bending;
  const double theta_el = law.m_elast / law.k_elast;  // [rad] = [s] at 1 rad/s
  const double dt = sc.model.time_step;
  const RunResult r = run(sc);
  ASSERT_EQ(r.yields().size(), 1u);  // one bond, one first yield
  const YieldEvent& y = r.yields().front();
  EXPECT_EQ(y.bond, 0);
  EXPECT_EQ(y.moment, law.m_elast);
  EXPECT_GE(y.time, theta_el * (1.0 - 1e-9));
  EXPECT_LE(y.time, theta_el + dt * (1.0 + 1e-9));
  EXPECT_EQ(r.first_yield_time, y.time);
  ASSERT_EQ(r.failures().size(), 1u);
  EXPECT_GT(r.failures().front().time, y.time);
}

// The quasi-static three-point test is linear up to its first yield: the probe's deflection at
// the first yield is its load then over the elastic stiffness (the slope fitted over 5-50 % of
// that first loading), to the curvature of the slow, nearly static approach.
TEST(ProbeRecorder, DeflectionAtFirstYieldIsItsLoadOverTheElasticStiffness) {
  const std::string path = test::example_path("three_point_bending.toml").string();
  ScenarioSpec spec = parse_scenario(test::read_text(path), path);
  spec.simulation.duration = 0.2;  // past the first yield (about 0.14 s), before the peak
  const RunResult r = run(compile(spec));
  ASSERT_GE(r.first_yield_time, 0.0) << "it yields";
  ASSERT_GT(r.elastic_stiffness, 0.0);
  EXPECT_GT(r.first_yield_deflection, 0.0);
  EXPECT_NEAR(r.first_yield_deflection, r.first_yield_load / r.elastic_stiffness,
              0.01 * r.first_yield_deflection);
}

TEST(ProbeRecorder, ABondYieldsOnceThroughUnloadingAndReloading) {
  const std::string path = test::example_path("single_bond_cyclic.toml").string();
  const RunResult r = run(compile(parse_scenario(test::read_text(path), path)));
  EXPECT_EQ(r.yields().size(), 1u);
  EXPECT_EQ(r.failures().size(), 1u);
}

TEST(InitialSlope, IsTheExactSlopeOfALinearFirstLoadingBetween5And50Percent) {
  // load = 3e5 d + 7 between 5 % and 50 % of the end deflection; other rows off the line.
  std::vector<double> d, load;
  for (int k = 0; k <= 100; ++k) {
    const double x = 1e-4 * k;  // [m], end deflection 0.01 m
    d.push_back(x);
    const bool inside = x >= 0.05 * 0.01 && x <= 0.5 * 0.01;
    load.push_back(inside ? 3e5 * x + 7.0 : 1e9);
  }
  EXPECT_NEAR(initial_slope(load, d, d.size()), 3e5, 3e5 * 1e-9);
  EXPECT_EQ(initial_slope(load, d, 0), 0.0);
  EXPECT_EQ(initial_slope(load, d, 3), 0.0);  // fewer than three rows in the range
}

TEST(BodyImpactRecorder, TheFiguresAreThoseOfTheBodyColumnsOfTheHistory) {
  const std::string path = test::example_path("drop_weight_impact.toml").string();
  const CompiledScenario sc = compile(parse_scenario(test::read_text(path), path));
  const RunResult r = run(sc);
  ASSERT_EQ(r.bodies.size(), 1u);
  const BodyImpact& b = r.bodies.front();
  const HistoryTable& h = r.history;
  const std::vector<double> t = h.series("time");
  const std::vector<double> fx = h.series("body_impactor_force_x"),
                            fy = h.series("body_impactor_force_y"),
                            fz = h.series("body_impactor_force_z");
  const std::vector<double> under = h.series("deflection_under_impactor");
  double peak = 0.0, start = -1.0, end = -1.0, deepest = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double f = std::hypot(fx[k], fy[k], fz[k]);
    peak = std::max(peak, f);
    if (f > 0.0) {
      if (start < 0.0) start = t[k];
      end = t[k];
    }
    deepest = std::max(deepest, under[k]);
  }
  EXPECT_NEAR(b.peak_contact_force, peak, 1e-12 * peak);
  // The contact is timed at every step: it starts at or before the first row with a force (within
  // a history interval) and ends after the last one (within a history interval).
  const double interval = sc.history_interval;  // [s]
  EXPECT_LE(b.contact_start, start);
  EXPECT_GT(b.contact_start, start - interval - 1e-12);
  EXPECT_GE(b.contact_end, end);
  EXPECT_LT(b.contact_end, end + interval + 1e-12);
  EXPECT_EQ(b.contact_duration, b.contact_end - b.contact_start);
  EXPECT_EQ(b.max_stem_deflection_under, deepest);
  EXPECT_GT(b.contact_duration, 0.0);
  // The energy it gave: kinetic energy lost plus gravity's work on it, 0.5 m v^2 from the
  // velocities of the history.
  const double vz0 = h.series("body_impactor_velocity_z").front();
  const double vz1 = h.series("body_impactor_velocity_z").back();
  const double dz = h.series("body_impactor_displacement_z").back();
  const double given = 0.5 * b.mass * (vz0 * vz0 - vz1 * vz1) + b.mass * sc.model.gravity.z() * dz;
  EXPECT_NEAR(b.energy_transferred, given, 1e-9 * std::abs(given));
}

// A simply supported beam pressed at two nodes (4 and 6 of 10 segments) by two drives of the
// same displacement, relaxed by local damping to rest. At rest the beam is in equilibrium: the
// drives' summed reaction equals the supports' summed reaction (the summed probe over both
// supports), and each is the sum of the history's reaction columns of its nodes. The deflection
// of the pressed pair is the prescribed displacement. An extra probe defined as the main one
// gives the same column and peak.
constexpr const char* kTwoPointBending = R"([simulation]
duration = 0.2
gravity = [0, 0, 0]
local_damping = 0.7

[materials.wood]
youngs_modulus = 13e9
density = 900
modulus_of_rupture = 51e6
elastic_limit_ratio = 0.6
alpha_nl = 0.2
alpha_unld = 1.2

[[stems]]
name = "beam"
material = "wood"
start = [0, 0, 0]
end = [1, 0, 0]
diameter = 0.08
segments = 10

[[supports]]
stem = "beam"
node = 0
fixed = ["x", "y", "z", "rx"]

[[supports]]
stem = "beam"
node = -1
fixed = ["y", "z"]

[[motions]]
stem = "beam"
node = 4
dof = "z"
displacement = { times = [0, 0.05, 0.2], values = [0, -0.001, -0.001] }

[[motions]]
stem = "beam"
node = 6
dof = "z"
displacement = { times = [0, 0.05, 0.2], values = [0, -0.001, -0.001] }

[output]
history_interval = 1e-3
probe = { stem = "beam", nodes = [4, 6], direction = [0, 0, -1] }

[[output.probes]]
name = "supports"
stem = "beam"
nodes = [0, -1]
direction = [0, 0, 1]

[[output.probes]]
name = "same"
stem = "beam"
nodes = [6, 4]
direction = [0, 0, -2]
)";

TEST(ProbeRecorder, ASummedProbeOverTheDrivesCarriesWhatTheSupportsCarry) {
  const CompiledScenario sc = compile(parse_scenario(kTwoPointBending, "two_point.toml"));
  const RunResult r = run(sc);
  const HistoryTable& t = r.history;
  EXPECT_EQ(t.units[t.column("load_supports")], "N");
  EXPECT_EQ(t.units[t.column("deflection_supports")], "m");
  const std::size_t last = t.row_count() - 1;
  const double drives = t.at(last, t.column("load"));
  const double supports = t.at(last, t.column("load_supports"));
  ASSERT_GT(drives, 100.0);  // the beam is loaded
  EXPECT_NEAR(drives, supports, 1e-6 * drives) << "equilibrium at rest";
  // Each summed load is the sum of its nodes' reaction columns, along its direction.
  for (std::size_t row = 0; row < t.row_count(); ++row) {
    const double z4 = t.at(row, t.column("reaction_beam_node4_z"));
    const double z6 = t.at(row, t.column("reaction_beam_node6_z"));
    const double z0 = t.at(row, t.column("reaction_beam_node0_z"));
    const double z10 = t.at(row, t.column("reaction_beam_node10_z"));
    EXPECT_NEAR(t.at(row, t.column("load")), -(z4 + z6), 1e-12 * (std::abs(z4) + std::abs(z6)));
    EXPECT_NEAR(t.at(row, t.column("load_supports")), z0 + z10,
                1e-12 * (std::abs(z0) + std::abs(z10)));
  }
  // The pressed nodes move as driven: their mean displacement is the prescribed one, 1 mm.
  EXPECT_NEAR(t.at(last, t.column("deflection")), 1e-3, 1e-15);
  EXPECT_NEAR(t.at(last, t.column("deflection_supports")), 0.0, 1e-15);
  // Defined alike (other node order, a longer direction): the same curve and peak.
  EXPECT_EQ(t.series("load_same"), t.series("load"));
  EXPECT_EQ(t.series("deflection_same"), t.series("deflection"));
  ASSERT_EQ(r.probes.size(), 2u);
  EXPECT_EQ(r.probes[0].name, "supports");
  EXPECT_EQ(r.probes[1].name, "same");
  EXPECT_EQ(r.probes[1].peak_load, r.peak_load);
  EXPECT_EQ(r.probes[1].deflection_at_peak, r.deflection_at_peak);
  EXPECT_GE(r.probes[0].peak_load, supports);
}

// Without [[output.probes]] there are no extra columns: load and deflection are followed by the
// reactions, as always.
TEST(HistoryRecorder, NoExtraProbesNoExtraColumns) {
  const CompiledScenario sc = compile(cantilever(1e-4));
  const RunResult r = run(sc);
  EXPECT_EQ(r.history.names[3].rfind("reaction_", 0), 0u) << r.history.names[3];
  EXPECT_TRUE(r.probes.empty());
}

// [output] bond_history_interval: a bond sample at t = 0 and at the first history row at or
// after each multiple of the interval; a run of 10 intervals has 11 rows, 1 ms apart (to within
// the time step where the history rows fall), whatever the history rows. Absent: one per history
// row, as the history.
TEST(BondSampleRecorder, AnIntervalThinsTheRowsToDurationOverInterval) {
  for (const double history_interval : {1e-4, 2.5e-4}) {
    ScenarioSpec spec = cantilever(1e-2);
    spec.output.history_interval = history_interval;
    const CompiledScenario plain = compile(spec);
    const double dt = plain.model.time_step;  // [s]
    const RunResult every = run(plain);
    EXPECT_EQ(every.bond_history.row_count(), every.history.row_count());
    spec.output.bond_history_interval = 1e-3;
    const RunResult r = run(compile(spec));
    const HistoryTable& t = r.bond_history;
    ASSERT_EQ(t.row_count(), 11u) << "history every " << history_interval << " s";
    for (std::size_t row = 0; row < t.row_count(); ++row)
      EXPECT_NEAR(t.at(row, 0), 1e-3 * static_cast<double>(row), dt) << row;
    // The samples are those of the full record at the same times.
    for (std::size_t row = 0; row < t.row_count(); ++row)
      for (std::size_t k = 0; k < every.bond_history.row_count(); ++k)
        if (every.bond_history.at(k, 0) == t.at(row, 0))
          for (std::size_t c = 1; c < t.column_count(); ++c)
            EXPECT_EQ(t.at(row, c), every.bond_history.at(k, c));
  }
}

// Switched off: no samples, an empty table.
TEST(BondSampleRecorder, SwitchedOffRecordsNothing) {
  ScenarioSpec spec = cantilever(1e-3);
  spec.output.bond_history = false;
  const RunResult r = run(compile(spec));
  EXPECT_EQ(r.bond_history.column_count(), 0u);
  EXPECT_TRUE(r.bond_history.values.empty());
  EXPECT_GT(r.history.row_count(), 1u);  // the rest is recorded as always
}

// A sphere thrown at 1 m/s onto a plane without gravity, on a linear undamped contact: it touches
// for half a period of the contact spring, pi sqrt(m / k) (m = 4/3 pi r^3 rho = 11.31 kg,
// k = 1e7 N/m: 3.341 ms). Timed at the steps, the measured duration is that within one time step,
// whether the history has 3 rows during the contact or 300.
TEST(BodyImpactRecorder, ContactDurationIsHalfThePeriodOfTheContactSpring) {
  const std::string doc = R"([simulation]
duration = 0.01
gravity = [0, 0, 0]

[[bodies]]
name = "ground"
shape = "plane"
material = "soil"
position = [0, 0, 0]
normal = [0, 0, 1]

[[bodies]]
name = "ball"
shape = "sphere"
material = "granite"
position = [0, 0, 0.102]
radius = 0.1
motion = "free"
density = 2700
velocity = [0, 0, -1]

[[contact_laws]]
materials = ["granite", "soil"]
law = "linear"
stiffness = 1e7
restitution = 1

[output]
history_interval = HISTORY
)";
  const double mass = 4.0 / 3.0 * std::numbers::pi * 0.1 * 0.1 * 0.1 * 2700.0;  // [kg]
  const double closed_form = std::numbers::pi * std::sqrt(mass / 1e7);          // [s]
  for (const char* history : {"1e-3", "1e-5"}) {
    const CompiledScenario sc =
        compile(parse_scenario(test::replaced(doc, "HISTORY", history), "ball.toml"));
    const RunResult r = run(sc);
    ASSERT_EQ(r.bodies.size(), 1u);
    const BodyImpact& b = r.bodies.front();
    const double dt = sc.model.time_step;  // [s]
    ASSERT_LT(dt, 0.05 * closed_form);
    EXPECT_NEAR(b.contact_duration, closed_form, dt) << "history every " << history << " s";
    // It meets the plane after falling the 2 mm gap at 1 m/s.
    EXPECT_NEAR(b.contact_start, 2e-3, dt) << history;
    EXPECT_EQ(b.contact_end - b.contact_start, b.contact_duration);
    EXPECT_NEAR(r.final_state.body_velocity[1].z(), 1.0, 1e-3) << "it rebounds elastically";
  }
}

}  // namespace
}  // namespace stemdem
