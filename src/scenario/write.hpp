#pragma once
// ScenarioSpec -> TOML text, the inverse of parse_scenario: a scenario built in code (the
// calibrated set-up of an experiment, later the Python API) written as a file that
// `stemdem run` reads back to the same spec. Every value is written with the shortest text that
// reads back to the same double, so that parse(write(spec)) compiles to the same model.
#include <string>

#include "scenario/spec.hpp"

namespace stemdem {

// `header`: comment lines put at the top (each prefixed with "# "). [[structures]] are not
// written: write the compiled scenario's spec (CompiledScenario::spec), in which they are expanded
// into the entries they generate (io/outputs.hpp: generated_scenario_toml).
std::string scenario_to_toml(const ScenarioSpec& spec, const std::string& header = "");

}  // namespace stemdem
