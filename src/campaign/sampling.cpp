// The values of a campaign's samples (campaign/sampling.hpp, docs/campaigns.md "Sampling").
//
// Random numbers: SplitMix64's finaliser (Steele, Lea, Flood, "Fast splittable pseudorandom
// number generators", OOPSLA 2014; Vigna's splitmix64.c)
//   mix(z):  z += 0x9e3779b97f4a7c15; z = (z ^ z>>30) 0xbf58476d1ce4e5b9;
//            z = (z ^ z>>27) 0x94d049bb133111eb; z ^ z>>31            (mod 2^64)
// so that mix(0) is SplitMix64's first output from state 0, 0xe220a8397b1dcdaf. Two words are
// combined as mix2(a, b) = mix(a ^ mix(b)):
//   the sample's seed   s_i     = mix2(seed, i)                                (sample_seed)
//   the input's uniform u_{i,k} = ((mix2(s_i, k) >> 11) + 0.5) 2^-53  in (0, 1)
// (the one top value that rounds to 1, mix2 >> 11 = 2^53 - 1, is held at 1 - 2^-53).
//
// Distributions, x = F^-1(u):
//   uniform    x = min + u (max - min)
//   normal     boost::math::normal(mean, sd)
//   lognormal  of the value: sigma^2 = ln(1 + sd^2/mean^2), mu = ln(mean) - sigma^2/2,
//              boost::math::lognormal(mu, sigma) (its mean is `mean`, its sd `sd`)
//   truncated to [a, b] = [min, max]: x = F^-1(F(a) + u (F(b) - F(a))); when a lies above the
//              median the same is done with the complements Q = 1 - F,
//              x = Q^-1(Q(a) - u (Q(a) - Q(b))), so that an upper tail keeps its precision; the
//              result is clamped to [a, b] against the last ulp.
//   choice     choices[min(floor(u n), n - 1)]
//   integer inputs: the number rounded to nearest (std::nearbyint, ties to even).
//
// Latin hypercube (McKay, Beckman, Conover 1979), N samples: per input k a permutation pi_k of
// 0..N-1 by Fisher-Yates, for j = N-1 down to 1 swapping entries j and r_j with
//   r_j = mix2(p_k, j) mod (j + 1) in [0, j],  p_k = mix2(seed ^ 0x4c48535f5045524d, k)
// (the constant, "LHS_PERM", keeps the permutations' stream apart from the samples' seeds); then
//   u_{i,k} = (pi_k(i) + u'_{i,k}) / N,   u'_{i,k} the uniform above,
// one u in each stratum [j/N, (j+1)/N), and x = F^-1(u) as above (choices: the same index rule).
//
// Grid: sample i in mixed radix over the inputs' level counts, the first input varying slowest.
// The levels (grid_levels): a choice's choices; a uniform's `levels` values
// ((levels-1-j) min + j max)/(levels - 1) (levels = 1: the midpoint); a normal's or lognormal's the
// quantiles of its (truncated) distribution at u = (j + 0.5)/levels.
#include "campaign/sampling.hpp"

#include <algorithm>
#include <boost/math/distributions/lognormal.hpp>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace stemdem {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kPermutationStream = 0x4c48535f5045524dULL;  // "LHS_PERM"

std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t mix2(std::uint64_t a, std::uint64_t b) { return mix(a ^ mix(b)); }

constexpr double kBelowOne = 1.0 - 0x1p-53;  // the largest double below 1

double unit_uniform(std::uint64_t x) {
  return std::min((static_cast<double>(x >> 11) + 0.5) * 0x1p-53, kBelowOne);
}

std::string distribution_word(Distribution d) {
  switch (d) {
    case Distribution::Uniform: return "uniform";
    case Distribution::Normal: return "normal";
    case Distribution::Lognormal: return "lognormal";
    case Distribution::Choice: return "choice";
  }
  return "?";
}

[[noreturn]] void bad_input(const CampaignInput& input, const std::string& key,
                            const std::string& message) {
  throw InputError(input.where, input.path.empty() ? key : input.path + "." + key,
                   fmt::format("input '{}' ({}): {}", input.name,
                               distribution_word(input.distribution), message));
}

// F^-1 of `dist` truncated to [a, b] at u in (0, 1); `lowest` is the lower end of the support.
template <class Dist>
double truncated_quantile(const Dist& dist, double median, double a, double b, double lowest,
                          double u, const CampaignInput& input) {
  using boost::math::cdf;
  using boost::math::complement;
  using boost::math::quantile;
  a = std::max(a, lowest);
  // The CDF and its complement at the bounds, with the infinite and out-of-support ends by hand
  // (Boost's lognormal rejects them).
  const auto F = [&](double x) {
    if (x <= lowest) return 0.0;
    if (x == kInf) return 1.0;
    return cdf(dist, x);
  };
  const auto Q = [&](double x) {
    if (x <= lowest) return 1.0;
    if (x == kInf) return 0.0;
    return cdf(complement(dist, x));
  };
  constexpr double kTiny = std::numeric_limits<double>::min();
  double x = 0.0;
  if (a > median) {
    const double qa = Q(a), qb = Q(b);
    if (!(qa > qb)) bad_input(input, "min", fmt::format("the probability within [{}, {}] is 0 in "
                                                        "double precision; expected bounds that "
                                                        "hold some of the distribution", a, b));
    const double q = std::clamp(qa - u * (qa - qb), kTiny, kBelowOne);
    x = quantile(complement(dist, q));
  } else {
    const double fa = F(a), fb = F(b);
    if (!(fb > fa)) bad_input(input, "min", fmt::format("the probability within [{}, {}] is 0 in "
                                                        "double precision; expected bounds that "
                                                        "hold some of the distribution", a, b));
    const double p = std::clamp(fa + u * (fb - fa), kTiny, kBelowOne);
    x = quantile(dist, p);
  }
  return std::clamp(x, a, b);
}

// The input's number (or word) at u in (0, 1), before the integer rounding.
CampaignValue draw(const CampaignInput& input, double u) {
  switch (input.distribution) {
    case Distribution::Uniform:
      return input.min + u * (input.max - input.min);
    case Distribution::Normal: {
      const boost::math::normal dist(input.mean, input.sd);
      return truncated_quantile(dist, input.mean, input.min, input.max, -kInf, u, input);
    }
    case Distribution::Lognormal: {
      const double s2 = std::log1p((input.sd * input.sd) / (input.mean * input.mean));
      const double mu = std::log(input.mean) - 0.5 * s2;
      const boost::math::lognormal dist(mu, std::sqrt(s2));
      return truncated_quantile(dist, std::exp(mu), input.min, input.max, 0.0, u, input);
    }
    case Distribution::Choice: {
      const auto n = input.choices.size();
      const auto j = std::min(static_cast<std::size_t>(u * static_cast<double>(n)), n - 1);
      return input.choices[j];
    }
  }
  return 0.0;
}

CampaignValue finish(const CampaignInput& input, CampaignValue v) {
  if (input.integer) {
    if (auto* x = std::get_if<double>(&v)) *x = std::nearbyint(*x);
  }
  return v;
}

std::int64_t level_count(const CampaignInput& input) {
  return input.distribution == Distribution::Choice
             ? static_cast<std::int64_t>(input.choices.size())
             : input.levels;
}

// Level j of the input's grid (grid_levels' j-th entry).
CampaignValue level(const CampaignInput& input, std::int64_t j) {
  CampaignValue v;
  switch (input.distribution) {
    case Distribution::Choice:
      v = input.choices[static_cast<std::size_t>(j)];
      break;
    case Distribution::Uniform:
      // Weighted ends rather than min + j step: 0.3 to 1.3 in 6 levels gives 0.9, not
      // 0.8999999999999999, and the last level is max exactly.
      v = input.levels == 1 ? 0.5 * (input.min + input.max)
                            : (static_cast<double>(input.levels - 1 - j) * input.min +
                               static_cast<double>(j) * input.max) /
                                  static_cast<double>(input.levels - 1);
      break;
    case Distribution::Normal:
    case Distribution::Lognormal:
      v = draw(input, (static_cast<double>(j) + 0.5) / static_cast<double>(input.levels));
      break;
  }
  return finish(input, std::move(v));
}

void check_input(const CampaignInput& input, SamplingMethod method) {
  switch (input.distribution) {
    case Distribution::Uniform:
      if (!std::isfinite(input.min) || !std::isfinite(input.max) || !(input.min <= input.max))
        bad_input(input, "min", fmt::format("got min = {}, max = {}; expected finite bounds with "
                                            "min <= max", input.min, input.max));
      break;
    case Distribution::Lognormal:
      if (!(input.mean > 0.0) || !std::isfinite(input.mean))
        bad_input(input, "mean", fmt::format("got mean = {}; expected a finite mean > 0",
                                             input.mean));
      [[fallthrough]];
    case Distribution::Normal:
      if (!(input.sd > 0.0) || !std::isfinite(input.sd))
        bad_input(input, "sd", fmt::format("got sd = {}; expected a finite sd > 0", input.sd));
      if (!std::isfinite(input.mean))
        bad_input(input, "mean", fmt::format("got mean = {}; expected a finite mean", input.mean));
      if (std::isnan(input.min) || std::isnan(input.max) || !(input.min < input.max))
        bad_input(input, "min", fmt::format("got min = {}, max = {}; expected min < max",
                                            input.min, input.max));
      break;
    case Distribution::Choice:
      if (input.choices.empty())
        bad_input(input, "choices", "got no choices; expected at least one");
      break;
  }
  if (method == SamplingMethod::Grid && input.distribution != Distribution::Choice &&
      input.levels < 1)
    bad_input(input, "levels", fmt::format("got levels = {}; expected levels >= 1 with the grid "
                                           "method", input.levels));
}

}  // namespace

std::uint64_t sample_seed(std::uint64_t campaign_seed, std::int64_t index) {
  return mix2(campaign_seed, static_cast<std::uint64_t>(index));
}

CampaignSampler::CampaignSampler(const CampaignSpec& campaign) : campaign_(&campaign) {
  for (const auto& input : campaign.inputs) check_input(input, campaign.method);
  if (campaign.samples < 0)
    throw InputError(campaign.where, "samples",
                     fmt::format("got samples = {}; expected a count >= 0", campaign.samples));
  if (campaign.method == SamplingMethod::Grid) {
    std::int64_t product = 1;
    for (const auto& input : campaign.inputs) product *= level_count(input);
    if (product != campaign.samples)
      throw InputError(campaign.where, "samples",
                       fmt::format("got samples = {} with the grid method; expected the product "
                                   "of the inputs' levels, {}", campaign.samples, product));
  }
  if (campaign.method == SamplingMethod::LatinHypercube) {
    const auto n = static_cast<std::size_t>(campaign.samples);
    strata_.resize(campaign.inputs.size());
    for (std::size_t k = 0; k < campaign.inputs.size(); ++k) {
      auto& pi = strata_[k];
      pi.resize(n);
      std::iota(pi.begin(), pi.end(), std::int64_t{0});
      const std::uint64_t p = mix2(campaign.seed ^ kPermutationStream, k);
      for (std::size_t j = n; j-- > 1;) {
        const auto r = mix2(p, j) % (j + 1);  // modulo bias < N/2^64: immaterial
        std::swap(pi[j], pi[r]);
      }
    }
  }
}

std::vector<CampaignValue> CampaignSampler::values(std::int64_t index) const {
  const CampaignSpec& c = *campaign_;
  if (index < 0 || index >= c.samples)
    throw std::out_of_range(fmt::format("campaign '{}': sample index {} is outside [0, {})",
                                        c.name, index, c.samples));
  std::vector<CampaignValue> out;
  out.reserve(c.inputs.size());
  if (c.method == SamplingMethod::Grid) {
    // Mixed radix, the last input varying fastest: peel the digits from the back.
    out.resize(c.inputs.size());
    std::int64_t rest = index;
    for (std::size_t k = c.inputs.size(); k-- > 0;) {
      const std::int64_t n = level_count(c.inputs[k]);
      out[k] = level(c.inputs[k], rest % n);
      rest /= n;
    }
    return out;
  }
  const std::uint64_t s = sample_seed(c.seed, index);
  const auto n = static_cast<double>(c.samples);
  for (std::size_t k = 0; k < c.inputs.size(); ++k) {
    double u = unit_uniform(mix2(s, k));
    if (c.method == SamplingMethod::LatinHypercube)
      u = std::min((static_cast<double>(strata_[k][static_cast<std::size_t>(index)]) + u) / n,
                   kBelowOne);
    out.push_back(finish(c.inputs[k], draw(c.inputs[k], u)));
  }
  return out;
}

std::vector<CampaignValue> grid_levels(const CampaignInput& input) {
  check_input(input, SamplingMethod::Grid);
  std::vector<CampaignValue> out;
  const std::int64_t n = level_count(input);
  out.reserve(static_cast<std::size_t>(n));
  for (std::int64_t j = 0; j < n; ++j) out.push_back(level(input, j));
  return out;
}

}  // namespace stemdem
