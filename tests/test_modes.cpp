// Modal analysis (run/modes.hpp) against closed forms:
//  - one bond, node 0 clamped: axial sqrt(k_n / m1) and twist sqrt(k_t / I_axial,1) exactly, and
//    the bending pair of the 2 x 2 problem in (w, psi) of node 1, u_z = w + l0 psi / 2:
//      K = [k_s, k_s l0/2; k_s l0/2, k_s l0^2/4 + k_b],  M = diag(m1, I_transverse,1);
//  - a fixed-free chain of N springs k with lumped masses m (m/2 at the free end):
//      omega_1 = 2 sqrt(k / m) sin(pi / (4 N)) exactly (axial: k = EA/l0, m = rho A l0; twist:
//      k = GJ/l0, m -> rho J l0);
//  - a slender cantilever against Euler-Bernoulli, f = (beta L)^2 / (2 pi L^2) sqrt(EI / (rho A)),
//    beta_1 L = 1.8751, beta_2 L = 4.6941, within the chain's discretisation error, which falls as
//    1/N^2 (checked: f(40) - f(20) is 4 times f(80) - f(40));
//  - the classification: each of these modes is pure (share 1 of its motion);
//  - the dynamic solver: examples/free_vibration.toml swings at the first mode's period.
#include "run/modes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"
#include "test_support.hpp"
#include "validation/cases.hpp"

namespace stemdem {
namespace {

constexpr double kPi = std::numbers::pi;
const std::vector<Dof> kAll = {Dof::X, Dof::Y, Dof::Z, Dof::RX, Dof::RY, Dof::RZ};

CompiledScenario cantilever(double length, double diameter, int segments) {
  ScenarioSpec spec =
      beam_scenario(validation_wood(), straight_stem("beam", length, diameter, segments), 1.0);
  spec.supports.push_back(fixed_dofs("beam", 0, kAll));
  return compile(spec);
}

// The modes of `motion` in order.
std::vector<Mode> of_motion(const ModalResult& r, ModeMotion motion) {
  std::vector<Mode> out;
  for (const Mode& m : r.modes)
    if (m.motion == motion) out.push_back(m);
  return out;
}

TEST(Modes, OneBondHasItsClosedFormFrequencies) {
  const double l0 = 0.1, radius = 0.04;
  const MaterialSpec wood = validation_wood();
  const double e = wood.youngs_modulus, g = *wood.shear_modulus, rho = wood.density;
  const double area = kPi * radius * radius, inertia = kPi * std::pow(radius, 4) / 4.0;
  const double k_n = e * area / l0, k_s = wood.shear_factor * g * area / l0;
  const double k_t = g * 2.0 * inertia / l0, k_b = e * inertia / l0;
  const double m1 = 0.5 * rho * area * l0;  // half the segment
  const double i_axial = m1 * radius * radius / 2.0;
  const double i_trans = m1 * (radius * radius / 4.0 + l0 * l0 / 12.0);
  // det(K - lambda M) = 0 for the bending pair.
  const double a = m1 * i_trans;
  const double b = -(k_s * i_trans + (k_s * l0 * l0 / 4.0 + k_b) * m1);
  const double c = k_s * (k_s * l0 * l0 / 4.0 + k_b) - std::pow(k_s * l0 / 2.0, 2);
  const double disc = std::sqrt(b * b - 4.0 * a * c);
  const double bend_low = std::sqrt((-b - disc) / (2.0 * a)) / (2.0 * kPi);
  const double bend_high = std::sqrt((-b + disc) / (2.0 * a)) / (2.0 * kPi);
  const double axial = std::sqrt(k_n / m1) / (2.0 * kPi);
  const double twist = std::sqrt(k_t / i_axial) / (2.0 * kPi);

  const ModalResult r = modal_analysis(cantilever(l0, 2.0 * radius, 1), 10);
  ASSERT_EQ(r.modes.size(), 6u);  // only 6 free DOFs
  EXPECT_EQ(r.free_dofs, 6);
  EXPECT_EQ(r.held_dofs, 6);
  const auto near = [](double model, double exact) { return std::abs(model / exact - 1.0) < 1e-6; };
  const std::vector<Mode> ax = of_motion(r, ModeMotion::Axial);
  const std::vector<Mode> tw = of_motion(r, ModeMotion::Twist);
  const std::vector<Mode> bv = of_motion(r, ModeMotion::BendingVertical);
  const std::vector<Mode> bh = of_motion(r, ModeMotion::BendingHorizontal);
  ASSERT_EQ(ax.size(), 1u);
  ASSERT_EQ(tw.size(), 1u);
  ASSERT_EQ(bv.size(), 2u);
  ASSERT_EQ(bh.size(), 2u);
  EXPECT_TRUE(near(ax[0].frequency, axial)) << ax[0].frequency << " vs " << axial;
  EXPECT_TRUE(near(tw[0].frequency, twist)) << tw[0].frequency << " vs " << twist;
  for (const std::vector<Mode>* pair : {&bv, &bh}) {
    EXPECT_TRUE(near((*pair)[0].frequency, bend_low)) << (*pair)[0].frequency << " vs " << bend_low;
    EXPECT_TRUE(near((*pair)[1].frequency, bend_high)) << (*pair)[1].frequency << " vs " << bend_high;
  }
  for (const Mode& m : r.modes) {
    EXPECT_NEAR(m.shares[static_cast<int>(m.motion)], 1.0, 1e-9);
    EXPECT_NEAR(m.period * m.frequency, 1.0, 1e-12);
    EXPECT_EQ(m.shape.size(), 12);
    EXPECT_EQ(m.shape.head<6>().cwiseAbs().maxCoeff(), 0.0);  // the clamped node
  }
  // Shapes: the axial mode moves node 1 along x alone, scaled to 1.
  EXPECT_NEAR(ax[0].shape[6], 1.0, 1e-12);
  EXPECT_NEAR(ax[0].shape.tail<5>().cwiseAbs().maxCoeff(), 0.0, 1e-6);
  // The vertical pair moves along z and turns about y; the horizontal one along y, about z.
  EXPECT_NEAR(std::abs(bv[0].shape[8]), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(bh[0].shape[7]), 1.0, 1e-12);
}

TEST(Modes, FixedFreeChainAxialAndTwistAreTheDiscreteWave) {
  const int n = 10;
  const double length = 1.0, radius = 0.04;
  const MaterialSpec wood = validation_wood();
  const double l0 = length / n, area = kPi * radius * radius, j = kPi * std::pow(radius, 4) / 2.0;
  const double axial = 2.0 * std::sqrt((wood.youngs_modulus * area / l0) / (wood.density * area * l0)) *
                       std::sin(kPi / (4.0 * n)) / (2.0 * kPi);
  const double twist = 2.0 * std::sqrt((*wood.shear_modulus * j / l0) / (wood.density * j * l0)) *
                       std::sin(kPi / (4.0 * n)) / (2.0 * kPi);
  const ModalResult r = modal_analysis(cantilever(length, 2.0 * radius, n), 6 * n);
  ASSERT_EQ(r.modes.size(), static_cast<std::size_t>(6 * n));
  const std::vector<Mode> ax = of_motion(r, ModeMotion::Axial);
  const std::vector<Mode> tw = of_motion(r, ModeMotion::Twist);
  ASSERT_EQ(ax.size(), static_cast<std::size_t>(n));
  ASSERT_EQ(tw.size(), static_cast<std::size_t>(n));
  EXPECT_NEAR(ax[0].frequency / axial, 1.0, 1e-6);
  EXPECT_NEAR(tw[0].frequency / twist, 1.0, 1e-6);
  // And the continuum's c / (4 L) within the chain's error: 1 - sin(x)/x = x^2/6 = 1.03e-3 for
  // x = pi/(4N).
  const double c = std::sqrt(wood.youngs_modulus / wood.density);
  EXPECT_NEAR(ax[0].frequency / (c / (4.0 * length)), 1.0, 1.1e-3);
  for (const Mode& m : r.modes) EXPECT_GT(m.shares[static_cast<int>(m.motion)], 1.0 - 1e-6);
  // Frequencies ascend.
  for (std::size_t k = 1; k < r.modes.size(); ++k)
    EXPECT_LE(r.modes[k - 1].frequency, r.modes[k].frequency * (1.0 + 1e-9));
}

TEST(Modes, SlenderCantileverBendingIsEulerBernoulliWithinTheDiscretisation) {
  const double length = 1.0, diameter = 0.01;
  const MaterialSpec wood = validation_wood();
  const double area = kPi * diameter * diameter / 4.0, inertia = kPi * std::pow(diameter, 4) / 64.0;
  const double root = std::sqrt(wood.youngs_modulus * inertia / (wood.density * area));
  const double beta_l[2] = {1.875104068711961, 4.694091132974175};
  const int segments[3] = {20, 40, 80};
  double f[3][2];  // [resolution][mode]
  for (int s = 0; s < 3; ++s) {
    const ModalResult r = modal_analysis(cantilever(length, diameter, segments[s]), 4);
    const std::vector<Mode> bv = of_motion(r, ModeMotion::BendingVertical);
    const std::vector<Mode> bh = of_motion(r, ModeMotion::BendingHorizontal);
    ASSERT_EQ(bv.size(), 2u);  // modes 1-4: the two planes of modes 1 and 2
    ASSERT_EQ(bh.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
      f[s][k] = bv[k].frequency;
      EXPECT_NEAR(bh[k].frequency, bv[k].frequency, 1e-6 * bv[k].frequency);  // a round stem
      EXPECT_GT(bv[k].shares[1], 1.0 - 1e-6);
      EXPECT_GT(bh[k].shares[2], 1.0 - 1e-6);
    }
  }
  for (int k = 0; k < 2; ++k) {
    const double theory = beta_l[k] * beta_l[k] / (2.0 * kPi * length * length) * root;
    // 40 segments: within 1 % of Euler-Bernoulli (the chain converges to Timoshenko's beam, whose
    // shear and rotary inertia lower f by about 3e-4 (mode 1) and 2e-3 (mode 2) for L/D = 100).
    EXPECT_LT(std::abs(f[1][k] / theory - 1.0), 0.01) << k;
    EXPECT_LT(f[1][k], theory);
    // Second order in l0: each halving of l0 takes a quarter of the change of the one before.
    const double ratio = (f[1][k] - f[0][k]) / (f[2][k] - f[1][k]);
    EXPECT_GT(ratio, 3.8) << k;
    EXPECT_LT(ratio, 4.2) << k;
  }
}

TEST(Modes, FreeVibrationExampleSwingsAtTheFirstModalPeriod) {
  const CompiledScenario sc = compile(parse_scenario_file(test::example_path("free_vibration.toml").string()));
  const ModalResult modes = modal_analysis(sc, 2);
  ASSERT_EQ(modes.modes[0].motion, ModeMotion::BendingVertical);  // the kick is vertical
  const RunResult r = run(sc);
  const std::vector<double> t = r.history.series("time");
  const std::vector<double> deflection = r.history.series("deflection");
  // The tip swings +-2 mm; the higher modes the uniform kick also excites (3 and 5: a few % of
  // the tip's amplitude) shift single zero crossings, less so their mean over 6 periods.
  const double period = period_from_zero_crossings(t, deflection, 2e-4);
  EXPECT_NEAR(period / modes.modes[0].period, 1.0, 1e-3) << period << " vs " << modes.modes[0].period;
}

TEST(Modes, AnAnchorHoldsItsNodesTranslationsAndSpringsItsRotations) {
  // One bond, node 0 anchored (k_root), node 1 free. Twist: rx0, rx1 with
  //   K = [k_t + k_root, -k_t; -k_t, k_t],  M = diag(I_axial,0, I_axial,1) (I0 = I1 = I),
  // omega^2 = (k_t + k_root/2 -+ sqrt(k_t^2 + k_root^2/4)) / I.
  const double l0 = 0.1, radius = 0.04, k_root = 2e4;  // [m], [m], [N·m/rad]
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("beam", l0, 2.0 * radius, 1), 1.0);
  AnchorSpec anchor;
  anchor.node = node_of("beam", 0);
  anchor.stiffness = k_root;
  anchor.yield_moment = 1e3;  // [N·m] yield at 0.05 rad
  anchor.failure_rotation = 1.0;
  spec.anchors.push_back(anchor);
  const CompiledScenario sc = compile(spec);
  const std::vector<std::uint8_t> held = held_dofs(sc.model, sc.initial_state);
  EXPECT_EQ(held, (std::vector<std::uint8_t>{1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0}));
  const ModalResult r = modal_analysis(sc, 9);
  EXPECT_EQ(r.free_dofs, 9);
  const MaterialSpec wood = validation_wood();
  const double k_t = *wood.shear_modulus * kPi * std::pow(radius, 4) / 2.0 / l0;
  const double i = 0.5 * wood.density * kPi * radius * radius * l0 * radius * radius / 2.0;
  const double root = std::sqrt(k_t * k_t + k_root * k_root / 4.0);
  const double low = std::sqrt((k_t + k_root / 2.0 - root) / i) / (2.0 * kPi);
  const double high = std::sqrt((k_t + k_root / 2.0 + root) / i) / (2.0 * kPi);
  const std::vector<Mode> tw = of_motion(r, ModeMotion::Twist);
  ASSERT_EQ(tw.size(), 2u);
  EXPECT_NEAR(tw[0].frequency / low, 1.0, 1e-6);
  EXPECT_NEAR(tw[1].frequency / high, 1.0, 1e-6);
}

TEST(Modes, AStemHeldByNothingHasSixRigidBodyModes) {
  const ModalResult r = modal_analysis(
      compile(beam_scenario(validation_wood(), straight_stem("beam", 1.0, 0.08, 10), 1.0)), 8);
  ASSERT_EQ(r.modes.size(), 8u);
  EXPECT_EQ(r.held_dofs, 0);
  for (int k = 0; k < 6; ++k) EXPECT_LT(r.modes[static_cast<std::size_t>(k)].frequency, 1e-5 * r.modes[6].frequency);
  // The first elastic pair: free-free bending (Euler-Bernoulli 4.730^2/(2 pi L^2) sqrt(EI/(rho A))
  // = 260 Hz; this stocky stem, L/D = 12.5, lies below it by shear and rotary inertia).
  EXPECT_GT(r.modes[6].frequency, 200.0);
  EXPECT_LT(r.modes[6].frequency, 260.0);
  EXPECT_NEAR(r.modes[7].frequency, r.modes[6].frequency, 1e-6 * r.modes[6].frequency);
}

TEST(Modes, TooManyDofsOrNoneFreeAreRefused) {
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("beam", 1.0, 0.08, 600), 1.0);
  try {
    modal_analysis(compile(spec), 10);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("3606 free degrees of freedom"), std::string::npos) << e.what();
  }
  ScenarioSpec held = beam_scenario(validation_wood(), straight_stem("beam", 1.0, 0.08, 1), 1.0);
  held.supports.push_back(fixed_dofs("beam", 0, kAll));
  held.supports.push_back(fixed_dofs("beam", 1, kAll));
  EXPECT_THROW(modal_analysis(compile(held), 10), InputError);
}

}  // namespace
}  // namespace stemdem
