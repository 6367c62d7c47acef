// Tests of the scenario reader: a complete scenario lands in the right spec fields, and every
// validation rule produces a message that names the file, line, key and value.
#include "scenario/parse.hpp"

#include "scenario/compile.hpp"
#include "scenario/keys.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "test_support.hpp"

namespace stemdem {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using test::bad;
using test::BadInput;
using test::line_of;
using test::replaced;
using test::TempDir;

// Every key, most with a value other than its default.
constexpr std::string_view kFull = R"([scenario]
name = "three-point bending"
description = "full test"

[simulation]
duration = 0.5
time_step = 2e-6
time_step_safety = 0.3
gravity = [0, 0, -9.8]
local_damping = 0.1
stop_after_failure = 0.005

[materials.fresh_spruce]
youngs_modulus = 13e9
shear_modulus = 0.8e9
density = 900
modulus_of_rupture = 50e6
elastic_limit = 30e6
alpha_nl = 0.25
alpha_unld = 1.5
shear_factor = 0.85

[materials.fresh_spruce.damping]
normal = 0.01
shear = 0.02
twist = 0.03
bending = 0.04

[materials.dry_oak]
youngs_modulus = 12000000000
density = 700
modulus_of_rupture = 90e6
elastic_limit_ratio = 0.6

[[stems]]
name = "stem"
material = "fresh_spruce"
start = [0, 0, 0]
end = [1, 0, 0]
diameter = 0.08
segments = 20

[[stems]]
name = "branch"
material = "dry_oak"
start = [0.5, 0, 0]
direction = [0, 1, 1]
length = 0.6
base_diameter = 0.03
top_diameter = 0.01
segment_length = 0.05

[[supports]]
stem = "stem"
node = 0
fixed = ["translations", "rx"]

[[supports]]
stem = "stem"
node = -1
fixed = ["z", "y", "z"]

[[motions]]
stem = "stem"
at = 0.5
dof = "z"
displacement = { times = [0, 0.1, 0.2], values = [0, -0.01, -0.005] }

[[motions]]
stem = "branch"
node = -1
dof = "rx"
velocity = { times = [0, 0.01], values = [0, -0.05] }

[[loads]]
stem = "branch"
node = 12
force = [0, 0, -1000]
ramp = { times = [0, 0.1], values = [0, 1] }

[[loads]]
stem = "stem"
at = 1
moment = [1, 2, 3]

[[initial_velocities]]
stem = "stem"
velocity = [0, 0, 1]

[[initial_velocities]]
stem = "branch"
node = 3
angular_velocity = [0, 0, 2]

[output]
history_interval = 1e-4
probe = { stem = "stem", at = 0.5, direction = [0, 0, -2] }
)";

// Rigid bodies and contact laws: every key of both sections, and a body probe.
constexpr std::string_view kImpact = R"([simulation]
duration = 0.05

[materials.fresh_spruce]
youngs_modulus = 10e9
density = 800
modulus_of_rupture = 40e6
elastic_limit_ratio = 0.6

[[stems]]
name = "stem"
material = "fresh_spruce"
start = [0, 0, 0]
end = [1, 0, 0]
diameter = 0.06
segments = 20

[[bodies]]
name = "striker"
shape = "cylinder"
material = "steel"
position = [0.5, 0, 0.08]
axis = [0, 1, 0]
radius = 0.05
length = 0.1
motion = "free"
mass = 10
velocity = [0, 0, -1]
drop_height = 0.5
fixed = ["x", "y", "rotations"]

[[bodies]]
name = "rock"
shape = "sphere"
material = "granite"
position = [0.2, 0, 0.5]
radius = 0.1
motion = "free"
density = 2700
velocity = [1, 0, 0]
angular_velocity = [0, 2, 0]

[[bodies]]
name = "ground"
shape = "plane"
material = "soil"
position = [0, 0, -0.5]
normal = [0, 0.1, 1]

[[bodies]]
name = "press"
shape = "sphere"
material = "steel"
position = [0.8, 0, 0.2]
radius = 0.02
motion = "prescribed"
velocity_x = { times = [0], values = [0.1] }
velocity_z = { times = [0, 0.01], values = [0, -0.5] }

[[contact_laws]]
materials = ["steel", "fresh_spruce"]
law = "hysteretic"
stiffness = 1e7
unloading_stiffness = 3e7
friction = 0.4
tangential_ratio = 0.3

[[contact_laws]]
materials = ["fresh_spruce", "granite"]
law = "hertz"
effective_modulus = 1e9
restitution = 0.6

[[contact_laws]]
materials = ["soil", "soil"]
law = "linear"
stiffness = 5e6

[output]
probe = { body = "striker", direction = [0, 0, -2] }
)";

// The smallest valid scenario (plus a support and a motion); the bad cases are edits of it.
constexpr std::string_view kSimulation = "[simulation]\nduration = 0.5\n\n";
constexpr std::string_view kMaterial =
    "[materials.spruce]\nyoungs_modulus = 13e9\ndensity = 900\nmodulus_of_rupture = 50e6\n"
    "elastic_limit = 30e6\n\n";
constexpr std::string_view kStem =
    "[[stems]]\nname = \"stem\"\nmaterial = \"spruce\"\nstart = [0, 0, 0]\nend = [1, 0, 0]\n"
    "diameter = 0.08\nsegments = 20\n\n";
constexpr std::string_view kSupport =
    "[[supports]]\nstem = \"stem\"\nnode = 0\nfixed = [\"x\", \"y\", \"z\"]\n\n";
constexpr std::string_view kMotion =
    "[[motions]]\nstem = \"stem\"\nat = 0.5\ndof = \"z\"\n"
    "displacement = { times = [0, 0.1], values = [0, -0.01] }\n\n";

std::string base() {
  return std::string(kSimulation) + std::string(kMaterial) + std::string(kStem) +
         std::string(kSupport) + std::string(kMotion);
}

std::string edit(std::string_view from, std::string_view to) { return replaced(base(), from, to); }

std::string repeated(std::string_view s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

std::string appended(std::string_view extra) { return base() + std::string(extra); }

// base() plus one body of each shape and motion and a contact law; the bad cases of
// [[bodies]] and [[contact_laws]] are edits of it.
constexpr std::string_view kSphere =
    "[[bodies]]\nname = \"rock\"\nshape = \"sphere\"\nmaterial = \"granite\"\n"
    "position = [0.5, 0, 0.3]\nradius = 0.1\nmotion = \"free\"\ndensity = 2700\n"
    "velocity = [0, 0, -3]\n\n";
constexpr std::string_view kPlane =
    "[[bodies]]\nname = \"ground\"\nshape = \"plane\"\nmaterial = \"soil\"\n"
    "position = [0, 0, -0.5]\nnormal = [0, 0, 1]\n\n";
constexpr std::string_view kCylinder =
    "[[bodies]]\nname = \"nose\"\nshape = \"cylinder\"\nmaterial = \"steel\"\n"
    "position = [0.5, 0, 0.1]\naxis = [0, 1, 0]\nlength = 0.2\nradius = 0.05\n"
    "motion = \"prescribed\"\nvelocity_z = { times = [0, 0.1], values = [0, -0.02] }\n\n";
constexpr std::string_view kLaw =
    "[[contact_laws]]\nmaterials = [\"steel\", \"spruce\"]\nlaw = \"linear\"\nstiffness = 1e7\n\n";

std::string with_bodies() {
  return base() + std::string(kSphere) + std::string(kPlane) + std::string(kCylinder) +
         std::string(kLaw);
}

std::string body_edit(std::string_view from, std::string_view to) {
  return replaced(with_bodies(), from, to);
}

// The body or law section, edited.
std::string sphere_edit(std::string_view from, std::string_view to) {
  return base() + replaced(std::string(kSphere), from, to) + std::string(kLaw);
}
std::string plane_edit(std::string_view from, std::string_view to) {
  return base() + replaced(std::string(kPlane), from, to) + std::string(kLaw);
}
std::string cylinder_edit(std::string_view from, std::string_view to) {
  return base() + replaced(std::string(kCylinder), from, to) + std::string(kLaw);
}
std::string law_edit(std::string_view from, std::string_view to) {
  return base() + std::string(kCylinder) + replaced(std::string(kLaw), from, to);
}

// A free clump of two spheres, a terrain and a preset clump; the bad cases of the rocks are edits
// of them (with base() and kLaw: a stem, so that the document is complete).
constexpr std::string_view kClump =
    "[[bodies]]\nname = \"block\"\nshape = \"clump\"\nmaterial = \"granite\"\n"
    "position = [0.5, 0, 0.3]\nspheres = [[0, 0, 0, 0.1], [0.15, 0, 0, 0.08]]\n"
    "motion = \"free\"\ndensity = 2700\n\n";
constexpr std::string_view kPresetClump =
    "[[bodies]]\nname = \"slab\"\nshape = \"clump\"\nmaterial = \"granite\"\n"
    "position = [0.5, 0, 0.3]\npreset = \"platy\"\nsemi_axes = [0.3, 0.2, 0.05]\n\n";
constexpr std::string_view kTerrain =
    "[[bodies]]\nname = \"slope\"\nshape = \"terrain\"\nmaterial = \"soil\"\n"
    "position = [0, 0, -1]\ngrid = \"terrain.asc\"\n\n";

std::string clump_edit(std::string_view from, std::string_view to) {
  return base() + replaced(std::string(kClump), from, to) + std::string(kLaw);
}
std::string preset_edit(std::string_view from, std::string_view to) {
  return base() + replaced(std::string(kPresetClump), from, to) + std::string(kLaw);
}
std::string terrain_edit(std::string_view from, std::string_view to) {
  return base() + replaced(std::string(kTerrain), from, to) + std::string(kLaw);
}

// An anchor at node 5 and a cable from the last node to a fixed point; the bad cases of
// [[anchors]] and [[cables]] are edits of them.
constexpr std::string_view kAnchor =
    "[[anchors]]\nstem = \"stem\"\nnode = 5\nstiffness = 2e5\nyield_moment = 2e4\n"
    "failure_rotation = 0.3\n\n";
constexpr std::string_view kCable =
    "[[cables]]\nstem = \"stem\"\nnode = -1\nanchor_point = [1, 0, 1]\nstiffness = 1e5\n"
    "breaking_force = 5e4\n\n";

std::string anchor_edit(std::string_view from, std::string_view to) {
  return base() + replaced(std::string(kAnchor), from, to);
}
std::string cable_edit(std::string_view from, std::string_view to) {
  return base() + replaced(std::string(kCable), from, to);
}

// The InputError that parsing throws (a test failure and an empty error if none).
InputError parse_error(std::string_view doc, const std::string& file = "bad.toml") {
  return test::error_of([&] { parse_scenario(doc, file); }, doc);
}

// ---------------------------------------------------------------------------------------------
// Valid input

TEST(Parse, FullScenarioRoundTrips) {
  const ScenarioSpec s = parse_scenario(kFull, "full.toml");
  EXPECT_EQ(s.file, "full.toml");
  EXPECT_EQ(s.name, "three-point bending");
  EXPECT_EQ(s.description, "full test");

  EXPECT_DOUBLE_EQ(s.simulation.duration, 0.5);
  ASSERT_TRUE(s.simulation.time_step);
  EXPECT_DOUBLE_EQ(*s.simulation.time_step, 2e-6);
  EXPECT_DOUBLE_EQ(s.simulation.time_step_safety, 0.3);
  EXPECT_EQ(s.simulation.gravity, Vec3(0, 0, -9.8));
  EXPECT_DOUBLE_EQ(s.simulation.local_damping, 0.1);
  ASSERT_TRUE(s.simulation.stop_after_failure);
  EXPECT_DOUBLE_EQ(*s.simulation.stop_after_failure, 0.005);
  EXPECT_EQ(s.simulation.where.line, line_of(kFull, "[simulation]"));

  // In file order, not toml++'s alphabetical order.
  ASSERT_EQ(s.materials.size(), 2U);
  const MaterialSpec& spruce = s.materials[0];
  EXPECT_EQ(spruce.name, "fresh_spruce");
  EXPECT_DOUBLE_EQ(spruce.youngs_modulus, 13e9);
  ASSERT_TRUE(spruce.shear_modulus);
  EXPECT_DOUBLE_EQ(*spruce.shear_modulus, 0.8e9);
  EXPECT_DOUBLE_EQ(spruce.density, 900);
  EXPECT_DOUBLE_EQ(spruce.modulus_of_rupture, 50e6);
  ASSERT_TRUE(spruce.elastic_limit);
  EXPECT_DOUBLE_EQ(*spruce.elastic_limit, 30e6);
  EXPECT_FALSE(spruce.elastic_limit_ratio);
  EXPECT_DOUBLE_EQ(spruce.alpha_nl, 0.25);
  EXPECT_DOUBLE_EQ(spruce.alpha_unld, 1.5);
  EXPECT_DOUBLE_EQ(spruce.shear_factor, 0.85);
  EXPECT_DOUBLE_EQ(spruce.damping.normal, 0.01);
  EXPECT_DOUBLE_EQ(spruce.damping.shear, 0.02);
  EXPECT_DOUBLE_EQ(spruce.damping.twist, 0.03);
  EXPECT_DOUBLE_EQ(spruce.damping.bending, 0.04);
  EXPECT_EQ(spruce.where.file, "full.toml");
  EXPECT_EQ(spruce.where.line, line_of(kFull, "[materials.fresh_spruce]"));
  const MaterialSpec& oak = s.materials[1];
  EXPECT_EQ(oak.name, "dry_oak");
  EXPECT_DOUBLE_EQ(oak.youngs_modulus, 12e9);  // an integer is a number
  EXPECT_FALSE(oak.shear_modulus);
  EXPECT_FALSE(oak.elastic_limit);
  ASSERT_TRUE(oak.elastic_limit_ratio);
  EXPECT_DOUBLE_EQ(*oak.elastic_limit_ratio, 0.6);
  EXPECT_DOUBLE_EQ(oak.alpha_nl, 0.0);  // defaults
  EXPECT_DOUBLE_EQ(oak.alpha_unld, 1.0);
  EXPECT_DOUBLE_EQ(oak.shear_factor, 0.89);
  EXPECT_DOUBLE_EQ(oak.damping.normal, 0.0);
  EXPECT_DOUBLE_EQ(oak.damping.bending, 0.0);

  ASSERT_EQ(s.stems.size(), 2U);
  const StemSpec& stem = s.stems[0];
  EXPECT_EQ(stem.name, "stem");
  EXPECT_EQ(stem.material, "fresh_spruce");
  EXPECT_EQ(stem.start, Vec3(0, 0, 0));
  ASSERT_TRUE(stem.end);
  EXPECT_EQ(*stem.end, Vec3(1, 0, 0));
  EXPECT_FALSE(stem.direction);
  EXPECT_FALSE(stem.length);
  ASSERT_TRUE(stem.diameter);
  EXPECT_DOUBLE_EQ(*stem.diameter, 0.08);
  EXPECT_FALSE(stem.base_diameter);
  ASSERT_TRUE(stem.segments);
  EXPECT_EQ(*stem.segments, 20);
  EXPECT_FALSE(stem.segment_length);
  EXPECT_EQ(stem.where.line, line_of(kFull, "[[stems]]"));
  const StemSpec& branch = s.stems[1];
  EXPECT_EQ(branch.start, Vec3(0.5, 0, 0));
  EXPECT_FALSE(branch.end);
  ASSERT_TRUE(branch.direction);
  EXPECT_EQ(*branch.direction, Vec3(0, 1, 1));  // normalised by compile, not here
  ASSERT_TRUE(branch.length);
  EXPECT_DOUBLE_EQ(*branch.length, 0.6);
  EXPECT_FALSE(branch.diameter);
  ASSERT_TRUE(branch.base_diameter && branch.top_diameter);
  EXPECT_DOUBLE_EQ(*branch.base_diameter, 0.03);
  EXPECT_DOUBLE_EQ(*branch.top_diameter, 0.01);
  EXPECT_FALSE(branch.segments);
  ASSERT_TRUE(branch.segment_length);
  EXPECT_DOUBLE_EQ(*branch.segment_length, 0.05);

  ASSERT_EQ(s.supports.size(), 2U);
  EXPECT_EQ(s.supports[0].node.stem, "stem");
  ASSERT_TRUE(s.supports[0].node.node);
  EXPECT_EQ(*s.supports[0].node.node, 0);
  EXPECT_FALSE(s.supports[0].node.at);
  EXPECT_EQ(s.supports[0].fixed, (std::vector<Dof>{Dof::X, Dof::Y, Dof::Z, Dof::RX}));
  EXPECT_EQ(*s.supports[1].node.node, -1);
  EXPECT_EQ(s.supports[1].fixed, (std::vector<Dof>{Dof::Y, Dof::Z}));  // stored once, in order

  ASSERT_EQ(s.motions.size(), 2U);
  const MotionSpec& push = s.motions[0];
  ASSERT_TRUE(push.node.at);
  EXPECT_DOUBLE_EQ(*push.node.at, 0.5);
  EXPECT_FALSE(push.node.node);
  EXPECT_EQ(push.dof, Dof::Z);
  ASSERT_TRUE(push.displacement);
  EXPECT_FALSE(push.velocity);
  EXPECT_EQ(push.displacement->times, (std::vector<double>{0, 0.1, 0.2}));
  EXPECT_EQ(push.displacement->values, (std::vector<double>{0, -0.01, -0.005}));
  EXPECT_EQ(push.displacement->where.line, line_of(kFull, "displacement = {"));
  const MotionSpec& twist = s.motions[1];
  EXPECT_EQ(twist.node.stem, "branch");
  EXPECT_EQ(twist.dof, Dof::RX);
  ASSERT_TRUE(twist.velocity);
  EXPECT_EQ(twist.velocity->values, (std::vector<double>{0, -0.05}));

  ASSERT_EQ(s.loads.size(), 2U);
  EXPECT_EQ(*s.loads[0].node.node, 12);  // the last node: round(0.6 / 0.05) = 12 segments
  EXPECT_EQ(s.loads[0].force, Vec3(0, 0, -1000));
  EXPECT_EQ(s.loads[0].moment, Vec3::Zero());
  ASSERT_TRUE(s.loads[0].ramp);
  EXPECT_EQ(s.loads[0].ramp->values, (std::vector<double>{0, 1}));
  EXPECT_DOUBLE_EQ(*s.loads[1].node.at, 1.0);
  EXPECT_EQ(s.loads[1].force, Vec3::Zero());
  EXPECT_EQ(s.loads[1].moment, Vec3(1, 2, 3));
  EXPECT_FALSE(s.loads[1].ramp);

  ASSERT_EQ(s.initial_velocities.size(), 2U);
  EXPECT_EQ(s.initial_velocities[0].stem, "stem");
  EXPECT_FALSE(s.initial_velocities[0].node);  // all nodes
  EXPECT_EQ(s.initial_velocities[0].velocity, Vec3(0, 0, 1));
  EXPECT_EQ(s.initial_velocities[0].angular_velocity, Vec3::Zero());
  ASSERT_TRUE(s.initial_velocities[1].node);
  EXPECT_EQ(s.initial_velocities[1].node->stem, "branch");
  EXPECT_EQ(*s.initial_velocities[1].node->node, 3);
  EXPECT_EQ(s.initial_velocities[1].velocity, Vec3::Zero());
  EXPECT_EQ(s.initial_velocities[1].angular_velocity, Vec3(0, 0, 2));

  ASSERT_TRUE(s.output.history_interval);
  EXPECT_DOUBLE_EQ(*s.output.history_interval, 1e-4);
  ASSERT_TRUE(s.output.probe);
  EXPECT_EQ(s.output.probe->node.stem, "stem");
  EXPECT_DOUBLE_EQ(*s.output.probe->node.at, 0.5);
  EXPECT_EQ(s.output.probe->direction, Vec3(0, 0, -2));
  EXPECT_EQ(s.output.probe->where.line, line_of(kFull, "probe = {"));
}

TEST(Parse, MinimalScenarioGetsDefaults) {
  const ScenarioSpec s = parse_scenario(
      std::string(kSimulation) + std::string(kMaterial) + std::string(kStem), "min.toml");
  EXPECT_EQ(s.name, "");
  EXPECT_EQ(s.description, "");
  EXPECT_FALSE(s.simulation.time_step);
  EXPECT_DOUBLE_EQ(s.simulation.time_step_safety, 0.2);
  EXPECT_EQ(s.simulation.gravity, Vec3(0, 0, -9.81));
  EXPECT_DOUBLE_EQ(s.simulation.local_damping, 0.0);
  EXPECT_FALSE(s.simulation.stop_after_failure);
  EXPECT_TRUE(s.supports.empty());
  EXPECT_TRUE(s.motions.empty());
  EXPECT_TRUE(s.loads.empty());
  EXPECT_TRUE(s.initial_velocities.empty());
  EXPECT_FALSE(s.output.history_interval);
  EXPECT_FALSE(s.output.probe);
  EXPECT_FALSE(s.output.checkpoint_interval);
}

TEST(Parse, CheckpointIntervalIsReadInSeconds) {
  const ScenarioSpec s =
      parse_scenario(appended("[output]\ncheckpoint_interval = 0.25\n"), "x.toml");
  ASSERT_TRUE(s.output.checkpoint_interval);
  EXPECT_DOUBLE_EQ(*s.output.checkpoint_interval, 0.25);
  EXPECT_DOUBLE_EQ(*parse_scenario(appended("[output]\ncheckpoint_interval = 2\n"), "x.toml")
                        .output.checkpoint_interval,
                   2.0);
}

TEST(Parse, VtkIntervalAndFormat) {
  const ScenarioSpec none = parse_scenario(appended("[output]\nhistory_interval = 1e-3\n"), "x.toml");
  EXPECT_FALSE(none.output.vtk_interval) << "absent: no ParaView output";
  EXPECT_EQ(none.output.vtk_format, VtkFormat::Binary) << "the default";
  const ScenarioSpec binary = parse_scenario(appended("[output]\nvtk_interval = 0.01\n"), "x.toml");
  ASSERT_TRUE(binary.output.vtk_interval);
  EXPECT_DOUBLE_EQ(*binary.output.vtk_interval, 0.01);
  EXPECT_EQ(binary.output.vtk_format, VtkFormat::Binary);
  const ScenarioSpec ascii = parse_scenario(
      appended("[output]\nvtk_interval = 1\nvtk_format = \"ascii\"\n"), "x.toml");
  EXPECT_DOUBLE_EQ(*ascii.output.vtk_interval, 1.0) << "an integer is a number";
  EXPECT_EQ(ascii.output.vtk_format, VtkFormat::Ascii);
  EXPECT_EQ(parse_scenario(appended("[output]\nvtk_format = \"binary\"\n"), "x.toml")
                .output.vtk_format,
            VtkFormat::Binary);
}

TEST(Parse, AutoTimeStepAndIntegerNumbers) {
  const ScenarioSpec s = parse_scenario(
      edit("duration = 0.5", "duration = 2\ntime_step = \"auto\"\ngravity = [0, 0, -10]"),
      "x.toml");
  EXPECT_DOUBLE_EQ(s.simulation.duration, 2.0);
  EXPECT_FALSE(s.simulation.time_step);
  EXPECT_EQ(s.simulation.gravity, Vec3(0, 0, -10));
}

TEST(Parse, FixedGroupsExpandAndDeduplicate) {
  auto fixed = [](std::string_view list) {
    return parse_scenario(edit("fixed = [\"x\", \"y\", \"z\"]", "fixed = " + std::string(list)),
                          "x.toml")
        .supports.at(0)
        .fixed;
  };
  EXPECT_EQ(fixed(R"(["all"])"),
            (std::vector<Dof>{Dof::X, Dof::Y, Dof::Z, Dof::RX, Dof::RY, Dof::RZ}));
  EXPECT_EQ(fixed(R"(["rotations", "rx"])"), (std::vector<Dof>{Dof::RX, Dof::RY, Dof::RZ}));
  EXPECT_EQ(fixed(R"(["rz", "translations", "x"])"),
            (std::vector<Dof>{Dof::X, Dof::Y, Dof::Z, Dof::RZ}));
}

// The node count is compile()'s (the parser does not re-derive the discretisation): the first
// and last nodes by index, and the node count that segment_length gives.
TEST(Parse, NodeIndexLimitsAreInclusive) {
  auto supported_node = [](const std::string& doc) {
    const CompiledScenario sc = compile(parse_scenario(doc, "x.toml"));
    return sc.model.constrained_nodes.at(0).node;
  };
  EXPECT_EQ(supported_node(edit("node = 0", "node = 20")), 20);
  EXPECT_EQ(supported_node(edit("node = 0", "node = -21")), 0);
  // 1 / 0.3 = 3.33 rounds to 3 segments: nodes 0..3.
  const std::string three = edit("segments = 20", "segment_length = 0.3");
  const std::string stem_only = three.substr(0, three.find("[[supports]]"));
  EXPECT_EQ(supported_node(stem_only + "[[supports]]\nstem = \"stem\"\nnode = 3\nfixed = [\"x\"]\n"),
            3);
  EXPECT_THROW(
      compile(parse_scenario(
          stem_only + "[[supports]]\nstem = \"stem\"\nnode = 4\nfixed = [\"x\"]\n", "x.toml")),
      InputError);
  // A segment_length longer than the stem still gives one segment.
  const std::string one = edit("segments = 20", "segment_length = 5");
  EXPECT_EQ(supported_node(one.substr(0, one.find("[[supports]]")) +
                           "[[supports]]\nstem = \"stem\"\nnode = 1\nfixed = [\"x\"]\n"),
            1);
}

// bond_history: on by default, every history row; switched off, or thinned to an interval.
TEST(Parse, BondHistoryKeys) {
  const ScenarioSpec plain = parse_scenario(base(), "x.toml");
  EXPECT_TRUE(plain.output.bond_history);
  EXPECT_FALSE(plain.output.bond_history_interval);
  EXPECT_FALSE(parse_scenario(appended("[output]\nbond_history = false\n"), "x.toml").output.bond_history);
  const ScenarioSpec thin = parse_scenario(appended("[output]\nbond_history_interval = 0.01\n"), "x.toml");
  EXPECT_TRUE(thin.output.bond_history);
  EXPECT_EQ(thin.output.bond_history_interval, 0.01);
}

// A summed probe (stem and nodes) and named extra probes, in file order.
TEST(Parse, SummedAndExtraProbes) {
  const ScenarioSpec s = parse_scenario(
      appended("[output]\nprobe = { stem = \"stem\", nodes = [9, -10], direction = [0, 0, -1] }\n\n"
               "[[output.probes]]\nname = \"supports\"\nstem = \"stem\"\nnodes = [0, -1]\n"
               "direction = [0, 0, 1]\n\n"
               "[[output.probes]]\nname = \"tip\"\nstem = \"stem\"\nnode = -1\n"),
      "x.toml");
  ASSERT_TRUE(s.output.probe);
  EXPECT_EQ(s.output.probe->name, "");
  EXPECT_EQ(s.output.probe->nodes, (std::vector<int>{9, -10}));
  EXPECT_EQ(s.output.probe->node.stem, "stem");
  ASSERT_EQ(s.output.probes.size(), 2U);
  EXPECT_EQ(s.output.probes[0].name, "supports");
  EXPECT_EQ(s.output.probes[0].nodes, (std::vector<int>{0, -1}));
  EXPECT_EQ(s.output.probes[0].direction, Vec3(0, 0, 1));
  EXPECT_EQ(s.output.probes[1].name, "tip");
  EXPECT_TRUE(s.output.probes[1].nodes.empty());
  EXPECT_EQ(*s.output.probes[1].node.node, -1);
  EXPECT_EQ(s.output.probes[1].direction, Vec3(0, 0, -1));  // default
}

TEST(Parse, InlineAndSectionTablesAreEquivalent) {
  const ScenarioSpec s =
      parse_scenario(edit("displacement = { times = [0, 0.1], values = [0, -0.01] }",
                          "[motions.velocity]\ntimes = [0]\nvalues = [-0.1]") +
                         "[output.probe]\nstem = \"stem\"\nnode = -1\n",
                     "x.toml");
  ASSERT_TRUE(s.motions.at(0).velocity);
  EXPECT_EQ(s.motions[0].velocity->times, std::vector<double>{0.0});
  ASSERT_TRUE(s.output.probe);
  EXPECT_EQ(*s.output.probe->node.node, -1);
  EXPECT_EQ(s.output.probe->direction, Vec3(0, 0, -1));  // default
}

TEST(Parse, DocumentationExampleIsValid) {
  const std::string path = std::string(STEMDEM_SOURCE_DIR) + "/docs/scenario.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const auto section = doc.find("## Complete example");
  ASSERT_NE(section, std::string::npos);
  const auto begin = doc.find("```toml\n", section);
  ASSERT_NE(begin, std::string::npos);
  const auto end = doc.find("```", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const ScenarioSpec s = parse_scenario(doc.substr(begin + 8, end - begin - 8), "scenario.md");
  EXPECT_EQ(s.name, "three-point bending");
  EXPECT_EQ(s.stems.size(), 1U);
  EXPECT_EQ(s.supports.size(), 2U);
  EXPECT_TRUE(s.output.probe);
}

// The first cells of the table rows of a section of docs/scenario.md: from its heading to the
// next heading.
std::vector<std::string> documented_keys(const std::string& doc, std::string_view heading) {
  std::vector<std::string> cells;
  const auto begin = doc.find(fmt::format("\n{}\n", heading));
  if (begin == std::string::npos) {
    ADD_FAILURE() << "no heading " << heading;
    return cells;
  }
  std::istringstream lines(doc.substr(begin + heading.size() + 2));
  for (std::string line; std::getline(lines, line) && line.rfind("#", 0) != 0;) {
    if (line.rfind("| ", 0) == 0) cells.push_back(line.substr(0, line.find('|', 1)));
  }
  return cells;
}

// The key tables (scenario/keys.hpp) that drive the reader and the writer are documented: each
// key has a row in the table of its section.
TEST(Parse, EveryKeyOfTheKeyTablesIsDocumented) {
  const std::string path = std::string(STEMDEM_SOURCE_DIR) + "/docs/scenario.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  auto expect_documented = [&](std::string_view heading, const auto& rows) {
    const std::vector<std::string> cells = documented_keys(doc, heading);
    for (const auto& row : rows) {
      const std::string key = fmt::format("`{}`", row.name);
      EXPECT_TRUE(std::any_of(cells.begin(), cells.end(),
                              [&](const std::string& cell) { return cell.find(key) != std::string::npos; }))
          << key << " under " << heading;
    }
  };
  expect_documented("## `[simulation]`", kSimulationKeys);
  expect_documented("## `[materials.NAME]`", kMaterialKeys);
  expect_documented("### `[materials.NAME.damping]`", kDampingKeys);
  expect_documented("## `[[stems]]`", kStemKeys);
  expect_documented("## `[[supports]]`", kSupportKeys);
  expect_documented("## `[[loads]]`", kLoadKeys);
  expect_documented("## `[[initial_velocities]]`", kInitialVelocityKeys);
  expect_documented("## `[[anchors]]`", kAnchorKeys);
  expect_documented("## `[[cables]]`", kCableKeys);
  expect_documented("## `[[bodies]]`", kBodyKeys);
  expect_documented("## `[[contact_laws]]`", kContactLawKeys);
  expect_documented("## `[output]`", kOutputKeys);
  expect_documented("### `probe`", kProbeKeys);
  expect_documented("## `[verdict]`", kVerdictKeys);
}

TEST(Parse, BodiesAndContactLawsRoundTrip) {
  const ScenarioSpec s = parse_scenario(kImpact, "impact.toml");
  ASSERT_EQ(s.bodies.size(), 4U);

  const BodySpec& striker = s.bodies[0];
  EXPECT_EQ(striker.name, "striker");
  EXPECT_EQ(striker.shape, BodyShapeSpec::Cylinder);
  EXPECT_EQ(striker.material, "steel");
  EXPECT_EQ(striker.position, Vec3(0.5, 0, 0.08));
  ASSERT_TRUE(striker.axis);
  EXPECT_EQ(*striker.axis, Vec3(0, 1, 0));
  ASSERT_TRUE(striker.radius);
  EXPECT_DOUBLE_EQ(*striker.radius, 0.05);
  ASSERT_TRUE(striker.length);
  EXPECT_DOUBLE_EQ(*striker.length, 0.1);
  EXPECT_FALSE(striker.normal);
  EXPECT_EQ(striker.motion, BodyMotionSpec::Free);
  ASSERT_TRUE(striker.mass);
  EXPECT_DOUBLE_EQ(*striker.mass, 10.0);
  EXPECT_FALSE(striker.density);
  EXPECT_EQ(striker.velocity, Vec3(0, 0, -1));
  EXPECT_EQ(striker.angular_velocity, Vec3::Zero());
  ASSERT_TRUE(striker.drop_height);
  EXPECT_DOUBLE_EQ(*striker.drop_height, 0.5);
  EXPECT_EQ(striker.fixed, (std::vector<Dof>{Dof::X, Dof::Y, Dof::RX, Dof::RY, Dof::RZ}));
  EXPECT_FALSE(striker.velocity_x || striker.velocity_y || striker.velocity_z);
  EXPECT_EQ(striker.where.file, "impact.toml");
  EXPECT_EQ(striker.where.line, line_of(kImpact, "[[bodies]]"));

  const BodySpec& rock = s.bodies[1];
  EXPECT_EQ(rock.name, "rock");
  EXPECT_EQ(rock.shape, BodyShapeSpec::Sphere);
  EXPECT_EQ(rock.material, "granite");
  EXPECT_EQ(rock.position, Vec3(0.2, 0, 0.5));
  ASSERT_TRUE(rock.radius);
  EXPECT_DOUBLE_EQ(*rock.radius, 0.1);
  EXPECT_FALSE(rock.axis || rock.length || rock.normal);
  EXPECT_EQ(rock.motion, BodyMotionSpec::Free);
  EXPECT_FALSE(rock.mass);
  ASSERT_TRUE(rock.density);
  EXPECT_DOUBLE_EQ(*rock.density, 2700.0);
  EXPECT_EQ(rock.velocity, Vec3(1, 0, 0));
  EXPECT_EQ(rock.angular_velocity, Vec3(0, 2, 0));
  EXPECT_FALSE(rock.drop_height);
  EXPECT_TRUE(rock.fixed.empty());

  const BodySpec& ground = s.bodies[2];
  EXPECT_EQ(ground.name, "ground");
  EXPECT_EQ(ground.shape, BodyShapeSpec::Plane);
  EXPECT_EQ(ground.material, "soil");
  EXPECT_EQ(ground.position, Vec3(0, 0, -0.5));
  ASSERT_TRUE(ground.normal);
  EXPECT_EQ(*ground.normal, Vec3(0, 0.1, 1));  // normalised by compile, not here
  EXPECT_FALSE(ground.radius || ground.axis || ground.length);
  EXPECT_EQ(ground.motion, BodyMotionSpec::Fixed);  // the default
  EXPECT_FALSE(ground.mass || ground.density || ground.drop_height);
  EXPECT_EQ(ground.velocity, Vec3::Zero());

  const BodySpec& press = s.bodies[3];
  EXPECT_EQ(press.motion, BodyMotionSpec::Prescribed);
  ASSERT_TRUE(press.velocity_x);
  EXPECT_EQ(press.velocity_x->times, std::vector<double>{0.0});
  EXPECT_EQ(press.velocity_x->values, std::vector<double>{0.1});
  EXPECT_FALSE(press.velocity_y);
  ASSERT_TRUE(press.velocity_z);
  EXPECT_EQ(press.velocity_z->times, (std::vector<double>{0, 0.01}));
  EXPECT_EQ(press.velocity_z->values, (std::vector<double>{0, -0.5}));
  EXPECT_EQ(press.velocity_z->where.line, line_of(kImpact, "velocity_z = {"));
  EXPECT_FALSE(press.mass || press.density);

  ASSERT_EQ(s.contact_laws.size(), 3U);
  const ContactLawSpec& wood_steel = s.contact_laws[0];
  EXPECT_EQ(wood_steel.material_a, "steel");  // as written
  EXPECT_EQ(wood_steel.material_b, "fresh_spruce");
  EXPECT_EQ(wood_steel.law, NormalLawSpec::Hysteretic);
  ASSERT_TRUE(wood_steel.stiffness);
  EXPECT_DOUBLE_EQ(*wood_steel.stiffness, 1e7);
  ASSERT_TRUE(wood_steel.unloading_stiffness);
  EXPECT_DOUBLE_EQ(*wood_steel.unloading_stiffness, 3e7);
  EXPECT_FALSE(wood_steel.effective_modulus);
  EXPECT_DOUBLE_EQ(wood_steel.restitution, 1.0);  // not used by a hysteretic law
  EXPECT_DOUBLE_EQ(wood_steel.friction, 0.4);
  EXPECT_DOUBLE_EQ(wood_steel.tangential_ratio, 0.3);
  EXPECT_EQ(wood_steel.where.line, line_of(kImpact, "[[contact_laws]]"));
  const ContactLawSpec& wood_rock = s.contact_laws[1];
  EXPECT_EQ(wood_rock.material_a, "fresh_spruce");
  EXPECT_EQ(wood_rock.material_b, "granite");
  EXPECT_EQ(wood_rock.law, NormalLawSpec::Hertz);
  ASSERT_TRUE(wood_rock.effective_modulus);
  EXPECT_DOUBLE_EQ(*wood_rock.effective_modulus, 1e9);
  EXPECT_FALSE(wood_rock.stiffness || wood_rock.unloading_stiffness);
  EXPECT_DOUBLE_EQ(wood_rock.restitution, 0.6);
  EXPECT_DOUBLE_EQ(wood_rock.friction, 0.0);  // defaults
  EXPECT_DOUBLE_EQ(wood_rock.tangential_ratio, 0.5);
  const ContactLawSpec& soil = s.contact_laws[2];
  EXPECT_EQ(soil.material_a, "soil");
  EXPECT_EQ(soil.material_b, "soil");
  EXPECT_EQ(soil.law, NormalLawSpec::Linear);
  ASSERT_TRUE(soil.stiffness);
  EXPECT_DOUBLE_EQ(*soil.stiffness, 5e6);
  EXPECT_DOUBLE_EQ(soil.restitution, 1.0);

  ASSERT_TRUE(s.output.probe);
  ASSERT_TRUE(s.output.probe->body);
  EXPECT_EQ(*s.output.probe->body, "striker");
  EXPECT_EQ(s.output.probe->node.stem, "");  // not a node
  EXPECT_FALSE(s.output.probe->node.node || s.output.probe->node.at);
  EXPECT_EQ(s.output.probe->direction, Vec3(0, 0, -2));
  EXPECT_EQ(s.output.probe->where.line, line_of(kImpact, "probe = {"));
}

TEST(Parse, WithoutBodiesOrLaws) {
  const ScenarioSpec s = parse_scenario(base(), "x.toml");
  EXPECT_TRUE(s.bodies.empty());
  EXPECT_TRUE(s.contact_laws.empty());
  // A node probe has no body.
  const ScenarioSpec p =
      parse_scenario(appended("[output]\nprobe = { stem = \"stem\", node = -1 }\n"), "x.toml");
  ASSERT_TRUE(p.output.probe);
  EXPECT_FALSE(p.output.probe->body);
  EXPECT_EQ(p.output.probe->node.stem, "stem");
}

TEST(Parse, BodyAndLawVariants) {
  const ScenarioSpec s = parse_scenario(with_bodies(), "x.toml");
  ASSERT_EQ(s.bodies.size(), 3U);
  EXPECT_EQ(s.bodies[2].name, "nose");
  EXPECT_EQ(s.bodies[2].motion, BodyMotionSpec::Prescribed);
  EXPECT_FALSE(s.bodies[2].velocity_x);
  ASSERT_TRUE(s.bodies[2].velocity_z);
  ASSERT_EQ(s.contact_laws.size(), 1U);
  EXPECT_DOUBLE_EQ(s.contact_laws[0].restitution, 1.0);

  // A law needs only one of its materials in use (the other may be a body added later).
  EXPECT_EQ(parse_scenario(law_edit("\"steel\", \"spruce\"", "\"rubber\", \"steel\""), "x.toml")
                .contact_laws.at(0)
                .material_a,
            "rubber");
  // The same pair in either order is one pair, but distinct pairs sharing a material are fine.
  EXPECT_EQ(parse_scenario(with_bodies() +
                               "[[contact_laws]]\nmaterials = [\"steel\", \"steel\"]\nlaw = "
                               "\"hertz\"\neffective_modulus = 2e11\n\n"
                               "[[contact_laws]]\nmaterials = [\"granite\", \"spruce\"]\nlaw = "
                               "\"linear\"\nstiffness = 1\nrestitution = 1\n",
                           "x.toml")
                .contact_laws.size(),
            3U);
  // The probe's body, with the default direction; a section table works as well.
  const ScenarioSpec probe =
      parse_scenario(with_bodies() + "[output.probe]\nbody = \"nose\"\n", "x.toml");
  ASSERT_TRUE(probe.output.probe && probe.output.probe->body);
  EXPECT_EQ(*probe.output.probe->body, "nose");
  EXPECT_EQ(probe.output.probe->direction, Vec3(0, 0, -1));
  // A free sphere with a drop height of 0, a guided body with everything blocked but z.
  const ScenarioSpec free = parse_scenario(
      sphere_edit("velocity = [0, 0, -3]", "drop_height = 0\nfixed = [\"all\"]"), "x.toml");
  ASSERT_TRUE(free.bodies.at(0).drop_height);
  EXPECT_DOUBLE_EQ(*free.bodies[0].drop_height, 0.0);
  EXPECT_EQ(free.bodies[0].fixed.size(), 6U);
  EXPECT_EQ(free.bodies[0].velocity, Vec3::Zero());
  // Inline and section forms of the velocity histories.
  const ScenarioSpec press = parse_scenario(
      cylinder_edit("velocity_z = { times = [0, 0.1], values = [0, -0.02] }\n",
                    "[bodies.velocity_y]\ntimes = [0]\nvalues = [1]\n"),
      "x.toml");
  ASSERT_TRUE(press.bodies.at(0).velocity_y);
  EXPECT_EQ(press.bodies[0].velocity_y->values, std::vector<double>{1.0});
  EXPECT_FALSE(press.bodies[0].velocity_z);
  // An explicit motion = "fixed" is the default.
  EXPECT_EQ(parse_scenario(plane_edit("normal = [0, 0, 1]", "normal = [0, 0, 1]\nmotion = \"fixed\""),
                           "x.toml")
                .bodies.at(0)
                .motion,
            BodyMotionSpec::Fixed);
}

// The second toml block of the documentation: a drop-weight impact.
TEST(Parse, DocumentationImpactExampleIsValid) {
  const std::string path = std::string(STEMDEM_SOURCE_DIR) + "/docs/scenario.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const auto section = doc.find("## Example: drop-weight impact");
  ASSERT_NE(section, std::string::npos);
  const auto begin = doc.find("```toml\n", section);
  ASSERT_NE(begin, std::string::npos);
  const auto end = doc.find("```", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const ScenarioSpec s = parse_scenario(doc.substr(begin + 8, end - begin - 8), "scenario.md");
  ASSERT_EQ(s.bodies.size(), 3U);
  EXPECT_EQ(s.bodies[0].shape, BodyShapeSpec::Cylinder);
  EXPECT_EQ(s.bodies[2].motion, BodyMotionSpec::Free);
  EXPECT_FALSE(s.contact_laws.empty());
  ASSERT_TRUE(s.output.probe && s.output.probe->body);
}

// [verdict]: every key, and where each was written; absent: no table, the defaults apply.
TEST(Parse, VerdictKeys) {
  const std::string doc = with_bodies() +
                          "[verdict]\nstop_speed = 0.2\nstop_time = 2\n"
                          "downhill_direction = [3, 4]\nline_point = [1.5, -2]\n"
                          "domain = [-10, 10, -5, 5.5]\n";
  const ScenarioSpec s = parse_scenario(doc, "v.toml");
  ASSERT_TRUE(s.verdict);
  const VerdictSpec& v = *s.verdict;
  EXPECT_EQ(v.stop_speed, 0.2);
  EXPECT_EQ(v.stop_time, 2.0);
  EXPECT_EQ(v.downhill_direction, Vec2(3, 4));  // normalised by compile
  EXPECT_EQ(v.line_point, Vec2(1.5, -2));
  EXPECT_FALSE(v.line_offset);
  EXPECT_EQ(v.domain, (std::array<double, 4>{-10, 10, -5, 5.5}));
  EXPECT_EQ(v.where.line, line_of(doc, "[verdict]"));
  ASSERT_TRUE(v.key_where.find("domain"));
  EXPECT_EQ(v.key_where.find("domain")->line, line_of(doc, "domain ="));
  const VerdictSpec offset = *parse_scenario(with_bodies() + "[verdict]\nline_offset = -0.5\n", "v.toml").verdict;
  EXPECT_EQ(offset.line_offset, -0.5);
  EXPECT_EQ(offset.stop_speed, 0.5);  // the defaults
  EXPECT_EQ(offset.stop_time, 1.0);
  EXPECT_FALSE(offset.downhill_direction || offset.line_point || offset.domain);
  EXPECT_FALSE(parse_scenario(with_bodies(), "v.toml").verdict);
}

// Rocks: clumps given by their spheres or by a preset, their rotation, a terrain's grid, rolling
// resistance.
TEST(Parse, ClumpsTerrainAndRollingResistance) {
  const std::string doc = base() + std::string(kClump) + std::string(kPresetClump) +
                          std::string(kTerrain) +
                          replaced(std::string(kLaw), "stiffness = 1e7",
                                   "stiffness = 1e7\nrolling_resistance = 0.25");
  const ScenarioSpec s = parse_scenario(doc, "x.toml");
  ASSERT_EQ(s.bodies.size(), 3U);

  const BodySpec& block = s.bodies[0];
  EXPECT_EQ(block.shape, BodyShapeSpec::Clump);
  EXPECT_EQ(block.position, Vec3(0.5, 0, 0.3));
  ASSERT_EQ(block.spheres.size(), 2U);
  EXPECT_EQ(block.spheres[0].centre, Vec3(0, 0, 0));
  EXPECT_EQ(block.spheres[0].radius, 0.1);
  EXPECT_EQ(block.spheres[1].centre, Vec3(0.15, 0, 0));
  EXPECT_EQ(block.spheres[1].radius, 0.08);
  EXPECT_FALSE(block.preset || block.semi_axes || block.radius);
  EXPECT_FALSE(block.rotation_axis);
  EXPECT_EQ(block.rotation_angle, 0.0);  // the default: no rotation
  EXPECT_EQ(block.motion, BodyMotionSpec::Free);
  ASSERT_TRUE(block.density);
  EXPECT_EQ(*block.density, 2700.0);
  ASSERT_NE(block.key_where.find("spheres"), nullptr);
  EXPECT_EQ(block.key_where.find("spheres")->line, line_of(doc, "spheres = [["));

  const BodySpec& slab = s.bodies[1];
  EXPECT_EQ(slab.shape, BodyShapeSpec::Clump);
  EXPECT_TRUE(slab.spheres.empty());
  ASSERT_TRUE(slab.preset);
  EXPECT_EQ(*slab.preset, ClumpPreset::Platy);
  ASSERT_TRUE(slab.semi_axes);
  EXPECT_EQ(*slab.semi_axes, Vec3(0.3, 0.2, 0.05));
  EXPECT_EQ(slab.motion, BodyMotionSpec::Fixed);

  const BodySpec& slope = s.bodies[2];
  EXPECT_EQ(slope.shape, BodyShapeSpec::Terrain);
  EXPECT_EQ(slope.position, Vec3(0, 0, -1));
  EXPECT_EQ(slope.grid, "terrain.asc");
  EXPECT_EQ(slope.grid_path, "terrain.asc");  // x.toml is in the working folder
  EXPECT_FALSE(slope.radius || slope.normal);
  ASSERT_NE(slope.key_where.find("grid"), nullptr);
  EXPECT_EQ(slope.key_where.find("grid")->line, line_of(doc, "grid ="));

  ASSERT_EQ(s.contact_laws.size(), 1U);
  ASSERT_TRUE(s.contact_laws[0].rolling_resistance);
  EXPECT_EQ(*s.contact_laws[0].rolling_resistance, 0.25);
  // Absent: none (the law's default, 0, is compile's).
  EXPECT_FALSE(parse_scenario(with_bodies(), "x.toml").contact_laws[0].rolling_resistance);
  // Zero is allowed (>= 0).
  EXPECT_EQ(parse_scenario(law_edit("stiffness = 1e7", "stiffness = 1e7\nrolling_resistance = 0"),
                           "x.toml")
                .contact_laws[0]
                .rolling_resistance,
            0.0);
}

TEST(Parse, ClumpRotationAndEveryPreset) {
  const ScenarioSpec turned = parse_scenario(
      clump_edit("density = 2700", "density = 2700\nrotation_axis = [0, 0, 2]\nrotation_angle = -30"),
      "x.toml");
  const BodySpec& b = turned.bodies.at(0);
  ASSERT_TRUE(b.rotation_axis);
  EXPECT_EQ(*b.rotation_axis, Vec3(0, 0, 2));  // normalised by compile, not here
  EXPECT_EQ(b.rotation_angle, -30.0);          // [deg], as written
  for (const auto& [name, preset] : {std::pair{"elongated", ClumpPreset::Elongated},
                                     std::pair{"platy", ClumpPreset::Platy},
                                     std::pair{"box", ClumpPreset::Box}}) {
    const ScenarioSpec p = parse_scenario(
        preset_edit("\"platy\"", fmt::format("\"{}\"", name)), "x.toml");
    ASSERT_TRUE(p.bodies.at(0).preset) << name;
    EXPECT_EQ(*p.bodies[0].preset, preset) << name;
  }
  // Integers are numbers too, in the spheres as anywhere.
  const ScenarioSpec whole =
      parse_scenario(clump_edit("[[0, 0, 0, 0.1], [0.15, 0, 0, 0.08]]", "[[1, -2, 3, 4]]"), "x.toml");
  ASSERT_EQ(whole.bodies.at(0).spheres.size(), 1U);
  EXPECT_EQ(whole.bodies[0].spheres[0].centre, Vec3(1, -2, 3));
  EXPECT_EQ(whole.bodies[0].spheres[0].radius, 4.0);
}

// The grid is found in the scenario file's folder (as written it stays in the spec), an absolute
// path as it is.
TEST(Parse, TerrainGridIsRelativeToTheScenarioFilesFolder) {
  const TempDir dir;
  const std::string path = dir.write("site/rockfall.toml", base() + std::string(kTerrain));
  const ScenarioSpec s = parse_scenario_file(path);
  EXPECT_EQ(s.bodies.at(0).grid, "terrain.asc");
  EXPECT_EQ(std::filesystem::path(s.bodies[0].grid_path),
            dir.path() / "site" / "terrain.asc");
  const ScenarioSpec nested = parse_scenario(
      terrain_edit("\"terrain.asc\"", "\"../dem/swiss.asc\""), "/data/runs/a.toml");
  EXPECT_EQ(std::filesystem::path(nested.bodies.at(0).grid_path),
            std::filesystem::path("/data/runs/../dem/swiss.asc"));
  const ScenarioSpec absolute =
      parse_scenario(terrain_edit("\"terrain.asc\"", "\"/dem/swiss.asc\""), "/data/runs/a.toml");
  EXPECT_EQ(absolute.bodies.at(0).grid_path, "/dem/swiss.asc");
}

// Anchors and cables: every key, both kinds of cable end.
TEST(Parse, AnchorsAndCables) {
  const std::string doc = base() + R"([[anchors]]
stem = "stem"
at = 0.25
stiffness = 2e5
yield_moment = 2e4
plastic_stiffness = 1e4
failure_rotation = 0.3

[[cables]]
stem = "stem"
node = -1
anchor_point = [1, 0, 1]
stiffness = 1e5
breaking_force = 5e4

[[cables]]
stem = "stem"
node = 10
to_stem = "stem"
to_at = 1
stiffness = 2e5
breaking_force = 3e4
rest_length = 0.4
)";
  const ScenarioSpec s = parse_scenario(doc, "x.toml");
  ASSERT_EQ(s.anchors.size(), 1u);
  const AnchorSpec& a = s.anchors[0];
  EXPECT_EQ(a.node.stem, "stem");
  EXPECT_EQ(a.node.at, 0.25);
  EXPECT_FALSE(a.node.node);
  EXPECT_EQ(a.stiffness, 2e5);
  EXPECT_EQ(a.yield_moment, 2e4);
  EXPECT_EQ(a.plastic_stiffness, 1e4);
  EXPECT_EQ(a.failure_rotation, 0.3);
  EXPECT_EQ(a.where.line, line_of(doc, "[[anchors]]"));
  ASSERT_TRUE(a.key_where.find("failure_rotation"));
  EXPECT_EQ(a.key_where.find("failure_rotation")->line, line_of(doc, "failure_rotation"));
  ASSERT_EQ(s.cables.size(), 2u);
  const CableSpec& fixed = s.cables[0];
  EXPECT_EQ(fixed.node.node, -1);
  ASSERT_TRUE(fixed.anchor_point);
  EXPECT_EQ(*fixed.anchor_point, Vec3(1, 0, 1));
  EXPECT_FALSE(fixed.to);
  EXPECT_EQ(fixed.stiffness, 1e5);
  EXPECT_EQ(fixed.breaking_force, 5e4);
  EXPECT_FALSE(fixed.rest_length);
  const CableSpec& joined = s.cables[1];
  EXPECT_FALSE(joined.anchor_point);
  ASSERT_TRUE(joined.to);
  EXPECT_EQ(joined.to->stem, "stem");
  EXPECT_EQ(joined.to->at, 1.0);
  EXPECT_EQ(joined.to->key_prefix, "to_");
  ASSERT_TRUE(joined.to->key_where.find("to_at"));
  EXPECT_EQ(joined.to->key_where.find("to_at")->line, line_of(doc, "to_at"));
  EXPECT_EQ(joined.rest_length, 0.4);
}

// A scenario of rigid bodies alone needs no stems and no [materials].
TEST(Parse, BodiesAloneNeedNoStemsOrMaterials) {
  const std::string doc = std::string(kSimulation) + std::string(kClump) + std::string(kTerrain) +
                          "[[contact_laws]]\nmaterials = [\"granite\", \"soil\"]\nlaw = "
                          "\"linear\"\nstiffness = 1e6\n";
  const ScenarioSpec s = parse_scenario(doc, "x.toml");
  EXPECT_TRUE(s.stems.empty());
  EXPECT_TRUE(s.materials.empty());
  EXPECT_EQ(s.bodies.size(), 2U);
}

// ---------------------------------------------------------------------------------------------
// Invalid input: one case per rule (test::BadInput: the line is that of the marker).

std::vector<BadInput> bad_cases() {
  const std::string no_stems = std::string(kSimulation) + std::string(kMaterial);
  return {
      // Document structure
      bad("UnknownSectionSuggested", edit("[simulation]", "[simulaton]"),
          {"key 'simulaton'", "unknown key 'simulaton'; did you mean 'simulation'?"},
          "[simulaton]"),
      bad("UnknownSectionListsValid", appended("[plots]\nx = 1\n"),
          {"key 'plots'", "unknown key 'plots'; valid keys here: scenario, simulation, materials"},
          "[plots]"),
      bad("UnknownScenarioKey", "[scenario]\nnam = \"x\"\n" + base(),
          {"key 'scenario.nam'", "did you mean 'name'?"}, "nam ="),
      bad("ScenarioNameNotString", "[scenario]\nname = 3\n" + base(),
          {"key 'scenario.name'", "got 3, expected a string"}, "name = 3"),
      bad("MissingSimulation", base().substr(kSimulation.size()),
          {"key 'simulation'", "missing required section [simulation]"}, "[materials"),
      bad("SimulationNotTable", "simulation = 1\n" + base().substr(kSimulation.size()),
          {"key 'simulation'", "got 1, expected a table"}, "simulation = 1"),
      bad("MissingMaterials", std::string(kSimulation) + std::string(kStem),
          {"key 'materials'", "missing required section [materials]"}, "[simulation]"),
      bad("MaterialsArray", edit("[materials.spruce]", "[[materials]]"),
          {"key 'materials'", "got an array", "expected a table of materials"}, "[[materials]]"),
      bad("MaterialWithoutName", edit("[materials.spruce]", "[materials]"),
          {"key 'materials.youngs_modulus'",
           "got 13000000000, expected a table of material properties", "[materials.NAME]"},
          "youngs_modulus"),
      bad("MissingStems", no_stems, {"key 'stems'", "missing required section [[stems]]"},
          "[simulation]"),
      bad("EmptyStems", "stems = []\n" + no_stems, {"key 'stems'", "got an empty array"},
          "stems = []"),
      bad("StemsAsTable", edit("[[stems]]", "[stems]"),
          {"key 'stems'", "got a table", "write [[stems]]"}, "[stems]"),
      bad("StemEntryNotTable", "stems = [1]\n" + no_stems,
          {"key 'stems[0]'", "got 1, expected a table"}, "stems = [1]"),
      bad("SyntaxError", edit("duration = 0.5", "duration = = 0.5"),
          {"bad.toml:2:", "TOML syntax error"}, "duration"),
      bad("SyntaxErrorDuplicateKey", edit("density = 900", "density = 900\ndensity = 800"),
          {"TOML syntax error", "density"}, "density = 800"),
      bad("SyntaxErrorUnterminatedString", edit("name = \"stem\"", "name = \"stem"),
          {":8: TOML syntax error: unterminated string: the string that starts here, "
           "\"stem, has no closing \" before the end of its line",
           "write \"\"\"...\"\"\" for text over several lines"},
          "name = \"stem"),
      bad("SyntaxErrorUnterminatedLiteralString", edit("name = \"stem\"", "name = 'stem"),
          {":8: TOML syntax error: unterminated string", "'stem, has no closing ' before the end of its line"},
          "name = 'stem"),
      bad("SyntaxErrorEscapedQuoteLeavesAStringOpen", edit("name = \"stem\"", "name = \"stem\\\""),
          {"unterminated string", "\\\" inside a string is an escaped quote, not its end"},
          "name = \"stem"),
      bad("SyntaxErrorUnterminatedMultiLineString",
          appended("[scenario]\ndescription = \"\"\"a text\nover lines\n"),
          {"unterminated string: the multi-line string that starts here, \"\"\"a text, has no "
           "closing \"\"\" before the end of the file"},
          "description"),
      bad("NestedTooDeeply", appended("[" + repeated("a.", 100) + "b]\nc = 1\n"),
          {"nested more than 64 levels"}, "[a.a."),
      bad("NestedTooDeeplyInline", appended("[output]\nprobe = " + repeated("{ a = ", 100) + "\n"),
          {"nested more than 64 levels"}, "probe"),

      // [simulation]
      bad("MissingDuration", edit("duration = 0.5\n", ""),
          {"key 'simulation.duration'", "missing required key 'duration' [s]"}, "[simulation]"),
      bad("DurationString", edit("duration = 0.5", "duration = \"abc\""),
          {"key 'simulation.duration'", "got a string \"abc\", expected a number > 0 [s]"},
          "duration"),
      bad("DurationNegative", edit("duration = 0.5", "duration = -1"),
          {"simulation.duration", "got -1, expected a number > 0 [s]"}, "duration"),
      bad("DurationZero", edit("duration = 0.5", "duration = 0"),
          {"simulation.duration", "got 0, expected a number > 0"}, "duration"),
      bad("DurationNan", edit("duration = 0.5", "duration = nan"),
          {"simulation.duration", "got nan", "finite"}, "duration"),
      bad("DurationInf", edit("duration = 0.5", "duration = -inf"),
          {"simulation.duration", "got -inf", "finite"}, "duration"),
      bad("DurationBoolean", edit("duration = 0.5", "duration = true"),
          {"got a boolean true, expected a number"}, "duration"),
      bad("TimeStepWord", edit("duration = 0.5", "duration = 0.5\ntime_step = \"fast\""),
          {"key 'simulation.time_step'",
           "got a string \"fast\", expected \"auto\" or a number > 0 [s]"},
          "time_step"),
      bad("TimeStepZero", edit("duration = 0.5", "duration = 0.5\ntime_step = 0"),
          {"simulation.time_step", "got 0, expected a number > 0 [s]"}, "time_step"),
      bad("SafetyAboveOne", edit("duration = 0.5", "duration = 0.5\ntime_step_safety = 1.5"),
          {"simulation.time_step_safety", "got 1.5, expected a number in (0, 1]",
           "time_step_safety = 1.5 must be <= 1"},
          "time_step_safety"),
      bad("SafetyZero", edit("duration = 0.5", "duration = 0.5\ntime_step_safety = 0"),
          {"simulation.time_step_safety", "time_step_safety = 0 must be > 0"}, "time_step_safety"),
      bad("GravityTwoComponents", edit("duration = 0.5", "duration = 0.5\ngravity = [0, -9.81]"),
          {"key 'simulation.gravity'",
           "got an array [0, -9.81], expected an array of 3 numbers [m/s^2]"},
          "gravity"),
      bad("GravityNotArray", edit("duration = 0.5", "duration = 0.5\ngravity = 9.81"),
          {"simulation.gravity", "got 9.81, expected an array of 3 numbers"}, "gravity"),
      bad("GravityComponentString",
          edit("duration = 0.5", "duration = 0.5\ngravity = [0, \"down\", 0]"),
          {"key 'simulation.gravity[1]'", "got a string \"down\", expected a number"}, "gravity"),
      bad("LocalDampingOne", edit("duration = 0.5", "duration = 0.5\nlocal_damping = 1"),
          {"simulation.local_damping", "got 1, expected a number in [0, 1)",
           "local_damping = 1 must be < 1"},
          "local_damping"),
      bad("StopAfterFailureNegative",
          edit("duration = 0.5", "duration = 0.5\nstop_after_failure = -0.1"),
          {"simulation.stop_after_failure", "got -0.1, expected a number >= 0 [s]"},
          "stop_after_failure"),
      bad("UnknownSimulationKey", edit("duration = 0.5", "duration = 0.5\ngravty = [0, 0, -9.81]"),
          {"key 'simulation.gravty'", "unknown key 'gravty'; did you mean 'gravity'?"}, "gravty"),

      // [materials.NAME]
      bad("AlphaNlAboveOne", edit("elastic_limit = 30e6", "elastic_limit = 30e6\nalpha_nl = 1.2"),
          {"key 'materials.spruce.alpha_nl'", "got 1.2", "alpha_nl = 1.2 must be < 1"}, "alpha_nl"),
      bad("AlphaNlOne", edit("elastic_limit = 30e6", "elastic_limit = 30e6\nalpha_nl = 1"),
          {"materials.spruce.alpha_nl", "alpha_nl = 1 must be < 1"}, "alpha_nl"),
      bad("AlphaNlNegative", edit("elastic_limit = 30e6", "elastic_limit = 30e6\nalpha_nl = -0.1"),
          {"materials.spruce.alpha_nl", "alpha_nl = -0.1 must be >= 0"}, "alpha_nl"),
      bad("ElasticLimitRatioOne", edit("elastic_limit = 30e6", "elastic_limit_ratio = 1"),
          {"materials.spruce.elastic_limit_ratio", "got 1, expected a number in (0, 1)"},
          "elastic_limit_ratio"),
      bad("YoungsModulusZero", edit("youngs_modulus = 13e9", "youngs_modulus = 0"),
          {"key 'materials.spruce.youngs_modulus'", "got 0, expected a number > 0 [Pa]"},
          "youngs_modulus"),
      bad("MissingDensity", edit("density = 900\n", ""),
          {"key 'materials.spruce.density'", "missing required key 'density' [kg/m^3]"},
          "[materials.spruce]"),
      bad("ShearModulusNegative", edit("density = 900", "density = 900\nshear_modulus = -1e9"),
          {"materials.spruce.shear_modulus", "got -1000000000, expected a number > 0 [Pa]"},
          "shear_modulus"),
      bad("ShearFactorZero", edit("density = 900", "density = 900\nshear_factor = 0"),
          {"materials.spruce.shear_factor", "shear_factor = 0 must be > 0"}, "shear_factor"),
      bad("DampingAboveOne",
          edit("elastic_limit = 30e6", "elastic_limit = 30e6\ndamping = { normal = 1.5 }"),
          {"key 'materials.spruce.damping.normal'", "got 1.5, expected a number in [0, 1]"},
          "damping"),
      bad("UnknownDampingKey",
          edit("elastic_limit = 30e6",
               "elastic_limit = 30e6\n[materials.spruce.damping]\nbendng = 0.1"),
          {"key 'materials.spruce.damping.bendng'",
           "unknown key 'bendng'; did you mean 'bending'?"},
          "bendng ="),
      bad("UnknownDampingKeyListsValid",
          edit("elastic_limit = 30e6",
               "elastic_limit = 30e6\n[materials.spruce.damping]\nbend = 0.1"),
          {"key 'materials.spruce.damping.bend'",
           "unknown key 'bend'; valid keys here: normal, shear, twist, bending"},
          "bend ="),
      bad("DampingNotTable", edit("elastic_limit = 30e6", "elastic_limit = 30e6\ndamping = 0.1"),
          {"key 'materials.spruce.damping'", "got 0.1, expected a table"}, "damping"),
      bad("UnknownMaterialKey", edit("density = 900", "density = 900\nyoungs_modulous = 1"),
          {"key 'materials.spruce.youngs_modulous'", "did you mean 'youngs_modulus'?"},
          "youngs_modulous"),
      bad("QuotedMaterialNameInPath",
          replaced(edit("[materials.spruce]", "[materials.\"old oak\"]\nalpha_nl = 2"),
                   "material = \"spruce\"", "material = \"old oak\""),
          {"key 'materials.\"old oak\".alpha_nl'", "alpha_nl = 2 must be < 1"}, "alpha_nl"),

      // [[stems]]
      bad("UnknownStemKey", edit("diameter = 0.08", "diameterr = 0.08"),
          {"key 'stems[0].diameterr'", "unknown key 'diameterr'; did you mean 'diameter'?"},
          "diameterr"),
      bad("NegativeDiameter", edit("diameter = 0.08", "diameter = -0.08"),
          {"key 'stems[0].diameter'", "got -0.08, expected a number > 0 [m]"}, "diameter"),
      bad("DiameterString", edit("diameter = 0.08", "diameter = \"8 cm\""),
          {"key 'stems[0].diameter'", "got a string \"8 cm\", expected a number > 0 [m]"},
          "diameter"),
      bad("MissingStemName", edit("name = \"stem\"\n", ""),
          {"key 'stems[0].name'", "missing required key 'name'"}, "[[stems]]"),
      bad("EmptyStemName", edit("name = \"stem\"", "name = \"\""),
          {"key 'stems[0].name'", "got an empty string"}, "name ="),
      bad("MaterialNotString", edit("material = \"spruce\"", "material = 5"),
          {"key 'stems[0].material'", "got 5, expected a string"}, "material ="),
      bad("MissingStart", edit("start = [0, 0, 0]\n", ""),
          {"key 'stems[0].start'", "missing required key 'start' [m]"}, "[[stems]]"),
      bad("ZeroDirection", edit("end = [1, 0, 0]", "direction = [0, 0, 0]\nlength = 1"),
          {"key 'stems[0].direction'", "got [0, 0, 0], expected a non-zero vector"}, "direction"),
      bad("NegativeLength", edit("end = [1, 0, 0]", "direction = [1, 0, 0]\nlength = -1"),
          {"key 'stems[0].length'", "got -1, expected a number > 0 [m]"}, "length"),
      bad("NegativeTopDiameter",
          edit("diameter = 0.08", "base_diameter = 0.09\ntop_diameter = -0.07"),
          {"key 'stems[0].top_diameter'", "got -0.07, expected a number > 0 [m]"}, "top_diameter"),
      bad("ZeroSegments", edit("segments = 20", "segments = 0"),
          {"key 'stems[0].segments'", "got 0, expected an integer in [1, 10000000]"}, "segments"),
      bad("FractionalSegments", edit("segments = 20", "segments = 2.5"),
          {"key 'stems[0].segments'", "got the real number 2.5, expected an integer"}, "segments"),
      bad("WholeRealNumberSegments", edit("segments = 20", "segments = 20.0"),
          {"key 'stems[0].segments'",
           "got the real number 20.0, expected an integer in [1, 10000000]: write 20 (a whole "
           "number without a decimal point or exponent)"},
          "segments"),
      bad("SubnormalDiameter", edit("diameter = 0.08", "diameter = 1e-320"),
          {"key 'stems[0].diameter'", "got 1e-320 m, expected a number > 0 [m]",
           "diameter = 1e-320 m is below 2.2250738585072014e-308, the smallest normal double"},
          "diameter"),
      bad("HugeSegments", edit("segments = 20", "segments = 10000000000"),
          {"key 'stems[0].segments'", "got 10000000000, expected an integer in [1, 10000000]"},
          "segments"),
      bad("ZeroSegmentLength", edit("segments = 20", "segment_length = 0"),
          {"key 'stems[0].segment_length'", "got 0, expected a number > 0 [m]"}, "segment_length"),

      // [[supports]]
      bad("SupportWithoutStem", edit("[[supports]]\nstem = \"stem\"\n", "[[supports]]\n"),
          {"key 'supports[0].stem'", "missing required key 'stem'"}, "[[supports]]"),
      bad("NodeIndexFractional", edit("node = 0", "node = 0.5"),
          {"key 'supports[0].node'", "got the real number 0.5, expected an integer", "use 'at'"},
          "node = 0.5"),
      bad("AtAboveOne", edit("node = 0", "at = 1.5"),
          {"key 'supports[0].at'", "got 1.5, expected a number in [0, 1]", "at = 1.5 must be <= 1"},
          "at = 1.5"),
      bad("BadDofInFixed", edit("fixed = [\"x\", \"y\", \"z\"]", "fixed = [\"x\", \"w\"]"),
          {"key 'supports[0].fixed[1]'",
           "got \"w\", expected one of \"x\", \"y\", \"z\", \"rx\", \"ry\", \"rz\", \"all\""},
          "fixed"),
      bad("MisspeltGroupInFixed",
          edit("fixed = [\"x\", \"y\", \"z\"]", "fixed = [\"x\", \"y\", \"rotatons\"]"),
          {"key 'supports[0].fixed[2]'", "got \"rotatons\"", "did you mean \"rotations\"?"},
          "fixed"),
      bad("EmptyFixed", edit("fixed = [\"x\", \"y\", \"z\"]", "fixed = []"),
          {"key 'supports[0].fixed'",
           "got an empty array, expected an array of degree of freedom names"},
          "fixed"),
      bad("FixedNotArray", edit("fixed = [\"x\", \"y\", \"z\"]", "fixed = \"all\""),
          {"key 'supports[0].fixed'", "got a string \"all\", expected an array"}, "fixed"),
      bad("FixedItemNotString", edit("fixed = [\"x\", \"y\", \"z\"]", "fixed = [1]"),
          {"key 'supports[0].fixed[0]'", "got 1, expected a degree of freedom name"}, "fixed"),
      bad("MissingFixed", edit("fixed = [\"x\", \"y\", \"z\"]\n", ""),
          {"key 'supports[0].fixed'", "missing required key 'fixed'"}, "[[supports]]"),
      bad("UnknownSupportKey", edit("fixed = [", "fixd = ["),
          {"key 'supports[0].fixd'", "did you mean 'fixed'?"}, "fixd"),
      bad("SupportsAsTable", edit("[[supports]]", "[supports]"),
          {"key 'supports'", "write [[supports]]"}, "[supports]"),
      bad("SecondSupportIndexed",
          appended("[[supports]]\nstem = \"stem\"\nat = 2\nfixed = [\"x\"]\n"),
          {"key 'supports[1].at'", "got 2"}, "at = 2"),

      // [[motions]]
      bad("BadDof", edit("dof = \"z\"", "dof = \"w\""),
          {"key 'motions[0].dof'",
           "got \"w\", expected one of \"x\", \"y\", \"z\", \"rx\", \"ry\", \"rz\""},
          "dof"),
      bad("GroupIsNotADof", edit("dof = \"z\"", "dof = \"all\""),
          {"key 'motions[0].dof'", "got \"all\", expected one of"}, "dof"),
      bad("DofNotString", edit("dof = \"z\"", "dof = 2"),
          {"key 'motions[0].dof'", "got 2, expected a degree of freedom name"}, "dof"),
      bad("EqualTimes",
          edit("times = [0, 0.1], values = [0, -0.01]",
               "times = [0, 0.1, 0.1], values = [0, 1, 2]"),
          {"key 'motions[0].displacement.times[2]'",
           "got 0.1 after 0.1, expected strictly increasing times"},
          "times"),
      bad("DecreasingTimes",
          edit("times = [0, 0.1], values = [0, -0.01]",
               "times = [0, 0.2, 0.1], values = [0, 1, 2]"),
          {"key 'motions[0].displacement.times[2]'", "got 0.1 after 0.2"}, "times"),
      bad("ValuesTimesMismatch", edit("values = [0, -0.01]", "values = [0]"),
          {"key 'motions[0].displacement.values'", "got 1 value for 2 times"}, "displacement"),
      bad("EmptyTimes", edit("times = [0, 0.1], values = [0, -0.01]", "times = [], values = []"),
          {"key 'motions[0].displacement.times'",
           "got an empty array, expected at least one point"},
          "displacement"),
      bad("MissingValues", edit(", values = [0, -0.01]", ""),
          {"key 'motions[0].displacement.values'", "missing required key 'values' [m]"},
          "displacement"),
      bad("UnknownKeyInInlineTable", edit("values = [0, -0.01]", "value = [0, -0.01]"),
          {"key 'motions[0].displacement.value'", "unknown key 'value'; did you mean 'values'?"},
          "displacement"),
      bad("HistoryNotTable", edit("{ times = [0, 0.1], values = [0, -0.01] }", "[0, -0.01]"),
          {"key 'motions[0].displacement'",
           "got an array [0, -0.01], expected a table { times = [...], values = [...] }"},
          "displacement"),
      bad("TimeNotNumber", edit("times = [0, 0.1]", "times = [0, \"later\"]"),
          {"key 'motions[0].displacement.times[1]'",
           "got a string \"later\", expected a number [s]"},
          "times"),
      bad("ValueInfinite", edit("values = [0, -0.01]", "values = [0, inf]"),
          {"key 'motions[0].displacement.values[1]'", "got inf, expected a finite number"},
          "values"),

      // [[loads]]
      bad("LoadWithoutForceOrMoment", appended("[[loads]]\nstem = \"stem\"\nnode = -1\n"),
          {"key 'loads[0].force'", "missing required key 'force' [N] or 'moment' [N m]"},
          "[[loads]]"),
      bad("ForceWrongSize",
          appended("[[loads]]\nstem = \"stem\"\nnode = -1\nforce = [0, 0, 0, 1]\n"),
          {"key 'loads[0].force'", "got an array [0, 0, 0, 1], expected an array of 3 numbers [N]"},
          "force"),
      bad("RampNotIncreasing",
          appended("[[loads]]\nstem = \"stem\"\nat = 1\nmoment = [0, 0, 1]\nramp = { times = [1, "
                   "0], values = [0, 1] }\n"),
          {"key 'loads[0].ramp.times[1]'", "got 0 after 1"}, "ramp"),
      bad("UnknownLoadKey", appended("[[loads]]\nstem = \"stem\"\nat = 1\nforse = [0, 0, 1]\n"),
          {"key 'loads[0].forse'", "did you mean 'force'?"}, "forse"),

      // [[initial_velocities]]
      bad("InitialVelocityNotVector",
          appended("[[initial_velocities]]\nstem = \"stem\"\nvelocity = 1\n"),
          {"key 'initial_velocities[0].velocity'", "got 1, expected an array of 3 numbers [m/s]"},
          "velocity = 1"),

      // [output]
      bad("HistoryIntervalZero", appended("[output]\nhistory_interval = 0\n"),
          {"key 'output.history_interval'", "got 0, expected a number > 0 [s]"},
          "history_interval"),
      bad("CheckpointIntervalZero", appended("[output]\ncheckpoint_interval = 0\n"),
          {"key 'output.checkpoint_interval'", "got 0, expected a number > 0 [s]"},
          "checkpoint_interval"),
      bad("CheckpointIntervalNegative", appended("[output]\ncheckpoint_interval = -60\n"),
          {"key 'output.checkpoint_interval'", "got -60, expected a number > 0 [s]"},
          "checkpoint_interval"),
      bad("CheckpointIntervalString", appended("[output]\ncheckpoint_interval = \"1 min\"\n"),
          {"key 'output.checkpoint_interval'", "expected a number > 0 [s]"},
          "checkpoint_interval"),
      bad("CheckpointIntervalMisspelt", appended("[output]\ncheckpoint_intervall = 1\n"),
          {"key 'output.checkpoint_intervall'", "did you mean 'checkpoint_interval'?"},
          "checkpoint_intervall"),
      bad("UnknownProbeKey",
          appended("[output]\nprobe = { stem = \"stem\", at = 0.5, dirction = [0, 0, 1] }\n"),
          {"key 'output.probe.dirction'", "unknown key 'dirction'; did you mean 'direction'?"},
          "probe"),
      bad("ProbeZeroDirection",
          appended("[output]\nprobe = { stem = \"stem\", at = 0.5, direction = [0, 0, 0] }\n"),
          {"key 'output.probe.direction'", "got [0, 0, 0], expected a non-zero vector"}, "probe"),
      bad("ProbeNotTable", appended("[output]\nprobe = \"stem\"\n"),
          {"key 'output.probe'", "got a string \"stem\", expected a table"}, "probe"),
      bad("ProbeNodesEmpty", appended("[output]\nprobe = { stem = \"stem\", nodes = [] }\n"),
          {"key 'output.probe.nodes'", "got an empty array, expected a non-empty array of node indices"},
          "probe"),
      bad("ProbeNodesNotIntegers",
          appended("[output]\nprobe = { stem = \"stem\", nodes = [1.5] }\n"),
          {"key 'output.probe.nodes[0]'"}, "probe"),
      bad("BondHistoryNotBoolean", appended("[output]\nbond_history = \"no\"\n"),
          {"key 'output.bond_history'", "got a string \"no\", expected true"}, "bond_history"),
      bad("BondHistoryIntervalNotPositive", appended("[output]\nbond_history_interval = 0\n"),
          {"key 'output.bond_history_interval'", "got 0"}, "bond_history_interval"),
      bad("BondHistoryIntervalWhenOff",
          appended("[output]\nbond_history = false\nbond_history_interval = 0.1\n"),
          {"key 'output.bond_history_interval'", "got 0.1 s with bond_history = false"},
          "bond_history_interval"),
      bad("ProbesWithoutName", appended("[[output.probes]]\nstem = \"stem\"\nnode = 1\n"),
          {"key 'output.probes[0].name'", "missing required key 'name'"}, "[[output.probes]]"),
      bad("ProbesNotAnArray", appended("[output.probes]\nname = \"a\"\n"),
          {"key 'output.probes'", "expected an array of tables"}, "[output.probes]"),
      bad("UnknownOutputKey", appended("[output]\nhistory_intervall = 1\n"),
          {"key 'output.history_intervall'", "did you mean 'history_interval'?"},
          "history_intervall"),
      bad("VtkIntervalZero", appended("[output]\nvtk_interval = 0\n"),
          {"key 'output.vtk_interval'", "got 0, expected a number > 0 [s]"}, "vtk_interval"),
      bad("VtkIntervalNegative", appended("[output]\n\nvtk_interval = -0.1\n"),
          {"key 'output.vtk_interval'", "got -0.1, expected a number > 0 [s]"}, "vtk_interval"),
      bad("VtkIntervalNotNumber", appended("[output]\nvtk_interval = \"often\"\n"),
          {"key 'output.vtk_interval'", "got a string \"often\", expected a number > 0 [s]"},
          "vtk_interval"),
      bad("VtkFormatMisspelt", appended("[output]\nvtk_interval = 0.1\nvtk_format = \"binray\"\n"),
          {"key 'output.vtk_format'", "got \"binray\", expected one of \"binary\", \"ascii\"",
           "did you mean \"binary\"?"},
          "vtk_format"),
      bad("VtkFormatNotString", appended("[output]\nvtk_format = 1\n"),
          {"key 'output.vtk_format'", "got 1, expected one of \"binary\", \"ascii\""},
          "vtk_format"),
      bad("UnknownVtkKeySuggested", appended("[output]\nvtk_intervals = 0.1\n"),
          {"key 'output.vtk_intervals'", "did you mean 'vtk_interval'?"}, "vtk_intervals"),

      // [[anchors]]
      bad("AnchorMissingStiffness", anchor_edit("stiffness = 2e5\n", ""),
          {"key 'anchors[0].stiffness'", "missing required key 'stiffness' [N m/rad]"},
          "[[anchors]]"),
      bad("AnchorStiffnessZero", anchor_edit("stiffness = 2e5", "stiffness = 0"),
          {"key 'anchors[0].stiffness'", "got 0, expected a number > 0 [N m/rad]"},
          "stiffness = 0"),
      bad("AnchorMissingYieldMoment", anchor_edit("yield_moment = 2e4\n", ""),
          {"key 'anchors[0].yield_moment'", "missing required key 'yield_moment' [N m]"},
          "[[anchors]]"),
      bad("AnchorMissingFailureRotation", anchor_edit("failure_rotation = 0.3\n", ""),
          {"key 'anchors[0].failure_rotation'", "missing required key 'failure_rotation' [rad]"},
          "[[anchors]]"),
      bad("AnchorPlasticStiffnessNegative",
          anchor_edit("stiffness = 2e5", "stiffness = 2e5\nplastic_stiffness = -1"),
          {"key 'anchors[0].plastic_stiffness'", "got -1, expected a number >= 0"},
          "plastic_stiffness"),
      bad("AnchorFailureRotationString",
          anchor_edit("failure_rotation = 0.3", "failure_rotation = \"big\""),
          {"key 'anchors[0].failure_rotation'", "got a string \"big\", expected a number > 0"},
          "failure_rotation"),
      bad("AnchorUnknownKeySuggested", anchor_edit("yield_moment", "yeld_moment"),
          {"key 'anchors[0].yeld_moment'", "did you mean 'yield_moment'?"}, "yeld_moment"),
      bad("AnchorMissingStem", anchor_edit("stem = \"stem\"\n", ""),
          {"key 'anchors[0].stem'", "missing required key 'stem'"}, "[[anchors]]"),
      bad("AnchorsSectionMisspelt", base() + replaced(std::string(kAnchor), "[[anchors]]", "[[anchor]]"),
          {"key 'anchor'", "did you mean 'anchors'?"}, "[[anchor]]"),

      // [[cables]]
      bad("CableMissingBreakingForce", cable_edit("breaking_force = 5e4\n", ""),
          {"key 'cables[0].breaking_force'", "missing required key 'breaking_force' [N]"},
          "[[cables]]"),
      bad("CableMissingStiffness", cable_edit("stiffness = 1e5\n", ""),
          {"key 'cables[0].stiffness'", "missing required key 'stiffness' [N/m]"}, "[[cables]]"),
      bad("CableBreakingForceNegative", cable_edit("breaking_force = 5e4", "breaking_force = -5"),
          {"key 'cables[0].breaking_force'", "got -5, expected a number > 0 [N]"},
          "breaking_force"),
      bad("CableBilateralNotABoolean", cable_edit("breaking_force = 5e4", "breaking_force = 5e4\nbilateral = \"yes\""),
          {"key 'cables[0].bilateral'", "got a string \"yes\"", "expected true (pushes and pulls) or false"},
          "bilateral"),
      bad("CableRestLengthZero", cable_edit("stiffness = 1e5", "stiffness = 1e5\nrest_length = 0"),
          {"key 'cables[0].rest_length'", "got 0, expected a number > 0 [m]"}, "rest_length"),
      bad("CableAnchorPointNotAVector", cable_edit("anchor_point = [1, 0, 1]", "anchor_point = 1"),
          {"key 'cables[0].anchor_point'", "expected an array of 3 numbers"}, "anchor_point"),
      bad("CableToNodeNotAnInteger",
          cable_edit("anchor_point = [1, 0, 1]", "to_stem = \"stem\"\nto_node = 1.5"),
          {"key 'cables[0].to_node'", "expected an integer", "use 'to_at' for a position"},
          "to_node"),
      bad("CableToAtOutOfRange",
          cable_edit("anchor_point = [1, 0, 1]", "to_stem = \"stem\"\nto_at = 1.5"),
          {"key 'cables[0].to_at'", "got 1.5, expected a number in [0, 1]"}, "to_at"),
      bad("CableUnknownKeySuggested", cable_edit("anchor_point = [1, 0, 1]", "to_nod = 3"),
          {"key 'cables[0].to_nod'", "did you mean 'to_node'?"}, "to_nod"),

      // [[bodies]]
      bad("BodiesAsTable", appended("[bodies]\nname = \"rock\"\n"),
          {"key 'bodies'", "got a table", "write [[bodies]]"}, "[bodies]"),
      bad("BodyEntryNotTable", "bodies = [\"rock\"]\n" + base(),
          {"key 'bodies[0]'", "got a string \"rock\", expected a table"}, "bodies ="),
      bad("UnknownBodyKey", sphere_edit("radius = 0.1", "raduis = 0.1"),
          {"key 'bodies[0].raduis'", "unknown key 'raduis'; did you mean 'radius'?"}, "raduis"),
      bad("BodyMissingName", sphere_edit("name = \"rock\"\n", ""),
          {"key 'bodies[0].name'", "missing required key 'name'"}, "[[bodies]]"),
      bad("BodyEmptyName", sphere_edit("name = \"rock\"", "name = \"\""),
          {"key 'bodies[0].name'", "got an empty string, expected a non-empty body name"},
          "name = \"\""),
      bad("BodyShapeSuggested", sphere_edit("shape = \"sphere\"", "shape = \"sphre\""),
          {"key 'bodies[0].shape'",
           "got \"sphre\", expected one of \"sphere\", \"plane\", \"cylinder\", \"clump\", \"terrain\"; did you mean "
           "\"sphere\"?"},
          "sphre"),
      bad("BodyShapeUnknownWord", sphere_edit("shape = \"sphere\"", "shape = \"cube\""),
          {"key 'bodies[0].shape'",
           "got \"cube\", expected one of \"sphere\", \"plane\", \"cylinder\""},
          "cube"),
      bad("BodyShapeNotString", sphere_edit("shape = \"sphere\"", "shape = 1"),
          {"key 'bodies[0].shape'", "got 1, expected one of \"sphere\", \"plane\", \"cylinder\""},
          "shape = 1"),
      bad("BodyMissingShape", sphere_edit("shape = \"sphere\"\n", ""),
          {"key 'bodies[0].shape'", "missing required key 'shape', expected one of \"sphere\""},
          "[[bodies]]"),
      bad("BodyMissingMaterial", sphere_edit("material = \"granite\"\n", ""),
          {"key 'bodies[0].material'", "missing required key 'material'"}, "[[bodies]]"),
      bad("BodyMaterialNotString", sphere_edit("material = \"granite\"", "material = 2"),
          {"key 'bodies[0].material'", "got 2, expected a string"}, "material = 2"),
      bad("BodyMissingPosition", sphere_edit("position = [0.5, 0, 0.3]\n", ""),
          {"key 'bodies[0].position'", "missing required key 'position' [m]"}, "[[bodies]]"),
      bad("BodyPositionTwoComponents",
          sphere_edit("position = [0.5, 0, 0.3]", "position = [0.5, 0]"),
          {"key 'bodies[0].position'", "got an array [0.5, 0], expected an array of 3 numbers [m]"},
          "position"),
      bad("RadiusOnPlane", plane_edit("normal = [0, 0, 1]", "normal = [0, 0, 1]\nradius = 1"),
          {"key 'bodies[0].radius'",
           "got 1, expected no 'radius' for a plane ('radius' is only for a sphere or a cylinder)"},
          "radius"),
      bad("NormalOnSphere", sphere_edit("radius = 0.1", "radius = 0.1\nnormal = [0, 0, 1]"),
          {"key 'bodies[0].normal'", "got [0, 0, 1], expected no 'normal' for a sphere"},
          "normal"),
      bad("AxisOnPlane", plane_edit("normal = [0, 0, 1]", "normal = [0, 0, 1]\naxis = [1, 0, 0]"),
          {"key 'bodies[0].axis'", "expected no 'axis' for a plane ('axis' is only for a cylinder)"},
          "axis"),
      bad("LengthOnSphere", sphere_edit("radius = 0.1", "length = 0.3\nradius = 0.1"),
          {"key 'bodies[0].length'", "got 0.3, expected no 'length' for a sphere"}, "length"),
      bad("FirstMisplacedKeyReported",
          plane_edit("normal = [0, 0, 1]", "length = 2\nnormal = [0, 0, 1]\nradius = 1"),
          {"key 'bodies[0].length'"}, "length"),
      bad("PlaneZeroNormal", plane_edit("normal = [0, 0, 1]", "normal = [0, 0, 0]"),
          {"key 'bodies[0].normal'", "got [0, 0, 0], expected a non-zero vector"}, "normal"),
      bad("SphereNegativeRadius", sphere_edit("radius = 0.1", "radius = -0.1"),
          {"key 'bodies[0].radius'", "got -0.1, expected a number > 0 [m]"}, "radius"),
      bad("CylinderZeroAxis", cylinder_edit("axis = [0, 1, 0]", "axis = [0, 0, 0]"),
          {"key 'bodies[0].axis'", "got [0, 0, 0], expected a non-zero vector"}, "axis"),
      bad("CylinderLengthZero", cylinder_edit("length = 0.2", "length = 0"),
          {"key 'bodies[0].length'", "got 0, expected a number > 0 [m]"}, "length"),
      bad("BodyMotionSuggested", sphere_edit("motion = \"free\"", "motion = \"fre\""),
          {"key 'bodies[0].motion'",
           "got \"fre\", expected one of \"free\", \"fixed\", \"prescribed\"; did you mean "
           "\"free\"?"},
          "motion = "),
      bad("BodyMotionNotString", sphere_edit("motion = \"free\"", "motion = true"),
          {"key 'bodies[0].motion'", "got a boolean true, expected one of \"free\""}, "motion = "),
      bad("MassZero", sphere_edit("density = 2700", "mass = 0"),
          {"key 'bodies[0].mass'", "got 0, expected a number > 0 [kg]"}, "mass"),
      bad("DensityNegative", sphere_edit("density = 2700", "density = -1"),
          {"key 'bodies[0].density'", "got -1, expected a number > 0 [kg/m^3]"}, "density = -1"),
      bad("MassOnFixedBody",
          cylinder_edit("motion = \"prescribed\"\nvelocity_z = { times = [0, 0.1], values = [0, "
                        "-0.02] }",
                        "mass = 3\nmotion = \"fixed\""),
          {"key 'bodies[0].mass'",
           "got 3, expected no 'mass' for a \"fixed\" body: 'mass' is only for \"free\" bodies"},
          "mass"),
      bad("DensityOnDefaultFixedBody",
          plane_edit("normal = [0, 0, 1]", "normal = [0, 0, 1]\ndensity = 1000"),
          {"key 'bodies[0].density'",
           "expected no 'density' for a \"fixed\" body (motion = \"fixed\" is the default)"},
          "density = 1000"),
      bad("VelocityOnFixedBody",
          plane_edit("normal = [0, 0, 1]", "normal = [0, 0, 1]\nvelocity = [0, 0, 1]"),
          {"key 'bodies[0].velocity'",
           "got [0, 0, 1], expected no 'velocity' for a \"fixed\" body", "only for \"free\" bodies"},
          "velocity"),
      bad("VelocityOnPrescribedBody",
          cylinder_edit("motion = \"prescribed\"", "motion = \"prescribed\"\nvelocity = [1, 0, 0]"),
          {"key 'bodies[0].velocity'", "expected no 'velocity' for a \"prescribed\" body",
           "a prescribed body moves with velocity_x, velocity_y, velocity_z"},
          "velocity = [1"),
      bad("AngularVelocityOnFixedBody",
          plane_edit("normal = [0, 0, 1]", "normal = [0, 0, 1]\nangular_velocity = [0, 0, 1]"),
          {"key 'bodies[0].angular_velocity'", "expected no 'angular_velocity' for a \"fixed\" body"},
          "angular_velocity"),
      bad("AngularVelocityOnFreeCylinder",
          cylinder_edit("motion = \"prescribed\"\nvelocity_z = { times = [0, 0.1], values = [0, "
                        "-0.02] }",
                        "motion = \"free\"\nmass = 5\nangular_velocity = [0, 1, 0]"),
          {"key 'bodies[0].angular_velocity'", "a free cylinder only translates"},
          "angular_velocity"),
      bad("DropHeightOnPrescribedBody",
          cylinder_edit("motion = \"prescribed\"", "drop_height = 1\nmotion = \"prescribed\""),
          {"key 'bodies[0].drop_height'", "got 1, expected no 'drop_height' for a \"prescribed\""},
          "drop_height"),
      bad("DropHeightNegative", sphere_edit("density = 2700", "density = 2700\ndrop_height = -1"),
          {"key 'bodies[0].drop_height'", "got -1, expected a number >= 0 [m]"}, "drop_height"),
      bad("FixedDofsOnFixedBody",
          plane_edit("normal = [0, 0, 1]", "normal = [0, 0, 1]\nfixed = [\"x\"]"),
          {"key 'bodies[0].fixed'", "expected no 'fixed' for a \"fixed\" body"}, "fixed = [\"x\"]"),
      bad("FreeBodyBadDof", sphere_edit("density = 2700", "density = 2700\nfixed = [\"z\", \"q\"]"),
          {"key 'bodies[0].fixed[1]'", "got \"q\", expected one of \"x\""}, "fixed = [\"z\""),
      bad("FreeBodyEmptyFixed", sphere_edit("density = 2700", "density = 2700\nfixed = []"),
          {"key 'bodies[0].fixed'", "got an empty array"}, "fixed = []"),
      bad("HistoryOnFreeBody",
          sphere_edit("density = 2700",
                      "density = 2700\nvelocity_x = { times = [0], values = [1] }"),
          {"key 'bodies[0].velocity_x'",
           "got {...}, expected no 'velocity_x' for a \"free\" body: 'velocity_x' is only for "
           "\"prescribed\" bodies"},
          "velocity_x"),
      bad("HistoryOnDefaultFixedBody",
          plane_edit("normal = [0, 0, 1]",
                     "normal = [0, 0, 1]\nvelocity_y = { times = [0], values = [1] }"),
          {"key 'bodies[0].velocity_y'", "(motion = \"fixed\" is the default)"}, "velocity_y"),
      bad("PrescribedHistoryDecreasing",
          cylinder_edit("times = [0, 0.1]", "times = [0.1, 0]"),
          {"key 'bodies[0].velocity_z.times[1]'", "got 0 after 0.1, expected strictly increasing"},
          "velocity_z"),
      bad("PrescribedHistoryNotTable",
          cylinder_edit("{ times = [0, 0.1], values = [0, -0.02] }", "-0.02"),
          {"key 'bodies[0].velocity_z'",
           "got -0.02, expected a table { times = [...], values = [...] }"},
          "velocity_z"),
      bad("PrescribedHistoryUnit", cylinder_edit(", values = [0, -0.02]", ""),
          {"key 'bodies[0].velocity_z.values'", "missing required key 'values' [m/s]"},
          "velocity_z"),
      bad("SecondBodyIndexed", body_edit("normal = [0, 0, 1]", "normal = [0, 0, 1]\nmass = 1"),
          {"key 'bodies[1].mass'"}, "mass = 1"),

      // [[bodies]]: keys of clumps and terrains, misplaced or malformed
      bad("RadiusOnClump", clump_edit("density = 2700", "density = 2700\nradius = 0.1"),
          {"key 'bodies[0].radius'",
           "got 0.1, expected no 'radius' for a clump ('radius' is only for a sphere or a "
           "cylinder; a clump is given by 'spheres' or 'preset')"},
          "radius ="),
      bad("SpheresOnSphere", sphere_edit("radius = 0.1", "radius = 0.1\nspheres = [[0, 0, 0, 0.1]]"),
          {"key 'bodies[0].spheres'",
           "got [[0, 0, 0, 0.1]], expected no 'spheres' for a sphere ('spheres' is only for a "
           "clump)"},
          "spheres ="),
      bad("PresetOnCylinder", cylinder_edit("length = 0.2", "length = 0.2\npreset = \"box\""),
          {"key 'bodies[0].preset'",
           "got \"box\", expected no 'preset' for a cylinder ('preset' is only for a clump)"},
          "preset ="),
      bad("GridOnPlane", plane_edit("normal = [0, 0, 1]", "normal = [0, 0, 1]\ngrid = \"a.asc\""),
          {"key 'bodies[0].grid'",
           "got \"a.asc\", expected no 'grid' for a plane ('grid' is only for a terrain)"},
          "grid ="),
      bad("GridOnClump", clump_edit("density = 2700", "density = 2700\ngrid = \"a.asc\""),
          {"key 'bodies[0].grid'", "expected no 'grid' for a clump ('grid' is only for a terrain)"},
          "grid ="),
      bad("SemiAxesOnSphere",
          sphere_edit("radius = 0.1", "radius = 0.1\nsemi_axes = [0.1, 0.1, 0.1]"),
          {"key 'bodies[0].semi_axes'",
           "got [0.1, 0.1, 0.1], expected no 'semi_axes' for a sphere ('semi_axes' is only for a "
           "clump)"},
          "semi_axes ="),
      bad("RotationOnTerrain",
          terrain_edit("grid = \"terrain.asc\"", "grid = \"terrain.asc\"\nrotation_angle = 10"),
          {"key 'bodies[0].rotation_angle'",
           "got 10, expected no 'rotation_angle' for a terrain ('rotation_angle' is only for a "
           "clump)"},
          "rotation_angle ="),
      // The first misplaced key in the file, whether it is read through the key rows or by hand.
      bad("FirstMisplacedOfRowsAndHandReadKeys",
          sphere_edit("radius = 0.1", "radius = 0.1\ngrid = \"a.asc\"\nsemi_axes = [1, 1, 1]"),
          {"key 'bodies[0].grid'"}, "grid ="),
      bad("FirstMisplacedOfHandReadAndRowKeys",
          sphere_edit("radius = 0.1", "radius = 0.1\nsemi_axes = [1, 1, 1]\ngrid = \"a.asc\""),
          {"key 'bodies[0].semi_axes'"}, "semi_axes ="),
      bad("SpheresNotAnArray", clump_edit("[[0, 0, 0, 0.1], [0.15, 0, 0, 0.08]]", "0.1"),
          {"key 'bodies[0].spheres'", "got 0.1, expected an array of spheres [x, y, z, radius] in m"},
          "spheres ="),
      bad("SpheresEmpty", clump_edit("[[0, 0, 0, 0.1], [0.15, 0, 0, 0.08]]", "[]"),
          {"key 'bodies[0].spheres'", "got an empty array, expected an array of spheres"},
          "spheres ="),
      bad("SphereOfThreeNumbers", clump_edit("[0.15, 0, 0, 0.08]", "[0.15, 0, 0]"),
          {"key 'bodies[0].spheres[1]'",
           "got 3 numbers, expected an array of 4 numbers [x, y, z, radius] in m"},
          "spheres ="),
      bad("SphereOfFiveNumbers", clump_edit("[0, 0, 0, 0.1]", "[0, 0, 0, 0.1, 1]"),
          {"key 'bodies[0].spheres[0]'", "got 5 numbers, expected an array of 4 numbers"},
          "spheres ="),
      bad("SphereNotAnArray", clump_edit("[[0, 0, 0, 0.1], [0.15, 0, 0, 0.08]]", "[0.1, 0.2]"),
          {"key 'bodies[0].spheres[0]'",
           "got 0.1, expected an array of 4 numbers [x, y, z, radius] in m"},
          "spheres ="),
      bad("SphereRadiusZero", clump_edit("[0.15, 0, 0, 0.08]", "[0.15, 0, 0, 0]"),
          {"key 'bodies[0].spheres[1][3]'", "got 0, expected a number > 0 [m]"}, "spheres ="),
      bad("SphereRadiusNegative", clump_edit("[0, 0, 0, 0.1]", "[0, 0, 0, -0.1]"),
          {"key 'bodies[0].spheres[0][3]'", "got -0.1, expected a number > 0 [m]"}, "spheres ="),
      bad("SphereCentreString", clump_edit("[0, 0, 0, 0.1]", "[0, \"up\", 0, 0.1]"),
          {"key 'bodies[0].spheres[0][1]'", "got a string \"up\", expected a number [m]"},
          "spheres ="),
      bad("SphereCentreInfinite", clump_edit("[0, 0, 0, 0.1]", "[inf, 0, 0, 0.1]"),
          {"key 'bodies[0].spheres[0][0]'", "got inf", "finite"}, "spheres ="),
      bad("PresetSuggested", preset_edit("\"platy\"", "\"boxx\""),
          {"key 'bodies[0].preset'",
           "got \"boxx\", expected one of \"elongated\", \"platy\", \"box\"; did you mean "
           "\"box\"?"},
          "preset ="),
      bad("PresetNotString", preset_edit("\"platy\"", "2"),
          {"key 'bodies[0].preset'", "got 2, expected one of \"elongated\", \"platy\", \"box\""},
          "preset ="),
      bad("SemiAxesTwoNumbers", preset_edit("[0.3, 0.2, 0.05]", "[0.3, 0.2]"),
          {"key 'bodies[0].semi_axes'", "got an array [0.3, 0.2], expected an array of 3 numbers [m]"},
          "semi_axes ="),
      bad("RotationAxisZero",
          clump_edit("density = 2700", "density = 2700\nrotation_axis = [0, 0, 0]"),
          {"key 'bodies[0].rotation_axis'", "got [0, 0, 0], expected a non-zero vector"},
          "rotation_axis ="),
      bad("GridNotString", terrain_edit("\"terrain.asc\"", "1"),
          {"key 'bodies[0].grid'", "got 1, expected the path of an ESRI ASCII grid file (.asc)"}, "grid ="),
      bad("GridEmpty", terrain_edit("\"terrain.asc\"", "\"\""),
          {"key 'bodies[0].grid'", "got an empty string, expected the path of an ESRI ASCII grid"},
          "grid ="),
      bad("AngularVelocityOnFixedClump",
          preset_edit("[0.3, 0.2, 0.05]", "[0.3, 0.2, 0.05]\nangular_velocity = [0, 0, 1]"),
          {"key 'bodies[0].angular_velocity'",
           "expected no 'angular_velocity' for a \"fixed\" body (motion = \"fixed\" is the default)"},
          "angular_velocity ="),

      // [[contact_laws]]
      bad("ContactLawsAsTable", law_edit("[[contact_laws]]", "[contact_laws]"),
          {"key 'contact_laws'", "write [[contact_laws]]"}, "[contact_laws]"),
      bad("UnknownLawKey", law_edit("stiffness = 1e7", "stifness = 1e7"),
          {"key 'contact_laws[0].stifness'", "did you mean 'stiffness'?"}, "stifness"),
      bad("LawMissingMaterials", law_edit("materials = [\"steel\", \"spruce\"]\n", ""),
          {"key 'contact_laws[0].materials'", "missing required key 'materials'",
           "an array of 2 contact material names"},
          "[[contact_laws]]"),
      bad("LawMaterialsOne", law_edit("[\"steel\", \"spruce\"]", "[\"steel\"]"),
          {"key 'contact_laws[0].materials'",
           "got an array [\"steel\"], expected an array of 2 contact material names"},
          "materials = ["),
      bad("LawMaterialsThree", law_edit("[\"steel\", \"spruce\"]", "[\"a\", \"b\", \"c\"]"),
          {"key 'contact_laws[0].materials'", "got an array [\"a\", \"b\", \"c\"], expected"},
          "materials = ["),
      bad("LawMaterialsEmptyArray", law_edit("[\"steel\", \"spruce\"]", "[]"),
          {"key 'contact_laws[0].materials'", "got an empty array, expected an array of 2"},
          "materials = ["),
      bad("LawMaterialsString", law_edit("[\"steel\", \"spruce\"]", "\"steel\""),
          {"key 'contact_laws[0].materials'", "got a string \"steel\", expected an array of 2"},
          "materials = \""),
      bad("LawMaterialNotString", law_edit("[\"steel\", \"spruce\"]", "[\"steel\", 1]"),
          {"key 'contact_laws[0].materials[1]'", "got 1, expected a string"}, "materials = ["),
      bad("LawMaterialEmpty", law_edit("[\"steel\", \"spruce\"]", "[\"\", \"spruce\"]"),
          {"key 'contact_laws[0].materials[0]'",
           "got an empty string, expected a non-empty contact material name"},
          "materials = ["),
      bad("LawSuggested", law_edit("law = \"linear\"", "law = \"lineer\""),
          {"key 'contact_laws[0].law'",
           "got \"lineer\", expected one of \"linear\", \"hertz\", \"hysteretic\"; did you mean "
           "\"linear\"?"},
          "lineer"),
      bad("LawMissing", law_edit("law = \"linear\"\n", ""),
          {"key 'contact_laws[0].law'", "missing required key 'law', expected one of \"linear\""},
          "[[contact_laws]]"),
      bad("LinearStiffnessZero", law_edit("stiffness = 1e7", "stiffness = 0"),
          {"key 'contact_laws[0].stiffness'", "got 0, expected a number > 0 [N/m]"}, "stiffness"),
      bad("UnloadingStiffnessOnLinear",
          law_edit("stiffness = 1e7", "stiffness = 1e7\nunloading_stiffness = 2e7"),
          {"key 'contact_laws[0].unloading_stiffness'",
           "expected no 'unloading_stiffness' for a \"linear\" law"},
          "unloading_stiffness"),
      bad("EffectiveModulusOnLinear",
          law_edit("stiffness = 1e7", "stiffness = 1e7\neffective_modulus = 2e7"),
          {"key 'contact_laws[0].effective_modulus'",
           "expected no 'effective_modulus' for a \"linear\" law ('effective_modulus' is only for "
           "a \"hertz\" law)"},
          "effective_modulus"),
      bad("StiffnessOnHertz", law_edit("law = \"linear\"", "law = \"hertz\""),
          {"key 'contact_laws[0].stiffness'", "got 10000000, expected no 'stiffness' for a "
                                              "\"hertz\" law"},
          "stiffness"),
      bad("HertzModulusNegative",
          law_edit("law = \"linear\"\nstiffness = 1e7", "law = \"hertz\"\neffective_modulus = -1"),
          {"key 'contact_laws[0].effective_modulus'", "got -1, expected a number > 0 [Pa]"},
          "effective_modulus"),
      bad("RestitutionOnHysteretic",
          law_edit("law = \"linear\"",
                   "law = \"hysteretic\"\nunloading_stiffness = 3e7\nrestitution = 0.5"),
          {"key 'contact_laws[0].restitution'",
           "expected no 'restitution' for a \"hysteretic\" law (its restitution is "
           "sqrt(stiffness / unloading_stiffness))"},
          "restitution"),
      bad("RestitutionZero", law_edit("stiffness = 1e7", "stiffness = 1e7\nrestitution = 0"),
          {"key 'contact_laws[0].restitution'", "got 0, expected a number in (0, 1]",
           "restitution = 0 must be > 0"},
          "restitution"),
      bad("RestitutionAboveOne",
          law_edit("law = \"linear\"\nstiffness = 1e7",
                   "law = \"hertz\"\neffective_modulus = 1e9\nrestitution = 1.5"),
          {"key 'contact_laws[0].restitution'", "restitution = 1.5 must be <= 1"}, "restitution"),
      bad("FrictionNegative", law_edit("stiffness = 1e7", "stiffness = 1e7\nfriction = -0.1"),
          {"key 'contact_laws[0].friction'", "got -0.1, expected a number >= 0"}, "friction"),
      bad("FrictionString", law_edit("stiffness = 1e7", "stiffness = 1e7\nfriction = \"high\""),
          {"key 'contact_laws[0].friction'", "got a string \"high\", expected a number >= 0"},
          "friction"),
      bad("TangentialRatioAboveOne",
          law_edit("stiffness = 1e7", "stiffness = 1e7\ntangential_ratio = 1.1"),
          {"key 'contact_laws[0].tangential_ratio'", "got 1.1, expected a number in [0, 1]"},
          "tangential_ratio"),
      bad("RollingResistanceNegative",
          law_edit("stiffness = 1e7", "stiffness = 1e7\nrolling_resistance = -0.1"),
          {"key 'contact_laws[0].rolling_resistance'", "got -0.1, expected a number >= 0"},
          "rolling_resistance"),
      bad("RollingResistanceString",
          law_edit("stiffness = 1e7", "stiffness = 1e7\nrolling_resistance = \"high\""),
          {"key 'contact_laws[0].rolling_resistance'",
           "got a string \"high\", expected a number >= 0"},
          "rolling_resistance"),
      bad("SecondLawIndexed",
          with_bodies() + "[[contact_laws]]\nmaterials = [\"granite\", \"spruce\"]\nlaw = "
                          "\"linear\"\nstiffness = inf\n",
          {"key 'contact_laws[1].stiffness'", "got inf, expected a finite number [N/m]"},
          "stiffness = inf"),

      // [output] probe on a body
      bad("ProbeBodyNotString", with_bodies() + "[output]\nprobe = { body = 1 }\n",
          {"key 'output.probe.body'", "got 1, expected a string (the body name)"}, "probe"),
      bad("ProbeBodyZeroDirection",
          with_bodies() + "[output]\nprobe = { body = \"nose\", direction = [0, 0, 0] }\n",
          {"key 'output.probe.direction'", "expected a non-zero vector"}, "probe"),
      bad("UnknownProbeKeyNearBody",
          with_bodies() + "[output]\nprobe = { bodi = \"nose\" }\n",
          {"key 'output.probe.bodi'", "did you mean 'body'?"}, "probe"),

      // [verdict]
      bad("VerdictStopSpeedZero", with_bodies() + "[verdict]\nstop_speed = 0\n",
          {"key 'verdict.stop_speed'", "got 0, expected a number > 0 [m/s]"}, "stop_speed"),
      bad("VerdictStopTimeNegative", with_bodies() + "[verdict]\nstop_time = -1\n",
          {"key 'verdict.stop_time'", "got -1, expected a number > 0 [s]"}, "stop_time"),
      bad("VerdictDirectionOfThreeNumbers",
          with_bodies() + "[verdict]\ndownhill_direction = [1, 0, 0]\n",
          {"key 'verdict.downhill_direction'", "got an array [1, 0, 0], expected an array of 2 numbers [x, y]"},
          "downhill_direction"),
      bad("VerdictDirectionZero", with_bodies() + "[verdict]\ndownhill_direction = [0, 0.0]\n",
          {"key 'verdict.downhill_direction'", "got [0, 0], expected a non-zero horizontal direction"},
          "downhill_direction"),
      bad("VerdictLinePointNotAnArray", with_bodies() + "[verdict]\nline_point = \"log\"\n",
          {"key 'verdict.line_point'", "expected an array of 2 numbers [x, y] [m]"}, "line_point"),
      bad("VerdictLinePointNotANumber", with_bodies() + "[verdict]\nline_point = [1, \"a\"]\n",
          {"key 'verdict.line_point[1]'", "expected a number [m]"}, "line_point"),
      bad("VerdictDomainOfTwoNumbers", with_bodies() + "[verdict]\ndomain = [0, 1]\n",
          {"key 'verdict.domain'", "expected an array of 4 numbers [xmin, xmax, ymin, ymax] [m]"},
          "domain"),
      bad("VerdictUnknownKey", with_bodies() + "[verdict]\nstop_sped = 1\n",
          {"key 'verdict.stop_sped'", "did you mean 'stop_speed'?"}, "stop_sped"),
  };
}

// A key of a damaged file can be of any length: the message quotes 60 bytes of it, with "...".
TEST(Parse, AVeryLongKeyIsQuotedShortened) {
  const std::string key(5000, 'k');
  const InputError e = parse_error(edit("segments = 20", "segments = 20\n" + key + " = 1"));
  const std::string message = e.what();
  EXPECT_THAT(message, HasSubstr("key 'stems[0]." + std::string(60, 'k') + "...': unknown key '" +
                                 std::string(60, 'k') + "...'"));
  EXPECT_LT(message.size(), 400u) << message;  // the valid keys are listed too
  EXPECT_EQ(e.key(), "stems[0]." + std::string(60, 'k') + "...");
}

class BadScenario : public ::testing::TestWithParam<BadInput> {};

// The error of a bad case: at bad.toml and the case's line, with every expected part.
void expect_error_of_case(const InputError& e, const BadInput& c) {
  const std::string message = e.what();
  EXPECT_EQ(e.where().file, "bad.toml");
  EXPECT_EQ(e.where().line, c.line) << message;
  EXPECT_THAT(message, StartsWith("bad.toml:" + std::to_string(c.line) + ":"));
  for (const auto& part : c.expected) EXPECT_THAT(message, HasSubstr(part));
}

TEST_P(BadScenario, ReportsFileLineKeyAndValue) {
  const BadInput& c = GetParam();
  expect_error_of_case(parse_error(c.toml), c);
}

INSTANTIATE_TEST_SUITE_P(Parse, BadScenario, ::testing::ValuesIn(bad_cases()),
                         [](const ::testing::TestParamInfo<BadInput>& param) {
                           return param.param.name;
                         });

// ---------------------------------------------------------------------------------------------
// Rules across keys and entries: each is checked once, by compile() (scenario/rules.hpp, and
// compile.cpp for those that need the model), not by the parser. So these files parse, and
// compile() reports the rule at the file, line and key that the parser recorded.

std::vector<BadInput> rule_cases() {
  return {
      // [materials.NAME]
      bad("AlphaUnldNotAboveAlphaNl",
          edit("elastic_limit = 30e6", "elastic_limit = 30e6\nalpha_nl = 0.25\nalpha_unld = 0.2"),
          {"key 'materials.spruce.alpha_unld'",
           "alpha_unld (0.2) must be greater than alpha_nl (0.25)"},
          "alpha_unld"),
      bad("MorBelowElasticLimit",
          edit("modulus_of_rupture = 50e6\nelastic_limit = 30e6",
               "modulus_of_rupture = 40e6\nelastic_limit = 45e6"),
          {"key 'materials.spruce.elastic_limit'",
           "modulus_of_rupture (40000000) must be greater than elastic_limit (45000000)"},
          "elastic_limit"),
      bad("MorEqualsElasticLimit", edit("elastic_limit = 30e6", "elastic_limit = 50e6"),
          {"modulus_of_rupture (50000000) must be greater than elastic_limit (50000000)"},
          "elastic_limit"),
      bad("BothElasticLimits",
          edit("elastic_limit = 30e6", "elastic_limit = 30e6\nelastic_limit_ratio = 0.6"),
          {"key 'materials.spruce.elastic_limit_ratio'",
           "got both elastic_limit = 30000000 and elastic_limit_ratio = 0.6"},
          "elastic_limit_ratio"),
      bad("NoElasticLimit", edit("elastic_limit = 30e6\n", ""),
          {"key 'materials.spruce.elastic_limit'",
           "missing required key 'elastic_limit' or 'elastic_limit_ratio'"},
          "[materials.spruce]"),

      // [[stems]]
      bad("DuplicateStemName",
          edit("[[supports]]",
               "[[stems]]\nname = \"stem\" # again\nmaterial = \"spruce\"\nstart = [0, 0, 0]\n"
               "end = [0, 1, 0]\ndiameter = 0.1\nsegments = 2\n\n[[supports]]"),
          {"key 'stems[1].name'", "got \"stem\", expected a stem name not used by an earlier stem"},
          "# again"),
      bad("UnknownMaterialSuggested", edit("material = \"spruce\"", "material = \"sprce\""),
          {"key 'stems[0].material'", "unknown material \"sprce\"; did you mean \"spruce\"?"},
          "material ="),
      bad("UnknownMaterialListed", edit("material = \"spruce\"", "material = \"birch\""),
          {"key 'stems[0].material'", "unknown material \"birch\"; defined: \"spruce\""},
          "material ="),
      bad("EndAndDirection", edit("end = [1, 0, 0]", "end = [1, 0, 0]\ndirection = [1, 0, 0]"),
          {"key 'stems[0].direction'", "got both end = [1, 0, 0] and direction = [1, 0, 0]"},
          "direction"),
      bad("EndAndLength", edit("end = [1, 0, 0]", "length = 1\nend = [1, 0, 0]"),
          {"key 'stems[0].end'", "got both end = [1, 0, 0] and length = 1"}, "end ="),
      bad("NoEnd", edit("end = [1, 0, 0]\n", ""),
          {"key 'stems[0].end'", "missing required key 'end' [m] (or 'direction' and 'length')"},
          "[[stems]]"),
      bad("DirectionWithoutLength", edit("end = [1, 0, 0]", "direction = [1, 0, 0]"),
          {"key 'stems[0].length'", "missing required key 'length' [m]"}, "[[stems]]"),
      bad("LengthWithoutDirection", edit("end = [1, 0, 0]", "length = 1"),
          {"key 'stems[0].direction'", "missing required key 'direction'"}, "[[stems]]"),
      bad("EndEqualsStart", edit("end = [1, 0, 0]", "end = [0, 0, 0]"),
          {"key 'stems[0].end'", "got [0, 0, 0] equal to start", "zero length"}, "end ="),
      bad("DiameterAndTaper", edit("diameter = 0.08", "diameter = 0.08\nbase_diameter = 0.09"),
          {"key 'stems[0].base_diameter'", "got both diameter = 0.08 and base_diameter = 0.09"},
          "base_diameter"),
      bad("BaseWithoutTop", edit("diameter = 0.08", "base_diameter = 0.09"),
          {"key 'stems[0].top_diameter'", "missing required key 'top_diameter' [m]"}, "[[stems]]"),
      bad("TopWithoutBase", edit("diameter = 0.08", "top_diameter = 0.07"),
          {"key 'stems[0].base_diameter'", "missing required key 'base_diameter' [m]"},
          "[[stems]]"),
      bad("NoDiameter", edit("diameter = 0.08\n", ""),
          {"key 'stems[0].diameter'", "missing required key 'diameter' [m]"}, "[[stems]]"),
      bad("SegmentsAndSegmentLength", edit("segments = 20", "segments = 20\nsegment_length = 0.05"),
          {"key 'stems[0].segment_length'", "got both segments = 20 and segment_length = 0.05"},
          "segment_length"),
      bad("NoSegments", edit("segments = 20\n", ""),
          {"key 'stems[0].segments'", "missing required key 'segments' or 'segment_length'"},
          "[[stems]]"),

      // Node selectors: the stem by name, node or at, the node against the stem's node count
      bad("UnknownStemSuggested",
          edit("[[supports]]\nstem = \"stem\"", "[[supports]]\nstem = \"stme\""),
          {"key 'supports[0].stem'", "unknown stem \"stme\"; did you mean \"stem\"?"}, "\"stme\""),
      bad("UnknownStemListed",
          edit("[[supports]]\nstem = \"stem\"", "[[supports]]\nstem = \"trunk2000\""),
          {"key 'supports[0].stem'", "unknown stem \"trunk2000\"; defined: \"stem\""},
          "\"trunk2000\""),
      bad("NodeAndAt", edit("node = 0", "node = 0\nat = 0.5"),
          {"key 'supports[0].at'", "got both node = 0 and at = 0.5, expected only one of them"},
          "at = 0.5"),
      bad("NeitherNodeNorAt", edit("node = 0\n", ""),
          {"key 'supports[0].node'", "missing required key 'node' or 'at'"}, "[[supports]]"),
      bad("NodeIndexTooLarge", edit("node = 0", "node = 21"),
          {"key 'supports[0].node'", "got 21, expected an integer in [-21, 20]", "20 segments"},
          "node = 21"),
      bad("NodeIndexTooNegative", edit("node = 0", "node = -22"),
          {"key 'supports[0].node'", "got -22, expected an integer in [-21, 20]"}, "node = -22"),
      bad("NodeIndexWithSegmentLength",
          replaced(edit("segments = 20", "segment_length = 0.1"), "node = 0", "node = 11"),
          {"key 'supports[0].node'", "got 11, expected an integer in [-11, 10]", "10 segments"},
          "node = 11"),

      // [[motions]]
      bad("DisplacementAndVelocity",
          edit("displacement = {", "velocity = { times = [0], values = [1] }\ndisplacement = {"),
          {"key 'motions[0].displacement'", "got both displacement = {...} and velocity = {...}"},
          "displacement"),
      bad("NoDisplacementNorVelocity",
          edit("displacement = { times = [0, 0.1], values = [0, -0.01] }\n", ""),
          {"key 'motions[0].displacement'", "missing required key 'displacement' or 'velocity'"},
          "[[motions]]"),

      // [[initial_velocities]] and the probe's node
      bad("InitialVelocityUnknownStem",
          appended("[[initial_velocities]]\nstem = \"stm\"\nvelocity = [0, 0, 1]\n"),
          {"key 'initial_velocities[0].stem'", "unknown stem \"stm\"; did you mean \"stem\"?"},
          "\"stm\""),
      bad("InitialVelocityNodeAndAt",
          appended("[[initial_velocities]]\nstem = \"stem\"\nnode = 1\nat = 0\n"),
          {"key 'initial_velocities[0].at'", "got both node = 1 and at = 0"}, "at = 0\n"),
      bad("InitialVelocityNodeOutOfRange",
          appended("[[initial_velocities]]\nstem = \"stem\"\nnode = 100\n"),
          {"key 'initial_velocities[0].node'", "got 100, expected an integer in [-21, 20]"},
          "node = 100"),
      bad("ProbeWithoutStem", appended("[output]\n\nprobe = { at = 0.5 }\n"),
          {"key 'output.probe.stem'", "missing required key 'stem'"}, "probe"),
      bad("ProbeNodeOutOfRange", appended("[output]\nprobe = { stem = \"stem\", node = 21 }\n"),
          {"key 'output.probe.node'", "got 21, expected an integer in [-21, 20]"}, "probe"),
      bad("ProbeNodesOutOfRange", appended("[output]\nprobe = { stem = \"stem\", nodes = [1, 21] }\n"),
          {"key 'output.probe.nodes'", "got node 21, expected integers in [-21, 20]"}, "probe"),
      bad("ProbeNodesTwice", appended("[output]\nprobe = { stem = \"stem\", nodes = [1, -20] }\n"),
          {"key 'output.probe.nodes'", "got node -20 twice, expected each node once"}, "probe"),
      bad("ProbeNodesAndNode",
          appended("[output]\nprobe = { stem = \"stem\", nodes = [1, 2], node = 3 }\n"),
          {"key 'output.probe.node'", "got both nodes = [1, 2] and node = 3"}, "probe"),
      bad("ProbesDuplicateName",
          appended("[[output.probes]]\nname = \"a\"\nstem = \"stem\"\nnode = 1\n\n"
                   "[[output.probes]]\nstem = \"stem\"\nname = \"a\"\nnode = 2\n"),
          {"key 'output.probes[1].name'", "got \"a\", expected a probe name not used by an earlier probe"},
          "name = \"a\"\nnode = 2"),
      bad("ProbesEntryWithoutStem",
          appended("[[output.probes]]\nname = \"a\"\nat = 0.5\n"),
          {"key 'output.probes[0].stem'", "missing required key 'stem'"}, "[[output.probes]]"),

      // [[bodies]]
      bad("BodyDuplicateName", body_edit("name = \"ground\"", "name = \"rock\""),
          {"key 'bodies[1].name'", "got \"rock\", expected a body name not used by an earlier body"},
          "name = \"rock\"\nshape = \"plane\""),
      bad("BodyNamedLikeAStem", sphere_edit("name = \"rock\"", "name = \"stem\""),
          {"key 'bodies[0].name'",
           "got \"stem\", expected a body name different from the stem names"},
          "name = \"stem\"\nshape"),
      bad("PlaneMissingNormal", plane_edit("normal = [0, 0, 1]\n", ""),
          {"key 'bodies[0].normal'",
           "missing required key 'normal' for a plane, expected a non-zero array of 3 numbers"},
          "[[bodies]]"),
      bad("SphereMissingRadius", sphere_edit("radius = 0.1\n", ""),
          {"key 'bodies[0].radius'", "missing required key 'radius' [m] for a sphere, expected a "
                                     "number > 0"},
          "[[bodies]]"),
      bad("CylinderMissingRadius", cylinder_edit("radius = 0.05\n", ""),
          {"key 'bodies[0].radius'", "missing required key 'radius' [m] for a cylinder"},
          "[[bodies]]"),
      bad("CylinderMissingAxis", cylinder_edit("axis = [0, 1, 0]\n", ""),
          {"key 'bodies[0].axis'", "missing required key 'axis' for a cylinder"}, "[[bodies]]"),
      bad("CylinderMissingLength", cylinder_edit("length = 0.2\n", ""),
          {"key 'bodies[0].length'", "missing required key 'length' [m] for a cylinder"},
          "[[bodies]]"),
      bad("FreePlane", plane_edit("normal = [0, 0, 1]", "normal = [0, 0, 1]\nmotion = \"free\""),
          {"key 'bodies[0].motion'",
           "got \"free\", expected \"fixed\" or \"prescribed\" for a plane (a plane cannot move "
           "freely"},
          "motion = "),
      bad("MassAndDensity", sphere_edit("density = 2700", "density = 2700\nmass = 10"),
          {"key 'bodies[0].mass'", "got both mass = 10 and density = 2700, expected only one"},
          "mass"),
      bad("FreeBodyWithoutMass", sphere_edit("density = 2700\n", ""),
          {"key 'bodies[0].mass'", "missing required key 'mass' or 'density': a free body needs"},
          "[[bodies]]"),
      bad("PrescribedWithoutHistory",
          cylinder_edit("velocity_z = { times = [0, 0.1], values = [0, -0.02] }\n", ""),
          {"key 'bodies[0].velocity_x'",
           "missing required key 'velocity_x', 'velocity_y' or 'velocity_z': a \"prescribed\" "
           "body needs at least one velocity history [m/s]"},
          "[[bodies]]"),

      // [[bodies]]: clumps and terrains
      bad("ClumpWithSpheresAndPreset",
          clump_edit("density = 2700", "density = 2700\npreset = \"box\"\nsemi_axes = [1, 1, 1]"),
          {"key 'bodies[0].preset'",
           "got both spheres = [...] and preset = \"box\", expected only one of them: a clump is "
           "given by its spheres"},
          "preset ="),
      bad("ClumpWithPresetBeforeSpheres",
          preset_edit("preset = \"platy\"", "preset = \"platy\"\nspheres = [[0, 0, 0, 1]]"),
          {"key 'bodies[0].spheres'", "got both spheres = [...] and preset = \"platy\""},
          "spheres ="),
      bad("ClumpWithNeither",
          clump_edit("spheres = [[0, 0, 0, 0.1], [0.15, 0, 0, 0.08]]\n", ""),
          {"key 'bodies[0].spheres'",
           "missing required key 'spheres' or 'preset': a clump is given by its spheres"},
          "[[bodies]]"),
      bad("PresetWithoutSemiAxes", preset_edit("semi_axes = [0.3, 0.2, 0.05]\n", ""),
          {"key 'bodies[0].semi_axes'",
           "missing required key 'semi_axes' [m] for a preset clump, expected 3 numbers > 0"},
          "[[bodies]]"),
      // The preset's spheres are counted first: 1e308 / 0.05 of them would never be built.
      bad("PlatyPresetOfTooManySpheres", preset_edit("[0.3, 0.2, 0.05]", "[1e308, 0.2, 0.05]"),
          {"semi_axes'", "got [1e+308, 0.2, 0.05], expected proportions that the \"platy\" preset "
           "can build: it would take more than 20000 spheres; make the block less flat"},
          "semi_axes"),
      bad("ElongatedPresetOfTooManySpheres",
          preset_edit("\"platy\"\nsemi_axes = [0.3, 0.2, 0.05]", "\"elongated\"\nsemi_axes = [1e308, 0.6, 0.6]"),
          {"semi_axes'", "\"elongated\" preset can build", "make the block less elongated"},
          "semi_axes"),
      bad("SemiAxesZero", preset_edit("[0.3, 0.2, 0.05]", "[0.3, 0, 0.05]"),
          {"key 'bodies[0].semi_axes'", "got [0.3, 0, 0.05], expected 3 numbers > 0 [m]"},
          "semi_axes ="),
      bad("SemiAxesNegative", preset_edit("[0.3, 0.2, 0.05]", "[0.3, 0.2, -0.05]"),
          {"key 'bodies[0].semi_axes'", "got [0.3, 0.2, -0.05], expected 3 numbers > 0 [m]"},
          "semi_axes ="),
      bad("SemiAxesOnClumpOfSpheres",
          clump_edit("density = 2700", "density = 2700\nsemi_axes = [1, 1, 1]"),
          {"key 'bodies[0].semi_axes'",
           "got [1, 1, 1], expected no 'semi_axes' for a clump given by its 'spheres'"},
          "semi_axes ="),
      bad("ElongatedNotLongestAlongX",
          preset_edit("\"platy\"\nsemi_axes = [0.3, 0.2, 0.05]", "\"elongated\"\nsemi_axes = [0.2, 0.3, 0.1]"),
          {"key 'bodies[0].semi_axes'",
           "got [0.2, 0.3, 0.1], expected a >= b >= c for an \"elongated\" clump"},
          "semi_axes ="),
      bad("PlatyNotThinnestAlongZ", preset_edit("[0.3, 0.2, 0.05]", "[0.3, 0.2, 0.25]"),
          {"key 'bodies[0].semi_axes'",
           "got [0.3, 0.2, 0.25], expected c <= a and c <= b for a \"platy\" clump"},
          "semi_axes ="),
      bad("RotationAngleWithoutAxis",
          clump_edit("density = 2700", "density = 2700\nrotation_angle = 30"),
          {"key 'bodies[0].rotation_angle'",
           "got 30 deg without 'rotation_axis', expected a 'rotation_axis'"},
          "rotation_angle ="),
      bad("ClumpRotationFixed",
          clump_edit("density = 2700", "density = 2700\nfixed = [\"x\", \"ry\"]"),
          {"key 'bodies[0].fixed'",
           "got \"ry\", expected only translations (\"x\", \"y\", \"z\") for a clump"},
          "fixed = [\"x\", \"ry\"]"),
      bad("ClumpRotationsFixedByGroup",
          clump_edit("density = 2700", "density = 2700\nfixed = [\"all\"]"),
          {"key 'bodies[0].fixed'", "expected only translations"}, "fixed = [\"all\"]"),
      bad("TerrainWithoutGrid", terrain_edit("grid = \"terrain.asc\"\n", ""),
          {"key 'bodies[0].grid'",
           "missing required key 'grid' for a terrain, expected the path of an ESRI ASCII grid"},
          "[[bodies]]"),
      bad("FreeTerrain",
          terrain_edit("grid = \"terrain.asc\"", "grid = \"terrain.asc\"\nmotion = \"free\"\nmass = 1"),
          {"key 'bodies[0].motion'",
           "got \"free\", expected \"fixed\" for a terrain (the ground does not move)"},
          "motion ="),
      bad("PrescribedTerrain",
          terrain_edit("grid = \"terrain.asc\"",
                       "grid = \"terrain.asc\"\nmotion = \"prescribed\"\n"
                       "velocity_z = { times = [0], values = [1] }"),
          {"key 'bodies[0].motion'", "got \"prescribed\", expected \"fixed\" for a terrain"},
          "motion ="),
      bad("TwoTerrains",
          base() + std::string(kTerrain) +
              replaced(std::string(kTerrain), "name = \"slope\"", "name = \"valley\"") +
              std::string(kLaw),
          {"key 'bodies[1].shape'",
           "got a second terrain, expected at most one per scenario (body \"slope\" is the "
           "terrain"},
          "shape = \"terrain\"\nmaterial = \"soil\"\nposition = [0, 0, -1]\ngrid = \"terrain.asc\"\n\n[[contact"),

      // [[contact_laws]]
      bad("LawMaterialsUnused", law_edit("[\"steel\", \"spruce\"]", "[\"stel\", \"sprce\"]"),
          {"key 'contact_laws[0].materials[0]'",
           "no stem or body uses material \"stel\" or \"sprce\", so this law would never apply; "
           "the materials in use are \"spruce\", \"steel\" (a stem's is its [materials] name, a "
           "body's its 'material'); did you mean \"steel\"?"},
          "materials = ["),
      bad("LawMaterialsUnusedSecondSuggested",
          law_edit("[\"steel\", \"spruce\"]", "[\"rubber\", \"spruse\"]"),
          {"key 'contact_laws[0].materials[1]'", "did you mean \"spruce\"?"}, "materials = ["),
      bad("LawMaterialsUnusedNoSuggestion",
          law_edit("[\"steel\", \"spruce\"]", "[\"granite\", \"granite\"]"),
          {"key 'contact_laws[0].materials'", "no stem or body uses material \"granite\", so",
           "the materials in use are \"spruce\", \"steel\""},
          "materials = ["),
      bad("DuplicateLawPairReversed",
          with_bodies() + "[[contact_laws]]\nmaterials = [\"spruce\", \"steel\"]\nlaw = "
                          "\"hertz\"\neffective_modulus = 1e9\n",
          {"key 'contact_laws[1].materials'",
           "got [\"spruce\", \"steel\"], expected a pair of materials without a law yet: the law "
           "at line " +
               std::to_string(line_of(with_bodies(), "[[contact_laws]]")) +
               " is already between \"spruce\" and \"steel\" (the order does not matter)"},
          "materials = [\"spruce\""),
      bad("DuplicateLawPairSameMaterial",
          law_edit("[\"steel\", \"spruce\"]", "[\"steel\", \"steel\"]") +
              "[[contact_laws]]\nmaterials = [ \"steel\", \"steel\" ]\nlaw = \"linear\"\n",
          {"key 'contact_laws[1].materials'", "without a law yet"}, "[ \"steel\""),
      bad("LinearMissingStiffness", law_edit("stiffness = 1e7\n", ""),
          {"key 'contact_laws[0].stiffness'",
           "missing required key 'stiffness' [N/m], expected a number > 0 (the stiffness) for a "
           "\"linear\" law"},
          "[[contact_laws]]"),
      bad("HertzMissingModulus", law_edit("law = \"linear\"\nstiffness = 1e7", "law = \"hertz\""),
          {"key 'contact_laws[0].effective_modulus'",
           "missing required key 'effective_modulus' [Pa], expected a number > 0"},
          "[[contact_laws]]"),
      bad("HystereticMissingUnloading", law_edit("law = \"linear\"", "law = \"hysteretic\""),
          {"key 'contact_laws[0].unloading_stiffness'",
           "missing required key 'unloading_stiffness' [N/m]"},
          "[[contact_laws]]"),
      bad("HystereticUnloadingEqual",
          law_edit("law = \"linear\"\nstiffness = 1e7",
                   "law = \"hysteretic\"\nstiffness = 1e7\nunloading_stiffness = 1e7"),
          {"key 'contact_laws[0].unloading_stiffness'",
           "got 10000000, expected a number > stiffness (10000000) [N/m]"},
          "unloading_stiffness"),
      bad("HystereticUnloadingLower",
          law_edit("law = \"linear\"\nstiffness = 1e7",
                   "law = \"hysteretic\"\nunloading_stiffness = 5e6\nstiffness = 1e7"),
          {"key 'contact_laws[0].unloading_stiffness'",
           "got 5000000, expected a number > stiffness (10000000) [N/m]"},
          "unloading_stiffness"),

      // [output] probe on a body
      bad("ProbeBodyAndStem",
          with_bodies() + "[output]\nprobe = { body = \"nose\", stem = \"stem\", at = 0.5 }\n",
          {"key 'output.probe.stem'",
           "got both body = \"nose\" and stem = \"stem\", expected only one of them: the probe is "
           "either a body ('body') or a node ('stem' with 'node' or 'at')"},
          "probe"),
      bad("ProbeNodeAndBody",
          with_bodies() + "[output.probe]\nnode = 1\nbody = \"nose\"\n",
          {"key 'output.probe.body'", "got both body = \"nose\" and node = 1"}, "body ="),
      bad("ProbeUnknownBody", with_bodies() + "[output]\nprobe = { body = \"nos\" }\n",
          {"key 'output.probe.body'", "unknown body \"nos\"; did you mean \"nose\"?"}, "probe"),
      bad("ProbeUnknownBodyListsDefined", with_bodies() + "[output]\nprobe = { body = \"xyz\" }\n",
          {"key 'output.probe.body'", "unknown body \"xyz\"; defined: \"rock\", \"ground\", \"nose\""},
          "probe"),
      bad("ProbeBodyWithoutBodies", appended("[output]\nprobe = { body = \"nose\" }\n"),
          {"key 'output.probe.body'", "unknown body \"nose\"; no [[bodies]] are defined"}, "probe"),
      bad("ProbeBodyIsAStem", with_bodies() + "[output]\nprobe = { body = \"stem\" }\n",
          {"key 'output.probe.body'", "unknown body \"stem\""}, "probe"),
      bad("ProbeNeitherBodyNorStem",
          with_bodies() + "[output]\nprobe = { direction = [0, 0, 1] }\n",
          {"key 'output.probe.stem'",
           "missing required key 'stem' (with 'node' or 'at') or 'body'"},
          "probe"),

      // [[anchors]] and [[cables]]
      bad("AnchorPlasticStiffnessNotBelowStiffness",
          anchor_edit("stiffness = 2e5", "stiffness = 2e5\nplastic_stiffness = 2e5"),
          {"key 'anchors[0].plastic_stiffness'",
           "got 200000 N m/rad, expected a plastic_stiffness below stiffness (200000 N m/rad)"},
          "plastic_stiffness"),
      bad("AnchorFailureRotationAtTheYieldRotation",
          anchor_edit("failure_rotation = 0.3", "failure_rotation = 0.1"),
          {"key 'anchors[0].failure_rotation'",
           "got 0.1 rad, expected a failure_rotation above the yield rotation yield_moment / "
           "stiffness = 20000 / 200000 = 0.1 rad"},
          "failure_rotation"),
      bad("AnchorOnASupportedNode", anchor_edit("node = 5", "at = 0"),
          {"key 'anchors[0].at'",
           "node 0 of stem \"stem\" is already held or driven by a [[supports]] or [[motions]] "
           "entry"},
          "at = 0\n"),
      bad("AnchorOnADrivenNode", anchor_edit("node = 5", "node = 10"),
          {"key 'anchors[0].node'", "node 10 of stem \"stem\" is already held or driven"},
          "node = 10"),
      bad("TwoAnchorsOnANode", base() + std::string(kAnchor) + replaced(std::string(kAnchor), "node = 5", "at = 0.25"),
          {"key 'anchors[1].at'", "node 5 of stem \"stem\" already has an anchor"}, "at = 0.25"),
      bad("AnchorNodeOutOfRange", anchor_edit("node = 5", "node = 21"),
          {"key 'anchors[0].node'", "got 21, expected an integer in [-21, 20]"}, "node = 21"),
      bad("CableToANodeAndAFixedPoint",
          cable_edit("stiffness = 1e5", "to_stem = \"stem\"\nto_node = 3\nstiffness = 1e5"),
          {"key 'cables[0].to_stem'",
           "got both to_stem = \"stem\" and anchor_point = [1, 0, 1], expected only one of them"},
          "to_stem"),
      bad("CableWithoutItsOtherEnd", cable_edit("anchor_point = [1, 0, 1]\n", ""),
          {"key 'cables[0].anchor_point'",
           "missing required key 'anchor_point' [m] or 'to_stem' (with 'to_node' or 'to_at')"},
          "[[cables]]"),
      bad("CableToNodeWithoutToStem", cable_edit("anchor_point = [1, 0, 1]", "to_node = 3"),
          {"key 'cables[0].to_stem'",
           "missing required key 'to_stem': 'to_node' needs the stem of the other end"},
          "[[cables]]"),
      bad("CableToNodeOutOfRange",
          cable_edit("anchor_point = [1, 0, 1]", "to_stem = \"stem\"\nto_node = 30"),
          {"key 'cables[0].to_node'", "got 30, expected an integer in [-21, 20]", "use 'to_at'"},
          "to_node"),
      bad("CableToNodeAndToAt",
          cable_edit("anchor_point = [1, 0, 1]", "to_stem = \"stem\"\nto_node = 3\nto_at = 0.5"),
          {"key 'cables[0].to_at'", "got both to_node = 3 and to_at = 0.5",
           "give 'to_node' (a node index) or 'to_at'"},
          "to_at"),
      bad("CableToAnUnknownStem",
          cable_edit("anchor_point = [1, 0, 1]", "to_stem = \"stm\"\nto_node = 3"),
          {"key 'cables[0].to_stem'", "unknown stem \"stm\"; did you mean \"stem\"?"}, "to_stem"),
      bad("CableToItself",
          cable_edit("anchor_point = [1, 0, 1]", "to_stem = \"stem\"\nto_at = 1"),
          {"key 'cables[0].to_at'",
           "got node 20 of stem \"stem\" at both ends, expected two different nodes"},
          "to_at"),
      bad("CableEndsTogether", cable_edit("anchor_point = [1, 0, 1]", "anchor_point = [1, 0, 0]"),
          {"key 'cables[0].anchor_point'", "the cable's ends are both at [1, 0, 0] m",
           "or a 'rest_length' > 0"},
          "anchor_point"),

      // [verdict]
      bad("VerdictWithoutARock", appended("[verdict]\nstop_time = 2\n"),
          {"key 'verdict'", "got a [verdict] table but no rock to judge"}, "[verdict]"),
      bad("VerdictLinePointAndOffset",
          with_bodies() + "[verdict]\nline_point = [0.5, 0]\nline_offset = 1\n",
          {"key 'verdict.line_offset'", "got both line_point = [0.5, 0] and line_offset = 1",
           "expected only one of them"},
          "line_offset"),
      bad("VerdictDomainUpsideDown", with_bodies() + "[verdict]\ndomain = [1, 0, 0, 1]\n",
          {"key 'verdict.domain'",
           "got [1, 0, 0, 1], expected [xmin, xmax, ymin, ymax] with xmin < xmax and ymin < ymax"},
          "domain"),
      // compile_verdict (scenario/verdict_line.cpp): with_bodies()'s ground is level.
      bad("VerdictOnLevelGround", with_bodies() + "[verdict]\nstop_time = 2\n",
          {"key 'verdict.downhill_direction'",
           "missing required key 'downhill_direction': the ground under the stems' centre "
           "(0.5, 0) is level or absent"},
          "[verdict]"),
      bad("VerdictWithoutStemsOrLinePoint",
          std::string(kSimulation) + std::string(kSphere) + std::string(kPlane) +
              "[[contact_laws]]\nmaterials = [\"granite\", \"soil\"]\nlaw = \"linear\"\n"
              "stiffness = 1e7\n\n[verdict]\ndownhill_direction = [1, 0]\n",
          {"key 'verdict.line_point'", "missing required key 'line_point' [m]: the scenario has no stems"},
          "[verdict]"),
      bad("VerdictRockStartsOutsideTheDomain",
          with_bodies() + "[verdict]\ndownhill_direction = [1, 0]\ndomain = [1, 2, -1, 1]\n",
          {"key 'verdict.domain'", "rock \"rock\" starts at (0.5, 0), outside the domain x in [1, 2]"},
          "domain"),

      // Rules that need the compiled model (compile.cpp)
      bad("EndTooFarFromStart",
          replaced(edit("end = [1, 0, 0]", "end = [1.7e308, 0, 0]"), "start = [0, 0, 0]",
                   "start = [-1.7e308, 0, 0]"),
          {"key 'stems[0].end'", "expected an end whose distance from start", "is a finite number"},
          "end ="),
      bad("SegmentLengthTooShort", edit("segments = 20", "segment_length = 1e-300"),
          {"key 'stems[0].segment_length'",
           "got 1e-300 m for a 1 m stem:", "segments, expected at most 10000000"},
          "segment_length"),
      bad("DofDrivenTwice", appended("[[motions]]\nstem = \"stem\"\nnode = 10\ndof = \"z\"\n"
                                     "velocity = { times = [0], values = [1] }\n"),
          {"key 'motions[1].dof'",
           "DOF 'z' of this node is already fixed or driven by another entry"},
          "dof = \"z\"\nvelocity"),
      bad("DofFixedAndDriven", edit("fixed = [\"x\", \"y\", \"z\"]", "fixed = [\"x\"]") +
                                   "[[motions]]\nstem = \"stem\"\nnode = 0\ndof = \"x\"\n"
                                   "velocity = { times = [0], values = [1] }\n",
          {"key 'motions[1].dof'", "DOF 'x' of this node is already fixed"}, "dof = \"x\""),
      bad("TimeStepAboveStabilityLimit", edit("duration = 0.5", "duration = 0.5\ntime_step = 1"),
          {"key 'simulation.time_step'", "got 1 s, above the stability limit"}, "time_step"),
  };
}

class BrokenRule : public ::testing::TestWithParam<BadInput> {};

TEST_P(BrokenRule, ParsesThenCompileReportsFileLineKeyAndValue) {
  const BadInput& c = GetParam();
  ScenarioSpec spec;
  ASSERT_NO_THROW(spec = parse_scenario(c.toml, "bad.toml")) << "the parser checks a rule";
  try {
    compile(spec);
    ADD_FAILURE() << "no InputError for:\n" << c.toml;
  } catch (const InputError& e) {
    expect_error_of_case(e, c);
  }
}

INSTANTIATE_TEST_SUITE_P(Compile, BrokenRule, ::testing::ValuesIn(rule_cases()),
                         [](const ::testing::TestParamInfo<BadInput>& param) {
                           return param.param.name;
                         });

// ---------------------------------------------------------------------------------------------
// Files

class ScenarioFile : public ::testing::Test {
 protected:
  std::string write(const std::string& name, std::string_view text) { return dir_.write(name, text); }
  TempDir dir_;
};

TEST_F(ScenarioFile, ReadsAFile) {
  const std::string path = write("ok.toml", kFull);
  const ScenarioSpec s = parse_scenario_file(path);
  EXPECT_EQ(s.file, path);
  EXPECT_EQ(s.stems.size(), 2U);
  EXPECT_EQ(s.stems[0].where.file, path);
}

TEST_F(ScenarioFile, ErrorsNameThePathAndLine) {
  const std::string path = write("bad.toml", edit("diameter = 0.08", "diameter = -0.08"));
  try {
    parse_scenario_file(path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(),
                StartsWith(path + ":" + std::to_string(line_of(base(), "diameter")) + ":"));
    EXPECT_EQ(e.key(), "stems[0].diameter");
  }
}

TEST_F(ScenarioFile, MissingFileIsAnInputError) {
  const std::string path = dir_.file("nope.toml");
  try {
    parse_scenario_file(path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, path);
    EXPECT_THAT(e.what(), HasSubstr("cannot read scenario file '" + path + "'"));
    EXPECT_THAT(e.what(), HasSubstr("No such file"));
  }
}

TEST_F(ScenarioFile, DirectoryIsAnInputError) {
  try {
    parse_scenario_file(dir_.path().string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("it is a directory"));
  }
  EXPECT_THROW(parse_scenario_file(""), InputError);
}

// ---------------------------------------------------------------------------------------------
// Robustness: whatever the bytes, the reader returns or throws InputError, nothing else (the
// sanitizer build also checks for undefined behaviour).

void parse_or_input_error(std::string_view doc) {
  try {
    parse_scenario(doc, "fuzz.toml");
  } catch (const InputError& e) {
    EXPECT_NE(std::string_view(e.what()), "");
  }
}

TEST(ParseRobustness, EveryPrefixOfAValidFile) {
  for (std::size_t n = 0; n <= kFull.size(); ++n) parse_or_input_error(kFull.substr(0, n));
}

TEST(ParseRobustness, EverySingleCharacterMutation) {
  const std::string doc(kFull.substr(0, kFull.find("[[supports]]")));
  constexpr std::string_view kReplacements("\"'[]{}=.,#\n0-\\\0\xff", 16);
  for (const char c : kReplacements) {
    for (std::size_t i = 0; i < doc.size(); ++i) {
      std::string mutated = doc;
      mutated[i] = c;
      parse_or_input_error(mutated);
    }
  }
}

TEST(ParseRobustness, EveryPrefixOfAScenarioWithBodies) {
  for (std::size_t n = 0; n <= kImpact.size(); ++n) parse_or_input_error(kImpact.substr(0, n));
}

TEST(ParseRobustness, EverySingleCharacterMutationOfBodiesAndLaws) {
  const std::string doc(kImpact);
  constexpr std::string_view kReplacements("\"'[]{}=.,#\n0-\\\0\xff", 16);
  for (const char c : kReplacements) {
    for (std::size_t i = doc.find("[[bodies]]"); i < doc.size(); ++i) {
      std::string mutated = doc;
      mutated[i] = c;
      parse_or_input_error(mutated);
    }
  }
}

TEST(ParseRobustness, DeepNestingIsRejected) {
  const std::vector<std::string> docs = {"[" + repeated("a.", 100000) + "b]\n",
                                         repeated("a.", 100000) + "b = 1\n",
                                         "x = {" + repeated("a.", 100000) + "b = 1}\n",
                                         "x = " + repeated("[", 100000),
                                         "x = " + repeated("{a=", 100000),
                                         "x = [" + repeated("{a.a.a.a.a.a.a.a = [", 1000)};
  for (const std::string& doc : docs) {
    const InputError e = parse_error(doc);
    EXPECT_THAT(e.what(), HasSubstr("nested more than")) << e.what();
  }
  // Dots inside strings and comments do not count.
  const std::string dotted = repeated("a.", 1000);
  const InputError e =
      parse_error("x = \"" + dotted + "\"\n# " + dotted + "\ny = '''" + repeated(".\n", 1000) +
                  "'''\nz = \"\"\"" + dotted + "\"\"\"\"\n");
  EXPECT_THAT(e.what(), HasSubstr("unknown key 'x'"));
}

TEST(ParseRobustness, HugeAndOddValues) {
  parse_or_input_error(edit("segments = 20", "segment_length = 1e-300"));
  parse_or_input_error(replaced(edit("end = [1, 0, 0]", "end = [1.7e308, 0, 0]"),
                                "start = [0, 0, 0]", "start = [-1.7e308, 0, 0]"));
  parse_or_input_error(
      edit("end = [1, 0, 0]", "direction = [1e300, 1e300, 1e300]\nlength = 1e300"));
  parse_or_input_error(edit("node = 0", "node = -9223372036854775808"));
  parse_or_input_error(edit("node = 0", "node = 9223372036854775807"));
  parse_or_input_error(edit("name = \"stem\"", "name = \"" + std::string(100000, 's') + "\""));
  parse_or_input_error(edit("[[supports]]\nstem = \"stem\"",
                            "[[supports]]\nstem = \"" + std::string(100000, 's') + "\""));
  parse_or_input_error(edit("diameter = 0.08", "\"" + std::string(100000, 'd') + "\" = 1"));
  parse_or_input_error(
      edit("fixed = [\"x\", \"y\", \"z\"]", "fixed = [\"x\", \"\\u0000\\n\\t\u00e9\"]"));
  // A node index must fit in an int (whether the stem has that node is compile()'s).
  const InputError e = parse_error(
      replaced(edit("segments = 20", "segment_length = 1e-300"), "node = 0", "node = 2147483648"));
  EXPECT_THAT(e.what(), HasSubstr("[-2147483648, 2147483647]"));
}

}  // namespace
}  // namespace stemdem
