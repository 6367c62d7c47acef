#pragma once
// The validation suite: each case runs the simulator on a problem with an independent answer
// (beam theory, the exact piecewise-linear bending law, conservation of energy) and reports the
// relative error against a tolerance. `stemdem validate` prints them; the tests assert them.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/names.hpp"
#include "scenario/spec.hpp"

namespace stemdem {

struct ValidationCase {
  std::string name;
  double model = 0.0;      // the simulator's value
  double reference = 0.0;  // the independent value
  double rel_error = 0.0;  // |model - reference| / |reference| (or as the case defines)
  double tolerance = 0.0;
  bool passed = false;
  std::string unit;        // of model/reference
  std::string note;        // what is compared, in a few words
};

ValidationCase make_case(std::string name, double model, double reference, double tolerance,
                         std::string unit, std::string note);

// --- Building blocks, also used by the tests ---------------------------------------------------
// Wood of the validation cases: E 12 GPa, G = E/16, rho 900 kg/m^3, MOR 50 MPa, sigma_el 30 MPa,
// alpha_NL 0.2, alpha_Unld 1.2, kappa 0.89.
MaterialSpec validation_wood();
// A straight stem along +x from the origin.
StemSpec straight_stem(const std::string& name, double length, double diameter, int segments);
// Scenario skeleton: one material, one stem, no gravity, the given duration.
ScenarioSpec beam_scenario(const MaterialSpec& material, const StemSpec& stem, double duration);
// Node `node` of stem `stem` (negative: counted from the end, -1 the last).
NodeSelectorSpec node_of(const std::string& stem, int node);
// A support of that node that blocks the `fixed` world DOFs.
SupportSpec fixed_dofs(const std::string& stem, int node, std::vector<Dof> fixed);

// Period [s] of an oscillation x sampled at times t: twice the mean time between its zero
// crossings, each interpolated linearly between samples. A crossing counts only once the signal
// has gone past +-threshold on the other side, so that the wiggles of higher modes near zero add
// none. NaN with fewer than 3 crossings.
double period_from_zero_crossings(const std::vector<double>& t, const std::vector<double>& x,
                                  double threshold = 0.0);

// Static tip deflection [m] of a cantilever (clamped at x = 0) under a tip force F.
double cantilever_tip_deflection(int segments, double shear_modulus, double force);
// Static mid-span deflection [m] of a simply supported beam under a central force F.
double simply_supported_deflection(int segments, double force);
// The same two by the static solver ([simulation] solver = "static"), wood G: [m].
double static_cantilever_tip_deflection(int segments, double force);
double static_simply_supported_deflection(int segments, double force);

enum class BeamSupport { Cantilever, SimplySupported };
// Their names in the case names.
inline constexpr std::array<NamedValue<BeamSupport>, 2> kBeamSupportNames = {{
    {BeamSupport::Cantilever, "cantilever"},
    {BeamSupport::SimplySupported, "simply supported"},
}};
// Frequency [Hz] of bending mode `mode` (1 or 2), measured from a free vibration started with the
// mode's velocity shape, by zero crossings of the modal coordinate.
double measured_bending_frequency(BeamSupport support, int mode, int segments);
// Frequency [Hz] of vertical bending mode `mode` of the same beam by modal analysis (run/modes.hpp).
double modal_bending_frequency(BeamSupport support, int mode, int segments);
// Euler-Bernoulli frequency [Hz] of the same beam.
double bending_frequency_theory(BeamSupport support, int mode);
// Axial wave speed [m/s] from the first axial mode of a fixed-free bar, c = 4 L f.
double measured_axial_wave_speed(int segments);

struct ThreePointResult {
  double slope = 0.0;             // [N/m] elastic stiffness
  double slope_theory = 0.0;      // 48EI/L^3 with the shear term
  double first_yield_load = 0.0;  // [N]
  double peak_load = 0.0;         // [N]
  double yield_theory = 0.0;      // 4 M_Elast / (L - l)
  double peak_theory = 0.0;       // 4 M_Rupt / (L - l)
  double yield_continuum = 0.0;   // 4 M_Elast / L
  double peak_continuum = 0.0;    // 4 M_Rupt / L
  int failed_bond = -1;           // first bond to break
  int mid_node = 0;
  double energy_balance_error = 0.0;  // |balance| / work in
  double work_in = 0.0;               // [J]
  double plastic_work = 0.0;          // [J]
};
// Node-driven three-point bending to failure: supports at the end nodes (pinned, roller), the
// mid-span node driven down at `rate` [m/s].
ThreePointResult three_point_bending(int segments, double rate);

struct CyclicBondResult {
  double max_rel_error = 0.0;  // moment history against the exact expectation, / M_Rupt
  double yield_moment = 0.0;   // [N·m] |M| at the first yield
  double failure_moment = 0.0; // [N·m] |M| in the step before failure
  double m_elast = 0.0, m_rupt = 0.0;
  bool broke = false;
  bool yielded_in_reverse = false;  // the moment reached the envelope on the reverse leg
  double plastic_work = 0.0, plastic_work_expected = 0.0;  // [J]
};
// One bond (one-segment stem), node 0 clamped, node 1 turned about the bending axis at angle
// `direction` [rad] from body y in the y-z plane along a cyclic history: load past M_Elast,
// unload, reload to the envelope, reverse, then load to failure.
CyclicBondResult single_bond_cyclic(double direction);

// Largest relative change of any bond force or moment magnitude when a loaded cantilever is
// moved rigidly (rotation and translation, in many small increments).
double rigid_motion_force_change();

// Largest |E(t) - E(0)| / E(0) of kinetic + elastic energy over `periods` periods of an undamped
// cantilever in free vibration.
double free_vibration_energy_drift(int periods);

// --- The suite -------------------------------------------------------------------------------
std::vector<std::string> validation_case_groups();
// Runs one group of cases (names from validation_case_groups()).
std::vector<ValidationCase> run_validation_group(const std::string& group);
// All groups; on_case is called after each case (for progress output).
std::vector<ValidationCase> run_validation_suite(
    const std::function<void(const ValidationCase&)>& on_case = {});

}  // namespace stemdem
