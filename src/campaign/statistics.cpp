// The statistics of a campaign's results (statistics.hpp has the equations):
//   Wilson score interval: E. B. Wilson, "Probable inference, the law of succession, and
//     statistical inference", J. Am. Stat. Assoc. 22 (1927) 209-212.
//   Quantiles: R. J. Hyndman, Y. Fan, "Sample quantiles in statistical packages", Am. Stat. 50
//     (1996) 361-365, definition 7.
//   Spearman's rho: Pearson's r of the mid-ranks, r = sum dx dy / sqrt(sum dx^2 sum dy^2).
#include "campaign/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace stemdem {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> without_nan(const std::vector<double>& values) {
  std::vector<double> kept;
  kept.reserve(values.size());
  for (const double v : values)
    if (!std::isnan(v)) kept.push_back(v);
  return kept;
}

// Type 7 on values already sorted and free of NaN (at least one).
double sorted_quantile(const std::vector<double>& sorted, double q) {
  const double h = static_cast<double>(sorted.size() - 1) * q;
  const double below = std::floor(h);
  const auto i = static_cast<std::size_t>(below);
  if (i + 1 >= sorted.size()) return sorted.back();  // q = 1
  return sorted[i] + (h - below) * (sorted[i + 1] - sorted[i]);
}

void check_q(double q) {
  if (!(q >= 0.0 && q <= 1.0))
    throw std::invalid_argument("quantile: q = " + std::to_string(q) + ", expected 0 <= q <= 1");
}

// Ranks from 1, tied values given the mean of the ranks they share.
std::vector<double> mid_ranks(const std::vector<double>& values) {
  const std::size_t n = values.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  std::vector<double> ranks(n);
  for (std::size_t first = 0; first < n;) {
    std::size_t last = first + 1;  // one past the tied run
    while (last < n && values[order[last]] == values[order[first]]) ++last;
    // Ranks first+1 .. last, their mean (first + 1 + last) / 2.
    const double rank = 0.5 * static_cast<double>(first + 1 + last);
    for (std::size_t k = first; k < last; ++k) ranks[order[k]] = rank;
    first = last;
  }
  return ranks;
}

}  // namespace

ProportionInterval wilson_interval(long k, long n, double z) {
  if (n <= 0 || k < 0 || k > n)
    throw std::invalid_argument("wilson_interval: k = " + std::to_string(k) + ", n = " +
                                std::to_string(n) + ", expected n > 0 and 0 <= k <= n");
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double denominator = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denominator;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / denominator;
  ProportionInterval out;
  out.proportion = p;
  // At k = 0 and k = n the formula's bound is exactly 0 and 1: rounding must not move it off.
  out.low = k == 0 ? 0.0 : std::max(0.0, centre - half);
  out.high = k == n ? 1.0 : std::min(1.0, centre + half);
  return out;
}

double quantile(std::vector<double> values, double q) {
  check_q(q);
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  return sorted_quantile(values, q);
}

NumericSummary summarise(const std::vector<double>& values) {
  std::vector<double> sorted = without_nan(values);
  NumericSummary s;
  s.count = static_cast<long>(sorted.size());
  if (sorted.empty()) {
    s.mean = s.sd = s.min = s.max = s.q05 = s.q50 = s.q95 = kNaN;
    return s;
  }
  std::sort(sorted.begin(), sorted.end());
  const double n = static_cast<double>(sorted.size());
  // Two passes: the squared deviations from the mean, not sum x^2 - n mean^2 (cancellation).
  s.mean = std::accumulate(sorted.begin(), sorted.end(), 0.0) / n;
  double squares = 0.0;
  for (const double v : sorted) squares += (v - s.mean) * (v - s.mean);
  s.sd = sorted.size() > 1 ? std::sqrt(squares / (n - 1.0)) : 0.0;
  s.min = sorted.front();
  s.max = sorted.back();
  s.q05 = sorted_quantile(sorted, 0.05);
  s.q50 = sorted_quantile(sorted, 0.50);
  s.q95 = sorted_quantile(sorted, 0.95);
  return s;
}

std::optional<double> spearman(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size())
    throw std::invalid_argument("spearman: " + std::to_string(x.size()) + " x values and " +
                                std::to_string(y.size()) + " y values, expected pairs");
  std::vector<double> xs, ys;
  xs.reserve(x.size());
  ys.reserve(y.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isnan(x[i]) && !std::isnan(y[i])) {
      xs.push_back(x[i]);
      ys.push_back(y[i]);
    }
  if (xs.size() < 3) return std::nullopt;
  const std::vector<double> rx = mid_ranks(xs), ry = mid_ranks(ys);
  // Both rank sets have the mean (n + 1) / 2, whatever the ties.
  const double mean = 0.5 * static_cast<double>(xs.size() + 1);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    const double dx = rx[i] - mean, dy = ry[i] - mean;
    sxy += dx * dy;
    sxx += dx * dx;
    syy += dy * dy;
  }
  if (sxx == 0.0 || syy == 0.0) return std::nullopt;  // a constant side: all ranks at the mean
  return std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
}

}  // namespace stemdem
