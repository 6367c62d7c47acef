// Campaigns end to end (campaign/campaign.cpp through `stemdem campaign`): the result table does
// not depend on who ran the samples (1 or 2 workers, 3 MPI ranks, 3 shards merged), a killed
// campaign resumes to the same table running only what was missing, a torn ledger line is cut, and
// bad campaign files are refused before any sample runs. The samples are drop-weight impacts of
// examples/drop_weight_impact.toml (about 0.05 s each).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <fmt/format.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "campaign/mpi.hpp"
#include "campaign/parse.hpp"
#include "campaign/prepare.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using stemdem::test::example_path;
using stemdem::test::lines_of;
using stemdem::test::Outcome;
using stemdem::test::read_text;
using stemdem::test::replaced;
using stemdem::test::run_stemdem;
using stemdem::test::TempDir;
using stemdem::test::write_text;

// Random draws of the drop height and a normal scatter of MOR: some samples break the stem.
std::string campaign_text(int samples) {
  return R"([campaign]
name = "drops"
scenario = ")" + example_path("drop_weight_impact.toml").string() + R"("
method = "random"
samples = )" + std::to_string(samples) + R"(
seed = 7
outputs = ["failure", "broken_bonds", "bodies.impactor.energy_transferred", "peak_load", "first_failure_time"]

[[inputs]]
name = "height"
path = "bodies.impactor.drop_height"
distribution = "uniform"
min = 0.3
max = 1.2

[[inputs]]
name = "mor"
path = "materials.fresh_spruce.modulus_of_rupture"
distribution = "normal"
mean = 51e6
sd = 6e6
min = 35e6
max = 67e6

[[binning]]
input = "height"
edges = [0.3, 0.6, 0.9, 1.2]
)";
}

// mpirun as root (CI) must be told; in the sanitizer build LeakSanitizer would report OpenMPI's
// own allocations (no stemdem frame in them), so leaks are not checked under mpirun.
const std::vector<std::string> kMpiEnvironment = {"OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1",
                                                  "ASAN_OPTIONS=detect_leaks=0"};

class Campaign : public ::testing::Test {
 protected:
  Outcome stemdem(const std::vector<std::string>& args) const { return run_stemdem(dir_, args); }
  fs::path write_campaign(const std::string& text, const std::string& name = "drops.toml") const {
    write_text(dir_ / name, text);
    return dir_ / name;
  }
  // The data rows of a ledger (its header line left out).
  std::vector<std::string> ledger_rows(const fs::path& folder) const {
    auto lines = lines_of(read_text(folder / "samples.jsonl"));
    if (!lines.empty()) lines.erase(lines.begin());
    return lines;
  }
  const TempDir temp_;
  const fs::path dir_ = temp_.path();
};

TEST_F(Campaign, TheTableIsTheSameWhateverRanTheSamples) {
  const fs::path file = write_campaign(campaign_text(12));
  const Outcome one = stemdem({"campaign", file.string(), "--out", "one", "--jobs", "1"});
  ASSERT_EQ(one.exit_code(), 0) << one.err;
  EXPECT_THAT(one.out, HasSubstr("12 of 12 recorded, 12 ok, 0 failed"));
  const Outcome two = stemdem({"campaign", file.string(), "--out", "two", "--jobs", "2", "--quiet"});
  ASSERT_EQ(two.exit_code(), 0) << two.err;
  for (const char* shard : {"1/3", "2/3", "3/3"}) {
    const Outcome s = stemdem({"campaign", file.string(), "--out", "sharded", "--shard", shard, "-q"});
    ASSERT_EQ(s.exit_code(), 0) << s.err;
  }
  EXPECT_EQ(lines_of(read_text(dir_ / "sharded/shard-2-of-3/results.csv")).size(), 1u + 4u)
      << "shard 2 of 3 holds the samples 1, 4, 7, 10";
  const Outcome merged = stemdem({"campaign", "merge", file.string(), "--out", "sharded"});
  ASSERT_EQ(merged.exit_code(), 0) << merged.err;

  const std::string table = read_text(dir_ / "one/results.csv");
  ASSERT_EQ(lines_of(table).size(), 13u);
  EXPECT_EQ(read_text(dir_ / "two/results.csv"), table);
  EXPECT_EQ(read_text(dir_ / "sharded/results.csv"), table);
  EXPECT_EQ(read_text(dir_ / "two/campaign.json"), read_text(dir_ / "one/campaign.json"));
  EXPECT_EQ(read_text(dir_ / "sharded/campaign.json"), read_text(dir_ / "one/campaign.json"));
  // Both classes occur, so that the table is not trivially the same.
  EXPECT_THAT(table, HasSubstr(",broken,"));
  EXPECT_THAT(table, HasSubstr(",intact,"));

}

TEST_F(Campaign, ThreeMpiRanksGiveTheSameTableAsOneProcess) {
  if (!stemdem::mpi_built()) GTEST_SKIP() << "built without MPI (-DSTEMDEM_MPI=OFF, or no OpenMPI)";
  const fs::path file = write_campaign(campaign_text(12));
  const Outcome one = stemdem({"campaign", file.string(), "--out", "one", "--jobs", "1", "-q"});
  ASSERT_EQ(one.exit_code(), 0) << one.err;
  const std::string table = read_text(dir_ / "one/results.csv");
  const Outcome mpi = stemdem::test::finish(stemdem::test::spawn_program(
      dir_, "/usr/bin/mpirun",
      {"--oversubscribe", "-n", "3", STEMDEM_BINARY, "campaign", file.string(), "--out", "mpi"}, kMpiEnvironment));
  ASSERT_EQ(mpi.exit_code(), 0) << mpi.out << mpi.err;
  EXPECT_THAT(mpi.out, HasSubstr("on each of 3 MPI ranks"));
  EXPECT_EQ(read_text(dir_ / "mpi/results.csv"), table);
  EXPECT_EQ(read_text(dir_ / "mpi/campaign.json"), read_text(dir_ / "one/campaign.json"));
  // The work was shared: the timings name more than one process.
  std::set<std::string> processes;
  for (const auto& line : lines_of(read_text(dir_ / "mpi/timings.csv")))
    if (line.rfind("index", 0) != 0) {
      const auto worker = line.substr(line.rfind(',') + 1);
      processes.insert(worker.substr(0, worker.rfind('/')));
    }
  EXPECT_GE(processes.size(), 2u);
}

TEST_F(Campaign, AKilledCampaignResumesToTheSameTableRunningOnlyWhatWasMissing) {
  const int samples = 40;
  const fs::path file = write_campaign(campaign_text(samples));
  const Outcome whole = stemdem({"campaign", file.string(), "--out", "whole", "-j", "1", "-q"});
  ASSERT_EQ(whole.exit_code(), 0) << whole.err;

  const auto child = stemdem::test::spawn_stemdem(dir_, {"campaign", file.string(), "--out", "killed", "-j", "1", "-q"});
  // Killed once a few samples are recorded, well before the end.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(dir_ / "killed/samples.jsonl") && ledger_rows(dir_ / "killed").size() >= 5) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(child.pid, SIGKILL);
  const Outcome killed = stemdem::test::finish(child);
  ASSERT_TRUE(WIFSIGNALED(killed.status)) << "it ended before it was killed: " << killed.err;
  const auto before = ledger_rows(dir_ / "killed");
  ASSERT_GE(before.size(), 5u);
  ASSERT_LT(before.size(), static_cast<std::size_t>(samples));
  EXPECT_FALSE(fs::exists(dir_ / "killed/results.csv"));

  const Outcome resumed = stemdem({"campaign", file.string(), "--out", "killed", "-j", "1"});
  ASSERT_EQ(resumed.exit_code(), 0) << resumed.err;
  EXPECT_THAT(resumed.out, HasSubstr(fmt::format("{} sample(s) recorded before, {} run now", before.size(),
                                                 samples - static_cast<int>(before.size()))));
  EXPECT_EQ(read_text(dir_ / "killed/results.csv"), read_text(dir_ / "whole/results.csv"));
  EXPECT_EQ(read_text(dir_ / "killed/campaign.json"), read_text(dir_ / "whole/campaign.json"));
  // Each sample ran once: the records from before the kill are kept as they were.
  const auto after = ledger_rows(dir_ / "killed");
  ASSERT_EQ(after.size(), static_cast<std::size_t>(samples));
  for (std::size_t i = 0; i < before.size(); ++i) EXPECT_EQ(after[i], before[i]);

  // Rerun once more: nothing is left to run, and the table stays.
  const Outcome again = stemdem({"campaign", file.string(), "--out", "killed"});
  ASSERT_EQ(again.exit_code(), 0) << again.err;
  EXPECT_THAT(again.out, HasSubstr(fmt::format("{} sample(s) recorded before, 0 run now", samples)));
}

TEST_F(Campaign, CtrlCStopsItKeepingWhatIsDoneAndTheRerunFinishesIt) {
  const int samples = 40;
  const fs::path file = write_campaign(campaign_text(samples));
  const auto child = stemdem::test::spawn_stemdem(dir_, {"campaign", file.string(), "--out", "c", "-j", "2", "-q"});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(dir_ / "c/samples.jsonl") && ledger_rows(dir_ / "c").size() >= 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(child.pid, SIGINT);
  const Outcome stopped = stemdem::test::finish(child);
  ASSERT_EQ(stopped.exit_code(), 130) << stopped.err;
  EXPECT_THAT(stopped.err, HasSubstr("run the same command again to run the rest"));
  const auto json = nlohmann::json::parse(read_text(dir_ / "c/campaign.json"));
  const long recorded = json["counts"]["recorded"].get<long>();
  EXPECT_EQ(static_cast<std::size_t>(recorded), ledger_rows(dir_ / "c").size())
      << "the files of what is done are written, the running samples dropped";
  EXPECT_LT(recorded, samples);
  const Outcome resumed = stemdem({"campaign", file.string(), "--out", "c", "-j", "2"});
  ASSERT_EQ(resumed.exit_code(), 0) << resumed.err;
  EXPECT_THAT(resumed.out, HasSubstr(fmt::format("{} run now", samples - recorded)));
  const Outcome whole = stemdem({"campaign", file.string(), "--out", "whole", "-q"});
  ASSERT_EQ(whole.exit_code(), 0) << whole.err;
  EXPECT_EQ(read_text(dir_ / "c/results.csv"), read_text(dir_ / "whole/results.csv"));
}

TEST_F(Campaign, ATornLastLineOfTheLedgerIsCutAndItsSampleRunsAgain) {
  const fs::path file = write_campaign(campaign_text(6));
  ASSERT_EQ(stemdem({"campaign", file.string(), "--out", "c", "-q"}).exit_code(), 0);
  const std::string table = read_text(dir_ / "c/results.csv");
  // A kill in the middle of the last write: half of the last line, no newline.
  std::string ledger = read_text(dir_ / "c/samples.jsonl");
  ledger.pop_back();
  const std::size_t last = ledger.rfind('\n') + 1;
  write_text(dir_ / "c/samples.jsonl", ledger.substr(0, last + (ledger.size() - last) / 2));
  const Outcome o = stemdem({"campaign", file.string(), "--out", "c"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  EXPECT_THAT(o.err, HasSubstr("ended in a torn line"));
  EXPECT_THAT(o.out, HasSubstr("5 sample(s) recorded before, 1 run now"));
  EXPECT_EQ(read_text(dir_ / "c/results.csv"), table);
}

TEST_F(Campaign, AFolderOfAnotherCampaignIsRefused) {
  const fs::path file = write_campaign(campaign_text(3));
  ASSERT_EQ(stemdem({"campaign", file.string(), "--out", "c", "-q"}).exit_code(), 0);
  write_campaign(replaced(campaign_text(3), "seed = 7", "seed = 8"));
  const Outcome o = stemdem({"campaign", file.string(), "--out", "c"});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("samples.jsonl: holds the samples of another campaign"));
}

TEST_F(Campaign, ASampleThatFailsIsRecordedWithItsErrorAndTheOthersRun) {
  // An unbounded normal drop height: some draws are negative, which the scenario refuses.
  std::string text = replaced(campaign_text(20), "distribution = \"uniform\"\nmin = 0.3\nmax = 1.2",
                              "distribution = \"normal\"\nmean = 0.2\nsd = 0.3");
  text = replaced(text, "[[binning]]\ninput = \"height\"\nedges = [0.3, 0.6, 0.9, 1.2]\n", "");
  const fs::path file = write_campaign(text);
  const Outcome o = stemdem({"campaign", file.string(), "--out", "c"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  EXPECT_THAT(o.err, HasSubstr("sample(s) failed"));
  const auto json = nlohmann::json::parse(read_text(dir_ / "c/campaign.json"));
  const long failed = json["counts"]["failed"].get<long>();
  EXPECT_GT(failed, 0);
  EXPECT_LT(failed, 20);
  EXPECT_EQ(json["counts"]["ok"].get<long>() + failed, 20);
  ASSERT_FALSE(json["failures"].empty());
  EXPECT_EQ(json["failures"][0]["status"], "input_error");
  EXPECT_THAT(json["failures"][0]["error"].get<std::string>(), HasSubstr("drop_height"));
  EXPECT_THAT(read_text(dir_ / "c/results.csv"), HasSubstr(",input_error,"));
}

TEST_F(Campaign, ASetValueReachesEverySample) {
  std::string text = replaced(campaign_text(3), "[[inputs]]", "[set]\n\"simulation.duration\" = 0.004\n\n[[inputs]]");
  text = replaced(text, "\"first_failure_time\"]", "\"first_failure_time\", \"end_time\"]");
  const fs::path file = write_campaign(text);
  const Outcome o = stemdem({"campaign", file.string(), "--out", "c", "-q"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  const auto rows = lines_of(read_text(dir_ / "c/results.csv"));
  ASSERT_EQ(rows.size(), 4u);
  // end_time is the duration of [set] (to the step count's rounding up), not the base's 0.03 s.
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto cells = stemdem::test::cells_of(rows[i]);
    ASSERT_EQ(cells.size(), 12u) << rows[i];
    EXPECT_NEAR(std::stod(cells[9]), 0.004, 1e-5) << rows[i];
  }
}

// Every example campaign passes its checks against its base scenario (through the library: the
// checks alone, no sample runs).
TEST(ExampleCampaigns, AllPassTheirChecks) {
  int count = 0;
  for (const auto& e : fs::directory_iterator(example_path("campaigns"))) {
    if (e.path().extension() != ".toml") continue;
    const std::string text = read_text(e.path());
    EXPECT_NO_THROW((void)stemdem::prepare_campaign(stemdem::parse_campaign(text, e.path().string()), text))
        << e.path();
    ++count;
  }
  EXPECT_GE(count, 2);
}

// The drop-weight grid: a stem broken at (height, MOR) is broken from any greater height on a
// stem no stronger (the energy to break a stem grows with its strength).
TEST_F(Campaign, TheDropWeightGridBreaksMonotonically) {
  const Outcome o = stemdem({"campaign", example_path("campaigns/drop_weight_breaking.toml").string(),
                             "--out", "grid", "-q"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  struct Row {
    double height, mor;
    bool broken;
  };
  std::vector<Row> rows;
  for (const auto& line : lines_of(read_text(dir_ / "grid/results.csv"))) {
    const auto cells = stemdem::test::cells_of(line);
    if (cells[0] == "index") continue;
    ASSERT_EQ(cells.back(), "") << line;
    rows.push_back({std::stod(cells[2]), std::stod(cells[3]), cells[4] == "broken"});
  }
  ASSERT_EQ(rows.size(), 24u);
  int broken = 0;
  for (const Row& a : rows) {
    broken += a.broken ? 1 : 0;
    for (const Row& b : rows)
      if (a.broken && b.height >= a.height && b.mor <= a.mor)
        EXPECT_TRUE(b.broken) << "broken at h = " << a.height << " m, MOR = " << a.mor << " Pa, but not at h = "
                              << b.height << ", MOR = " << b.mor;
  }
  EXPECT_GT(broken, 0);
  EXPECT_LT(broken, 24) << "the grid spans the threshold";
}

struct BadCampaign {
  std::string name, from, to;
  std::vector<std::string> expected;  // in the message
};

void PrintTo(const BadCampaign& c, std::ostream* os) { *os << c.name; }

class CampaignRefuses : public Campaign, public ::testing::WithParamInterface<BadCampaign> {};

TEST_P(CampaignRefuses, BeforeAnySampleRuns) {
  const BadCampaign& c = GetParam();
  const fs::path file = write_campaign(replaced(campaign_text(5), c.from, c.to));
  const Outcome o = stemdem({"campaign", file.string(), "--out", "c"});
  EXPECT_EQ(o.exit_code(), 2) << o.out << o.err;
  for (const auto& e : c.expected) EXPECT_THAT(o.err, HasSubstr(e));
  EXPECT_FALSE(fs::exists(dir_ / "c/samples.jsonl")) << "no sample may run";
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CampaignRefuses,
    ::testing::Values(
        BadCampaign{"PathNotInTheScenario", "path = \"bodies.impactor.drop_height\"",
                    "path = \"bodies.impactor.drop_heigth\"",
                    {"drops.toml:", "inputs[0].path", "no key 'drop_heigth'", "did you mean 'drop_height'"}},
        BadCampaign{"EntryNotInTheScenario", "path = \"bodies.impactor.drop_height\"",
                    "path = \"bodies.hammer.drop_height\"",
                    {"inputs[0].path", "no entry named 'hammer'"}},
        BadCampaign{"ValueOutOfTheKeysRange", "min = 35e6", "min = -5e6",
                    {"inputs[1]", "its value -5000000", "modulus_of_rupture"}},
        BadCampaign{"UnknownOutput", "\"peak_load\"", "\"peak_lod\"",
                    {"campaign.outputs[3]", "did you mean 'peak_load'"}},
        BadCampaign{"UnknownStemInAnOutput", "\"peak_load\"", "\"stems.trunk.plastic\"",
                    {"campaign.outputs[3]", "the energy per stem needs a rock"}},
        BadCampaign{"UnknownKey", "seed = 7", "sed = 7", {"drops.toml:", "sed"}},
        BadCampaign{"UniformWithoutMax", "max = 1.2\n", "", {"inputs[0].max", "missing"}},
        BadCampaign{"BinningOfNoInput", "input = \"height\"", "input = \"heigth\"",
                    {"binning[0].input", "height"}},
        BadCampaign{"WordForANumber", "distribution = \"normal\"\nmean = 51e6\nsd = 6e6\nmin = 35e6\nmax = 67e6",
                    "distribution = \"choice\"\nchoices = [\"high\", \"low\"]",
                    {"inputs[1].path", "a number in the base scenario, but the input draws words"}},
        BadCampaign{"SetPathNotInTheScenario", "[[inputs]]", "[set]\n\"simulation.durration\" = 1.0\n\n[[inputs]]",
                    {"set.\"simulation.durration\"", "did you mean 'duration'"}},
        BadCampaign{"SetValueOutOfRange", "[[inputs]]", "[set]\n\"simulation.duration\" = -1.0\n\n[[inputs]]",
                    {"set.\"simulation.duration\"", "does not fit the base scenario"}},
        BadCampaign{"MissingScenario", "drop_weight_impact.toml", "no_such_file.toml",
                    {"campaign.scenario", "no_such_file.toml"}}),
    [](const ::testing::TestParamInfo<BadCampaign>& info) { return info.param.name; });

TEST_F(Campaign, ByDefaultItRunsAWorkerOnEachCoreItMayUse) {
  const fs::path file = write_campaign(campaign_text(2));
  // taskset leaves it one core, as SLURM's --cpus-per-task=1 would.
  const Outcome o = stemdem::test::finish(stemdem::test::spawn_program(
      dir_, "/usr/bin/taskset", {"-c", "0", STEMDEM_BINARY, "campaign", file.string(), "--out", "c"}));
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr(", 1 worker(s); writing to"));
}

TEST_F(Campaign, ABadShardIsRefused) {
  const fs::path file = write_campaign(campaign_text(3));
  for (const char* shard : {"0/3", "4/3", "2", "1/0", "a/b"}) {
    const Outcome o = stemdem({"campaign", file.string(), "--shard", shard});
    EXPECT_EQ(o.exit_code(), 2) << shard;
    EXPECT_THAT(o.err, HasSubstr("--shard")) << shard;
  }
}

TEST_F(Campaign, MergeNamesTheShardsThatAreIncomplete) {
  const fs::path file = write_campaign(campaign_text(6));
  ASSERT_EQ(stemdem({"campaign", file.string(), "--out", "s", "--shard", "1/2", "-q"}).exit_code(), 0);
  const Outcome o = stemdem({"campaign", "merge", file.string(), "--out", "s"});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("shard(s) 2/2 (not run) incomplete"));
}

}  // namespace
