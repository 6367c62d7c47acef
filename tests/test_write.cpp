// Tests of the scenario writer (scenario/write.hpp): every example file, and scenarios of rocks
// (clumps, a terrain, rolling resistance), read, written and read again, give the same text the
// second time and compile to the same model (same step count, time step, masses, strengths,
// bodies and contact laws).
#include "scenario/write.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>

#include "scenario/compile.hpp"
#include "scenario/parse.hpp"
#include "physics_fixtures.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

class WriteExample : public ::testing::TestWithParam<std::string> {};

TEST_P(WriteExample, ReadWriteReadGivesTheSameScenario) {
  const ScenarioSpec first = parse_scenario_file(test::example_path(GetParam()).string());
  const std::string text = scenario_to_toml(first, "a header\nof two lines");
  EXPECT_EQ(text.rfind("# a header\n# of two lines\n", 0), 0u);
  const ScenarioSpec second = parse_scenario(text, "written.toml");
  EXPECT_EQ(scenario_to_toml(second, "a header\nof two lines"), text) << "a fixed point";
  const CompiledScenario a = compile(first), b = compile(second);
  EXPECT_EQ(a.step_count, b.step_count);
  EXPECT_EQ(a.model.time_step, b.model.time_step);
  EXPECT_EQ(a.history_interval, b.history_interval);
  ASSERT_EQ(a.model.node_count(), b.model.node_count());
  for (int n = 0; n < a.model.node_count(); ++n) {
    EXPECT_EQ(a.model.node_mass[static_cast<std::size_t>(n)], b.model.node_mass[static_cast<std::size_t>(n)]);
    EXPECT_EQ(a.model.node_initial_position[static_cast<std::size_t>(n)],
              b.model.node_initial_position[static_cast<std::size_t>(n)]);
  }
  ASSERT_EQ(a.model.bond_count(), b.model.bond_count());
  for (std::size_t k = 0; k < a.model.bonds.size(); ++k) {
    EXPECT_EQ(a.model.bonds[k].bending.m_rupt, b.model.bonds[k].bending.m_rupt);
    EXPECT_EQ(a.model.bonds[k].bending.m_elast, b.model.bonds[k].bending.m_elast);
  }
  ASSERT_EQ(a.model.body_count(), b.model.body_count());
  for (std::size_t k = 0; k < a.model.bodies.size(); ++k) {
    EXPECT_EQ(a.model.bodies[k].mass, b.model.bodies[k].mass);
    EXPECT_EQ(a.model.bodies[k].radius, b.model.bodies[k].radius);
    EXPECT_EQ(a.model.body_initial_position[k], b.model.body_initial_position[k]);
  }
  EXPECT_EQ(a.model.contact_laws.size(), b.model.contact_laws.size());
  EXPECT_EQ(a.probe.has_value(), b.probe.has_value());
}

INSTANTIATE_TEST_SUITE_P(Examples, WriteExample,
                         ::testing::Values("cantilever_tip_load.toml", "drop_weight_break.toml",
                                           "drop_weight_impact.toml", "free_vibration.toml",
                                           "press_three_point.toml",
                                           "simply_supported_central_load.toml",
                                           "single_bond_cyclic.toml", "three_point_bending.toml",
                                           "rockfall/stump_pushed.toml"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           return std::filesystem::path(p.param).stem().string();
                         });

// Rocks: a free clump of spheres turned by the user, a fixed preset clump, a terrain from a grid
// file and a law with rolling resistance; with no stems, so no [materials] either.
constexpr const char* kRocks = R"([simulation]
duration = 0.002
gravity = [0, 0, -9.81]

[[bodies]]
name = "ground"
shape = "terrain"
material = "soil"
position = [-100, -200, 1]
grid = "dem.asc"

[[bodies]]
name = "block"
shape = "clump"
material = "granite"
position = [1.5, 1.5, 2.5]
spheres = [[0, 0, 0, 0.2], [0.3, 0.1, 0, 0.15], [-0.2, 0, 0.1, 0.1]]
rotation_axis = [0, 1, 1]
rotation_angle = 25
motion = "free"
mass = 40
velocity = [1, 0, -2]
angular_velocity = [0, 3, 0]

[[bodies]]
name = "slab"
shape = "clump"
material = "granite"
position = [3, 3, 2.5]
preset = "platy"
semi_axes = [0.3, 0.2, 0.05]

[[contact_laws]]
materials = ["granite", "soil"]
law = "hertz"
effective_modulus = 1e8
restitution = 0.4
friction = 0.6
rolling_resistance = 0.3

[[contact_laws]]
materials = ["granite", "granite"]
law = "linear"
stiffness = 1e6
)";

// 5 x 5 vertices 1 m apart from (100.5, 200.5), a gentle slope.
constexpr const char* kDem =
    "ncols 5\nnrows 5\nxllcorner 100\nyllcorner 200\ncellsize 1\n"
    "0.4 0.4 0.4 0.4 0.4\n0.3 0.3 0.3 0.3 0.3\n0.2 0.2 0.2 0.2 0.2\n0.1 0.1 0.1 0.1 0.1\n"
    "0 0 0 0 0\n";

void expect_same_bodies(const BodySpec& a, const BodySpec& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.shape, b.shape);
  EXPECT_EQ(a.material, b.material);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.motion, b.motion);
  ASSERT_EQ(a.spheres.size(), b.spheres.size()) << a.name;
  for (std::size_t k = 0; k < a.spheres.size(); ++k) {
    EXPECT_EQ(a.spheres[k].centre, b.spheres[k].centre) << a.name << " " << k;
    EXPECT_EQ(a.spheres[k].radius, b.spheres[k].radius) << a.name << " " << k;
  }
  EXPECT_EQ(a.preset, b.preset);
  EXPECT_EQ(a.semi_axes, b.semi_axes);
  EXPECT_EQ(a.rotation_axis, b.rotation_axis);
  EXPECT_EQ(a.rotation_angle, b.rotation_angle);
  EXPECT_EQ(a.grid, b.grid);
  EXPECT_EQ(a.grid_path, b.grid_path);
  EXPECT_EQ(a.mass, b.mass);
  EXPECT_EQ(a.density, b.density);
  EXPECT_EQ(a.velocity, b.velocity);
  EXPECT_EQ(a.angular_velocity, b.angular_velocity);
}

TEST(WriteRocks, ClumpsTerrainAndRollingResistanceReadBackTheSame) {
  const test::TempDir dir;
  dir.write("dem.asc", kDem);
  const ScenarioSpec first = parse_scenario_file(dir.write("rocks.toml", kRocks));
  const std::string text = scenario_to_toml(first, "");
  // Written where it was read, so that the grid is found next to it.
  const ScenarioSpec second = parse_scenario(text, dir.file("written.toml"));
  EXPECT_EQ(scenario_to_toml(second, ""), text) << "a fixed point";
  EXPECT_TRUE(second.materials.empty());
  EXPECT_TRUE(second.stems.empty());
  ASSERT_EQ(second.bodies.size(), first.bodies.size());
  for (std::size_t k = 0; k < first.bodies.size(); ++k) expect_same_bodies(first.bodies[k], second.bodies[k]);
  ASSERT_EQ(second.contact_laws.size(), 2U);
  EXPECT_EQ(second.contact_laws[0].rolling_resistance, std::optional<double>(0.3));
  EXPECT_FALSE(second.contact_laws[1].rolling_resistance);

  const CompiledScenario a = compile(first), b = compile(second);
  EXPECT_EQ(a.step_count, b.step_count);
  EXPECT_EQ(a.model.time_step, b.model.time_step);
  ASSERT_EQ(a.model.body_count(), b.model.body_count());
  for (std::size_t k = 0; k < a.model.bodies.size(); ++k) {
    const BodyParams &x = a.model.bodies[k], &y = b.model.bodies[k];
    EXPECT_EQ(x.mass, y.mass);
    EXPECT_EQ(x.inertia, y.inertia);
    EXPECT_EQ(x.radius, y.radius);
    EXPECT_EQ(x.sphere_count, y.sphere_count);
    EXPECT_EQ(a.model.body_initial_position[k], b.model.body_initial_position[k]);
    EXPECT_EQ(a.model.body_initial_orientation[k].coeffs(), b.model.body_initial_orientation[k].coeffs());
  }
  EXPECT_EQ(a.model.body_sphere_offset, b.model.body_sphere_offset);
  EXPECT_EQ(a.model.body_sphere_radius, b.model.body_sphere_radius);
  ASSERT_EQ(a.model.terrains.size(), 1U);
  ASSERT_EQ(b.model.terrains.size(), 1U);
  EXPECT_EQ(a.model.terrains[0].x0, b.model.terrains[0].x0);
  EXPECT_EQ(a.model.terrains[0].y0, b.model.terrains[0].y0);
  EXPECT_EQ(a.model.terrains[0].height, b.model.terrains[0].height);
  ASSERT_EQ(a.model.contact_laws.size(), b.model.contact_laws.size());
  for (std::size_t k = 0; k < a.model.contact_laws.size(); ++k)
    EXPECT_EQ(a.model.contact_laws[k].rolling_resistance, b.model.contact_laws[k].rolling_resistance);
  EXPECT_EQ(a.model.contact_laws[0].rolling_resistance, 0.3);
  EXPECT_EQ(a.initial_state.body_angular_momentum, b.initial_state.body_angular_momentum);
}

// The same with a stem and its material, a free sphere rock and a preset rock that is free.
TEST(WriteRocks, RocksBesideAStemReadBackTheSame) {
  const test::TempDir dir;
  dir.write("dem.asc", kDem);
  std::string with_stem = std::string(kRocks);
  with_stem.replace(with_stem.find("[[bodies]]"), 0,
                    "[materials.spruce]\nyoungs_modulus = 13e9\ndensity = 900\n"
                    "modulus_of_rupture = 50e6\nelastic_limit = 30e6\n\n"
                    "[[stems]]\nname = \"tree\"\nmaterial = \"spruce\"\nstart = [2, 2, 1.5]\n"
                    "end = [2, 2, 3]\ndiameter = 0.2\nsegments = 3\n\n"
                    "[[supports]]\nstem = \"tree\"\nnode = 0\nfixed = [\"all\"]\n\n");
  with_stem += "\n[[bodies]]\nname = \"boulder\"\nshape = \"clump\"\nmaterial = \"granite\"\n"
               "position = [3, 1.5, 3]\npreset = \"box\"\nsemi_axes = [0.3, 0.25, 0.2]\n"
               "motion = \"free\"\ndensity = 2600\n";
  const ScenarioSpec first = parse_scenario_file(dir.write("rocks.toml", with_stem));
  const std::string text = scenario_to_toml(first, "");
  const ScenarioSpec second = parse_scenario(text, dir.file("written.toml"));
  EXPECT_EQ(scenario_to_toml(second, ""), text);
  ASSERT_EQ(second.bodies.size(), 4U);
  for (std::size_t k = 0; k < first.bodies.size(); ++k) expect_same_bodies(first.bodies[k], second.bodies[k]);
  const CompiledScenario a = compile(first), b = compile(second);
  EXPECT_EQ(a.model.time_step, b.model.time_step);
  ASSERT_EQ(a.model.body_count(), b.model.body_count());
  for (std::size_t k = 0; k < a.model.bodies.size(); ++k) {
    EXPECT_EQ(a.model.bodies[k].mass, b.model.bodies[k].mass);
    EXPECT_EQ(a.model.bodies[k].inertia, b.model.bodies[k].inertia);
    EXPECT_EQ(a.model.body_initial_position[k], b.model.body_initial_position[k]);
  }
}

// [verdict]: every key but line_offset (exclusive with line_point), then line_offset alone.
TEST(WriteVerdict, EveryKeyReadsBackTheSame) {
  const std::string doc = R"([simulation]
duration = 0.01

[[bodies]]
name = "rock"
shape = "sphere"
material = "granite"
motion = "free"
position = [0, 0, 1]
radius = 0.2
density = 2650

[verdict]
stop_speed = 0.3
stop_time = 1.5
downhill_direction = [0.6, -0.8]
line_point = [4, 2.5]
domain = [-20, 30, -8, 8]
)";
  const ScenarioSpec first = parse_scenario(doc, "v.toml");
  const std::string text = scenario_to_toml(first, "");
  const ScenarioSpec second = parse_scenario(text, "written.toml");
  EXPECT_EQ(scenario_to_toml(second, ""), text);
  ASSERT_TRUE(second.verdict);
  const VerdictSpec& a = *first.verdict;
  const VerdictSpec& b = *second.verdict;
  EXPECT_EQ(b.stop_speed, a.stop_speed);
  EXPECT_EQ(b.stop_time, a.stop_time);
  EXPECT_EQ(b.downhill_direction, a.downhill_direction);
  EXPECT_EQ(b.line_point, a.line_point);
  EXPECT_EQ(b.domain, a.domain);
  EXPECT_FALSE(b.line_offset);
  const std::string with_offset =
      doc.substr(0, doc.find("line_point")) + "line_offset = -1.25\n";
  const ScenarioSpec third = parse_scenario(scenario_to_toml(parse_scenario(with_offset, "o.toml"), ""), "o2.toml");
  ASSERT_TRUE(third.verdict);
  EXPECT_EQ(third.verdict->line_offset, -1.25);
  EXPECT_FALSE(third.verdict->line_point);
  // No table, none written.
  EXPECT_EQ(scenario_to_toml(parse_scenario(doc.substr(0, doc.find("[verdict]")), "n.toml"), "")
                .find("verdict"),
            std::string::npos);
}

// A summed probe and [[output.probes]] read back the same.
TEST(WriteProbes, SummedAndExtraProbesReadBackTheSame) {
  const std::string small = test::kSmallScenario;
  const std::string doc = small.substr(0, small.find("[output]")) + R"(
[output]
probe = { stem = "stem", nodes = [1, -1], direction = [0, 0, -1] }

[[output.probes]]
name = "tip"
stem = "stem"
node = -1
direction = [0, 1, 0]

[[output.probes]]
name = "pair"
stem = "stem"
nodes = [0, 2]
)";
  const ScenarioSpec first = parse_scenario(doc, "p.toml");
  const std::string text = scenario_to_toml(first, "");
  const ScenarioSpec second = parse_scenario(text, "written.toml");
  EXPECT_EQ(scenario_to_toml(second, ""), text);
  ASSERT_TRUE(second.output.probe);
  EXPECT_EQ(second.output.probe->nodes, first.output.probe->nodes);
  ASSERT_EQ(second.output.probes.size(), 2U);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(second.output.probes[k].name, first.output.probes[k].name);
    EXPECT_EQ(second.output.probes[k].nodes, first.output.probes[k].nodes);
    EXPECT_EQ(second.output.probes[k].node.node, first.output.probes[k].node.node);
    EXPECT_EQ(second.output.probes[k].direction, first.output.probes[k].direction);
  }
}

// bond_history = false and bond_history_interval read back the same; the default writes neither.
TEST(WriteOutput, BondHistoryKeysReadBackTheSame) {
  const std::string small = test::kSmallScenario;
  for (const char* keys : {"bond_history = false\n", "bond_history_interval = 0.002\n", ""}) {
    const ScenarioSpec first = parse_scenario(small + keys, "b.toml");
    const std::string text = scenario_to_toml(first, "");
    const ScenarioSpec second = parse_scenario(text, "written.toml");
    EXPECT_EQ(second.output.bond_history, first.output.bond_history) << keys;
    EXPECT_EQ(second.output.bond_history_interval, first.output.bond_history_interval) << keys;
    if (*keys == '\0') EXPECT_EQ(text.find("bond_history"), std::string::npos);
  }
}

// Anchors and cables: every key, a cable to a fixed point and one between two nodes.
TEST(WriteStructures, AnchorsAndCablesReadBackTheSame) {
  const std::string doc = R"([simulation]
duration = 0.01

[materials.spruce]
youngs_modulus = 13e9
density = 900
modulus_of_rupture = 50e6
elastic_limit = 30e6

[[stems]]
name = "stump"
material = "spruce"
start = [0, 0, 0]
end = [0, 0, 1.5]
diameter = 0.3
segments = 5

[[stems]]
name = "log"
material = "spruce"
start = [1, 0, 0.2]
end = [3, 0, 0.2]
diameter = 0.3
segments = 8

[[anchors]]
stem = "stump"
node = 0
stiffness = 2e5
yield_moment = 2e4
plastic_stiffness = 1e4
failure_rotation = 0.3

[[cables]]
stem = "stump"
node = -1
anchor_point = [-5, 0, 0]
stiffness = 1e5
breaking_force = 5e4

[[cables]]
stem = "stump"
at = 0.5
to_stem = "log"
to_at = 0
stiffness = 2e5
breaking_force = 3e4
rest_length = 1.1
)";
  const ScenarioSpec first = parse_scenario(doc, "s.toml");
  const std::string text = scenario_to_toml(first, "");
  const ScenarioSpec second = parse_scenario(text, "written.toml");
  EXPECT_EQ(scenario_to_toml(second, ""), text) << "a fixed point";
  ASSERT_EQ(second.anchors.size(), 1U);
  EXPECT_EQ(second.anchors[0].node.node, 0);
  EXPECT_EQ(second.anchors[0].plastic_stiffness, 1e4);
  ASSERT_EQ(second.cables.size(), 2U);
  EXPECT_EQ(second.cables[0].anchor_point, std::optional<Vec3>(Vec3(-5, 0, 0)));
  EXPECT_FALSE(second.cables[0].rest_length);
  ASSERT_TRUE(second.cables[1].to);
  EXPECT_EQ(second.cables[1].to->stem, "log");
  EXPECT_EQ(second.cables[1].to->at, 0.0);
  EXPECT_EQ(second.cables[1].rest_length, 1.1);
  const CompiledScenario a = compile(first), b = compile(second);
  ASSERT_EQ(b.model.anchors.size(), 1U);
  EXPECT_EQ(a.model.anchors[0].node, b.model.anchors[0].node);
  EXPECT_EQ(a.model.anchors[0].law.failure_rotation, b.model.anchors[0].law.failure_rotation);
  ASSERT_EQ(b.model.cables.size(), 2U);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(a.model.cables[k].node, b.model.cables[k].node);
    EXPECT_EQ(a.model.cables[k].to_node, b.model.cables[k].to_node);
    EXPECT_EQ(a.model.cables[k].rest_length, b.model.cables[k].rest_length);
  }
  EXPECT_EQ(a.model.time_step, b.model.time_step);
}

// A bilateral cable (a link) reads back bilateral; a cable is written without the key.
TEST(WriteStructures, ABilateralCableReadsBackBilateral) {
  const std::string doc = R"([simulation]
duration = 0.01

[materials.spruce]
youngs_modulus = 13e9
density = 900
modulus_of_rupture = 50e6
elastic_limit = 30e6

[[stems]]
name = "log"
material = "spruce"
start = [0, 0, 0.2]
end = [2, 0, 0.2]
diameter = 0.3
segments = 4

[[cables]]
stem = "log"
node = 0
anchor_point = [-1, 0, 0.2]
stiffness = 1e5
breaking_force = 5e4
bilateral = true

[[cables]]
stem = "log"
node = -1
anchor_point = [3, 0, 0.2]
stiffness = 1e5
breaking_force = 5e4
)";
  const std::string text = scenario_to_toml(parse_scenario(doc, "s.toml"), "");
  EXPECT_EQ(text.find("bilateral"), text.rfind("bilateral")) << "written once:\n" << text;
  const ScenarioSpec second = parse_scenario(text, "written.toml");
  ASSERT_EQ(second.cables.size(), 2U);
  EXPECT_TRUE(second.cables[0].bilateral);
  EXPECT_FALSE(second.cables[1].bilateral);
  EXPECT_TRUE(compile(second).model.cables[0].bilateral);
}

}  // namespace
}  // namespace stemdem
