// Tests of a run into a folder (io/run_folder.hpp), the library form of `stemdem run`: the files
// it writes and lists, the manifest, resuming, and the input errors of a request.
#include "io/run_folder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/error.hpp"

#include "physics_fixtures.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using test::kSmallScenario;
using test::TempDir;

FolderRunRequest new_run(const fs::path& dir) {
  FolderRunRequest request;
  request.dir = dir.string();
  request.scenario_text = kSmallScenario;
  request.scenario_file = "small.toml";
  return request;
}

TEST(FolderRun, WritesAndListsEveryFileWithAManifestOfTheCompletedRun) {
  const TempDir dir;
  FolderRun folder(new_run(dir.path() / "out"));
  const FolderRunResult out = folder.run();
  EXPECT_FALSE(out.result.interrupted);
  EXPECT_THAT(out.written, testing::IsSupersetOf({"history.csv", "bonds.csv", "summary.json",
                                                  "manifest.json", "scenario.toml"}));
  for (const std::string& f : out.written) EXPECT_TRUE(fs::is_regular_file(dir.path() / "out" / f)) << f;
  EXPECT_EQ(test::read_text(dir.path() / "out" / "scenario.toml"), kSmallScenario);
  const auto manifest = nlohmann::json::parse(test::read_text(dir.path() / "out" / "manifest.json"));
  EXPECT_EQ(manifest["status"], "completed");
  EXPECT_EQ(manifest["scenario_file"], "small.toml");
}

TEST(FolderRun, ACheckpointIntervalWritesACheckpointAndAResumeOfTheFinishedRunKeepsItsOutputs) {
  const TempDir dir;
  FolderRunRequest request = new_run(dir.path());
  request.checkpoint_interval = 2e-3;
  const FolderRunResult first = FolderRun(request).run();
  EXPECT_THAT(first.written, testing::Contains("checkpoint.bin"));
  // Resuming a finished run continues from its last checkpoint (the end) to the same outputs.
  FolderRunRequest again;
  again.dir = dir.path().string();
  again.resume = true;
  FolderRun resumed(again);
  ASSERT_NE(resumed.checkpoint(), nullptr);
  EXPECT_EQ(resumed.checkpoint_interval(), 2e-3);
  const std::string history = test::read_text(dir.path() / "history.csv");
  resumed.run();
  EXPECT_EQ(test::read_text(dir.path() / "history.csv"), history);
}

TEST(FolderRun, BadRequestsAreInputErrorsNamingTheProblem) {
  const TempDir dir;
  FolderRunRequest missing;
  missing.dir = (dir.path() / "nowhere").string();
  missing.resume = true;
  try {
    FolderRun run(missing);
    FAIL() << "a resume of a missing folder was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no such run folder"));
  }
  FolderRunRequest interval = new_run(dir.path());
  interval.checkpoint_interval = -1.0;
  try {
    FolderRun run(interval);
    FAIL() << "a negative checkpoint interval was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--checkpoint-interval"));
  }
  EXPECT_FALSE(fs::exists(dir.path() / "manifest.json"));  // nothing written before run()
}

}  // namespace
}  // namespace stemdem
