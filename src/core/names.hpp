#pragma once
// Names that users write: the nearest of a list (for "did you mean ...?"), and the tables that
// pair the values of an enum with their names, looked up both ways.
#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace stemdem {

// The candidate closest to `word` by edit distance, or "" when none is reasonably close.
std::string nearest_name(std::string_view word, const std::vector<std::string>& candidates);

// One value of an enum and its name. A table of them (a constexpr std::array next to the enum)
// is the one place that says what each value is called: name_of prints with it, value_of and
// names_of read with it, so the names never depend on the order of the enum's values.
template <class Enum>
struct NamedValue {
  Enum value;
  std::string_view name;
};

template <class Enum, std::size_t N>
std::string_view name_of(const std::array<NamedValue<Enum>, N>& table, Enum value) {
  for (const NamedValue<Enum>& entry : table)
    if (entry.value == value) return entry.name;
  throw std::logic_error("an enum value is missing from its name table");
}

template <class Enum, std::size_t N>
std::optional<Enum> value_of(const std::array<NamedValue<Enum>, N>& table, std::string_view name) {
  for (const NamedValue<Enum>& entry : table)
    if (entry.name == name) return entry.value;
  return std::nullopt;
}

// The names in the table's order (for messages and for choosing among them).
template <class Enum, std::size_t N>
std::vector<std::string> names_of(const std::array<NamedValue<Enum>, N>& table) {
  std::vector<std::string> out;
  for (const NamedValue<Enum>& entry : table) out.emplace_back(entry.name);
  return out;
}

}  // namespace stemdem
