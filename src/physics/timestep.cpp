#include "physics/timestep.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "physics/contact.hpp"

namespace stemdem {

namespace {

// Row sums of one node in the bond-local DOF groups (y and z are alike by symmetry).
struct NodeRows {
  double axial = 0.0;       // u_x
  double transverse = 0.0;  // u_y (= u_z)
  double bending = 0.0;     // phi_z (= phi_y)
  double twist = 0.0;       // phi_x
};

// Adds to rows_i and rows_j the mass-normalised absolute row sums of a bond's 12x12 matrix with
// the given axial, shear, twist and bending coefficients (stiffness or damping alike).
void add_bond_rows(double kn, double ks, double kt, double kb, double l, double mi, double mj,
                   double iti, double itj, double iai, double iaj, NodeRows& ri, NodeRows& rj) {
  const double arm = 0.5 * l;
  const double kphi = ks * arm * arm;  // shear seen by a node rotation
  auto add = [&](double m, double m_other, double it, double it_other, double ia, double ia_other,
                 NodeRows& r) {
    r.axial += kn / m + kn / std::sqrt(m * m_other);
    r.transverse += ks / m + ks / std::sqrt(m * m_other) + ks * arm / std::sqrt(m * it) +
                    ks * arm / std::sqrt(m * it_other);
    r.bending += (kphi + kb) / it + std::abs(kphi - kb) / std::sqrt(it * it_other) +
                 ks * arm / std::sqrt(it * m) + ks * arm / std::sqrt(it * m_other);
    r.twist += kt / ia + kt / std::sqrt(ia * ia_other);
  };
  add(mi, mj, iti, itj, iai, iaj, ri);
  add(mj, mi, itj, iti, iaj, iai, rj);
}

}  // namespace

StabilityLimit stability_limit(const Model& m) {
  const auto n = static_cast<std::size_t>(m.node_count());
  std::vector<NodeRows> k_rows(n), c_rows(n);
  for (const BondParams& b : m.bonds) {
    const NodeIndex i = b.node_i, j = b.node_j;
    const double kb = std::max(b.bending.k_elast, b.bending.k_unld);
    const double mi = m.node_mass[i], mj = m.node_mass[j];
    const double iti = m.node_inertia_transverse[i], itj = m.node_inertia_transverse[j];
    const double iai = m.node_inertia_axial[i], iaj = m.node_inertia_axial[j];
    add_bond_rows(b.k_normal, b.k_shear, b.k_twist, kb, b.rest_length, mi, mj, iti, itj, iai, iaj,
                  k_rows[i], k_rows[j]);
    add_bond_rows(b.c_normal, b.c_shear, b.c_twist, b.c_bending, b.rest_length, mi, mj, iti, itj,
                  iai, iaj, c_rows[i], c_rows[j]);
  }
  // An anchor is a rotational spring to the ground on its node (bending and twist); a cable an
  // axial spring, seen in its own direction (to a fixed point: on its node alone).
  for (const AnchorParams& a : m.anchors) {
    k_rows[a.node].bending += a.law.stiffness / m.node_inertia_transverse[a.node];
    k_rows[a.node].twist += a.law.stiffness / m.node_inertia_axial[a.node];
  }
  for (const CableParams& c : m.cables) {
    const double ma = m.node_mass[c.node];
    k_rows[c.node].axial += c.stiffness / ma;
    if (c.to_node < 0) continue;
    const double mb = m.node_mass[c.to_node];
    k_rows[c.node].axial += c.stiffness / std::sqrt(ma * mb);
    k_rows[c.to_node].axial += c.stiffness / mb + c.stiffness / std::sqrt(ma * mb);
  }
  // Every node's rows count, constrained or not: the bound stays valid (constraints only remove
  // modes) and stays finite for a model whose DOFs are all prescribed, whose histories then still
  // need a step that resolves the bonds.
  StabilityLimit out;
  double omega2 = 0.0, c_max = 0.0;
  static constexpr std::array<const char*, 4> kModes = {"axial", "transverse", "bending rotation",
                                                        "twist"};
  for (std::size_t k = 0; k < n; ++k) {
    const std::array<double, 4> rows = {k_rows[k].axial, k_rows[k].transverse, k_rows[k].bending,
                                        k_rows[k].twist};
    for (std::size_t r = 0; r < rows.size(); ++r) {
      if (rows[r] > omega2) {
        omega2 = rows[r];
        out.governing_node = static_cast<NodeIndex>(k);
        out.governing_mode = kModes[r];
      }
    }
    c_max = std::max({c_max, c_rows[k].axial, c_rows[k].transverse, c_rows[k].bending,
                      c_rows[k].twist});
  }
  // Contacts add to the rows of the masses they touch.
  const double contact = contact_omega_squared(m);
  if (contact > 0.0) {
    omega2 += contact;
    if (out.governing_mode.empty() || contact > 0.5 * omega2) out.governing_mode = "contact";
  }
  if (omega2 <= 0.0) {
    out.critical_time_step = std::numeric_limits<double>::infinity();
    return out;
  }
  out.omega_max = std::sqrt(omega2);
  out.damping_ratio = c_max / (2.0 * out.omega_max);
  const double zeta = out.damping_ratio;
  out.critical_time_step = 2.0 / out.omega_max * (std::sqrt(1.0 + zeta * zeta) - zeta);
  return out;
}

}  // namespace stemdem
