#pragma once
// How far a simulated curve is from the measured one.
//
// Per experiment, the two curves are compared along the measured path: at N points t_i (N = the
// larger of 2000 and twice the number of samples)
// spread evenly over the measured part of the simulation (for a quasi-static test the simulated
// time runs along the measured displacement path at constant nose speed, so the points are
// spread evenly along the path, unloading included; for an impact it is the measured time). The
// measured curve is interpolated linearly between its samples, the simulated one between its
// history rows:
//   force NRMSE        e_F = sqrt(mean_i (F_sim(t_i) - F(t_i))^2) / max_k |F_k|
//   displacement NRMSE e_d = sqrt(mean_i (d_sim(t_i) - d(t_i))^2) / max_k |d_k|   (impact, if
//                      measured)
//   misfit             m   = e_F (quasi-static), sqrt((e_F^2 + e_d^2) / 2) (impact with d)
//   peak-force error   (max F_sim - max F) / max F   (reported, not part of m)
//   before failure     e_F while both are intact (up to the last measured sample before the
//                      fall and the last simulated row before the break), and the
//                      failure's error apart: quasi-static (d_sim(t_fail,sim) - d(t_fail)) /
//                      d(t_fail), the nose displacements at the simulated and measured
//                      failures; impact (t_fail,sim - t_fail) [s]. Reported, not part of m: a
//                      simulated break a sample early or late counts that sample as a 100 %
//                      error in e_F, which says nothing about the curve before it.
// Comparing the interpolated curves rather than the samples keeps m continuous when a failure
// moves from one sample interval to the next (the area between a sharp simulated drop and the
// measured one changes smoothly), which the derivative-free search needs.
// Over experiments with weights w_e, the calibration minimises J = sum_e w_e m_e^2 / sum_e w_e.
// The residual vector r (r . r = J) is what the uncertainty is computed from.
#include <vector>

#include "calibration/experiment.hpp"
#include "calibration/simulate.hpp"

namespace stemdem {

struct Misfit {
  double force_nrmse = 0.0;
  double displacement_nrmse = -1.0;  // -1: not measured
  double value = 0.0;                // m
  double peak_force_measured = 0.0;  // [N]
  double peak_force_simulated = 0.0; // [N] the largest force of the whole simulated history
  double peak_force_error = 0.0;     // relative
  double force_nrmse_before_failure = 0.0;  // e_F up to the measured failure (all: none)
  // Quasi-static: relative error of the nose displacement at failure; impact: of the failure
  // time [s]. NaN unless both the measurement and the simulation broke.
  double failure_error = 0.0;
};

// [s] width of the moving average through which impact curves are compared.
inline constexpr double kImpactFilterWidth = 0.5e-3;

// N: the larger of 2000 and twice the number of measured samples.
int comparison_points(const PreparedExperiment& experiment);

// `until` [s] > 0: compare only up to that simulated time (the part before a failure).
Misfit misfit(const PreparedExperiment& experiment, const SimulatedCurve& simulated,
              double until = -1.0);

// Appends the experiment's residuals, scaled so that their sum of squares is
// weight / total_weight * m^2.
void append_residuals(const PreparedExperiment& experiment, const SimulatedCurve& simulated,
                      double total_weight, std::vector<double>& residuals, double until = -1.0);

}  // namespace stemdem
