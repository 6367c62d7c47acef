// Tests of the scenario writer (scenario/write.hpp): every example file, read, written and read
// again, gives the same text the second time and compiles to the same model (same step count,
// time step, masses, strengths, bodies and contact laws).
#include "scenario/write.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "scenario/compile.hpp"
#include "scenario/parse.hpp"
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
                                           "single_bond_cyclic.toml", "three_point_bending.toml"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           return std::filesystem::path(p.param).stem().string();
                         });

}  // namespace
}  // namespace stemdem
