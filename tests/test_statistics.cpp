// Tests of the campaign statistics (src/campaign/statistics.hpp) against values worked out by hand
// (the arithmetic in the comments):
//   Wilson: centre = (p + z^2/2n) / (1 + z^2/n), half = z sqrt(p(1-p)/n + z^2/4n^2) / (1 + z^2/n);
//     at k = 0 the upper bound is z^2 / (n + z^2), at k = n the lower bound n / (n + z^2).
//     The 95 % values quoted to four places in the literature: 0/10 -> [0, 0.2775],
//     8/10 -> [0.4902, 0.9433].
//   Quantiles of type 7 (numpy's default): h = (n-1) q, x[floor h] + frac(h) (x[floor h + 1] - x[floor h]).
//   Spearman: 1 - 6 sum d^2 / (n (n^2 - 1)) without ties; with ties Pearson's r of the mid-ranks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "campaign/statistics.hpp"

namespace {

using stemdem::quantile;
using stemdem::spearman;
using stemdem::summarise;
using stemdem::wilson_interval;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// |got - want| <= 1e-12 |want| (or 1e-12 absolute at want = 0).
void expect_close(double got, double want) {
  EXPECT_NEAR(got, want, want == 0.0 ? 1e-12 : 1e-12 * std::abs(want)) << "want " << want;
}

// --- Wilson interval ---------------------------------------------------------------------------

TEST(WilsonInterval, EightOfTenMatchesTheFormulaWorkedByHand) {
  // z = 1.959963984540054, z^2 = 3.841458820694125, z^2/n = 0.3841458820694125,
  // 1 + z^2/n = 1.3841458820694125; p + z^2/2n = 0.8 + 0.19207294103470625 = 0.99207294103470625,
  // centre = 0.99207294103470625 / 1.3841458820694125 = 0.7167401600411332;
  // p(1-p)/n + z^2/4n^2 = 0.016 + 0.009603647051735313 = 0.025603647051735313,
  // half = 1.959963984540054 * sqrt(0.025603647051735313) / 1.3841458820694125 = 0.2265776885044915;
  // [0.7167401600411332 - 0.2265776885044915, 0.7167401600411332 + 0.2265776885044915].
  const auto w = wilson_interval(8, 10);
  EXPECT_DOUBLE_EQ(w.proportion, 0.8);
  expect_close(w.low, 0.4901624715366417);
  expect_close(w.high, 0.9433178485456247);
  EXPECT_NEAR(w.low, 0.4902, 5e-5) << "the published value";
  EXPECT_NEAR(w.high, 0.9433, 5e-5) << "the published value";
}

TEST(WilsonInterval, NoneOfTenStartsAtZero) {
  // p = 0: centre = half = (z^2/2n) / (1 + z^2/n), so low = 0 and high = z^2 / (n + z^2)
  // = 3.841458820694125 / 13.841458820694125 = 0.2775327998628892.
  const auto w = wilson_interval(0, 10);
  EXPECT_EQ(w.proportion, 0.0);
  EXPECT_EQ(w.low, 0.0);
  expect_close(w.high, 0.2775327998628892);
  EXPECT_NEAR(w.high, 0.2775, 5e-5) << "the published value";
}

TEST(WilsonInterval, AllOfTenEndsAtOne) {
  // p = 1: the mirror of k = 0: low = n / (n + z^2) = 10 / 13.841458820694125 = 0.7224672001371108.
  const auto w = wilson_interval(10, 10);
  EXPECT_EQ(w.proportion, 1.0);
  expect_close(w.low, 0.7224672001371108);
  EXPECT_EQ(w.high, 1.0);
}

TEST(WilsonInterval, AGivenZIsUsed) {
  // z = 1, k = 1, n = 2: centre = (0.5 + 1/4) / (3/2) = 1/2,
  // half = sqrt(1/8 + 1/16) / (3/2) = (sqrt(3)/4) / (3/2) = sqrt(3)/6 = 0.28867513459481287.
  const auto w = wilson_interval(1, 2, 1.0);
  expect_close(w.low, 0.5 - std::sqrt(3.0) / 6.0);
  expect_close(w.high, 0.5 + std::sqrt(3.0) / 6.0);
}

TEST(WilsonInterval, CountsOutsideTheirRangeAreRejected) {
  EXPECT_THROW(wilson_interval(0, 0), std::invalid_argument);
  EXPECT_THROW(wilson_interval(-1, 10), std::invalid_argument);
  EXPECT_THROW(wilson_interval(11, 10), std::invalid_argument);
}

// --- Quantiles ---------------------------------------------------------------------------------

TEST(Quantile, TypeSevenOnFourValues) {
  // Sorted [1, 2, 3, 4], n - 1 = 3:
  //   q = 0.05: h = 0.15, 1 + 0.15 (2 - 1) = 1.15;   q = 0.5: h = 1.5, 2 + 0.5 = 2.5;
  //   q = 0.95: h = 2.85, 3 + 0.85 = 3.85;          q = 0: 1;  q = 1: 4.
  const std::vector<double> v = {4.0, 1.0, 3.0, 2.0};  // unsorted on purpose
  expect_close(quantile(v, 0.05), 1.15);
  expect_close(quantile(v, 0.5), 2.5);
  expect_close(quantile(v, 0.95), 3.85);
  EXPECT_EQ(quantile(v, 0.0), 1.0);
  EXPECT_EQ(quantile(v, 1.0), 4.0);
}

TEST(Quantile, TwoValuesAndOne) {
  // [10, 20], q = 0.25: h = 0.25, 10 + 0.25 * 10 = 12.5.
  expect_close(quantile({20.0, 10.0}, 0.25), 12.5);
  EXPECT_EQ(quantile({7.0}, 0.3), 7.0);
}

TEST(Quantile, NaNEntriesAreIgnoredAndNothingLeftIsNaN) {
  // [4, NaN, 1, 3, NaN, 2] is [1, 2, 3, 4]: q = 0.05 -> 1.15 as above.
  expect_close(quantile({4.0, kNaN, 1.0, 3.0, kNaN, 2.0}, 0.05), 1.15);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
  EXPECT_TRUE(std::isnan(quantile({kNaN, kNaN}, 0.5)));
}

TEST(Quantile, QOutsideZeroToOneIsRejected) {
  EXPECT_THROW(quantile({1.0, 2.0}, -0.1), std::invalid_argument);
  EXPECT_THROW(quantile({1.0, 2.0}, 1.1), std::invalid_argument);
  EXPECT_THROW(quantile({1.0, 2.0}, kNaN), std::invalid_argument);
}

// --- Summary -----------------------------------------------------------------------------------

TEST(Summarise, MeanSampleSdAndQuantilesOfEightValues) {
  // [2, 4, 4, 4, 5, 5, 7, 9]: sum 40, mean 5; squared deviations 9+1+1+1+0+0+4+16 = 32,
  // sd = sqrt(32 / 7) = 2.1380899352993950; min 2, max 9; n - 1 = 7:
  //   q05: h = 0.35, 2 + 0.35 (4 - 2) = 2.7;  q50: h = 3.5, 4 + 0.5 (5 - 4) = 4.5;
  //   q95: h = 6.65, 7 + 0.65 (9 - 7) = 8.3.
  const auto s = summarise({5.0, 2.0, 9.0, 4.0, 4.0, 7.0, 4.0, 5.0});
  EXPECT_EQ(s.count, 8);
  expect_close(s.mean, 5.0);
  expect_close(s.sd, std::sqrt(32.0 / 7.0));
  expect_close(s.sd, 2.138089935299395);
  EXPECT_EQ(s.min, 2.0);
  EXPECT_EQ(s.max, 9.0);
  expect_close(s.q05, 2.7);
  expect_close(s.q50, 4.5);
  expect_close(s.q95, 8.3);
}

TEST(Summarise, NaNEntriesAreIgnored) {
  // The same eight values with two NaN among them.
  const auto s = summarise({5.0, kNaN, 2.0, 9.0, 4.0, 4.0, 7.0, kNaN, 4.0, 5.0});
  EXPECT_EQ(s.count, 8);
  expect_close(s.mean, 5.0);
  expect_close(s.sd, std::sqrt(32.0 / 7.0));
  expect_close(s.q95, 8.3);
}

TEST(Summarise, OneValueHasNoSpread) {
  const auto s = summarise({3.5});
  EXPECT_EQ(s.count, 1);
  EXPECT_EQ(s.mean, 3.5);
  EXPECT_EQ(s.sd, 0.0);
  EXPECT_EQ(s.min, 3.5);
  EXPECT_EQ(s.max, 3.5);
  EXPECT_EQ(s.q05, 3.5);
  EXPECT_EQ(s.q50, 3.5);
  EXPECT_EQ(s.q95, 3.5);
}

TEST(Summarise, NoValuesIsCountZeroAndNaN) {
  for (const auto& values : {std::vector<double>{}, std::vector<double>{kNaN}}) {
    const auto s = summarise(values);
    EXPECT_EQ(s.count, 0);
    EXPECT_TRUE(std::isnan(s.mean));
    EXPECT_TRUE(std::isnan(s.sd));
    EXPECT_TRUE(std::isnan(s.q50));
  }
}

// --- Spearman ----------------------------------------------------------------------------------

TEST(Spearman, MonotoneIsOneAndReversedIsMinusOne) {
  // Any increasing map keeps the ranks: x^3 + 1 of [-2, 0.5, 1, 3, 10].
  const std::vector<double> x = {1.0, -2.0, 10.0, 0.5, 3.0};
  std::vector<double> up, down;
  for (const double v : x) {
    up.push_back(v * v * v + 1.0);
    down.push_back(-std::exp(v));
  }
  ASSERT_TRUE(spearman(x, up).has_value());
  EXPECT_DOUBLE_EQ(*spearman(x, up), 1.0);
  ASSERT_TRUE(spearman(x, down).has_value());
  EXPECT_DOUBLE_EQ(*spearman(x, down), -1.0);
}

TEST(Spearman, WithoutTiesIsTheClassicFormula) {
  // x = [1, 2, 3, 4, 5], y = [2, 1, 4, 3, 5]: d = [-1, 1, -1, 1, 0], sum d^2 = 4,
  // rho = 1 - 6 * 4 / (5 * 24) = 0.8.
  const auto rho = spearman({1, 2, 3, 4, 5}, {2, 1, 4, 3, 5});
  ASSERT_TRUE(rho.has_value());
  expect_close(*rho, 0.8);
}

TEST(Spearman, TiesTakeTheirMeanRank) {
  // x = [1, 2, 2, 3] -> ranks [1, 2.5, 2.5, 4]; y = [1, 3, 2, 4] -> ranks [1, 3, 2, 4]; mean 2.5.
  // dx = [-1.5, 0, 0, 1.5], dy = [-1.5, 0.5, -0.5, 1.5]:
  // sum dx dy = 2.25 + 2.25 = 4.5, sum dx^2 = 4.5, sum dy^2 = 2.25 + 0.25 + 0.25 + 2.25 = 5,
  // rho = 4.5 / sqrt(4.5 * 5) = sqrt(0.9) = 0.9486832980505138.
  const auto rho = spearman({1, 2, 2, 3}, {1, 3, 2, 4});
  ASSERT_TRUE(rho.has_value());
  expect_close(*rho, std::sqrt(0.9));
}

TEST(Spearman, PairsWithANaNAreDropped) {
  // The tied example above with (NaN, 7) and (5, NaN) among its pairs.
  const auto rho = spearman({1, kNaN, 2, 2, 5, 3}, {1, 7, 3, 2, kNaN, 4});
  ASSERT_TRUE(rho.has_value());
  expect_close(*rho, std::sqrt(0.9));
  // Three pairs, two of them with a NaN: one left, too few.
  EXPECT_FALSE(spearman({1, kNaN, 3}, {1, 2, kNaN}).has_value());
}

TEST(Spearman, UndefinedForAConstantSideOrFewerThanThreePairs) {
  EXPECT_FALSE(spearman({1, 2, 3, 4}, {5, 5, 5, 5}).has_value());
  EXPECT_FALSE(spearman({2, 2, 2}, {1, 2, 3}).has_value());
  EXPECT_FALSE(spearman({1, 2}, {1, 2}).has_value());
  EXPECT_FALSE(spearman({}, {}).has_value());
}

TEST(Spearman, UnequalLengthsAreRejected) {
  EXPECT_THROW(spearman({1, 2, 3}, {1, 2}), std::invalid_argument);
}

}  // namespace
