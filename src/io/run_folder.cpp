#include "io/run_folder.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"
#include "io/csv.hpp"
#include "io/manifest.hpp"
#include "io/outputs.hpp"
#include "io/vtk_recorder.hpp"
#include "scenario/default_scenario.hpp"
#include "scenario/parse.hpp"

namespace stemdem {

namespace fs = std::filesystem;

namespace {

// Two runs into one folder at once would interleave their files: the folder is locked (flock on
// the folder itself, so no lock file is left behind; released when the process ends, however it
// ends) for the time of a run, and a second run is refused.
class FolderLock {
 public:
  explicit FolderLock(const std::string& dir) : fd_(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {
    if (fd_ < 0)
      throw InputError(SourceLocation{}, "--out",
                       fmt::format("cannot open the run folder '{}': {}", dir, std::strerror(errno)));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      ::close(fd_);
      throw InputError(SourceLocation{dir, 0, 0}, "--out",
                       error == EWOULDBLOCK
                           ? std::string("another stemdem run is writing into this folder; "
                                         "wait for it to end or choose another --out")
                           : fmt::format("cannot lock the run folder: {}", std::strerror(error)));
    }
  }
  ~FolderLock() { ::close(fd_); }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_;
};

}  // namespace

FolderRun::FolderRun(FolderRunRequest request) : request_(std::move(request)) {
  const std::string& dir = request_.dir;
  // The scenario text (kept in DIR/scenario.toml, hashed into checkpoints) and its name.
  if (request_.resume) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      throw InputError(SourceLocation{dir, 0, 0}, "", "cannot resume: no such run folder");
    const std::string scenario_copy = (fs::path(dir) / "scenario.toml").string();
    text_ = read_scenario_text(scenario_copy);
    checkpoint_ = read_checkpoint(checkpoint_path(), text_, scenario_copy);
    file_ = checkpoint_->info.scenario_file;
  } else {
    text_ = request_.scenario_text;
    file_ = request_.scenario_file;
  }
  scenario_ = compile(parse_scenario(text_, file_), CompileOptions{request_.max_memory});
  if (checkpoint_) check_snapshot_fits(scenario_, checkpoint_->snapshot, checkpoint_path());
  // The interval: the request's, else that of the run resumed, else the scenario's.
  interval_ = scenario_.spec.output.checkpoint_interval;
  if (checkpoint_ && checkpoint_->info.checkpoint_interval > 0.0)
    interval_ = checkpoint_->info.checkpoint_interval;
  if (request_.checkpoint_interval) {
    const double t = *request_.checkpoint_interval;
    if (!(t > 0.0) || !std::isfinite(t))
      throw InputError(SourceLocation{}, "--checkpoint-interval",
                       fmt::format("got {}, expected a number > 0 [s]", t));
    interval_ = t;
  }
}

std::string FolderRun::checkpoint_path() const {
  return (fs::path(request_.dir) / kCheckpointFileName).string();
}

FolderRunResult FolderRun::run(std::function<void(const Progress&)> on_progress,
                               const volatile std::sig_atomic_t* stop_requested,
                               StepProfile* profile) {
  const std::string& dir = request_.dir;
  const std::string checkpoint_file = checkpoint_path();
  // The run folder: the scenario used, the manifest, nothing of an earlier run.
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec))
    throw InputError(SourceLocation{}, "--out",
                     fmt::format("cannot use '{}' as the run folder: {}", dir,
                                 ec ? ec.message() : "it is not a folder"));
  const FolderLock lock(dir);
  remove_interrupted_writes(dir);  // a killed run's half-written files
  if (!checkpoint_) {
    for (const char* name : kRunFolderFiles) fs::remove(fs::path(dir) / name, ec);
    fs::remove_all(fs::path(dir) / "paraview", ec);
    write_file_atomically((fs::path(dir) / "scenario.toml").string(), text_);
    // The built-in default's grid beside it, so that DIR/scenario.toml runs as it is.
    if (file_ == kDefaultScenarioName)
      for (const BuiltInFile& f : default_scenario_files())
        write_file_atomically((fs::path(dir) / std::string(f.name)).string(), std::string(f.text));
  }
  RunManifest manifest;
  manifest.scenario_file = file_;
  manifest.checkpoint_interval = interval_;
  manifest.start_time = iso8601_utc_now();
  manifest.command_line = request_.command_line;
  if (checkpoint_) {
    manifest.resumed = true;
    manifest.resumed_from_step = checkpoint_->snapshot.state.step;
    manifest.resumed_from_time = checkpoint_->snapshot.state.time;
  }
  write_manifest(dir, scenario_, manifest);

  RunOptions options;
  options.on_progress = std::move(on_progress);
  options.checkpoint_interval = interval_.value_or(0.0);
  const double interval = interval_.value_or(0.0);
  options.on_checkpoint = [&](const RunSnapshot& snapshot) {
    write_checkpoint(checkpoint_file, snapshot, text_, file_, interval);
  };
  options.stop_requested = stop_requested;
  options.profile = profile;
  FolderRunResult out;
  try {
    // [output] vtk_interval: the ParaView series in DIR/paraview.
    out.result = checkpoint_ ? run_with_paraview(scenario_, dir, std::move(checkpoint_->snapshot), options)
                             : run_with_paraview(scenario_, dir, options);
    out.written = write_run_outputs(dir, scenario_, out.result);
  } catch (const std::exception& e) {
    manifest.status = fmt::format("failed: {}", e.what());
    manifest.end_time = iso8601_utc_now();
    try {
      write_manifest(dir, scenario_, manifest);
    } catch (const std::exception&) {
      // A full disk: no room for a new file, but the manifest's own blocks can take it.
      try {
        write_manifest(dir, scenario_, manifest, /*in_place=*/true);
      } catch (const std::exception&) {  // the first error is the one to report
      }
    }
    throw;
  }
  const RunResult& r = out.result;
  manifest.status = r.interrupted              ? "interrupted"
                    : r.stopped_after_failure ? "stopped after failure"
                                              : "completed";
  manifest.end_time = iso8601_utc_now();
  write_manifest(dir, scenario_, manifest);
  out.written.emplace_back("manifest.json");
  out.written.emplace_back("scenario.toml");
  if (interval_ || r.interrupted) out.written.emplace_back(kCheckpointFileName);
  return out;
}

}  // namespace stemdem
