#include "run/bond_history.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>
#include <tuple>

#include "run/history_table.hpp"
#include "scenario/sanity.hpp"

namespace stemdem {

// The memory estimate counts the samples up to this budget.
static_assert(static_cast<double>(BondSamples::kValueBudget) == kBondSampleBudget);

void BondSamples::record(const State& s, bool last) {
  const std::int64_t row = offered++;
  if (row % stride != 0 && !last) return;
  values.push_back(s.time);
  for (const BondState& b : s.bonds) {
    values.push_back(b.bending.moment.norm());
    values.push_back(b.theta_bending.norm());
  }
  if (values.size() <= kValueBudget) return;
  // Thin: keep the even rows (the multiples of the doubled stride), and the final one.
  const std::size_t width = 1 + 2 * s.bonds.size();
  const std::size_t rows = values.size() / width;
  std::size_t kept = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    if (r % 2 != 0 && !(last && r + 1 == rows)) continue;
    std::copy_n(values.begin() + static_cast<std::ptrdiff_t>(r * width), width,
                values.begin() + static_cast<std::ptrdiff_t>(kept * width));
    ++kept;
  }
  values.resize(kept * width);
  stride *= 2;
}

HistoryTable bond_history_table(const Model& m, const State& final_state,
                                const BondSamples& samples) {
  const auto bonds = static_cast<std::size_t>(m.bond_count());
  const std::size_t width = 1 + 2 * bonds;
  const std::size_t rows = width > 0 ? samples.values.size() / width : 0;
  std::vector<std::size_t> chosen(bonds);
  std::iota(chosen.begin(), chosen.end(), std::size_t{0});
  if (m.bond_count() > kAllBondsUpTo) {
    std::vector<double> peak(bonds, 0.0);  // largest |M| / M_Rupt in the samples
    for (std::size_t r = 0; r < rows; ++r)
      for (std::size_t b = 0; b < bonds; ++b)
        peak[b] =
            std::max(peak[b], samples.values[r * width + 1 + 2 * b] / m.bonds[b].bending.m_rupt);
    auto key = [&](std::size_t b) {
      const BondState& st = final_state.bonds[b];
      return std::tuple(st.bending.broken, peak[b], st.bending.plastic_work);
    };
    std::partial_sort(chosen.begin(), chosen.begin() + kLargestBonds, chosen.end(),
                      [&](std::size_t a, std::size_t b) { return key(a) > key(b); });
    chosen.resize(static_cast<std::size_t>(kLargestBonds));
    std::sort(chosen.begin(), chosen.end());
  }
  HistoryTable t;
  t.names.push_back("time");
  t.units.push_back("s");
  for (const std::size_t b : chosen) {
    t.names.push_back(fmt::format("M_{}", b));
    t.units.push_back("N*m");
    t.names.push_back(fmt::format("theta_{}", b));
    t.units.push_back("rad");
  }
  t.values.reserve(rows * t.names.size());
  for (std::size_t r = 0; r < rows; ++r) {
    const double* row = samples.values.data() + r * width;
    t.values.push_back(row[0]);
    for (const std::size_t b : chosen) {
      t.values.push_back(row[1 + 2 * b]);
      t.values.push_back(row[2 + 2 * b]);
    }
  }
  return t;
}

}  // namespace stemdem
