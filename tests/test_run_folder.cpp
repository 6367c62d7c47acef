// Tests of a run into a folder (io/run_folder.hpp), the library form of `stemdem run`: the files
// it writes and lists, the manifest, resuming, and the input errors of a request.
#include "io/run_folder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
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

TEST(FolderRun, ANewRunRemovesEveryFileOfAnEarlierRunAndKeepsTheUsersOwn) {
  const TempDir dir;
  const fs::path out = dir.path();
  // What an earlier run (with a probe, rocks and ParaView frames) and `stemdem plot` left.
  for (const char* stale : {"shape_at_peak.csv", "trajectory.csv", "checkpoint.bin",
                            "load_deflection.png", "generated_scenario.toml"})
    test::write_text(out / stale, "stale");
  fs::create_directories(out / "paraview");
  test::write_text(out / "paraview" / "stems_000012.vtp", "stale");
  test::write_text(out / "notes.txt", "the user's own");
  const FolderRunResult r = FolderRun(new_run(out)).run();
  for (const char* stale : {"shape_at_peak.csv", "trajectory.csv", "checkpoint.bin",
                            "load_deflection.png", "generated_scenario.toml", "paraview"}) {
    if (std::find(r.written.begin(), r.written.end(), stale) != r.written.end())
      EXPECT_NE(test::read_text(out / stale), "stale") << stale << " written anew";
    else
      EXPECT_FALSE(fs::exists(out / stale)) << stale << " of the earlier run is still there";
  }
  EXPECT_EQ(test::read_text(out / "notes.txt"), "the user's own");
  for (const std::string& f : r.written) EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
}

TEST(FolderRun, ASecondRunIntoAFolderInUseIsRefused) {
  const TempDir dir;
  // Another process's run holds the folder's lock (flock locks are per open file description).
  const int fd = ::open(dir.path().c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  try {
    FolderRun(new_run(dir.path())).run();
    ADD_FAILURE() << "a second run into a locked folder was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "--out");
    EXPECT_THAT(e.what(), HasSubstr("another stemdem run is writing into this folder"));
  }
  EXPECT_FALSE(fs::exists(dir.path() / "manifest.json")) << "nothing of the refused run written";
  ::close(fd);
  EXPECT_NO_THROW(FolderRun(new_run(dir.path())).run()) << "free again once the first one ends";
}

TEST(FolderRun, AnOutFolderThatCannotBeUsedIsAnInputErrorOfOut) {
  const TempDir dir;
  test::write_text(dir.path() / "file", "a regular file");
  try {
    FolderRun(new_run(dir.path() / "file" / "out")).run();
    ADD_FAILURE() << "a folder under a regular file was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "--out");
    EXPECT_THAT(e.what(), HasSubstr("cannot use"));
  }
}

// A write that fails (here: a file size limit, as a full disk does) ends the run with the error,
// and the manifest says so instead of "running".
TEST(FolderRun, AFailedWriteLeavesAManifestThatSaysSo) {
  const TempDir dir;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);  // the write fails with EFBIG instead of killing the process
    const rlimit limit{16 * 1024, 16 * 1024};  // [bytes] the manifest fits, history.csv does not
    ::setrlimit(RLIMIT_FSIZE, &limit);
    FolderRunRequest request = new_run(dir.path());
    try {
      FolderRun(request).run();
    } catch (const std::exception&) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3) << "the run reported the failed write";
  const auto manifest = nlohmann::json::parse(test::read_text(dir.path() / "manifest.json"));
  EXPECT_THAT(manifest["status"].get<std::string>(), HasSubstr("failed: cannot write"));
  EXPECT_FALSE(manifest["end_time"].is_null());
}

}  // namespace
}  // namespace stemdem
