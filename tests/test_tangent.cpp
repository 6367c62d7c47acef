// The bonds' forces at a configuration and their tangent (physics/tangent.hpp), against
// independent truth:
//  - a clamped straight chain under a tip force: the exact discrete deflection by Castigliano
//    (the chain is statically determinate). Bond b, its midpoint at a_b = (N - b - 1/2) l0 from
//    the tip, carries the moment P a_b and the shear P, so
//      delta = sum_b P a_b^2 / k_Elast + N P / k_s
//            = P L^3 / (3 E I) - P L l0^2 / (12 E I) + P L / (kappa G A)
//    (Timoshenko's P L^3/(3EI) + P L/(kappa G A), less the midpoint rule's l0^2 term);
//  - symmetry of K about the unstressed chain, and its null space: rigid translations and
//    rotations;
//  - the forces: evaluate_bond's, and the trilinear envelope M_El + k_NL (theta - theta_el)
//    reached in one increment.
#include "physics/tangent.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "physics/bond.hpp"
#include "physics_fixtures.hpp"

namespace stemdem {
namespace {

using test::wood;

constexpr double kLength = 1.0;   // [m]
constexpr double kRadius = 0.04;  // [m]

Model straight_chain(int segments, const Vec3& axis = Vec3::UnitX()) {
  Model model;
  StemGeometry g;
  g.end = kLength * axis.normalized();
  g.base_radius = g.top_radius = kRadius;
  g.segments = segments;
  append_stem(model, "s", g, wood());
  return model;
}

Eigen::MatrixXd dense_tangent(const Model& model, const State& state) {
  return Eigen::MatrixXd(bond_tangent(model, state, state.bonds));
}

TEST(Tangent, CantileverTipDeflectionIsTheDiscreteTimoshenkoOne) {
  for (const int segments : {1, 4, 10, 40}) {
    const Model model = straight_chain(segments);
    const State state = make_initial_state(model);
    const Eigen::MatrixXd k = dense_tangent(model, state);
    const int free = 6 * segments;  // node 0 clamped: DOFs 0..5 removed
    const Eigen::MatrixXd k_free = k.bottomRightCorner(free, free);
    const double p = 1000.0;  // [N] along -z at the tip
    Eigen::VectorXd load = Eigen::VectorXd::Zero(free);
    load[free - 6 + 2] = -p;
    const Eigen::VectorXd u = k_free.ldlt().solve(load);

    const StemMaterial m = wood();
    const double l0 = kLength / segments;
    const double area = std::numbers::pi * kRadius * kRadius;
    const double second_moment = std::numbers::pi * std::pow(kRadius, 4) / 4.0;
    const double ei = m.youngs_modulus * second_moment;
    const double k_shear = m.shear_factor * m.shear_modulus * area / l0;
    double expected = 0.0;
    for (int b = 0; b < segments; ++b) {
      const double a = (segments - b - 0.5) * l0;
      expected += p * a * a / (ei / l0) + p / k_shear;
    }
    // The same number in closed form (the sum done by hand).
    const double closed = p * std::pow(kLength, 3) / (3.0 * ei) - p * kLength * l0 * l0 / (12.0 * ei) +
                          p * kLength / (m.shear_factor * m.shear_modulus * area);
    ASSERT_NEAR(expected, closed, 1e-12 * closed);
    EXPECT_NEAR(-u[free - 6 + 2], expected, 1e-6 * expected) << segments << " segments";
    // Tip rotation about y: sum_b M_b / k_Elast = P L^2 / (2 E I) exactly (sum of a_b l0).
    EXPECT_NEAR(u[free - 6 + 4], p * kLength * kLength / (2.0 * ei),
                1e-6 * p * kLength * kLength / (2.0 * ei));
    // Nothing else moves: no axial, lateral or twist response to a vertical tip force.
    for (int n = 0; n < segments; ++n)
      for (const int d : {0, 1, 3, 5}) EXPECT_NEAR(u[6 * n + d], 0.0, 1e-6 * expected);
  }
}

TEST(Tangent, SymmetricForAnUnstressedChain) {
  // A chain along an oblique axis: the world blocks are full.
  const Model model = straight_chain(6, Vec3(1.0, 0.7, -0.4));
  const State state = make_initial_state(model);
  const Eigen::MatrixXd k = dense_tangent(model, state);
  const double max_entry = k.cwiseAbs().maxCoeff();
  EXPECT_LT((k - k.transpose()).cwiseAbs().maxCoeff(), 1e-6 * max_entry);
}

TEST(Tangent, RigidMotionsAreItsNullSpace) {
  const Model model = straight_chain(6, Vec3(1.0, 0.7, -0.4));
  const State state = make_initial_state(model);
  const Eigen::MatrixXd k = dense_tangent(model, state);
  const int n = model.node_count();
  const double norm_k = k.cwiseAbs().maxCoeff();
  for (const Vec3& t : {Vec3(1.0, 0.0, 0.0), Vec3(0.0, 1.0, 0.0), Vec3(0.3, -0.2, 0.9)}) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(6 * n);
    for (int a = 0; a < n; ++a) v.segment<3>(6 * a) = 1e-3 * t;
    EXPECT_LT((k * v).cwiseAbs().maxCoeff(), 1e-6 * norm_k * 1e-3) << t.transpose();
  }
  // A small rotation w about a point c: u = w x (x - c), phi = w.
  const Vec3 c(0.2, -0.1, 0.3);
  for (const Vec3& w : {Vec3(1e-3, 0.0, 0.0), Vec3(0.0, 0.0, 1e-3), Vec3(4e-4, -7e-4, 2e-4)}) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(6 * n);
    for (int a = 0; a < n; ++a) {
      v.segment<3>(6 * a) = w.cross(state.position[static_cast<std::size_t>(a)] - c);
      v.segment<3>(6 * a + 3) = w;
    }
    EXPECT_LT((k * v).cwiseAbs().maxCoeff(), 1e-6 * norm_k * v.cwiseAbs().maxCoeff())
        << w.transpose();
  }
}

TEST(Tangent, ForcesAreEvaluateBondsAndTheTangentPredictsTheirChange) {
  const Model model = straight_chain(5, Vec3(1.0, 0.2, 0.3));
  State state = make_initial_state(model);
  const int n = model.node_count();
  Eigen::VectorXd du(6 * n);
  for (int i = 0; i < 6 * n; ++i) du[i] = 1e-6 * std::sin(1.0 + 2.3 * i);  // [m], [rad]
  State moved = state;
  apply_increment(moved, du);
  std::vector<BondState> trial(model.bonds.size());
  std::vector<Vec3> f(n, Vec3::Zero()), t(n, Vec3::Zero());
  bond_forces_at(model, moved, state.bonds, trial, f, t);
  // evaluate_bond, bond by bond on the committed states.
  std::vector<Vec3> f2(n, Vec3::Zero()), t2(n, Vec3::Zero());
  for (int b = 0; b < model.bond_count(); ++b) {
    BondState s = state.bonds[static_cast<std::size_t>(b)];
    evaluate_bond(model.bonds[static_cast<std::size_t>(b)], s, moved, f2.data(), t2.data(), false, 0.0);
    EXPECT_EQ(s.bending.moment, trial[static_cast<std::size_t>(b)].bending.moment);
    EXPECT_EQ(s.normal_force, trial[static_cast<std::size_t>(b)].normal_force);
  }
  for (int a = 0; a < n; ++a) {
    EXPECT_EQ(f[static_cast<std::size_t>(a)], f2[static_cast<std::size_t>(a)]);
    EXPECT_EQ(t[static_cast<std::size_t>(a)], t2[static_cast<std::size_t>(a)]);
  }
  // Linear response: F(u + du) - F(u) = -K du to O(|du|^2) (F(u) = 0 here).
  const Eigen::VectorXd predicted = -(bond_tangent(model, state, state.bonds) * du);
  double scale = 0.0;
  for (int a = 0; a < n; ++a) {
    scale = std::max({scale, f[static_cast<std::size_t>(a)].cwiseAbs().maxCoeff(),
                      t[static_cast<std::size_t>(a)].cwiseAbs().maxCoeff()});
  }
  for (int a = 0; a < n; ++a) {
    EXPECT_LT((predicted.segment<3>(6 * a) - f[static_cast<std::size_t>(a)]).cwiseAbs().maxCoeff(),
              1e-4 * scale);
    EXPECT_LT((predicted.segment<3>(6 * a + 3) - t[static_cast<std::size_t>(a)]).cwiseAbs().maxCoeff(),
              1e-4 * scale);
  }
}

TEST(Tangent, OneIncrementPastTheElasticLimitEndsOnTheEnvelope) {
  const Model model = straight_chain(10);
  const State state = make_initial_state(model);
  const TrilinearParams& p = model.bonds[0].bending;
  const double theta_el = p.m_elast / p.k_elast;  // [rad]
  const double theta = 2.0 * theta_el;            // below rupture: M = 1.2 M_El < M_Rupt
  ASSERT_LT(p.m_elast + p.k_nl * (theta - theta_el), p.m_rupt);
  // Node 1 of bond 0 turned about y (a world spin); its position kept.
  Eigen::VectorXd du = Eigen::VectorXd::Zero(6 * model.node_count());
  du[6 * 1 + 4] = theta;
  State moved = state;
  apply_increment(moved, du);
  std::vector<BondState> trial(model.bonds.size());
  std::vector<Vec3> f(model.node_count(), Vec3::Zero()), t(model.node_count(), Vec3::Zero());
  bond_forces_at(model, moved, state.bonds, trial, f, t);
  const double expected = p.m_elast + p.k_nl * (theta - theta_el);  // [N·m]
  EXPECT_TRUE(trial[0].bending.yielded);
  EXPECT_NEAR(trial[0].bending.moment.norm(), expected, 1e-9 * expected);
  EXPECT_NEAR(trial[0].bending.moment.x(), expected, 1e-9 * expected);  // bond frame y
  // Bond 1 is bent the other way by the same angle (node 2 kept): on its envelope too, sign -.
  EXPECT_NEAR(trial[1].bending.moment.x(), -expected, 1e-9 * expected);
  // The committed states are untouched: the next iterate starts again from them.
  EXPECT_FALSE(state.bonds[0].bending.yielded);
  // Past M_Rupt the bond still carries the envelope moment (failure is the solver's check).
  du[6 * 1 + 4] = 10.0 * theta_el;
  State far = state;
  apply_increment(far, du);
  bond_forces_at(model, far, state.bonds, trial, f, t);
  const double far_moment = p.m_elast + p.k_nl * (10.0 * theta_el - theta_el);
  ASSERT_GT(far_moment, p.m_rupt);
  EXPECT_FALSE(trial[0].bending.broken);
  EXPECT_NEAR(trial[0].bending.moment.norm(), far_moment, 1e-9 * far_moment);
}

TEST(Tangent, ApplyIncrementTurnsByAWorldSpin) {
  const Model model = straight_chain(1);
  State state = make_initial_state(model);
  state.orientation[1] = Quat(Eigen::AngleAxisd(0.4, Vec3(0.0, 1.0, 1.0).normalized()));
  const Quat before = state.orientation[1];
  Eigen::VectorXd du = Eigen::VectorXd::Zero(12);
  du.segment<3>(6) = Vec3(0.1, -0.2, 0.05);
  du.segment<3>(9) = Vec3(0.3, 0.0, -0.2);
  apply_increment(state, du);
  const Quat expected =
      Quat(Eigen::AngleAxisd(Vec3(0.3, 0.0, -0.2).norm(), Vec3(0.3, 0.0, -0.2).normalized())) * before;
  EXPECT_NEAR(state.orientation[1].angularDistance(expected), 0.0, 1e-14);
  EXPECT_NEAR((state.position[1] - Vec3(1.1, -0.2, 0.05)).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace stemdem
