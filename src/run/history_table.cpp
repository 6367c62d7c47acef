#include "run/history_table.hpp"

#include <stdexcept>

namespace stemdem {

std::size_t HistoryTable::column(const std::string& name) const {
  for (std::size_t c = 0; c < names.size(); ++c)
    if (names[c] == name) return c;
  throw std::out_of_range("no history column '" + name + "'");
}

std::vector<double> HistoryTable::column_values(std::size_t col) const {
  std::vector<double> out(row_count());
  for (std::size_t r = 0; r < out.size(); ++r) out[r] = at(r, col);
  return out;
}

std::vector<double> HistoryTable::series(const std::string& name) const {
  return column_values(column(name));
}

}  // namespace stemdem
