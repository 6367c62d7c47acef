#pragma once
// Trilinear elasto-plastic bending law of a bond, applied to the bending-moment vector.
//
// Olmedo et al. (2016), Eqs. 1-2 and Fig. 2, written for a 2-vector moment M (the two bending
// components in the bond frame), incrementally:
//   k_Elast = E I / l0, k_NL = alpha_NL k_Elast, k_Unld = alpha_Unld k_Elast,
//   M_Elast = sigma_el I / r, M_Rupt = MOR I / r.
// Elastic trial with the current stiffness k_e (k_Elast until the elastic limit was first reached,
// k_Unld afterwards):  M_trial = M + k_e dtheta.
// If |M_trial| <= R (envelope radius, initially M_Elast): M = M_trial.
// Else return onto the growing envelope (linear isotropic hardening, modulus H chosen so that the
// slope on the envelope is exactly k_NL):
//   H = k_NL k_e / (k_e - k_NL),  dgamma = (|M_trial| - R) / (k_e + H),
//   M = M_trial - k_e dgamma n,   R += H dgamma,   n = M_trial / |M_trial|.
// In one-plane bending this is exactly the paper's rules 1-4 (elastic to M_Elast, then k_NL; unload
// and reload with k_Unld; reload back to the envelope, then k_NL). Rule 5: when |M| reaches M_Rupt
// the bond breaks and carries nothing from then on.
// Elastic energy stored: |M|^2 / (2 k_e); plastic work: the work of M on dtheta minus the change of
// the stored energy (so it also takes the energy that is not recovered when k_Unld > k_Elast).
#include "core/types.hpp"

namespace stemdem {

struct TrilinearParams {
  double k_elast = 0.0;  // [N·m/rad]
  double k_nl = 0.0;     // [N·m/rad], 0 <= k_nl < k_elast
  double k_unld = 0.0;   // [N·m/rad], > k_nl
  double m_elast = 0.0;  // [N·m]
  double m_rupt = 0.0;   // [N·m], > m_elast
};

struct BendingState {
  Vec2 moment = Vec2::Zero();  // [N·m], bending components in the bond frame (y, z)
  double envelope = 0.0;       // [N·m], current envelope radius R (set to m_elast at start)
  double plastic_work = 0.0;   // [J], cumulative
  bool yielded = false;
  bool broken = false;
};

// Result of one increment, for the energy ledger and failure events.
struct BendingIncrement {
  double work = 0.0;          // [J] trapezoidal M·dtheta over the increment
  double plastic_work = 0.0;  // [J] dissipated in the increment
  bool just_yielded = false;
  bool just_broke = false;
  double released_energy = 0.0;  // [J] elastic energy lost at failure
};

BendingState initial_bending_state(const TrilinearParams& p);
// Current elastic (unloading/reloading) stiffness.
inline double current_stiffness(const TrilinearParams& p, const BendingState& s) {
  return s.yielded ? p.k_unld : p.k_elast;
}
inline double bending_energy(const TrilinearParams& p, const BendingState& s) {
  return s.broken ? 0.0 : 0.5 * s.moment.squaredNorm() / current_stiffness(p, s);
}
// The increment that leaves the elastic range (or starts beyond it): return mapping, failure.
BendingIncrement update_bending_plastic(const TrilinearParams& p, BendingState& s, const Vec2& dtheta);

// Applies a relative-rotation increment dtheta [rad] (bending components). A broken bond stays at
// zero moment. Inline fast path for the common elastic increment, where the trapezoidal work
// equals the change of stored energy exactly and no plastic work arises.
inline BendingIncrement update_bending(const TrilinearParams& p, BendingState& s, const Vec2& dtheta) {
  if (s.broken) return {};
  const Vec2 trial = s.moment + current_stiffness(p, s) * dtheta;
  if (trial.squaredNorm() <= s.envelope * s.envelope) {
    BendingIncrement inc;
    inc.work = 0.5 * (s.moment + trial).dot(dtheta);
    s.moment = trial;
    return inc;
  }
  return update_bending_plastic(p, s, dtheta);
}

}  // namespace stemdem
