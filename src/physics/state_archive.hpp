#pragma once
// How the physics state is saved and restored (checkpoints): one description per struct
// (core/archive.hpp), used both to write and to read. When a struct gains a field, add it to
// its description here and bump kCheckpointFormatVersion (io/checkpoint.hpp); the size checks
// below fail the build until the description was looked at.
#include "core/archive.hpp"
#include "physics/energy_terms.hpp"
#include "physics/state.hpp"

namespace stemdem {

// (Sizes on x86-64 / AArch64 with libstdc++: std::vector is 24 bytes, Vec2 16-byte aligned.)
static_assert(sizeof(BendingState) == 48, "BendingState changed: update its describe()");
static_assert(sizeof(BondState) == 128, "BondState changed: update its describe()");
static_assert(sizeof(BondEvent) == 56, "BondEvent changed: update its describe()");
static_assert(sizeof(AnchorLawState) == 80, "AnchorLawState changed: update its describe()");
static_assert(sizeof(AnchorState) == 144, "AnchorState changed: update its describe()");
static_assert(sizeof(CableState) == 32, "CableState changed: update its describe()");
static_assert(sizeof(ContactMemory) == 72, "ContactMemory changed: update its describe()");
static_assert(sizeof(Contact) == 176, "Contact changed: update its describe()");
static_assert(sizeof(ColliderBox) == 56, "ColliderBox changed: update its describe()");
static_assert(sizeof(ContactSet) == 2 * 24, "ContactSet changed: update its describe()");
static_assert(sizeof(StemImpact) == 12 * 8 + 8 + kMaxImpactTimes * 8,
              "StemImpact changed: update its describe()");
static_assert(sizeof(StemImpacts) == 24 + 4 * 8, "StemImpacts changed: update its describe()");
// State::workspace is not described: a step writes it before it reads it (physics/state.hpp).
static_assert(sizeof(State) == 16 + 24 * 24 + sizeof(ContactSet) + sizeof(EnergyLedger) + 8 +
                                   sizeof(StemImpacts) + sizeof(StepWorkspace),
              "State changed: update its describe()");

template <class Ar>
void describe(Ar& ar, BendingState& v) {
  ar(v.moment, v.envelope, v.plastic_work, v.yielded, v.broken);
}

template <class Ar>
void describe(Ar& ar, BondState& v) {
  ar(v.bending, v.theta_bending, v.normal_force, v.shear_force, v.twist_moment, v.axial_strain,
     v.broken_time);
}

template <class Ar>
void describe(Ar& ar, BondEvent& v) {
  ar(v.bond, v.stem, v.bond_in_stem, v.time, v.position, v.moment);
}

template <class Ar>
void describe(Ar& ar, AnchorLawState& v) {
  ar(v.moment, v.rotation, v.plastic_rotation, v.envelope, v.twist_moment, v.plastic_work,
     v.yielded, v.released);
}

template <class Ar>
void describe(Ar& ar, AnchorState& v) {
  ar(v.law, v.reaction_force, v.peak_moment, v.peak_rotation, v.yield_time, v.released_time);
}

template <class Ar>
void describe(Ar& ar, CableState& v) {
  ar(v.force, v.peak_force, v.broken_time, v.broken);
}

template <class Ar>
void describe(Ar& ar, StemImpact& v) {
  ar(v.rock_work, v.elastic, v.elastic_peak, v.plastic, v.bond_damping, v.local_damping,
     v.contact_damping, v.contact_plastic, v.friction, v.fracture, v.peak_contact_force,
     v.peak_utilisation_squared, v.impact_count, v.touching, v.touching_now);
  for (double& t : v.impact_times) ar(t);
}

template <class Ar>
void describe(Ar& ar, StemImpacts& v) {
  ar(v.stems, v.rock_work_other, v.contact_damping_other, v.contact_plastic_other,
     v.friction_other);
}

template <class Ar>
void describe(Ar& ar, EnergyLedger& v) {
  for (const EnergyTerm& term : kEnergyTerms) ar(v.*term.member);
}

template <class Ar>
void describe(Ar& ar, ContactMemory& v) {
  ar(v.tangential_force, v.max_overlap, v.elastic_normal_force, v.overlap, v.rolling_torque);
}

template <class Ar>
void describe(Ar& ar, Contact& v) {
  ar(v.key, v.a, v.b, v.memory, v.point, v.normal, v.force, v.overlap, v.stored);
}

template <class Ar>
void describe(Ar& ar, ColliderBox& v) {
  ar(v.id, v.lower, v.upper);
}

// The boxes too: their order carries over between steps (physics/contact_state.hpp).
template <class Ar>
void describe(Ar& ar, ContactSet& v) {
  ar(v.active, v.boxes);
}

template <class Ar>
void describe(Ar& ar, State& v) {
  ar(v.time, v.step, v.position, v.orientation, v.velocity, v.angular_momentum,
     v.angular_velocity, v.force, v.torque, v.load_force, v.load_moment, v.reaction_force,
     v.reaction_torque, v.bonds, v.failures, v.yields, v.anchors, v.cables, v.body_position, v.body_orientation,
     v.body_velocity, v.body_angular_velocity, v.body_angular_momentum, v.body_force, v.body_torque, v.body_contact_force,
     v.contacts, v.energy, v.initial_energy, v.stem_impacts);
  if constexpr (Ar::loading) {  // as make_initial_state: a step appends without allocating
    v.failures.reserve(v.bonds.size());
    v.yields.reserve(v.bonds.size());
  }
}

}  // namespace stemdem
