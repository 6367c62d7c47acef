// Tests of the run files (io/outputs.hpp, io/csv.hpp): the layout of history.csv, bonds.csv,
// trajectory.csv and summary.json on short runs, numbers that read back exactly, and atomic writing that leaves no
// temporary file behind and reports the path when it fails.
#include "io/outputs.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "io/csv.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"
#include "validation/cases.hpp"

#include "physics_fixtures.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

using test::cells_of;
using test::clamped_beam;
using test::guided_bond;
using test::lines_of;
using test::read_text;
using test::TempDir;

double to_double(const std::string& cell) {
  std::size_t used = 0;
  const double v = std::stod(cell, &used);
  EXPECT_EQ(used, cell.size()) << "'" << cell << "' is not a plain number";
  return v;
}

// A 1 m x 8 cm cantilever of 10 segments under a 1 kN tip force, 2 ms, probe at the tip.
ScenarioSpec short_cantilever() {
  ScenarioSpec spec = clamped_beam(10, 2e-3);
  LoadSpec load;
  load.node = node_of("beam", -1);
  load.force = Vec3(0.0, 0.0, -1000.0);
  spec.loads.push_back(load);
  ProbeSpec probe;
  probe.node = node_of("beam", -1);
  spec.output.probe = probe;
  spec.output.history_interval = 1e-4;
  return spec;
}

// One 5 cm bond turned to failure at its free end (user time step: no DOF is free).
ScenarioSpec breaking_bond() {
  ScenarioSpec spec = guided_bond(0.02);
  MotionSpec turn;
  turn.node = node_of("bond", 1);
  turn.dof = Dof::RY;
  HistorySpec h;
  h.times = {0.0, 0.02};
  h.values = {0.0, 0.05};  // [rad], far past the rupture rotation (0.0135 rad)
  turn.displacement = h;
  spec.motions.push_back(turn);
  spec.output.history_interval = 1e-3;
  return spec;
}

// --- history.csv ----------------------------------------------------------------------------

TEST(HistoryCsv, HandMadeTableGivesHeaderWithUnitsAndOneLinePerRow) {
  HistoryTable t;
  t.names = {"time", "load"};
  t.units = {"s", "N"};
  t.values = {0.0, 1.5, 0.25, -3.0};
  EXPECT_EQ(history_csv(t), "time [s],load [N]\n0,1.5\n0.25,-3\n");
}

TEST(HistoryCsv, RunHistoryHasNameUnitHeaderFullRowsAndExactNumbers) {
  const CompiledScenario sc = compile(short_cantilever());
  const RunResult r = run(sc);
  const HistoryTable& t = r.history;
  const std::string csv = history_csv(t);
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv.back(), '\n');
  const std::vector<std::string> lines = lines_of(csv);
  ASSERT_EQ(lines.size(), t.row_count() + 1);
  const std::vector<std::string> header = cells_of(lines[0]);
  ASSERT_EQ(header.size(), t.column_count());
  EXPECT_EQ(header[0], "time [s]");
  for (std::size_t c = 0; c < header.size(); ++c)
    EXPECT_EQ(header[c], t.names[c] + " [" + t.units[c] + "]");
  for (std::size_t row = 0; row < t.row_count(); ++row) {
    const std::vector<std::string> cells = cells_of(lines[row + 1]);
    ASSERT_EQ(cells.size(), t.column_count()) << "row " << row;
    for (std::size_t c = 0; c < cells.size(); ++c)
      ASSERT_EQ(to_double(cells[c]), t.at(row, c)) << "row " << row << " column " << header[c];
  }
}

// --- bonds.csv ------------------------------------------------------------------------------

TEST(BondsCsv, OneRowPerBondWithStrengthsFromTheMaterial) {
  const ScenarioSpec spec = short_cantilever();
  const CompiledScenario sc = compile(spec);
  const RunResult r = run(sc);
  const std::vector<std::string> lines = lines_of(bonds_csv(sc, r.final_state));
  ASSERT_EQ(lines.size(), 1u + 10u);
  const std::vector<std::string> header = cells_of(lines[0]);
  EXPECT_EQ(std::vector<std::string>(header.begin(), header.begin() + 4),
            (std::vector<std::string>{"stem", "bond", "node_i", "node_j"}));
  // Every quantity with a unit is written "name [unit]".
  for (const std::string& cell : header) {
    if (cell != "stem" && cell != "bond" && cell != "node_i" && cell != "node_j" &&
        cell != "yielded" && cell != "broken") {
      EXPECT_THAT(cell, ::testing::MatchesRegex(R"([a-z_]+ \[[^] ]+\])")) << cell;
    }
  }
  auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  const MaterialSpec mat = validation_wood();
  const double r0 = 0.04, inertia = kPi * std::pow(r0, 4) / 4.0;
  for (std::size_t b = 0; b < 10; ++b) {
    const std::vector<std::string> cells = cells_of(lines[b + 1]);
    ASSERT_EQ(cells.size(), header.size());
    EXPECT_EQ(cells[0], "beam");
    EXPECT_EQ(cells[1], std::to_string(b));
    EXPECT_EQ(cells[2], std::to_string(b));
    EXPECT_EQ(cells[3], std::to_string(b + 1));
    const double midpoint = 0.1 * (static_cast<double>(b) + 0.5);  // moved by < 1 mm
    EXPECT_NEAR(to_double(cells[col("midpoint_x [m]")]), midpoint, 1e-3);
    EXPECT_NEAR(to_double(cells[col("m_elast [N*m]")]), *mat.elastic_limit * inertia / r0,
                1e-9 * *mat.elastic_limit * inertia / r0);
    const double m_rupt = mat.modulus_of_rupture * inertia / r0;
    EXPECT_NEAR(to_double(cells[col("m_rupt [N*m]")]), m_rupt, 1e-9 * m_rupt);
    const double moment = to_double(cells[col("bending_moment [N*m]")]);
    EXPECT_NEAR(to_double(cells[col("utilisation [-]")]), moment / m_rupt, 1e-12);
    EXPECT_EQ(cells[col("yielded")], "0");
    EXPECT_EQ(cells[col("broken")], "0");
    EXPECT_EQ(to_double(cells[col("broken_time [s]")]), -1.0);
  }
  // The root bond carries a bending moment.
  EXPECT_GT(to_double(cells_of(lines[1])[col("bending_moment [N*m]")]), 0.0);
}

TEST(BondsCsv, BrokenBondIsMarkedWithItsTimeAndCarriesNothing) {
  const CompiledScenario sc = compile(breaking_bond());
  const RunResult r = run(sc);
  ASSERT_EQ(r.final_state.failures.size(), 1u);
  const std::vector<std::string> lines = lines_of(bonds_csv(sc, r.final_state));
  ASSERT_EQ(lines.size(), 2u);
  const std::vector<std::string> header = cells_of(lines[0]);
  const std::vector<std::string> cells = cells_of(lines[1]);
  auto value = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return cells[static_cast<std::size_t>(it - header.begin())];
  };
  EXPECT_EQ(value("broken"), "1");
  EXPECT_EQ(value("yielded"), "1");
  EXPECT_EQ(to_double(value("broken_time [s]")), r.final_state.failures[0].time);
  EXPECT_EQ(to_double(value("bending_moment [N*m]")), 0.0);
  EXPECT_GT(to_double(value("plastic_work [J]")), 0.0);
}

// --- summary.json ---------------------------------------------------------------------------

TEST(SummaryJson, RecordsTheTimeStepStepsCurveAndEnergyOfTheRun) {
  const ScenarioSpec spec = short_cantilever();
  const CompiledScenario sc = compile(spec);
  const RunResult r = run(sc);
  const nlohmann::json j = summary_json(sc, r);
  for (const char* key : {"stemdem_version", "inputs", "time_step", "steps", "end_time",
                          "wall_time", "peak_load", "deflection_at_peak", "elastic_stiffness",
                          "first_yield", "failures", "energy", "units"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["time_step"]["dt"].get<double>(), sc.model.time_step);
  EXPECT_EQ(j["time_step"]["automatic"].get<bool>(), true);
  EXPECT_EQ(j["time_step"]["stability_limit"].get<double>(), sc.stability.critical_time_step);
  EXPECT_EQ(j["steps"].get<std::int64_t>(), r.steps);
  EXPECT_EQ(j["end_time"].get<double>(), r.end_time);
  EXPECT_EQ(j["peak_load"].get<double>(), r.peak_load);
  EXPECT_TRUE(j["failures"].is_array());
  EXPECT_TRUE(j["failures"].empty());
  const EnergyLedger& e = r.final_state.energy;
  EXPECT_EQ(j["energy"]["kinetic_translation"].get<double>(), e.kinetic_translation);
  EXPECT_EQ(j["energy"]["elastic_bending"].get<double>(), e.elastic_bending);
  EXPECT_EQ(j["energy"]["work_external_loads"].get<double>(), e.work_external_loads);
  EXPECT_EQ(j["energy"]["balance_error"].get<double>(), energy_balance_error(r.final_state));
  // It survives a round trip through text.
  EXPECT_EQ(nlohmann::json::parse(j.dump(2)), j);
}

// [[output.probes]]: each gets its peak under probes.NAME and its definition under inputs.probes;
// one defined as the main probe has the main probe's peak. None: no "probes" at all.
TEST(SummaryJson, ExtraProbesHaveTheirPeaksByName) {
  ScenarioSpec spec = short_cantilever();
  const nlohmann::json plain = summary_json(compile(spec), run(compile(spec)));
  EXPECT_FALSE(plain.contains("probes"));
  EXPECT_FALSE(plain["inputs"].contains("probes"));
  ASSERT_TRUE(spec.output.probe);
  ProbeSpec same = *spec.output.probe;
  same.name = "same";
  ProbeSpec root;
  root.name = "root";
  root.node.stem = spec.stems[0].name;
  root.nodes = {0, 1};
  spec.output.probes = {same, root};
  const CompiledScenario sc = compile(spec);
  const RunResult r = run(sc);
  const nlohmann::json j = summary_json(sc, r);
  ASSERT_TRUE(j.contains("probes"));
  EXPECT_EQ(j["probes"]["same"]["peak_load"].get<double>(), r.peak_load);
  EXPECT_EQ(j["probes"]["same"]["deflection_at_peak"].get<double>(), r.deflection_at_peak);
  EXPECT_TRUE(j["probes"]["root"].contains("peak_load"));
  ASSERT_EQ(j["inputs"]["probes"].size(), 2U);
  EXPECT_EQ(j["inputs"]["probes"][0]["name"], "same");
  EXPECT_EQ(j["inputs"]["probes"][0]["node"], j["inputs"]["probe"]["node"]);
  EXPECT_EQ(j["inputs"]["probes"][1]["nodes"].size(), 2U);
}

TEST(SummaryJson, InputsShowResolvedDefaultsAndTheStemMass) {
  ScenarioSpec spec = short_cantilever();
  spec.materials[0].shear_modulus.reset();
  const CompiledScenario sc = compile(spec);
  const RunResult r = run(sc);
  const nlohmann::json in = summary_json(sc, r)["inputs"];
  const MaterialSpec mat = validation_wood();
  const nlohmann::json stem = in["stems"][0];
  EXPECT_EQ(stem["name"], "beam");
  EXPECT_EQ(stem["segments"].get<int>(), 10);
  EXPECT_DOUBLE_EQ(stem["material"]["shear_modulus"].get<double>(), mat.youngs_modulus / 16.0);
  EXPECT_DOUBLE_EQ(stem["base_diameter"].get<double>(), 0.08);
  const double mass = mat.density * kPi * 0.04 * 0.04 * 1.0;
  EXPECT_NEAR(stem["mass"].get<double>(), mass, 1e-12 * mass);
  ASSERT_EQ(in["constraints"].size(), 1u);
  EXPECT_EQ(in["constraints"][0]["fixed"].size(), 6u);
  ASSERT_EQ(in["loads"].size(), 1u);
  EXPECT_EQ(in["loads"][0]["node"], "beam:10");
  EXPECT_EQ(in["probe"]["node"], "beam:10");
}

TEST(SummaryJson, ListsEachFailureWithStemBondTimeAndMoment) {
  const CompiledScenario sc = compile(breaking_bond());
  const RunResult r = run(sc);
  const nlohmann::json j = summary_json(sc, r);
  ASSERT_EQ(j["failures"].size(), 1u);
  const nlohmann::json f = j["failures"][0];
  EXPECT_EQ(f["stem"], "bond");
  EXPECT_EQ(f["bond"].get<int>(), 0);
  EXPECT_EQ(f["time"].get<double>(), r.final_state.failures[0].time);
  EXPECT_EQ(f["moment"].get<double>(), sc.model.bonds[0].bending.m_rupt);
  EXPECT_EQ(f["position"].size(), 3u);
  EXPECT_EQ(j["time_step"]["automatic"].get<bool>(), false);
}

// A stump anchored at its base, with a cable from its top, pushed over: both let go.
ScenarioSpec anchored_stump() {
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("stump", 1.0, 0.2, 4), 0.5);
  spec.stems[0].end = Vec3(0.0, 0.0, 1.0);
  AnchorSpec a;
  a.node = node_of("stump", 0);
  a.stiffness = 1e6;
  a.yield_moment = 2e3;
  a.plastic_stiffness = 1e5;
  a.failure_rotation = 0.01;
  spec.anchors.push_back(a);
  CableSpec c;
  c.node = node_of("stump", -1);
  c.anchor_point = Vec3(-2.0, 0.0, 1.0);
  c.stiffness = 1e5;
  c.breaking_force = 500.0;
  spec.cables.push_back(c);
  LoadSpec push;
  push.node = node_of("stump", -1);
  push.force = Vec3(1e4, 0.0, 0.0);
  HistorySpec ramp;
  ramp.times = {0.0, 1.0};
  ramp.values = {0.0, 1.0};
  push.ramp = ramp;
  spec.loads.push_back(push);
  return spec;
}

TEST(SummaryJson, AnchorsAndCablesOnlyWhenTheScenarioHasThem) {
  const CompiledScenario sc = compile(anchored_stump());
  const RunResult r = run(sc);
  const nlohmann::json j = summary_json(sc, r);
  const AnchorState& a = r.final_state.anchors.at(0);
  const CableState& c = r.final_state.cables.at(0);
  ASSERT_TRUE(a.law.released);
  ASSERT_TRUE(c.broken);
  ASSERT_EQ(j["anchors"].size(), 1u);
  const nlohmann::json ja = j["anchors"][0];
  EXPECT_EQ(ja["node"], "stump:0");
  EXPECT_EQ(ja["peak_moment"].get<double>(), a.peak_moment);
  EXPECT_EQ(ja["peak_rotation"].get<double>(), a.peak_rotation);
  EXPECT_EQ(ja["yielded"].get<bool>(), true);
  EXPECT_EQ(ja["yield_time"].get<double>(), a.yield_time);
  EXPECT_EQ(ja["released"].get<bool>(), true);
  EXPECT_EQ(ja["released_time"].get<double>(), a.released_time);
  EXPECT_EQ(ja["plastic_work"].get<double>(), a.law.plastic_work);
  ASSERT_EQ(j["cables"].size(), 1u);
  EXPECT_EQ(j["cables"][0]["node"], "stump:4");
  EXPECT_EQ(j["cables"][0]["peak_force"].get<double>(), c.peak_force);
  EXPECT_EQ(j["cables"][0]["broken_time"].get<double>(), c.broken_time);
  EXPECT_EQ(j["inputs"]["anchors"][0]["failure_rotation"].get<double>(), 0.01);
  EXPECT_EQ(j["inputs"]["cables"][0]["rest_length"].get<double>(), 2.0);
  EXPECT_EQ(j["inputs"]["cables"][0]["anchor_point"].size(), 3u);
  // The history: the anchor's moment, rotation and reaction, the cable's tension.
  const HistoryTable& h = r.history;
  for (const char* column : {"anchor_stump_node0_moment", "anchor_stump_node0_rotation",
                             "anchor_stump_node0_reaction_x", "anchor_stump_node0_reaction_z",
                             "cable0_force"})
    EXPECT_NE(std::find(h.names.begin(), h.names.end(), column), h.names.end()) << column;
  // Without them: no such keys, no such columns.
  const CompiledScenario plain = compile(short_cantilever());
  const RunResult rp = run(plain);
  const nlohmann::json jp = summary_json(plain, rp);
  for (const char* key : {"anchors", "cables"}) {
    EXPECT_FALSE(jp.contains(key)) << key;
    EXPECT_FALSE(jp["inputs"].contains(key)) << key;
  }
  for (const std::string& name : rp.history.names) EXPECT_EQ(name.rfind("anchor", 0), std::string::npos) << name;
}

// The verdict: the scenario's (the worst of its rocks), the rule and one object per rock, only
// in a scenario that has a verdict.
TEST(SummaryJson, TheVerdictOnlyWhenTheScenarioHasOne) {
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
start = [0, -1, 0.2]
end = [0, 1, 0.2]
diameter = 0.4
segments = 2
[[bodies]]
name = "slope"
shape = "plane"
material = "soil"
position = [0, 0, 0]
normal = [0.6, 0, 0.8]
[[bodies]]
name = "a"
shape = "sphere"
material = "granite"
motion = "free"
position = [-3, 0, 3]
radius = 0.2
density = 2650
[[bodies]]
name = "b"
shape = "sphere"
material = "granite"
motion = "free"
position = [-3, 0.5, 3]
radius = 0.2
density = 2650
[verdict]
domain = [-10, 10, -2, 2]
)";
  const CompiledScenario sc = compile(parse_scenario(doc, "v.toml"));
  ASSERT_TRUE(sc.verdict);
  RunResult r;
  RockVerdict stopped;
  stopped.name = "a";
  stopped.outcome = RockOutcome::Stopped;
  stopped.decided_time = 2.5;
  stopped.rest_time = 1.5;
  stopped.final_position = Vec3(-1, 0, 1);
  stopped.final_speed = 0.125;
  stopped.upslope_distance = 1.2;
  RockVerdict passed;
  passed.name = "b";
  passed.outcome = RockOutcome::Passed;
  passed.decided_time = passed.crossing_time = 1.75;
  passed.upslope_distance = -3.0;
  r.verdicts = {stopped, passed};
  nlohmann::json j;
  add_verdict_summary(j, sc, r);
  EXPECT_EQ(j["verdict"], "passed");
  const nlohmann::json& rule = j["verdict_rule"];
  EXPECT_EQ(rule["stop_speed"].get<double>(), 0.5);
  EXPECT_EQ(rule["stop_time"].get<double>(), 1.0);
  EXPECT_EQ(rule["downhill_direction"], nlohmann::json::array({1.0, 0.0}));
  EXPECT_EQ(rule["line_point"], nlohmann::json::array({0.2, -1.0}));  // node 0 plus its radius
  EXPECT_EQ(rule["domain"], nlohmann::json::array({-10.0, 10.0, -2.0, 2.0}));
  EXPECT_EQ(rule["downhill_from"], "plane \"slope\"");
  EXPECT_EQ(rule["line_from"], "stem \"log\" node 0");
  ASSERT_EQ(j["verdicts"].size(), 2u);
  const nlohmann::json& a = j["verdicts"][0];
  EXPECT_EQ(a["name"], "a");
  EXPECT_EQ(a["verdict"], "stopped");
  EXPECT_EQ(a["decided_time"].get<double>(), 2.5);
  EXPECT_EQ(a["rest_time"].get<double>(), 1.5);
  EXPECT_EQ(a["crossing_time"].get<double>(), -1.0);
  EXPECT_EQ(a["exit_time"].get<double>(), -1.0);
  EXPECT_EQ(a["final_position"], nlohmann::json::array({-1.0, 0.0, 1.0}));
  EXPECT_EQ(a["final_speed"].get<double>(), 0.125);
  EXPECT_EQ(a["upslope_distance"].get<double>(), 1.2);
  EXPECT_EQ(j["verdicts"][1]["verdict"], "passed");
  EXPECT_EQ(j["verdicts"][1]["crossing_time"].get<double>(), 1.75);
  // One rock stopped: the scenario's verdict is its.
  r.verdicts = {stopped};
  add_verdict_summary(j, sc, r);
  EXPECT_EQ(j["verdict"], "stopped");
  // Without a domain the bounds are null (unbounded).
  const CompiledScenario open = compile(parse_scenario(doc.substr(0, doc.find("[verdict]")), "o.toml"));
  ASSERT_TRUE(open.verdict);
  nlohmann::json jo;
  add_verdict_summary(jo, open, r);
  EXPECT_EQ(jo["verdict_rule"]["domain"], nlohmann::json::array({nullptr, nullptr, nullptr, nullptr}));
  // A scenario without one: nothing added, in summary.json neither.
  const CompiledScenario plain = compile(short_cantilever());
  nlohmann::json none;
  add_verdict_summary(none, plain, r);
  EXPECT_TRUE(none.is_null());
  const nlohmann::json jp = summary_json(plain, run(plain));
  for (const char* key : {"verdict", "verdict_rule", "verdicts"}) EXPECT_FALSE(jp.contains(key)) << key;
}

// --- Writing files --------------------------------------------------------------------------

// Each test in a fresh temporary folder, dir_.
class WriteFile : public ::testing::Test {
 protected:
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const fs::directory_entry& e : fs::directory_iterator(dir_))
      out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  const TempDir temp_;
  const fs::path dir_ = temp_.path();
};

TEST_F(WriteFile, WritesTheTextAndLeavesNoTemporaryFile) {
  const fs::path path = dir_ / "out.csv";
  write_file_atomically(path.string(), "a,b\n1,2\n");
  EXPECT_EQ(read_text(path), "a,b\n1,2\n");
  EXPECT_EQ(entries(), std::vector<std::string>{"out.csv"});
}

TEST_F(WriteFile, TheTemporaryFilesOfAKilledWriterAreRemovedAndNothingElse) {
  for (const char* name : {"history.csv.tmp.1234", "stems_000003.vtp.tmp.77", "keep.csv",
                           "notes.tmp.txt", "x.tmp.", ".tmp.12", "data.tmp.12a"}) {
    std::ofstream(dir_ / name) << "partial";
  }
  fs::create_directory(dir_ / "folder.tmp.5");  // not a file: kept
  EXPECT_EQ(remove_interrupted_writes(dir_.string()), 2);
  EXPECT_EQ(entries(), (std::vector<std::string>{".tmp.12", "data.tmp.12a", "folder.tmp.5",
                                                 "keep.csv", "notes.tmp.txt", "x.tmp."}));
  EXPECT_EQ(remove_interrupted_writes((dir_ / "missing").string()), 0);
}

TEST_F(WriteFile, ReplacesAnExistingFileWhole) {
  const fs::path path = dir_ / "out.csv";
  write_file_atomically(path.string(), std::string(10000, 'x'));
  write_file_atomically(path.string(), "short\n");
  EXPECT_EQ(read_text(path), "short\n");
  EXPECT_EQ(entries(), std::vector<std::string>{"out.csv"});
}

TEST_F(WriteFile, PathUnderARegularFileThrowsNamingThePath) {
  const fs::path file = dir_ / "plain";
  write_file_atomically(file.string(), "not a folder\n");
  const std::string path = (file / "out.csv").string();
  try {
    write_file_atomically(path, "text");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
  EXPECT_EQ(entries(), std::vector<std::string>{"plain"});
  EXPECT_EQ(read_text(file), "not a folder\n");
}

TEST_F(WriteFile, FailedRenameOverAFolderThrowsAndRemovesTheTemporaryFile) {
  const fs::path target = dir_ / "folder";
  fs::create_directory(target);
  try {
    write_file_atomically(target.string(), "text");
    ADD_FAILURE() << "renaming a file over a folder succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(target.string()));
  }
  EXPECT_EQ(entries(), std::vector<std::string>{"folder"});
  EXPECT_TRUE(fs::is_directory(target));
}

TEST_F(WriteFile, RunOutputsCreateNestedFolderWithTheirFiles) {
  const CompiledScenario sc = compile(short_cantilever());
  const RunResult r = run(sc);
  const fs::path out = dir_ / "a" / "b";
  write_run_outputs(out.string(), sc, r);
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(out))
    files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"bond_history.csv", "bonds.csv", "history.csv",
                                              "shape_at_peak.csv", "summary.json"}));
  EXPECT_EQ(read_text(out / "history.csv"), history_csv(r.history));
  EXPECT_EQ(read_text(out / "bond_history.csv"), history_csv(r.bond_history));
  EXPECT_EQ(read_text(out / "shape_at_peak.csv"), shape_csv(sc.model, r.positions_at_peak));
  EXPECT_EQ(read_text(out / "bonds.csv"), bonds_csv(sc, r.final_state));
  EXPECT_EQ(nlohmann::json::parse(read_text(out / "summary.json")), summary_json(sc, r));
}

TEST_F(WriteFile, RunOutputsUnderARegularFileThrowNamingTheFolder) {
  const CompiledScenario sc = compile(short_cantilever());
  const RunResult r = run(sc);
  const fs::path file = dir_ / "plain";
  write_file_atomically(file.string(), "x");
  const std::string out = (file / "run").string();
  try {
    write_run_outputs(out, sc, r);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(out));
  }
}

// --- trajectory.csv ------------------------------------------------------------------------

// Rigid bodies alone, 30 ms: a spinning sphere and a clump of two spheres dropped 1 mm onto a
// plane, and a free cylinder (it only translates: not a rock).
constexpr double kRockRadius = 0.1;     // [m]
constexpr double kRockDensity = 2700;   // [kg/m^3]
constexpr double kClumpMass = 30.0;     // [kg]
ScenarioSpec rocks_on_a_plane(bool with_rocks) {
  ScenarioSpec spec;
  spec.simulation.duration = 0.03;
  spec.output.history_interval = 2e-3;
  BodySpec ground;
  ground.name = "ground";
  ground.shape = BodyShapeSpec::Plane;
  ground.material = "soil";
  ground.normal = Vec3::UnitZ();
  spec.bodies.push_back(ground);
  BodySpec weight;
  weight.name = "weight";
  weight.shape = BodyShapeSpec::Cylinder;
  weight.material = "granite";
  weight.position = Vec3(-1.0, 0.0, 0.051);
  weight.axis = Vec3::UnitY();
  weight.radius = 0.05;
  weight.length = 0.2;
  weight.motion = BodyMotionSpec::Free;
  weight.mass = 5.0;
  spec.bodies.push_back(weight);
  if (with_rocks) {
    BodySpec sphere;
    sphere.name = "ball";
    sphere.shape = BodyShapeSpec::Sphere;
    sphere.material = "granite";
    sphere.position = Vec3(0.0, 0.0, kRockRadius + 0.001);
    sphere.radius = kRockRadius;
    sphere.motion = BodyMotionSpec::Free;
    sphere.density = kRockDensity;
    sphere.velocity = Vec3(0.5, 0.2, 0.0);
    sphere.angular_velocity = Vec3(1.0, -3.0, 2.0);
    spec.bodies.push_back(sphere);
    BodySpec clump;
    clump.name = "block";
    clump.shape = BodyShapeSpec::Clump;
    clump.material = "granite";
    clump.position = Vec3(1.0, 0.0, 0.081);
    clump.spheres = {{Vec3(-0.1, 0.0, 0.0), 0.08}, {Vec3(0.1, 0.0, 0.0), 0.08}};
    clump.motion = BodyMotionSpec::Free;
    clump.mass = kClumpMass;
    clump.velocity = Vec3(0.0, -0.3, 0.0);
    spec.bodies.push_back(clump);
  }
  ContactLawSpec law;
  law.material_a = "granite";
  law.material_b = "soil";
  law.stiffness = 1e7;
  law.restitution = 0.2;
  law.friction = 0.5;
  spec.contact_laws.push_back(law);
  return spec;
}

// Contacts on the colliders of body b.
int contacts_on(const Model& m, const State& s, std::size_t b) {
  const auto first = static_cast<ColliderId>(m.bond_count() + m.node_count() + m.body_first_collider[b]);
  const auto count = static_cast<ColliderId>(std::max<std::int32_t>(1, m.bodies[b].sphere_count));
  int n = 0;
  for (const Contact& c : s.contacts.active)
    n += (c.a >= first && c.a < first + count) || (c.b >= first && c.b < first + count);
  return n;
}

// [output] bond_history = false: no bond_history.csv in the folder nor in the written list.
TEST_F(WriteFile, NoBondHistoryWhenSwitchedOff) {
  ScenarioSpec spec = short_cantilever();
  spec.output.bond_history = false;
  const CompiledScenario sc = compile(spec);
  const RunResult r = run(sc);
  EXPECT_TRUE(r.bond_history.names.empty());
  EXPECT_TRUE(r.bond_history.values.empty());
  const std::vector<std::string> written = write_run_outputs(dir_.string(), sc, r);
  EXPECT_EQ(std::count(written.begin(), written.end(), "bond_history.csv"), 0);
  EXPECT_FALSE(fs::exists(dir_ / "bond_history.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "history.csv"));
}

TEST_F(WriteFile, TrajectoryOfEveryRockAtEveryHistoryRow) {
  const CompiledScenario sc = compile(rocks_on_a_plane(true));
  const RunResult r = run(sc);
  const std::vector<std::string> written = write_run_outputs(dir_.string(), sc, r);
  EXPECT_EQ(written, (std::vector<std::string>{"history.csv", "bonds.csv", "bond_history.csv",
                                                "trajectory.csv", "summary.json"}));
  const std::string text = read_text(dir_ / "trajectory.csv");
  EXPECT_EQ(text, trajectory_csv(r.trajectories));
  const std::vector<std::string> lines = lines_of(text);
  ASSERT_FALSE(lines.empty());
  // The header documented in docs/model.md (section 10) and io/outputs.hpp.
  EXPECT_EQ(lines[0],
            "time [s],body,x [m],y [m],z [m],vx [m/s],vy [m/s],vz [m/s],speed [m/s],wx [rad/s],"
            "wy [rad/s],wz [rad/s],kinetic_translation [J],kinetic_rotation [J],contacts [-],"
            "ground_z [m]");
  // One row per rock (the sphere and the clump, in model order; not the cylinder) and history row.
  const std::size_t rows = r.history.row_count();
  ASSERT_EQ(r.history.values.size(), rows * r.history.column_count());
  ASSERT_GT(rows, 10u);
  ASSERT_EQ(lines.size(), 1 + 2 * rows);
  const double ball_mass = kRockDensity * 4.0 / 3.0 * kPi * std::pow(kRockRadius, 3);
  for (std::size_t k = 0; k < 2 * rows; ++k) {
    const std::vector<std::string> cells = cells_of(lines[1 + k]);
    ASSERT_EQ(cells.size(), 16u) << lines[1 + k];
    const bool ball = k % 2 == 0;
    EXPECT_EQ(cells[1], ball ? "ball" : "block");
    EXPECT_EQ(to_double(cells[0]), r.history.at(k / 2, 0)) << "the history's time, row " << k / 2;
    const Vec3 v(to_double(cells[5]), to_double(cells[6]), to_double(cells[7]));
    const Vec3 w(to_double(cells[9]), to_double(cells[10]), to_double(cells[11]));
    const double mass = ball ? ball_mass : kClumpMass;
    EXPECT_NEAR(to_double(cells[8]), v.norm(), 1e-15 * (1.0 + v.norm()));
    EXPECT_NEAR(to_double(cells[12]), 0.5 * mass * v.squaredNorm(), 1e-12 * (1.0 + mass * v.squaredNorm()));
    if (ball) {  // 1/2 (2/5 m R^2) |w|^2
      EXPECT_NEAR(to_double(cells[13]), 0.2 * mass * kRockRadius * kRockRadius * w.squaredNorm(),
                  1e-12 * (1.0 + mass * w.squaredNorm()));
    }
    EXPECT_GE(to_double(cells[13]), 0.0);
    // The ground under the rock: the plane z = 0 of this scenario (docs/model.md, section 10).
    EXPECT_EQ(to_double(cells[15]), 0.0) << lines[1 + k];
  }
  // The first rows are the initial state: the given velocities and spin, nothing touching yet.
  const std::vector<std::string> first_ball = cells_of(lines[1]), first_block = cells_of(lines[2]);
  EXPECT_EQ(to_double(first_ball[0]), 0.0);
  EXPECT_EQ(to_double(first_ball[2]), 0.0);
  EXPECT_EQ(to_double(first_ball[5]), 0.5);
  EXPECT_EQ(to_double(first_ball[10]), -3.0);
  EXPECT_EQ(first_ball[14], "0");
  EXPECT_EQ(to_double(first_block[6]), -0.3);
  EXPECT_EQ(first_block[14], "0");
  // The last rows are the final state: both rocks have landed, the clump on its two spheres.
  const std::vector<std::string> last_ball = cells_of(lines[2 * rows - 1]);
  const std::vector<std::string> last_block = cells_of(lines[2 * rows]);
  EXPECT_EQ(to_double(last_ball[0]), r.final_state.time);
  EXPECT_EQ(to_double(last_ball[4]), r.final_state.body_position[2].z());
  EXPECT_EQ(std::stoi(last_ball[14]), contacts_on(sc.model, r.final_state, 2));
  EXPECT_EQ(std::stoi(last_block[14]), contacts_on(sc.model, r.final_state, 3));
  EXPECT_EQ(last_block[14], "2");
}

TEST_F(WriteFile, NoTrajectoryWithoutRocks) {
  // A free cylinder moves but does not turn: it is no rock.
  const CompiledScenario sc = compile(rocks_on_a_plane(false));
  const RunResult r = run(sc);
  EXPECT_TRUE(r.trajectories.empty());
  const std::vector<std::string> written = write_run_outputs(dir_.string(), sc, r);
  EXPECT_EQ(std::count(written.begin(), written.end(), "trajectory.csv"), 0);
  EXPECT_FALSE(fs::exists(dir_ / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "history.csv"));
}

}  // namespace
}  // namespace stemdem

namespace stemdem {
namespace {

// The scenario of a run with [[structures]] is written out expanded: generated_scenario.toml,
// which read from the run folder (its terrain's grid path rewritten relative to it) compiles and
// runs to the same bytes of history.csv. The example's three logs with cables to their stumps,
// settled for 0.1 s, run for 0.05 s.
TEST(GeneratedScenario, RunsFromTheRunFolderToTheSameHistory) {
  TempDir dir;
  ScenarioSpec spec = parse_scenario_file(std::string(STEMDEM_SOURCE_DIR) +
                                          "/examples/rockfall/felled_logs_settling.toml");
  spec.simulation.duration = 0.05;
  spec.simulation.settling_time = 0.1;
  spec.output.vtk_interval.reset();
  StructureSpec& fence = spec.structures.at(0);
  fence.attachment = AttachmentKind::Cable;
  fence.attachment_stiffness = 1e6;
  fence.attachment_breaking_force = 5e4;
  const CompiledScenario first = compile(spec);
  EXPECT_EQ(first.structure_count, 1u);
  EXPECT_EQ(first.model.cables.size(), 6u);  // both ends of each log
  const RunResult a = run(first);
  const std::string folder = dir.file("run");
  const std::vector<std::string> written = write_run_outputs(folder, first, a);
  EXPECT_NE(std::find(written.begin(), written.end(), "generated_scenario.toml"), written.end());
  const std::string generated = folder + "/generated_scenario.toml";
  const std::string text = read_text(generated);
  EXPECT_THAT(text, HasSubstr("name = \"fence_log1\""));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("\n[[structures]]")));
  const CompiledScenario second = compile(parse_scenario_file(generated));
  EXPECT_EQ(second.structure_count, 0u);
  ASSERT_TRUE(second.settling);
  EXPECT_EQ(second.settling->steps, first.settling->steps);
  const RunResult b = run(second);
  EXPECT_EQ(history_csv(b.history), read_text(folder + "/history.csv"));
  const nlohmann::json summary = nlohmann::json::parse(read_text(folder + "/summary.json"));
  EXPECT_EQ(summary["settling"]["steps"], first.settling->steps);
  EXPECT_DOUBLE_EQ(summary["settling"]["kinetic_energy"].get<double>(), first.settling->kinetic_energy);
}

// Without [[structures]], no generated scenario (and no settling entry).
TEST(GeneratedScenario, NoneWithoutStructures) {
  TempDir dir;
  const CompiledScenario sc = compile(short_cantilever());
  const std::vector<std::string> written = write_run_outputs(dir.file("run"), sc, run(sc));
  EXPECT_EQ(std::find(written.begin(), written.end(), "generated_scenario.toml"), written.end());
  EXPECT_FALSE(nlohmann::json::parse(read_text(dir.file("run/summary.json"))).contains("settling"));
}

}  // namespace
}  // namespace stemdem
