// Tests of the per-bond record of a run (run/bond_history.hpp) and of the positions kept at the
// peak load: the table has a row per history row with every bond's |M| and |theta| of the State,
// large models keep the most loaded bonds, thinning keeps the memory bounded.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "physics/step.hpp"
#include "run/bond_history.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "validation/cases.hpp"

#include "physics_fixtures.hpp"

namespace stemdem {
namespace {

using test::clamped_beam;

// A clamped cantilever of `segments` segments; its tip is pushed down 4 mm and on the way back up
// at the end, so the peak of the probe load comes before the end.
ScenarioSpec cantilever_pushed(int segments, double duration) {
  ScenarioSpec spec = clamped_beam(segments, duration);
  MotionSpec push;
  push.node = node_of("beam", -1);
  push.dof = Dof::Z;
  HistorySpec h;
  h.times = {0.0, 0.6 * duration, 1.6 * duration};  // no change of speed at the end of the run
  h.values = {0.0, -0.004, 0.0};
  push.displacement = h;
  spec.motions.push_back(push);
  ProbeSpec probe;
  probe.node = node_of("beam", -1);
  spec.output.probe = probe;
  spec.output.history_interval = duration / 50;
  return spec;
}

TEST(BondHistory, EveryBondAtEveryHistoryRowUpTo200Bonds) {
  const CompiledScenario sc = compile(cantilever_pushed(12, 0.01));
  const RunResult r = run(sc);
  const HistoryTable& t = r.bond_history;
  const int bonds = sc.model.bond_count();
  ASSERT_EQ(t.column_count(), static_cast<std::size_t>(1 + 2 * bonds));
  EXPECT_EQ(t.names[0], "time");
  EXPECT_EQ(t.units[0], "s");
  for (int b = 0; b < bonds; ++b) {
    const auto c = static_cast<std::size_t>(1 + 2 * b);
    EXPECT_EQ(t.names[c], "M_" + std::to_string(b));
    EXPECT_EQ(t.units[c], "N*m");
    EXPECT_EQ(t.names[c + 1], "theta_" + std::to_string(b));
    EXPECT_EQ(t.units[c + 1], "rad");
  }
  EXPECT_EQ(t.series("time"), r.history.series("time")) << "the rows of history.csv";
  // The last row is the final state.
  const std::size_t last = t.row_count() - 1;
  for (int b = 0; b < bonds; ++b) {
    const BondState& st = r.final_state.bonds[static_cast<std::size_t>(b)];
    EXPECT_EQ(t.at(last, static_cast<std::size_t>(1 + 2 * b)), st.bending.moment.norm());
    EXPECT_EQ(t.at(last, static_cast<std::size_t>(2 + 2 * b)), st.theta_bending.norm());
  }
  EXPECT_EQ(t.at(0, 1), 0.0) << "at rest at t = 0";
}

TEST(BondHistory, SamplesAreTheBondStatesOfEachRecordedStep) {
  const CompiledScenario sc = compile(cantilever_pushed(6, 0.01));
  State s = sc.initial_state;
  BondSamples samples;
  std::vector<State> seen;
  for (int k = 0; k < 5; ++k) {
    for (int i = 0; i < 100; ++i) step(sc.model, s);
    samples.record(s, k == 4);
    seen.push_back(s);
  }
  const HistoryTable t = bond_history_table(sc.model, s, samples);
  ASSERT_EQ(t.row_count(), seen.size());
  for (std::size_t r = 0; r < seen.size(); ++r) {
    EXPECT_EQ(t.at(r, 0), seen[r].time);
    for (std::size_t b = 0; b < seen[r].bonds.size(); ++b) {
      EXPECT_EQ(t.at(r, 1 + 2 * b), seen[r].bonds[b].bending.moment.norm());
      EXPECT_EQ(t.at(r, 2 + 2 * b), seen[r].bonds[b].theta_bending.norm());
    }
  }
}

TEST(BondHistory, ThinningHalvesTheRowsAndKeepsTheLastOne) {
  const CompiledScenario sc = compile(cantilever_pushed(20, 0.01));
  State s = sc.initial_state;
  BondSamples samples;
  const std::size_t width = 1 + 2 * s.bonds.size();
  const auto rows = static_cast<std::int64_t>(BondSamples::kValueBudget / width) * 3;
  for (std::int64_t k = 0; k < rows; ++k) {
    s.time = static_cast<double>(k);  // the row number, to see which rows were kept
    samples.record(s, k + 1 == rows);
  }
  EXPECT_LE(samples.values.size(), BondSamples::kValueBudget + width);
  EXPECT_GE(samples.stride, 2);
  const HistoryTable t = bond_history_table(sc.model, s, samples);
  ASSERT_GE(t.row_count(), 2u);
  for (std::size_t r = 0; r + 1 < t.row_count(); ++r) {
    EXPECT_EQ(t.at(r, 0), static_cast<double>(r) * static_cast<double>(samples.stride)) << r;
  }
  EXPECT_EQ(t.at(t.row_count() - 1, 0), static_cast<double>(rows - 1)) << "the last row stays";
}

TEST(BondHistory, LargeModelsKeepTheTwentyMostLoadedBonds) {
  const CompiledScenario sc =
      compile(beam_scenario(validation_wood(), straight_stem("long", 25.0, 0.08, 250), 0.001));
  const Model& m = sc.model;
  ASSERT_GT(m.bond_count(), kAllBondsUpTo);
  State s = sc.initial_state;
  // Utilisation |M|/M_Rupt rising with the bond index, except: bond 3 broke (moment 0 now), and
  // bond 7 peaked early and is unloaded at the end.
  BondSamples samples;
  for (int row = 0; row < 3; ++row) {
    s.time = row;
    for (int b = 0; b < m.bond_count(); ++b) {
      const double m_rupt = m.bonds[static_cast<std::size_t>(b)].bending.m_rupt;
      double u = 0.5 * b / m.bond_count();
      if (b == 7) u = row == 0 ? 0.99 : 0.0;
      s.bonds[static_cast<std::size_t>(b)].bending.moment = Vec2(u * m_rupt, 0.0);
    }
    samples.record(s, row == 2);
  }
  s.bonds[3].bending.broken = true;
  const HistoryTable t = bond_history_table(m, s, samples);
  ASSERT_EQ(t.column_count(), static_cast<std::size_t>(1 + 2 * kLargestBonds));
  std::vector<std::string> expected = {"M_3", "M_7"};  // broken first, then the early peak
  for (int b = m.bond_count() - (kLargestBonds - 2); b < m.bond_count(); ++b)
    expected.push_back("M_" + std::to_string(b));
  std::vector<std::string> got;
  for (std::size_t c = 1; c < t.column_count(); c += 2) got.push_back(t.names[c]);
  EXPECT_EQ(got, expected) << "in bond order";
  EXPECT_EQ(t.row_count(), 3u);
}

TEST(PositionsAtPeak, AreTheNodePositionsWhereThePeakLoadWasRead) {
  const CompiledScenario sc = compile(cantilever_pushed(10, 0.1));
  const RunResult r = run(sc);
  ASSERT_EQ(r.positions_at_peak.size(), static_cast<std::size_t>(sc.model.node_count()));
  const NodeIndex tip = sc.model.node_count() - 1;
  const Vec3 d = r.positions_at_peak[tip] - sc.model.node_initial_position[tip];
  EXPECT_EQ(d.dot(sc.probe->direction), r.deflection_at_peak);
  EXPECT_GT(r.deflection_at_peak, 0.003) << "near the deepest push, 4 mm";
  EXPECT_NE(r.positions_at_peak[tip], r.final_state.position[tip]) << "the tip came back up";
}

TEST(PositionsAtPeak, EmptyWithoutAProbe) {
  ScenarioSpec spec = cantilever_pushed(4, 0.002);
  spec.output.probe.reset();
  EXPECT_TRUE(run(compile(spec)).positions_at_peak.empty());
}

}  // namespace
}  // namespace stemdem
