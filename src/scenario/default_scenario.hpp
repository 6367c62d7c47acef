#pragma once
// The built-in default scenario: examples/rockfall/felled_logs_stop.toml (a rock stopped by three
// felled logs held by stumps on a terrain grid), embedded at build time with the terrain grid it
// reads, so that `stemdem run` works with no file and the example stays the one source of both.
// The scenario's name is a path in a folder "<built-in>" that exists nowhere on disk: its
// relative paths resolve into that folder, where built_in_file() finds the embedded files.
#include <optional>
#include <span>
#include <string_view>

namespace stemdem {

inline constexpr const char* kDefaultScenarioName = "<built-in>/examples/rockfall/felled_logs_stop.toml";
std::string_view default_scenario_toml();

// A file the default scenario reads: its path as the scenario reader resolves it, the name a
// run folder gets a copy under (so that DIR/scenario.toml runs as it is), and its text.
struct BuiltInFile {
  std::string_view path;  // "<built-in>/examples/rockfall/terrain.asc"
  std::string_view name;  // "terrain.asc": the scenario's own relative path
  std::string_view text;
};
std::span<const BuiltInFile> default_scenario_files();

// The text of the built-in file at `path` (as resolved from the default scenario), if it is one.
std::optional<std::string_view> built_in_file(std::string_view path);

}  // namespace stemdem
