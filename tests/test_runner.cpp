// Tests of the runner (run/runner.hpp): sampling every history_interval, the
// probe, stopping after a failure, the energy balance and the detection of an unstable run.
#include "run/runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenario/compile.hpp"

#include "physics_fixtures.hpp"

namespace stemdem {
namespace {

using ::testing::HasSubstr;

using test::breaking_bond;
using test::clamped_beam;

ScenarioSpec cantilever(double duration, double force = 1000.0) {
  return test::probed_cantilever(duration, force);
}

// --- Sampling -------------------------------------------------------------------------------

TEST(Runner, HistoryRowsAreSpacedByTheHistoryInterval) {
  ScenarioSpec spec = cantilever(5e-3);
  const double interval = 2.5e-4;
  spec.output.history_interval = interval;
  const CompiledScenario sc = compile(spec);
  const double dt = sc.model.time_step;
  ASSERT_LT(dt, interval);
  const RunResult r = run(sc);
  const std::vector<double> t = r.history.series("time");
  ASSERT_GE(t.size(), 2u);
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_DOUBLE_EQ(t.back(), r.end_time) << "the last step is always recorded";
  // Row k is the first step at or after k * interval.
  const std::size_t sampled = t.size() - (std::fmod(r.end_time, interval) > dt ? 1 : 0);
  for (std::size_t k = 1; k < sampled; ++k) {
    const double target = static_cast<double>(k) * interval;
    EXPECT_GE(t[k], target * (1.0 - 1e-9)) << "row " << k;
    EXPECT_LT(t[k], target + dt * (1.0 + 1e-9)) << "row " << k;
  }
  // So there is one row per interval, plus the initial row (and the final one if off-grid).
  const auto intervals = static_cast<std::size_t>(std::floor(r.end_time / interval + 1e-9));
  EXPECT_GE(t.size(), intervals + 1);
  EXPECT_LE(t.size(), intervals + 2);
}

TEST(Runner, DefaultHistoryIntervalGivesAbout2000RowsOverALongRun) {
  const CompiledScenario sc = compile(cantilever(0.02));
  ASSERT_GT(sc.step_count, 4000) << "more steps than rows, or every step is a row";
  const RunResult r = run(sc);
  EXPECT_GE(r.history.row_count(), 2000u);
  EXPECT_LE(r.history.row_count(), 2002u);
}

// --- Probe ----------------------------------------------------------------------------------

TEST(Runner, ProbeReadsThePointLoadAndTheDisplacementAlongItsDirection) {
  const double force = 1000.0;
  const CompiledScenario sc = compile(cantilever(2e-3, force));
  EXPECT_DOUBLE_EQ(probe_load(sc, sc.initial_state), force);
  EXPECT_EQ(probe_deflection(sc, sc.initial_state), 0.0);
  const RunResult r = run(sc);
  const State& s = r.final_state;
  const NodeIndex tip = sc.model.node_count() - 1;
  EXPECT_DOUBLE_EQ(probe_deflection(sc, s),
                   -(s.position[tip] - sc.model.node_initial_position[tip]).z());
  EXPECT_GT(probe_deflection(sc, s), 0.0) << "the tip moves down, along the probe direction";
  EXPECT_DOUBLE_EQ(r.peak_load, force) << "a constant load";
  EXPECT_EQ(r.first_yield_time, -1.0) << "never yielded";
  EXPECT_EQ(r.first_yield_load, 0.0);
}

TEST(Runner, WithoutProbeLoadAndDeflectionAreZero) {
  ScenarioSpec spec = cantilever(1e-3);
  spec.output.probe.reset();
  const CompiledScenario sc = compile(spec);
  const RunResult r = run(sc);
  for (double v : r.history.series("load")) EXPECT_EQ(v, 0.0);
  for (double v : r.history.series("deflection")) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(r.peak_load, 0.0);
  EXPECT_EQ(r.elastic_stiffness, 0.0);
}

// --- Failures -------------------------------------------------------------------------------

TEST(Runner, StopAfterFailureEndsTheRunThatLongAfterTheFirstFailure) {
  ScenarioSpec spec = breaking_bond(0.1);
  const double after = 2e-3;
  spec.simulation.stop_after_failure = after;
  const CompiledScenario sc = compile(spec);
  const RunResult r = run(sc);
  ASSERT_EQ(r.final_state.failures.size(), 1u);
  const double failure = r.final_state.failures.front().time;
  const double dt = sc.model.time_step;
  EXPECT_TRUE(r.stopped_after_failure);
  EXPECT_LT(r.steps, sc.step_count);
  EXPECT_GE(r.end_time, failure + after - 1e-9 * dt);
  EXPECT_LE(r.end_time, failure + after + dt * (1.0 + 1e-9));
  EXPECT_DOUBLE_EQ(r.history.series("time").back(), r.end_time);
  EXPECT_EQ(r.history.series("broken_bonds").back(), 1.0);
}

TEST(Runner, StopAfterFailureOfZeroEndsAtTheFailureStep) {
  ScenarioSpec spec = breaking_bond(0.1);
  spec.simulation.stop_after_failure = 0.0;
  const CompiledScenario sc = compile(spec);
  const RunResult r = run(sc);
  ASSERT_EQ(r.final_state.failures.size(), 1u);
  EXPECT_TRUE(r.stopped_after_failure);
  EXPECT_DOUBLE_EQ(r.end_time, r.final_state.failures.front().time);
}

TEST(Runner, WithoutStopAfterFailureTheRunGoesOnToTheEnd) {
  const CompiledScenario sc = compile(breaking_bond(0.03));
  const RunResult r = run(sc);
  ASSERT_EQ(r.final_state.failures.size(), 1u);
  EXPECT_LT(r.final_state.failures.front().time, 0.02);
  EXPECT_FALSE(r.stopped_after_failure);
  EXPECT_EQ(r.steps, sc.step_count);
}

TEST(Runner, AHugeStopAfterFailureRunsTheWholeDuration) {
  ScenarioSpec spec = breaking_bond(0.03);
  spec.simulation.stop_after_failure = 1e300;  // [s] (the step count of it overflowed)
  const CompiledScenario sc = compile(spec);
  const RunResult r = run(sc);
  ASSERT_EQ(r.final_state.failures.size(), 1u);
  EXPECT_FALSE(r.stopped_after_failure);
  EXPECT_EQ(r.steps, sc.step_count);
}

TEST(Runner, AHistoryIntervalFarBelowTheStepGivesARowEveryStepAndEnds) {
  for (const double interval : {1e-12, 1e-300}) {  // [s] 1e-300: below the time's precision
    SCOPED_TRACE(interval);
    ScenarioSpec spec = cantilever(2e-4);
    spec.output.history_interval = interval;
    const CompiledScenario sc = compile(spec);
    const RunResult r = run(sc);
    EXPECT_EQ(r.steps, sc.step_count);
    EXPECT_EQ(r.history.row_count(), static_cast<std::size_t>(sc.step_count) + 1)
        << "the initial row and one per step";
  }
}

// --- Energy balance and instability ---------------------------------------------------------

TEST(Runner, EnergyBalanceErrorIsTheImbalanceOverTheInputEnergies) {
  State s;
  s.initial_energy = 1.0;
  s.energy.kinetic_translation = 1.0;
  s.energy.elastic_bending = 2.0;
  s.energy.plastic_work = 0.5;
  s.energy.work_external_loads = 2.0;
  s.energy.work_prescribed = -1.0;
  // stored + dissipated - initial - work in = 3.5 - 1 - 1 = 1.5; scale 1 + 2 + 1 = 4.
  EXPECT_DOUBLE_EQ(energy_balance_scale(s), 4.0);
  EXPECT_DOUBLE_EQ(energy_balance_error(s), 1.5 / 4.0);
}

TEST(Runner, UndampedElasticRunKeepsItsEnergyBalance) {
  const CompiledScenario sc = compile(cantilever(0.02));
  const RunResult r = run(sc);
  EXPECT_LT(energy_balance_error(r.final_state), 1e-3);
  for (double v : r.history.series("energy_balance_error")) ASSERT_LT(v, 1e-3);
}

TEST(Runner, TimeStepThreeTimesTheStabilityLimitThrowsUnstable) {
  const CompiledScenario good = compile(cantilever(0.01));
  CompiledScenario bad = good;
  bad.model.time_step = 3.0 * good.stability.critical_time_step;
  bad.step_count = static_cast<std::int64_t>(std::ceil(good.duration / bad.model.time_step));
  try {
    run(bad);
    ADD_FAILURE() << "an unstable run went through";
  } catch (const SimulationError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unstable"));
  }
  EXPECT_NO_THROW(run(good));
}


// --- A run in parts (Runner) -------------------------------------------------------------------

namespace parts {

void expect_same_run(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.end_time, b.end_time);
  EXPECT_EQ(a.history.names, b.history.names);
  EXPECT_EQ(a.history.values, b.history.values);  // bit for bit
  EXPECT_EQ(a.bond_history.values, b.bond_history.values);
  ASSERT_EQ(a.final_state.position.size(), b.final_state.position.size());
  for (std::size_t n = 0; n < a.final_state.position.size(); ++n)
    EXPECT_EQ(a.final_state.position[n], b.final_state.position[n]) << "node " << n;
  ASSERT_EQ(a.failures().size(), b.failures().size());
  for (std::size_t k = 0; k < a.failures().size(); ++k) EXPECT_EQ(a.failures()[k].time, b.failures()[k].time);
  EXPECT_EQ(a.stopped_after_failure, b.stopped_after_failure);
  EXPECT_EQ(a.interrupted, b.interrupted);
  EXPECT_EQ(a.peak_load, b.peak_load);
}

}  // namespace parts

TEST(Runner, AdvancedInIrregularPartsGivesTheRunOfOneCall) {
  ScenarioSpec spec = breaking_bond(0.1);
  spec.simulation.stop_after_failure = 2e-3;  // the end moves while it is advanced
  const CompiledScenario sc = compile(spec);
  const RunResult whole = run(sc);
  Runner runner(sc, initial_snapshot(sc), {});
  const std::int64_t parts[] = {0, 1, 7, 1000, 3, 12345, 0, 999};
  std::int64_t k = 0;
  while (!runner.done()) {
    const std::int64_t before = runner.state().step;
    const std::int64_t n = parts[k++ % std::size(parts)];
    const std::int64_t taken = runner.advance(before + n);
    EXPECT_EQ(taken, runner.state().step - before);
    EXPECT_LE(taken, n);
  }
  EXPECT_EQ(runner.advance(runner.state().step + 10), 0);  // nothing past the end
  EXPECT_FALSE(runner.interrupted());
  parts::expect_same_run(runner.finish(), whole);
  EXPECT_TRUE(whole.stopped_after_failure);
}

TEST(Runner, SnapshotContinuedByAnotherRunnerGivesTheSameRun) {
  const CompiledScenario sc = compile(breaking_bond(0.05));
  const RunResult whole = run(sc);
  Runner first(sc, initial_snapshot(sc), {});
  first.advance(sc.step_count / 3);
  Runner second(sc, first.snapshot(), {});
  EXPECT_EQ(second.state().step, sc.step_count / 3);
  second.advance(sc.step_count);
  parts::expect_same_run(second.finish(), whole);
  // The first goes on by itself to the same end.
  first.advance(sc.step_count);
  parts::expect_same_run(first.finish(), whole);
}

// The recorders' own state goes with the snapshot: the next bond sample time of a thinned
// bond_history and the peaks of [[output.probes]].
TEST(Runner, SnapshotKeepsTheBondIntervalAndTheExtraProbes) {
  ScenarioSpec spec = test::probed_cantilever(0.02);
  spec.output.bond_history_interval = 3.3e-3;
  ASSERT_TRUE(spec.output.probe);
  ProbeSpec extra = *spec.output.probe;
  extra.name = "again";
  spec.output.probes = {extra};
  const CompiledScenario sc = compile(spec);
  const RunResult whole = run(sc);
  ASSERT_GT(whole.bond_history.row_count(), 2u);
  ASSERT_LT(whole.bond_history.row_count(), whole.history.row_count());
  Runner first(sc, initial_snapshot(sc), {});
  first.advance(sc.step_count / 3);
  Runner second(sc, first.snapshot(), {});
  second.advance(sc.step_count);
  const RunResult resumed = second.finish();
  parts::expect_same_run(resumed, whole);
  ASSERT_EQ(resumed.probes.size(), 1u);
  EXPECT_EQ(resumed.probes[0].peak_load, whole.probes[0].peak_load);
  EXPECT_EQ(resumed.probes[0].deflection_at_peak, whole.probes[0].deflection_at_peak);
  EXPECT_EQ(whole.probes[0].peak_load, whole.peak_load);
}

TEST(Runner, FinishedBeforeItsEndIsAnInterruptedRunEndingThere) {
  const CompiledScenario sc = compile(cantilever(0.01));
  Runner runner(sc, initial_snapshot(sc), {});
  const std::int64_t stop = sc.step_count / 2;
  runner.advance(stop);
  EXPECT_FALSE(runner.done());
  const RunResult r = runner.finish();
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.steps, stop);
  EXPECT_EQ(r.history.series("time").back(), r.end_time);  // the last row is where it stopped
  EXPECT_THROW(runner.finish(), std::logic_error);
}

}  // namespace
}  // namespace stemdem
