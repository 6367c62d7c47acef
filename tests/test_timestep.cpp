// The automatic time step: the stability bound against the true highest frequency of the
// linearised model (assembled by finite differences, solved by Eigen), and runs that must stay
// stable with it: a 40-segment cantilever released from a bent shape, a free chain started with
// an alternating transverse velocity (the highest modes), and a one-segment stem.
#include "physics/timestep.hpp"

#include <gtest/gtest.h>

#include "physics_fixtures.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "physics/bond.hpp"
#include "physics/step.hpp"

namespace stemdem {
namespace {

using test::wood;

Model stem_model(int segments, double length, double radius, double damping = 0.0) {
  Model m;
  StemGeometry g;
  g.end = Vec3(length, 0.0, 0.0);
  g.base_radius = g.top_radius = radius;
  g.segments = segments;
  append_stem(m, "s", g, wood(damping));
  m.gravity = Vec3::Zero();
  return m;
}

// Highest natural frequency of the free (unsupported) linearised model: K from central
// differences of the bond forces about the straight rest state, M diagonal (body axes = world
// axes for a stem along x).
double true_omega_max(const Model& m) {
  const int n = m.node_count();
  const int dofs = 6 * n;
  auto forces = [&](const Eigen::VectorXd& q) {
    State s = make_initial_state(m);
    for (int k = 0; k < n; ++k) {
      s.position[k] += q.segment<3>(6 * k);
      const Vec3 phi = q.segment<3>(6 * k + 3);
      s.orientation[k] = Quat(Eigen::AngleAxisd(phi.norm(), phi.norm() > 0 ? phi.normalized() : Vec3::UnitX()));
    }
    std::vector<Vec3> f(n, Vec3::Zero()), t(n, Vec3::Zero());
    for (int b = 0; b < m.bond_count(); ++b) {
      BondState bs;
      bs.bending = initial_bending_state(m.bonds[b].bending);
      evaluate_bond(m.bonds[b], bs, s, f.data(), t.data(), false, 0.0);
    }
    Eigen::VectorXd out(dofs);
    for (int k = 0; k < n; ++k) {
      out.segment<3>(6 * k) = f[k];
      out.segment<3>(6 * k + 3) = t[k];
    }
    return out;
  };
  Eigen::MatrixXd k_matrix(dofs, dofs);
  const double h = 1e-9;
  for (int b = 0; b < dofs; ++b) {
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(dofs);
    dq(b) = h;
    k_matrix.col(b) = -(forces(dq) - forces(-dq)) / (2.0 * h);
  }
  k_matrix = 0.5 * (k_matrix + k_matrix.transpose()).eval();
  Eigen::VectorXd inv_sqrt_mass(dofs);
  for (int k = 0; k < n; ++k) {
    for (int d = 0; d < 3; ++d) inv_sqrt_mass(6 * k + d) = 1.0 / std::sqrt(m.node_mass[k]);
    inv_sqrt_mass(6 * k + 3) = 1.0 / std::sqrt(m.node_inertia_axial[k]);
    inv_sqrt_mass(6 * k + 4) = inv_sqrt_mass(6 * k + 5) = 1.0 / std::sqrt(m.node_inertia_transverse[k]);
  }
  const Eigen::MatrixXd a = inv_sqrt_mass.asDiagonal() * k_matrix * inv_sqrt_mass.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(a, Eigen::EigenvaluesOnly);
  return std::sqrt(solver.eigenvalues().maxCoeff());
}

TEST(StabilityLimit, BoundsTheTrueHighestFrequencyForAnySlenderness) {
  // Squat segments (rotation and shear dominate) to slender ones (axial dominates).
  for (double radius : {0.005, 0.02, 0.04, 0.1}) {
    Model m = stem_model(6, 0.6, radius);
    // Without unloading stiffer than loading, the bound is for the elastic matrix exactly.
    for (BondParams& b : m.bonds) b.bending.k_unld = b.bending.k_elast;
    const double omega = true_omega_max(m);
    const StabilityLimit limit = stability_limit(m);
    EXPECT_GE(limit.omega_max, omega * (1.0 - 1e-6)) << "radius " << radius;
    EXPECT_LE(limit.omega_max, 2.0 * omega) << "radius " << radius << ": far too conservative";
    EXPECT_NEAR(limit.critical_time_step, 2.0 / limit.omega_max, 1e-15);
  }
}

TEST(StabilityLimit, DampingShortensTheLimit) {
  const Model undamped = stem_model(10, 1.0, 0.04);
  const Model damped = stem_model(10, 1.0, 0.04, 0.3);
  const StabilityLimit a = stability_limit(undamped), b = stability_limit(damped);
  EXPECT_GT(b.damping_ratio, 0.0);
  EXPECT_LT(b.critical_time_step, a.critical_time_step);
  const double zeta = b.damping_ratio;
  EXPECT_NEAR(b.critical_time_step, 2.0 / b.omega_max * (std::sqrt(1 + zeta * zeta) - zeta), 1e-15);
}

// Runs `steps` steps; stable: the energy balance stays within `bound` (velocity Verlet's energy
// oscillates by about (omega dt)^2 / 4 in the highest mode but does not grow; an unstable run
// gains energy exponentially) and every position stays finite.
void expect_stable(const Model& m, State& s, int steps, double bound) {
  const double e0 = s.energy.stored();
  ASSERT_GT(e0, 0.0);
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    step(m, s);
    worst = std::max(worst, std::abs(s.energy.stored() + s.energy.dissipated() - e0 -
                                     s.energy.work_in()) / e0);
  }
  for (const Vec3& x : s.position) ASSERT_TRUE(x.allFinite());
  EXPECT_LT(worst, bound);
}

class StableAtSafety : public ::testing::TestWithParam<double> {
 protected:
  // At the default safety (0.2: omega_max dt = 0.4) the energy is accurate to a few percent; near
  // the limit (0.9: omega_max dt = 1.8) it only has to stay bounded.
  double bound() const { return GetParam() <= 0.2 ? 0.03 : 1.0; }
};

TEST_P(StableAtSafety, CantileverReleasedFromABentShape) {
  Model m = stem_model(40, 1.0, 0.04, 0.02);
  ConstrainedNode clamp;
  clamp.node = 0;
  clamp.mask = 0b111111;
  m.constrained_nodes.push_back(clamp);
  m.time_step = GetParam() * stability_limit(m).critical_time_step;
  State s = make_initial_state(m);
  // Static shape of a tip load, w = a x^2 (3L - x), tip at 1 cm (elastic), slopes as rotations.
  const double a = 0.01 / 2.0;
  for (int k = 0; k < m.node_count(); ++k) {
    const double x = s.position[k].x();
    s.position[k].z() = a * x * x * (3.0 - x);
    const double slope = a * (6.0 * x - 3.0 * x * x);
    s.orientation[k] = Quat(Eigen::AngleAxisd(-std::atan(slope), Vec3::UnitY()));
  }
  initialize_dynamics(m, s);
  expect_stable(m, s, 20000, bound());
}

TEST_P(StableAtSafety, FreeChainWithAlternatingTransverseVelocity) {
  Model m = stem_model(40, 2.0, 0.04);
  m.time_step = GetParam() * stability_limit(m).critical_time_step;
  State s = make_initial_state(m);
  for (int k = 0; k < m.node_count(); ++k) s.velocity[k] = Vec3(0.0, 0.0, k % 2 ? 0.1 : -0.1);
  initialize_dynamics(m, s);
  expect_stable(m, s, 20000, bound());
}

TEST_P(StableAtSafety, OneSegmentStem) {
  Model m = stem_model(1, 0.05, 0.04);
  m.time_step = GetParam() * stability_limit(m).critical_time_step;
  State s = make_initial_state(m);
  s.velocity[1] = Vec3(0.01, 0.2, -0.1);
  s.angular_velocity[0] = Vec3(1.0, -2.0, 3.0);
  initialize_dynamics(m, s);
  expect_stable(m, s, 20000, bound());
}

// The default safety factor, and close to the bound itself: the bound is rigorous.
INSTANTIATE_TEST_SUITE_P(Safety, StableAtSafety, ::testing::Values(0.2, 0.9));

}  // namespace
}  // namespace stemdem
