#pragma once
// Validation of rocks (free spheres and clumps of spheres on planes and height-grid terrains)
// against closed forms of rigid-body mechanics:
//   rolling             sphere on a slope theta: rolling without slip a = 5/7 g sin(theta) when
//                       mu >= 2/7 tan(theta), else sliding a = g (sin(theta) - mu cos(theta)) with
//                       the spin growing at 5/2 mu g cos(theta) / R;
//   bounce              oblique impact on a slope: v_n,out / v_n,in = e; frictionless, v_t kept;
//                       sliding throughout, Delta v_t = mu (1 + e) v_n,in and
//                       Delta omega = 5/2 Delta v_t / R;
//   clump_inertia       mass and principal moments through compile(): separate spheres (Steiner),
//                       two overlapping equal spheres (lens volume, moments by slices), the box
//                       preset against the box, I_x = m (b^2 + c^2) / 3 ...;
//   torque_free         a free asymmetric clump: |L| and energy kept, the polhode period
//                       4 K(k) / omega_p (Landau & Lifshitz, Mechanics, section 37), the
//                       intermediate-axis flip, the nutation bound about the largest and smallest
//                       axes;
//   rolling_resistance  a sphere rolling on level ground stops after 0.7 v0^2 / (mu_r g);
//   terrain_plane       a planar height grid moves a rock as the plane does;
//   terrain_energy      the energy ledger of rocks bouncing down a bumpy 35 deg grid closes.
#include <string>
#include <vector>

#include "core/types.hpp"
#include "validation/cases.hpp"

namespace stemdem {

// --- Closed forms and measures, also used by the tests ----------------------------------------
// Least-squares slope of y against x (NaN with fewer than two distinct x).
double least_squares_slope(const std::vector<double>& x, const std::vector<double>& y);

// The union of two equal spheres of radius r [m] whose centres are d apart (0 <= d): its volume
// [m^3] and, at density rho [kg/m^3], its moments [kg·m^2] about its centre, about the line of
// centres (axial) and across it (transverse). d < 2r: by slices (exact Gauss-Legendre quadrature
// of the polynomial profile); d >= 2r: two separate spheres.
struct SphereUnion {
  double volume = 0.0;
  double axial = 0.0;
  double transverse = 0.0;
};
SphereUnion two_sphere_union(double r, double d, double density);
// The lens formula: 2 (4/3 pi r^3) - pi (4 r + d)(2 r - d)^2 / 12 for d < 2r.
double two_sphere_union_volume(double r, double d);

// Torque-free rigid body of principal moments I1 < I2 <= I3 (ascending) [kg·m^2], angular momentum
// |L| [kg·m^2/s] and kinetic energy E [J]: the period [s] of the body-frame components of omega
// (Landau & Lifshitz section 37; for L^2 > 2 E I2, T = 4 K(k) sqrt(I1 I2 I3 / ((I3 - I2)(L^2 -
// 2 E I1))), k^2 = (I2 - I1)(2 E I3 - L^2) / ((I3 - I2)(L^2 - 2 E I1)); for L^2 < 2 E I2, the
// same with I1 and I3 exchanged).
double polhode_period(const Vec3& inertia, double angular_momentum, double energy);
// The largest angle [rad] between principal axis `axis` (0 smallest, 2 largest) and L over the
// motion, from the two invariants: about axis 2, sin^2 = (2 E - L^2 / I3) / (L^2 (1/I2 - 1/I3));
// about axis 0, sin^2 = (L^2 / I1 - 2 E) / (L^2 (1/I1 - 1/I2)).
double nutation_bound(const Vec3& inertia, double angular_momentum, double energy, int axis);

// --- The cases ---------------------------------------------------------------------------------
// A sphere (R = 0.5 m, 2650 kg/m^3) released on a 30 deg plane with friction mu, linear law
// k = 1e8 N/m, e = 0.5. Fitted over the second half of `duration` [s].
struct SlopeRun {
  double acceleration = 0.0;  // [m/s^2] of the centre along the slope
  double spin_rate = 0.0;     // [rad/s^2] about n x (down-slope)
  double slip = 0.0;          // [m/s] contact-point speed at the end, v - omega R
  double speed = 0.0;         // [m/s] along the slope at the end
  Vec3 final_position = Vec3::Zero();  // [m]
  double travel = 0.0;                 // [m] distance from the start
};
// on_grid: the plane is a height grid (a temporary ESRI file) instead of a plane body.
SlopeRun sphere_on_slope(double mu, double duration, bool on_grid = false);

struct BounceResult {
  double normal_in = 0.0, normal_out = 0.0;          // [m/s] along the plane's normal (speeds)
  double tangential_in = 0.0, tangential_out = 0.0;  // [m/s] down the slope
  double spin_change = 0.0;  // [rad/s] about n x (down-slope)
  int steps_in_contact = 0;
};
// The same sphere, no gravity, hitting a 30 deg plane at 5 m/s, 30 deg from its surface (v_n
// 2.5 m/s, v_t 4.33 m/s), linear law k = 1e8 N/m with restitution e and friction mu, at the time
// step time_step_safety x the stability limit (SimulationSpec's default 0.2: the automatic step).
BounceResult oblique_bounce(double mu, double restitution, double time_step_safety);

struct RollingStop {
  double distance = 0.0;  // [m] travelled until the speed first reaches zero
  double time = 0.0;      // [s] then
  double dissipated = 0.0;        // [J] then: friction (rolling and sliding slip) + dashpot
  double initial_kinetic = 0.0;   // [J] 0.7 m v0^2
  double balance_error = 0.0;     // energy_balance_error then
};
// The sphere rolling without slip at v0 = 2 m/s on level ground (mu 0.8), rolling resistance mu_r.
RollingStop rolling_resistance_stop(double mu_r, bool on_grid = false);

struct TorqueFreeRun {
  double energy_drift = 0.0;    // max |E - E0| / E0
  double momentum_drift = 0.0;  // max ||L| - |L0|| / |L0|, L world
  double period = 0.0;          // [s] of the intermediate body-frame component of L (zero crossings)
  double period_theory = 0.0;   // [s] polhode_period
  double start_alignment = 0.0; // the spin axis . L / |L| at the start
  double min_alignment = 0.0;   // its least value over the run (< 0: the axis turned over)
  double max_angle = 0.0;       // [rad] largest angle between the spin axis and L
  double max_angle_theory = 0.0;  // [rad] nutation_bound (spin axes 0 and 2)
  Vec3 inertia = Vec3::Zero();  // [kg·m^2] principal moments
};
// A free clump of three separate spheres, no gravity, no contact, spinning at 2 pi rad/s about
// principal axis `axis` (0 smallest, 1 intermediate, 2 largest) with a perturbation of 1e-3 of
// that about each of the two others.
TorqueFreeRun torque_free_spin(int axis);

std::vector<ValidationCase> rock_validation_group(const std::string& group);
std::vector<std::string> rock_validation_groups();

}  // namespace stemdem
