#include "io/manifest.hpp"

#include <unistd.h>

#include <array>
#include <ctime>
#include <filesystem>

#include "core/version.hpp"
#include "io/csv.hpp"
#include "io/outputs.hpp"

namespace stemdem {

std::string iso8601_utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  std::array<char, 32> text{};
  const std::size_t n = std::strftime(text.data(), text.size(), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return std::string(text.data(), n);
}

std::string host_name() {
  std::array<char, 256> name{};
  if (::gethostname(name.data(), name.size() - 1) != 0) return "";
  return std::string(name.data());
}

nlohmann::json manifest_json(const CompiledScenario& sc, const RunManifest& m) {
  using nlohmann::json;
  json out = {
      {"stemdem_version", kVersion},
      {"git_revision", kGitRevision},
      {"status", m.status},
      {"scenario_file", m.scenario_file},
      {"scenario_copy", m.scenario_copy},
      {"scenario", resolved_inputs_json(sc)},
      {"dt", sc.model.time_step},
      {"threads", 1},
      {"host", host_name()},
      {"start_time", m.start_time},
      {"end_time", m.end_time.empty() ? json(nullptr) : json(m.end_time)},
      {"checkpoint_interval", m.checkpoint_interval ? json(*m.checkpoint_interval) : json(nullptr)},
      {"resumed", m.resumed},
      {"command_line", m.command_line},
  };
  if (m.resumed) {
    out["resumed_from_step"] = m.resumed_from_step;
    out["resumed_from_time"] = m.resumed_from_time;
  }
  return out;
}

void write_manifest(const std::string& dir, const CompiledScenario& sc, const RunManifest& m,
                    bool in_place) {
  const std::string path = (std::filesystem::path(dir) / "manifest.json").string();
  const std::string text = manifest_json(sc, m).dump(2) + "\n";
  if (in_place)
    write_file_in_place(path, text);
  else
    write_file_atomically(path, text);
}

}  // namespace stemdem
