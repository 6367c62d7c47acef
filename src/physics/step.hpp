#pragma once
// One explicit time step (velocity Verlet, kick-drift-kick) as a list of named stages. Each stage
// is a function of that name (step.cpp; the contact stages in contact.hpp) and a line of the
// StepProfile (step_profile.hpp):
//   kick                 v += dt/2 F/m, L += dt/2 T, w = R I^-1 R^T L (every node)
//   kick_bodies          the same for free rigid bodies (full inertia tensor); kinematic ones
//                        take their velocity
//   constrain_for_drift  constrained DOFs at their prescribed velocity over [t, t + dt] (the
//                        translations of a node held by an intact anchor: at rest)
//   drift                x += dt v; q = exp(w dt) q (rigid bodies: the free-rotation splitting);
//                        work of gravity
//   compute_forces       at the new positions, with the half-step velocities:
//     gravity              weights of the nodes and free bodies; torques from zero
//     bonds                normal, shear, twist, trilinear bending (bond.hpp); failures
//     anchors              root-soil anchorages' moments on their nodes; yield, release
//                          (structures.hpp, anchor.hpp)
//     cables               tension-only cables' forces on their nodes; breaking
//     contacts             when the model has contact laws:
//       broad_phase          sort and sweep of the colliders' boxes: candidate pairs
//       narrow_phase         the candidates that touch: contact laws, forces
//       planes               nodes and spheres against planes
//       terrain              nodes and spheres against height-grid terrains
//       release              contacts that ended give up their springs; the new set
//       kinematic_body_work  work of the kinematic bodies on what they touch
//     point_loads          loads of the current time and their work
//     local_damping        Cundall damping and its dissipation
//     reactions            what the supports, drives and intact anchors add, and its work
//   kick, kick_bodies    the second half kick
//   constrain_at_time    constrained DOFs at their prescribed velocity at the new time
//   kinetic_energy       of nodes and free bodies, for the energy ledger
// Rotations: angular momentum L (world) is integrated; w = R I^-1 R^T L with the node's
// axisymmetric inertia (axial about body x, transverse about body y, z). Allocation-free once
// the State's arrays have grown (the first step of a restored State sizes its workspace).
#include "physics/model.hpp"
#include "physics/state.hpp"
#include "physics/step_profile.hpp"

namespace stemdem {

// Advances the state by model.time_step. Failure and first-yield events are appended to
// state.failures and state.yields. With a profile, adds the wall time of each stage and of the
// whole step to it (two clock reads per stage); without one, nothing is timed.
void step(const Model& model, State& state, StepProfile* profile = nullptr);

// Completes a state at time 0 after its velocities were set: angular momenta, forces of time 0,
// reactions, energies and State::initial_energy.
void initialize_dynamics(const Model& model, State& state);

// Body x axis (the stem axis) of an orientation, in the world frame: first column of R(q).
inline Vec3 body_axis(const Quat& q) {
  const double x = q.x(), y = q.y(), z = q.z(), w = q.w();
  return Vec3(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y));
}

// w = R I^-1 R^T L for a node of orientation q and inverse inertias inv_a (axial) and inv_t
// (transverse), I axisymmetric about the body axis a: R I^-1 R^T = inv_t 1 + (inv_a - inv_t) a a^T.
inline Vec3 angular_velocity_of(const Quat& q, double inv_a, double inv_t,
                                const Vec3& angular_momentum) {
  const Vec3 a = body_axis(q);
  return inv_t * angular_momentum + ((inv_a - inv_t) * a.dot(angular_momentum)) * a;
}
inline Vec3 angular_velocity_from_momentum(const Model& m, const State& s, NodeIndex n,
                                           const Vec3& angular_momentum) {
  return angular_velocity_of(s.orientation[n], m.node_inv_inertia_axial[n],
                             m.node_inv_inertia_transverse[n], angular_momentum);
}
inline Vec3 angular_momentum_from_velocity(const Model& m, const State& s, NodeIndex n,
                                           const Vec3& angular_velocity) {
  const Vec3 a = body_axis(s.orientation[n]);
  const double it = m.node_inertia_transverse[n];
  const double ia = m.node_inertia_axial[n];
  return it * angular_velocity + ((ia - it) * a.dot(angular_velocity)) * a;
}

}  // namespace stemdem
