#pragma once
// Validation of contacts and rigid bodies: Hertz impacts against Hertz theory, the linear law's
// restitution, conservation of momentum and energy, a heavy impactor on an elastic stem against
// the spring-mass estimate, and the press test against beam theory with support indentation.
#include <vector>

#include "validation/cases.hpp"

namespace stemdem {

struct ImpactMeasure {
  double duration = 0.0;    // [s] contact duration (zero crossings of the overlap, interpolated)
  double peak_force = 0.0;  // [N]
  double rebound_ratio = 0.0;  // |v_out| / |v_in| along the normal
  double momentum_error = 0.0; // |P_end - P_0| / |P_0| (sphere-sphere)
  double energy_error = 0.0;   // |E_end - E_0| / E_0 (elastic)
};

// Sphere (R = 5 cm, 4.11 kg) on a fixed plane at 1 m/s with the Hertz law (E* = 2 GPa).
ImpactMeasure hertz_sphere_on_plane();
double hertz_duration_theory_plane();
double hertz_peak_force_theory_plane();
// Two free spheres head-on at +-0.5 m/s, Hertz.
ImpactMeasure hertz_sphere_on_sphere();
double hertz_duration_theory_spheres();
double hertz_peak_force_theory_spheres();
// Sphere on a plane with the linear law of restitution e.
ImpactMeasure linear_restitution(double e);

struct HeavyImpactResult {
  double peak_deflection = 0.0, deflection_theory = 0.0;  // [m]
  double duration = 0.0, duration_theory = 0.0;           // [s]
  double impactor_mass = 0.0, stem_mass = 0.0;            // [kg]
};
HeavyImpactResult heavy_impactor_on_stem();

struct PressResult {
  double slope = 0.0, slope_theory = 0.0;  // [N/m]
  double node_driven_slope = 0.0;          // [N/m] same stem, node-driven
};
PressResult press_three_point();

std::vector<ValidationCase> contact_validation_group(const std::string& group);
std::vector<std::string> contact_validation_groups();

}  // namespace stemdem
