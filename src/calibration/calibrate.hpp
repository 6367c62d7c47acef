#pragma once
// Calibration: the parameter set that makes the simulated tests match the measured curves.
//
// The search (docs/calibration.md):
//   1. start: beam theory on the curves (start_parameters), bounds around it (search_bounds);
//      every fitted parameter is mapped to [0, 1] (log scale for MOE, MOR, contact stiffness;
//      sigma_el as the ratio sigma_el / MOR, so that sigma_el < MOR always holds);
//   2. screening: the start and `screening_points` quasi-random points (a Halton sequence)
//      around it, simulated in parallel;
//   3. local searches: NLopt's BOBYQA (bounded, derivative-free) from the `starts` best distinct
//      points of the screening, the searches in parallel, each up to `max_evaluations`;
//   4. the best point; its uncertainty from the Jacobian of the residuals (central differences
//      of 1 % in each parameter, simulated in parallel): covariance s^2 (J^T J)^-1 with
//      s^2 = r.r / (m - p).
// Every simulation is a pure function of the parameters, and every choice is made from results
// gathered in a fixed order, so that the result does not depend on the number of threads.
#include <csignal>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "calibration/experiment.hpp"
#include "calibration/misfit.hpp"
#include "calibration/parameters.hpp"
#include "calibration/simulate.hpp"

namespace stemdem {

struct CalibrationOptions {
  // Parameters held at a value instead of fitted (any parameter; overrides the default set).
  std::vector<std::pair<Param, double>> fixed;
  // Fit the strain-rate factor of impacts (needs quasi-static and impact experiments).
  bool fit_strain_rate_factor = false;
  // 0: automatic. Quasi-static only: 2 local searches after 4 screening points per fitted
  // parameter in a box of +-0.25 (of the unit cube) around the start; with an impact (cheap
  // to simulate, but with more local minima): 4 searches after 25 points per parameter over
  // the whole box.
  int starts = 0;                // local searches
  int screening_points = 0;
  int max_evaluations = 0;       // per local search; 0: 120 (quasi-static only), 300 (impact)
  int threads = 0;               // 0: all cores
  SimulationSettings simulation;
  // Called after every simulation (from any thread, serialised): evaluations so far, best J.
  std::function<void(int evaluations, double best_objective)> on_progress;
  // Read before every simulation: once non-zero, calibrate() throws CalibrationInterrupted after
  // the simulations under way (a signal handler may set it; the Python API's Ctrl-C). May be null.
  const volatile std::sig_atomic_t* stop_requested = nullptr;
};

// A calibration stopped by CalibrationOptions::stop_requested.
class CalibrationInterrupted : public std::runtime_error {
 public:
  CalibrationInterrupted() : std::runtime_error("the calibration was interrupted") {}
};

struct ExperimentFit {
  PreparedExperiment prepared;
  Misfit misfit;
  SimulatedCurve curve;  // at the calibrated parameters
};

struct CalibrationResult {
  std::vector<Param> fitted;           // in Param order
  ParamValues start, lower, upper;     // lower/upper: bounds of the fitted ones [SI]
  ParamValues best;
  ParamValues standard_error;          // [SI]; 0 for parameters that were not fitted;
                                       // infinity when the curves do not determine it
  std::vector<std::vector<double>> correlation;  // between the fitted parameters
  double objective = 0.0;              // J at best
  std::vector<ExperimentFit> fits;
  int evaluations = 0;                 // simulations run (of all experiments together: one per
                                       // parameter set)
  int threads = 1;
  double wall_seconds = 0.0;
  std::vector<std::string> notes;      // how the start was found, ...
  std::vector<std::string> warnings;   // parameters outside the literature ranges, ...
};

// The parameters a set of experiments fits by default: the five material parameters, plus the
// damping ratio and the impactor contact (stiffness, restitution) when there is an impact, plus
// the strain-rate factor when asked (InputError when it cannot be fitted).
std::vector<Param> default_fitted_parameters(const std::vector<ExperimentSpec>& experiments,
                                             const CalibrationOptions& options);

CalibrationResult calibrate(const std::vector<ExperimentSpec>& experiments,
                            const CalibrationOptions& options = {});

// The literature range of fresh conifer stems (Lundstrom et al. 2008): MOE 10.6-15.6 GPa,
// MOR 43-59 MPa. Warnings for values outside it.
std::vector<std::string> literature_warnings(const ParamValues& p);
inline constexpr double kLiteratureMoeLow = 10.6e9, kLiteratureMoeHigh = 15.6e9;  // [Pa]
inline constexpr double kLiteratureMorLow = 43e6, kLiteratureMorHigh = 59e6;      // [Pa]

}  // namespace stemdem
