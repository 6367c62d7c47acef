#pragma once
// The terms of the energy ledger as one table: name, unit and member of each. It drives the
// history columns (energy_<name> [J]), summary.json's "energy" object and the checkpoint, so a
// new term is one line here (and its place in the sums of EnergyLedger). The sums themselves
// (kinetic, elastic, dissipated, work_in) stay written out in EnergyLedger: their order of
// additions fixes the rounding of every reported balance.
#include <array>

#include "physics/state.hpp"

namespace stemdem {

// What a term is in the balance stored + dissipated = initial + work_in.
enum class EnergyRole { Stored, Dissipated, Input };

struct EnergyTerm {
  const char* name;               // history column energy_<name>, summary.json energy.<name>
  double EnergyLedger::*member;   // [J]
  EnergyRole role;
};

inline constexpr std::array<EnergyTerm, 18> kEnergyTerms = {{
    {"kinetic_translation", &EnergyLedger::kinetic_translation, EnergyRole::Stored},
    {"kinetic_rotation", &EnergyLedger::kinetic_rotation, EnergyRole::Stored},
    {"elastic_normal", &EnergyLedger::elastic_normal, EnergyRole::Stored},
    {"elastic_shear", &EnergyLedger::elastic_shear, EnergyRole::Stored},
    {"elastic_twist", &EnergyLedger::elastic_twist, EnergyRole::Stored},
    {"elastic_bending", &EnergyLedger::elastic_bending, EnergyRole::Stored},
    {"plastic_work", &EnergyLedger::plastic_work, EnergyRole::Dissipated},
    {"bond_damping", &EnergyLedger::bond_damping, EnergyRole::Dissipated},
    {"local_damping", &EnergyLedger::local_damping, EnergyRole::Dissipated},
    {"fracture_released", &EnergyLedger::fracture_released, EnergyRole::Dissipated},
    {"work_external_loads", &EnergyLedger::work_external_loads, EnergyRole::Input},
    {"work_gravity", &EnergyLedger::work_gravity, EnergyRole::Input},
    {"work_prescribed", &EnergyLedger::work_prescribed, EnergyRole::Input},
    {"kinetic_bodies", &EnergyLedger::kinetic_bodies, EnergyRole::Stored},
    {"contact_elastic", &EnergyLedger::contact_elastic, EnergyRole::Stored},
    {"contact_damping", &EnergyLedger::contact_damping, EnergyRole::Dissipated},
    {"contact_plastic", &EnergyLedger::contact_plastic, EnergyRole::Dissipated},
    {"friction", &EnergyLedger::friction, EnergyRole::Dissipated},
}};
static_assert(sizeof(EnergyLedger) == kEnergyTerms.size() * sizeof(double),
              "EnergyLedger gained a member: add it to kEnergyTerms (and to its sums)");

// Energy held or dissipated by the stems [J]: what an impact leaves in the structure (kinetic,
// elastic, plastic, damping and fracture energy of the stems; not the bodies' or the contacts').
inline double absorbed_by_stems(const EnergyLedger& e) {
  return e.kinetic_stems() + e.elastic_normal + e.elastic_shear + e.elastic_twist +
         e.elastic_bending + e.plastic_work + e.bond_damping + e.local_damping +
         e.fracture_released;
}

}  // namespace stemdem
