// The StepProfile of a step (physics/step_profile.hpp): what it counts, that timing a step
// changes nothing in it, the table, and that the stage names are the names of the stage
// functions and of the list in step.hpp.
#include "physics/step_profile.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/checkpoint.hpp"
#include "physics/step.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

using ::testing::HasSubstr;

CompiledScenario example(const char* name) {
  return compile(parse_scenario_file(test::example_path(name).string()));
}

// The lines of `text` split into words.
std::vector<std::vector<std::string>> words_of_lines(const std::string& text) {
  std::vector<std::vector<std::string>> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    lines.emplace_back();
    for (std::string w; words >> w;) lines.back().push_back(w);
  }
  return lines;
}

std::string source(const std::string& path) {
  std::ifstream in(std::string(STEMDEM_SOURCE_DIR) + "/" + path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(StepProfile, CountsEveryStageOfEveryStep) {
  const CompiledScenario sc = example("drop_weight_impact.toml");  // contacts, bodies, supports
  State s = sc.initial_state;
  StepProfile p;
  const int steps = 300;
  for (int k = 0; k < steps; ++k) step(sc.model, s, &p);
  EXPECT_EQ(p.step.calls, steps);
  double in_stages = 0.0;
  for (int k = 0; k < kStageCount; ++k) {
    const Stage stage = static_cast<Stage>(k);
    const bool twice = stage == Stage::kick || stage == Stage::kick_bodies;
    EXPECT_EQ(p[stage].calls, (twice ? 2 : 1) * steps) << kStageNames[static_cast<std::size_t>(k)];
    EXPECT_GE(p[stage].seconds, 0.0);
    in_stages += p[stage].seconds;
  }
  EXPECT_GT(p.step.seconds, 0.0);
  EXPECT_LE(in_stages, p.step.seconds);
}

TEST(StepProfile, ContactStagesRunOnlyWithContactLaws) {
  const CompiledScenario sc = example("three_point_bending.toml");  // supports, no bodies
  ASSERT_TRUE(sc.model.contact_laws.empty());
  State s = sc.initial_state;
  StepProfile p;
  for (int k = 0; k < 50; ++k) step(sc.model, s, &p);
  for (const Stage stage : {Stage::broad_phase, Stage::narrow_phase, Stage::planes, Stage::release})
    EXPECT_EQ(p[stage].calls, 0) << kStageNames[static_cast<std::size_t>(stage)];
  EXPECT_EQ(p[Stage::bonds].calls, 50);
}

TEST(StepProfile, ATimedStepIsTheSameStepBitForBit) {
  for (const char* name : {"drop_weight_impact.toml", "three_point_bending.toml"}) {
    SCOPED_TRACE(name);
    const CompiledScenario sc = example(name);
    State timed = sc.initial_state, untimed = sc.initial_state;
    StepProfile p;
    for (int k = 0; k < 2000; ++k) {
      step(sc.model, timed, &p);
      step(sc.model, untimed);
    }
    EXPECT_TRUE(state_bytes(timed) == state_bytes(untimed));
  }
}

TEST(StepProfile, TableHasAStagePerLineWithItsShareOfTheStep) {
  StepProfile p;
  p.step = {2.0, 4};
  p[Stage::bonds] = {1.5, 4};
  p[Stage::kick] = {0.25, 8};
  const std::string table = format_profile(p);
  EXPECT_THAT(table, HasSubstr("% of step"));
  // name -> seconds, % of step, us per call
  std::map<std::string, std::vector<std::string>> rows;
  for (const std::vector<std::string>& words : words_of_lines(table))
    if (!words.empty()) rows[words.front()] = std::vector<std::string>(words.begin() + 1, words.end());
  ASSERT_TRUE(rows.count("stage")) << table;
  // bonds: 1.5 s of 2 s is 75 %, 1.5 s / 4 calls = 375000 us; kick 12.5 %, 31250 us per call.
  EXPECT_EQ(rows["bonds"], (std::vector<std::string>{"1.500000", "75.0", "375000.000"})) << table;
  EXPECT_EQ(rows["kick"], (std::vector<std::string>{"0.250000", "12.5", "31250.000"})) << table;
  EXPECT_EQ(rows["step"], (std::vector<std::string>{"2.000000", "100.0", "500000.000"})) << table;
  EXPECT_THAT(table, HasSubstr("(between stages)"));
  EXPECT_FALSE(rows.count("drift")) << "a stage that did not run";
}

TEST(StepProfile, StageNamesAreTheFunctionsAndTheListOfStepHpp) {
  const std::string header = source("src/physics/step.hpp");
  const std::string functions = source("src/physics/step.cpp") + source("src/physics/contact.hpp");
  // The list: the comment lines "//   name   what it does" before the first #include.
  std::set<std::string> listed;
  for (const std::vector<std::string>& words :
       words_of_lines(header.substr(0, header.find("#include"))))
    if (words.size() >= 2 && words[0] == "//") listed.insert(words[1]);
  for (const std::string_view name : kStageNames) {
    const std::string n(name);
    EXPECT_TRUE(listed.count(n)) << n << " is not in the stage list of step.hpp";
    EXPECT_NE(functions.find("\nvoid " + n + "("), std::string::npos)
        << n << " is not a function of step.cpp or contact.hpp";
  }
}

}  // namespace
}  // namespace stemdem
