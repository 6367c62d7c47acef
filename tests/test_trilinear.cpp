// The trilinear bending law against the paper's rules written out by hand (exact piecewise-linear
// expectations), and its three-dimensional form.
#include "physics/trilinear.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace stemdem {
namespace {

TrilinearParams params() {
  TrilinearParams p;
  p.k_elast = 1000.0;  // [N·m/rad]
  p.k_nl = 200.0;
  p.k_unld = 1500.0;
  p.m_elast = 10.0;    // [N·m]
  p.m_rupt = 14.0;
  return p;
}

// Drives the law along the bending axis y in n equal increments from the current state.
double drive(const TrilinearParams& p, BendingState& s, double dtheta_total, int n = 1000) {
  for (int k = 0; k < n; ++k) update_bending(p, s, Vec2(dtheta_total / n, 0.0));
  return s.moment.x();
}

TEST(Trilinear, ElasticThenNonLinearEnvelope) {
  const TrilinearParams p = params();
  BendingState s = initial_bending_state(p);
  // Rule 1: 5 mrad elastic -> 5 N·m.
  EXPECT_NEAR(drive(p, s, 0.005), 5.0, 1e-12);
  EXPECT_FALSE(s.yielded);
  // To theta = 0.01 exactly the elastic limit, then 0.01 more on k_NL: 10 + 200*0.01 = 12.
  EXPECT_NEAR(drive(p, s, 0.015, 1500), 12.0, 1e-9);
  EXPECT_TRUE(s.yielded);
  EXPECT_NEAR(s.envelope, 12.0, 1e-9);
}

TEST(Trilinear, UnloadReloadReverse) {
  const TrilinearParams p = params();
  BendingState s = initial_bending_state(p);
  drive(p, s, 0.02);                                   // M = 12 on the envelope
  EXPECT_NEAR(drive(p, s, -0.004), 12.0 - 1500.0 * 0.004, 1e-9);  // rule 3: k_Unld
  EXPECT_NEAR(drive(p, s, 0.004), 12.0, 1e-9);         // rule 4: back to the envelope...
  EXPECT_NEAR(drive(p, s, 0.005), 13.0, 1e-9);         // ...then on along k_NL
  // Reverse: unload with k_Unld to -R (R = 13): 26/1500 rad, then k_NL in reverse.
  EXPECT_NEAR(drive(p, s, -26.0 / 1500.0), -13.0, 1e-9);
  EXPECT_NEAR(drive(p, s, -0.002), -13.4, 1e-9);      // isotropic hardening: the same radius
  EXPECT_NEAR(s.envelope, 13.4, 1e-9);
  EXPECT_FALSE(s.broken);
}

TEST(Trilinear, FailureAtRuptureMomentEliminatesTheBond) {
  const TrilinearParams p = params();
  BendingState s = initial_bending_state(p);
  drive(p, s, 0.01 + 0.02 - 1e-6);  // just below M_Rupt = 10 + 200 * 0.02
  EXPECT_FALSE(s.broken);
  const BendingIncrement inc = update_bending(p, s, Vec2(1e-5, 0.0));
  EXPECT_TRUE(inc.just_broke);
  EXPECT_TRUE(s.broken);
  EXPECT_EQ(s.moment.norm(), 0.0);
  EXPECT_NEAR(inc.released_energy, 14.0 * 14.0 / (2.0 * 1500.0), 1e-3);
  // A broken bond carries nothing, whatever it is asked.
  update_bending(p, s, Vec2(-0.1, 0.3));
  EXPECT_EQ(s.moment.norm(), 0.0);
}

TEST(Trilinear, PlasticWorkIsTheAreaOfTheCycle) {
  // Without hardening (k_NL = 0) and with k_Unld = k_Elast, a closed cycle +-theta dissipates
  // the parallelogram area exactly.
  TrilinearParams p = params();
  p.k_nl = 0.0;
  p.k_unld = p.k_elast;
  p.m_rupt = 100.0;
  BendingState s = initial_bending_state(p);
  // Increments of 20 urad land on the kinks, where the trapezoidal work is exact.
  drive(p, s, 0.03, 1500);   // plastic rotation 0.02
  drive(p, s, -0.06, 3000);  // unload 0.02, plastic reverse 0.04
  drive(p, s, 0.03, 1500);   // back: elastic 0.02, plastic 0.01 -> M = 10
  // Plastic rotations: 0.02 + 0.04 + 0.01 = 0.07 at |M| = 10.
  EXPECT_NEAR(s.plastic_work, 10.0 * 0.07, 1e-9);
}

TEST(Trilinear, SameYieldAndFailureInAnyDirection) {
  const TrilinearParams p = params();
  for (double angle : {0.0, 0.3, 1.0, 2.5, 4.0}) {
    const Vec2 dir(std::cos(angle), std::sin(angle));
    BendingState s = initial_bending_state(p);
    double yield_at = -1.0, break_at = -1.0;
    for (int k = 1; k <= 40000 && !s.broken; ++k) {
      const BendingIncrement inc = update_bending(p, s, 1e-6 * dir);
      if (inc.just_yielded) yield_at = k * 1e-6;
      if (inc.just_broke) break_at = k * 1e-6;
    }
    EXPECT_NEAR(yield_at, 0.01, 1.1e-6) << "angle " << angle;
    EXPECT_NEAR(break_at, 0.03, 1.1e-6) << "angle " << angle;
  }
}

TEST(Trilinear, ChangeOfDirectionReturnsOntoTheEnvelopeRadius) {
  const TrilinearParams p = params();
  BendingState s = initial_bending_state(p);
  for (int k = 0; k < 100; ++k) update_bending(p, s, Vec2(2e-4, 0.0));  // 20 mrad along y
  const double radius = s.envelope;
  // Turn the loading by 90 degrees: the moment leaves the envelope and is returned onto it.
  for (int k = 0; k < 20; ++k) update_bending(p, s, Vec2(0.0, 2e-4));
  EXPECT_NEAR(s.moment.norm(), s.envelope, 1e-9);
  EXPECT_GT(s.envelope, radius);
  EXPECT_GT(s.moment.y(), 0.0);
}

}  // namespace
}  // namespace stemdem
