#pragma once
// Node-node interaction of a stem segment (the bond): normal, shear, twist and bending.
//
// Co-rotational formulation. The bond frame R_m is the mid-rotation of the two node frames,
// q_m = q_i (q_i^-1 q_j)^(1/2). In it:
//   relative position   u = R_m^T (x_j - x_i) - (l0, 0, 0)
//   relative rotation   theta = log(q_i^-1 q_j)  (same components in the i and mid frames)
//   normal force        N = k_n u_x,  k_n = E A / l0
//   shear force         S = k_s (u_y, u_z),  k_s = kappa G A / l0   (discrete Timoshenko beam)
//   twist moment        T = k_t theta_x,  k_t = G J / l0
//   bending moment      M: trilinear law (trilinear.hpp) on increments of (theta_y, theta_z)
// plus, optionally, viscous terms c * (rate in the bond frame). The stored moment lives in the
// bond frame, so it turns with the frame exactly and a rigid motion changes no internal force.
// Forces on the nodes: F_i = R_m f, F_j = -R_m f (f = (N, S)); torques: each node takes
// (d/2) x R_m f, and +-R_m (T, M) (i: +, j: -). docs/model.md section 2.
#include "physics/model.hpp"
#include "physics/state.hpp"

namespace stemdem {

Vec3 rotation_vector_large(double w, const Vec3& v);

// Energy of one bond evaluation, summed by the caller into the ledger.
struct BondEnergy {
  double normal = 0.0, shear = 0.0, twist = 0.0, bending = 0.0;  // [J] stored
  double plastic = 0.0;   // [J] dissipated in this increment
  double damping = 0.0;   // [J] dissipated in this increment (viscous power * dt)
  double released = 0.0;  // [J] released by a failure in this increment
  bool just_yielded = false;  // the bond left the elastic range in this increment
  bool just_broke = false;
};

// Rotation vector (axis * angle) of a unit quaternion, in its own frame; exact, cheap for the
// small angles between neighbouring nodes: angle = 2 atan2(s, w) with s = |v|, the factor
// angle / s by its series while s/w < 0.05 (truncation below 1e-15 relative), atan2 beyond.
inline Vec3 rotation_vector(const Quat& q_in) {
  const double sign = q_in.w() < 0.0 ? -1.0 : 1.0;  // q and -q: the same rotation
  const double w = sign * q_in.w();
  const Vec3 v = sign * q_in.vec();
  const double s2 = v.squaredNorm();
  if (s2 < 0.0025 * w * w) {
    const double inv_w = 1.0 / w;
    const double t2 = s2 * inv_w * inv_w;
    return ((2.0 * inv_w) *
            (1.0 - t2 * (1.0 / 3.0 - t2 * (1.0 / 5.0 - t2 * (1.0 / 7.0 - t2 * (1.0 / 9.0)))))) * v;
  }
  return rotation_vector_large(w, v);
}

// Evaluates bond b from the node states, updates its state, and adds forces and torques to
// force/torque. dt is used only for the viscous dissipation.
BondEnergy evaluate_bond(const BondParams& b, BondState& s, const State& st, Vec3* force,
                         Vec3* torque, bool damped, double dt);

// Every bond of the model, in order (the stage `bonds` of a step): forces and torques added to
// state.force / state.torque, the stored bond energies of the ledger set, the dissipated ones
// added (over dt_work: 0 at the start), failures appended to state.failures.
void evaluate_bonds(const Model& model, State& state, double dt_work);

}  // namespace stemdem
