#pragma once
// One explicit time step (velocity Verlet, kick-drift-kick), as a named list of stages:
//   1. kick_and_drift      v += dt/2 F/m, L += dt/2 T; constraints; x += dt v; q = exp(w dt) q
//   2. compute_forces      gravity, bonds, point loads, Cundall local damping
//   3. kick                v += dt/2 F/m, L += dt/2 T; constraints and their reactions
//   4. account_energy      kinetic energy, work of every force over the step
// Rotations: angular momentum L (world) is integrated; w = R I^-1 R^T L with the node's
// axisymmetric inertia (axial about body x, transverse about body y, z). Allocation-free.
#include "physics/model.hpp"
#include "physics/state.hpp"

namespace stemdem {

// Advances the state by model.time_step. Failure and first-yield events are appended to
// state.failures and state.yields.
void step(const Model& model, State& state);

// Completes a state at time 0 after its velocities were set: angular momenta, forces of time 0,
// reactions, energies and State::initial_energy.
void initialize_dynamics(const Model& model, State& state);

// Body x axis (the stem axis) of an orientation, in the world frame: first column of R(q).
inline Vec3 body_axis(const Quat& q) {
  const double x = q.x(), y = q.y(), z = q.z(), w = q.w();
  return Vec3(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y));
}

// w = R I^-1 R^T L for node n, with I axisymmetric about the body axis a:
// R I^-1 R^T = (1/I_t) 1 + (1/I_a - 1/I_t) a a^T.
inline Vec3 angular_velocity_from_momentum(const Model& m, const State& s, NodeIndex n,
                                           const Vec3& angular_momentum) {
  const Vec3 a = body_axis(s.orientation[n]);
  const double inv_t = m.node_inv_inertia_transverse[n];
  const double inv_a = m.node_inv_inertia_axial[n];
  return inv_t * angular_momentum + ((inv_a - inv_t) * a.dot(angular_momentum)) * a;
}
inline Vec3 angular_momentum_from_velocity(const Model& m, const State& s, NodeIndex n,
                                           const Vec3& angular_velocity) {
  const Vec3 a = body_axis(s.orientation[n]);
  const double it = m.node_inertia_transverse[n];
  const double ia = m.node_inertia_axial[n];
  return it * angular_velocity + ((ia - it) * a.dot(angular_velocity)) * a;
}

}  // namespace stemdem
