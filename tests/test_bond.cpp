// The bond of a segment: each mode against its stiffness, action = reaction, and objectivity;
// and the bond loop of a step (one bond at a time, or two at once in the lanes of a register)
// against the Eigen formulation of the bond, bit for bit.
#include "physics/bond.hpp"

#include <gtest/gtest.h>

#include "physics_fixtures.hpp"

#include <cmath>
#include <cstring>
#include <random>

#include "physics/step.hpp"

namespace stemdem {
namespace {

using test::wood;

// A one-segment stem of 10 cm x 8 cm along x.
struct OneBond {
  Model model;
  State state;
  OneBond() {
    StemGeometry g;
    g.end = Vec3(0.1, 0.0, 0.0);
    g.base_radius = g.top_radius = 0.04;
    g.segments = 1;
    append_stem(model, "s", g, wood());
    state = make_initial_state(model);
  }
  const BondParams& bond() const { return model.bonds[0]; }
  BondEnergy evaluate(std::vector<Vec3>& f, std::vector<Vec3>& t) {
    f.assign(2, Vec3::Zero());
    t.assign(2, Vec3::Zero());
    return evaluate_bond(model.bonds[0], state.bonds[0], state, f.data(), t.data(), false, 0.0);
  }
};

TEST(RotationVector, MatchesAngleAxisForSmallAndLargeAngles) {
  for (double angle : {0.0, 1e-9, 1e-4, 0.01, 0.09, 0.2, 1.0, 3.0}) {
    const Vec3 axis = Vec3(1.0, -2.0, 0.5).normalized();
    const Vec3 v = rotation_vector(Quat(Eigen::AngleAxisd(angle, axis)));
    EXPECT_NEAR((v - angle * axis).norm(), 0.0, 1e-15 + 1e-14 * angle) << angle;
  }
  // -q is the same rotation.
  const Quat q(Eigen::AngleAxisd(0.3, Vec3::UnitZ()));
  Quat minus_q = q;
  minus_q.coeffs() = -q.coeffs();
  EXPECT_NEAR((rotation_vector(minus_q) - rotation_vector(q)).norm(), 0.0, 1e-15);
}

TEST(Bond, AxialShearTwistAndBendingStiffness) {
  std::vector<Vec3> f, t;
  {
    OneBond b;  // stretch by 1 um: N = k_n du, pulls the nodes together
    b.state.position[1].x() += 1e-6;
    b.evaluate(f, t);
    EXPECT_NEAR(b.state.bonds[0].normal_force, b.bond().k_normal * 1e-6, 1e-6);
    EXPECT_NEAR(f[1].x(), -b.bond().k_normal * 1e-6, 1e-6);
    EXPECT_NEAR(f[0].x(), b.bond().k_normal * 1e-6, 1e-6);
  }
  {
    OneBond b;  // shear: move node 1 sideways by 1 um (the mid frame does not turn)
    b.state.position[1].y() += 1e-6;
    b.evaluate(f, t);
    EXPECT_NEAR(f[1].y(), -b.bond().k_shear * 1e-6, 1e-9 * b.bond().k_shear);
    // The shear couple is carried by the nodes: torque (d/2) x F on each.
    EXPECT_NEAR(t[0].z() + t[1].z(), 0.1 * b.bond().k_shear * 1e-6, 1e-6);
  }
  {
    OneBond b;  // twist node 1 by 1 mrad about the axis
    b.state.orientation[1] = Quat(Eigen::AngleAxisd(1e-3, Vec3::UnitX()));
    b.evaluate(f, t);
    EXPECT_NEAR(t[1].x(), -b.bond().k_twist * 1e-3, 1e-9 * b.bond().k_twist);
    EXPECT_NEAR(t[0].x(), b.bond().k_twist * 1e-3, 1e-9 * b.bond().k_twist);
  }
  {
    OneBond b;  // bend node 1 by 1 mrad about y (elastic: below theta_el = 2.5 mrad here)
    b.state.orientation[1] = Quat(Eigen::AngleAxisd(1e-3, Vec3::UnitY()));
    const BondEnergy e = b.evaluate(f, t);
    const double k = b.bond().bending.k_elast;
    EXPECT_NEAR(b.state.bonds[0].bending.moment.x(), k * 1e-3, 1e-9 * k);
    EXPECT_NEAR(e.bending, 0.5 * k * 1e-6, 1e-9 * k * 1e-6);
    EXPECT_FALSE(b.state.bonds[0].bending.yielded);
  }
}

TEST(Bond, ForcesAndMomentsBalance) {
  OneBond b;
  b.state.position[1] += Vec3(2e-6, -3e-6, 1e-6);
  b.state.orientation[1] = Quat(Eigen::AngleAxisd(2e-3, Vec3(0.2, 0.5, -1.0).normalized()));
  b.state.orientation[0] = Quat(Eigen::AngleAxisd(-1e-3, Vec3(1.0, 0.3, 0.1).normalized()));
  std::vector<Vec3> f, t;
  b.evaluate(f, t);
  const Vec3 total_force = f[0] + f[1];
  const Vec3 total_moment =
      b.state.position[0].cross(f[0]) + b.state.position[1].cross(f[1]) + t[0] + t[1];
  EXPECT_NEAR(total_force.norm(), 0.0, 1e-9 * f[0].norm());
  EXPECT_NEAR(total_moment.norm(), 0.0, 1e-9 * (t[0].norm() + 0.1 * f[0].norm()));
}

TEST(Bond, RigidRotationChangesNoInternalForce) {
  OneBond b;
  b.state.position[1] += Vec3(2e-6, -3e-6, 1e-6);
  b.state.orientation[1] = Quat(Eigen::AngleAxisd(2e-3, Vec3(0.2, 0.5, -1.0).normalized()));
  std::vector<Vec3> f, t;
  b.evaluate(f, t);
  const BondState before = b.state.bonds[0];
  const Quat turn(Eigen::AngleAxisd(1.2, Vec3(0.6, 0.0, 0.8)));
  for (Vec3& x : b.state.position) x = turn * x + Vec3(1.0, 2.0, 3.0);
  for (Quat& q : b.state.orientation) q = turn * q;
  std::vector<Vec3> f2, t2;
  b.evaluate(f2, t2);
  const BondState& after = b.state.bonds[0];
  EXPECT_NEAR(after.normal_force, before.normal_force, 1e-7 * std::abs(before.normal_force));
  EXPECT_NEAR((after.shear_force - before.shear_force).norm(), 0.0, 1e-7 * before.shear_force.norm());
  EXPECT_NEAR((after.bending.moment - before.bending.moment).norm(), 0.0,
              1e-9 * before.bending.moment.norm());
  // World forces turn with the body.
  EXPECT_NEAR((f2[1] - turn * f[1]).norm(), 0.0, 1e-7 * f[1].norm());
}

TEST(Bond, BrokenBondCarriesNothing) {
  OneBond b;
  b.state.orientation[1] = Quat(Eigen::AngleAxisd(0.05, Vec3::UnitY()));  // far past M_Rupt
  std::vector<Vec3> f, t;
  const BondEnergy e = b.evaluate(f, t);
  EXPECT_TRUE(e.just_broke);
  EXPECT_TRUE(b.state.bonds[0].bending.broken);
  b.state.position[1].x() += 1e-3;
  b.evaluate(f, t);
  EXPECT_EQ(f[0].norm() + f[1].norm() + t[0].norm() + t[1].norm(), 0.0);
}

// --- The bond loop against the Eigen formulation -----------------------------------------------

// The bond of docs/model.md section 2 as Eigen expressions: the formulation that bond.cpp's
// explicit arithmetic (one bond, or two per register) must reproduce bit for bit.
BondEnergy eigen_bond(const BondParams& b, BondState& s, const State& st, Vec3* force,
                      Vec3* torque, bool damped, double dt) {
  BondEnergy e;
  if (s.bending.broken) return e;
  const NodeIndex i = b.node_i;
  const NodeIndex j = b.node_j;
  const Quat& qi = st.orientation[i];
  Quat q_rel = qi.conjugate() * st.orientation[j];
  if (q_rel.w() < 0.0) q_rel.coeffs() = -q_rel.coeffs();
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
  const double twist = b.k_twist * theta.x();
  e.twist = 0.5 * twist * theta.x();
  const Vec2 theta_b(theta.y(), theta.z());
  const BendingIncrement inc = update_bending(b.bending, s.bending, theta_b - s.theta_bending);
  s.theta_bending = theta_b;
  e.plastic = inc.plastic_work;
  if (inc.just_broke) {
    e.released = inc.released_energy + e.normal + e.shear + e.twist;
    e.normal = e.shear = e.twist = 0.0;
    e.just_broke = true;
    s.broken_time = st.time;
    s.normal_force = 0.0;
    s.shear_force.setZero();
    s.twist_moment = 0.0;
    return e;
  }
  e.bending = bending_energy(b.bending, s.bending);
  Vec3 m_local(twist, s.bending.moment.x(), s.bending.moment.y());
  if (damped) {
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

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec2& a, const Vec2& b) { return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()); }
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}

// A stem of 41 segments (odd: pairs and a last bond alone) with every bond in a random state:
// relative rotations within and beyond the series of rotation_vector, stretched and sheared,
// moving and spinning, elastic, on the envelope (plastic), about to break, broken.
struct RandomChain {
  Model model;
  State state;
  explicit RandomChain(std::uint64_t seed, bool damped) {
    StemGeometry g;
    g.end = Vec3(2.0, 0.0, 0.0);
    g.base_radius = 0.05;
    g.top_radius = 0.03;
    g.segments = 41;
    append_stem(model, "s", g, wood(damped ? 0.05 : 0.0));
    model.has_bond_damping = damped;
    state = make_initial_state(model);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto vec = [&] { return Vec3(u(rng), u(rng), u(rng)); };
    for (int n = 0; n < model.node_count(); ++n) {
      // Relative rotations up to about 0.25 rad: the series holds below about 0.1 rad.
      const double angle = (n % 7 == 3 ? 0.25 : 0.02) * u(rng);
      state.orientation[n] = Quat(Eigen::AngleAxisd(angle, vec().normalized())) * state.orientation[n];
      if (n % 5 == 1) state.orientation[n].coeffs() *= -1.0;  // -q: the same rotation
      state.position[n] += 1e-4 * vec();
      state.velocity[n] = vec();
      state.angular_velocity[n] = 10.0 * vec();
    }
    for (int b = 0; b < model.bond_count(); ++b) {
      BondState& s = state.bonds[b];
      const TrilinearParams& p = model.bonds[b].bending;
      // The last rotation close to the present one: a small increment, elastic unless the
      // moment is on the envelope.
      const BondParams& bp = model.bonds[b];
      const Vec3 theta =
          rotation_vector(state.orientation[bp.node_i].conjugate() * state.orientation[bp.node_j]);
      s.theta_bending = Vec2(theta.y(), theta.z()) + 1e-6 * Vec2(u(rng), u(rng));
      s.bending.yielded = b % 3 == 0;
      s.bending.envelope = p.m_elast * (1.0 + 0.5 * std::abs(u(rng)));
      // Mostly well inside the envelope; some on it, some next to M_Rupt.
      const double r = b % 4 == 2 ? 0.999 * s.bending.envelope : 0.2 * s.bending.envelope;
      s.bending.moment = r * Vec2(u(rng), u(rng)).normalized();
      if (b % 11 == 5) {  // on the envelope next to M_Rupt, bent further: it breaks
        s.bending.envelope = 0.999 * p.m_rupt;
        s.bending.moment = s.bending.envelope * Vec2(std::copysign(1.0, u(rng)), 0.0);
        s.theta_bending.x() -= 1e-3 * s.bending.moment.x() / p.m_rupt;
      }
      s.bending.broken = b % 13 == 7;
    }
  }
};

TEST(BondLoop, OneOrTwoAtATimeGiveTheBitsOfTheEigenFormulation) {
  int elastic_bonds = 0, failures = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    for (const bool damped : {false, true}) {
      SCOPED_TRACE(::testing::Message() << "seed " << seed << (damped ? ", damped" : ""));
      const RandomChain chain(seed, damped);
      const Model& m = chain.model;
      const double dt = 1e-6;
      // The bond loop of a step, from a zero force.
      State loop = chain.state;
      for (Vec3& f : loop.force) f.setZero();
      for (Vec3& t : loop.torque) t.setZero();
      evaluate_bonds(m, loop, dt);
      // The Eigen formulation, one bond after the other, the energies summed in the same order.
      State ref = chain.state;
      for (Vec3& f : ref.force) f.setZero();
      for (Vec3& t : ref.torque) t.setZero();
      double normal = 0.0, shear = 0.0, twist = 0.0, bending = 0.0;
      for (int b = 0; b < m.bond_count(); ++b) {
        const BondEnergy e = eigen_bond(m.bonds[b], ref.bonds[b], ref, ref.force.data(),
                                        ref.torque.data(), damped, m.time_step);
        normal += e.normal;
        shear += e.shear;
        twist += e.twist;
        bending += e.bending;
        ref.energy.plastic_work += e.plastic;
        ref.energy.bond_damping += e.damping;
        ref.energy.fracture_released += e.released;
        if (e.just_broke) ++failures;
        const BondState& before = chain.state.bonds[b];
        if (!before.bending.broken && !e.just_broke && e.plastic == 0.0) ++elastic_bonds;
      }
      for (int n = 0; n < m.node_count(); ++n) {
        ASSERT_TRUE(same_bits(loop.force[n], ref.force[n])) << "force on node " << n;
        ASSERT_TRUE(same_bits(loop.torque[n], ref.torque[n])) << "torque on node " << n;
      }
      for (int b = 0; b < m.bond_count(); ++b) {
        const BondState& x = loop.bonds[b];
        const BondState& y = ref.bonds[b];
        ASSERT_TRUE(same_bits(x.bending.moment, y.bending.moment) &&
                    same_bits(x.bending.envelope, y.bending.envelope) &&
                    same_bits(x.bending.plastic_work, y.bending.plastic_work) &&
                    x.bending.yielded == y.bending.yielded && x.bending.broken == y.bending.broken &&
                    same_bits(x.theta_bending, y.theta_bending) &&
                    same_bits(x.normal_force, y.normal_force) &&
                    same_bits(x.shear_force, y.shear_force) &&
                    same_bits(x.twist_moment, y.twist_moment) &&
                    same_bits(x.axial_strain, y.axial_strain) &&
                    same_bits(x.broken_time, y.broken_time))
            << "bond " << b;
      }
      EXPECT_TRUE(same_bits(loop.energy.elastic_normal, normal));
      EXPECT_TRUE(same_bits(loop.energy.elastic_shear, shear));
      EXPECT_TRUE(same_bits(loop.energy.elastic_twist, twist));
      EXPECT_TRUE(same_bits(loop.energy.elastic_bending, bending));
      EXPECT_TRUE(same_bits(loop.energy.plastic_work, ref.energy.plastic_work));
      EXPECT_TRUE(same_bits(loop.energy.bond_damping, ref.energy.bond_damping));
      EXPECT_TRUE(same_bits(loop.energy.fracture_released, ref.energy.fracture_released));
      EXPECT_EQ(loop.failures.size(), static_cast<std::size_t>(
                                          std::count_if(ref.bonds.begin(), ref.bonds.end(),
                                                        [](const BondState& s) { return s.broken_time >= 0.0; })));
    }
  }
  // Every path was taken: elastic bonds (most pairs of them two at a time), plastic ones, failures.
  EXPECT_GT(elastic_bonds, 200 * 2 * 20);
  EXPECT_GT(failures, 100);
}

}  // namespace
}  // namespace stemdem
