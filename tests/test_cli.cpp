// Tests of the stemdem command line, run as a user would: the real binary, in a fresh temporary
// folder, its exit code, stdout, stderr and the files it writes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "physics_fixtures.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using stemdem::test::cells_of;
using stemdem::test::example_path;
using stemdem::test::kSmallScenario;
using stemdem::test::line_of;
using stemdem::test::lines_of;
using stemdem::test::Outcome;
using stemdem::test::read_text;
using stemdem::test::replaced;
using stemdem::test::run_stemdem;
using stemdem::test::TempDir;
using stemdem::test::write_text;

// The quasi-static three-point test (to failure): the default run is the drop-weight impact.
std::string three_point_example() {
  return example_path("three_point_bending.toml").string();
}

class Cli : public ::testing::Test {
 protected:
  // Runs `stemdem ARGS` in the temporary folder, stdout and stderr captured to files there.
  Outcome stemdem(const std::vector<std::string>& args) const {
    return run_stemdem(dir_, args);
  }

  fs::path write_scenario(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    write_text(path, text);
    return path;
  }

  const TempDir temp_;
  const fs::path dir_ = temp_.path();
};

// --- stemdem run: the built-in default ------------------------------------------------------

TEST_F(Cli, QuietRunOfDefaultWritesTheThreeFilesAndPrintsNothing) {
  const Outcome o = stemdem({"run", "--quiet", "--out", "result"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  EXPECT_EQ(o.out, "");
  EXPECT_EQ(o.err, "");
  for (const char* file : {"summary.json", "history.csv", "bonds.csv"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / "result" / file)) << file;
}

TEST_F(Cli, SummaryJsonOfDefaultHasEveryKeyAndRecordsTheFailure) {
  ASSERT_EQ(stemdem({"run", three_point_example(), "--quiet", "--out", "result"}).exit_code(), 0);
  const nlohmann::json j = nlohmann::json::parse(read_text(dir_ / "result" / "summary.json"));
  for (const char* key : {"inputs", "time_step", "steps", "wall_time", "peak_load",
                          "elastic_stiffness", "failures", "energy", "stemdem_version"})
    EXPECT_TRUE(j.contains(key)) << key;
  ASSERT_TRUE(j["time_step"].contains("dt"));
  EXPECT_GT(j["time_step"]["dt"].get<double>(), 0.0);
  EXPECT_GT(j["steps"].get<long>(), 0);
  EXPECT_GT(j["peak_load"].get<double>(), 0.0);
  // The elastic stiffness read off the curve is 48EI/L^3 with the shear term, from the inputs
  // the summary records (the 20-segment chain is within 0.3% of it).
  const nlohmann::json& stem = j["inputs"]["stems"][0];
  const nlohmann::json& mat = stem["material"];
  const double e = mat["youngs_modulus"], g = mat["shear_modulus"], kappa = mat["shear_factor"];
  const double r = 0.5 * stem["base_diameter"].get<double>(), span = stem["length"];
  const double pi = 3.14159265358979323846;
  const double inertia = pi * r * r * r * r / 4.0, area = pi * r * r;
  const double k_theory = 1.0 / (span * span * span / (48.0 * e * inertia) +
                                 span / (4.0 * kappa * g * area));
  EXPECT_NEAR(j["elastic_stiffness"].get<double>(), k_theory, 0.01 * k_theory);
  // The default runs its stem to failure.
  ASSERT_TRUE(j["failures"].is_array());
  EXPECT_FALSE(j["failures"].empty());
  EXPECT_TRUE(j["stemdem_version"].is_string());
}

TEST_F(Cli, HistoryCsvOfDefaultHasUnitsInEveryHeaderCellAndFullRows) {
  ASSERT_EQ(stemdem({"run", three_point_example(), "--quiet", "--out", "result"}).exit_code(), 0);
  const std::vector<std::string> lines = lines_of(read_text(dir_ / "result" / "history.csv"));
  ASSERT_GE(lines.size(), 3u);
  const std::vector<std::string> header = cells_of(lines[0]);
  ASSERT_FALSE(header.empty());
  EXPECT_EQ(header[0], "time [s]");
  for (const std::string& cell : header)
    EXPECT_THAT(cell, ::testing::MatchesRegex(R"([A-Za-z0-9_]+ \[[^] ]+\])")) << "header cell '" << cell << "'";
  for (std::size_t r = 1; r < lines.size(); ++r)
    ASSERT_EQ(cells_of(lines[r]).size(), header.size()) << "row " << r;
}

TEST_F(Cli, BondsCsvOfDefaultHasOneRowPerBond) {
  ASSERT_EQ(stemdem({"run", three_point_example(), "--quiet", "--out", "result"}).exit_code(), 0);
  const std::vector<std::string> lines = lines_of(read_text(dir_ / "result" / "bonds.csv"));
  ASSERT_FALSE(lines.empty());
  const std::size_t columns = cells_of(lines[0]).size();
  EXPECT_EQ(lines.size() - 1, 20u) << "the default stem has 20 segments";
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const std::vector<std::string> cells = cells_of(lines[r]);
    ASSERT_EQ(cells.size(), columns);
    EXPECT_EQ(cells[1], std::to_string(r - 1)) << "bond index";
  }
}

TEST_F(Cli, RunWithoutQuietPrintsASummaryWithThePeakLoad) {
  const fs::path scenario = write_scenario("small.toml", kSmallScenario);
  const Outcome o = stemdem({"run", scenario.string(), "--out", "result"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("peak load"));
  EXPECT_THAT(o.out, HasSubstr("summary.json"));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "result" / "summary.json"));
}

// A rock still rolling towards the structure when the run ends: its verdict is printed as
// undecided, and a warning (even with --quiet) asks for a longer run. A 0.2 m sphere released at
// rest on a slope of 3/4, about 1 m (horizontally) upslope of a log: rolling at
// a = 5/7 g sin(36.87 deg) = 4.2 m/s^2 it needs about 0.75 s to reach the log's line, more than
// the 0.2 s of the run.
TEST_F(Cli, AnUndecidedRockIsPrintedAndWarnedAbout) {
  const fs::path scenario = write_scenario("roll.toml", R"([simulation]
duration = 0.2
[materials.spruce]
youngs_modulus = 13e9
density = 900
modulus_of_rupture = 50e6
elastic_limit = 30e6
[[stems]]
name = "log"
material = "spruce"
start = [0, -1, 0.2]
end = [0, 1, 0.2]
diameter = 0.2
segments = 2
[[supports]]
stem = "log"
node = 0
fixed = ["all"]
[[bodies]]
name = "slope"
shape = "plane"
material = "soil"
position = [0, 0, 0]
normal = [0.6, 0, 0.8]
[[bodies]]
name = "rock"
shape = "sphere"
material = "granite"
motion = "free"
position = [-0.88, 0, 0.785]
radius = 0.1
density = 2650
[[contact_laws]]
materials = ["granite", "soil"]
law = "linear"
stiffness = 1e7
friction = 0.6
)");
  const Outcome o = stemdem({"run", scenario.string(), "--out", "result"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("verdict: rock 'rock' undecided: at the end (t = 0.2 s) still moving at "));
  EXPECT_THAT(o.err, HasSubstr("warning: rock 'rock' is undecided: at the end of the run (t = 0.2 s)"));
  EXPECT_THAT(o.err, HasSubstr("make simulation.duration longer"));
  const Outcome quiet = stemdem({"run", "--quiet", scenario.string(), "--out", "quiet"});
  ASSERT_EQ(quiet.exit_code(), 0) << quiet.err;
  EXPECT_EQ(quiet.out, "");
  EXPECT_THAT(quiet.err, HasSubstr("warning: rock 'rock' is undecided"));
  const nlohmann::json summary = nlohmann::json::parse(read_text(dir_ / "result" / "summary.json"));
  EXPECT_EQ(summary["verdict"], "undecided");
  EXPECT_EQ(summary["verdicts"][0]["rest_time"].get<double>(), -1.0);
}

// --- stemdem run: bad input exits with 2 ----------------------------------------------------

TEST_F(Cli, MisspeltKeyExitsWith2NamingFileLineAndTheRightKey) {
  const std::string text = replaced(kSmallScenario, "diameter = 0.08", "diameterr = 0.08");
  const int line = line_of(text, "diameterr");
  const fs::path scenario = write_scenario("typo.toml", text);
  const Outcome o = stemdem({"run", scenario.string(), "--out", "result"});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr(scenario.string() + ":" + std::to_string(line) + ":"));
  EXPECT_THAT(o.err, HasSubstr("diameterr"));
  EXPECT_THAT(o.err, HasSubstr("did you mean 'diameter'"));
  EXPECT_FALSE(fs::exists(dir_ / "result")) << "nothing written for bad input";
}

TEST_F(Cli, MissingScenarioFileExitsWith2NamingIt) {
  const std::string missing = (dir_ / "no_such_file.toml").string();
  const Outcome o = stemdem({"run", missing});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr(missing));
}

TEST_F(Cli, UnknownOptionExitsWith2) {
  EXPECT_EQ(stemdem({"run", "--no-such-option"}).exit_code(), 2);
  EXPECT_EQ(stemdem({"validate", "--no-such-option"}).exit_code(), 2);
}

TEST_F(Cli, MissingOrUnknownCommandExitsWith2) {
  EXPECT_EQ(stemdem({}).exit_code(), 2);
  EXPECT_EQ(stemdem({"simulate"}).exit_code(), 2);
}

TEST_F(Cli, UnknownValidationGroupExitsWith2) {
  const Outcome o = stemdem({"validate", "--group", "no_such_group"});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("no_such_group"));
}

TEST_F(Cli, TimeStepAboveStabilityLimitExitsWith2) {
  const std::string text =
      replaced(kSmallScenario, "duration = 0.01", "duration = 0.01\ntime_step = 0.001");
  const fs::path scenario = write_scenario("big_step.toml", text);
  const Outcome o = stemdem({"run", scenario.string(), "--out", "result"});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("stability limit"));
  EXPECT_THAT(o.err, HasSubstr("simulation.time_step"));
}

// --- Help ------------------------------------------------------------------------------------

TEST_F(Cli, HelpOfRunExits0AndListsItsOptions) {
  const Outcome o = stemdem({"run", "--help"});
  EXPECT_EQ(o.exit_code(), 0);
  EXPECT_THAT(o.out, HasSubstr("--out"));
  EXPECT_THAT(o.out, HasSubstr("--quiet"));
  EXPECT_THAT(o.out, HasSubstr("scenario"));
}

TEST_F(Cli, HelpOfValidateExits0AndListsItsOptions) {
  const Outcome o = stemdem({"validate", "--help"});
  EXPECT_EQ(o.exit_code(), 0);
  EXPECT_THAT(o.out, HasSubstr("--json"));
  EXPECT_THAT(o.out, HasSubstr("--group"));
  EXPECT_THAT(o.out, HasSubstr("cyclic_bond"));
}

// --- stemdem validate ------------------------------------------------------------------------

TEST_F(Cli, ValidateJsonOfOneGroupPrintsCasesWithExactlyTheDocumentedKeys) {
  const Outcome o = stemdem({"validate", "--json", "--group", "cyclic_bond"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  ASSERT_TRUE(j.is_array());
  ASSERT_FALSE(j.empty());
  const std::set<std::string> expected = {"name",      "model",  "reference", "rel_error",
                                          "tolerance", "passed", "unit",      "note"};
  for (const nlohmann::json& c : j) {
    std::set<std::string> keys;
    for (const auto& item : c.items()) keys.insert(item.key());
    EXPECT_EQ(keys, expected);
    EXPECT_TRUE(c["passed"].get<bool>()) << c["name"];
    EXPECT_LE(c["rel_error"].get<double>(), c["tolerance"].get<double>()) << c["name"];
  }
}

}  // namespace
