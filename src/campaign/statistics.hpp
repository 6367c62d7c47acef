#pragma once
// The statistics of a campaign's results (docs/campaigns.md, "Results"):
//   Wilson score interval of a proportion k/n at z = 1.959964 (95 %):
//     centre = (p + z^2/2n) / (1 + z^2/n),  half = z sqrt(p(1-p)/n + z^2/4n^2) / (1 + z^2/n)
//   quantiles: linear interpolation between order statistics (Hyndman & Fan type 7, as numpy's
//     and R's default): h = (n-1) q, x_floor(h) + (h - floor h)(x_floor(h)+1 - x_floor(h))
//   Spearman's rank correlation: Pearson's correlation of the ranks, ties given their mean rank.
// NaN entries are ignored: by quantile and summarise (count excludes them), and by spearman the
// pairs with a NaN on either side. Arguments outside the stated ranges: std::invalid_argument.
#include <optional>
#include <string>
#include <vector>

namespace stemdem {

struct ProportionInterval {
  double proportion = 0.0;  // k / n
  double low = 0.0;         // Wilson 95 % bounds
  double high = 0.0;
};
// n > 0, 0 <= k <= n.
ProportionInterval wilson_interval(long k, long n, double z = 1.959963984540054);

// q in [0, 1]; values need not be sorted; empty values: NaN.
double quantile(std::vector<double> values, double q);

struct NumericSummary {
  long count = 0;
  double mean = 0.0, sd = 0.0;  // sd: sample standard deviation (n - 1), 0 for one value
  double min = 0.0, max = 0.0;
  double q05 = 0.0, q50 = 0.0, q95 = 0.0;
};
// No values (or NaN only): count 0, the rest NaN.
NumericSummary summarise(const std::vector<double>& values);

// Spearman's rho of paired values (same length); nullopt when fewer than 3 pairs or when either
// side is constant (the correlation is undefined).
std::optional<double> spearman(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace stemdem
