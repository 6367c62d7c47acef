#pragma once
// Numbers as text, the same everywhere a user reads one: in CSV and JSON files and in the
// messages about input files.
#include <fmt/format.h>

#include <string>

namespace stemdem {

// The shortest text that reads back to the same double (fmt's "{}": 0.1, 1e-06, 12000).
inline std::string format_number(double v) { return fmt::format("{}", v); }

}  // namespace stemdem
