#include "physics/contact_law.hpp"

#include <cmath>
#include <numbers>

namespace stemdem {

double damping_ratio_for_restitution(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double normal_stiffness(const ContactLaw& law, double overlap, double r_eff) {
  switch (law.normal) {
    case NormalLaw::Linear: return law.stiffness;
    case NormalLaw::Hertz: return 2.0 * law.effective_modulus * std::sqrt(r_eff * std::max(overlap, 0.0));
    case NormalLaw::Hysteretic: return law.unloading_stiffness;
  }
  return law.stiffness;
}

ContactResult evaluate_contact(const ContactLaw& law, ContactMemory& mem, double overlap,
                               const Vec3& n, const Vec3& rel_velocity, double m_eff,
                               double r_eff, double dt) {
  ContactResult out;
  const double approach = -rel_velocity.dot(n);  // > 0 closing
  const double previous_overlap = mem.overlap;
  const double previous_elastic = mem.elastic_normal_force;
  double elastic = 0.0, stored_normal = 0.0, k_normal = 0.0, c = 0.0;
  switch (law.normal) {
    case NormalLaw::Linear: {
      k_normal = law.stiffness;
      elastic = k_normal * overlap;
      stored_normal = 0.5 * k_normal * overlap * overlap;
      c = 2.0 * damping_ratio_for_restitution(law.restitution) * std::sqrt(k_normal * m_eff);
      break;
    }
    case NormalLaw::Hertz: {
      const double root = std::sqrt(r_eff * overlap);
      elastic = 4.0 / 3.0 * law.effective_modulus * root * overlap;
      stored_normal = 0.4 * elastic * overlap;  // 8/15 E* sqrt(R*) delta^(5/2)
      k_normal = 2.0 * law.effective_modulus * root;
      c = 2.0 * damping_ratio_for_restitution(law.restitution) * std::sqrt(k_normal * m_eff);
      break;
    }
    case NormalLaw::Hysteretic: {
      const double k1 = law.stiffness, k2 = law.unloading_stiffness;
      if (overlap >= mem.max_overlap) {
        mem.max_overlap = overlap;
        elastic = k1 * overlap;
      } else {
        elastic = std::max(0.0, k2 * (overlap - mem.max_overlap * (1.0 - k1 / k2)));
      }
      stored_normal = 0.5 * elastic * elastic / k2;  // what unloading would give back
      k_normal = k2;
      // Plastic: the elastic force's work over the step minus what it now stores.
      const double previous_stored = 0.5 * previous_elastic * previous_elastic / k2;
      out.plastic = 0.5 * (previous_elastic + elastic) * (overlap - previous_overlap) -
                    (stored_normal - previous_stored);
      break;
    }
  }
  const double viscous = c * approach;
  out.damping = c * approach * approach * dt;
  out.normal_force = elastic + viscous;
  mem.elastic_normal_force = elastic;
  mem.overlap = overlap;

  // Tangential spring, carried into the current tangent plane (magnitude kept).
  Vec3 ft = mem.tangential_force;
  const double before = ft.norm();
  ft -= ft.dot(n) * n;
  const double after = ft.norm();
  if (after > 0.0) ft *= before / after;
  const Vec3 vt = rel_velocity - rel_velocity.dot(n) * n;
  const double kt = law.tangential_ratio * k_normal;
  ft -= kt * dt * vt;
  const double limit = law.friction * std::max(elastic, 0.0);
  const double magnitude = ft.norm();
  if (magnitude > limit) {
    if (kt > 0.0) out.friction = (magnitude - limit) * limit / kt;
    ft *= magnitude > 0.0 ? limit / magnitude : 0.0;
  }
  mem.tangential_force = ft;
  out.stored = stored_normal + (kt > 0.0 ? 0.5 * ft.squaredNorm() / kt : 0.0);
  out.force = out.normal_force * n + ft;
  return out;
}

RollingResult evaluate_rolling(const ContactLaw& law, ContactMemory& mem, const Vec3& n,
                               const Vec3& rel_angular_velocity, double normal_force,
                               double overlap, double r_eff, double rolling_inertia, double dt) {
  RollingResult out;
  const double mu_r = law.rolling_resistance;
  const double k_r = 2.25 * normal_stiffness(law, overlap, r_eff) * mu_r * mu_r * r_eff * r_eff;
  if (!(k_r > 0.0)) {
    mem.rolling_torque.setZero();
    return out;
  }
  Vec3 m = mem.rolling_torque;
  const double before = m.norm();
  m -= m.dot(n) * n;
  const double after = m.norm();
  if (after > 0.0) m *= before / after;
  const Vec3 rolling = rel_angular_velocity - rel_angular_velocity.dot(n) * n;
  m -= k_r * dt * rolling;
  const double limit = mu_r * r_eff * std::max(normal_force, 0.0);
  const double magnitude = m.norm();
  const bool slipping = magnitude > limit;
  if (slipping) {
    out.dissipated = (magnitude - limit) * limit / k_r;
    m *= magnitude > 0.0 ? limit / magnitude : 0.0;
  }
  mem.rolling_torque = m;
  out.torque = m;
  out.stored = 0.5 * m.squaredNorm() / k_r;
  if (!slipping && law.rolling_damping > 0.0 && rolling_inertia > 0.0) {
    // The viscous torque, with spring and dashpot together held to the cap: a rolling rock whose
    // spring dips below its cap for a step must not be braked harder than mu_r R* F_n.
    const double c_r = 2.0 * law.rolling_damping * std::sqrt(rolling_inertia * k_r);
    Vec3 total = m - c_r * rolling;
    const double total_norm = total.norm();
    if (total_norm > limit) total *= limit / total_norm;
    out.torque = total;
    out.damping = -(total - m).dot(rolling) * dt;  // the work the viscous part takes
  }
  return out;
}

}  // namespace stemdem
