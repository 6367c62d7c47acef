#pragma once
// Shared fixtures of the tests: the wood the physics tests build stems of, and the scenarios that
// several test files run (one definition, so that tests meant to run the same scenario do).
#include <string>

#include "physics/model.hpp"
#include "scenario/compile.hpp"
#include "scenario/spec.hpp"
#include "validation/cases.hpp"

namespace stemdem::test {

// The wood of the validation cases (validation_wood(): E 12 GPa, G = E/16, rho 900 kg/m^3,
// MOR 50 MPa, sigma_el 30 MPa, alpha_NL 0.2, alpha_Unld 1.2, kappa 0.89) as the scenario compiler
// resolves it for a stem; `damping` as the fraction of critical of every bond mode.
inline StemMaterial wood(double damping = 0.0) {
  MaterialSpec m = validation_wood();
  m.damping.normal = m.damping.shear = m.damping.twist = m.damping.bending = damping;
  return compile(beam_scenario(m, straight_stem("wood", 1.0, 0.08, 1), 1.0)).model.stems[0].material;
}

// --- Scenarios built in C++ --------------------------------------------------------------------

// "beam": 1 m x 8 cm of validation wood along +x in `segments` segments, node 0 clamped (all six
// DOFs), no gravity. The callers add their load or motion and their probe.
inline ScenarioSpec clamped_beam(int segments, double duration) {
  ScenarioSpec spec =
      beam_scenario(validation_wood(), straight_stem("beam", 1.0, 0.08, segments), duration);
  spec.supports.push_back(fixed_dofs("beam", 0, {Dof::X, Dof::Y, Dof::Z, Dof::RX, Dof::RY, Dof::RZ}));
  return spec;
}

// A 1 m x 8 cm cantilever of 20 segments under a constant tip force F [N] (downwards), probe at
// the tip.
inline ScenarioSpec probed_cantilever(double duration, double force = 1000.0) {
  ScenarioSpec spec = clamped_beam(20, duration);
  LoadSpec load;
  load.node = node_of("beam", -1);
  load.force = Vec3(0.0, 0.0, -force);
  spec.loads.push_back(load);
  ProbeSpec probe;
  probe.node = node_of("beam", -1);
  probe.direction = Vec3(0.0, 0.0, -1.0);
  spec.output.probe = probe;
  return spec;
}

// "bond": one 5 cm x 8 cm bond, node 0 clamped, node 1 free only to turn about y; the caller
// drives that turn (a MotionSpec of node 1, Dof::RY). Every DOF is fixed or driven, so the time
// step is given: 1e-5 s.
inline ScenarioSpec guided_bond(double duration) {
  ScenarioSpec spec =
      beam_scenario(validation_wood(), straight_stem("bond", 0.05, 0.08, 1), duration);
  spec.supports.push_back(fixed_dofs("bond", 0, {Dof::X, Dof::Y, Dof::Z, Dof::RX, Dof::RY, Dof::RZ}));
  spec.supports.push_back(fixed_dofs("bond", 1, {Dof::X, Dof::Y, Dof::Z, Dof::RX, Dof::RZ}));
  spec.simulation.time_step = 1e-5;
  return spec;
}

// The guided bond turned about y at a constant 1 rad/s until it breaks, well before `duration`:
// the rupture rotation, 4.33 theta_el = 0.0135 rad, comes at 13.5 ms.
inline ScenarioSpec breaking_bond(double duration) {
  ScenarioSpec spec = guided_bond(duration);
  MotionSpec turn;
  turn.node = node_of("bond", 1);
  turn.dof = Dof::RY;
  HistorySpec h;
  h.times = {0.0};
  h.values = {1.0};  // [rad/s]
  turn.velocity = h;
  spec.motions.push_back(turn);
  return spec;
}

// --- Scenario text -----------------------------------------------------------------------------

// A small cantilever with a probe, as a scenario file has it: a fraction of a second to run.
inline constexpr const char* kSmallScenario = R"([simulation]
duration = 0.01
gravity = [0, 0, 0]

[materials.spruce]
youngs_modulus = 13e9
density = 900
modulus_of_rupture = 51e6
elastic_limit_ratio = 0.6

[[stems]]
name = "stem"
material = "spruce"
start = [0, 0, 0]
end = [1, 0, 0]
diameter = 0.08
segments = 10

[[supports]]
stem = "stem"
node = 0
fixed = ["all"]

[[loads]]
stem = "stem"
node = -1
force = [0, 0, -100]

[output]
probe = { stem = "stem", node = -1 }
)";

}  // namespace stemdem::test
