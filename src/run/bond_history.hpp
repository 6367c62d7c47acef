#pragma once
// The bending path of the bonds over a run (bond_history.csv, the moment-rotation figure): at
// every history row, the norm of every bond's bending moment |M| (BondState::bending.moment) and
// of its bending rotation |theta| (BondState::theta_bending).
#include <cstdint>
#include <vector>

#include "physics/model.hpp"
#include "physics/state.hpp"
#include "run/history_table.hpp"

namespace stemdem {

// All bonds, every history row: time, then |M_k|, |theta_k| for every bond k. To bound the memory
// of large models, when the samples exceed kValueBudget values every other row is dropped (the
// final one is kept) and from then on one row in `stride` is taken.
struct BondSamples {
  static constexpr std::size_t kValueBudget = std::size_t{1} << 22;  // 32 MB of doubles
  std::vector<double> values;  // row-major, 1 + 2 * bonds per row
  std::int64_t stride = 1;     // one row kept per `stride` history rows
  std::int64_t offered = 0;    // history rows seen
  // Called at every history row; `last`: the final row of the run, always kept.
  void record(const State& state, bool last);
};

// Columns of bond_history.csv: time [s], then M_k [N*m] and theta_k [rad] for each bond k chosen
// (k = index in Model::bonds = row of bonds.csv). Every bond when the model has at most
// kAllBondsUpTo bonds; else the kLargestBonds of highest utilisation (broken ones first, then the
// largest |M|/M_Rupt seen in the samples, then the plastic work), in bond order.
inline constexpr int kAllBondsUpTo = 200;
inline constexpr int kLargestBonds = 20;
HistoryTable bond_history_table(const Model& model, const State& final_state,
                                const BondSamples& samples);

}  // namespace stemdem
