// Per-stem impact ledger: sizing, contact dissipation, impacts and peaks, the per-stem results
// (physics/stem_impacts.hpp; definitions in docs/model.md, section "Energy per stem").
#include "physics/stem_impacts.hpp"

#include <algorithm>
#include <cmath>

namespace stemdem {

bool has_rock(const Model& m) {
  return std::any_of(m.bodies.begin(), m.bodies.end(), [](const BodyParams& b) { return is_rock(b); });
}

void size_stem_impacts(const Model& m, State& s) {
  s.stem_impacts = StemImpacts{};
  if (has_rock(m) && !m.stems.empty()) s.stem_impacts.stems.assign(m.stems.size(), StemImpact{});
}

void finish_stem_impacts(const Model& m, State& s) {
  (void)m;
  for (StemImpact& si : s.stem_impacts.stems) {
    if (si.touching_now && !si.touching) {
      if (si.impact_count < kMaxImpactTimes)
        si.impact_times[static_cast<std::size_t>(si.impact_count)] = s.time;
      ++si.impact_count;
    }
    si.touching = si.touching_now;
    si.touching_now = false;
    si.elastic_peak = std::max(si.elastic_peak, si.elastic);
  }
}

std::vector<StemEnergy> stem_energies(const Model& m, const State& s) {
  std::vector<StemEnergy> out;
  if (!s.stem_impacts.enabled()) return out;
  for (std::size_t k = 0; k < m.stems.size(); ++k) {
    const StemInfo& info = m.stems[k];
    const StemImpact& si = s.stem_impacts.stems[k];
    StemEnergy e;
    e.name = info.name;
    e.rock_energy_lost = si.rock_work;
    e.elastic_peak = si.elastic_peak;
    e.elastic_now = si.elastic;
    e.plastic = si.plastic;
    e.bond_damping = si.bond_damping;
    e.local_damping = si.local_damping;
    e.contact_damping = si.contact_damping;
    e.contact_plastic = si.contact_plastic;
    e.friction = si.friction;
    e.damping = si.bond_damping + si.local_damping + si.contact_damping + si.contact_plastic +
                si.friction;
    e.fracture = si.fracture;
    for (int n = info.first_node; n < info.first_node + info.node_count; ++n)
      e.kinetic_now += 0.5 * m.node_mass[n] * s.velocity[n].squaredNorm() +
                       0.5 * s.angular_velocity[n].dot(s.angular_momentum[n]);
    for (int b = info.first_bond; b < info.first_bond + info.bond_count; ++b)
      e.broken_bonds += s.bonds[static_cast<std::size_t>(b)].bending.broken ? 1 : 0;
    e.peak_contact_force = si.peak_contact_force;
    e.peak_utilisation = std::sqrt(si.peak_utilisation_squared);
    e.impact_count = si.impact_count;
    e.impact_times.assign(si.impact_times.begin(),
                          si.impact_times.begin() + std::min(si.impact_count, kMaxImpactTimes));
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace stemdem
