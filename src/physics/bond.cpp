#include "physics/bond.hpp"

#include <cmath>

namespace stemdem {

Vec3 rotation_vector_large(double w, const Vec3& v) {
  const double s = v.norm();
  return (2.0 * std::atan2(s, w) / s) * v;
}

namespace {

// The node arrays a bond reads, as plain pointers: a store through Eigen's packets may alias
// anything, so State's vectors would have their data pointers reloaded after every store.
struct Nodes {
  const Vec3* position;
  const Quat* orientation;
  const Vec3* velocity;
  const Vec3* angular_velocity;
  double time;
  explicit Nodes(const State& st)
      : position(st.position.data()), orientation(st.orientation.data()),
        velocity(st.velocity.data()), angular_velocity(st.angular_velocity.data()),
        time(st.time) {}
};

template <bool kDamped>
inline BondEnergy evaluate(const BondParams& b, BondState& s, const Nodes& st, Vec3* force,
                           Vec3* torque, double dt) {
  BondEnergy e;
  if (s.bending.broken) return e;
  const NodeIndex i = b.node_i;
  const NodeIndex j = b.node_j;
  const Quat& qi = st.orientation[i];
  Quat q_rel = qi.conjugate() * st.orientation[j];
  if (q_rel.w() < 0.0) q_rel.coeffs() = -q_rel.coeffs();
  // Half rotation: (1 + w, v) normalised; for a unit q_rel its norm is sqrt(2 (1 + w)).
  const double inv_norm = 1.0 / std::sqrt(2.0 * (1.0 + q_rel.w()));
  const Quat half(inv_norm * (1.0 + q_rel.w()), inv_norm * q_rel.x(), inv_norm * q_rel.y(),
                  inv_norm * q_rel.z());
  const Mat3 r_m = (qi * half).toRotationMatrix();

  const Vec3 theta = rotation_vector(q_rel);
  const Vec3 d = st.position[j] - st.position[i];
  const Vec3 d_local = r_m.transpose() * d;
  const double u_x = d_local.x() - b.rest_length;

  Vec3 f_local(b.k_normal * u_x, b.k_shear * d_local.y(), b.k_shear * d_local.z());
  e.normal = 0.5 * b.k_normal * u_x * u_x;
  e.shear = 0.5 * b.k_shear * (d_local.y() * d_local.y() + d_local.z() * d_local.z());
  double twist = b.k_twist * theta.x();
  e.twist = 0.5 * twist * theta.x();

  const Vec2 theta_b(theta.y(), theta.z());
  const BendingIncrement inc = update_bending(b.bending, s.bending, theta_b - s.theta_bending);
  s.theta_bending = theta_b;
  e.plastic = inc.plastic_work;
  if (inc.just_broke) {
    // Everything the bond stored goes: bending, and the normal, shear and twist energy too.
    e.released = inc.released_energy + e.normal + e.shear + e.twist;
    e.normal = e.shear = e.twist = 0.0;
    e.just_broke = true;
    s.broken_time = st.time;
    s.normal_force = 0.0;
    s.shear_force.setZero();
    s.twist_moment = 0.0;
    return e;  // carries nothing from now on
  }
  e.bending = bending_energy(b.bending, s.bending);
  Vec3 m_local(twist, s.bending.moment.x(), s.bending.moment.y());

  if constexpr (kDamped) {
    // Rates in the bond frame: the frame turns with the mean spin of the two nodes.
    const Vec3 w_mean = 0.5 * (st.angular_velocity[i] + st.angular_velocity[j]);
    const Vec3 v_local = r_m.transpose() * (st.velocity[j] - st.velocity[i] - w_mean.cross(d));
    const Vec3 w_local = r_m.transpose() * (st.angular_velocity[j] - st.angular_velocity[i]);
    const Vec3 fd(b.c_normal * v_local.x(), b.c_shear * v_local.y(), b.c_shear * v_local.z());
    const Vec3 md(b.c_twist * w_local.x(), b.c_bending * w_local.y(), b.c_bending * w_local.z());
    f_local += fd;
    m_local += md;
    e.damping = (fd.dot(v_local) + md.dot(w_local)) * dt;
  }

  s.normal_force = f_local.x();
  s.shear_force = Vec2(f_local.y(), f_local.z());
  s.twist_moment = m_local.x();
  s.axial_strain = u_x / b.rest_length;

  const Vec3 f_world = r_m * f_local;
  const Vec3 m_world = r_m * m_local;
  const Vec3 arm_torque = 0.5 * d.cross(f_world);
  force[i] += f_world;
  force[j] -= f_world;
  torque[i] += arm_torque + m_world;
  torque[j] += arm_torque - m_world;
  return e;
}

}  // namespace

BondEnergy evaluate_bond(const BondParams& b, BondState& s, const State& st, Vec3* force,
                         Vec3* torque, bool damped, double dt) {
  const Nodes nodes(st);
  return damped ? evaluate<true>(b, s, nodes, force, torque, dt)
                : evaluate<false>(b, s, nodes, force, torque, dt);
}

namespace {

template <bool kDamped>
void evaluate_all(const Model& m, State& s, double dt_work) {
  EnergyLedger& e = s.energy;
  double e_normal = 0.0, e_shear = 0.0, e_twist = 0.0, e_bending = 0.0;
  const double dt_bond = dt_work > 0.0 ? m.time_step : 0.0;
  const Nodes nodes(s);
  Vec3* force = s.force.data();
  Vec3* torque = s.torque.data();
  const BondParams* params = m.bonds.data();
  BondState* states = s.bonds.data();
  const int count = m.bond_count();
  for (int b = 0; b < count; ++b) {
    const BondEnergy be = evaluate<kDamped>(params[b], states[b], nodes, force, torque, dt_bond);
    e_normal += be.normal;
    e_shear += be.shear;
    e_twist += be.twist;
    e_bending += be.bending;
    e.plastic_work += be.plastic;
    e.bond_damping += be.damping;
    if (be.just_broke) {
      e.fracture_released += be.released;
      const BondParams& bp = params[b];
      FailureEvent ev;
      ev.bond = b;
      ev.stem = m.node_stem[bp.node_i];
      ev.bond_in_stem = b - m.stems[ev.stem].first_bond;
      ev.time = s.time;
      ev.position = 0.5 * (s.position[bp.node_i] + s.position[bp.node_j]);
      ev.moment = bp.bending.m_rupt;
      s.failures.push_back(ev);
    }
  }
  e.elastic_normal = e_normal;
  e.elastic_shear = e_shear;
  e.elastic_twist = e_twist;
  e.elastic_bending = e_bending;
}

}  // namespace

void evaluate_bonds(const Model& m, State& s, double dt_work) {
  if (m.has_bond_damping)
    evaluate_all<true>(m, s, dt_work);
  else
    evaluate_all<false>(m, s, dt_work);
}

}  // namespace stemdem
