// The validation suite (src/validation/cases.cpp), one test per group: every case must be within
// its tolerance of the independent reference (beam theory, exact expectations, conservation);
// and the building blocks the cases and the tests share.
#include "validation/cases.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace stemdem {
namespace {

constexpr double kPi = std::numbers::pi;

// A sine of period 0.1 s over 5 periods, sampled every 1e-4 s, plus `wiggle` times a mode 30
// times faster.
struct Signal {
  std::vector<double> t, x;
};
Signal sine(double wiggle) {
  Signal s;
  const double omega = 2.0 * kPi / 0.1;
  for (int k = 0; k <= 5000; ++k) {
    const double t = 1e-4 * k + 3e-5;  // the samples do not fall on the crossings
    s.t.push_back(t);
    s.x.push_back(std::sin(omega * t) + wiggle * std::sin(30.0 * omega * t + 0.3));
  }
  return s;
}

// Near a crossing a sine is straight to third order: the interpolated crossings are exact to
// (omega dt)^3 / 6 = 4e-8 rad.
TEST(PeriodFromZeroCrossings, IsThePeriodOfASampledSine) {
  const Signal s = sine(0.0);
  EXPECT_NEAR(period_from_zero_crossings(s.t, s.x), 0.1, 1e-7 * 0.1);
}

// A wiggle of 10% moves each crossing by at most asin(0.1) / omega; the period, from the first
// and last of the 9 crossings that pass the threshold, by at most 4 of that over 8 half periods:
// 0.8%. Without the threshold the wiggle's own crossings count (twice as many: half the period).
TEST(PeriodFromZeroCrossings, ThresholdIgnoresTheWigglesOfHigherModes) {
  const Signal s = sine(0.1);
  EXPECT_NEAR(period_from_zero_crossings(s.t, s.x, 0.3), 0.1, 0.008 * 0.1);
  EXPECT_LT(period_from_zero_crossings(s.t, s.x, 0.0), 0.06);
}

TEST(PeriodFromZeroCrossings, FewerThanThreeCrossingsGiveNaN) {
  EXPECT_TRUE(std::isnan(period_from_zero_crossings({0.0, 1.0, 2.0}, {1.0, -1.0, -2.0})));
  EXPECT_TRUE(std::isnan(period_from_zero_crossings({}, {})));
}

TEST(NodeOf, SelectsAStemsNodeByIndex) {
  const NodeSelectorSpec last = node_of("beam", -1);
  EXPECT_EQ(last.stem, "beam");
  ASSERT_TRUE(last.node);
  EXPECT_EQ(*last.node, -1);
  const SupportSpec clamp = fixed_dofs("beam", 0, {Dof::X, Dof::RY});
  EXPECT_EQ(*clamp.node.node, 0);
  EXPECT_EQ(clamp.fixed, (std::vector<Dof>{Dof::X, Dof::RY}));
}

class ValidationGroup : public ::testing::TestWithParam<std::string> {};

TEST_P(ValidationGroup, EveryCaseWithinTolerance) {
  const std::vector<ValidationCase> cases = run_validation_group(GetParam());
  ASSERT_FALSE(cases.empty());
  for (const ValidationCase& c : cases) {
    EXPECT_TRUE(c.passed) << c.name << ": model " << c.model << ", reference " << c.reference
                          << ", rel. error " << c.rel_error << " > tolerance " << c.tolerance
                          << " (" << c.note << ")";
    EXPECT_GE(c.tolerance, 0.0) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Suite, ValidationGroup, ::testing::ValuesIn(validation_case_groups()),
                         [](const auto& param_info) { return param_info.param; });

}  // namespace
}  // namespace stemdem
