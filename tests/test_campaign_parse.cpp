// Campaign files (campaign/parse.cpp): what is read, and each kind of mistake refused with the
// file, line and key (data-driven cases).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "campaign/parse.hpp"
#include "test_support.hpp"

namespace {

using ::testing::HasSubstr;
using namespace stemdem;
using stemdem::test::replaced;

const char* kGrid = R"([campaign]
scenario = "../base.toml"
method = "grid"
outputs = ["failure", "peak_load"]

[set]
"simulation.duration" = 0.5
"stems.log.material" = "oak"

[[inputs]]
path = "bodies.weight.drop_height"
distribution = "uniform"
min = 0.2
max = 1.0
levels = 5

[[inputs]]
name = "kind"
path = "stems.log.taper"
distribution = "choice"
choices = ["none", "linear", 3]
)";

TEST(ParseCampaign, ReadsAGridWithItsSamplesTheProductOfTheLevels) {
  const CampaignSpec c = parse_campaign(kGrid, "studies/grid.toml");
  EXPECT_EQ(c.name, "grid") << "the file's stem";
  EXPECT_EQ(c.scenario, "base.toml") << "relative to the campaign file's folder";
  EXPECT_EQ(c.method, SamplingMethod::Grid);
  EXPECT_EQ(c.samples, 15) << "5 levels x 3 choices";
  ASSERT_EQ(c.inputs.size(), 2u);
  EXPECT_EQ(c.inputs[0].name, "bodies.weight.drop_height") << "no name: the path";
  EXPECT_EQ(c.inputs[0].levels, 5);
  EXPECT_EQ(c.inputs[1].levels, 3);
  EXPECT_EQ(std::get<std::string>(c.inputs[1].choices[1]), "linear");
  EXPECT_EQ(std::get<double>(c.inputs[1].choices[2]), 3.0);
  ASSERT_EQ(c.fixed.size(), 2u);
  EXPECT_EQ(c.fixed[0].path, "simulation.duration");
  EXPECT_EQ(std::get<double>(c.fixed[0].value), 0.5);
  EXPECT_EQ(std::get<std::string>(c.fixed[1].value), "oak");
  EXPECT_EQ(c.outputs, (std::vector<std::string>{"failure", "peak_load"}));
  EXPECT_EQ(c.seed, 0u);
}

TEST(ParseCampaign, ARandomCampaignNeedsItsSampleCount) {
  const std::string text = replaced(replaced(kGrid, "method = \"grid\"", "method = \"latin_hypercube\""),
                                    "levels = 5\n", "");
  try {
    (void)parse_campaign(text, "lhs.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("lhs.toml:1:1: key 'campaign.samples'"));
  }
  const CampaignSpec c = parse_campaign(replaced(text, "method", "samples = 12\nmethod"), "lhs.toml");
  EXPECT_EQ(c.samples, 12);
  EXPECT_EQ(c.method, SamplingMethod::LatinHypercube);
}

struct Case {
  std::string name, from, to;
  std::vector<std::string> expected;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class ParseCampaignRefuses : public ::testing::TestWithParam<Case> {};

TEST_P(ParseCampaignRefuses, WithFileLineAndKey) {
  const Case& c = GetParam();
  const std::string text = replaced(kGrid, c.from, c.to);
  try {
    (void)parse_campaign(text, "grid.toml");
    FAIL() << "accepted:\n" << text;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("grid.toml:"));
    for (const auto& s : c.expected) EXPECT_THAT(e.what(), HasSubstr(s));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ParseCampaignRefuses,
    ::testing::Values(
        Case{"SamplesWithAGrid", "method = \"grid\"", "method = \"grid\"\nsamples = 10",
             {"campaign.samples", "no 'samples' with method = \"grid\""}},
        Case{"LevelsWithoutAGrid", "method = \"grid\"", "method = \"random\"\nsamples = 10",
             {"inputs[0].levels", "unless campaign.method = \"grid\""}},
        Case{"AGridInputWithoutLevels", "levels = 5\n", "", {"inputs[0].levels", "missing 'levels'"}},
        Case{"UnknownMethod", "method = \"grid\"", "method = \"sobol\"", {"campaign.method", "sobol"}},
        Case{"MinAboveMax", "min = 0.2", "min = 2", {"inputs[0].max", "expected a number > min = 2"}},
        Case{"ANormalWithoutSd", "distribution = \"uniform\"\nmin = 0.2\nmax = 1.0",
             "distribution = \"normal\"\nmean = 0.5", {"inputs[0].sd"}},
        Case{"ALognormalOfANegativeMean", "distribution = \"uniform\"\nmin = 0.2\nmax = 1.0",
             "distribution = \"lognormal\"\nmean = -0.5\nsd = 0.1", {"inputs[0].mean", "> 0"}},
        Case{"MeanWithAUniform", "max = 1.0", "max = 1.0\nmean = 0.5", {"inputs[0]", "mean"}},
        Case{"EmptyChoices", "choices = [\"none\", \"linear\", 3]", "choices = []",
             {"inputs[1].choices", "at least one choice"}},
        Case{"ABooleanChoice", "choices = [\"none\", \"linear\", 3]", "choices = [true]",
             {"inputs[1].choices[0]", "a number or a string"}},
        Case{"NoPath", "path = \"bodies.weight.drop_height\"\n", "", {"inputs[0].path"}},
        Case{"AnEmptyPathPart", "bodies.weight.drop_height", "bodies..drop_height",
             {"inputs[0].path", "a dotted key path"}},
        Case{"TheSamePathTwice", "path = \"stems.log.taper\"", "path = \"bodies.weight.drop_height\"",
             {"inputs[1].path", "inputs[0] varies already"}},
        Case{"APathInSetAndInputs", "\"stems.log.material\" = \"oak\"", "\"bodies.weight.drop_height\" = 0.5",
             {"inputs[0].path", "[set] fixes already"}},
        Case{"AnOutputTwice", "[\"failure\", \"peak_load\"]", "[\"failure\", \"failure\"]",
             {"campaign.outputs[1]", "a second time"}},
        Case{"NoOutputs", "[\"failure\", \"peak_load\"]", "[]", {"campaign.outputs", "at least one output"}},
        Case{"AnInputNamedAsAnOutput", "name = \"kind\"", "name = \"failure\"",
             {"inputs[1].name", "not also an output's"}},
        Case{"NoInputs", "[[inputs]]", "[[inputz]]", {"inputz"}},
        Case{"EdgesThatDoNotIncrease", "[[inputs]]\npath", "[[binning]]\ninput = \"bodies.weight.drop_height\"\nedges = [0, 1, 1]\n\n[[inputs]]\npath",
             {"binning[0].edges[2]", "edges increase"}},
        Case{"ANegativeSeed", "method = \"grid\"", "method = \"grid\"\nseed = -1", {"campaign.seed"}},
        Case{"NoScenario", "scenario = \"../base.toml\"\n", "", {"campaign.scenario"}}),
    [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

}  // namespace
