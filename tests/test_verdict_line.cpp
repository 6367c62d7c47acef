// Tests of where a verdict is judged (scenario/verdict_line.hpp): the downhill direction of a
// plane (its normal's lean) and of a terrain (the least-squares plane of its grid, exact for a
// grid of a plane), the line through the stems' most downhill point (a node's position plus its
// radius), the offset, the given line and direction, the domain of the terrain's extent and of
// [verdict] domain, and when there is no verdict.
#include "scenario/verdict_line.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "scenario/compile.hpp"
#include "scenario/parse.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

// Two stems and a free sphere; `ground` and `verdict` are appended.
std::string scene(const std::string& ground, const std::string& verdict = "") {
  return R"([simulation]
duration = 0.01
[materials.spruce]
youngs_modulus = 13e9
density = 900
modulus_of_rupture = 50e6
elastic_limit = 30e6
[[stems]]
name = "upper"
material = "spruce"
start = [-1, -2, 3]
end = [-1, 2, 3]
diameter = 0.4
segments = 4
[[stems]]
name = "lower"
material = "spruce"
start = [1, -2, 3]
end = [2, 2, 3]
base_diameter = 0.4
top_diameter = 0.2
segments = 4
[[bodies]]
name = "rock"
shape = "sphere"
material = "granite"
motion = "free"
position = [-5, 0, 6]
radius = 0.3
density = 2650
)" + ground + verdict;
}

std::string plane(const std::string& normal, const std::string& name = "slope", double z = 0.0) {
  return "[[bodies]]\nname = \"" + name + "\"\nshape = \"plane\"\nmaterial = \"soil\"\nposition = [0, 0, " +
         std::to_string(z) + "]\nnormal = " + normal + "\n";
}

std::optional<VerdictRules> rules_of(const std::string& doc) {
  return compile(parse_scenario(doc, "v.toml")).verdict;
}

TEST(VerdictLine, APlaneFallsTheWayItsNormalLeans) {
  const auto r = rules_of(scene(plane("[0.3, 0.4, 0.8660254]")));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->downhill.x(), 0.6, 1e-15);
  EXPECT_NEAR(r->downhill.y(), 0.8, 1e-15);
  EXPECT_EQ(r->downhill_from, "plane \"slope\"");
  EXPECT_EQ(r->stop_speed, 0.5);
  EXPECT_EQ(r->stop_time, 1.0);
  EXPECT_FALSE(r->bounded());
}

TEST(VerdictLine, TheLineRunsThroughTheMostDownhillNodeAndItsRadius) {
  // Downhill +x: stem "lower" reaches furthest at its last node (2, 2) of radius 0.1 (its top),
  // x = 2.1; its node 3, at x = 1.75 with radius 0.125, reaches 1.875 only.
  const auto r = rules_of(scene(plane("[0.5, 0, 0.8660254]")));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->line_point.x(), 2.1, 1e-15);
  EXPECT_NEAR(r->line_point.y(), 2.0, 1e-15);
  EXPECT_EQ(r->line_from, "stem \"lower\" node 4");
  EXPECT_NEAR(r->downhill_distance(2.1, -7.0), 0.0, 1e-15);
  // Downhill -x: the upper stem's nodes reach x = -1 - 0.2: the line is at -1.2 (its first node).
  const auto back = rules_of(scene(plane("[-0.5, 0, 0.8660254]")));
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->line_point.x(), -1.2, 1e-15);
  EXPECT_EQ(back->line_from, "stem \"upper\" node 0");
}

TEST(VerdictLine, AnOffsetMovesTheLineDownhill) {
  const auto r = rules_of(scene(plane("[0.5, 0, 0.8660254]"), "[verdict]\nline_offset = -0.6\n"));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->line_point.x(), 1.5, 1e-15);
  EXPECT_EQ(r->line_from, "stem \"lower\" node 4, moved -0.6 m downhill");
}

TEST(VerdictLine, AGivenDirectionAndPointAreUsedNormalised) {
  const auto r = rules_of(scene(plane("[0.5, 0, 0.8660254]"),
                                "[verdict]\ndownhill_direction = [0, -2]\nline_point = [3, -4]\n"
                                "stop_speed = 0.25\nstop_time = 3\n"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->downhill, Vec2(0, -1));
  EXPECT_EQ(r->line_point, Vec2(3, -4));
  EXPECT_EQ(r->downhill_from, "[verdict] downhill_direction");
  EXPECT_EQ(r->line_from, "[verdict] line_point");
  EXPECT_EQ(r->stop_speed, 0.25);
  EXPECT_EQ(r->stop_time, 3.0);
}

TEST(VerdictLine, TheHighestGroundUnderTheStemsGivesTheDirection) {
  // A level floor at z = 0 and a slope falling towards -y through z = 1 at the origin: under the
  // stems' centre (about (0.375, 0)) the slope is higher.
  const auto r = rules_of(scene(plane("[0, 0, 1]", "floor") + plane("[0, -0.5, 0.8660254]", "slope", 1.0)));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->downhill, Vec2(0, -1));
  // The floor above the slope there: level, no verdict by default.
  EXPECT_FALSE(rules_of(scene(plane("[0, 0, 1]", "floor", 5.0) + plane("[0, -0.5, 0.8660254]", "slope", 1.0))));
}

TEST(VerdictLine, NoVerdictWithoutARockOrWithoutStemsOrOnLevelGround) {
  std::string no_rock = scene(plane("[0.5, 0, 0.8660254]"));
  no_rock.replace(no_rock.find("motion = \"free\""), 15, "motion = \"fixed\"");
  no_rock = test::replaced(no_rock, "density = 2650\n", "");
  EXPECT_FALSE(rules_of(no_rock));
  EXPECT_FALSE(rules_of(scene(plane("[0, 0, 1]"))));
  const std::string rock_alone = R"([simulation]
duration = 0.01
[[bodies]]
name = "rock"
shape = "sphere"
material = "granite"
motion = "free"
position = [-5, 0, 6]
radius = 0.3
density = 2650
)" + plane("[0.5, 0, 0.8660254]");
  EXPECT_FALSE(rules_of(rock_alone));
  // Without stems, a given line judges it.
  const auto given = rules_of(rock_alone + "[verdict]\nline_point = [4, 0]\n");
  ASSERT_TRUE(given);
  EXPECT_EQ(given->line_point, Vec2(4, 0));
  EXPECT_NEAR(given->downhill.x(), 1.0, 1e-15);
}

TEST(VerdictLine, TheFittedGradientOfAGridOfAPlaneIsItsSlope) {
  HeightGrid g;
  g.columns = 5;
  g.rows = 4;
  g.x0 = 1000.0;
  g.y0 = -200.0;
  g.spacing = 2.0;
  for (int j = 0; j < g.rows; ++j)
    for (int i = 0; i < g.columns; ++i) {
      const double x = g.x0 + i * g.spacing, y = g.y0 + j * g.spacing;
      g.height.push_back(700.0 - 0.5 * x + 0.25 * y);
    }
  const Vec2 exact = fitted_gradient(g);
  EXPECT_NEAR(exact.x(), -0.5, 1e-12);
  EXPECT_NEAR(exact.y(), 0.25, 1e-12);
  // Holes change nothing on a plane; bumps of zero mean in x and y neither (+h at (1, 1) and
  // (3, 2), -h at (3, 1) and (1, 2): a twist, which a plane does not see).
  g.height[0] = std::numeric_limits<double>::quiet_NaN();
  const Vec2 holed = fitted_gradient(g);
  EXPECT_NEAR(holed.x(), -0.5, 1e-12);
  EXPECT_NEAR(holed.y(), 0.25, 1e-12);
  g.height[0] = 700.0 - 0.5 * g.x0 + 0.25 * g.y0;
  const double h = 0.3;
  g.height[1 * 5 + 1] += h;
  g.height[2 * 5 + 3] += h;
  g.height[1 * 5 + 3] -= h;
  g.height[2 * 5 + 1] -= h;
  const Vec2 twisted = fitted_gradient(g);
  EXPECT_NEAR(twisted.x(), -0.5, 1e-12);
  EXPECT_NEAR(twisted.y(), 0.25, 1e-12);
}

TEST(VerdictLine, ATerrainGivesItsFittedSlopeAndItsExtentAsTheDomain) {
  const test::TempDir dir;
  // A plane z = 20 - 0.5 x (falling towards +x) on a 11 x 6 grid of 1 m from (-5, -2.5).
  std::string asc = "ncols 11\nnrows 6\nxllcenter -5\nyllcenter -2.5\ncellsize 1\n";
  for (int j = 5; j >= 0; --j) {  // rows from north to south
    for (int i = 0; i <= 10; ++i) asc += std::to_string(20.0 - 0.5 * (-5.0 + i)) + " ";
    asc += "\n";
  }
  dir.write("dem.asc", asc);
  const std::string ground =
      "[[bodies]]\nname = \"ground\"\nshape = \"terrain\"\nmaterial = \"soil\"\n"
      "position = [0, 0, 0]\ngrid = \"dem.asc\"\n";
  std::string doc = scene(ground);
  doc = test::replaced(doc, "position = [-5, 0, 6]", "position = [-4, 0, 30]");
  for (const char* z : {"3]", "3]", "3]", "3]"}) doc = test::replaced(doc, std::string(", ") + z, ", 25]");
  const auto r = compile(parse_scenario_file(dir.write("t.toml", doc))).verdict;
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->downhill.x(), 1.0, 1e-12);
  EXPECT_NEAR(r->downhill.y(), 0.0, 1e-12);
  EXPECT_EQ(r->downhill_from, "terrain \"ground\" (the least-squares plane of its grid)");
  EXPECT_EQ(r->x_min, -5.0);
  EXPECT_EQ(r->x_max, 5.0);
  EXPECT_EQ(r->y_min, -2.5);
  EXPECT_EQ(r->y_max, 2.5);
  // A given domain cuts it.
  const auto cut = compile(parse_scenario_file(
                               dir.write("c.toml", doc + "[verdict]\ndomain = [-4.5, 100, -1, 1]\n")))
                       .verdict;
  ASSERT_TRUE(cut);
  EXPECT_EQ(cut->x_min, -4.5);
  EXPECT_EQ(cut->x_max, 5.0);
  EXPECT_EQ(cut->y_min, -1.0);
  EXPECT_EQ(cut->y_max, 1.0);
  // One that misses the grid is refused.
  const InputError e = test::error_of([&] {
    compile(parse_scenario_file(dir.write("m.toml", doc + "[verdict]\ndomain = [6, 8, -1, 1]\n")));
  });
  EXPECT_NE(std::string(e.what()).find("expected a box that overlaps the terrain's extent x in [-5, 5]"),
            std::string::npos)
      << e.what();
}

}  // namespace
}  // namespace stemdem
