#pragma once
// TOML scenario file -> ScenarioSpec. Every key is checked on its own: unknown keys are rejected
// with the nearest valid name suggested; wrong types, out-of-range values, missing required keys
// and keys that do not belong to this kind of entry throw InputError naming the file, line, key,
// the value and what was expected. The rules across keys and entries are not checked here but
// by compile() (scenario/rules.hpp), which the spec records the key locations for.
#include <toml++/toml.h>

#include <string>
#include <string_view>

#include "core/names.hpp"  // nearest_name, which the callers of the parser use for their own
                           // messages
#include "scenario/spec.hpp"

namespace stemdem {

// file_name is used in messages and stored in ScenarioSpec::file.
ScenarioSpec parse_scenario(std::string_view toml_text, const std::string& file_name);
// From a document already parsed (a campaign's sample: the base file's document with some values
// replaced); file_name as above (relative paths in it are relative to that file's folder).
ScenarioSpec parse_scenario_document(const toml::table& document, const std::string& file_name);
// The TOML document of a scenario's text, as parse_scenario reads it (its nesting and syntax
// checked: InputError at the line), for callers that edit it before parsing (the Python API).
// Its nodes know their lines; a copy of a toml++ node does not keep them.
toml::table read_scenario_document(std::string_view toml_text, const std::string& file_name);
// Reads the file (InputError if it cannot be read) and parses it.
ScenarioSpec parse_scenario_file(const std::string& path);
// The text of a scenario file (InputError naming it if it cannot be read).
std::string read_scenario_text(const std::string& path);

}  // namespace stemdem
