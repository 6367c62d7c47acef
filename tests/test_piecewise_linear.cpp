#include "core/piecewise_linear.hpp"

#include <gtest/gtest.h>

namespace stemdem {
namespace {

TEST(PiecewiseLinear, InterpolatesAndHoldsEnds) {
  const PiecewiseLinear f({0.0, 1.0, 3.0}, {0.0, 2.0, -2.0});
  EXPECT_DOUBLE_EQ(f(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(f(0.5), 1.0);
  EXPECT_DOUBLE_EQ(f(2.0), 0.0);
  EXPECT_DOUBLE_EQ(f(5.0), -2.0);
  EXPECT_DOUBLE_EQ(f.slope(0.5), 2.0);
  EXPECT_DOUBLE_EQ(f.slope(2.0), -2.0);
  EXPECT_DOUBLE_EQ(f.slope(4.0), 0.0);
}

TEST(PiecewiseLinear, IntegralIsExact) {
  const PiecewiseLinear v({0.0, 1.0, 3.0}, {0.0, 2.0, -2.0});
  EXPECT_DOUBLE_EQ(v.integral(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(v.integral(0.0), 0.0);  // at the first point exactly (a bug once)
  EXPECT_DOUBLE_EQ(v.integral(0.5), 0.25);       // t^2
  EXPECT_DOUBLE_EQ(v.integral(1.0), 1.0);
  EXPECT_DOUBLE_EQ(v.integral(2.0), 2.0);        // 1 + area of the 2 -> 0 triangle
  EXPECT_DOUBLE_EQ(v.integral(3.0), 1.0);
  EXPECT_DOUBLE_EQ(v.integral(4.0), -1.0);       // constant -2 afterwards
  EXPECT_DOUBLE_EQ(PiecewiseLinear(3.0).integral(2.0), 6.0);
  EXPECT_DOUBLE_EQ(PiecewiseLinear()(1.0), 0.0);
}

}  // namespace
}  // namespace stemdem
