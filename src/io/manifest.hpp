#pragma once
// manifest.json of a run directory: what ran (version, git revision, scenario, time step,
// threads), where and when (host, start and end time in ISO 8601 UTC), how it ended, and whether
// it was resumed from a checkpoint. Written atomically when a run starts (status "running") and
// again when it ends, also when it fails.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "scenario/compile.hpp"

namespace stemdem {

struct RunManifest {
  std::string scenario_file;                  // as given to the run (or the built-in's name)
  std::string scenario_copy = "scenario.toml";  // the text used, in the run directory
  std::optional<double> checkpoint_interval;  // [s] simulated time; absent: none
  std::string start_time;                     // ISO 8601 UTC
  std::string end_time;                       // "" while running
  // "running", "completed", "stopped after failure", "interrupted", "failed: <message>"
  std::string status = "running";
  bool resumed = false;
  std::int64_t resumed_from_step = 0;
  double resumed_from_time = 0.0;  // [s]
  std::string command_line;
};

nlohmann::json manifest_json(const CompiledScenario& scenario, const RunManifest& manifest);
// Writes DIR/manifest.json atomically.
void write_manifest(const std::string& dir, const CompiledScenario& scenario,
                    const RunManifest& manifest,
                    bool in_place = false);

// The current time as ISO 8601 UTC with seconds, "2024-05-01T12:34:56Z".
std::string iso8601_utc_now();
// This machine's host name ("" if unknown).
std::string host_name();

}  // namespace stemdem
