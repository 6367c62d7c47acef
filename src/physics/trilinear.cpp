#include "physics/trilinear.hpp"

#include <cmath>

namespace stemdem {

BendingState initial_bending_state(const TrilinearParams& p) {
  BendingState s;
  s.envelope = p.m_elast;
  return s;
}

BendingIncrement update_bending_plastic(const TrilinearParams& p, BendingState& s,
                                        const Vec2& dtheta) {
  BendingIncrement inc;
  if (s.broken) return inc;
  const double k_e = current_stiffness(p, s);
  const double energy_before = 0.5 * s.moment.squaredNorm() / k_e;
  const Vec2 moment_before = s.moment;

  Vec2 trial = s.moment + k_e * dtheta;
  const double trial_norm = trial.norm();
  if (trial_norm > s.envelope) {
    const double hardening = p.k_nl * k_e / (k_e - p.k_nl);
    const double dgamma = (trial_norm - s.envelope) / (k_e + hardening);
    trial *= (trial_norm - k_e * dgamma) / trial_norm;
    s.envelope += hardening * dgamma;
    if (!s.yielded) inc.just_yielded = true;
    s.yielded = true;
  }
  s.moment = trial;
  inc.work = 0.5 * (moment_before + s.moment).dot(dtheta);
  const double energy_after = 0.5 * s.moment.squaredNorm() / current_stiffness(p, s);
  inc.plastic_work = inc.work - (energy_after - energy_before);
  s.plastic_work += inc.plastic_work;

  if (s.moment.norm() >= p.m_rupt) {
    inc.just_broke = true;
    inc.released_energy = energy_after;
    s.broken = true;
    s.moment.setZero();
  }
  return inc;
}

}  // namespace stemdem
