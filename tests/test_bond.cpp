// The bond of a segment: each mode against its stiffness, action = reaction, and objectivity.
#include "physics/bond.hpp"

#include <gtest/gtest.h>

#include "physics_fixtures.hpp"

#include <cmath>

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

}  // namespace
}  // namespace stemdem
