#pragma once
// The built-in default scenario: examples/drop_weight_impact.toml, embedded at build time so
// that `stemdem run` works with no file and the example stays the one source of it.
#include <string_view>

namespace stemdem {

inline constexpr const char* kDefaultScenarioName = "<built-in: examples/drop_weight_impact.toml>";
std::string_view default_scenario_toml();

}  // namespace stemdem
