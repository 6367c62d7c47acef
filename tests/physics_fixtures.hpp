#pragma once
// Shared fixtures of the physics tests: the wood they build stems of.
#include "physics/model.hpp"

namespace stemdem::test {

// E 12 GPa, G = E/16, rho 900 kg/m^3, MOR 50 MPa, sigma_el 30 MPa, alpha_NL 0.2, alpha_Unld 1.2,
// kappa 0.89; `damping` as the fraction of critical of every bond mode.
inline StemMaterial wood(double damping = 0.0) {
  StemMaterial m;
  m.youngs_modulus = 12e9;
  m.shear_modulus = 0.75e9;
  m.density = 900.0;
  m.modulus_of_rupture = 50e6;
  m.elastic_limit = 30e6;
  m.alpha_nl = 0.2;
  m.alpha_unld = 1.2;
  m.shear_factor = 0.89;
  m.damping_normal = m.damping_shear = m.damping_twist = m.damping_bending = damping;
  return m;
}

}  // namespace stemdem::test
