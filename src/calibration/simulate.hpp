#pragma once
// An experiment as a simulation: the scenario of a quasi-static three-point bending test or of a
// drop-weight impact, built from the experiment file and a parameter set, run, and read at the
// measured samples.
//
// Set-up (both kinds): the stem along x from 0 to its length, on two fixed steel cylinder
// supports (axis y, below it, touching), `span` apart and centred; the node nearest to the load
// point has its x and y translations and its twist blocked (the supports are frictionless, so
// nothing else holds the stem in x, y or about its axis; in three-point bending those are zero
// anyway). Supports and nose: linear contact, 2e8 N/m, restitution 0.5, no friction.
//
// Quasi-static: no gravity (lab forces are tared), a fixed steel cylinder nose (axis y, above
// the load point, touching) driven along the measured displacement path: the path is cut into
// monotone legs at its turning points (reversals of more than 2 % of the largest displacement)
// and each leg is run at constant speed with short smooth ramps at its ends. The speed is the
// lab rate, or faster when that would take longer than needed to stay quasi-static: the
// displacement at the estimated elastic limit is reached after at least
// SimulationSettings::quasi_static_periods first-mode periods of the simply supported stem. Every measured sample is
// compared at the time the nose passes its displacement. Cundall damping 0.2 removes the
// dynamics without changing the equilibrium.
//
// Impact: gravity, a free impactor (cylinder across the stem or sphere) of the given mass,
// guided (x and y translations and rotations blocked), starting in contact with the stem at the
// load point with the impact velocity (from drop_height: sqrt(2 g h)). Measured time counts from
// first contact. Impactor-stem contact: linear, with the calibrated stiffness and restitution.
// E, sigma_el and MOR are multiplied by the strain-rate factor.
#include <string>
#include <vector>

#include "calibration/experiment.hpp"
#include "calibration/parameters.hpp"
#include "run/runner.hpp"
#include "scenario/spec.hpp"

namespace stemdem {

struct SimulationSettings {
  int segments = 0;               // of the stem; 0: automatic, the nearest to span / 25 (>= 12)
  double time_step_safety = 0.8;  // of the rigorous stability limit (physics/timestep.hpp)
  // Quasi-static: first-mode periods before the estimated elastic limit is reached (sets the
  // nose speed when the lab rate is slower).
  double quasi_static_periods = 10.0;
  // How quasi-static experiments are solved: as equilibria along the nose's path (the static
  // solver, docs/model.md section 14; kStaticLoadSteps history rows) or by explicit dynamics
  // (the path at the speed above). Impacts are always dynamic.
  SolverKind quasi_static_solver = SolverKind::Static;
};

// History rows of a static quasi-static simulation (the load steps between the path's
// breakpoints and the events): the sampled curve is interpolated between them.
inline constexpr int kStaticLoadSteps = 1000;

// What is fixed for all the simulations of one experiment in a calibration.
struct PreparedExperiment {
  ExperimentSpec experiment;
  int segments = 0;
  double time_step_safety = 0.8;
  SolverKind solver = SolverKind::Dynamic;  // quasi-static: SimulationSettings::quasi_static_solver
  double duration = 0.0;          // [s] simulated
  double history_interval = 0.0;  // [s]
  std::vector<double> sample_time;  // [s] simulated time of each measured sample
  // [s] simulated time of the measured failure, -1: the stem did not break. Quasi-static: the
  // middle of the first sample interval after the peak force in which the force falls through
  // half of it in a leg of the path where the displacement does not decrease (an unloading is
  // not a failure); impact: ExperimentSpec::failure_time.
  double measured_failure_time = -1.0;
  // [s] the end of the measured curve before the failure (quasi-static: the last sample before
  // the fall; impact: the failure time); the whole curve when it did not break.
  double intact_until = 0.0;
  // quasi-static
  double nose_speed = 0.0;        // [m/s]
  HistorySpec nose_velocity_z;    // [m/s] (downward: negative)
  std::vector<double> turning_displacement;  // [m] nose displacement at the ends of the legs
  // impact
  double impact_velocity = 0.0;   // [m/s]
};

// Prepares an experiment: the discretisation, and for a quasi-static test the loading path at a
// speed chosen from `start` (the parameter set the calibration starts from, so that it is the
// same for every evaluation).
PreparedExperiment prepare_experiment(const ExperimentSpec& experiment, const ParamValues& start,
                                      const SimulationSettings& settings = {});

// The scenario of a prepared experiment with parameters p (a regular scenario: it can be
// written to a file and run with `stemdem run`).
ScenarioSpec experiment_scenario(const PreparedExperiment& prepared, const ParamValues& p,
                                 bool allow_failure = true);

struct SimulatedCurve {
  // The run's history rows: time [s], force of the nose or impactor on the stem [N], its
  // displacement [m].
  std::vector<double> time, force, displacement;
  std::vector<double> max_stress;  // [Pa] largest bending stress |M| / W of the intact bonds
  bool broke = false;
  double failure_time = -1.0;  // [s]
  double peak_force = 0.0;     // [N] largest force of the run
  // At the measured samples (for reports and figures).
  std::vector<double> sample_force, sample_displacement;

  // Linear interpolation of the history at t [s]; after the end of a run that stopped after a
  // failure the force is 0 and the displacement the last one.
  double force_at(double t) const;
  double displacement_at(double t) const;
};

// Runs the experiment's scenario with p. Throws SimulationError if the run goes unstable.
// Without `allow_failure` the bonds cannot break (MOR is raised a millionfold) and the run ends
// shortly after the measured failure: the stem's response before it breaks, which does not
// depend on MOR, and the stress history from which MOR follows.
SimulatedCurve simulate(const PreparedExperiment& prepared, const ParamValues& p,
                        bool allow_failure = true);

// The first-mode period of the simply supported stem of experiment e with Young's modulus E [s].
double first_period(const ExperimentSpec& e, double youngs_modulus);

}  // namespace stemdem
