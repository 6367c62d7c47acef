// Tests of the energy ledger's table (physics/energy_terms.hpp): every member once, and the roles
// it gives each term are the sums the balance uses (EnergyLedger::stored, dissipated, work_in).
#include "physics/energy_terms.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

namespace stemdem {
namespace {

TEST(EnergyTerms, EveryMemberOfTheLedgerIsInTheTableOnceWithItsOwnName) {
  std::set<std::string> names;
  EnergyLedger e;
  for (const EnergyTerm& term : kEnergyTerms) {
    EXPECT_TRUE(names.insert(term.name).second) << term.name;
    EXPECT_EQ(e.*term.member, 0.0);
    e.*term.member = 1.0;  // a member listed twice would be set twice, one never listed stays 0
  }
  const double* first = &e.kinetic_translation;
  for (std::size_t k = 0; k < kEnergyTerms.size(); ++k) EXPECT_EQ(first[k], 1.0) << k;
}

// Each term a distinct power of two: every sum is exact, and tells which terms it holds.
TEST(EnergyTerms, TheRolesOfTheTableAreTheSumsOfTheBalance) {
  EnergyLedger e;
  double stored = 0.0, dissipated = 0.0, input = 0.0;
  int k = 0;
  for (const EnergyTerm& term : kEnergyTerms) {
    const double value = std::ldexp(1.0, k++);
    e.*term.member = value;
    (term.role == EnergyRole::Stored ? stored : term.role == EnergyRole::Dissipated ? dissipated : input) += value;
  }
  EXPECT_EQ(e.stored(), stored);
  EXPECT_EQ(e.dissipated(), dissipated);
  EXPECT_EQ(e.work_in(), input);
  EXPECT_EQ(e.kinetic() + e.elastic(), stored);
}

TEST(EnergyTerms, AbsorbedByStemsIsTheStemsStoredAndDissipatedEnergy) {
  EnergyLedger e;
  int k = 0;
  for (const EnergyTerm& term : kEnergyTerms) e.*term.member = std::ldexp(1.0, k++);
  // Everything but the bodies' kinetic energy, the contacts' terms and the inputs.
  const double expected = e.stored() + e.dissipated() - e.kinetic_bodies - e.contact_elastic -
                          e.contact_damping - e.contact_plastic - e.friction;
  EXPECT_EQ(absorbed_by_stems(e), expected);
}

}  // namespace
}  // namespace stemdem
