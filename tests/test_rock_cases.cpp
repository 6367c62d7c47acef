// The closed forms of the rock validation (src/validation/rock_cases.cpp) against independent
// answers: the least-squares slope of a straight line; the union of two equal spheres in its
// limits (one sphere, two separate spheres) and its volume by slices against the lens formula;
// the polhode period and the nutation bound against a symmetric top (precession rate
// (I3 - I1) omega3 / I1) and against Euler's equations integrated by RK4. The cases themselves run
// in tests/test_validation.cpp, one test per group.
#include "validation/rock_cases.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace stemdem {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(LeastSquaresSlope, IsTheSlopeOfAStraightLine) {
  std::vector<double> x, y;
  for (int k = 0; k < 50; ++k) {
    x.push_back(0.1 * k);
    y.push_back(3.0 * x.back() - 2.0);
  }
  EXPECT_NEAR(least_squares_slope(x, y), 3.0, 1e-12);
  EXPECT_TRUE(std::isnan(least_squares_slope({1.0}, {2.0})));
  EXPECT_TRUE(std::isnan(least_squares_slope({1.0, 1.0}, {2.0, 3.0})));
}

// d = 0: one sphere, V = 4/3 pi r^3, I = 2/5 m r^2 about every axis.
TEST(TwoSphereUnion, CoincidentSpheresAreOneSphere) {
  const double r = 0.4, rho = 2650.0;
  const SphereUnion u = two_sphere_union(r, 0.0, rho);
  const double volume = 4.0 / 3.0 * kPi * r * r * r, inertia = 0.4 * rho * volume * r * r;
  EXPECT_NEAR(u.volume, volume, 1e-12 * volume);
  EXPECT_NEAR(u.axial, inertia, 1e-12 * inertia);
  EXPECT_NEAR(u.transverse, inertia, 1e-12 * inertia);
  EXPECT_NEAR(two_sphere_union_volume(r, 0.0), volume, 1e-12 * volume);
}

// d -> 2r from below: the slices approach two separate spheres (Steiner: 2 (2/5 m r^2 + m r^2)
// across), continuously.
TEST(TwoSphereUnion, TouchingSpheresAreTwoSpheres) {
  const double r = 0.3, rho = 1000.0;
  const double m = rho * 4.0 / 3.0 * kPi * r * r * r;
  const SphereUnion apart = two_sphere_union(r, 2.0 * r, rho);
  const SphereUnion touching = two_sphere_union(r, 2.0 * r * (1.0 - 1e-9), rho);
  EXPECT_NEAR(apart.axial, 2.0 * 0.4 * m * r * r, 1e-12 * m * r * r);
  EXPECT_NEAR(apart.transverse, 2.0 * (0.4 + 1.0) * m * r * r, 1e-12 * m * r * r);
  EXPECT_NEAR(touching.volume, apart.volume, 1e-7 * apart.volume);
  EXPECT_NEAR(touching.axial, apart.axial, 1e-7 * apart.axial);
  EXPECT_NEAR(touching.transverse, apart.transverse, 1e-7 * apart.transverse);
}

// The slices' volume against the lens formula (two independent derivations).
TEST(TwoSphereUnion, SlicesAgreeWithTheLensFormula) {
  const double r = 0.5;
  for (double d : {0.1, 0.5, 0.625, 0.9, 0.99}) {
    const double lens = two_sphere_union_volume(r, d);
    EXPECT_NEAR(two_sphere_union(r, d, 1.0).volume, lens, 1e-12 * lens) << d;
  }
}

// Euler's equations of a torque-free body in its principal frame, by RK4 with small steps.
struct EulerRun {
  std::vector<double> t, omega2;
  double max_angle[3] = {0.0, 0.0, 0.0};  // [rad] between each principal axis and L
};
EulerRun integrate_euler(const Vec3& inertia, Vec3 omega, double duration, double dt) {
  auto rate = [&](const Vec3& w) {
    return Vec3((inertia(1) - inertia(2)) * w(1) * w(2) / inertia(0),
                (inertia(2) - inertia(0)) * w(2) * w(0) / inertia(1),
                (inertia(0) - inertia(1)) * w(0) * w(1) / inertia(2));
  };
  EulerRun run;
  const auto steps = static_cast<int>(std::ceil(duration / dt));
  for (int k = 1; k <= steps; ++k) {
    const Vec3 k1 = rate(omega), k2 = rate(omega + 0.5 * dt * k1), k3 = rate(omega + 0.5 * dt * k2),
               k4 = rate(omega + dt * k3);
    omega += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    run.t.push_back(k * dt);
    run.omega2.push_back(omega(1));
    const Vec3 l = inertia.cwiseProduct(omega);
    for (int a = 0; a < 3; ++a)
      run.max_angle[a] = std::max(run.max_angle[a], std::acos(std::clamp(std::abs(l(a)) / l.norm(), -1.0, 1.0)));
  }
  return run;
}

double energy_of(const Vec3& inertia, const Vec3& omega) { return 0.5 * omega.dot(inertia.cwiseProduct(omega)); }
double momentum_of(const Vec3& inertia, const Vec3& omega) { return inertia.cwiseProduct(omega).norm(); }

// I1 = I2: the body-frame omega turns about axis 3 at (I3 - I1) omega3 / I1 (k = 0).
TEST(PolhodePeriod, SymmetricTopPrecessesAtItsRate) {
  const Vec3 inertia(2.0, 2.0, 5.0);
  const Vec3 omega(0.3, 0.1, 4.0);
  const double period = 2.0 * kPi * inertia(0) / ((inertia(2) - inertia(0)) * omega(2));
  EXPECT_NEAR(polhode_period(inertia, momentum_of(inertia, omega), energy_of(inertia, omega)), period,
              1e-12 * period);
}

// Asymmetric bodies on both sides of the separatrix L^2 = 2 E I2, and near it: the period of
// omega2 by RK4 (from its zero crossings).
TEST(PolhodePeriod, IsThePeriodOfEulersEquations) {
  const Vec3 inertia(1.0, 2.0, 3.5);
  for (const Vec3& omega : {Vec3(0.5, 0.4, 2.0), Vec3(2.0, 0.4, 0.5), Vec3(0.01, 1.0, 0.01)}) {
    const double l = momentum_of(inertia, omega), e = energy_of(inertia, omega);
    const double period = polhode_period(inertia, l, e);
    const EulerRun run = integrate_euler(inertia, omega, 2.5 * period, 1e-4);
    EXPECT_NEAR(period_from_zero_crossings(run.t, run.omega2), period, 1e-6 * period) << omega.transpose();
  }
}

TEST(NutationBound, IsTheLargestAngleOfEulersEquations) {
  const Vec3 inertia(1.0, 2.0, 3.5);
  struct Spin {
    Vec3 omega;
    int axis;
  };
  for (const Spin& s : {Spin{Vec3(0.05, 0.03, 2.0), 2}, Spin{Vec3(2.0, 0.03, 0.05), 0},
                        Spin{Vec3(0.6, 0.5, 1.5), 2}}) {
    const double l = momentum_of(inertia, s.omega), e = energy_of(inertia, s.omega);
    const double bound = nutation_bound(inertia, l, e, s.axis);
    const EulerRun run = integrate_euler(inertia, s.omega, 1.2 * polhode_period(inertia, l, e), 1e-4);
    // Sampled every 1e-4 s: the largest angle is met within (omega dt)^2 of its value.
    EXPECT_NEAR(run.max_angle[s.axis], bound, 1e-6 * bound) << s.omega.transpose();
  }
  EXPECT_THROW(nutation_bound(inertia, 1.0, 0.3, 1), std::invalid_argument);
}

}  // namespace
}  // namespace stemdem
