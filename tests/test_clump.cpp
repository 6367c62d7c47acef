// Clump mass properties against closed forms: a sphere (m = rho 4/3 pi r^3, I = 2/5 m r^2 E), two
// separate spheres (Steiner, worked by hand below), two overlapping equal spheres (the union's
// volume by the lens formula V = 2 (4/3 pi r^3) - pi (4r + d)(2r - d)^2 / 12, its moments by disc
// slices integrated with Simpson's rule: an independent method), a rotated pair (the long axis),
// and the presets (inside their envelope, touching it; the box's volume and moment ratios against
// the box's: I_x = m (b^2 + c^2) / 3, ...).
#include "physics/clump.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace stemdem {
namespace {

constexpr double kPi = std::numbers::pi;
// The integration's requirement: a sphere's tensor within 1e-3 (relative) of 2/5 m r^2.
constexpr double kIntegrationTolerance = 1e-3;

double sphere_volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }

void expect_rotation(const Mat3& axes) {
  EXPECT_NEAR((axes.transpose() * axes - Mat3::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(axes.determinant(), 1.0, 1e-12);
}

// The tensor rebuilt from the principal frame equals the tensor.
void expect_principal_frame(const ClumpMassProperties& p) {
  expect_rotation(p.principal_axes);
  const Mat3 rebuilt =
      p.principal_axes * p.principal_moments.asDiagonal() * p.principal_axes.transpose();
  EXPECT_NEAR((rebuilt - p.inertia).norm(), 0.0, 1e-12 * p.inertia.norm());
  EXPECT_LE(p.principal_moments[0], p.principal_moments[1]);
  EXPECT_LE(p.principal_moments[1], p.principal_moments[2]);
}

// Two overlapping spheres on one axis, centres x1, x2 and radii r1, r2: a solid of revolution
// whose section at x is the larger disc, radius^2 R2(x) = max(r1^2 - (x - x1)^2,
// r2^2 - (x - x2)^2, 0). The two parabolas cross once (their difference is linear in x), so the
// profile is one polynomial on each side of the crossing: composite Simpson on each side. At
// density 1: volume = int pi R2, centre = int pi R2 x / volume, axial moment = int pi R2^2 / 2
// (discs), transverse moment about the centre = int (pi R2^2 / 4 + pi R2 x^2) - volume centre^2.
struct SliceIntegrals {
  double volume = 0.0;      // [m^3]
  double centre = 0.0;      // [m] on the axis
  double axial = 0.0;       // [m^5]
  double transverse = 0.0;  // [m^5]
};

SliceIntegrals coaxial_by_slices(double x1, double r1, double x2, double r2, int intervals = 2000) {
  const double lo = std::min(x1 - r1, x2 - r2);
  const double hi = std::max(x1 + r1, x2 + r2);
  const double cross =
      x1 == x2 ? lo
               : std::clamp((r1 * r1 - r2 * r2 + x2 * x2 - x1 * x1) / (2.0 * (x2 - x1)), lo, hi);
  double volume = 0.0, first = 0.0, axial = 0.0, second = 0.0;
  for (const auto& [a, b] : {std::pair{lo, cross}, std::pair{cross, hi}}) {
    if (!(b > a)) continue;
    const double h = (b - a) / intervals;
    double v = 0.0, f = 0.0, ax = 0.0, sec = 0.0;
    for (int i = 0; i <= intervals; ++i) {
      const double x = a + i * h;
      const double rr =
          std::max({0.0, r1 * r1 - (x - x1) * (x - x1), r2 * r2 - (x - x2) * (x - x2)});
      const double w = (i == 0 || i == intervals) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
      v += w * kPi * rr;
      f += w * kPi * rr * x;
      ax += w * kPi * rr * rr / 2.0;
      sec += w * (kPi * rr * rr / 4.0 + kPi * rr * x * x);
    }
    volume += v * h / 3.0;
    first += f * h / 3.0;
    axial += ax * h / 3.0;
    second += sec * h / 3.0;
  }
  SliceIntegrals s;
  s.volume = volume;
  s.centre = first / volume;
  s.axial = axial;
  s.transverse = second - volume * s.centre * s.centre;
  return s;
}

// Two equal spheres of radius r, centres d apart, at -+d/2.
SliceIntegrals pair_by_slices(double r, double d) {
  return coaxial_by_slices(-0.5 * d, r, 0.5 * d, r);
}

// The union of two spheres d apart (|r1 - r2| < d < r1 + r2): the spheres less their lens,
// V_lens = pi (r1 + r2 - d)^2 (d^2 + 2 d (r1 + r2) - 3 (r1 - r2)^2) / (12 d).
double unequal_union_volume(double r1, double r2, double d) {
  const double lens = kPi * (r1 + r2 - d) * (r1 + r2 - d) *
                      (d * d + 2.0 * d * (r1 + r2) - 3.0 * (r1 - r2) * (r1 - r2)) / (12.0 * d);
  return sphere_volume(r1) + sphere_volume(r2) - lens;
}

double lens_union_volume(double r, double d) {
  return 2.0 * sphere_volume(r) - kPi * (4.0 * r + d) * (2.0 * r - d) * (2.0 * r - d) / 12.0;
}

TEST(ClumpSlices, TheTestHelperAgreesWithTheLensFormulaAndTheSphere) {
  // d = 0: one sphere, 2/5 m r^2 about any axis.
  const SliceIntegrals one = pair_by_slices(1.0, 0.0);
  EXPECT_NEAR(one.volume, sphere_volume(1.0), 1e-12);
  EXPECT_NEAR(one.axial, 0.4 * sphere_volume(1.0), 1e-12);
  EXPECT_NEAR(one.transverse, 0.4 * sphere_volume(1.0), 1e-12);
  for (double d : {0.3, 1.0, 1.7})
    EXPECT_NEAR(pair_by_slices(1.0, d).volume, lens_union_volume(1.0, d), 1e-12);
  for (double d : {0.4, 0.9, 1.4}) {
    const SliceIntegrals s = coaxial_by_slices(0.0, 1.0, d, 0.6);
    EXPECT_NEAR(s.volume, unequal_union_volume(1.0, 0.6, d), 1e-12);
    EXPECT_NEAR(unequal_union_volume(1.0, 1.0, d), lens_union_volume(1.0, d), 1e-12);
  }
}

TEST(Clump, ASingleSphereIsExact) {
  const double r = 0.3, rho = 2650.0;
  const Vec3 c(1.0, -2.0, 0.5);
  const ClumpMassProperties p = clump_mass_properties({{c, r}}, rho);
  const double m = rho * sphere_volume(r);
  EXPECT_TRUE(p.exact);
  EXPECT_EQ(p.voxels_per_axis, 0);
  EXPECT_NEAR(p.volume, sphere_volume(r), 1e-15);
  EXPECT_NEAR(p.mass, m, 1e-12 * m);
  EXPECT_NEAR((p.centre - c).norm(), 0.0, 1e-15);
  EXPECT_NEAR((p.inertia - 0.4 * m * r * r * Mat3::Identity()).norm(), 0.0, 1e-12 * m * r * r);
  EXPECT_NEAR((p.principal_moments - Vec3::Constant(0.4 * m * r * r)).norm(), 0.0,
              1e-12 * m * r * r);
  expect_principal_frame(p);
}

TEST(Clump, ASingleSphereByTheIntegrationIsWithinTheRequirement) {
  for (const auto& [c, r] :
       {std::pair{Vec3(0.1, -0.2, 0.3), 0.37}, std::pair{Vec3::Zero().eval(), 2.0}}) {
    const double rho = 1000.0;
    const ClumpMassProperties p = clump_mass_properties_integrated({{c, r}}, rho);
    const double m = rho * sphere_volume(r);
    const double moment = 0.4 * m * r * r;
    EXPECT_FALSE(p.exact);
    EXPECT_GE(p.voxels_per_axis, kClumpStartVoxels);
    EXPECT_LE(p.voxels_per_axis, kClumpMaxVoxels);
    EXPECT_NEAR(p.volume, sphere_volume(r), kIntegrationTolerance * sphere_volume(r));
    EXPECT_NEAR(p.mass, m, kIntegrationTolerance * m);
    EXPECT_NEAR((p.centre - c).norm(), 0.0, kIntegrationTolerance * r);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(p.inertia(i, j), i == j ? moment : 0.0, kIntegrationTolerance * moment)
            << i << j;
    expect_principal_frame(p);
  }
}

TEST(Clump, TwoSeparateSpheresByHand) {
  // r1 = 1 at the origin, r2 = 1/2 at (2, 1, 0): 5^0.5 apart > 3/2. m2 = m1 / 8, M = 9/8 m1,
  // centre (2, 1, 0) / 9; d1 = -(2, 1, 0) / 9, d2 = 8 (2, 1, 0) / 9;
  // sum m d d^T = m1 (1/81 + 1/8 64/81) (2, 1, 0)(2, 1, 0)^T = m1 / 9 (2, 1, 0)(2, 1, 0)^T;
  // own moments 2/5 (m1 + m2 / 4) = 33/80 m1.
  const double rho = 2000.0;
  const ClumpMassProperties p =
      clump_mass_properties({{Vec3::Zero(), 1.0}, {Vec3(2.0, 1.0, 0.0), 0.5}}, rho);
  const double m1 = rho * 4.0 / 3.0 * kPi;
  const double own = 33.0 / 80.0 * m1;
  Mat3 expected;
  expected << own + m1 / 9.0, -2.0 / 9.0 * m1, 0.0,  //
      -2.0 / 9.0 * m1, own + 4.0 / 9.0 * m1, 0.0,    //
      0.0, 0.0, own + 5.0 / 9.0 * m1;
  EXPECT_TRUE(p.exact);
  EXPECT_NEAR(p.volume, 9.0 / 8.0 * 4.0 / 3.0 * kPi, 1e-14);
  EXPECT_NEAR(p.mass, 9.0 / 8.0 * m1, 1e-12 * m1);
  EXPECT_NEAR((p.centre - Vec3(2.0 / 9.0, 1.0 / 9.0, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((p.inertia - expected).norm(), 0.0, 1e-12 * m1);
  expect_principal_frame(p);
  // The line of centres (2, 1, 0)/5^0.5 carries the smallest moment.
  EXPECT_NEAR(std::abs(p.principal_axes.col(0).dot(Vec3(2.0, 1.0, 0.0).normalized())), 1.0, 1e-12);
}

TEST(Clump, TouchingSpheresDoNotOverlap) {
  EXPECT_TRUE(clump_mass_properties({{Vec3::Zero(), 1.0}, {Vec3(2.0, 0.0, 0.0), 1.0}}, 1.0).exact);
  EXPECT_FALSE(
      clump_mass_properties({{Vec3::Zero(), 1.0}, {Vec3(1.999, 0.0, 0.0), 1.0}}, 1.0).exact);
}

TEST(Clump, TwoOverlappingEqualSpheresAgainstTheLensAndTheSlices) {
  const double r = 0.5, rho = 2500.0;
  for (double d : {0.25, 0.5, 0.8}) {
    const Vec3 mid(0.2, 0.1, -0.3);
    const ClumpMassProperties p = clump_mass_properties(
        {{mid - Vec3(0.5 * d, 0.0, 0.0), r}, {mid + Vec3(0.5 * d, 0.0, 0.0), r}}, rho);
    const double volume = lens_union_volume(r, d);
    const SliceIntegrals s = pair_by_slices(r, d);
    EXPECT_FALSE(p.exact);
    EXPECT_NEAR(p.volume, volume, kIntegrationTolerance * volume) << d;
    EXPECT_NEAR(p.mass, rho * volume, kIntegrationTolerance * rho * volume) << d;
    EXPECT_NEAR((p.centre - mid).norm(), 0.0, kIntegrationTolerance * r) << d;
    const Vec3 expected(rho * s.axial, rho * s.transverse, rho * s.transverse);
    EXPECT_NEAR(p.inertia(0, 0), expected[0], kIntegrationTolerance * expected[0]) << d;
    EXPECT_NEAR(p.inertia(1, 1), expected[1], kIntegrationTolerance * expected[1]) << d;
    EXPECT_NEAR(p.inertia(2, 2), expected[2], kIntegrationTolerance * expected[2]) << d;
    for (auto [i, j] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}})
      EXPECT_NEAR(p.inertia(i, j), 0.0, kIntegrationTolerance * expected[1]) << d << i << j;
    expect_principal_frame(p);
  }
}

TEST(Clump, TwoUnequalOverlappingSpheresAgainstTheSlices) {
  // Not symmetric about the bounding box's centre: the centre of mass is off it, and the tensor
  // is shifted to it. Lines of centres along y (the rows then run along y) and skew.
  const double r1 = 0.5, r2 = 0.3, d = 0.6, rho = 2650.0;
  const Vec3 p0(0.3, -0.7, 0.2);
  const SliceIntegrals s = coaxial_by_slices(0.0, r1, d, r2);
  const double volume = unequal_union_volume(r1, r2, d);
  for (const Vec3& e : {Vec3(0.0, 1.0, 0.0), Vec3(Vec3(-6.0, 2.0, 3.0) / 7.0)}) {
    const ClumpMassProperties p = clump_mass_properties({{p0, r1}, {p0 + d * e, r2}}, rho);
    EXPECT_FALSE(p.exact);
    EXPECT_NEAR(p.volume, volume, kIntegrationTolerance * volume);
    EXPECT_NEAR((p.centre - (p0 + s.centre * e)).norm(), 0.0, kIntegrationTolerance * r2);
    const Mat3 expected =
        rho * (s.axial * e * e.transpose() + s.transverse * (Mat3::Identity() - e * e.transpose()));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(p.inertia(i, j), expected(i, j), kIntegrationTolerance * expected.norm())
            << e.transpose() << " " << i << j;
    expect_principal_frame(p);
  }
}

TEST(Clump, ARotatedPairGivesItsLongAxis) {
  // Line of centres e = (2, 3, -6)/7: I = rho (I_axial e e^T + I_transverse (E - e e^T)).
  const Vec3 e = Vec3(2.0, 3.0, -6.0) / 7.0;
  const Vec3 mid(-0.4, 0.25, 1.1);
  const double rho = 1800.0;
  for (const auto& [r, d] : {std::pair{0.5, 0.6}, std::pair{0.4, 1.2}}) {
    const ClumpMassProperties p =
        clump_mass_properties({{mid - 0.5 * d * e, r}, {mid + 0.5 * d * e, r}}, rho);
    Mat3 expected;
    if (d < 2.0 * r) {
      const SliceIntegrals s = pair_by_slices(r, d);
      expected = rho * (s.axial * e * e.transpose() +
                        s.transverse * (Mat3::Identity() - e * e.transpose()));
      EXPECT_FALSE(p.exact);
      EXPECT_NEAR(p.volume, lens_union_volume(r, d), kIntegrationTolerance * p.volume);
    } else {
      const double m = rho * sphere_volume(r);
      // Each sphere 2/5 m r^2 about its centre, plus m (d/2)^2 across the line, twice.
      expected = 2.0 * (0.4 * m * r * r * Mat3::Identity() +
                        m * 0.25 * d * d * (Mat3::Identity() - e * e.transpose()));
      EXPECT_TRUE(p.exact);
    }
    const double scale = expected.norm();
    EXPECT_NEAR((p.inertia - expected).norm(), 0.0, kIntegrationTolerance * scale) << d;
    EXPECT_NEAR((p.centre - mid).norm(), 0.0, kIntegrationTolerance * r) << d;
    expect_principal_frame(p);
    // The smallest moment's axis is the line of centres, signed so that its largest component
    // (z) is positive: -e. Its angle error is about the tensor's error over the moments' gap.
    const double gap = (expected.trace() - 3.0 * (e.transpose() * expected * e).value()) / 2.0;
    const double angle = p.exact ? 1e-12 : kIntegrationTolerance * scale / gap;
    EXPECT_NEAR((p.principal_axes.col(0) + e).norm(), 0.0, angle) << d;
    EXPECT_NEAR(p.principal_moments[1], p.principal_moments[2], kIntegrationTolerance * scale);
  }
}

TEST(Clump, PrincipalAxesFollowTheSignConvention) {
  // A three-sphere clump with distinct moments in a skew frame: each axis's largest component is
  // positive, except possibly the third (reversed to keep det = +1).
  const std::vector<ClumpSphere> spheres = {
      {Vec3(0.0, 0.0, 0.0), 0.5}, {Vec3(0.6, 0.3, -0.2), 0.4}, {Vec3(-0.2, 0.5, 0.4), 0.3}};
  const ClumpMassProperties p = clump_mass_properties(spheres, 1000.0);
  expect_principal_frame(p);
  for (int col = 0; col < 2; ++col) {
    Eigen::Index largest = 0;
    p.principal_axes.col(col).cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(p.principal_axes(largest, col), 0.0) << col;
  }
  // The principal frame diagonalises the tensor.
  const Mat3 diagonal = p.principal_axes.transpose() * p.inertia * p.principal_axes;
  EXPECT_NEAR((diagonal - Mat3(p.principal_moments.asDiagonal())).norm(), 0.0,
              1e-12 * p.inertia.norm());
}

TEST(Clump, TheSameInputGivesTheSameBits) {
  const std::vector<ClumpSphere> spheres =
      clump_preset(ClumpPreset::Elongated, Vec3(0.9, 0.5, 0.3));
  const ClumpMassProperties a = clump_mass_properties(spheres, 2650.0);
  const ClumpMassProperties b = clump_mass_properties(spheres, 2650.0);
  EXPECT_FALSE(a.exact);
  EXPECT_EQ(std::memcmp(&a.volume, &b.volume, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&a.mass, &b.mass, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.centre.data(), b.centre.data(), 3 * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.inertia.data(), b.inertia.data(), 9 * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.principal_moments.data(), b.principal_moments.data(), 3 * sizeof(double)),
            0);
  EXPECT_EQ(std::memcmp(a.principal_axes.data(), b.principal_axes.data(), 9 * sizeof(double)), 0);
  EXPECT_EQ(a.voxels_per_axis, b.voxels_per_axis);
}

// The bounding box of the spheres' union.
std::pair<Vec3, Vec3> bounds(const std::vector<ClumpSphere>& spheres) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const ClumpSphere& s : spheres) {
    lo = lo.cwiseMin(s.centre - Vec3::Constant(s.radius));
    hi = hi.cwiseMax(s.centre + Vec3::Constant(s.radius));
  }
  return {lo, hi};
}

TEST(ClumpPresets, TheBoxFillsTheBoxAndKeepsItsMomentOrder) {
  for (const Vec3& h : {Vec3(0.3, 0.2, 0.1), Vec3(0.5, 0.5, 0.5), Vec3(0.4, 0.25, 0.15)}) {
    const std::vector<ClumpSphere> spheres = clump_preset(ClumpPreset::Box, h);
    const auto [lo, hi] = bounds(spheres);
    EXPECT_NEAR((lo + h).norm(), 0.0, 1e-12);  // touches the faces, within the box
    EXPECT_NEAR((hi - h).norm(), 0.0, 1e-12);
    const ClumpMassProperties p = clump_mass_properties(spheres, 2650.0);
    const double box_volume = 8.0 * h.prod();
    EXPECT_LE(p.volume, box_volume);
    EXPECT_GT(p.volume, 0.85 * box_volume) << h.transpose();
    EXPECT_NEAR(p.centre.norm(), 0.0, 1e-9);
    // The box: I_x : I_y : I_z = (b^2 + c^2) : (a^2 + c^2) : (a^2 + b^2).
    Vec3 box(h.y() * h.y() + h.z() * h.z(), h.x() * h.x() + h.z() * h.z(),
             h.x() * h.x() + h.y() * h.y());
    std::sort(box.begin(), box.end());
    EXPECT_NEAR(p.principal_moments[0] / p.principal_moments[2], box[0] / box[2],
                0.05 * box[0] / box[2]);
    EXPECT_NEAR(p.principal_moments[1] / p.principal_moments[2], box[1] / box[2],
                0.05 * box[1] / box[2]);
    expect_principal_frame(p);
    if (h.x() > h.y() && h.y() > h.z()) {  // I_x < I_y < I_z: the axes are x, y, z
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(std::abs(p.principal_axes(k, k)), 1.0, 1e-9) << h.transpose() << k;
    }
  }
}

TEST(ClumpPresets, TheElongatedRowIsInsideTheEllipsoidAndTouchesItsEnds) {
  for (const Vec3& h : {Vec3(0.6, 0.3, 0.2), Vec3(2.0, 0.2, 0.2), Vec3(0.5, 0.5, 0.5)}) {
    const std::vector<ClumpSphere> spheres = clump_preset(ClumpPreset::Elongated, h);
    const auto [lo, hi] = bounds(spheres);
    EXPECT_NEAR(hi.x(), h.x(), 1e-12);
    EXPECT_NEAR(lo.x(), -h.x(), 1e-12);
    EXPECT_NEAR(hi.z(), h.z(), 1e-12);  // the middle sphere, radius c
    double largest_form = 0.0;          // x^2/a^2 + y^2/b^2 + z^2/c^2 over the spheres' surfaces
    const int directions = 400;         // a Fibonacci sphere of directions
    for (const ClumpSphere& s : spheres) {
      EXPECT_EQ(s.centre.y(), 0.0);
      EXPECT_EQ(s.centre.z(), 0.0);
      for (int i = 0; i < directions; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / directions;
        const double phi = i * kPi * (3.0 - std::sqrt(5.0));
        const Vec3 n(std::sqrt(1.0 - z * z) * std::cos(phi), std::sqrt(1.0 - z * z) * std::sin(phi),
                     z);
        const Vec3 x = s.centre + s.radius * n;
        largest_form = std::max(largest_form, x.cwiseQuotient(h).squaredNorm());
      }
    }
    EXPECT_LE(largest_form, 1.0 + 1e-12) << h.transpose();
    // A row along x, symmetric about x = 0, each sphere overlapping the next.
    for (std::size_t k = 0; k + 1 < spheres.size(); ++k) {
      EXPECT_LT(spheres[k].centre.x(), spheres[k + 1].centre.x());
      EXPECT_LT(spheres[k + 1].centre.x() - spheres[k].centre.x(),
                spheres[k].radius + spheres[k + 1].radius);
    }
    for (std::size_t k = 0; k < spheres.size(); ++k) {
      const ClumpSphere& mirror = spheres[spheres.size() - 1 - k];
      EXPECT_EQ(spheres[k].centre.x(), -mirror.centre.x());
      EXPECT_EQ(spheres[k].radius, mirror.radius);
    }
  }
  // a = b = c: the sphere itself.
  const std::vector<ClumpSphere> ball = clump_preset(ClumpPreset::Elongated, Vec3::Constant(0.5));
  ASSERT_EQ(ball.size(), 1u);
  EXPECT_EQ(ball[0].radius, 0.5);
}

TEST(ClumpPresets, ThePlatyLayerCoversItsRectangle) {
  const Vec3 h(0.6, 0.4, 0.1);
  const std::vector<ClumpSphere> spheres = clump_preset(ClumpPreset::Platy, h);
  const auto [lo, hi] = bounds(spheres);
  EXPECT_NEAR((lo + h).norm(), 0.0, 1e-12);
  EXPECT_NEAR((hi - h).norm(), 0.0, 1e-12);
  for (const ClumpSphere& s : spheres) {
    EXPECT_EQ(s.radius, h.z());
    EXPECT_EQ(s.centre.z(), 0.0);
  }
  // Every point of the mid-plane rectangle within c of a centre (in the union), sampled.
  for (int i = 0; i <= 60; ++i)
    for (int j = 0; j <= 40; ++j) {
      const Vec3 x(-h.x() + h.z() + (2.0 * (h.x() - h.z())) * i / 60.0,
                   -h.y() + h.z() + (2.0 * (h.y() - h.z())) * j / 40.0, 0.0);
      double nearest = std::numeric_limits<double>::infinity();
      for (const ClumpSphere& s : spheres) nearest = std::min(nearest, (x - s.centre).norm());
      EXPECT_LT(nearest, h.z()) << i << " " << j;
    }
  const ClumpMassProperties p = clump_mass_properties(spheres, 2650.0);
  EXPECT_LE(p.volume, 8.0 * h.prod());
  // Platy: the thin axis z carries the largest moment, x (the long side) the smallest.
  EXPECT_NEAR(std::abs(p.principal_axes(2, 2)), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(p.principal_axes(0, 0)), 1.0, 1e-9);
}

// Counted without building: a platy layer of half-sides (0.3, 0.2, 0.05) has its centres over
// [-0.25, 0.25] x [-0.15, 0.15] at most c = 0.05 apart: 10 + 1 by 6 + 1 of them.
TEST(ClumpPresets, TheSphereCountIsTheNumberBuilt) {
  EXPECT_EQ(clump_preset_sphere_count(ClumpPreset::Platy, Vec3(0.3, 0.2, 0.05)), 77.0);
  EXPECT_EQ(clump_preset(ClumpPreset::Platy, Vec3(0.3, 0.2, 0.05)).size(), 77u);
  for (const Vec3& h : {Vec3(0.9, 0.5, 0.3), Vec3(3.0, 0.6, 0.6), Vec3(0.5, 0.5, 0.5), Vec3(2.0, 0.5, 0.05)})
    EXPECT_EQ(clump_preset_sphere_count(ClumpPreset::Elongated, h),
              static_cast<double>(clump_preset(ClumpPreset::Elongated, h).size()));
  for (const Vec3& h : {Vec3(0.9, 0.5, 0.3), Vec3(3.0, 0.6, 0.6), Vec3(0.5, 0.5, 0.5)})
    EXPECT_EQ(clump_preset_sphere_count(ClumpPreset::Box, h),
              static_cast<double>(clump_preset(ClumpPreset::Box, h).size()));
}

// The count grows with the proportions: a row of 1e308 / 0.6 spheres (it used to loop forever)
// and a layer or a box of some 1e600 are refused at once.
TEST(ClumpPresets, ABlockOfTooManySpheresIsRefusedAtOnce) {
  EXPECT_GT(clump_preset_sphere_count(ClumpPreset::Elongated, Vec3(1e308, 0.6, 0.6)), kMaxPresetSpheres);
  EXPECT_THROW(clump_preset(ClumpPreset::Elongated, Vec3(1e308, 0.6, 0.6)), std::invalid_argument);
  EXPECT_THROW(clump_preset(ClumpPreset::Platy, Vec3(1e308, 1e308, 1e-300)), std::invalid_argument);
  EXPECT_THROW(clump_preset(ClumpPreset::Box, Vec3(1e308, 1e308, 1e-300)), std::invalid_argument);
  // 100 m by 0.5 m: an elongated row of about pi 100 / 0.5 spheres is still a block.
  EXPECT_NO_THROW(clump_preset(ClumpPreset::Elongated, Vec3(100.0, 0.5, 0.5)));
}

TEST(Clump, InvalidInputThrows) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(clump_mass_properties({}, 1000.0), std::invalid_argument);
  EXPECT_THROW(clump_mass_properties({{Vec3::Zero(), 0.0}}, 1000.0), std::invalid_argument);
  EXPECT_THROW(clump_mass_properties({{Vec3::Zero(), 1.0}, {Vec3::Ones(), -1.0}}, 1000.0),
               std::invalid_argument);
  EXPECT_THROW(clump_mass_properties({{Vec3::Zero(), nan}}, 1000.0), std::invalid_argument);
  EXPECT_THROW(clump_mass_properties({{Vec3(nan, 0.0, 0.0), 1.0}}, 1000.0), std::invalid_argument);
  EXPECT_THROW(clump_mass_properties({{Vec3::Zero(), 1.0}}, 0.0), std::invalid_argument);
  EXPECT_THROW(clump_mass_properties({{Vec3::Zero(), 1.0}}, -5.0), std::invalid_argument);
  EXPECT_THROW(clump_mass_properties_integrated({}, 1000.0), std::invalid_argument);
  for (ClumpPreset preset : {ClumpPreset::Elongated, ClumpPreset::Platy, ClumpPreset::Box}) {
    EXPECT_THROW(clump_preset(preset, Vec3(1.0, 0.5, 0.0)), std::invalid_argument);
    EXPECT_THROW(clump_preset(preset, Vec3(-1.0, 0.5, 0.2)), std::invalid_argument);
    EXPECT_THROW(clump_preset(preset, Vec3(1.0, nan, 0.2)), std::invalid_argument);
  }
  EXPECT_THROW(clump_preset(ClumpPreset::Elongated, Vec3(0.5, 1.0, 0.2)), std::invalid_argument);
  EXPECT_THROW(clump_preset(ClumpPreset::Elongated, Vec3(1.0, 0.2, 0.5)), std::invalid_argument);
  EXPECT_THROW(clump_preset(ClumpPreset::Platy, Vec3(1.0, 0.2, 0.5)), std::invalid_argument);
  EXPECT_NO_THROW(clump_preset(ClumpPreset::Box, Vec3(0.2, 1.0, 0.5)));
  // A half-side a hair over c: two spheres, no division by a zero spacing.
  for (const ClumpSphere& s : clump_preset(ClumpPreset::Platy, Vec3(0.1 + 1e-15, 0.1, 0.1)))
    EXPECT_TRUE(s.centre.allFinite());
}

}  // namespace
}  // namespace stemdem
