// The per-stem impact ledger (physics/stem_impacts.hpp) in whole runs:
//   - a rock (a 0.4 m granite sphere, 89 kg, on the ground) thrown at mid-span of a 0.2 m x 4 m spruce log that lies on
//     the ground against the fronts of two anchored stumps 3 m apart:
//       * each per-stem term summed over the stems (plus the bucket of contacts without a stem)
//         is the ledger's term;
//       * the rock's budget closes: its energy lost, from its own motion (kinetic at the start +
//         the work of gravity on it, m g . (x_end - x_0), - kinetic at the end), is what the stems
//         took plus what it lost to the ground, within 1 %;
//       * what the stems took is where it went in them: summed over the stems, elastic now +
//         kinetic now + plastic + damping + fracture = taken + the work of gravity on the stems
//         + what the ground's contacts gave back - the contact springs' energy, within 1 %;
//       * the log breaks above a threshold that a closed form brackets: bending the log, simply
//         supported on the stumps (span L), elastically to M_Rupt at mid-span under a central
//         load takes E_R = M_Rupt^2 L / (6 E I) = MOR^2 pi r^2 L / (24 E) (beam theory: the
//         load F = 4 M / L, the deflection F L^3 / (48 E I), E = F delta / 2); the trilinear
//         law's plasticity only adds to it. A rock with 0.2 E_R cannot break it (the bound is
//         conservative by 5: a short impact bends a shorter length); one with 10 E_R does.
//       * the verdict (docs/model.md section 12) changes with it, judged along the rock's travel
//         (the plane is level: downhill_direction given) against the stumps' fronts, with a
//         rolling resistance on the soil: at 0.2 E_R the rock rebounds and is stopped, nothing
//         broken; at 10 E_R it breaks the log and passed, crossing the line after the first
//         bond failure.
//   - the same rock into the log alone, clamped at both ends, without gravity: nothing else gives
//     or takes, so per stem: elastic now + kinetic now + plastic + damping + fracture + the
//     contact springs' energy = what the rock lost to it, within 1 %.
#include "physics/stem_impacts.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "physics/energy_terms.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"

#include "test_support.hpp"

namespace stemdem {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kE = 13e9, kMor = 51e6;       // [Pa] the log's wood
constexpr double kLogRadius = 0.1;             // [m]
constexpr double kSpan = 3.0;                  // [m] between the stumps' axes
constexpr double kRockRadius = 0.2, kRockDensity = 2650.0;  // [m], [kg/m^3]

const double kRockMass = kRockDensity * 4.0 / 3.0 * kPi * std::pow(kRockRadius, 3);  // [kg]
// [J] the log bent elastically to M_Rupt at mid-span, simply supported over the span.
const double kBreakEnergy = kMor * kMor * kPi * kLogRadius * kLogRadius * kSpan / (24.0 * kE);

const char* kMaterials = R"(
[materials.log_wood]
youngs_modulus = 13e9
shear_modulus = 0.8125e9
density = 900
modulus_of_rupture = 51e6
elastic_limit_ratio = 0.6
alpha_nl = 0.2
alpha_unld = 1.2

[materials.log_wood.damping]
bending = 0.02

[materials.stump_wood]
youngs_modulus = 13e9
shear_modulus = 0.8125e9
density = 900
modulus_of_rupture = 51e6
elastic_limit_ratio = 0.6

[[stems]]
name = "log"
material = "log_wood"
start = [0, -2, 0.1]
end = [0, 2, 0.1]
diameter = 0.2
segment_length = 0.25

[[contact_laws]]
materials = ["granite", "log_wood"]
law = "linear"
stiffness = 1e8
restitution = 0.3
friction = 0.5
)";

// The rock, touching the ground, its centre 5 cm from touching the log, thrown at v [m/s]
// towards +x; or (free = false) a fixed sphere in its place (a model without a rock).
std::string rock_block(double v, bool free) {
  const double x = -(2.0 * std::sqrt(kLogRadius * kRockRadius) + 0.05);  // [m]
  return free ? fmt::format(R"(
[[bodies]]
name = "rock"
shape = "sphere"
material = "granite"
motion = "free"
position = [{}, 0, {}]
radius = {}
density = {}
velocity = [{}, 0, 0]
)", x, kRockRadius, kRockRadius, kRockDensity, v)
              : fmt::format(R"(
[[bodies]]
name = "rock"
shape = "sphere"
material = "granite"
motion = "fixed"
position = [{}, 0, {}]
radius = {}
)", x, kRockRadius, kRockRadius);
}

// The log on the ground against two stumps (no contact law between the stumps and the soil: their
// anchors hold them), the rock at v [m/s] towards +x, 5 cm from the log.
std::string stumps_scenario(double v, bool free = true) {
  return fmt::format(R"([simulation]
duration = 0.12
gravity = [0, 0, -9.81]
{}
[[stems]]
name = "stump_left"
material = "stump_wood"
start = [0.2, -1.5, 0]
end = [0.2, -1.5, 0.8]
diameter = 0.2
segments = 4

[[stems]]
name = "stump_right"
material = "stump_wood"
start = [0.2, 1.5, 0]
end = [0.2, 1.5, 0.8]
diameter = 0.2
segments = 4

[[anchors]]
stem = "stump_left"
node = 0
stiffness = 1e7
yield_moment = 1e5
plastic_stiffness = 1e6
failure_rotation = 0.2

[[anchors]]
stem = "stump_right"
node = 0
stiffness = 1e7
yield_moment = 1e5
plastic_stiffness = 1e6
failure_rotation = 0.2

[[bodies]]
name = "ground"
shape = "plane"
material = "soil"
position = [0, 0, 0]
normal = [0, 0, 1]

{}
[[contact_laws]]
materials = ["log_wood", "stump_wood"]
law = "linear"
stiffness = 1e8
restitution = 0.3
friction = 0.5

[[contact_laws]]
materials = ["log_wood", "soil"]
law = "linear"
stiffness = 1e7
restitution = 0.3
friction = 0.6

[[contact_laws]]
materials = ["granite", "soil"]
law = "linear"
stiffness = 1e8
restitution = 0.3
friction = 0.6

[output]
history_interval = 0.01
)",
                     kMaterials, rock_block(v, free));
}

// The log alone, clamped at both ends (the span L = 4 m), no gravity, no ground.
std::string clamped_scenario(double v) {
  return fmt::format(R"([simulation]
duration = 0.12
gravity = [0, 0, 0]
{}
[[supports]]
stem = "log"
node = 0
fixed = ["all"]

[[supports]]
stem = "log"
node = -1
fixed = ["all"]

{}
[output]
history_interval = 0.01
)",
                     kMaterials, rock_block(v, true));
}

double speed_for(double energy) { return std::sqrt(2.0 * energy / kRockMass); }

struct ImpactRun {
  CompiledScenario sc;
  RunResult r;
};
ImpactRun run_text(const std::string& text) {
  ImpactRun out{compile(parse_scenario(text, "t.toml")), {}};
  out.r = run(out.sc);
  return out;
}

// The rock's energy lost [J], from its own motion alone: kinetic at the start + the work of
// gravity on it - kinetic at the end.
double rock_energy_lost(const ImpactRun& run) {
  const Model& m = run.sc.model;
  const State& s0 = run.sc.initial_state;
  const State& s = run.r.final_state;
  const auto rock = static_cast<std::size_t>(m.body_count() - 1);
  const BodyParams& b = m.bodies[rock];
  auto kinetic = [&](const State& st) {
    return 0.5 * b.mass * st.body_velocity[rock].squaredNorm() +
           0.5 * st.body_angular_velocity[rock].dot(st.body_angular_momentum[rock]);
  };
  const double gravity_work =
      b.mass * m.gravity.dot(s.body_position[rock] - s0.body_position[rock]);
  return kinetic(s0) + gravity_work - kinetic(s);
}

double split_sum(const StemEnergy& e) {
  return e.elastic_now + e.kinetic_now + e.plastic + e.damping + e.fracture;
}

const ImpactRun& slow_run() {
  static const ImpactRun r = run_text(stumps_scenario(speed_for(0.2 * kBreakEnergy)));
  return r;
}
const ImpactRun& fast_run() {
  static const ImpactRun r = run_text(stumps_scenario(speed_for(10.0 * kBreakEnergy)));
  return r;
}

TEST(StemImpacts, OnlyModelsWithARockAndStemsAccumulate) {
  EXPECT_EQ(slow_run().r.stems.size(), 3u);
  const ImpactRun r =
      run_text(test::replaced(stumps_scenario(0.0, false), "duration = 0.12", "duration = 0.001"));
  EXPECT_TRUE(r.r.stems.empty());
  EXPECT_FALSE(r.r.final_state.stem_impacts.enabled());
}

// The slow run with Cundall damping on the nodes too.
const ImpactRun& damped_run() {
  static const ImpactRun r = run_text(test::replaced(stumps_scenario(speed_for(0.2 * kBreakEnergy)),
                                                     "duration = 0.12", "duration = 0.12\nlocal_damping = 0.05"));
  return r;
}

TEST(StemImpacts, EachTermSummedOverTheStemsIsTheLedgersTerm) {
  EXPECT_GT(damped_run().r.final_state.energy.local_damping, 0.0);
  for (const ImpactRun* run : {&slow_run(), &fast_run(), &damped_run()}) {
    const State& s = run->r.final_state;
    const EnergyLedger& e = s.energy;
    const StemImpacts& si = s.stem_impacts;
    double elastic = 0, plastic = 0, bond = 0, local = 0, damping = 0, crushing = 0, friction = 0,
           fracture = 0;
    for (const StemImpact& x : si.stems) {
      elastic += x.elastic;
      plastic += x.plastic;
      bond += x.bond_damping;
      local += x.local_damping;
      damping += x.contact_damping;
      crushing += x.contact_plastic;
      friction += x.friction;
      fracture += x.fracture;
    }
    damping += si.contact_damping_other;
    crushing += si.contact_plastic_other;
    friction += si.friction_other;
    const double scale = 1e-12 * (e.stored() + e.dissipated());
    EXPECT_NEAR(elastic, e.elastic_normal + e.elastic_shear + e.elastic_twist + e.elastic_bending,
                scale);
    EXPECT_NEAR(plastic, e.plastic_work, scale);
    EXPECT_NEAR(bond, e.bond_damping, scale);
    EXPECT_NEAR(local, e.local_damping, scale);
    EXPECT_NEAR(damping, e.contact_damping, scale);
    EXPECT_NEAR(crushing, e.contact_plastic, scale);
    EXPECT_NEAR(friction, e.friction, scale);
    EXPECT_NEAR(fracture, e.fracture_released, scale);
    EXPECT_GT(damping, 0.0);
  }
}

TEST(StemImpacts, TheRocksBudgetClosesAndTheStemsSplitAddsUpToWhatTheyTook) {
  for (const ImpactRun* run : {&slow_run(), &fast_run(), &damped_run()}) {
    const Model& m = run->sc.model;
    const State& s0 = run->sc.initial_state;
    const State& s = run->r.final_state;
    const StemImpacts& si = s.stem_impacts;
    double taken = 0.0, split = 0.0;
    for (const StemEnergy& e : run->r.stems) {
      taken += e.rock_energy_lost;
      split += split_sum(e);
    }
    const double lost = rock_energy_lost(*run);
    fmt::print("rock lost {:.4f} J, stems took {:.4f} J, ground {:.4f} J (closes to {:.1e}); "
               "stems' split {:.2f} J\n",
               lost, taken, si.rock_work_other, (taken + si.rock_work_other - lost) / lost, split);
    ASSERT_GT(taken, 0.3 * lost);  // the log took a good part: the test tests something
    EXPECT_NEAR(taken + si.rock_work_other, lost, 0.01 * lost);
    // Gravity's work on the stems: the ledger's less the rock's.
    const auto rock = static_cast<std::size_t>(m.body_count() - 1);
    const double rock_gravity =
        m.bodies[rock].mass * m.gravity.dot(s.body_position[rock] - s0.body_position[rock]);
    const double gravity_on_stems = s.energy.work_gravity - rock_gravity;
    // The ground's contacts with the rock: what the rock lost to them less what they dissipated
    // is what their springs hold (in contact_elastic, with the other contacts' springs).
    const double ground_springs = si.rock_work_other - si.contact_damping_other -
                                  si.contact_plastic_other - si.friction_other;
    const double took = taken + gravity_on_stems + s.energy.work_prescribed + ground_springs;
    fmt::print("  split + springs {:.4f} J = took {:.4f} J to {:.1e}\n",
               split + s.energy.contact_elastic, took, (split + s.energy.contact_elastic - took) / took);
    EXPECT_NEAR(split + s.energy.contact_elastic, took, 0.01 * taken);
  }
}

TEST(StemImpacts, TheLogBreaksAboveAThresholdThatTheClosedFormBrackets) {
  const StemEnergy& slow_log = slow_run().r.stems.at(0);
  const StemEnergy& fast_log = fast_run().r.stems.at(0);
  fmt::print("E_R = {:.1f} J; slow: {} broken, utilisation {:.3f}; fast: {} broken, took {:.1f} J\n",
             kBreakEnergy, slow_log.broken_bonds, slow_log.peak_utilisation, fast_log.broken_bonds,
             fast_log.rock_energy_lost);
  EXPECT_EQ(slow_log.name, "log");
  EXPECT_EQ(slow_log.broken_bonds, 0);
  EXPECT_LT(slow_log.peak_utilisation, 1.0);
  EXPECT_GT(slow_log.peak_utilisation, 0.1);
  EXPECT_EQ(slow_log.fracture, 0.0);
  EXPECT_GE(fast_log.broken_bonds, 1);
  EXPECT_EQ(fast_log.peak_utilisation, 1.0);
  EXPECT_GT(fast_log.fracture, 0.0);
  EXPECT_GT(fast_log.plastic, 0.0);
  // One impact each at least, the first when the rock has crossed the 5 cm gap.
  for (const StemEnergy* e : {&slow_log, &fast_log}) {
    ASSERT_GE(e->impact_count, 1);
    EXPECT_GT(e->impact_times[0], 0.0);
    EXPECT_GT(e->peak_contact_force, 0.0);
  }
  const double v_fast = speed_for(10.0 * kBreakEnergy);
  EXPECT_NEAR(fast_log.impact_times[0], 0.05 / v_fast, 0.2 * 0.05 / v_fast);
}

constexpr double kLineX = 0.2 + 0.1;  // [m] the stems' most downhill point: the stumps' fronts
constexpr double kJudgedStopSpeed = 0.1;  // [m/s]
constexpr double kJudgedStopTime = 0.3;   // [s]
// [s] long enough for the slow rock to rebound and rest for stop_time (it settles by about 0.6 s,
// a late nudge from the log included) and for the fast one to cross the line (about 0.13 s)
constexpr double kJudgedDuration = 1.2;

// The stumps' scenario judged (docs/model.md section 12): a level plane has no downhill, so the
// direction is given, the rock's travel (+x); the line is the default, the stems' most downhill
// point (x = kLineX). The rock meets a rolling resistance on the soil (without it a rebounding
// sphere rolls on for ever), so that a rock that rebounds comes to rest.
std::string stumps_verdict_scenario(double v, double duration) {
  std::string text = test::replaced(stumps_scenario(v), "duration = 0.12",
                                    fmt::format("duration = {}", duration));
  text = test::replaced(text, R"(materials = ["granite", "soil"]
law = "linear"
stiffness = 1e8
restitution = 0.3
friction = 0.6
)", R"(materials = ["granite", "soil"]
law = "linear"
stiffness = 1e8
restitution = 0.3
friction = 0.6
rolling_resistance = 0.3
rolling_damping = 0.3
)");
  return text + fmt::format(R"(
[verdict]
downhill_direction = [1, 0]
stop_speed = {}
stop_time = {}
)",
                            kJudgedStopSpeed, kJudgedStopTime);
}

// Issue 11: below the threshold the log stops the rock, above it the rock breaks the log and gets
// through. The slow rock rebounds off the log and comes to rest upslope; the fast one (10 E_R:
// enough to get through, it jumps the broken halves) crosses the stumps' line after the log
// broke, and rolls on beyond it.
const ImpactRun& slow_judged_run() {
  static const ImpactRun r =
      run_text(stumps_verdict_scenario(speed_for(0.2 * kBreakEnergy), kJudgedDuration));
  return r;
}
const ImpactRun& fast_judged_run() {
  static const ImpactRun r =
      run_text(stumps_verdict_scenario(speed_for(10.0 * kBreakEnergy), kJudgedDuration));
  return r;
}

TEST(StemImpacts, TheVerdictChangesFromStoppedToPassedAcrossTheThreshold) {
  const ImpactRun& slow = slow_judged_run();
  const ImpactRun& fast = fast_judged_run();
  ASSERT_EQ(slow.r.verdicts.size(), 1u);
  ASSERT_EQ(fast.r.verdicts.size(), 1u);
  const RockVerdict& vs = slow.r.verdicts[0];
  const RockVerdict& vf = fast.r.verdicts[0];
  const double first_failure = fast.r.failures().empty() ? -1.0 : fast.r.failures()[0].time;
  fmt::print("slow ({:.2f} m/s): {}, rest from {:.2f} s, decided {:.2f} s, final x {:.3f} m, "
             "{:.4f} m/s, {} broken\n",
             speed_for(0.2 * kBreakEnergy), static_cast<int>(vs.outcome), vs.rest_time,
             vs.decided_time, vs.final_position.x(), vs.final_speed, slow.r.stems.at(0).broken_bonds);
  fmt::print("fast ({:.2f} m/s): {}, first failure {:.4f} s, crossing {:.4f} s, final x {:.3f} m, "
             "{:.3f} m/s, {} broken\n",
             speed_for(10.0 * kBreakEnergy), static_cast<int>(vf.outcome), first_failure,
             vf.crossing_time, vf.final_position.x(), vf.final_speed, fast.r.stems.at(0).broken_bonds);

  EXPECT_EQ(vs.outcome, RockOutcome::Stopped);
  EXPECT_EQ(slow.r.stems.at(0).broken_bonds, 0);
  EXPECT_TRUE(slow.r.failures().empty());
  EXPECT_EQ(vs.crossing_time, -1.0);
  EXPECT_GE(vs.rest_time, 0.0);
  EXPECT_GE(vs.decided_time - vs.rest_time, kJudgedStopTime - 1e-9);
  EXPECT_LT(vs.final_speed, kJudgedStopSpeed);
  // Rebounded: at rest upslope of where it started, the line 0.3 m downhill of the log's axis.
  EXPECT_LT(vs.final_position.x(), slow.sc.initial_state.body_position.back().x());
  EXPECT_NEAR(vs.upslope_distance, kLineX - vs.final_position.x(), 1e-9);

  EXPECT_EQ(vf.outcome, RockOutcome::Passed);
  EXPECT_GE(fast.r.stems.at(0).broken_bonds, 1);
  ASSERT_FALSE(fast.r.failures().empty());
  EXPECT_GT(vf.crossing_time, first_failure);
  EXPECT_EQ(vf.decided_time, vf.crossing_time);
  EXPECT_GT(vf.final_position.x(), kLineX);
  EXPECT_NEAR(vf.upslope_distance, kLineX - vf.final_position.x(), 1e-9);
  // The crossing lies between the rows that bracket the line x = 0.3 m.
  const RockTrajectory& t = fast.r.trajectories.at(0);
  std::size_t k = 0;
  while (k < t.time.size() && t.position[k].x() <= kLineX) ++k;
  ASSERT_GT(k, 0u);
  ASSERT_LT(k, t.time.size());
  EXPECT_GE(vf.crossing_time, t.time[k - 1]);
  EXPECT_LE(vf.crossing_time, t.time[k]);
}

TEST(StemImpacts, OnAClampedLogAloneTheSplitIsWhatTheRockLostToIt) {
  for (const double energy : {0.2 * kBreakEnergy, 10.0 * kBreakEnergy}) {
    SCOPED_TRACE(energy);
    const ImpactRun run = run_text(clamped_scenario(speed_for(energy)));
    ASSERT_EQ(run.r.stems.size(), 1u);
    const StemEnergy& log = run.r.stems[0];
    const State& s = run.r.final_state;
    fmt::print("clamped, {:.0f} J: the log took {:.2f} J, split {:.2f} J + springs {:.2f} J; "
               "{} broken\n",
               energy, log.rock_energy_lost, split_sum(log), s.energy.contact_elastic,
               log.broken_bonds);
    EXPECT_NEAR(log.rock_energy_lost, rock_energy_lost(run), 0.01 * log.rock_energy_lost);
    EXPECT_NEAR(split_sum(log) + s.energy.contact_elastic, log.rock_energy_lost,
                0.01 * log.rock_energy_lost);
    EXPECT_GE(log.elastic_peak, log.elastic_now);
  }
}

}  // namespace
}  // namespace stemdem
