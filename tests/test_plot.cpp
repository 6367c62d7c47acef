// Tests of `stemdem plot` and of the files it draws from: the built-in default is run into a fresh
// folder, bond_history.csv and shape_at_peak.csv are checked against history.csv, bonds.csv and
// the stem geometry of summary.json, then the five figures are drawn and checked to be real PNG
// images of 8 x 5 in at 150 dpi; a hand-written campaign folder gets its probability and scatter
// figures. Skipped only when /usr/bin/python3 cannot import matplotlib.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using namespace stemdem::test;  // test_support.hpp: TempDir, read_text, run_stemdem, Outcome

std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream cs(line);
    for (std::string cell; std::getline(cs, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

bool matplotlib_available() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
}

std::uint32_t big_endian_u32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(s[at + k]);
  return v;
}

// The files of a default run that the figures are drawn from.
void expect_bond_history(const fs::path& run_dir) {
  const nlohmann::json summary = nlohmann::json::parse(read_text(run_dir / "summary.json"));
  const int bonds = summary["inputs"]["stems"][0]["segments"].get<int>();
  const auto table = read_csv(run_dir / "bond_history.csv");
  const auto history = read_csv(run_dir / "history.csv");
  ASSERT_FALSE(table.empty());
  std::vector<std::string> header = {"time [s]"};
  for (int b = 0; b < bonds; ++b) {
    header.push_back("M_" + std::to_string(b) + " [N*m]");
    header.push_back("theta_" + std::to_string(b) + " [rad]");
  }
  EXPECT_EQ(table[0], header);
  ASSERT_EQ(table.size(), history.size());
  for (std::size_t r = 1; r < table.size(); ++r) {
    ASSERT_EQ(table[r].size(), header.size()) << "row " << r;
    EXPECT_EQ(table[r][0], history[r][0]) << "the times of history.csv, row " << r;
  }
  // The last row is the final state, as bonds.csv has it (the same doubles, printed alike).
  const auto bonds_csv = read_csv(run_dir / "bonds.csv");
  ASSERT_EQ(bonds_csv.size(), static_cast<std::size_t>(bonds + 1));
  const auto column = std::find(bonds_csv[0].begin(), bonds_csv[0].end(), "bending_moment [N*m]");
  ASSERT_NE(column, bonds_csv[0].end());
  const auto c = static_cast<std::size_t>(column - bonds_csv[0].begin());
  double largest = 0.0;
  for (int b = 0; b < bonds; ++b) {
    const auto k = static_cast<std::size_t>(b);
    EXPECT_EQ(std::stod(table.back()[1 + 2 * k]), std::stod(bonds_csv[k + 1][c])) << "bond " << b;
    EXPECT_EQ(std::stod(table[1][1 + 2 * k]), 0.0) << "at rest at t = 0, bond " << b;
    for (std::size_t r = 1; r < table.size(); ++r)
      largest = std::max(largest, std::stod(table[r][1 + 2 * k]));
  }
  EXPECT_GT(largest, 0.0) << "the stem was bent";
}

void expect_shape_at_peak(const fs::path& run_dir) {
  const nlohmann::json summary = nlohmann::json::parse(read_text(run_dir / "summary.json"));
  const nlohmann::json& stem = summary["inputs"]["stems"][0];
  const int segments = stem["segments"].get<int>();
  const auto start = stem["start"].get<std::vector<double>>();
  const auto end = stem["end"].get<std::vector<double>>();
  const auto rows = read_csv(run_dir / "shape_at_peak.csv");
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(segments + 2)) << "header + every node";
  EXPECT_EQ(rows[0], (std::vector<std::string>{"stem", "node", "x0 [m]", "y0 [m]", "z0 [m]",
                                               "x [m]", "y [m]", "z [m]"}));
  double moved = 0.0;  // largest displacement at the peak [m]
  for (int n = 0; n <= segments; ++n) {
    const auto& row = rows[static_cast<std::size_t>(n + 1)];
    ASSERT_EQ(row.size(), 8u);
    EXPECT_EQ(row[0], stem["name"].get<std::string>());
    EXPECT_EQ(row[1], std::to_string(n));
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(std::stod(row[2 + k]), start[k] + (end[k] - start[k]) * n / segments, 1e-12);
      moved = std::max(moved, std::abs(std::stod(row[5 + k]) - std::stod(row[2 + k])));
    }
  }
  EXPECT_GT(moved, 0.0);
  EXPECT_LT(moved, 0.1 * std::abs(end[0] - start[0])) << "a bent stem, not a wreck";
}

TEST(PlotCommand, DropWeightRunThenPlotDrawsFivePngFiguresOf8By5InchesAt150Dpi) {
  const TempDir dir;
  const fs::path run_dir = dir.path() / "run";
  const Outcome run = run_stemdem(dir.path(), {"run", "--quiet", example_path("drop_weight_impact.toml").string(),
                                               "--out", run_dir.string()});
  ASSERT_EQ(run.exit_code(), 0) << run.err;
  {
    SCOPED_TRACE("bond_history.csv");
    expect_bond_history(run_dir);
  }
  {
    SCOPED_TRACE("shape_at_peak.csv");
    expect_shape_at_peak(run_dir);
  }

  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const Outcome plot = run_stemdem(dir.path(), {"plot", run_dir.string()});
  ASSERT_EQ(plot.exit_code(), 0) << plot.out << plot.err;
  EXPECT_THAT(plot.out, HasSubstr("wrote 5 figure(s)"));
  for (const char* name : {"load_deflection.png", "load_deflection_time.png", "energy_budget.png",
                           "moment_rotation.png", "shape_at_peak.png"}) {
    const fs::path path = run_dir / "figures" / name;
    ASSERT_TRUE(fs::is_regular_file(path)) << path;
    const std::string png = read_text(path);
    ASSERT_GT(png.size(), 20000u) << name << ": a figure with curves, labels and a legend";
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << name;
    EXPECT_EQ(png.substr(12, 4), "IHDR") << name;
    EXPECT_EQ(big_endian_u32(png, 16), 8u * 150u) << name << " width [px]";
    EXPECT_EQ(big_endian_u32(png, 20), 5u * 150u) << name << " height [px]";
  }
}

TEST(PlotCommand, ARockRunDrawsItsTrajectoryOverTheSlopeProfile) {
  const TempDir dir;
  const fs::path run_dir = dir.path() / "rock";
  const Outcome run = run_stemdem(dir.path(), {"run", "--quiet", example_path("rockfall/clump_on_terrain.toml").string(),
                                               "--out", run_dir.string()});
  ASSERT_EQ(run.exit_code(), 0) << run.err;
  // trajectory.csv: one row per history row, the ground under the rock on the terrain.
  const std::string csv = read_text(run_dir / "trajectory.csv");
  ASSERT_THAT(csv, HasSubstr("ground_z [m]"));
  // history.csv of a run without stems: every row has as many cells as the header.
  std::istringstream history(read_text(run_dir / "history.csv"));
  std::string line;
  std::getline(history, line);
  const auto cells = std::count(line.begin(), line.end(), ',');
  int rows = 0;
  while (std::getline(history, line)) {
    ASSERT_EQ(std::count(line.begin(), line.end(), ','), cells) << "row " << rows;
    ++rows;
  }
  EXPECT_GT(rows, 500);
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const Outcome plot = run_stemdem(dir.path(), {"plot", run_dir.string()});
  ASSERT_EQ(plot.exit_code(), 0) << plot.out << plot.err;
  EXPECT_THAT(plot.out, HasSubstr("trajectory.png"));
  const std::string png = read_text(run_dir / "figures" / "trajectory.png");
  ASSERT_GT(png.size(), 20000u) << "a figure with two panels of curves";
  EXPECT_EQ(big_endian_u32(png, 16), 8u * 150u) << "width [px]";
  EXPECT_EQ(big_endian_u32(png, 20), 7u * 150u) << "height [px]: two panels, 8 x 7 in";
}

// A rock judged against a structure: the run prints its verdict, summary.json has it, and the
// trajectory figure (with the line marked) is drawn. A 0.2 m sphere rolls from rest down a plane
// of slope 3/4 (normal (0.6, 0, 0.8), falling towards +x) past a log it does not touch (no law
// between them).
TEST(PlotCommand, ARockWithAVerdictDrawsTheStructuresLine) {
  const TempDir dir;
  const std::string scenario = dir.write("roll.toml", R"([simulation]
duration = 1.0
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
position = [-0.88, 0, 0.91]
radius = 0.1
density = 2650
[[contact_laws]]
materials = ["granite", "soil"]
law = "linear"
stiffness = 1e7
friction = 0.6
[output]
history_interval = 0.01
)");
  const fs::path run_dir = dir.path() / "roll";
  const Outcome run = run_stemdem(dir.path(), {"run", scenario, "--out", run_dir.string()});
  ASSERT_EQ(run.exit_code(), 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("verdict: rock 'rock' passed: crossed the structure's downhill line at t = "));
  const nlohmann::json summary = nlohmann::json::parse(read_text(run_dir / "summary.json"));
  EXPECT_EQ(summary["verdict"], "passed");
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const Outcome plot = run_stemdem(dir.path(), {"plot", run_dir.string()});
  ASSERT_EQ(plot.exit_code(), 0) << plot.out << plot.err;
  EXPECT_THAT(plot.out, HasSubstr("trajectory.png"));
  ASSERT_GT(read_text(run_dir / "figures" / "trajectory.png").size(), 20000u);
}

TEST(PlotCommand, ARockIntoALogDrawsTheEnergyTakenByEachStem) {
  const TempDir dir;
  const fs::path run_dir = dir.path() / "rock_log";
  const fs::path scenario = dir.path() / "rock_log.toml";
  // The example cut to its first impact.
  write_text(scenario, replaced(read_text(example_path("rockfall/sphere_into_log.toml")),
                                "duration = 4.5", "duration = 1.8"));
  const Outcome run = run_stemdem(dir.path(), {"run", "--quiet", scenario.string(), "--out", run_dir.string()});
  ASSERT_EQ(run.exit_code(), 0) << run.err;
  ASSERT_THAT(read_text(run_dir / "summary.json"), HasSubstr("\"rock_energy_lost\""));
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const Outcome plot = run_stemdem(dir.path(), {"plot", run_dir.string()});
  ASSERT_EQ(plot.exit_code(), 0) << plot.out << plot.err;
  EXPECT_THAT(plot.out, HasSubstr("stem_energy.png"));
  const std::string png = read_text(run_dir / "figures" / "stem_energy.png");
  ASSERT_GT(png.size(), 20000u) << "a bar chart with labels and a legend";
  EXPECT_EQ(big_endian_u32(png, 16), 8u * 150u) << "width [px]";
  EXPECT_EQ(big_endian_u32(png, 20), 5u * 150u) << "height [px]";
}

// A campaign folder, as the campaign writes it (campaign.json and results.csv, written here by
// hand): the probability figure (one entry with the class "stopped", one without) and a scatter
// figure per numeric output; the word output "verdict" and the word input "material" get none,
// and the failed sample (empty output cells) is left out of the scatters.
TEST(PlotCommand, ACampaignFolderDrawsProbabilitiesAndScatters) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const TempDir dir;
  dir.write("campaign/campaign.json", R"({"name": "fake", "inputs": [
    {"name": "energy", "path": "bodies.rock.kinetic_energy", "distribution": "uniform"},
    {"name": "angle", "path": "bodies.rock.angle", "distribution": "uniform"},
    {"name": "material", "path": "bodies.rock.material", "distribution": "choice"}],
  "outputs": ["verdict", "mode", "broken_bonds", "runout"],
  "counts": {"samples": 5, "ok": 4, "failed": 1},
  "probabilities": [
    {"output": "verdict", "input": "energy", "edges": [0, 50000, 100000], "bins": [
      {"low": 0, "high": 50000, "n": 2, "classes": {"stopped": {"k": 2, "p": 1, "low": 0.342, "high": 1}}},
      {"low": 50000, "high": 100000, "n": 2, "classes": {
        "stopped": {"k": 1, "p": 0.5, "low": 0.095, "high": 0.905},
        "passed": {"k": 1, "p": 0.5, "low": 0.095, "high": 0.905}}}]},
    {"output": "mode", "input": "angle", "edges": [1, 1.5, 2], "bins": [
      {"low": 1, "high": 1.5, "n": 3, "classes": {"rolling": {"k": 2, "p": 0.667, "low": 0.208, "high": 0.939},
                                                  "bouncing": {"k": 1, "p": 0.333, "low": 0.061, "high": 0.792}}},
      {"low": 1.5, "high": 2, "n": 1, "classes": {"rolling": {"k": 1, "p": 1, "low": 0.207, "high": 1}}}]}],
  "numeric": {"broken_bonds": {"count": 4, "mean": 1, "sd": 0.816, "q05": 0.15, "q50": 1, "q95": 1.85}},
  "sensitivity": {"broken_bonds": {"energy": 0.95, "angle": "nan"}}})");
  dir.write("campaign/results.csv",
            "index,seed,energy,angle,material,verdict,mode,broken_bonds,runout,status,error\n"
            "0,11,10000,1.2,spruce,stopped,rolling,0,3.5,ok,\n"
            "1,12,30000,1.4,\"beech, old\",stopped,bouncing,1,4,ok,\n"
            "2,13,60000,1.1,spruce,passed,rolling,2,10,ok,\n"
            "3,14,90000,1.8,spruce,stopped,rolling,1,7.5,ok,\n"
            "4,15,95000,1.6,spruce,,,,,simulation_error,\"diverged, at t = 1 s\"\n");
  const fs::path folder = dir.path() / "campaign";
  const Outcome plot = run_stemdem(dir.path(), {"plot", folder.string()});
  ASSERT_EQ(plot.exit_code(), 0) << plot.out << plot.err;
  EXPECT_THAT(plot.out, HasSubstr("wrote 3 figure(s)"));
  for (const char* name : {"probability.png", "scatter_broken_bonds.png", "scatter_runout.png"}) {
    const fs::path path = folder / "figures" / name;
    ASSERT_TRUE(fs::is_regular_file(path)) << path;
    const std::string png = read_text(path);
    ASSERT_GT(png.size(), 20000u) << name << ": panels with points, labels and titles";
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << name;
    EXPECT_EQ(png.substr(12, 4), "IHDR") << name;
    EXPECT_EQ(big_endian_u32(png, 16), 8u * 150u) << name << " width [px]";
  }
  EXPECT_FALSE(fs::exists(folder / "figures" / "scatter_verdict.png")) << "a word output";
  EXPECT_FALSE(fs::exists(folder / "figures" / "scatter_mode.png")) << "a word output";
}

TEST(PlotCommand, AFolderWithoutHistoryIsBadInput) {
  const TempDir dir;
  const Outcome o = run_stemdem(dir.path(), {"plot", dir.path().string()});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("history.csv"));
  EXPECT_FALSE(fs::exists(dir.path() / "figures"));
}

TEST(PlotCommand, MissingMatplotlibIsBadInputWithTheDebianPackageNamed) {
  const TempDir dir;
  // A matplotlib that fails to import, first on the module path of /usr/bin/python3.
  fs::create_directories(dir.path() / "fake" / "matplotlib");
  std::ofstream(dir.path() / "fake" / "matplotlib" / "__init__.py")
      << "raise ImportError('no matplotlib (test)')\n";
  fs::create_directories(dir.path() / "run");
  std::ofstream(dir.path() / "run" / "history.csv") << "time [s]\n0\n";
  const Outcome o = run_stemdem(dir.path(), {"plot", (dir.path() / "run").string()},
                                {"PYTHONPATH=" + (dir.path() / "fake").string()});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("python3-matplotlib"));
  EXPECT_FALSE(fs::exists(dir.path() / "run" / "figures"));
}

TEST(PlotCommand, HelpNamesTheFolderAndTheFigures) {
  const TempDir dir;
  const Outcome o = run_stemdem(dir.path(), {"plot", "--help"});
  EXPECT_EQ(o.exit_code(), 0);
  EXPECT_THAT(o.out, HasSubstr("DIR/figures"));
  EXPECT_THAT(o.out, HasSubstr("matplotlib"));
  const Outcome missing = run_stemdem(dir.path(), {"plot"});
  EXPECT_EQ(missing.exit_code(), 2) << "the folder is required";
}

}  // namespace
