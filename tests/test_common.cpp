// cli/common: durations for people, the checks of numeric option values and the throttled
// status line of long commands.
#include <gtest/gtest.h>

#include <string>

#include "cli/common.hpp"

namespace stemdem {
namespace {

TEST(FormatDuration, SecondsMinutesAndHours) {
  EXPECT_EQ(format_duration(42.4), "42 s");
  EXPECT_EQ(format_duration(725.0), "12 min 05 s");
  EXPECT_EQ(format_duration(3.0 * 3600 + 4 * 60 + 10), "3 h 04 min");
  EXPECT_EQ(format_duration(-1.0), "?");
}

TEST(OptionValues, AWholeNumberInItsRangeOrWhatWasGotAndExpected) {
  EXPECT_EQ(check_whole_number("12", 1, 3000), "");
  EXPECT_EQ(check_whole_number("+12", 1, 3000), "");
  EXPECT_EQ(check_whole_number("1", 1, 3000), "");
  EXPECT_EQ(check_whole_number("3000", 1, 3000), "");
  EXPECT_EQ(check_whole_number("abc", 1, 3000), "got 'abc', expected a whole number in [1, 3000]");
  EXPECT_EQ(check_whole_number("", 1, 3000), "got '', expected a whole number in [1, 3000]");
  EXPECT_EQ(check_whole_number("12abc", 1, 3000), "got '12abc', expected a whole number in [1, 3000]");
  EXPECT_EQ(check_whole_number("2.0", 1, 64), "got the real number 2.0, expected a whole number in [1, 64]");
  EXPECT_EQ(check_whole_number("1e3", 1, 64), "got the real number 1e3, expected a whole number in [1, 64]");
  EXPECT_EQ(check_whole_number("0", 1, 64), "got 0, expected a whole number in [1, 64]");
  EXPECT_EQ(check_whole_number("99999999999999999999", 1, 64),
            "got 99999999999999999999, expected a whole number in [1, 64]");
  // A value of any length is quoted with 100 bytes at most.
  EXPECT_EQ(check_whole_number(std::string(500, 'x'), 1, 64),
            "got '" + std::string(100, 'x') + "...', expected a whole number in [1, 64]");
}

TEST(OptionValues, APositiveNumberOrWhatWasGotAndExpected) {
  EXPECT_EQ(check_positive_number("0.5", "s"), "");
  EXPECT_EQ(check_positive_number("1e-300", "s"), "");
  EXPECT_EQ(check_positive_number("abc", "s"), "got 'abc', expected a number > 0 [s]");
  EXPECT_EQ(check_positive_number("0", "s"), "got 0, expected a number > 0 [s]");
  EXPECT_EQ(check_positive_number("-2", ""), "got -2, expected a number > 0");
  EXPECT_EQ(check_positive_number("nan", "s"), "got nan, expected a finite number > 0 [s]");
  EXPECT_EQ(check_positive_number("inf", "s"), "got inf, expected a finite number > 0 [s]");
  EXPECT_EQ(check_positive_number("1e-320", "s"),
            "got 1e-320, expected a number > 0 [s]: it is below 2.2250738585072014e-308, the "
            "smallest normal double");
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
