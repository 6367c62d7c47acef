#pragma once
// A table of time series: named columns with units, one row per sample (history.csv,
// bond_history.csv). Written by the recorders that fill it; the project reads its numbers back
// through the typed results of a run (run/results.hpp), never by column name.
#include <string>
#include <vector>

#include "core/archive.hpp"

namespace stemdem {

struct HistoryTable {
  std::vector<std::string> names;  // "time", "load", ...
  std::vector<std::string> units;  // "s", "N", ...
  std::vector<double> values;      // row-major
  std::size_t column_count() const { return names.size(); }
  std::size_t row_count() const { return names.empty() ? 0 : values.size() / names.size(); }
  double at(std::size_t row, std::size_t col) const { return values[row * names.size() + col]; }
  // For tests and tools that read an output back: index, throws std::out_of_range.
  std::size_t column(const std::string& name) const;
  std::vector<double> series(const std::string& name) const;
  std::vector<double> column_values(std::size_t col) const;
};

template <class Ar>
void describe(Ar& ar, HistoryTable& v) {
  ar(v.names, v.units, v.values);
  ar.check(v.units.size() == v.names.size() && !v.names.empty() &&
               v.values.size() % v.names.size() == 0,
           "the history table has " + std::to_string(v.names.size()) + " names, " +
               std::to_string(v.units.size()) + " units and " + std::to_string(v.values.size()) +
               " values");
}

}  // namespace stemdem
