#pragma once
// A function of time given by points (t_k, v_k), linear in between and constant outside
// [t_0, t_last]. Used for load histories and prescribed motions (loading–unloading cycles).
#include <vector>

namespace stemdem {

// Linear interpolation of (times, values) at t, constant outside (times strictly increasing,
// the same size as values, not empty): what PiecewiseLinear evaluates, on borrowed arrays.
double interpolate_linear(const std::vector<double>& times, const std::vector<double>& values,
                          double t);

class PiecewiseLinear {
 public:
  PiecewiseLinear() = default;                 // the zero function
  explicit PiecewiseLinear(double constant);   // a constant
  // times must be strictly increasing and the same size as values (checked by the caller's
  // validation; the constructor only asserts).
  PiecewiseLinear(std::vector<double> times, std::vector<double> values);

  double operator()(double t) const;
  // Integral from times.front() (or from 0 for a constant) to t: exact for the piecewise-linear
  // function (piecewise quadratic). Used to turn a velocity history into a displacement.
  double integral(double t) const;
  double slope(double t) const;  // right derivative
  bool empty() const { return times_.empty(); }
  const std::vector<double>& times() const { return times_; }
  const std::vector<double>& values() const { return values_; }

 private:
  std::vector<double> times_;
  std::vector<double> values_;
};

}  // namespace stemdem
