#pragma once
// A run into a folder, as `stemdem run` does it, for every caller (the command line, campaigns,
// the Python API): the scenario kept as DIR/scenario.toml, DIR/manifest.json written when the run
// starts and again when it ends (also when it fails), the ParaView series, checkpoints
// (DIR/checkpoint.bin) and the outputs of io/outputs.hpp. A resumed run continues DIR's
// checkpoint with DIR/scenario.toml and ends with the files of the uninterrupted run.
#include <csignal>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/checkpoint.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

struct FolderRunRequest {
  std::string dir;            // the run folder (created if needed)
  bool resume = false;        // continue DIR/checkpoint.bin with DIR/scenario.toml
  // A new run: the scenario's TOML and its name for messages and outputs (a path, or the
  // built-in's name). Ignored when resuming.
  std::string scenario_text;
  std::string scenario_file;
  // Simulated time between checkpoints [s]; absent: that of the resumed run, else the scenario's.
  std::optional<double> checkpoint_interval;
  // [bytes] the memory the model may need (--max-memory); absent: what the machine has available.
  std::optional<double> max_memory;
  std::string command_line;   // for the manifest
};

struct FolderRunResult {
  RunResult result;
  std::vector<std::string> written;  // the files written into the folder, in order
};

// Reads and compiles the scenario (and for a resume checks the checkpoint against it) on
// construction, so that a caller can report what will run; run() then does the run. Input
// problems throw InputError naming the file, the key or the option.
class FolderRun {
 public:
  explicit FolderRun(FolderRunRequest request);
  const FolderRunRequest& request() const { return request_; }
  const CompiledScenario& scenario() const { return scenario_; }
  const std::string& scenario_file() const { return file_; }
  // The checkpoint being resumed (null for a new run).
  const Checkpoint* checkpoint() const { return checkpoint_ ? &*checkpoint_ : nullptr; }
  std::optional<double> checkpoint_interval() const { return interval_; }
  std::string checkpoint_path() const;
  // Runs into the folder. on_progress and stop_requested as in RunOptions. Once only.
  FolderRunResult run(std::function<void(const Progress&)> on_progress = {},
                      const volatile std::sig_atomic_t* stop_requested = nullptr,
                      StepProfile* profile = nullptr);

 private:
  FolderRunRequest request_;
  std::string text_, file_;
  std::optional<Checkpoint> checkpoint_;
  CompiledScenario scenario_;
  std::optional<double> interval_;
};

}  // namespace stemdem
