// cli/common: durations for people and the throttled status line of long commands.
#include <gtest/gtest.h>

#include "cli/common.hpp"

namespace stemdem {
namespace {

TEST(FormatDuration, SecondsMinutesAndHours) {
  EXPECT_EQ(format_duration(42.4), "42 s");
  EXPECT_EQ(format_duration(725.0), "12 min 05 s");
  EXPECT_EQ(format_duration(3.0 * 3600 + 4 * 60 + 10), "3 h 04 min");
  EXPECT_EQ(format_duration(-1.0), "?");
}

// ctest's stderr is not a terminal: the plain mode, a line per plain_interval.
TEST(StatusLine, OffATerminalPrintsALineEveryPlainIntervalAndTheFinalOne) {
  StatusLine status(0.5, 5.0);
  ASSERT_FALSE(status.on_terminal());
  testing::internal::CaptureStderr();
  EXPECT_TRUE(status.show(2.0, "first"));
  EXPECT_FALSE(status.show(4.0, "too soon"));
  EXPECT_FALSE(status.show(6.9, "too soon"));
  EXPECT_TRUE(status.show(7.0, "second"));
  EXPECT_TRUE(status.show(7.1, "final", true));
  status.end();  // no line was redrawn in place: nothing to end
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "first\nsecond\nfinal\n");
}

}  // namespace
}  // namespace stemdem
