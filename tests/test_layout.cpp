// Tests of scenario/layout: the [[structures]] generator against the closed-form geometry of a
// log on a plane slope (and on a terrain grid of that plane), the resting of logs on a bumpy
// grid, and its input errors.
#include "scenario/layout.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "physics/contact_geometry.hpp"
#include "scenario/compile.hpp"
#include "scenario/keys.hpp"
#include "scenario/parse.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

using test::error_of;
using test::line_of;

const double kTheta = 30.0 * std::numbers::pi / 180.0;  // the slope, falling to +x

// A plane slope through the origin, normal (sin 30, 0, cos 30); GROUND and STRUCTURE replaced.
std::string scenario(const std::string& structure, const std::string& ground = "") {
  const std::string plane = R"(
[[bodies]]
name = "ground"
shape = "plane"
material = "soil"
position = [0, 0, 0]
normal = [0.5, 0, 0.86602540378443865]
)";
  return R"([simulation]
duration = 0.01

[materials.wood]
youngs_modulus = 10e9
density = 800
modulus_of_rupture = 50e6
elastic_limit_ratio = 0.6
)" + (ground.empty() ? plane : ground) +
         "\n[[structures]]\n" + structure;
}

const std::string kFence = R"(name = "fence"
kind = "felled_logs"
material = "wood"
log_count = 2
log_length = 6.0
diameter = 0.3
segment_length = 0.5
position = [1.0, 0.0]
spacing = 2.0
stump_diameter = 0.2
stump_height = 1.0
anchor = { stiffness = 1e6, yield_moment = 2e4, failure_rotation = 0.05 }
)";

const StemSpec& stem_named(const ScenarioSpec& s, const std::string& name) {
  for (const StemSpec& st : s.stems)
    if (st.name == name) return st;
  throw std::logic_error("no stem " + name);
}

void expect_near(const Vec3& a, const Vec3& b, double tol) {
  EXPECT_NEAR((a - b).norm(), 0.0, tol) << a.transpose() << " vs " << b.transpose();
}

TEST(Layout, LogsAcrossAPlaneSlopeLieOnItAndStumpsTouchThemDownhill) {
  const ScenarioSpec s = expand_structures(parse_scenario(scenario(kFence), "fence.toml"));
  ASSERT_EQ(s.stems.size(), 6u);  // per log: the log, its two stumps
  ASSERT_EQ(s.anchors.size(), 4u);
  const double r = 0.15, rs = 0.1;
  auto plane_z = [](double x) { return -x * std::tan(kTheta); };
  for (int i = 0; i < 2; ++i) {
    const double x = 1.0 - 2.0 * i;  // up the slope by the spacing
    const StemSpec& log = stem_named(s, fmt::format("fence_log{}", i + 1));
    // Along the contour (+y, z x downhill), level, each node's sphere touching the plane:
    // centre r / cos(theta) above it.
    expect_near(log.start, Vec3(x, -3.0, plane_z(x) + r / std::cos(kTheta)), 1e-12);
    expect_near(*log.end, Vec3(x, 3.0, plane_z(x) + r / std::cos(kTheta)), 1e-12);
    EXPECT_EQ(*log.segments, 12);
    EXPECT_DOUBLE_EQ(*log.diameter, 0.3);
    for (int j = 0; j < 2; ++j) {
      // At -1.5 and +1.5 m along the log, r + r_s downhill of its axis, vertical from the
      // ground: base node resting on it, top 1 m above it.
      const StemSpec& stump = stem_named(s, fmt::format("fence_stump{}_{}", i + 1, j + 1));
      const double xs = x + r + rs, y = j == 0 ? -1.5 : 1.5;
      expect_near(stump.start, Vec3(xs, y, plane_z(xs) + rs / std::cos(kTheta)), 1e-12);
      expect_near(*stump.end, Vec3(xs, y, plane_z(xs) + 1.0), 1e-12);
      EXPECT_DOUBLE_EQ(*stump.diameter, 0.2);
      const AnchorSpec& a = s.anchors[static_cast<std::size_t>(2 * i + j)];
      EXPECT_EQ(a.node.stem, stump.name);
      EXPECT_EQ(*a.node.node, 0);
      EXPECT_DOUBLE_EQ(a.stiffness, 1e6);
    }
  }
  // The compiled model: each stump's axis is r + r_s from the log's axis (the capsules touch),
  // and no node of a log overlaps the plane.
  const CompiledScenario c = compile(parse_scenario(scenario(kFence), "fence.toml"));
  const Model& m = c.model;
  const Vec3 n(0.5, 0.0, std::cos(kTheta));
  for (const StemInfo& st : m.stems) {
    if (st.name.find("_log") == std::string::npos) continue;
    for (int k = 0; k < st.node_count; ++k) {
      const NodeIndex node = st.first_node + k;
      EXPECT_NEAR(m.node_initial_position[node].dot(n), m.node_radius[node], 1e-12);
    }
  }
  const StemInfo& log = m.stems[0];
  const StemInfo& stump = m.stems[1];
  double nearest = 1e9;
  for (int k = 0; k < log.bond_count; ++k) {
    const BondParams& b = m.bonds[static_cast<std::size_t>(log.first_bond + k)];
    const BondParams& t = m.bonds[static_cast<std::size_t>(stump.first_bond)];
    const Vec3 p = m.node_initial_position[b.node_i], q = m.node_initial_position[b.node_j];
    const Vec3 u = m.node_initial_position[t.node_i], v = m.node_initial_position[t.node_j];
    const SegmentPair st = closest_between_segments(p, q, u, v);
    nearest = std::min(nearest, ((p + st.s * (q - p)) - (u + st.t * (v - u))).norm() - b.radius - t.radius);
  }
  EXPECT_NEAR(nearest, 0.0, 1e-12);
}

TEST(Layout, ALogAtAnAngleToTheContourFollowsThePlaneAlongItsAxis) {
  const std::string fence = test::replaced(test::replaced(kFence, "log_count = 2", "log_count = 1"),
                                          "spacing = 2.0", "angle = 20.0");
  const ScenarioSpec s = expand_structures(parse_scenario(scenario(fence), "fence.toml"));
  const StemSpec& log = stem_named(s, "fence_log1");
  const double alpha = 20.0 * std::numbers::pi / 180.0, r = 0.15;
  const Vec3 a(std::sin(alpha), std::cos(alpha), 0.0);  // cos(alpha) contour + sin(alpha) downhill
  // The ground falls by tan(theta) per m of x: along the axis by b = -tan(theta) sin(alpha).
  const double b = -std::tan(kTheta) * std::sin(alpha);
  const double half = 3.0 / std::sqrt(1.0 + b * b);  // horizontal half-length
  auto on_ground = [&](double u) {
    const Vec3 p = Vec3(1.0, 0.0, 0.0) + u * a;
    return Vec3(p.x(), p.y(), -p.x() * std::tan(kTheta) + r / std::cos(kTheta));
  };
  expect_near(log.start, on_ground(-half), 1e-9);
  expect_near(*log.end, on_ground(half), 1e-9);
  EXPECT_NEAR((*log.end - log.start).norm(), 6.0, 1e-9);
}

TEST(Layout, ATerrainGridOfThePlaneGivesThePlanesLayout) {
  test::TempDir dir;
  std::string grid = "ncols 21\nnrows 11\nxllcorner -10\nyllcorner -5\ncellsize 1\nNODATA_value -9999\n";
  // An ESRI grid's values are at its cells' centres: vertex i at x = -10 + 0.5 + i.
  for (int j = 10; j >= 0; --j) {
    for (int i = 0; i <= 20; ++i) grid += fmt::format("{:.17g} ", -(-9.5 + i) * std::tan(kTheta));
    grid += "\n";
  }
  dir.write("slope.asc", grid);
  const std::string terrain = fmt::format(R"(
[[bodies]]
name = "ground"
shape = "terrain"
material = "soil"
grid = "{}"
position = [0, 0, 0]
)", dir.file("slope.asc"));
  const ScenarioSpec on_plane = expand_structures(parse_scenario(scenario(kFence), "fence.toml"));
  const ScenarioSpec on_grid = expand_structures(parse_scenario(scenario(kFence, terrain), "fence.toml"));
  ASSERT_EQ(on_grid.stems.size(), on_plane.stems.size());
  for (std::size_t k = 0; k < on_plane.stems.size(); ++k) {
    EXPECT_EQ(on_grid.stems[k].name, on_plane.stems[k].name);
    expect_near(on_grid.stems[k].start, on_plane.stems[k].start, 1e-9);
    expect_near(*on_grid.stems[k].end, *on_plane.stems[k].end, 1e-9);
  }
}

// The example's logs on the bumpy grid: every node's sphere clear of every triangle, at least
// one node of each log touching (within the bisection's round-off), rigid stumps fixed cylinders.
TEST(Layout, LogsOnABumpyTerrainRestOnItWithoutOverlap) {
  const std::string path = std::string(STEMDEM_SOURCE_DIR) + "/examples/rockfall/felled_logs_settling.toml";
  ScenarioSpec input = parse_scenario_file(path);
  input.structures[0].stump_kind = StumpKind::Rigid;
  input.structures[0].anchor.reset();
  const CompiledScenario c = compile(input);
  const Model& m = c.model;
  ASSERT_EQ(m.terrains.size(), 1u);
  const HeightGrid& g = m.terrains[0];
  int cylinders = 0;
  for (const BodyParams& b : m.bodies) cylinders += b.shape == BodyShape::Cylinder;
  EXPECT_EQ(cylinders, 6);
  ASSERT_EQ(m.stems.size(), 3u);
  for (const StemInfo& st : m.stems) {
    double closest = 1e9;
    for (int k = 0; k < st.node_count; ++k) {
      const NodeIndex n = st.first_node + k;
      const Vec3 x = m.node_initial_position[n];
      double distance = 1e9;
      for (std::int32_t t = 0; t < g.triangle_count(); ++t) {
        Vec3 a, b, cc;
        if (triangle_corners(g, t, a, b, cc)) distance = std::min(distance, (x - closest_on_triangle(x, a, b, cc).point).norm());
      }
      EXPECT_GE(distance - m.node_radius[n], -1e-12) << st.name << " node " << k;
      closest = std::min(closest, distance - m.node_radius[n]);
    }
    EXPECT_LT(closest, 1e-9) << st.name << " touches the ground";
  }
}

// Found by the fuzz test: the example's terrain (its logs laid out along a given 'downhill')
// moved to z = 2^63 m, where a rise of the resting
// height rounds to nothing (a double is 2048 m apart there), looped forever. Now the resting
// ends, and the layout is refused at a key (there the stumps cannot be placed under the logs).
TEST(Layout, LogsOnATerrainFarFromTheOriginAreLaidOut) {
  const std::string path = std::string(STEMDEM_SOURCE_DIR) + "/examples/rockfall/felled_logs_stop.toml";
  ScenarioSpec input = parse_scenario_file(path);
  const double far = 9223372036854775807.0;  // [m] 2^63
  for (BodySpec& b : input.bodies)
    if (b.shape == BodyShapeSpec::Terrain) b.position.z() = far;
  const InputError e = test::error_of([&] { (void)expand_structures(input); });
  EXPECT_EQ(e.key().rfind("structures[0].", 0), 0u) << e.what();
}

// attachment = "pin": each log end tied by a bilateral link to the nearest node (in height) of
// its nearest stump, at their initial distance; "cable" the same, tension only.
TEST(Layout, PinnedLogEndsAreLinkedToTheirNearestStump) {
  for (const char* how : {"pin", "cable"}) {
    const std::string fence = kFence + fmt::format("attachment = \"{}\"\nattachment_stiffness = 1e6\n"
                                                   "attachment_breaking_force = 5e4\n", how);
    const CompiledScenario c = compile(parse_scenario(scenario(fence), "fence.toml"));
    const Model& m = c.model;
    ASSERT_EQ(m.cables.size(), 4u) << how;
    for (std::size_t k = 0; k < m.cables.size(); ++k) {
      const CableParams& p = m.cables[k];
      EXPECT_EQ(p.bilateral, std::string(how) == "pin");
      EXPECT_DOUBLE_EQ(p.stiffness, 1e6);
      EXPECT_DOUBLE_EQ(p.breaking_force, 5e4);
      // Log i's end (k even: its start at y = -3, odd: its end at y = +3) and the stump at
      // y = -+1.5 of that log, its node nearest the end's height.
      const StemInfo& log = m.stems[static_cast<std::size_t>(3 * (k / 2))];
      const StemInfo& stump = m.stems[static_cast<std::size_t>(3 * (k / 2) + 1 + k % 2)];
      const NodeIndex end = log.first_node + (k % 2 == 0 ? 0 : log.node_count - 1);
      EXPECT_EQ(p.node, end);
      NodeIndex nearest = stump.first_node;
      for (int j = 0; j < stump.node_count; ++j)
        if (std::abs(m.node_initial_position[stump.first_node + j].z() - m.node_initial_position[end].z()) <
            std::abs(m.node_initial_position[nearest].z() - m.node_initial_position[end].z()))
          nearest = stump.first_node + j;
      EXPECT_EQ(p.to_node, nearest) << how << " " << k;
      EXPECT_DOUBLE_EQ(p.rest_length, (m.node_initial_position[nearest] - m.node_initial_position[end]).norm());
    }
  }
}

TEST(Layout, StructureKeysAreDocumented) {
  const std::string doc = test::read_text(std::string(STEMDEM_SOURCE_DIR) + "/docs/scenario.md");
  const auto begin = doc.find("\n## `[[structures]]`\n");
  ASSERT_NE(begin, std::string::npos);
  const std::string section = doc.substr(begin, doc.find("\n## ", begin + 5) - begin);
  for (const auto& row : kStructureKeys)
    EXPECT_NE(section.find(fmt::format("| `{}` |", row.name)), std::string::npos) << row.name;
  for (const char* key : {"name", "kind", "material", "ground", "position", "downhill", "stump_offsets",
                          "stump_kind", "stump_material", "anchor", "attachment"})
    EXPECT_NE(section.find(fmt::format("| `{}` |", key)), std::string::npos) << key;
  for (const char* key : {"settling_time", "settling_damping"})
    EXPECT_NE(doc.find(fmt::format("| `{}` |", key)), std::string::npos) << key;
}

struct BadStructure {
  std::string name, from, to;
  std::vector<std::string> expected;
  std::string marker;  // the line the error points at ("" : the [[structures]] table)
};

class LayoutErrors : public testing::TestWithParam<BadStructure> {};

TEST_P(LayoutErrors, NameTheKeyTheValueAndWhatWasExpected) {
  const BadStructure& c = GetParam();
  const std::string text = scenario(test::replaced(kFence, c.from, c.to));
  const InputError e = error_of([&] { compile(parse_scenario(text, "fence.toml")); }, text);
  for (const std::string& part : c.expected) EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  EXPECT_EQ(e.where().file, "fence.toml");
  EXPECT_EQ(e.where().line, line_of(text, c.marker.empty() ? "[[structures]]" : c.marker)) << e.what();
}

INSTANTIATE_TEST_SUITE_P(
    Layout, LayoutErrors,
    testing::Values(
        BadStructure{"kind", "kind = \"felled_logs\"", "kind = \"felled_log\"",
                     {"structures[0].kind", "\"felled_log\"", "felled_logs"}, "kind = \"felled_log\""},
        BadStructure{"material", "material = \"wood\"", "material = \"wod\"",
                     {"structures[0].material", "unknown material \"wod\"", "did you mean \"wood\""}, "material = \"wod\""},
        BadStructure{"spacing_missing", "spacing = 2.0\n", "",
                     {"structures[0].spacing", "missing required key 'spacing'", "2 logs"}, ""},
        BadStructure{"spacing_small", "spacing = 2.0", "spacing = 0.5",
                     {"structures[0].spacing", "got 0.5 m", "expected more than", "0.5 m"}, "spacing = 0.5"},
        BadStructure{"offset_beyond", "stump_diameter", "stump_offsets = [-1.0, 3.5]\nstump_diameter",
                     {"structures[0].stump_offsets", "got 3.5 m at [1]", "+-3 m"}, "stump_offsets"},
        BadStructure{"anchor_rigid", "stump_height = 1.0", "stump_height = 1.0\nstump_kind = \"rigid\"",
                     {"structures[0].anchor", "rigid stumps", "expected no 'anchor'"}, "anchor ="},
        BadStructure{"stump_low", "stump_height = 1.0", "stump_height = 0.05",
                     {"structures[0].stump_height", "got 0.05 m", "below the log's axis"}, "stump_height = 0.05"},
        BadStructure{"cable_keys_without_cable", "stump_height = 1.0", "stump_height = 1.0\nattachment_stiffness = 1e5",
                     {"structures[0].attachment_stiffness", "attachment = \"none\""}, "attachment_stiffness"},
        BadStructure{"angle", "spacing = 2.0", "spacing = 2.0\nangle = 90",
                     {"structures[0].angle", "got 90", "(-90, 90)"}, "angle = 90"},
        BadStructure{"position", "position = [1.0, 0.0]", "position = [1.0, 0.0, 0.0]",
                     {"structures[0].position", "expected an array of 2 numbers"}, "position = [1.0, 0.0, 0.0]"},
        BadStructure{"unknown_key", "spacing = 2.0", "spacing = 2.0\nspaceing = 2.0",
                     {"spaceing", "spacing"}, "spaceing"}),
    [](const testing::TestParamInfo<BadStructure>& p) { return p.param.name; });

}  // namespace
}  // namespace stemdem
