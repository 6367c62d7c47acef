// Stem discretisation: lumped masses and inertias, bond stiffnesses, node frames.
#include "physics/model.hpp"

#include <gtest/gtest.h>

#include "physics_fixtures.hpp"

#include <cmath>
#include <numbers>

namespace stemdem {
namespace {

constexpr double kPi = std::numbers::pi;

using test::wood;

TEST(Model, StraightStemMassesInertiasAndStiffnesses) {
  Model m;
  StemGeometry g;
  g.end = Vec3(2.0, 0.0, 0.0);
  g.base_radius = g.top_radius = 0.05;
  g.segments = 8;
  append_stem(m, "s", g, wood());
  ASSERT_EQ(m.node_count(), 9);
  ASSERT_EQ(m.bond_count(), 8);
  const double l0 = 0.25, r = 0.05, area = kPi * r * r;
  const double segment_mass = 900.0 * area * l0;
  double total = 0.0;
  for (double mass : m.node_mass) total += mass;
  EXPECT_NEAR(total, 900.0 * area * 2.0, 1e-12);
  EXPECT_NEAR(m.node_mass[0], 0.5 * segment_mass, 1e-12);
  EXPECT_NEAR(m.node_mass[4], segment_mass, 1e-12);
  // Half a cylinder about its end: axial m r^2/2, transverse m (r^2/4 + (l0/2)^2/3).
  EXPECT_NEAR(m.node_inertia_axial[0], 0.5 * segment_mass * r * r / 2.0, 1e-15);
  EXPECT_NEAR(m.node_inertia_transverse[0],
              0.5 * segment_mass * (r * r / 4.0 + (l0 / 2.0) * (l0 / 2.0) / 3.0), 1e-15);
  const BondParams& b = m.bonds[3];
  const double inertia = kPi * std::pow(r, 4) / 4.0;
  EXPECT_NEAR(b.k_normal, 12e9 * area / l0, 1e-3);
  EXPECT_NEAR(b.k_shear, 0.89 * 0.75e9 * area / l0, 1e-3);
  EXPECT_NEAR(b.k_twist, 0.75e9 * 2.0 * inertia / l0, 1e-6);
  EXPECT_NEAR(b.bending.k_elast, 12e9 * inertia / l0, 1e-6);
  EXPECT_NEAR(b.bending.k_nl, 0.2 * b.bending.k_elast, 1e-6);
  EXPECT_NEAR(b.bending.k_unld, 1.2 * b.bending.k_elast, 1e-6);
  EXPECT_NEAR(b.bending.m_elast, 30e6 * inertia / r, 1e-9);
  EXPECT_NEAR(b.bending.m_rupt, 50e6 * inertia / r, 1e-9);
  EXPECT_NEAR((m.node_initial_position[4] - Vec3(1.0, 0.0, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_FALSE(m.has_bond_damping);
}

TEST(Model, TaperedStemRadiiAndMass) {
  Model m;
  StemGeometry g;
  g.end = Vec3(0.0, 3.0, 0.0);
  g.base_radius = 0.06;
  g.top_radius = 0.03;
  g.segments = 3;
  append_stem(m, "s", g, wood());
  EXPECT_NEAR(m.node_radius[0], 0.06, 1e-15);
  EXPECT_NEAR(m.node_radius[1], 0.05, 1e-15);
  EXPECT_NEAR(m.node_radius[3], 0.03, 1e-15);
  // Segment k has the mean radius of its nodes.
  EXPECT_NEAR(m.bonds[0].radius, 0.055, 1e-15);
  double total = 0.0;
  for (double mass : m.node_mass) total += mass;
  const double expected = 900.0 * kPi * (0.055 * 0.055 + 0.045 * 0.045 + 0.035 * 0.035) * 1.0;
  EXPECT_NEAR(total, expected, 1e-12 * expected);
}

TEST(Model, NodeFramesFollowTheAxisWithZUp) {
  const Quat q = frame_along(Vec3(1.0, 1.0, 0.0));
  EXPECT_NEAR((q * Vec3::UnitX() - Vec3(1.0, 1.0, 0.0).normalized()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((q * Vec3::UnitZ() - Vec3::UnitZ()).norm(), 0.0, 1e-15);
  // A vertical stem still gets a proper frame.
  const Quat v = frame_along(Vec3(0.0, 0.0, 2.0));
  EXPECT_NEAR((v * Vec3::UnitX() - Vec3::UnitZ()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(v.norm(), 1.0, 1e-15);
}

TEST(Model, ViscousCoefficientsAreFractionsOfCritical) {
  StemMaterial mat = wood();
  mat.damping_normal = 0.1;
  mat.damping_bending = 0.05;
  Model m;
  StemGeometry g;
  g.end = Vec3(1.0, 0.0, 0.0);
  g.base_radius = g.top_radius = 0.04;
  g.segments = 4;
  append_stem(m, "s", g, mat);
  const BondParams& b = m.bonds[1];  // between two interior nodes of equal mass
  const double m_red = 0.5 * m.node_mass[1];
  const double i_red = 0.5 * m.node_inertia_transverse[1];
  EXPECT_NEAR(b.c_normal, 2.0 * 0.1 * std::sqrt(b.k_normal * m_red), 1e-9 * b.c_normal);
  EXPECT_NEAR(b.c_bending, 2.0 * 0.05 * std::sqrt(b.bending.k_elast * i_red), 1e-9 * b.c_bending);
  EXPECT_EQ(b.c_shear, 0.0);
  EXPECT_TRUE(m.has_bond_damping);
}

}  // namespace
}  // namespace stemdem
