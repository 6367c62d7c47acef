// Tests of the stemdem command line, run as a user would: the real binary, in a fresh temporary
// folder, its exit code, stdout, stderr and the files it writes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

// A numeric option's value that is not a number, or not of its kind, is said so in those words
// (cli/common.hpp), with exit 2.
TEST_F(Cli, ANonNumberOptionValueSaysWhatWasGotAndExpected) {
  const std::string scenario = three_point_example();
  const Outcome count = stemdem({"modes", scenario, "--count", "abc"});
  EXPECT_EQ(count.exit_code(), 2);
  EXPECT_THAT(count.err, HasSubstr("--count: got 'abc', expected a whole number in [1, 3000]"));
  const Outcome real = stemdem({"modes", scenario, "--count", "2.0"});
  EXPECT_EQ(real.exit_code(), 2);
  EXPECT_THAT(real.err, HasSubstr("--count: got the real number 2.0, expected a whole number in [1, 3000]"));
  const Outcome interval = stemdem({"run", scenario, "--checkpoint-interval", "abc"});
  EXPECT_EQ(interval.exit_code(), 2);
  EXPECT_THAT(interval.err, HasSubstr("--checkpoint-interval: got 'abc', expected a number > 0 [s]"));
  const Outcome jobs = stemdem({"campaign", "c.toml", "--jobs", "0"});
  EXPECT_EQ(jobs.exit_code(), 2);
  EXPECT_THAT(jobs.err, HasSubstr("--jobs: got 0, expected a whole number in [1, 4096]"));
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

// --- Memory and sanity (scenario/sanity.hpp) --------------------------------------------------

TEST_F(Cli, ATinyMaxMemoryRefusesANormalScenarioWith2AndTheEstimateNothingWritten) {
  const fs::path scenario = write_scenario("small.toml", kSmallScenario);
  const Outcome o = stemdem({"run", scenario.string(), "--out", "result", "--max-memory", "1K"});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("stems[0].segments"));
  EXPECT_THAT(o.err, HasSubstr("the model needs about"));
  EXPECT_THAT(o.err, HasSubstr("(11 nodes, 10 bonds, 0 bodies"));
  EXPECT_THAT(o.err, HasSubstr("more than the 1024 bytes that --max-memory allows"));
  EXPECT_FALSE(fs::exists(dir_ / "result"));
  // A generous limit runs it; so does none (the machine's available memory).
  EXPECT_EQ(stemdem({"run", scenario.string(), "--out", "big", "--max-memory", "64G", "-q"}).exit_code(), 0);
  // The same option on modes.
  const Outcome modes = stemdem({"modes", scenario.string(), "--out", "modes", "--max-memory", "1k"});
  EXPECT_EQ(modes.exit_code(), 2);
  EXPECT_THAT(modes.err, HasSubstr("the model needs about"));
}

TEST_F(Cli, AMaxMemoryThatIsNotASizeExitsWith2NamingTheOption) {
  const fs::path scenario = write_scenario("small.toml", kSmallScenario);
  const Outcome o = stemdem({"run", scenario.string(), "--out", "result", "--max-memory", "lots"});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("--max-memory"));
  EXPECT_THAT(o.err, HasSubstr("got 'lots'"));
}

TEST_F(Cli, WarningsArePrintedOnStderrEvenQuietAndListedInTheSummary) {
  // A stem of 10 segments 8 cm thick and 5 cm long.
  const fs::path scenario =
      write_scenario("small.toml", replaced(kSmallScenario, "end = [1, 0, 0]", "end = [0.05, 0, 0]"));
  const Outcome o = stemdem({"run", scenario.string(), "--out", "result", "-q"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  EXPECT_THAT(o.err, HasSubstr("warning: stem 'stem' (line 11 of "));
  EXPECT_THAT(o.err, HasSubstr("has a diameter of 0.08 m, larger than its length 0.05 m"));
  const nlohmann::json summary = nlohmann::json::parse(read_text(dir_ / "result" / "summary.json"));
  ASSERT_TRUE(summary.contains("warnings"));
  ASSERT_EQ(summary["warnings"].size(), 1u);
  EXPECT_THAT(summary["warnings"][0].get<std::string>(), HasSubstr("larger than its length 0.05 m"));
  // Without warnings, no key.
  const fs::path plain = write_scenario("plain.toml", kSmallScenario);
  ASSERT_EQ(stemdem({"run", plain.string(), "--out", "plain", "-q"}).exit_code(), 0);
  EXPECT_FALSE(nlohmann::json::parse(read_text(dir_ / "plain" / "summary.json")).contains("warnings"));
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

// --- stemdem modes ---------------------------------------------------------------------------

TEST_F(Cli, ModesOfTheFreeVibrationExampleWriteTheTablesAndTheParaViewSeries) {
  const Outcome o = stemdem({"modes", example_path("free_vibration.toml").string(), "--count", "4",
                             "--out", "m"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("| mode | frequency [Hz] | period [s] | motion |"));
  EXPECT_THAT(o.out, HasSubstr("bending_vertical"));
  EXPECT_THAT(o.out, HasSubstr("120 free DOFs, 6 held"));
  const std::vector<std::string> rows = lines_of(read_text(dir_ / "m" / "modes.csv"));
  ASSERT_EQ(rows.size(), 5u);  // header + 4 modes
  EXPECT_EQ(rows[0], "mode,frequency_hz,period_s,motion,axial_share,bending_vertical_share,"
                     "bending_horizontal_share,twist_share");
  // Mode 1 against Euler-Bernoulli for the example's inputs (E 13 GPa, rho 900, L 2 m, D 5 cm):
  // 1.8751^2 / (2 pi L^2) sqrt(E I / (rho A)), within the 20-segment chain's 1 %.
  const double pi = 3.141592653589793, d = 0.05, l = 2.0;
  const double f1 = std::pow(1.875104068711961, 2) / (2.0 * pi * l * l) *
                    std::sqrt(13e9 * pi * std::pow(d, 4) / 64.0 / (900.0 * pi * d * d / 4.0));
  for (const int row : {1, 2}) {  // both planes of the round stem
    const std::vector<std::string> c = cells_of(rows[static_cast<std::size_t>(row)]);
    ASSERT_EQ(c.size(), 8u);
    EXPECT_NEAR(std::stod(c[1]) / f1, 1.0, 0.01) << rows[static_cast<std::size_t>(row)];
    EXPECT_NEAR(std::stod(c[1]) * std::stod(c[2]), 1.0, 1e-12);
  }
  EXPECT_EQ(cells_of(rows[1])[3], "bending_vertical");
  EXPECT_EQ(cells_of(rows[2])[3], "bending_horizontal");
  // Shapes: 4 modes x 21 nodes, the clamped node still, the largest translation 1.
  const std::vector<std::string> shapes = lines_of(read_text(dir_ / "m" / "mode_shapes.csv"));
  ASSERT_EQ(shapes.size(), 1u + 4u * 21u);
  EXPECT_EQ(shapes[0], "mode,node,stem,dx,dy,dz,rx,ry,rz");
  EXPECT_EQ(shapes[1], "1,0,stem,0,0,0,0,0,0");
  EXPECT_EQ(cells_of(shapes[21])[5], "1");  // mode 1 at the tip: dz = 1
  // The ParaView collection lists one file per mode, each of which exists.
  const std::string pvd = read_text(dir_ / "m" / "paraview" / "modes.pvd");
  for (int k = 1; k <= 4; ++k) {
    const std::string file = "modes_00" + std::to_string(k) + ".vtp";
    EXPECT_THAT(pvd, HasSubstr(file));
    EXPECT_THAT(read_text(dir_ / "m" / "paraview" / file), HasSubstr("Name=\"mode_shape\""));
  }
}

TEST_F(Cli, ModesOfAScenarioWithoutAFileIsRefused) {
  const Outcome o = stemdem({"modes", "no_such_file.toml"});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("no_such_file.toml"));
}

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
