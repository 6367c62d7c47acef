// The root-soil anchorage law (physics/anchor.hpp) against its closed forms: elastic up to the
// yield moment, then the plastic slope k_p exactly; elastic unloading with the plastic rotation
// kept; the reverse yield on the grown envelope (isotropic hardening); the same in every
// direction across the stem; the twist elastic; the release at the failure rotation, once, with
// the stored energy; the plastic work as the area of the moment-rotation loop.
#include "physics/anchor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace stemdem {
namespace {

// Binary fractions: the rotations below are exact in floating point, and so is phi_y.
constexpr double kK = 1024.0;      // k_root [N·m/rad]
constexpr double kMy = 128.0;      // M_y [N·m]: phi_y = 0.125 rad
constexpr double kKp = 256.0;      // k_p [N·m/rad]
constexpr double kPhiF = 0.5;      // phi_f [rad]
constexpr double kPhiY = kMy / kK;

AnchorLaw law(double k_p = kKp) {
  return {.stiffness = kK, .yield_moment = kMy, .plastic_stiffness = k_p, .failure_rotation = kPhiF};
}

// The moment of monotonic loading in one plane to phi [rad]: k phi, then M_y + k_p (phi - phi_y).
double monotonic_moment(double phi, double k_p = kKp) {
  return phi <= kPhiY ? kK * phi : kMy + k_p * (phi - kPhiY);
}

// Rotation phi in the direction at `angle` [rad] across the stem, twist 0.
Vec3 across(double phi, double angle) { return Vec3(0.0, phi * std::cos(angle), phi * std::sin(angle)); }

TEST(AnchorLaw, HardeningGivesThePlasticSlope) {
  // H = k k_p / (k - k_p): the slope on the envelope k H / (k + H) is k_p.
  const double h = law().hardening();
  EXPECT_DOUBLE_EQ(h, kK * kKp / (kK - kKp));
  EXPECT_DOUBLE_EQ(kK * h / (kK + h), kKp);
  EXPECT_EQ(law(0.0).hardening(), 0.0);
}

TEST(AnchorLaw, MonotonicLoadingIsElasticThenThePlasticSlopeThenRelease) {
  const AnchorLaw p = law();
  AnchorLawState s = initial_anchor_state(p);
  EXPECT_EQ(s.envelope, kMy);
  const double dphi = 1.0 / 256.0;
  bool yielded = false;
  for (int k = 1; k * dphi < kPhiF; ++k) {
    const double phi = k * dphi;
    const AnchorIncrement inc = update_anchor(p, s, across(phi, 0.0));
    EXPECT_NEAR(s.moment.x(), monotonic_moment(phi), 1e-12 * kMy) << phi;
    EXPECT_EQ(s.moment.y(), 0.0);
    EXPECT_EQ(inc.just_yielded, !yielded && phi > kPhiY) << phi;
    yielded = yielded || inc.just_yielded;
    EXPECT_EQ(s.yielded, phi > kPhiY) << phi;
    // The plastic rotation: what is left when the elastic part M / k is taken off.
    EXPECT_NEAR(s.plastic_rotation.x(), phi - s.moment.x() / kK, 1e-15) << phi;
    EXPECT_FALSE(inc.just_released);
    EXPECT_DOUBLE_EQ(inc.rotation, phi);
  }
  // The failure rotation: the anchor lets go, once, with the energy it held.
  const double m_f = monotonic_moment(kPhiF);  // 128 + 256 * 0.375 = 224 N·m
  EXPECT_DOUBLE_EQ(m_f, 224.0);
  const AnchorIncrement inc = update_anchor(p, s, across(kPhiF, 0.0));
  EXPECT_TRUE(inc.just_released);
  EXPECT_TRUE(s.released);
  EXPECT_NEAR(inc.moment, m_f, 1e-12 * m_f);
  EXPECT_NEAR(inc.released_energy, m_f * m_f / (2.0 * kK), 1e-12);
  EXPECT_EQ(s.moment, Vec2::Zero());
  EXPECT_EQ(anchor_overturning_energy(p, s), 0.0);
  // Released: no moment, no energy, no second release, whatever it turns by.
  for (const double phi : {0.0, 0.2, 1.0}) {
    const AnchorIncrement after = update_anchor(p, s, across(phi, 0.3));
    EXPECT_FALSE(after.just_released);
    EXPECT_EQ(after.released_energy, 0.0);
    EXPECT_EQ(s.moment, Vec2::Zero());
    EXPECT_EQ(s.twist_moment, 0.0);
  }
}

TEST(AnchorLaw, PlasticWorkIsTheAreaUnderTheCurveLessTheStoredEnergy) {
  // Rotation steps that land on phi_y: every step is wholly elastic or wholly plastic, so the
  // trapezoidal work is the exact area of the piecewise-linear curve.
  const AnchorLaw p = law();
  AnchorLawState s = initial_anchor_state(p);
  const double dphi = 1.0 / 64.0;
  double plastic = 0.0;
  const double phi_end = 0.375;
  for (int k = 1; k * dphi <= phi_end; ++k) plastic += update_anchor(p, s, across(k * dphi, 0.0)).plastic_work;
  const double m = monotonic_moment(phi_end);
  const double area = 0.5 * kMy * kPhiY + 0.5 * (kMy + m) * (phi_end - kPhiY);
  const double expected = area - m * m / (2.0 * kK);
  EXPECT_NEAR(plastic, expected, 1e-12 * expected);
  EXPECT_NEAR(s.plastic_work, expected, 1e-12 * expected);
  EXPECT_GT(expected, 0.0);
}

TEST(AnchorLaw, UnloadsElasticallyAndYieldsInReverseOnTheGrownEnvelope) {
  const AnchorLaw p = law();
  AnchorLawState s = initial_anchor_state(p);
  // Load to phi_1 = 0.25 (plastic), then turn back.
  const double phi_1 = 0.25;
  update_anchor(p, s, across(phi_1, 0.0));
  const double m_1 = monotonic_moment(phi_1);  // 128 + 256 * 0.125 = 160
  ASSERT_NEAR(s.moment.x(), m_1, 1e-12 * m_1);
  const double phi_p = phi_1 - m_1 / kK;
  const double envelope = m_1;  // the envelope grew with the moment (isotropic hardening)
  EXPECT_NEAR(s.envelope, envelope, 1e-12 * envelope);
  // Unloading and reloading in the elastic range: M = k (phi - phi_p), no plastic work.
  for (const double phi : {0.2, 0.1, phi_p, 0.0, 0.1, phi_1}) {
    const AnchorIncrement inc = update_anchor(p, s, across(phi, 0.0));
    EXPECT_NEAR(s.moment.x(), kK * (phi - phi_p), 1e-12 * kMy) << phi;
    EXPECT_EQ(inc.plastic_work, 0.0) << phi;
  }
  // Reverse: the envelope is a circle of radius R about zero, so the reverse yield is at -R,
  // at phi = phi_p - R / k; beyond it the plastic slope again.
  const double phi_reverse = phi_p - envelope / kK;
  update_anchor(p, s, across(phi_reverse + 1e-9, 0.0));
  EXPECT_NEAR(s.moment.x(), -envelope, 1e-5);
  const double phi_2 = phi_reverse - 0.125;
  update_anchor(p, s, across(phi_2, 0.0));
  EXPECT_NEAR(s.moment.x(), -(envelope + kKp * 0.125), 1e-9 * envelope);
}

TEST(AnchorLaw, TheSameInEveryDirectionAcrossTheStem) {
  const AnchorLaw p = law();
  for (const double angle : {0.0, 0.7, std::numbers::pi / 2, 2.5, -1.9}) {
    SCOPED_TRACE(angle);
    AnchorLawState s = initial_anchor_state(p);
    for (const double phi : {0.1, 0.2, 0.3, 0.45}) {
      update_anchor(p, s, across(phi, angle));
      const double m = monotonic_moment(phi);
      EXPECT_NEAR(s.moment.norm(), m, 1e-12 * m);
      EXPECT_NEAR(s.moment.x(), m * std::cos(angle), 1e-12 * m);
      EXPECT_NEAR(s.moment.y(), m * std::sin(angle), 1e-12 * m);
    }
    EXPECT_FALSE(update_anchor(p, s, across(0.49, angle)).just_released);
    EXPECT_TRUE(update_anchor(p, s, across(0.51, angle)).just_released);
  }
}

TEST(AnchorLaw, PerfectlyPlasticHoldsTheYieldMoment) {
  const AnchorLaw p = law(0.0);
  AnchorLawState s = initial_anchor_state(p);
  for (const double phi : {0.1, 0.2, 0.3, 0.4}) {
    update_anchor(p, s, across(phi, 0.0));
    EXPECT_NEAR(s.moment.x(), std::min(kK * phi, kMy), 1e-12 * kMy);
  }
  EXPECT_EQ(s.envelope, kMy);
}

TEST(AnchorLaw, TwistIsElasticAndNeverReleases) {
  const AnchorLaw p = law();
  AnchorLawState s = initial_anchor_state(p);
  for (const double twist : {0.1, 1.0, 2.0, -2.5}) {
    const AnchorIncrement inc = update_anchor(p, s, Vec3(twist, 0.0, 0.0));
    EXPECT_DOUBLE_EQ(s.twist_moment, kK * twist);
    EXPECT_DOUBLE_EQ(anchor_twist_energy(p, s), 0.5 * kK * twist * twist);
    EXPECT_FALSE(s.yielded);
    EXPECT_FALSE(inc.just_released);
  }
  // Released with the twist it held.
  const AnchorIncrement inc = update_anchor(p, s, Vec3(0.5, 0.0, 0.6));
  ASSERT_TRUE(inc.just_released);
  const double m = monotonic_moment(0.6);
  EXPECT_NEAR(inc.released_energy, m * m / (2.0 * kK) + 0.5 * kK * 0.25, 1e-12 * kK);
}

}  // namespace
}  // namespace stemdem
