// Tests of the verdict of each rock (run/verdict.hpp): the rules on crafted trajectories, with
// the times and distances worked out by hand, and end to end, a sphere rolling down a plane
// slope into a clamped log (stopped) and the same with nothing to stop it (passed), whose
// crossing time is that of a sphere rolling without slip, a = 5/7 g sin(theta).
#include "run/verdict.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

// Rows of a crafted path: (t, x, y, speed along +x).
struct Row {
  double t, x, y, speed;
};

struct Path {
  std::vector<double> time;
  std::vector<Vec3> position, velocity;
};

Path path_of(const std::vector<Row>& rows) {
  Path p;
  for (const Row& r : rows) {
    p.time.push_back(r.t);
    p.position.emplace_back(r.x, r.y, 1.0);
    p.velocity.emplace_back(r.speed, 0.0, 0.0);
  }
  return p;
}

// The line x = 0 across a slope that falls towards +x; at rest below 0.5 m/s for 1 s.
VerdictRules along_x() {
  VerdictRules r;
  r.downhill = Vec2(1.0, 0.0);
  r.line_point = Vec2(0.0, 0.0);
  r.stop_speed = 0.5;
  r.stop_time = 1.0;
  return r;
}

RockVerdict judge(const std::vector<Row>& rows, const VerdictRules& rules = along_x()) {
  const Path p = path_of(rows);
  return judge_rock(p.time, p.position, p.velocity, rules);
}

TEST(Verdict, AtRestForTheSettleTimeUpslopeIsStopped) {
  // Fast until t = 1, below 0.5 m/s from the row at t = 1.5; 1 s later (t = 2.5) it is decided.
  const RockVerdict v = judge({{0.0, -10, 0, 3}, {0.5, -8.5, 0, 3}, {1.0, -7, 0, 2},
                               {1.5, -6.6, 0, 0.4}, {2.0, -6.5, 0, 0.1}, {2.5, -6.5, 0, 0.0},
                               {3.0, -6.5, 0, 0.0}});
  EXPECT_EQ(v.outcome, RockOutcome::Stopped);
  EXPECT_EQ(v.rest_time, 1.5);
  EXPECT_EQ(v.decided_time, 2.5);
  EXPECT_EQ(v.crossing_time, -1.0);
  EXPECT_EQ(v.exit_time, -1.0);
  EXPECT_EQ(v.upslope_distance, 6.5);
  EXPECT_EQ(v.final_position, Vec3(-6.5, 0, 1));
  EXPECT_EQ(v.final_speed, 0.0);
}

TEST(Verdict, ARestShorterThanTheSettleTimeIsUndecided) {
  const RockVerdict v = judge({{0.0, -10, 0, 3}, {0.5, -8.5, 0, 3}, {1.0, -7, 0, 0.3},
                               {1.5, -7, 0, 0.2}, {1.9, -7, 0, 0.1}});
  EXPECT_EQ(v.outcome, RockOutcome::Undecided);
  EXPECT_EQ(v.rest_time, 1.0);     // at rest 0.9 s only
  EXPECT_EQ(v.decided_time, 1.9);  // the end of the run
  EXPECT_EQ(v.upslope_distance, 7.0);
}

TEST(Verdict, ARestThatEndsDoesNotDecideOnlyTheLastOne) {
  // At rest 1 s from t = 0.5, moving again at t = 2, at rest again from t = 2.5 to the end 4.
  const std::vector<Row> rows = {{0.0, -10, 0, 0.2}, {0.5, -10, 0, 0.1}, {1.0, -10, 0, 0.1},
                                 {1.5, -10, 0, 0.1}, {2.0, -9, 0, 2.0},  {2.5, -8, 0, 0.3},
                                 {3.0, -8, 0, 0.0},  {3.5, -8, 0, 0.0},  {4.0, -8, 0, 0.0}};
  const RockVerdict v = judge(rows);
  EXPECT_EQ(v.outcome, RockOutcome::Stopped);
  EXPECT_EQ(v.rest_time, 2.5);
  EXPECT_EQ(v.decided_time, 3.5);
  // The same with the run ending while it moves again: undecided.
  const RockVerdict moving = judge({rows.begin(), rows.begin() + 5});
  EXPECT_EQ(moving.outcome, RockOutcome::Undecided);
  EXPECT_EQ(moving.final_speed, 2.0);
  EXPECT_EQ(moving.rest_time, -1.0);
}

TEST(Verdict, MovingAtTheEndIsUndecided) {
  const RockVerdict v = judge({{0.0, -10, 0, 3}, {1.0, -7, 0, 3}, {2.0, -4, 0, 3}});
  EXPECT_EQ(v.outcome, RockOutcome::Undecided);
  EXPECT_EQ(v.decided_time, 2.0);
  EXPECT_EQ(v.upslope_distance, 4.0);
}

TEST(Verdict, ExactlyTheStopSpeedIsNotBelowIt) {
  const RockVerdict v = judge({{0.0, -10, 0, 0.5}, {1.0, -10, 0, 0.5}, {2.0, -10, 0, 0.5}});
  EXPECT_EQ(v.outcome, RockOutcome::Undecided);
}

TEST(Verdict, ARestOfExactlyTheSettleTimeCountsDespiteRoundOff) {
  // Row times summed from steps of 0.1 s: 0.1 + ... (ten times) is 0.9999999999999999, not 1.
  std::vector<Row> rows;
  double t = 0.0;
  for (int k = 0; k <= 10; ++k, t += 0.1) rows.push_back({t, -5, 0, 0.0});
  ASSERT_LT(rows.back().t - rows.front().t, 1.0);
  const RockVerdict v = judge(rows);
  EXPECT_EQ(v.outcome, RockOutcome::Stopped);
  EXPECT_EQ(v.rest_time, 0.0);
  EXPECT_EQ(v.decided_time, rows.back().t);
}

TEST(Verdict, CrossingTheLineIsPassedAtTheInterpolatedTime) {
  // From x = -1 at t = 1 to x = 3 at t = 1.5: x = 0 a quarter of the way, t = 1.125.
  const RockVerdict v = judge({{0.0, -5, 0, 4}, {1.0, -1, 0, 4}, {1.5, 3, 0, 8}, {2.0, 7, 0, 8}});
  EXPECT_EQ(v.outcome, RockOutcome::Passed);
  EXPECT_DOUBLE_EQ(v.crossing_time, 1.125);
  EXPECT_DOUBLE_EQ(v.decided_time, 1.125);
  EXPECT_EQ(v.upslope_distance, -7.0);
  EXPECT_EQ(v.final_position, Vec3(7, 0, 1));
}

TEST(Verdict, TheLineMayRunInAnyDirection) {
  // Downhill (0.6, 0.8), the line through (1, 2): s = 0.6 (x - 1) + 0.8 (y - 2).
  VerdictRules rules = along_x();
  rules.downhill = Vec2(0.6, 0.8);
  rules.line_point = Vec2(1.0, 2.0);
  // (0, 0): s = -2.2; (2, 4): s = 0.6 + 1.6 = 2.2; the crossing is halfway: t = 0.5.
  const RockVerdict v = judge({{0.0, 0, 0, 1}, {1.0, 2, 4, 1}}, rules);
  EXPECT_EQ(v.outcome, RockOutcome::Passed);
  EXPECT_DOUBLE_EQ(v.crossing_time, 0.5);
  EXPECT_NEAR(v.upslope_distance, -2.2, 1e-15);
}

TEST(Verdict, SlowButDownhillOfTheLineIsPassed) {
  // It creeps over the line at 0.2 m/s (from -0.1 at t = 1 to 0.1 at t = 2: t = 1.5), and
  // rests there for 2 s: the line is behind it.
  const RockVerdict v = judge({{0.0, -0.3, 0, 0.2}, {1.0, -0.1, 0, 0.2}, {2.0, 0.1, 0, 0.2},
                               {3.0, 0.1, 0, 0.0}, {4.0, 0.1, 0, 0.0}});
  EXPECT_EQ(v.outcome, RockOutcome::Passed);
  EXPECT_DOUBLE_EQ(v.crossing_time, 1.5);
  EXPECT_EQ(v.rest_time, -1.0);
  EXPECT_DOUBLE_EQ(v.upslope_distance, -0.1);
}

TEST(Verdict, LeavingTheDomainSidewaysIsLeftDomain) {
  VerdictRules rules = along_x();
  rules.y_min = -5.0;
  rules.y_max = 5.0;
  // Across the slope from y = 4 at t = 2 to y = 6 at t = 2.5: y = 5 halfway, t = 2.25. It
  // crosses the line later, outside: left_domain stands.
  const RockVerdict v = judge({{0.0, -10, 0, 3}, {2.0, -6, 4, 3}, {2.5, -5, 6, 3}, {4.0, 2, 9, 3}},
                              rules);
  EXPECT_EQ(v.outcome, RockOutcome::LeftDomain);
  EXPECT_DOUBLE_EQ(v.exit_time, 2.25);
  EXPECT_DOUBLE_EQ(v.decided_time, 2.25);
  EXPECT_EQ(v.crossing_time, -1.0);
  EXPECT_EQ(v.upslope_distance, -2.0);
}

TEST(Verdict, LeavingAndCrossingInOneIntervalTheEarlierWins) {
  VerdictRules rules = along_x();
  rules.y_max = 5.0;
  // From (-1, 4) to (3, 8) in 1 s: the line x = 0 at a quarter (t = 0.25), y = 5 also at a
  // quarter: a tie is passed.
  const RockVerdict tie = judge({{0.0, -1, 4, 1}, {1.0, 3, 8, 1}}, rules);
  EXPECT_EQ(tie.outcome, RockOutcome::Passed);
  EXPECT_DOUBLE_EQ(tie.crossing_time, 0.25);
  // From (-1, 4.5) to (3, 6.5): x = 0 at a quarter of the way, y = 4.6 at (4.6 - 4.5) / 2 = 0.05.
  rules.y_max = 4.6;
  const RockVerdict left = judge({{0.0, -1, 4.5, 1}, {1.0, 3, 6.5, 1}}, rules);
  EXPECT_EQ(left.outcome, RockOutcome::LeftDomain);
  EXPECT_NEAR(left.exit_time, 0.05, 1e-15);
  // Leaving by two bounds at once: the first met. x_max = 2 at 3/4, y_max = 4.6 at 0.05.
  rules.x_max = 2.0;
  rules.line_point = Vec2(10.0, 0.0);  // no crossing in this interval
  const RockVerdict corner = judge({{0.0, -1, 4.5, 1}, {1.0, 3, 6.5, 1}}, rules);
  EXPECT_EQ(corner.outcome, RockOutcome::LeftDomain);
  EXPECT_NEAR(corner.exit_time, 0.05, 1e-15);
}

TEST(Verdict, StartingPastTheLineOrOutsideIsDecidedAtTheFirstRow) {
  EXPECT_EQ(judge({{0.5, 1, 0, 0}, {1.0, 1, 0, 0}}).crossing_time, 0.5);
  VerdictRules rules = along_x();
  rules.x_min = -5.0;
  const RockVerdict v = judge({{0.5, -6, 0, 0}, {1.0, -6, 0, 0}}, rules);
  EXPECT_EQ(v.outcome, RockOutcome::LeftDomain);
  EXPECT_EQ(v.exit_time, 0.5);
}

TEST(Verdict, NoRowIsUndecided) {
  const RockVerdict v = judge_rock({}, {}, {}, along_x());
  EXPECT_EQ(v.outcome, RockOutcome::Undecided);
  EXPECT_EQ(v.decided_time, -1.0);
}

TEST(Verdict, TheScenarioVerdictIsTheWorstOfItsRocks) {
  auto of = [](std::vector<RockOutcome> outcomes) {
    std::vector<RockVerdict> v(outcomes.size());
    for (std::size_t k = 0; k < outcomes.size(); ++k) v[k].outcome = outcomes[k];
    return scenario_verdict(v);
  };
  using O = RockOutcome;
  EXPECT_EQ(of({O::Stopped}), O::Stopped);
  EXPECT_EQ(of({O::Undecided}), O::Undecided);
  EXPECT_EQ(of({O::Stopped, O::Stopped}), O::Stopped);
  EXPECT_EQ(of({O::Stopped, O::Undecided}), O::Undecided);
  EXPECT_EQ(of({O::Undecided, O::LeftDomain, O::Stopped}), O::LeftDomain);
  EXPECT_EQ(of({O::LeftDomain, O::Passed, O::Undecided}), O::Passed);
  EXPECT_EQ(of({}), O::Undecided);
}

TEST(Verdict, JudgeRocksKeepsEachRocksBodyAndName) {
  RockTrajectory a;
  a.body = 3;
  a.name = "block";
  a.time = {0.0, 1.0};
  a.position = {Vec3(-1, 0, 0), Vec3(1, 0, 0)};
  a.velocity = {Vec3(2, 0, 0), Vec3(2, 0, 0)};
  const std::vector<RockVerdict> v = judge_rocks(along_x(), {a});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].body, 3);
  EXPECT_EQ(v[0].name, "block");
  EXPECT_EQ(v[0].outcome, RockOutcome::Passed);
  EXPECT_DOUBLE_EQ(v[0].crossing_time, 0.5);
}

// --- End to end ------------------------------------------------------------------------------

// A 0.2 m granite sphere at rest on a 20 degree plane slope (falling towards +x), 1 m upslope
// (along the slope) of a 0.2 m spruce log across it, clamped at both ends. The log's axis is
// its radius above the slope through the origin; the sphere touches the slope.
constexpr double kSlope = 20.0 * std::numbers::pi / 180.0;  // [rad]

std::string rolling_into_log(bool log_stops_it) {
  const double s = std::sin(kSlope), c = std::cos(kSlope);
  const Vec3 n(s, 0, c), down(c, 0, -s);
  const Vec3 log = 0.1 * n;
  const Vec3 rock = -1.0 * down + 0.1 * n;
  std::string text = fmt::format(R"(
[simulation]
duration = {duration}
[materials.spruce]
youngs_modulus = 13e9
density = 900
modulus_of_rupture = 51e6
elastic_limit_ratio = 0.6
[[stems]]
name = "log"
material = "spruce"
start = [{lx:.17g}, -1.0, {lz:.17g}]
end = [{lx:.17g}, 1.0, {lz:.17g}]
diameter = 0.2
segments = 4
[[supports]]
stem = "log"
node = 0
fixed = ["all"]
[[supports]]
stem = "log"
node = -1
fixed = ["all"]
[[bodies]]
name = "slope"
shape = "plane"
material = "soil"
position = [0, 0, 0]
normal = [{s:.17g}, 0, {c:.17g}]
[[bodies]]
name = "rock"
shape = "sphere"
material = "granite"
motion = "free"
position = [{rx:.17g}, 0, {rz:.17g}]
radius = 0.1
density = 2650
[[contact_laws]]
materials = ["granite", "soil"]
law = "linear"
stiffness = 1e7
restitution = 0.3
friction = 0.6
{rolling}
[output]
history_interval = 0.005
)",
                                 fmt::arg("duration", log_stops_it ? 4.0 : 1.5),
                                 fmt::arg("lx", log.x()), fmt::arg("lz", log.z()),
                                 fmt::arg("s", s), fmt::arg("c", c), fmt::arg("rx", rock.x()),
                                 fmt::arg("rz", rock.z()),
                                 fmt::arg("rolling", log_stops_it ? "rolling_resistance = 0.1\nrolling_damping = 0.5" : ""));
  // Without the law between granite and spruce the rock rolls through the log.
  if (log_stops_it)
    text += R"(
[[contact_laws]]
materials = ["granite", "spruce"]
law = "hysteretic"
stiffness = 2e6
unloading_stiffness = 1e7
friction = 0.5
)";
  return text;
}

TEST(Verdict, ASphereRollingIntoAClampedLogStops) {
  const CompiledScenario sc = compile(parse_scenario(rolling_into_log(true), "log.toml"));
  ASSERT_TRUE(sc.verdict);
  // The line: the log's downhill side, x = 0.1 sin(20 deg) + 0.1, across the slope (along y).
  EXPECT_NEAR(sc.verdict->downhill.x(), 1.0, 1e-15);
  EXPECT_NEAR(sc.verdict->downhill.y(), 0.0, 1e-15);
  EXPECT_NEAR(sc.verdict->line_point.x(), 0.1 * std::sin(kSlope) + 0.1, 1e-15);
  EXPECT_EQ(sc.verdict->downhill_from, "plane \"slope\"");
  const RunResult r = run(sc);
  ASSERT_EQ(r.verdicts.size(), 1u);
  const RockVerdict& v = r.verdicts[0];
  EXPECT_EQ(v.name, "rock");
  EXPECT_EQ(v.outcome, RockOutcome::Stopped) << "final speed " << v.final_speed;
  // At rest against the log: its centre a sphere and a log radius (0.2 m) upslope of the log's
  // axis, along the slope; the line is the log's radius downhill of the axis, horizontally.
  EXPECT_NEAR(v.upslope_distance, 0.2 * std::cos(kSlope) + 0.1, 0.01);
  EXPECT_GT(v.rest_time, 0.0);
  EXPECT_GE(v.decided_time - v.rest_time, 1.0 - 1e-9);
  EXPECT_EQ(scenario_verdict(r.verdicts), RockOutcome::Stopped);
}

TEST(Verdict, TheSameSphereWithNothingToStopItPasses) {
  const CompiledScenario sc = compile(parse_scenario(rolling_into_log(false), "log.toml"));
  ASSERT_TRUE(sc.verdict);
  const RunResult r = run(sc);
  ASSERT_EQ(r.verdicts.size(), 1u);
  const RockVerdict& v = r.verdicts[0];
  EXPECT_EQ(v.outcome, RockOutcome::Passed);
  // Rolling without slip from rest: a = 5/7 g sin(theta) along the slope, from its start
  // x0 = -cos(theta) + 0.1 sin(theta) to the line, (x_line - x0) / cos(theta) along the slope.
  const double x0 = -std::cos(kSlope) + 0.1 * std::sin(kSlope);
  const double x_line = 0.1 * std::sin(kSlope) + 0.1;
  const double along = (x_line - x0) / std::cos(kSlope);  // [m] along the slope
  const double a = 5.0 / 7.0 * 9.81 * std::sin(kSlope);
  const double t_cross = std::sqrt(2.0 * along / a);
  EXPECT_NEAR(v.crossing_time, t_cross, 0.005 * t_cross);
  EXPECT_LT(v.upslope_distance, 0.0);
}

}  // namespace
}  // namespace stemdem
