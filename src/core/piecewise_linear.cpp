#include "core/piecewise_linear.hpp"

#include <algorithm>
#include <cassert>

namespace stemdem {

PiecewiseLinear::PiecewiseLinear(double constant) : times_{0.0}, values_{constant} {}

PiecewiseLinear::PiecewiseLinear(std::vector<double> times, std::vector<double> values)
    : times_(std::move(times)), values_(std::move(values)) {
  assert(times_.size() == values_.size());
}

// Index k of the interval [t_k, t_{k+1}) that holds t, or -1 before the first point.
static std::ptrdiff_t interval_of(const std::vector<double>& times, double t) {
  auto it = std::upper_bound(times.begin(), times.end(), t);
  return (it - times.begin()) - 1;
}

double interpolate_linear(const std::vector<double>& times, const std::vector<double>& values,
                          double t) {
  const auto k = interval_of(times, t);
  if (k < 0) return values.front();
  const auto i = static_cast<std::size_t>(k);
  if (i + 1 >= times.size()) return values.back();
  const double w = (t - times[i]) / (times[i + 1] - times[i]);
  return (1.0 - w) * values[i] + w * values[i + 1];
}

double PiecewiseLinear::operator()(double t) const {
  if (times_.empty()) return 0.0;
  return interpolate_linear(times_, values_, t);
}

double PiecewiseLinear::slope(double t) const {
  if (times_.size() < 2) return 0.0;
  const auto k = interval_of(times_, t);
  if (k < 0) return 0.0;
  const auto i = static_cast<std::size_t>(k);
  if (i + 1 >= times_.size()) return 0.0;
  return (values_[i + 1] - values_[i]) / (times_[i + 1] - times_[i]);
}

double PiecewiseLinear::integral(double t) const {
  if (times_.empty()) return 0.0;
  if (t <= times_.front()) return values_.front() * (t - times_.front());
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < times_.size(); ++i) {
    const double a = times_[i];
    if (t <= times_[i + 1]) return sum + 0.5 * (values_[i] + (*this)(t)) * (t - a);
    sum += 0.5 * (values_[i] + values_[i + 1]) * (times_[i + 1] - a);
  }
  return sum + values_.back() * (t - times_.back());
}

}  // namespace stemdem
