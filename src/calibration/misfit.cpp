#include "calibration/misfit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/piecewise_linear.hpp"

namespace stemdem {

namespace {

double largest_magnitude(const std::vector<double>& v) {
  double m = 0.0;
  for (const double x : v) m = std::max(m, std::abs(x));
  return m;
}


// The comparison points: kComparisonPoints midpoints of equal intervals of the measured span
// (up to `until` when > 0).
double comparison_time(const PreparedExperiment& e, int i, int points, double until) {
  const double t0 = e.sample_time.front();
  const double t1 = until > 0.0 ? std::min(until, e.sample_time.back()) : e.sample_time.back();
  return t0 + (i + 0.5) / points * (t1 - t0);
}

bool uses_displacement(const ExperimentSpec& e) {
  return e.kind == ExperimentKind::Impact && !e.curve.displacement.empty();
}

// Appends (sim - measured) / max |measured| / sqrt(N) * factor at every comparison point, for
// the force (or the displacement).
void scaled_differences(const PreparedExperiment& e, const SimulatedCurve& s, bool displacement,
                        double factor, double until, std::vector<double>& out) {
  const std::vector<double>& measured = displacement ? e.experiment.curve.displacement
                                                     : e.experiment.curve.force;
  const double scale = largest_magnitude(measured);
  const int points = comparison_points(e);
  const double k = scale > 0.0 ? factor / (scale * std::sqrt(double(points))) : 0.0;
  std::vector<double> difference(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    const double t = comparison_time(e, i, points, until);
    const double sim = displacement ? s.displacement_at(t) : s.force_at(t);
    difference[static_cast<std::size_t>(i)] = sim - interpolate_linear(e.sample_time, measured, t);
  }
  // Impacts: both curves through the same centred moving average of kImpactFilterWidth, which
  // keeps the response of the stem and leaves out the contact chatter that depends on the
  // discretisation (the filter is linear: filtering the difference is the same).
  int half = 0;
  if (e.experiment.kind == ExperimentKind::Impact) {
    const double spacing = (comparison_time(e, 1, points, until) - comparison_time(e, 0, points, until));
    half = spacing > 0.0 ? static_cast<int>(0.5 * kImpactFilterWidth / spacing) : 0;
  }
  for (int i = 0; i < points; ++i) {
    if (half == 0) {
      out.push_back(k * difference[static_cast<std::size_t>(i)]);
      continue;
    }
    const int lo = std::max(0, i - half), hi = std::min(points - 1, i + half);
    double sum = 0.0;
    for (int j = lo; j <= hi; ++j) sum += difference[static_cast<std::size_t>(j)];
    out.push_back(k * sum / (hi - lo + 1));
  }
}

double norm(const std::vector<double>& r) {
  double s = 0.0;
  for (const double x : r) s += x * x;
  return std::sqrt(s);
}

}  // namespace

int comparison_points(const PreparedExperiment& e) {
  return std::max(2000, 2 * static_cast<int>(e.sample_time.size()));
}

Misfit misfit(const PreparedExperiment& e, const SimulatedCurve& s, double until) {
  Misfit m;
  std::vector<double> r;
  scaled_differences(e, s, /*displacement=*/false, 1.0, until, r);
  m.force_nrmse = norm(r);
  m.value = m.force_nrmse;
  if (uses_displacement(e.experiment)) {
    r.clear();
    scaled_differences(e, s, /*displacement=*/true, 1.0, until, r);
    m.displacement_nrmse = norm(r);
    m.value = std::sqrt(0.5 * (m.force_nrmse * m.force_nrmse +
                               m.displacement_nrmse * m.displacement_nrmse));
  }
  // Before the failure: while both are intact, up to the last measured sample before the fall
  // and the last simulated row before the break.
  double intact = e.measured_failure_time >= 0.0 ? e.intact_until : -1.0;
  if (s.broke) {
    const auto row = std::lower_bound(s.time.begin(), s.time.end(), s.failure_time);
    if (row != s.time.begin()) intact = intact > 0.0 ? std::min(intact, *(row - 1)) : *(row - 1);
  }
  m.force_nrmse_before_failure = m.force_nrmse;
  if (intact > 0.0 && (until <= 0.0 || until > intact)) {
    r.clear();
    scaled_differences(e, s, /*displacement=*/false, 1.0, intact, r);
    m.force_nrmse_before_failure = norm(r);
  }
  m.failure_error = std::numeric_limits<double>::quiet_NaN();
  if (e.measured_failure_time >= 0.0 && s.broke) {
    if (e.experiment.kind == ExperimentKind::Impact) {
      m.failure_error = s.failure_time - e.measured_failure_time;
    } else {
      const double measured =
          interpolate_linear(e.sample_time, e.experiment.curve.displacement, e.measured_failure_time);
      if (measured != 0.0) m.failure_error = s.displacement_at(s.failure_time) / measured - 1.0;
    }
  }
  const std::vector<double>& force = e.experiment.curve.force;
  m.peak_force_measured = *std::max_element(force.begin(), force.end());
  m.peak_force_simulated = s.peak_force;
  m.peak_force_error = m.peak_force_measured > 0.0
                           ? (m.peak_force_simulated - m.peak_force_measured) / m.peak_force_measured
                           : 0.0;
  return m;
}

void append_residuals(const PreparedExperiment& e, const SimulatedCurve& s, double total_weight,
                      std::vector<double>& residuals, double until) {
  const double w = std::sqrt(e.experiment.weight / total_weight);
  if (uses_displacement(e.experiment)) {
    scaled_differences(e, s, false, w * std::sqrt(0.5), until, residuals);
    scaled_differences(e, s, true, w * std::sqrt(0.5), until, residuals);
  } else {
    scaled_differences(e, s, false, w, until, residuals);
  }
}

}  // namespace stemdem
