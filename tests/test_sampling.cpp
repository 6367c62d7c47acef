// campaign/sampling: the samples' seeds against the published SplitMix64 sequence, the moments of
// the drawn values against their closed forms (5-sigma bounds from the estimators' own standard
// errors), the Latin hypercube's strata, the grid's levels and order, and determinism.
//   uniform [a, b]:   mean (a+b)/2, variance (b-a)^2/12, fourth central moment (b-a)^4/80
//   normal truncated to [a, b], alpha = (a-mu)/sigma, beta = (b-mu)/sigma, Z = Phi(beta)-Phi(alpha):
//     mean mu + sigma (phi(alpha) - phi(beta))/Z,
//     variance sigma^2 [1 + (alpha phi(alpha) - beta phi(beta))/Z - ((phi(alpha) - phi(beta))/Z)^2]
//   lognormal of the value (mean m, sd s): ln X ~ N(mu, sigma^2), sigma^2 = ln(1 + s^2/m^2),
//     kurtosis e^{4 sigma^2} + 2 e^{3 sigma^2} + 3 e^{2 sigma^2} - 3
//   standard errors: of a mean sqrt(var/N); of a variance sqrt((mu4 - var^2)/N); of an sd that
//     over 2 sd; of a count sqrt(N p (1-p)).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "campaign/sampling.hpp"
#include "core/error.hpp"

namespace stemdem {
namespace {

// An independent SplitMix64 (Vigna's splitmix64.c), checked against its published outputs below.
std::uint64_t ref_next(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
std::uint64_t ref_mix(std::uint64_t z) { return ref_next(z); }

const double kPi = std::acos(-1.0);
double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
double Qc(double x) { return 0.5 * std::erfc(x / std::sqrt(2.0)); }  // 1 - Phi, accurate in the tail
double phi(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * kPi); }

CampaignInput uniform(const std::string& name, double a, double b) {
  CampaignInput in;
  in.name = in.path = name;
  in.distribution = Distribution::Uniform;
  in.min = a;
  in.max = b;
  return in;
}
CampaignInput normal(const std::string& name, double mean, double sd) {
  CampaignInput in;
  in.name = in.path = name;
  in.distribution = Distribution::Normal;
  in.mean = mean;
  in.sd = sd;
  return in;
}
CampaignInput lognormal(const std::string& name, double mean, double sd) {
  CampaignInput in = normal(name, mean, sd);
  in.distribution = Distribution::Lognormal;
  return in;
}
CampaignInput choice(const std::string& name, std::vector<std::string> words) {
  CampaignInput in;
  in.name = in.path = name;
  in.distribution = Distribution::Choice;
  for (auto& w : words) in.choices.emplace_back(w);
  return in;
}

CampaignSpec spec(SamplingMethod method, std::int64_t samples, std::uint64_t seed,
                  std::vector<CampaignInput> inputs) {
  CampaignSpec c;
  c.name = "test";
  c.method = method;
  c.samples = samples;
  c.seed = seed;
  c.inputs = std::move(inputs);
  return c;
}

// All values of input k over the campaign.
std::vector<double> column(const CampaignSpec& c, std::size_t k) {
  const CampaignSampler sampler(c);
  std::vector<double> out;
  for (std::int64_t i = 0; i < c.samples; ++i) out.push_back(std::get<double>(sampler.values(i)[k]));
  return out;
}

struct Moments {
  double mean, var;
};
Moments moments(const std::vector<double>& x) {
  double m = 0.0;
  for (double v : x) m += v;
  m /= static_cast<double>(x.size());
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return {m, s / static_cast<double>(x.size() - 1)};
}

TEST(SampleSeed, MatchesThePublishedSplitMix64Sequence) {
  std::uint64_t state = 0;
  const std::uint64_t published[] = {0xe220a8397b1dcdafULL, 0x6e789e6aa1b965f4ULL,
                                     0x06c45d188009454fULL, 0xf88bb8a8724c81ecULL};
  for (auto p : published) EXPECT_EQ(ref_next(state), p);
  // s = mix(seed ^ mix(i)) with mix(0) the first output: seed = (n golden) ^ mix(0), i = 0 gives
  // SplitMix64's (n+1)-th output from state 0.
  const std::uint64_t golden = 0x9e3779b97f4a7c15ULL;
  for (std::uint64_t n = 0; n < 4; ++n)
    EXPECT_EQ(sample_seed((n * golden) ^ 0xe220a8397b1dcdafULL, 0), published[n]) << n;
}

TEST(SampleSeed, IsTheDocumentedFormulaAndDiffersAcrossIndices) {
  for (std::uint64_t seed : {0ULL, 1ULL, 42ULL, 0xdeadbeefcafef00dULL}) {
    std::set<std::uint64_t> seen;
    for (std::int64_t i = 0; i < 2000; ++i) {
      const auto s = sample_seed(seed, i);
      EXPECT_EQ(s, ref_mix(seed ^ ref_mix(static_cast<std::uint64_t>(i))));
      EXPECT_EQ(s, sample_seed(seed, i));  // stable
      seen.insert(s);
    }
    EXPECT_EQ(seen.size(), 2000u);
  }
  EXPECT_NE(sample_seed(1, 5), sample_seed(2, 5));
}

TEST(Sampling, UniformOnZeroOneIsTheDocumentedUniform) {
  const auto c = spec(SamplingMethod::Random, 500, 12345,
                      {uniform("a", 0.0, 1.0), uniform("b", 0.0, 1.0)});
  const CampaignSampler sampler(c);
  for (std::int64_t i = 0; i < c.samples; ++i) {
    const auto v = sampler.values(i);
    const auto s = sample_seed(c.seed, i);
    for (std::uint64_t k = 0; k < 2; ++k) {
      const double u = (static_cast<double>(ref_mix(s ^ ref_mix(k)) >> 11) + 0.5) * 0x1p-53;
      EXPECT_EQ(std::get<double>(v[k]), u);
    }
  }
}

TEST(Sampling, UniformBoundsMeanAndVariance) {
  const double a = -2.0, b = 5.0;
  const std::int64_t n = 20000;
  const auto x = column(spec(SamplingMethod::Random, n, 7, {uniform("x", a, b)}), 0);
  for (double v : x) {
    EXPECT_GT(v, a);
    EXPECT_LT(v, b);
  }
  const double var = (b - a) * (b - a) / 12.0;
  const double mu4 = std::pow(b - a, 4) / 80.0;
  const auto m = moments(x);
  EXPECT_NEAR(m.mean, 0.5 * (a + b), 5.0 * std::sqrt(var / n));
  EXPECT_NEAR(m.var, var, 5.0 * std::sqrt((mu4 - var * var) / n));
}

TEST(Sampling, NormalMeanSdAndOneSigmaFraction) {
  const double mu = 3.0, sigma = 0.7;
  const std::int64_t n = 20000;
  const auto x = column(spec(SamplingMethod::Random, n, 11, {normal("x", mu, sigma)}), 0);
  const auto m = moments(x);
  EXPECT_NEAR(m.mean, mu, 5.0 * sigma / std::sqrt(n));
  // normal: mu4 = 3 sigma^4, so sd(s^2) = sigma^2 sqrt(2/N), sd(s) = sigma / sqrt(2N)
  EXPECT_NEAR(std::sqrt(m.var), sigma, 5.0 * sigma / std::sqrt(2.0 * n));
  const double p = Phi(1.0);
  const auto below = std::count_if(x.begin(), x.end(), [&](double v) { return v < mu + sigma; });
  EXPECT_NEAR(static_cast<double>(below), n * p, 5.0 * std::sqrt(n * p * (1 - p)));
}

// The closed-form mean and variance of a normal truncated to [a, b].
Moments truncated_normal(double mu, double sigma, double a, double b) {
  const double al = (a - mu) / sigma, be = (b - mu) / sigma;
  const double z = Qc(al) - Qc(be);
  const double pa = std::isfinite(al) ? phi(al) : 0.0, pb = std::isfinite(be) ? phi(be) : 0.0;
  const double ta = std::isfinite(al) ? al * pa : 0.0, tb = std::isfinite(be) ? be * pb : 0.0;
  const double r = (pa - pb) / z;
  return {mu + sigma * r, sigma * sigma * (1.0 + (ta - tb) / z - r * r)};
}

void check_truncated_normal(double mu, double sigma, double a, double b, std::uint64_t seed) {
  const std::int64_t n = 20000;
  auto in = normal("x", mu, sigma);
  in.min = a;
  in.max = b;
  const auto x = column(spec(SamplingMethod::Random, n, seed, {in}), 0);
  for (double v : x) {
    ASSERT_GE(v, a);
    ASSERT_LE(v, b);
  }
  const auto truth = truncated_normal(mu, sigma, a, b);
  const auto m = moments(x);
  EXPECT_NEAR(m.mean, truth.mean, 5.0 * std::sqrt(truth.var / n))
      << "[" << a << ", " << b << "]";
}

TEST(Sampling, TruncatedNormalStaysInBoundsWithTheClosedFormMean) {
  check_truncated_normal(1.0, 2.0, 0.0, 3.0, 3);
  check_truncated_normal(0.0, 1.0, 1.0, std::numeric_limits<double>::infinity(), 4);
  check_truncated_normal(0.0, 1.0, -std::numeric_limits<double>::infinity(), -1.5, 5);
  // Far upper tail (5 to 6 sigma: F(a) = 1 - 2.9e-7), where 1 - F loses digits
  check_truncated_normal(0.0, 1.0, 5.0, 6.0, 6);
  // Beyond where F(a) rounds to 1 (Q(9) = 1.1e-19): only the complements can do it
  check_truncated_normal(10.0, 1.0, 19.0, 19.5, 8);
}

TEST(Sampling, LognormalMeanAndSdOfTheValue) {
  const double mean = 2.0, sd = 0.5;
  const std::int64_t n = 20000;
  const auto x = column(spec(SamplingMethod::Random, n, 13, {lognormal("x", mean, sd)}), 0);
  for (double v : x) EXPECT_GT(v, 0.0);
  const double s2 = std::log(1.0 + sd * sd / (mean * mean));
  const double kurtosis = std::exp(4 * s2) + 2 * std::exp(3 * s2) + 3 * std::exp(2 * s2) - 3;
  const double var = sd * sd;
  const double se_var = std::sqrt(var * var * (kurtosis - 1.0) / n);
  const auto m = moments(x);
  EXPECT_NEAR(m.mean, mean, 5.0 * sd / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(m.var), sd, 5.0 * se_var / (2.0 * sd));
  // The median of the value is exp(mu) = mean / sqrt(1 + sd^2/mean^2)
  const double median = mean / std::sqrt(1.0 + sd * sd / (mean * mean));
  const auto below = std::count_if(x.begin(), x.end(), [&](double v) { return v < median; });
  EXPECT_NEAR(static_cast<double>(below), 0.5 * n, 5.0 * std::sqrt(n * 0.25));
}

TEST(Sampling, TruncatedLognormalStaysInBounds) {
  auto in = lognormal("x", 2.0, 0.5);
  in.min = 2.6;  // above the median: the complements' branch
  in.max = 3.0;
  auto low = lognormal("y", 2.0, 0.5);
  low.min = -1.0;  // below the support: the same as 0
  low.max = 1.5;
  const auto c = spec(SamplingMethod::Random, 5000, 17, {in, low});
  for (double v : column(c, 0)) {
    ASSERT_GE(v, 2.6);
    ASSERT_LE(v, 3.0);
  }
  for (double v : column(c, 1)) {
    ASSERT_GT(v, 0.0);
    ASSERT_LE(v, 1.5);
  }
}

TEST(Sampling, ChoiceFrequencies) {
  const std::int64_t n = 30000;
  const auto c = spec(SamplingMethod::Random, n, 19, {choice("w", {"a", "b", "c"})});
  const CampaignSampler sampler(c);
  std::map<std::string, int> count;
  for (std::int64_t i = 0; i < n; ++i) ++count[std::get<std::string>(sampler.values(i)[0])];
  ASSERT_EQ(count.size(), 3u);
  const double p = 1.0 / 3.0;
  for (const auto& [w, k] : count)
    EXPECT_NEAR(static_cast<double>(k), n * p, 5.0 * std::sqrt(n * p * (1 - p))) << w;
}

TEST(Sampling, LatinHypercubeHasOneValueInEachStratum) {
  const std::int64_t n = 64;
  const double lm = 2.0, ls = 0.5;
  const double s2 = std::log(1.0 + ls * ls / (lm * lm)), lmu = std::log(lm) - 0.5 * s2;
  auto tn = normal("t", 1.0, 2.0);
  tn.min = 0.0;
  tn.max = 3.0;
  const auto c = spec(SamplingMethod::LatinHypercube, n, 23,
                      {uniform("u", 10.0, 20.0), normal("n", 0.0, 1.0), lognormal("l", lm, ls),
                       tn, choice("w", {"a", "b", "c", "d"})});
  // The CDFs, from the closed forms
  const auto F_tn = [](double x) {
    return (Phi((x - 1.0) / 2.0) - Phi(-0.5)) / (Phi(1.0) - Phi(-0.5));
  };
  const std::vector<std::function<double(double)>> cdf = {
      [](double x) { return (x - 10.0) / 10.0; }, [](double x) { return Phi(x); },
      [&](double x) { return Phi((std::log(x) - lmu) / std::sqrt(s2)); }, F_tn};
  const CampaignSampler sampler(c);
  std::vector<std::vector<std::int64_t>> stratum(4);
  std::map<std::string, int> words;
  for (std::int64_t i = 0; i < n; ++i) {
    const auto v = sampler.values(i);
    for (std::size_t k = 0; k < 4; ++k)
      stratum[k].push_back(static_cast<std::int64_t>(std::floor(cdf[k](std::get<double>(v[k])) * n)));
    ++words[std::get<std::string>(v[4])];
  }
  for (std::size_t k = 0; k < 4; ++k) {
    auto sorted = stratum[k];
    std::sort(sorted.begin(), sorted.end());
    for (std::int64_t j = 0; j < n; ++j) EXPECT_EQ(sorted[j], j) << "input " << k;
  }
  // 64 strata over 4 choices: 16 strata each
  ASSERT_EQ(words.size(), 4u);
  for (const auto& [w, k] : words) EXPECT_EQ(k, 16) << w;
  // The strata are paired at random between inputs, not in step
  EXPECT_NE(stratum[0], stratum[1]);
  EXPECT_NE(stratum[1], stratum[2]);
  // ... and differ with the seed
  auto other = c;
  other.seed = 24;
  const CampaignSampler sampler2(other);
  std::vector<std::int64_t> stratum_other;
  for (std::int64_t i = 0; i < n; ++i)
    stratum_other.push_back(static_cast<std::int64_t>(
        std::floor((std::get<double>(sampler2.values(i)[0]) - 10.0) / 10.0 * n)));
  EXPECT_NE(stratum[0], stratum_other);
}

TEST(Sampling, GridTwoByThreeLevelsAndOrder) {
  auto a = uniform("a", 1.0, 2.0);
  a.levels = 2;
  auto b = uniform("b", 10.0, 20.0);
  b.levels = 3;
  const auto c = spec(SamplingMethod::Grid, 6, 0, {a, b});
  const CampaignSampler sampler(c);
  const double A[] = {1.0, 2.0}, B[] = {10.0, 15.0, 20.0};
  for (std::int64_t i = 0; i < 6; ++i) {
    const auto v = sampler.values(i);
    EXPECT_EQ(std::get<double>(v[0]), A[i / 3]) << i;  // the first input varies slowest
    EXPECT_EQ(std::get<double>(v[1]), B[i % 3]) << i;
  }
  EXPECT_THROW(sampler.values(6), std::out_of_range);
  // samples must be the product of the levels
  EXPECT_THROW(CampaignSampler(spec(SamplingMethod::Grid, 5, 0, {a, b})), InputError);
}

TEST(Sampling, GridLevels) {
  auto mid = uniform("m", 4.0, 6.0);
  mid.levels = 1;
  ASSERT_EQ(grid_levels(mid).size(), 1u);
  EXPECT_EQ(std::get<double>(grid_levels(mid)[0]), 5.0);

  auto five = uniform("f", 0.0, 1.0);
  five.levels = 5;
  const auto lv = grid_levels(five);
  ASSERT_EQ(lv.size(), 5u);
  for (int j = 0; j < 5; ++j) EXPECT_DOUBLE_EQ(std::get<double>(lv[j]), 0.25 * j);

  // The levels a user reads: 0.3 to 1.3 in 6 levels are the decimals 0.3, 0.5, ..., 1.3 to the
  // nearest double (0.9, not 0.8999999999999999), the ends exact.
  auto heights = uniform("h", 0.3, 1.3);
  heights.levels = 6;
  const auto hv = grid_levels(heights);
  const double expected[] = {0.3, 0.5, 0.7, 0.9, 1.1, 1.3};
  for (int j = 0; j < 6; ++j) EXPECT_EQ(std::get<double>(hv[j]), expected[j]) << j;

  const auto words = grid_levels(choice("w", {"x", "y", "z"}));
  ASSERT_EQ(words.size(), 3u);
  EXPECT_EQ(std::get<std::string>(words[0]), "x");
  EXPECT_EQ(std::get<std::string>(words[2]), "z");

  auto nrm = normal("n", 3.0, 2.0);
  nrm.levels = 4;
  const auto q = grid_levels(nrm);
  ASSERT_EQ(q.size(), 4u);
  for (int j = 0; j < 4; ++j)
    EXPECT_NEAR(Phi((std::get<double>(q[j]) - 3.0) / 2.0), (j + 0.5) / 4.0, 1e-14) << j;
  EXPECT_NEAR(std::get<double>(q[0]) + std::get<double>(q[3]), 6.0, 1e-13);  // symmetric

  // Three inputs, a choice among them: every combination once
  auto g = spec(SamplingMethod::Grid, 2 * 3 * 4, 0, {five, choice("w", {"x", "y", "z"}), nrm});
  g.inputs[0].levels = 2;
  const CampaignSampler sampler(g);
  std::set<std::tuple<double, std::string, double>> combos;
  for (std::int64_t i = 0; i < g.samples; ++i) {
    const auto v = sampler.values(i);
    combos.emplace(std::get<double>(v[0]), std::get<std::string>(v[1]), std::get<double>(v[2]));
  }
  EXPECT_EQ(combos.size(), 24u);
}

TEST(Sampling, OutOfRangeIndexThrows) {
  for (auto method : {SamplingMethod::Random, SamplingMethod::LatinHypercube}) {
    const auto c = spec(method, 10, 1, {uniform("x", 0.0, 1.0)});
    const CampaignSampler sampler(c);
    EXPECT_THROW(sampler.values(-1), std::out_of_range);
    EXPECT_THROW(sampler.values(10), std::out_of_range);
    EXPECT_NO_THROW(sampler.values(9));
  }
}

std::vector<std::vector<CampaignValue>> all_values(const CampaignSampler& s, std::int64_t n,
                                                   bool reverse) {
  std::vector<std::vector<CampaignValue>> out(n);
  for (std::int64_t j = 0; j < n; ++j) {
    const std::int64_t i = reverse ? n - 1 - j : j;
    out[i] = s.values(i);
  }
  return out;
}

TEST(Sampling, ValuesDoNotDependOnCallOrderOrThreads) {
  for (auto method : {SamplingMethod::Random, SamplingMethod::LatinHypercube}) {
    const std::int64_t n = 300;
    auto tn = normal("t", 0.0, 1.0);
    tn.min = 4.5;
    const auto c = spec(method, n, 99,
                        {uniform("u", 0.0, 3.0), tn, lognormal("l", 1.0, 0.3), choice("w", {"a", "b"})});
    const CampaignSampler sampler(c);
    const auto forward = all_values(sampler, n, false);
    EXPECT_EQ(all_values(sampler, n, true), forward);
    EXPECT_EQ(all_values(CampaignSampler(c), n, false), forward);  // a fresh sampler
    std::vector<std::vector<CampaignValue>> threaded(n);
    const auto work = [&](std::int64_t first) {
      for (std::int64_t i = first; i < n; i += 2) threaded[i] = sampler.values(i);
    };
    std::thread t0(work, 0), t1(work, 1);
    t0.join();
    t1.join();
    EXPECT_EQ(threaded, forward);
  }
  // Random draws: sample i is the same whatever the campaign's size
  const auto small = spec(SamplingMethod::Random, 10, 5, {normal("n", 0.0, 1.0)});
  const auto big = spec(SamplingMethod::Random, 1000, 5, {normal("n", 0.0, 1.0)});
  const CampaignSampler s_small(small), s_big(big);
  for (std::int64_t i = 0; i < 10; ++i) EXPECT_EQ(s_small.values(i), s_big.values(i));
}

TEST(Sampling, IntegerInputsAreRoundedToNearest) {
  const std::int64_t n = 20000;
  auto iu = uniform("iu", 0.0, 10.0);
  iu.integer = true;
  auto in = normal("in", 50.0, 7.0);
  in.integer = true;
  const auto c = spec(SamplingMethod::Random, n, 31, {iu, in});
  auto plain = c;
  plain.inputs[0].integer = plain.inputs[1].integer = false;
  const auto xi = column(c, 0), xp = column(plain, 0);
  const auto yi = column(c, 1), yp = column(plain, 1);
  int zeros = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    EXPECT_EQ(xi[i], std::nearbyint(xp[i]));
    EXPECT_EQ(yi[i], std::nearbyint(yp[i]));
    EXPECT_EQ(xi[i], std::floor(xi[i]));
    EXPECT_GE(xi[i], 0.0);
    EXPECT_LE(xi[i], 10.0);
    zeros += xi[i] == 0.0;
  }
  // 0 takes [0, 0.5) of [0, 10]: p = 0.05
  EXPECT_NEAR(zeros, n * 0.05, 5.0 * std::sqrt(n * 0.05 * 0.95));
  // grid levels of an integer input: 0, 10/3, 20/3, 10 rounded
  iu.levels = 4;
  const auto lv = grid_levels(iu);
  const double want[] = {0.0, 3.0, 7.0, 10.0};
  for (int j = 0; j < 4; ++j) EXPECT_EQ(std::get<double>(lv[j]), want[j]);
}

TEST(Sampling, InvalidInputsThrowInputError) {
  const auto bad = [](CampaignInput in) {
    return [in] { CampaignSampler s(spec(SamplingMethod::Random, 1, 0, {in})); };
  };
  EXPECT_THROW(bad(uniform("x", 0.0, std::numeric_limits<double>::infinity()))(), InputError);
  EXPECT_THROW(bad(uniform("x", 1.0, 0.0))(), InputError);
  EXPECT_THROW(bad(normal("x", 0.0, 0.0))(), InputError);
  EXPECT_THROW(bad(lognormal("x", -1.0, 1.0))(), InputError);
  EXPECT_THROW(bad(choice("x", {}))(), InputError);
}

}  // namespace
}  // namespace stemdem
