#pragma once
// The built-in default scenario: examples/three_point_bending.toml, embedded at build time so
// that `stemdem run` works with no file and the example stays the one source of it.
#include <string_view>

namespace stemdem {

inline constexpr const char* kDefaultScenarioName = "<built-in: examples/three_point_bending.toml>";
std::string_view default_scenario_toml();

}  // namespace stemdem
