#pragma once
// Stability limit of the explicit integration, from every mode of the model.
//
// The linearised system M q'' + C q' + K q = 0 over all node DOFs (translations with the node mass,
// rotations with the axial or transverse inertia) is stable under velocity Verlet when
// dt < 2/omega_max (sqrt(1 + zeta^2) - zeta). omega_max^2 is bounded from above by Gershgorin's
// theorem on M^-1/2 K M^-1/2: the largest row sum of |K_ab| / sqrt(m_a m_b) over the 12x12
// stiffness of each bond (normal, shear with its coupling to the rotations through the arm l0/2,
// twist, bending with max(k_Elast, k_Unld)), assembled per node. The same bound on M^-1/2 C M^-1/2
// gives the damping rate, zeta = c_max / (2 omega_max). Anchors add their rotational stiffness to
// their node's rotation rows, cables their axial stiffness to their nodes' axial rows. The bound
// is rigorous for the linearised chain, so the limit holds for every mode (axial, shear, bending
// and twist, rotational or not).
#include <string>

#include "physics/model.hpp"

namespace stemdem {

struct StabilityLimit {
  double critical_time_step = 0.0;  // [s] above this the run is unstable
  double omega_max = 0.0;           // [rad/s] bound on the highest natural frequency
  double damping_ratio = 0.0;       // zeta at omega_max
  NodeIndex governing_node = -1;    // node whose row gives omega_max
  std::string governing_mode;       // "axial", "transverse", "bending rotation" or "twist"
};

StabilityLimit stability_limit(const Model& model);

}  // namespace stemdem
