#include "physics/anchor.hpp"

#include <cmath>

namespace stemdem {

AnchorLawState initial_anchor_state(const AnchorLaw& law) {
  AnchorLawState s;
  s.envelope = law.yield_moment;
  return s;
}

AnchorIncrement update_anchor(const AnchorLaw& law, AnchorLawState& s, const Vec3& phi) {
  AnchorIncrement inc;
  if (s.released) return inc;
  const double k = law.stiffness;
  const Vec2 rotation(phi.y(), phi.z());
  const Vec2 moment_before = s.moment;
  const double energy_before = anchor_overturning_energy(law, s);

  Vec2 trial = k * (rotation - s.plastic_rotation);
  const double trial_norm = trial.norm();
  if (trial_norm > s.envelope) {
    const double hardening = law.hardening();
    const double dgamma = (trial_norm - s.envelope) / (k + hardening);
    const Vec2 n = trial / trial_norm;
    s.plastic_rotation += dgamma * n;
    s.envelope += hardening * dgamma;
    trial -= (k * dgamma) * n;
    if (!s.yielded) inc.just_yielded = true;
    s.yielded = true;
    s.moment = trial;
    // Trapezoidal work minus the change of the stored energy: what the plastic flow took.
    const double work = 0.5 * (moment_before + s.moment).dot(rotation - s.rotation);
    inc.plastic_work = work - (anchor_overturning_energy(law, s) - energy_before);
    s.plastic_work += inc.plastic_work;
  } else {
    s.moment = trial;  // elastic: the trapezoidal work is the change of stored energy exactly
  }
  s.rotation = rotation;
  s.twist_moment = k * phi.x();
  inc.moment = s.moment.norm();
  inc.rotation = rotation.norm();

  if (inc.rotation >= law.failure_rotation) {
    inc.just_released = true;
    inc.released_energy = anchor_overturning_energy(law, s) + anchor_twist_energy(law, s);
    s.released = true;
    s.moment.setZero();
    s.twist_moment = 0.0;
  }
  return inc;
}

}  // namespace stemdem
