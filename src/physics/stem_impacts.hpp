#pragma once
// What the rocks did to each stem (docs/model.md, section "Energy per stem"): the energy the rocks
// lost to it and where it went in it. The step's stages fill State::stem_impacts where they sum
// the ledger's terms (bonds, anchors, cables, local damping, contacts), with the same values, so
// that summed over stems (plus the bucket of contacts without a stem) each is the ledger's term
// to rounding; the ledger's own sums are left as they were (same bits).
//   rock work      W = -sum over steps of [dt/2 (F_n + F_n+1) . v_p(n+1/2) + dt T_roll . w]:
//                  F the force of a rock-stem contact on the rock, v_p the rock's velocity at the
//                  contact point, T_roll the rolling torque on it; the trapezoid of the kicks, so
//                  that the sum over a rock's contacts plus its gravity work is its kinetic energy
//                  lost (to O(dt^2 F^2 / m) at the ends). An ended contact adds its last half.
//   elastic peak   max over steps of the stem's springs: bonds, anchors at its nodes, its cables.
//   utilisation    max over steps and its bonds of |M| / M_Rupt (1 once a bond broke).
//   impacts        the times a rock starts touching the stem after not touching it.
// Nothing is accumulated when the model has no rock (a free sphere or clump that turns).
#include <string>
#include <vector>

#include "physics/contact.hpp"
#include "physics/model.hpp"
#include "physics/state.hpp"

namespace stemdem {

// A free sphere or clump that turns.
inline bool is_rock(const BodyParams& b) {
  return b.rotates() && (b.shape == BodyShape::Sphere || b.shape == BodyShape::Clump);
}
bool has_rock(const Model& model);

// Sizes State::stem_impacts: one entry per stem when the model has a rock and stems, else none.
void size_stem_impacts(const Model& model, State& state);

// The stem of a segment or node collider, -1 for a body.
inline int stem_of(const Model& m, const ColliderRef& ref) {
  if (ref.kind == ColliderKind::Segment)
    return m.node_stem[m.bonds[static_cast<std::size_t>(ref.index)].node_i];
  if (ref.kind == ColliderKind::Node) return m.node_stem[ref.index];
  return -1;
}
// The body of a rock collider, -1 for anything else.
inline int rock_of(const Model& m, const ColliderRef& ref) {
  if (ref.kind != ColliderKind::Body || !is_rock(m.bodies[static_cast<std::size_t>(ref.index)]))
    return -1;
  return ref.index;
}

// The dissipation of one contact between stems stem_a and stem_b (-1: not a stem) over the step:
// to their stems (half each when both are stems), else to the bucket of contacts without a stem.
inline void account_contact_dissipation(StemImpacts& impacts, int stem_a, int stem_b,
                                        double damping, double plastic, double friction) {
  if (stem_a < 0 && stem_b < 0) {
    impacts.contact_damping_other += damping;
    impacts.contact_plastic_other += plastic;
    impacts.friction_other += friction;
    return;
  }
  const double share = stem_a >= 0 && stem_b >= 0 ? 0.5 : 1.0;
  for (const int stem : {stem_a, stem_b}) {
    if (stem < 0) continue;
    StemImpact& si = impacts.stems[static_cast<std::size_t>(stem)];
    si.contact_damping += share * damping;
    si.contact_plastic += share * plastic;
    si.friction += share * friction;
  }
}

// After the contact stages: a rock touching a stem now that did not touch it at the end of the
// step before is an impact; the elastic peak. (Runs also at the start, dt_work = 0.)
void finish_stem_impacts(const Model& model, State& state);

// The per-stem results of a run, from its final state (RunResult::stems, summary.json "stems").
struct StemEnergy {
  std::string name;
  double rock_energy_lost = 0.0;    // [J] StemImpact::rock_work summed over the rocks
  double elastic_peak = 0.0;        // [J]
  double elastic_now = 0.0;         // [J]
  double plastic = 0.0;             // [J]
  double damping = 0.0;             // [J] bond + local + contact damping + contact plastic + friction
  double bond_damping = 0.0, local_damping = 0.0, contact_damping = 0.0, contact_plastic = 0.0,
         friction = 0.0;            // [J] the parts of damping
  double fracture = 0.0;            // [J]
  double kinetic_now = 0.0;         // [J] its nodes, translation + rotation, at the end
  int broken_bonds = 0;
  double peak_contact_force = 0.0;  // [N]
  double peak_utilisation = 0.0;    // [-]
  int impact_count = 0;
  std::vector<double> impact_times;  // [s] (at most kMaxImpactTimes)
};
// Empty when nothing was accumulated (no rock).
std::vector<StemEnergy> stem_energies(const Model& model, const State& state);

}  // namespace stemdem
