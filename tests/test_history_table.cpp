// Tests of the history table (run/history_table.hpp): columns by name for the tools and tests
// that read an output back, and rows in order.
#include "run/history_table.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace stemdem {
namespace {

HistoryTable small_table() {
  HistoryTable t;
  t.names = {"time", "load", "deflection"};
  t.units = {"s", "N", "m"};
  t.values = {0.0, 10.0, 0.001,  //
              0.1, 20.0, 0.002,  //
              0.2, 30.0, 0.004};
  return t;
}

TEST(HistoryTable, ColumnGivesTheIndexOfANameAndThrowsForAnUnknownOne) {
  const HistoryTable t = small_table();
  EXPECT_EQ(t.column_count(), 3u);
  EXPECT_EQ(t.row_count(), 3u);
  EXPECT_EQ(t.column("time"), 0u);
  EXPECT_EQ(t.column("deflection"), 2u);
  EXPECT_THROW(t.column("Load"), std::out_of_range);
  EXPECT_THROW(t.column(""), std::out_of_range);
}

TEST(HistoryTable, SeriesIsOneColumnInRowOrder) {
  const HistoryTable t = small_table();
  EXPECT_EQ(t.series("load"), (std::vector<double>{10.0, 20.0, 30.0}));
  EXPECT_EQ(t.series("deflection"), (std::vector<double>{0.001, 0.002, 0.004}));
  EXPECT_DOUBLE_EQ(t.at(1, 2), 0.002);
  EXPECT_THROW(t.series("energy"), std::out_of_range);
}

TEST(HistoryTable, EmptyTableHasNoRows) {
  const HistoryTable t;
  EXPECT_EQ(t.row_count(), 0u);
  EXPECT_EQ(t.column_count(), 0u);
}

TEST(HistoryTable, ColumnValuesIsTheColumnAtAnIndex) {
  const HistoryTable t = small_table();
  EXPECT_EQ(t.column_values(1), (std::vector<double>{10.0, 20.0, 30.0}));
}

TEST(HistoryTable, ATableWhoseValuesDoNotFillItsRowsIsRefusedWhenDecoded) {
  HistoryTable t = small_table();
  t.values.pop_back();
  EXPECT_THROW(from_bytes<HistoryTable>(to_bytes(t)), DecodeError);
  t.units.pop_back();
  t.values.push_back(0.0);
  EXPECT_THROW(from_bytes<HistoryTable>(to_bytes(t)), DecodeError);
  const HistoryTable good = small_table();
  const HistoryTable back = from_bytes<HistoryTable>(to_bytes(good));
  EXPECT_EQ(back.names, good.names);
  EXPECT_EQ(back.values, good.values);
}

}  // namespace
}  // namespace stemdem
