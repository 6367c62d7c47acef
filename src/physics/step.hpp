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

// Advances the state by model.time_step. Failure events are appended to state.failures.
void step(const Model& model, State& state);

// Completes a state at time 0 after its velocities were set: angular momenta, forces of time 0,
// reactions, energies and State::initial_energy.
void initialize_dynamics(const Model& model, State& state);

// w = R I^-1 R^T L for node n.
Vec3 angular_velocity_from_momentum(const Model& model, const State& state, NodeIndex n,
                                    const Vec3& angular_momentum);
Vec3 angular_momentum_from_velocity(const Model& model, const State& state, NodeIndex n,
                                    const Vec3& angular_velocity);

}  // namespace stemdem
