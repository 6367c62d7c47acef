#include "physics/structures.hpp"

#include <algorithm>
#include <cmath>

#include "physics/bond.hpp"

namespace stemdem {

void evaluate_anchors(const Model& m, State& s) {
  EnergyLedger& e = s.energy;
  for (std::size_t a = 0; a < m.anchors.size(); ++a) {
    AnchorState& st = s.anchors[a];
    if (st.law.released) continue;
    const AnchorParams& p = m.anchors[a];
    const Quat& q0 = m.node_initial_orientation[p.node];
    Quat q = q0.conjugate() * s.orientation[p.node];
    if (q.w() < 0.0) q.coeffs() *= -1.0;  // q and -q: the same rotation
    const Vec3 phi = rotation_vector(q);
    const AnchorIncrement inc = update_anchor(p.law, st.law, phi);
    st.peak_moment = std::max(st.peak_moment, inc.moment);
    st.peak_rotation = std::max(st.peak_rotation, inc.rotation);
    e.plastic_work += inc.plastic_work;
    // The stem at the anchor's node takes what the ledger does (physics/stem_impacts.hpp).
    StemImpact* stem = s.stem_impacts.enabled()
                           ? &s.stem_impacts.stems[static_cast<std::size_t>(m.node_stem[p.node])]
                           : nullptr;
    if (stem != nullptr) stem->plastic += inc.plastic_work;
    if (inc.just_yielded) st.yield_time = s.time;
    if (inc.just_released) {
      e.fracture_released += inc.released_energy;
      if (stem != nullptr) stem->fracture += inc.released_energy;
      st.released_time = s.time;
      st.reaction_force.setZero();
      continue;  // holds nothing from now on
    }
    const double overturning = anchor_overturning_energy(p.law, st.law);
    const double twist = anchor_twist_energy(p.law, st.law);
    e.elastic_bending += overturning;
    e.elastic_twist += twist;
    if (stem != nullptr) stem->elastic += overturning + twist;
    // The mid frame: half of the rotation, (1 + w, v) normalised (as a bond's, bond.cpp).
    const Quat half = Quat(1.0 + q.w(), q.x(), q.y(), q.z()).normalized();
    const Vec3 local(st.law.twist_moment, st.law.moment.x(), st.law.moment.y());
    s.torque[p.node] -= (q0 * half) * local;
  }
}

namespace {

// A cable's energy goes to the stem of its node, or half to each of two stems it ties.
void add_to_cable_stems(const Model& m, State& s, const CableParams& p, double StemImpact::*term,
                        double energy) {
  if (!s.stem_impacts.enabled()) return;
  std::vector<StemImpact>& stems = s.stem_impacts.stems;
  const auto stem_a = static_cast<std::size_t>(m.node_stem[p.node]);
  if (p.to_node < 0) {
    stems[stem_a].*term += energy;
    return;
  }
  stems[stem_a].*term += 0.5 * energy;
  stems[static_cast<std::size_t>(m.node_stem[p.to_node])].*term += 0.5 * energy;
}

}  // namespace

void evaluate_cables(const Model& m, State& s) {
  EnergyLedger& e = s.energy;
  for (std::size_t c = 0; c < m.cables.size(); ++c) {
    CableState& st = s.cables[c];
    if (st.broken) continue;
    const CableParams& p = m.cables[c];
    const Vec3 end = p.to_node >= 0 ? s.position[p.to_node] : p.anchor_point;
    const Vec3 d = end - s.position[p.node];
    const double length = d.norm();
    const double stretch = length - p.rest_length;
    if (!(stretch > 0.0) && !(p.bilateral && stretch < 0.0 && length > 0.0)) {  // slack
      st.force = 0.0;
      continue;
    }
    const double force = p.stiffness * stretch;  // < 0: a bilateral one pushing
    const double stored = 0.5 * force * stretch;
    st.peak_force = std::max(st.peak_force, std::abs(force));
    if (std::abs(force) >= p.breaking_force) {
      st.broken = true;
      st.broken_time = s.time;
      st.force = 0.0;
      e.fracture_released += stored;
      add_to_cable_stems(m, s, p, &StemImpact::fracture, stored);
      continue;
    }
    st.force = force;
    e.elastic_normal += stored;
    add_to_cable_stems(m, s, p, &StemImpact::elastic, stored);
    const Vec3 f = (force / length) * d;
    s.force[p.node] += f;
    if (p.to_node >= 0) s.force[p.to_node] -= f;
  }
}

}  // namespace stemdem
