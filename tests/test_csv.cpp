// io/csv: text cells quoted as RFC 4180 says.
#include <gtest/gtest.h>

#include "io/csv.hpp"

namespace stemdem {
namespace {

TEST(CsvField, PlainTextStaysAsItIs) { EXPECT_EQ(csv_field("worker-3 rank 1"), "worker-3 rank 1"); }

TEST(CsvField, ACommaOrAQuoteIsQuotedWithItsQuotesDoubled) {
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("the \"nose\" body"), "\"the \"\"nose\"\" body\"");
}

TEST(CsvField, LineBreaksBecomeSpacesSoThatARowIsOneLine) {
  EXPECT_EQ(csv_field("file.toml:3:1\r\nkey: bad"), "file.toml:3:1  key: bad");
  EXPECT_EQ(csv_field("x,\ny"), "\"x, y\"");
}

}  // namespace
}  // namespace stemdem
