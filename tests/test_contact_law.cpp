// Tests of the contact laws (physics/contact_law.cpp, docs/model.md section 8) against their closed
// forms: the force, stored energy and dissipation of one evaluation of each normal law; whole
// collisions of a free mass against a fixed partner (the linear law's restitution and duration, the
// Hertz impact, the hysteretic law's restitution sqrt(k1/k2)); the hysteretic loading, unloading
// and reloading lines and the area they enclose; the tangential spring, the Coulomb cap
// |F_t| <= mu F_n and the work that sliding dissipates.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "physics/contact_law.hpp"

namespace stemdem {
namespace {

constexpr double kPi = std::numbers::pi;
const Vec3 kNormal = Vec3::UnitZ();  // from B to A: A sits above B

// One evaluation of a fresh contact: overlap [m], A closing on B at `approach` [m/s] along the
// normal and sliding at `slide` [m/s] in the tangent plane.
ContactResult evaluate_fresh(const ContactLaw& law, double overlap, double approach, double m_eff,
                             double r_eff, double dt, const Vec3& slide = Vec3::Zero()) {
  ContactMemory memory;
  return evaluate_contact(law, memory, overlap, kNormal, slide - approach * kNormal, m_eff, r_eff,
                          dt);
}

ContactLaw linear_law(double k, double e) {
  ContactLaw law;
  law.normal = NormalLaw::Linear;
  law.stiffness = k;
  law.restitution = e;
  return law;
}

ContactLaw hertz_law(double effective_modulus, double e) {
  ContactLaw law;
  law.normal = NormalLaw::Hertz;
  law.effective_modulus = effective_modulus;
  law.restitution = e;
  return law;
}

ContactLaw hysteretic_law(double k1, double k2) {
  ContactLaw law;
  law.normal = NormalLaw::Hysteretic;
  law.stiffness = k1;
  law.unloading_stiffness = k2;
  return law;
}

// Free-pair restitution of a linear spring-dashpot of damping ratio zeta: the rebound speed over
// the impact speed after half a damped period, exp(-zeta pi / sqrt(1 - zeta^2)).
double linear_restitution(double zeta) {
  return std::exp(-zeta * kPi / std::sqrt(1.0 - zeta * zeta));
}

// --- Damping ratio -----------------------------------------------------------------------------

TEST(ContactLaw, DampingRatioGivesBackTheRestitutionOfALinearDashpot) {
  EXPECT_EQ(damping_ratio_for_restitution(1.0), 0.0);
  for (double e : {0.05, 0.2, 0.5, 0.8, 0.95, 0.999}) {
    const double zeta = damping_ratio_for_restitution(e);
    EXPECT_GT(zeta, 0.0) << e;
    EXPECT_LT(zeta, 1.0) << e;  // under-damped: the pair separates
    EXPECT_NEAR(linear_restitution(zeta), e, 1e-14) << e;
  }
}

// --- One evaluation of each normal law -----------------------------------------------------------

struct LinearCase {
  std::string name;
  double k;         // [N/m]
  double e;         // restitution
  double m_eff;     // [kg]
  double overlap;   // [m]
  double approach;  // [m/s] > 0 closing
};

class LinearEvaluation : public ::testing::TestWithParam<LinearCase> {};

// F = k d + c v, c = 2 zeta sqrt(k m*); stored k d^2/2; the dashpot dissipates c v^2 dt.
TEST_P(LinearEvaluation, ForceStoredEnergyAndDashpotWork) {
  const LinearCase& c = GetParam();
  const double dt = 1e-6;
  const ContactResult r =
      evaluate_fresh(linear_law(c.k, c.e), c.overlap, c.approach, c.m_eff, 0.05, dt);
  const double damping = 2.0 * damping_ratio_for_restitution(c.e) * std::sqrt(c.k * c.m_eff);
  const double force = c.k * c.overlap + damping * c.approach;
  EXPECT_NEAR(r.normal_force, force, 1e-12 * std::abs(force));
  EXPECT_NEAR((r.force - force * kNormal).norm(), 0.0, 1e-12 * std::abs(force));
  EXPECT_NEAR(r.stored, 0.5 * c.k * c.overlap * c.overlap, 1e-12 * c.k * c.overlap * c.overlap);
  EXPECT_NEAR(r.damping, damping * c.approach * c.approach * dt,
              1e-12 * damping * c.approach * c.approach * dt + 1e-300);
  EXPECT_EQ(r.plastic, 0.0);
  EXPECT_EQ(r.friction, 0.0);
}

INSTANTIATE_TEST_SUITE_P(ContactLaw, LinearEvaluation,
                         ::testing::Values(LinearCase{"Elastic", 1e7, 1.0, 4.0, 1e-4, 0.5},
                                           LinearCase{"Closing", 5e6, 0.5, 10.0, 2e-3, 1.5},
                                           LinearCase{"Opening", 2e8, 0.3, 0.2, 1e-5, -0.8},
                                           LinearCase{"Stiff", 1e9, 0.9, 20.0, 3e-5, 3.0}),
                         [](const ::testing::TestParamInfo<LinearCase>& p) {
                           return p.param.name;
                         });

// The linear force is not clipped at zero: a pair that opens faster than its overlap holds is
// pulled together by the dashpot, which is what makes its restitution exactly e.
TEST(ContactLaw, LinearDashpotPullsWhenThePairOpensFast) {
  const ContactLaw law = linear_law(1e6, 0.3);
  const double m = 1.0, overlap = 1e-6, approach = -1.0;
  const ContactResult r = evaluate_fresh(law, overlap, approach, m, 0.05, 1e-6);
  const double c = 2.0 * damping_ratio_for_restitution(0.3) * std::sqrt(1e6 * m);
  EXPECT_LT(r.normal_force, 0.0);
  EXPECT_NEAR(r.normal_force, 1e6 * overlap + c * approach, 1e-12 * c);
}

struct HertzCase {
  std::string name;
  double effective_modulus;  // [Pa] E*
  double r_eff;              // [m] R*
  double overlap;            // [m]
  double e;                  // restitution
  double m_eff;              // [kg]
  double approach;           // [m/s]
};

class HertzEvaluation : public ::testing::TestWithParam<HertzCase> {};

// F = 4/3 E* sqrt(R*) d^1.5 + c v, c = 2 zeta sqrt(m* k_tan), k_tan = 2 E* sqrt(R* d); stored
// 8/15 E* sqrt(R*) d^2.5.
TEST_P(HertzEvaluation, ForceStoredEnergyAndDashpotWork) {
  const HertzCase& c = GetParam();
  const double dt = 1e-6;
  const ContactLaw law = hertz_law(c.effective_modulus, c.e);
  const ContactResult r = evaluate_fresh(law, c.overlap, c.approach, c.m_eff, c.r_eff, dt);
  const double elastic =
      4.0 / 3.0 * c.effective_modulus * std::sqrt(c.r_eff) * std::pow(c.overlap, 1.5);
  const double k_tan = 2.0 * c.effective_modulus * std::sqrt(c.r_eff * c.overlap);
  const double damping = 2.0 * damping_ratio_for_restitution(c.e) * std::sqrt(c.m_eff * k_tan);
  const double force = elastic + damping * c.approach;
  EXPECT_NEAR(r.normal_force, force, 1e-12 * std::abs(force));
  const double stored =
      8.0 / 15.0 * c.effective_modulus * std::sqrt(c.r_eff) * std::pow(c.overlap, 2.5);
  EXPECT_NEAR(r.stored, stored, 1e-12 * stored);
  EXPECT_NEAR(r.damping, damping * c.approach * c.approach * dt,
              1e-12 * damping * c.approach * c.approach * dt + 1e-300);
  EXPECT_EQ(r.plastic, 0.0);
}

// The stored energy is the work of the elastic force (Simpson's rule on 2000 intervals, exact to
// 1e-9 for d^1.5), and the stiffness the law reports is that force's derivative.
TEST_P(HertzEvaluation, StoredEnergyIsTheWorkOfTheForceAndStiffnessItsSlope) {
  const HertzCase& c = GetParam();
  const ContactLaw law = hertz_law(c.effective_modulus, 1.0);
  const auto elastic = [&](double d) {
    return d <= 0.0 ? 0.0 : evaluate_fresh(law, d, 0.0, c.m_eff, c.r_eff, 1e-6).normal_force;
  };
  const int n = 2000;
  const double h = c.overlap / n;
  double work = elastic(0.0) + elastic(c.overlap);
  for (int i = 1; i < n; ++i) work += (i % 2 ? 4.0 : 2.0) * elastic(i * h);
  work *= h / 3.0;
  const double stored = evaluate_fresh(law, c.overlap, 0.0, c.m_eff, c.r_eff, 1e-6).stored;
  EXPECT_NEAR(stored, work, 1e-9 * work);
  const double step = 1e-4 * c.overlap;  // central difference: error (step/d)^2 / 16
  const double slope = (elastic(c.overlap + step) - elastic(c.overlap - step)) / (2.0 * step);
  EXPECT_NEAR(normal_stiffness(law, c.overlap, c.r_eff), slope, 1e-7 * slope);
}

INSTANTIATE_TEST_SUITE_P(
    ContactLaw, HertzEvaluation,
    ::testing::Values(HertzCase{"SteelSphereOnPlane", 2e9, 0.05, 1e-4, 1.0, 4.11, 0.3},
                      HertzCase{"DampedSmallOverlap", 5e8, 0.02, 2e-6, 0.6, 0.5, 1.0},
                      HertzCase{"DampedDeep", 1e10, 0.1, 5e-4, 0.4, 20.0, -0.2}),
    [](const ::testing::TestParamInfo<HertzCase>& p) { return p.param.name; });

TEST(ContactLaw, NormalStiffnessOfEachLaw) {
  EXPECT_EQ(normal_stiffness(linear_law(3e6, 0.5), 1e-3, 0.05), 3e6);
  EXPECT_EQ(normal_stiffness(hysteretic_law(1e6, 4e6), 1e-3, 0.05), 4e6);  // k2: the steeper line
  EXPECT_DOUBLE_EQ(normal_stiffness(hertz_law(2e9, 1.0), 1e-4, 0.05),
                   2.0 * 2e9 * std::sqrt(0.05 * 1e-4));
}

// --- The hysteretic law along a path
// ---------------------------------------------------------------

// A path of overlaps, each evaluated in turn with the memory carried: loading to d_max, unloading
// past delta_p to zero force, reloading along the unloading line to d_max and on along k1 to
// 1.5 d_max, unloading again. With k2 = 4 k1 and overlaps that are multiples of 2^-14 m, every
// kink (d_max, delta_p = 0.75 d_max) is a point of the path, so the trapezoidal plastic work of
// each step is exact to round-off.
TEST(ContactLaw, HysteresisFollowsItsLinesAndDissipatesTheEnclosedArea) {
  const double k1 = 1e6, k2 = 4e6;  // [N/m]
  const ContactLaw law = hysteretic_law(k1, k2);
  const double unit = std::ldexp(1.0, -14);  // [m] 61 um
  const double d_top = 24 * unit;
  std::vector<double> path;
  for (int i = 1; i <= 16; ++i) path.push_back(i * unit);  // loading
  for (int i = 15; i >= 2; --i) path.push_back(i * unit);  // unloading, zero force below 12
  for (int i = 3; i <= 24; ++i) path.push_back(i * unit);  // reloading, then new loading
  for (int i = 23; i >= 1; --i) path.push_back(i * unit);  // unloading to zero force at 18

  ContactMemory memory;
  double deepest = 0.0, plastic = 0.0;
  for (double d : path) {
    const ContactResult r =
        evaluate_contact(law, memory, d, kNormal, Vec3::Zero(), 1.0, 0.05, 1e-6);
    deepest = std::max(deepest, d);
    // Loading at the deepest overlap so far: k1 d. Below it: the unloading line through
    // (deepest, k1 deepest) of slope k2, which is zero at delta_p = deepest (1 - k1/k2).
    const double plastic_depth = deepest * (1.0 - k1 / k2);
    const double force = d >= deepest ? k1 * d : std::max(0.0, k2 * (d - plastic_depth));
    EXPECT_NEAR(r.normal_force, force, 1e-9) << d;
    EXPECT_NEAR(r.stored, 0.5 * force * force / k2, 1e-12 * 0.5 * force * force / k2) << d;
    plastic += r.plastic;  // what unloading will not give back
    // The area between the loading and unloading lines up to the deepest point:
    // k1 d^2/2 (1 - k1/k2).
    const double area = 0.5 * k1 * deepest * deepest * (1.0 - k1 / k2);
    EXPECT_NEAR(plastic, area, 1e-12 * area) << d;
  }
  EXPECT_EQ(deepest, d_top);
  EXPECT_EQ(memory.max_overlap, d_top);
}

TEST(ContactLaw, HystereticSlopesAreK1LoadingAndK2Unloading) {
  const double k1 = 2e6, k2 = 5e6;
  const ContactLaw law = hysteretic_law(k1, k2);
  ContactMemory memory;
  const auto force_at = [&](double d) {
    return evaluate_contact(law, memory, d, kNormal, Vec3::Zero(), 1.0, 0.05, 1e-6).normal_force;
  };
  const double f1 = force_at(1e-3), f2 = force_at(2e-3);  // loading
  EXPECT_NEAR((f2 - f1) / 1e-3, k1, 1e-9 * k1);
  const double f3 = force_at(1.8e-3), f4 = force_at(1.5e-3);  // unloading
  EXPECT_NEAR((f3 - f4) / 0.3e-3, k2, 1e-9 * k2);
  EXPECT_NEAR((f2 - f3) / 0.2e-3, k2, 1e-9 * k2);
  const double f5 = force_at(1.7e-3);  // reloading below the deepest point: the unloading line
  EXPECT_NEAR((f5 - f4) / 0.2e-3, k2, 1e-9 * k2);
  EXPECT_EQ(force_at(2e-3 * (1.0 - k1 / k2) - 1e-6), 0.0);  // below delta_p: no force
}

// --- Whole collisions
// --------------------------------------------------------------------------------

// A mass m* meets a fixed partner at speed v_in; its overlap obeys m* d'' = -F_n(d, d'). RK4, each
// stage evaluating the law on a copy of the memory, the memory carried from step to step as the
// simulator carries it; the last step is shortened (bisection) to end exactly at separation.
struct Collision {
  double duration = 0.0;      // [s] from first touch to separation
  double rebound = 0.0;       // [m/s] speed at separation
  double peak_force = 0.0;    // [N] largest normal force at the step ends
  double peak_overlap = 0.0;  // [m]
  double dashpot_work = 0.0;  // [J] the integral of the dashpot's power c d'^2
  double plastic_work = 0.0;  // [J] the law's plastic work, summed over the steps
};

Collision collide(const ContactLaw& law, double m_eff, double r_eff, double v_in,
                  double expected_duration, int steps) {
  struct Y {
    double overlap, rate, dissipated;  // [m], [m/s] closing, [J]
  };
  // With dt = 1 s the dashpot's `damping` is its power c d'^2 [W]. The law acts from overlap 0
  // on (the linear dashpot already pushes c v at first touch); a stage of the last step that
  // lands just past separation sees the law at overlap 0, its limit there, so that the force
  // RK4 integrates stays continuous up to the end of the contact.
  const auto slope = [&](const Y& y, ContactMemory memory) {
    const ContactResult r = evaluate_contact(law, memory, std::max(y.overlap, 0.0), kNormal,
                                             -y.rate * kNormal, m_eff, r_eff, 1.0);
    return Y{y.rate, -r.normal_force / m_eff, r.damping};
  };
  const auto rk4 = [&](const Y& y, double h, const ContactMemory& memory) {
    const auto at = [&](const Y& k, double f) {
      return Y{y.overlap + f * k.overlap, y.rate + f * k.rate, y.dissipated + f * k.dissipated};
    };
    const Y k1 = slope(y, memory), k2 = slope(at(k1, h / 2), memory);
    const Y k3 = slope(at(k2, h / 2), memory), k4 = slope(at(k3, h), memory);
    return Y{y.overlap + h / 6 * (k1.overlap + 2 * k2.overlap + 2 * k3.overlap + k4.overlap),
             y.rate + h / 6 * (k1.rate + 2 * k2.rate + 2 * k3.rate + k4.rate),
             y.dissipated +
                 h / 6 * (k1.dissipated + 2 * k2.dissipated + 2 * k3.dissipated + k4.dissipated)};
  };
  Collision out;
  ContactMemory memory;
  const auto commit = [&](const Y& y, double h) {
    if (y.overlap <= 0.0) return;
    const ContactResult r =
        evaluate_contact(law, memory, y.overlap, kNormal, -y.rate * kNormal, m_eff, r_eff, h);
    out.peak_force = std::max(out.peak_force, r.normal_force);
    out.peak_overlap = std::max(out.peak_overlap, y.overlap);
    out.plastic_work += r.plastic;
  };
  const double h = expected_duration / steps;
  Y y{0.0, v_in, 0.0};
  double t = 0.0;
  for (int k = 0; k < 4 * steps; ++k) {
    const Y next = rk4(y, h, memory);
    if (next.overlap > 0.0) {
      commit(next, h);
      y = next;
      t += h;
      continue;
    }
    double lo = 0.0, hi = h;  // overlap > 0 at lo, <= 0 at hi
    for (int i = 0; i < 100; ++i) {
      const double mid = 0.5 * (lo + hi);
      (rk4(y, mid, memory).overlap > 0.0 ? lo : hi) = mid;
    }
    const Y end = rk4(y, hi, memory);
    // The shortened last step, for the plastic work (the law sees the overlap fall to ~0).
    commit(Y{std::max(end.overlap, 1e-300), end.rate, end.dissipated}, hi);
    out.duration = t + hi;
    out.rebound = -end.rate;
    out.dashpot_work = end.dissipated;
    return out;
  }
  ADD_FAILURE() << "the pair did not separate within 4 expected durations";
  return out;
}

// Hertz 1882, elastic: d_max = (5 m v^2 / (4 k_h))^(2/5), k_h = 4/3 E* sqrt(R*); contact time
// 2 I d_max / v with I = sqrt(pi) G(7/5) / G(9/10) (2.943 d_max / v).
double hertz_max_overlap(double e_star, double r, double m, double v) {
  return std::pow(5.0 * m * v * v / (4.0 * (4.0 / 3.0 * e_star * std::sqrt(r))), 0.4);
}
double hertz_duration(double e_star, double r, double m, double v) {
  return 2.0 * std::sqrt(kPi) * std::tgamma(1.4) / std::tgamma(0.9) *
         hertz_max_overlap(e_star, r, m, v) / v;
}

struct RestitutionCase {
  std::string name;
  double k;  // [N/m]
  double e;
  double m;  // [kg]
  double v;  // [m/s]
};

class LinearCollision : public ::testing::TestWithParam<RestitutionCase> {};

// Half a damped period pi / (omega sqrt(1 - zeta^2)) in contact; rebound e v exactly, which is
// exp(-zeta pi / sqrt(1 - zeta^2)); the dashpot takes m v^2 (1 - e^2) / 2. RK4 on 20000 steps
// (omega h = 1.6e-4) leaves (omega h)^4 ~ 1e-15, and the bisected last step ends at separation:
// what is left is round-off (1e-15 measured).
TEST_P(LinearCollision, RestitutionDurationAndDissipationAreTheClosedForms) {
  const RestitutionCase& c = GetParam();
  const double omega = std::sqrt(c.k / c.m);
  const double zeta = damping_ratio_for_restitution(c.e);
  const double duration = kPi / (omega * std::sqrt(1.0 - zeta * zeta));
  const Collision r = collide(linear_law(c.k, c.e), c.m, 0.05, c.v, duration, 20000);
  EXPECT_NEAR(r.duration, duration, 1e-12 * duration);
  EXPECT_NEAR(r.rebound / c.v, linear_restitution(zeta), 1e-12);
  EXPECT_NEAR(r.rebound / c.v, c.e, 1e-12);
  const double lost = 0.5 * c.m * c.v * c.v * (1.0 - c.e * c.e);
  EXPECT_NEAR(r.dashpot_work, lost, 1e-12 * 0.5 * c.m * c.v * c.v);
}

INSTANTIATE_TEST_SUITE_P(ContactLaw, LinearCollision,
                         ::testing::Values(RestitutionCase{"Elastic", 1e7, 1.0, 4.11, 1.0},
                                           RestitutionCase{"E09", 1e7, 0.9, 4.11, 1.0},
                                           RestitutionCase{"E06", 5e6, 0.6, 20.0, 3.0},
                                           RestitutionCase{"E03", 1e8, 0.3, 0.5, 10.0},
                                           RestitutionCase{"E005", 2e6, 0.05, 1.0, 0.2}),
                         [](const ::testing::TestParamInfo<RestitutionCase>& p) {
                           return p.param.name;
                         });

// The elastic Hertz impact: Hertz's contact time and deepest overlap, peak force k_h d_max^1.5,
// and the rebound is the impact speed (no energy lost).
TEST(ContactLaw, HertzImpactHasHertzsDurationPeakForceAndElasticRebound) {
  const double e_star = 2e9, r = 0.05, m = 4.11, v = 1.0;
  const double k_h = 4.0 / 3.0 * e_star * std::sqrt(r);
  const double d_max = hertz_max_overlap(e_star, r, m, v);
  const double duration = hertz_duration(e_star, r, m, v);
  const Collision c = collide(hertz_law(e_star, 1.0), m, r, v, duration, 20000);
  // RK4 on 20000 steps, F ~ d^1.5 smooth but at the ends: 1e-13 measured. The peak is read at
  // the step ends, which may miss the top by (omega h)^2 / 8 = 3e-9 of it.
  EXPECT_NEAR(c.duration, duration, 1e-10 * duration);
  EXPECT_NEAR(c.peak_overlap, d_max, 1e-8 * d_max);
  EXPECT_NEAR(c.peak_force, k_h * std::pow(d_max, 1.5), 1e-8 * k_h * std::pow(d_max, 1.5));
  EXPECT_NEAR(c.rebound, v, 1e-10 * v);
  EXPECT_EQ(c.dashpot_work, 0.0);
}

// With e < 1 the Hertz dashpot has no closed-form restitution, but what it dissipates is exactly
// the kinetic energy the mass loses.
TEST(ContactLaw, DampedHertzImpactDissipatesTheKineticEnergyLost) {
  const double m = 4.11, v = 1.0;
  const Collision c =
      collide(hertz_law(2e9, 0.5), m, 0.05, v, hertz_duration(2e9, 0.05, m, v), 20000);
  EXPECT_GT(c.dashpot_work, 0.0);
  EXPECT_NEAR(0.5 * m * (v * v - c.rebound * c.rebound), c.dashpot_work, 1e-11 * 0.5 * m * v * v);
}

// Walton and Braun: loading on k1 for a quarter period of k1 to d_max = v sqrt(m/k1), unloading
// on k2 for a quarter period of k2 to delta_p = d_max (1 - k1/k2), then no force while the
// overlap closes at the rebound speed, which is sqrt(k1/k2) of the impact speed; the rest is
// plastic work, m v^2 (1 - k1/k2) / 2.
TEST(ContactLaw, HystereticImpactReboundsAtSqrtK1OverK2) {
  for (const double ratio : {0.25, 0.5, 0.9}) {
    SCOPED_TRACE(ratio);
    const double k1 = 1e6, k2 = k1 / ratio, m = 2.0, v = 1.5;
    const double d_max = v * std::sqrt(m / k1);
    const double duration = 0.5 * kPi * (std::sqrt(m / k1) + std::sqrt(m / k2)) +
                            d_max * (1.0 - ratio) / (v * std::sqrt(ratio));
    const Collision c = collide(hysteretic_law(k1, k2), m, 0.05, v, duration, 20000);
    // The turn-around falls inside a step, where the slope jumps from k1 to k2, and the law
    // keeps the deepest overlap of the step ends: both are off by (omega h)^2 = 4e-8 at most
    // (1e-8 measured).
    EXPECT_NEAR(c.rebound / v, std::sqrt(ratio), 1e-7);
    EXPECT_NEAR(c.duration, duration, 1e-7 * duration);
    EXPECT_NEAR(c.peak_overlap, d_max, 1e-7 * d_max);
    EXPECT_NEAR(c.plastic_work, 0.5 * m * v * v * (1.0 - ratio), 1e-7 * 0.5 * m * v * v);
    EXPECT_EQ(c.dashpot_work, 0.0);
  }
}

// --- Tangential part: spring, Coulomb cap, sliding
// ---------------------------------------------------

// A contact of each normal law held at a fixed overlap, with its elastic normal force and normal
// stiffness in closed form.
struct FrictionCase {
  std::string name;
  ContactLaw law;
  double overlap;       // [m]
  double r_eff;         // [m]
  double normal_force;  // [N] elastic
  double k_normal;      // [N/m] the stiffness the tangential spring is a fraction of
};

ContactLaw with_friction(ContactLaw law, double mu, double ratio) {
  law.friction = mu;
  law.tangential_ratio = ratio;
  return law;
}

std::vector<FrictionCase> friction_cases() {
  const double e_star = 1e9, r = 0.04, d = 2e-4;
  return {
      {"Linear", with_friction(linear_law(1e6, 1.0), 0.4, 0.5), 1e-3, 0.05, 1e3, 1e6},
      {"Hertz", with_friction(hertz_law(e_star, 1.0), 0.6, 0.8), d, r,
       4.0 / 3.0 * e_star * std::sqrt(r) * std::pow(d, 1.5), 2.0 * e_star * std::sqrt(r * d)},
      // First loading to 1 mm: force k1 d, tangential spring a fraction of k2.
      {"Hysteretic", with_friction(hysteretic_law(2e6, 5e6), 0.3, 0.25), 1e-3, 0.05, 2e3, 5e6},
  };
}

class Friction : public ::testing::TestWithParam<FrictionCase> {
 protected:
  // One step at the case's overlap, sliding at `slide` [m/s], memory carried.
  ContactResult slide_step(ContactMemory& memory, const Vec3& slide, double dt) const {
    const FrictionCase& c = GetParam();
    return evaluate_contact(c.law, memory, c.overlap, kNormal, slide, 1.0, c.r_eff, dt);
  }
};

// Below the cap the tangential force is the spring's, -k_t (v_t dt), k_t = ratio k_n, and it stores
// |F_t|^2 / (2 k_t).
TEST_P(Friction, StickingIsASpringOfRatioTimesTheNormalStiffness) {
  const FrictionCase& c = GetParam();
  const double kt = c.law.tangential_ratio * c.k_normal;
  const double dt = 1e-5;
  const Vec3 slide(0.3, -0.4, 0.0);  // [m/s]: |F_t| = k_t 5e-6 m, far below the cap
  ContactMemory memory;
  const ContactResult r = slide_step(memory, slide, dt);
  const Vec3 ft = r.force - r.normal_force * kNormal;
  EXPECT_LT(ft.norm(), c.law.friction * c.normal_force);
  EXPECT_NEAR((ft + kt * dt * slide).norm(), 0.0, 1e-12 * kt * dt);
  EXPECT_NEAR(r.normal_force, c.normal_force, 1e-12 * c.normal_force);
  const double stored_normal = evaluate_fresh(c.law, c.overlap, 0.0, 1.0, c.r_eff, dt).stored;
  EXPECT_NEAR(r.stored - stored_normal, 0.5 * ft.squaredNorm() / kt,
              1e-9 * 0.5 * ft.squaredNorm() / kt);
  EXPECT_EQ(r.friction, 0.0);
}

// Sliding on and on, turning: |F_t| never exceeds mu F_n, and once the spring is saturated it is
// mu F_n against the slip.
TEST_P(Friction, TangentialForceIsCappedAtMuTimesTheNormalForce) {
  const FrictionCase& c = GetParam();
  const double cap = c.law.friction * c.normal_force;
  ContactMemory memory;
  for (int k = 0; k < 400; ++k) {
    const double angle = 0.01 * k;  // the slip direction turns slowly
    const Vec3 slide = 0.2 * Vec3(std::cos(angle), std::sin(angle), 0.0);  // [m/s]
    const ContactResult r = slide_step(memory, slide, 1e-2);
    const Vec3 ft = r.force - r.normal_force * kNormal;
    ASSERT_LE(ft.norm(), cap * (1.0 + 1e-12)) << k;
    EXPECT_NEAR(ft.dot(kNormal), 0.0, 1e-12 * cap);
    // 2 mm of slip per step: more than the spring of any case holds below the cap.
    EXPECT_NEAR(ft.norm(), cap, 1e-12 * cap) << k;
    EXPECT_GT(-ft.dot(slide), 0.0) << k;  // it resists the slip
  }
}

// Sliding a distance s from rest: the spring loads over s_stick = mu F_n / k_t, then the contact
// slides, dissipating mu F_n per metre; stored at the end (mu F_n)^2 / (2 k_t). The steps are
// exact fractions of s_stick, so the discrete sums are the closed forms to round-off.
TEST_P(Friction, SlidingDissipatesMuTimesNormalForceTimesSlip) {
  const FrictionCase& c = GetParam();
  const double kt = c.law.tangential_ratio * c.k_normal;
  const double cap = c.law.friction * c.normal_force;
  const double s_stick = cap / kt;  // [m]
  const int stick_steps = 50, steps = 400;
  const double dt = 1e-4;
  const double speed = s_stick / stick_steps / dt;  // [m/s]
  ContactMemory memory;
  double friction = 0.0;
  ContactResult r;
  for (int k = 0; k < steps; ++k) {
    r = slide_step(memory, Vec3(speed, 0.0, 0.0), dt);
    friction += r.friction;
  }
  const double slip = steps * speed * dt;
  EXPECT_NEAR(friction, cap * (slip - s_stick), 1e-9 * cap * slip);
  const double stored_normal = evaluate_fresh(c.law, c.overlap, 0.0, 1.0, c.r_eff, dt).stored;
  EXPECT_NEAR(r.stored - stored_normal, 0.5 * cap * cap / kt, 1e-9 * 0.5 * cap * cap / kt);
  // The work the tangential force took from the slip is what the spring holds plus the friction.
  EXPECT_NEAR(friction + 0.5 * cap * cap / kt, cap * slip - 0.5 * cap * s_stick, 1e-9 * cap * slip);
}

// The stored tangential force follows the tangent plane as the normal turns, its magnitude kept.
TEST_P(Friction, StoredTangentialForceTurnsWithTheNormal) {
  const FrictionCase& c = GetParam();
  const double cap = c.law.friction * c.normal_force;
  ContactMemory memory;
  memory.tangential_force = Vec3(0.5 * cap, 0.0, 0.0);
  memory.max_overlap = c.overlap;  // the hysteretic case: on the loading line
  memory.overlap = c.overlap;
  memory.elastic_normal_force = c.normal_force;
  const Vec3 turned(std::sin(0.3), 0.0, std::cos(0.3));
  const ContactResult r =
      evaluate_contact(c.law, memory, c.overlap, turned, Vec3::Zero(), 1.0, c.r_eff, 1e-5);
  const Vec3 ft = r.force - r.normal_force * turned;
  EXPECT_NEAR(ft.dot(turned), 0.0, 1e-12 * cap);
  EXPECT_NEAR(ft.norm(), 0.5 * cap, 1e-12 * cap);
  EXPECT_EQ(r.friction, 0.0);
}

INSTANTIATE_TEST_SUITE_P(ContactLaw, Friction, ::testing::ValuesIn(friction_cases()),
                         [](const ::testing::TestParamInfo<FrictionCase>& p) {
                           return p.param.name;
                         });

// The cap is mu times the elastic normal force: a dashpot pushing on a closing pair adds normal
// force but no friction.
TEST(ContactLaw, FrictionCapIgnoresTheDashpot) {
  const ContactLaw law = with_friction(linear_law(1e6, 0.3), 0.5, 0.5);
  const double overlap = 1e-3, approach = 2.0, m = 1.0;
  const ContactResult r =
      evaluate_fresh(law, overlap, approach, m, 0.05, 1e-3, Vec3(5.0, 0.0, 0.0));
  const Vec3 ft = r.force - r.normal_force * kNormal;
  EXPECT_GT(r.normal_force, 1e6 * overlap);  // the dashpot pushes
  EXPECT_NEAR(ft.norm(), 0.5 * 1e6 * overlap, 1e-12 * 1e6 * overlap);
}

}  // namespace
}  // namespace stemdem
