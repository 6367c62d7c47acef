#pragma once
// Contact laws between a stem and a block, a support or another stem, composed of a normal part
// and a tangential (Coulomb) part, chosen per pair of contact materials (LAMMPS granular style).
//
// Normal parts, overlap delta >= 0, approach rate delta' (> 0 closing):
//   linear      F_n = k delta + c delta',        c = 2 zeta sqrt(k m*),
//               zeta = -ln e / sqrt(pi^2 + ln^2 e)   (restitution e exactly, for a free pair)
//   hertz       F_n = 4/3 E* sqrt(R*) delta^(3/2) + c delta',  c = 2 zeta sqrt(m* k_tan),
//               k_tan = 2 E* sqrt(R* delta)   (Hertz 1882; with e < 1 the restitution is close to e)
//   hysteretic  loading (delta >= delta_max):  F_n = k1 delta
//               unloading/reloading:           F_n = max(0, k2 (delta - delta_p)),
//               delta_p = delta_max (1 - k1/k2)   (Walton & Braun 1986: restitution sqrt(k1/k2);
//               the local crushing of fresh wood and bark under an impactor)
// Tangential part: an incremental spring k_t = ratio * k_n (k_n the current normal stiffness),
// F_t += -k_t v_t dt, its stored vector turned into the current tangent plane each step, capped at
// mu F_n (Coulomb); slip dissipates (|F_t,trial| - mu F_n) mu F_n / k_t.
// Rolling part (rock on the ground; Ai, Chen, Rotter & Ooi 2011, Powder Technology 206:269, the
// elastic-plastic spring-dashpot model, their model C): a spring k_r = 2.25 k_n mu_r^2 R*^2 on the
// relative rolling rotation (the relative angular velocity without its twist about n, times dt),
// M_r += -k_r w_roll dt, turned into the current tangent plane each step, capped at mu_r R* F_n;
// slip dissipates like friction, (|M_trial| - cap) cap / k_r. While the spring is below its cap,
// a viscous torque -C_r w_roll, C_r = 2 eta_r sqrt(I_r k_r) (eta_r the fraction of critical
// damping, I_r the rotational inertia of the pair about the contact), lets a rock at rest settle
// instead of rocking in the spring, the spring and viscous torques together held to the cap; it
// dissipates the work of the viscous torque (counted as contact damping).
// mu_r = 0: no rolling resistance.
// Energies: stored (normal spring + tangential spring + rolling spring), dissipated by the dashpot (c delta'^2 dt),
// by plastic indentation (work of the elastic force minus the change of stored energy), by
// friction. All forces are on body A, with the normal n pointing from B to A.
#include <cstdint>

#include "core/types.hpp"

namespace stemdem {

enum class NormalLaw : std::uint8_t { Linear, Hertz, Hysteretic };

struct ContactLaw {
  NormalLaw normal = NormalLaw::Linear;
  double stiffness = 0.0;            // linear k [N/m]; hysteretic loading k1 [N/m]
  double unloading_stiffness = 0.0;  // hysteretic k2 > k1 [N/m]
  double effective_modulus = 0.0;    // hertz E* [Pa]
  double restitution = 1.0;          // linear, hertz: e in (0, 1]
  double friction = 0.0;             // Coulomb mu >= 0
  double tangential_ratio = 0.5;     // k_t / k_n
  double rolling_resistance = 0.0;   // mu_r >= 0 [-]
  double rolling_damping = 0.0;      // eta_r in [0, 1]: fraction of critical rolling damping
};

// What a contact carries from one step to the next.
struct ContactMemory {
  Vec3 tangential_force = Vec3::Zero();  // [N] on A, in the tangent plane
  double max_overlap = 0.0;              // [m] hysteretic: deepest overlap so far
  double elastic_normal_force = 0.0;     // [N] last elastic normal force (plastic work)
  double overlap = 0.0;                  // [m] last overlap
  Vec3 rolling_torque = Vec3::Zero();    // [N·m] on A, in the tangent plane
};

struct ContactResult {
  Vec3 force = Vec3::Zero();  // [N] on A (normal + tangential); B takes -force
  double normal_force = 0.0;  // [N] magnitude of the normal part (>= 0 unless damping pulls)
  double stored = 0.0;        // [J] elastic energy now held by the contact
  double damping = 0.0;       // [J] dissipated by the dashpot in this step
  double plastic = 0.0;       // [J] dissipated by plastic indentation in this step
  double friction = 0.0;      // [J] dissipated by slip in this step
};

double damping_ratio_for_restitution(double restitution);

// One evaluation. overlap > 0; rel_velocity: velocity of A's contact point relative to B's;
// m_eff, r_eff: reduced mass [kg] and radius [m] of the pair; dt [s].
ContactResult evaluate_contact(const ContactLaw& law, ContactMemory& memory, double overlap,
                               const Vec3& normal, const Vec3& rel_velocity, double m_eff,
                               double r_eff, double dt);

struct RollingResult {
  Vec3 torque = Vec3::Zero();  // [N·m] on A (spring + viscous); B takes -torque
  double stored = 0.0;         // [J] in the rolling spring
  double dissipated = 0.0;     // [J] by rolling slip in this step
  double damping = 0.0;        // [J] by the viscous torque in this step
};

// The rolling part, after evaluate_contact: rel_angular_velocity is A's angular velocity minus
// B's [rad/s]; normal_force the normal part evaluate_contact found [N]; overlap [m] for the
// normal stiffness; rolling_inertia I_r [kg·m^2] of the pair about the contact (viscous part).
RollingResult evaluate_rolling(const ContactLaw& law, ContactMemory& memory, const Vec3& normal,
                               const Vec3& rel_angular_velocity, double normal_force,
                               double overlap, double r_eff, double rolling_inertia, double dt);

// Normal stiffness dF/d(delta) at an overlap (for the time step and the tangential spring).
double normal_stiffness(const ContactLaw& law, double overlap, double r_eff);

}  // namespace stemdem
