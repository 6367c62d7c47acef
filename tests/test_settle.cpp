// Tests of physics/settle: a log held by two stumps on a plane slope settles onto the plane and
// stays (no overlap beyond the static sag of its contacts, no drift after the settling); a free
// body is held during the settling and released as it was; the ledger starts at the release.
#include "physics/settle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "physics/contact_geometry.hpp"
#include "physics/step.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"

namespace stemdem {
namespace {

// A 6 m log (0.3 m, 900 kg/m^3, 382 kg) across a 30 degree plane slope, held by two rigid stumps
// on its downhill side, and a free sphere far off; contacts: k = 1e6 N/m.
const std::string kScenario = R"([simulation]
duration = 0.3
settling_time = 1.0

[materials.wood]
youngs_modulus = 10e9
density = 900
modulus_of_rupture = 50e6
elastic_limit_ratio = 0.6

[[bodies]]
name = "ground"
shape = "plane"
material = "soil"
position = [0, 0, 0]
normal = [0.5, 0, 0.86602540378443865]

[[bodies]]
name = "rock"
shape = "sphere"
material = "granite"
motion = "free"
radius = 0.5
density = 2650
position = [-20, 0, 20]
velocity = [3, 0, 0]

[[structures]]
name = "fence"
kind = "felled_logs"
material = "wood"
log_count = 1
log_length = 6.0
diameter = 0.3
position = [1.0, 0.0]
stump_kind = "rigid"
stump_diameter = 0.2
stump_height = 1.0

[[contact_laws]]
materials = ["wood", "soil"]
law = "linear"
stiffness = 1e6
restitution = 0.2
friction = 0.6

[[contact_laws]]
materials = ["wood", "wood"]
law = "linear"
stiffness = 1e6
restitution = 0.2
friction = 0.3

[[contact_laws]]
materials = ["granite", "soil"]
law = "linear"
stiffness = 1e8
restitution = 0.3
friction = 0.6
)";

const Vec3 kNormal(0.5, 0.0, 0.86602540378443865);

TEST(Settle, LogsRestOnThePlaneAndDoNotDriftAfterwards) {
  const CompiledScenario c = compile(parse_scenario(kScenario, "settle.toml"));
  ASSERT_TRUE(c.settling);
  const SettleReport& r = *c.settling;
  EXPECT_NEAR(r.duration, 1.0, c.model.time_step);
  EXPECT_DOUBLE_EQ(r.damping, kDefaultSettlingDamping);
  const Model& m = c.model;
  const State& s0 = c.initial_state;
  EXPECT_EQ(s0.time, 0.0);
  EXPECT_EQ(s0.step, 0);
  // At rest: the residual kinetic energy is a tiny fraction of the log's potential energy per
  // metre of height (m g ~ 3.8 kN for 382 kg).
  EXPECT_LT(r.kinetic_energy, 1e-3);
  EXPECT_LT(r.max_speed, 1e-3);
  // Overlap with the plane: the static sag under the log's weight is at most the node's weight
  // over the contact stiffness, 2 x 16 kg x 9.81 / 1e6 = 0.3 mm (an end node carries half a
  // segment, an inner one a whole one; the stumps take part of the downhill pull, friction the
  // rest): below 1 % of the radius (1.5 mm). Anything more would be a log sunk into the ground.
  for (NodeIndex n = 0; n < m.node_count(); ++n) {
    const double overlap = m.node_radius[n] - s0.position[n].dot(kNormal);
    EXPECT_LT(overlap, 0.01 * m.node_radius[n]) << "node " << n;
  }
  // The ledger starts at the release.
  EXPECT_EQ(s0.energy.work_gravity, 0.0);
  EXPECT_EQ(s0.energy.local_damping, 0.0);
  EXPECT_DOUBLE_EQ(s0.initial_energy, s0.energy.stored());
  // The rock was held: where it was, with its initial velocity.
  const std::size_t rock = 1;
  EXPECT_EQ(s0.body_position[rock], m.body_initial_position[rock]);
  EXPECT_EQ(s0.body_velocity[rock], Vec3(3, 0, 0));
  // Run on without damping for 0.1 s (the rock is 20 m away): the log stays within 0.1 mm, a
  // fraction of its static sag (0.3 mm).
  State s = s0;
  for (int k = 0; k < static_cast<int>(0.1 / m.time_step); ++k) step(m, s);
  double drift = 0.0;
  for (NodeIndex n = 0; n < m.node_count(); ++n) drift = std::max(drift, (s.position[n] - s0.position[n]).norm());
  EXPECT_LT(drift, 1e-4);
}

// The example: three logs and six anchored stumps on the bumpy terrain grid, settled for 1 s,
// its ground contact 10 times stiffer (1e7 N/m). A straight log on a bumpy grid may rest on one
// node (and its stumps): that node then carries at most the log's weight over the cosine of the
// slope, 6.84 kN / cos 35 deg = 8.4 kN, an overlap of 0.84 mm, below 1 % of the smallest node
// radius (1.5 mm): every node's overlap with the terrain (its radius less its distance to the
// nearest triangle) must stay below that. (With the example's own 1e6 N/m, a log resting on one
// node sinks 7 mm into the ground: the contact law's compliance, not a placement error.) Run on
// undamped for 0.2 s, no node moves by more than 0.1 mm.
TEST(Settle, TheExamplesLogsRestOnTheTerrainAndStay) {
  ScenarioSpec spec = parse_scenario_file(std::string(STEMDEM_SOURCE_DIR) +
                                          "/examples/rockfall/felled_logs_settling.toml");
  ASSERT_EQ(spec.contact_laws.at(0).material_b, "soil");
  spec.contact_laws[0].stiffness = 1e7;
  const CompiledScenario c = compile(spec);
  ASSERT_TRUE(c.settling);
  EXPECT_LT(c.settling->max_speed, 1e-3);
  const Model& m = c.model;
  const HeightGrid& g = m.terrains.at(0);
  const State& s0 = c.initial_state;
  for (NodeIndex n = 0; n < m.node_count(); ++n) {
    double distance = 1e9;
    for (std::int32_t t = 0; t < g.triangle_count(); ++t) {
      Vec3 a, b, cc;
      if (triangle_corners(g, t, a, b, cc))
        distance = std::min(distance, (s0.position[n] - closest_on_triangle(s0.position[n], a, b, cc).point).norm());
    }
    EXPECT_LT(m.node_radius[n] - distance, 0.01 * m.node_radius[n]) << "node " << n;
  }
  State s = s0;
  for (int k = 0; k < static_cast<int>(0.2 / m.time_step); ++k) step(m, s);
  double drift = 0.0;
  for (NodeIndex n = 0; n < m.node_count(); ++n) drift = std::max(drift, (s.position[n] - s0.position[n]).norm());
  EXPECT_LT(drift, 1e-4);
}

TEST(Settle, WithoutSettlingTheInitialStateIsTheLaidOutOne) {
  std::string text = kScenario;
  text.replace(text.find("settling_time = 1.0"), 19, "");
  const CompiledScenario c = compile(parse_scenario(text, "settle.toml"));
  EXPECT_FALSE(c.settling);
  for (NodeIndex n = 0; n < c.model.node_count(); ++n)
    EXPECT_EQ(c.initial_state.position[n], c.model.node_initial_position[n]);
}

}  // namespace
}  // namespace stemdem
