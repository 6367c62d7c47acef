#pragma once
// Root-soil anchorage of a stem's base node (a stump, a standing tree): an elasto-plastic
// rotational spring between the node and the ground, which lets go at a failure rotation.
// docs/model.md section 11.
//
// Rotation of the node from its initial orientation q0, in the node's initial frame (body x
// along the stem, body y and z across it: the horizontal axes of a vertical stem):
//   phi = log(q0^-1 q) [rad],  twist phi_x,  overturning rotation phi_o = (phi_y, phi_z).
// Overturning: isotropic in the plane across the stem, with linear isotropic hardening. With
// k = k_root, the hardening modulus H = k k_p / (k - k_p) and the accumulated plastic rotation
// alpha = sum |d phi_p| (envelope R = M_y + H alpha, initially M_y):
//   trial            M* = k (phi_o - phi_p)
//   |M*| <= R:       M = M*                                     (elastic, unloading, reloading)
//   else:            dgamma = (|M*| - R) / (k + H),  n = M* / |M*|
//                    phi_p += dgamma n,  alpha += dgamma,  R += H dgamma,  M = M* - k dgamma n
// In monotonic loading in one plane this is M = k phi up to M_y (at phi_y = M_y / k), then
// M = M_y + k_p (phi - phi_y) exactly: k_p is the slope of the moment-rotation curve past the
// yield (the slope a tree-pulling test reads; 0: perfectly plastic). It needs k_p < k.
// (H is the slope of R against alpha, not k_p: R = M_y + H |phi_p| in one plane.)
// Twist: T = k phi_x, elastic at all rotations, with the same stiffness (the roots' resistance
// to twist plays no part in an overturning; it keeps the node's twist from being free).
// Release (uprooting): when |phi_o| (elastic + plastic) reaches phi_f, the anchor lets go, once:
// from that step on it carries no moment and no longer holds the node.
// Energies: stored |M|^2 / (2k) (overturning) + k phi_x^2 / 2 (twist); plastic work = the
// trapezoidal work (M_old + M_new)/2 · d phi_o minus the change of the stored overturning
// energy; at release the stored energy is released.
#include "core/types.hpp"

namespace stemdem {

struct AnchorLaw {
  double stiffness = 0.0;          // k_root [N·m/rad], > 0
  double yield_moment = 0.0;       // M_y [N·m], > 0
  double plastic_stiffness = 0.0;  // k_p [N·m/rad], 0 <= k_p < k_root
  double failure_rotation = 0.0;   // phi_f [rad], > M_y / k_root
  // H = k k_p / (k - k_p) [N·m/rad]: the envelope's growth per radian of plastic rotation.
  double hardening() const { return stiffness * plastic_stiffness / (stiffness - plastic_stiffness); }
};

struct AnchorLawState {
  Vec2 moment = Vec2::Zero();            // [N·m] overturning moment M (node's initial frame y, z)
  Vec2 rotation = Vec2::Zero();          // [rad] last overturning rotation phi_o
  Vec2 plastic_rotation = Vec2::Zero();  // [rad] phi_p
  double envelope = 0.0;                 // [N·m] R (set to M_y at the start)
  double twist_moment = 0.0;             // [N·m] T
  double plastic_work = 0.0;             // [J], cumulative
  bool yielded = false;
  bool released = false;
};

// Result of one update, for the energy ledger and the events.
struct AnchorIncrement {
  double moment = 0.0;           // [N·m] |M| reached (before a release sets it to 0)
  double rotation = 0.0;         // [rad] |phi_o|
  double plastic_work = 0.0;     // [J] dissipated in the update
  double released_energy = 0.0;  // [J] stored energy let go at release
  bool just_yielded = false;
  bool just_released = false;
};

AnchorLawState initial_anchor_state(const AnchorLaw& law);

// Stored elastic energies [J] of the overturning spring and of the twist spring.
inline double anchor_overturning_energy(const AnchorLaw& law, const AnchorLawState& s) {
  return s.released ? 0.0 : 0.5 * s.moment.squaredNorm() / law.stiffness;
}
inline double anchor_twist_energy(const AnchorLaw& law, const AnchorLawState& s) {
  return s.released ? 0.0 : 0.5 * s.twist_moment * s.twist_moment / law.stiffness;
}

// Takes the node's current rotation phi = log(q0^-1 q) [rad] (x: twist, y and z: overturning).
// A released anchor stays at zero moment.
AnchorIncrement update_anchor(const AnchorLaw& law, AnchorLawState& s, const Vec3& phi);

}  // namespace stemdem
