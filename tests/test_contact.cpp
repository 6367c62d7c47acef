// Contact detection and contact forces: closest points against brute force, the broad phase
// against all pairs, no tunnelling at 30 m/s, one contact per joint, and the two regimes of the
// drop-weight impact with its energy budget.
#include "physics/contact.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "physics/contact_geometry.hpp"
#include "physics/step.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"
#include "validation/cases.hpp"

#include "test_support.hpp"

namespace stemdem {
namespace {

TEST(ContactGeometry, ClosestPointsOfSegmentsMatchBruteForce) {
  std::mt19937 rng(static_cast<std::mt19937::result_type>(test::test_seed(7)));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto random_point = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  for (int k = 0; k < 200; ++k) {
    const Vec3 p1 = random_point(), q1 = random_point(), p2 = random_point();
    const Vec3 q2 = k % 5 == 0 ? Vec3(p2 + 0.7 * (q1 - p1)) : random_point();  // parallel too
    const SegmentPair st = closest_between_segments(p1, q1, p2, q2);
    const double found = ((p1 + st.s * (q1 - p1)) - (p2 + st.t * (q2 - p2))).norm();
    double best = 1e9;
    for (int i = 0; i <= 400; ++i)
      for (int j = 0; j <= 400; j += 4) {
        const double s = i / 400.0, t = j / 400.0;
        best = std::min(best, ((p1 + s * (q1 - p1)) - (p2 + t * (q2 - p2))).norm());
      }
    EXPECT_LE(found, best + 1e-12) << k;
    EXPECT_GE(found, best - 0.01) << k;  // the grid is 1/100 coarse in t
  }
}

// Free spheres raining on two crossed stems: the broad phase finds exactly the touching pairs
// that a check of all pairs finds.
TEST(ContactDetection, BroadPhaseFindsWhatAllPairsFind) {
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("a", 1.0, 0.08, 10), 1.0);
  StemSpec b = straight_stem("b", 1.0, 0.06, 7);
  b.start = Vec3(0.5, -0.5, 0.05);
  b.end = Vec3(0.5, 0.5, 0.05);
  spec.stems.push_back(b);
  std::mt19937 rng(static_cast<std::mt19937::result_type>(test::test_seed(3)));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 60; ++k) {
    BodySpec ball;
    ball.name = "ball" + std::to_string(k);
    ball.shape = BodyShapeSpec::Sphere;
    ball.material = "steel";
    ball.position = Vec3(u(rng), u(rng) - 0.5, 0.12 * u(rng) - 0.02);
    ball.radius = 0.02 + 0.03 * u(rng);
    ball.mass = 1.0;
    ball.motion = BodyMotionSpec::Free;
    spec.bodies.push_back(ball);
  }
  ContactLawSpec law;
  law.material_a = "steel";
  law.material_b = "wood";
  law.stiffness = 1e6;
  spec.contact_laws.push_back(law);
  ContactLawSpec balls = law;
  balls.material_b = "steel";
  spec.contact_laws.push_back(balls);
  const CompiledScenario sc = compile(spec);
  const Model& m = sc.model;
  const State& s = sc.initial_state;  // contacts of time 0 are computed
  std::set<std::pair<int, int>> found;
  for (const Contact& c : s.contacts.active) found.insert({int(c.a), int(c.b)});
  // All pairs: body spheres against each other and against every segment capsule (the two
  // stems are apart, intact, so segment pairs never touch).
  std::set<std::pair<int, int>> expected;
  const int first_body = m.bond_count() + m.node_count();
  for (int i = 0; i < m.body_count(); ++i) {
    const Vec3 ci = s.body_position[i];
    const double ri = m.bodies[i].radius;
    for (int j = i + 1; j < m.body_count(); ++j)
      if ((ci - s.body_position[j]).norm() < ri + m.bodies[j].radius)
        expected.insert({first_body + i, first_body + j});
    for (int bnd = 0; bnd < m.bond_count(); ++bnd) {
      const BondParams& bp = m.bonds[bnd];
      const double t = closest_on_segment(ci, s.position[bp.node_i], s.position[bp.node_j]);
      // The far end of a segment belongs to the next one at a live joint.
      const bool joint = t >= 1.0 && bnd + 1 < m.bond_count() && m.bonds[bnd + 1].node_i == bp.node_j;
      const Vec3 p = s.position[bp.node_i] + t * (s.position[bp.node_j] - s.position[bp.node_i]);
      if (!joint && (ci - p).norm() < ri + bp.radius) expected.insert({first_body + i, bnd});
    }
  }
  std::set<std::pair<int, int>> found_sorted;
  for (auto [a, bb] : found) found_sorted.insert({std::max(a, bb), std::min(a, bb)});
  std::set<std::pair<int, int>> expected_sorted;
  for (auto [a, bb] : expected) expected_sorted.insert({std::max(a, bb), std::min(a, bb)});
  EXPECT_FALSE(expected_sorted.empty());
  EXPECT_EQ(found_sorted, expected_sorted);
}

ScenarioSpec ball_at_stem(double speed) {
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("stem", 1.0, 0.08, 10), 0.01);
  for (int node : {0, 10})
    spec.supports.push_back(fixed_dofs("stem", node, {Dof::X, Dof::Y, Dof::Z, Dof::RX, Dof::RY, Dof::RZ}));
  BodySpec ball;
  ball.name = "block";
  ball.shape = BodyShapeSpec::Sphere;
  ball.material = "rock";
  ball.position = Vec3(0.5, 0.0, 0.2);
  ball.radius = 0.05;
  ball.mass = 10.0;
  ball.motion = BodyMotionSpec::Free;
  ball.velocity = Vec3(0.0, 0.0, -speed);
  spec.bodies.push_back(ball);
  ContactLawSpec law;
  law.material_a = "rock";
  law.material_b = "wood";
  law.stiffness = 5e7;
  spec.contact_laws.push_back(law);
  return spec;
}

TEST(ContactDetection, NoTunnellingAt30MetresPerSecond) {
  // A stem that cannot break: the block must be stopped and thrown back, never pass.
  ScenarioSpec spec = ball_at_stem(30.0);
  spec.materials[0].modulus_of_rupture = 5e9;
  spec.materials[0].elastic_limit = 3e9;
  spec.simulation.duration = 0.03;
  const CompiledScenario sc = compile(spec);
  State s = sc.initial_state;
  double peak = 0.0;
  while (s.step < sc.step_count) {
    step(sc.model, s);
    peak = std::max(peak, s.body_contact_force[0].norm());
  }
  EXPECT_GT(peak, 0.0);
  // It hit the stem and was thrown back (or stopped), never through: still above the stem axis.
  EXPECT_GT(s.body_position[0].z(), 0.0);
  EXPECT_GT(s.body_velocity[0].z(), 0.0);
}

TEST(ContactDetection, OneContactWhereTwoSegmentsMeet) {
  // A sphere resting on a node between two live segments touches the chain once.
  ScenarioSpec spec = ball_at_stem(0.0);
  spec.bodies[0].position = Vec3(0.5, 0.0, 0.04 + 0.05 - 1e-4);  // over node 5, overlap 0.1 mm
  const CompiledScenario sc = compile(spec);
  EXPECT_EQ(sc.initial_state.contacts.active.size(), 1u);
}

TEST(ContactDetection, IntactStemNeverTouchesItselfButBrokenPiecesDo) {
  // 20 segments of 5 cm, radius 4 cm: neighbouring capsules overlap along the axis, yet the
  // intact stem has no self-contact.
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("stem", 1.0, 0.08, 20), 0.001);
  ContactLawSpec law;
  law.material_a = law.material_b = "wood";
  law.stiffness = 1e6;
  spec.contact_laws.push_back(law);
  CompiledScenario sc = compile(spec);
  EXPECT_TRUE(sc.initial_state.contacts.active.empty());
  // Break bond 10: segments 9 and 11 are now different pieces, 5 cm apart with radii of 4 cm.
  State s = sc.initial_state;
  s.bonds[10].bending.broken = true;
  step(sc.model, s);
  bool pieces = false;
  for (const Contact& c : s.contacts.active)
    if ((c.a == 9 && c.b == 11) || (c.a == 11 && c.b == 9)) pieces = true;
  EXPECT_TRUE(pieces);
}

// The drop-weight example at two heights: the stem yields and the weight rebounds, or the stem
// breaks under it and the weight goes through. The budget closes within 1% of the input energy.
struct Regime {
  double drop_height;
  bool breaks;
};
class DropWeight : public ::testing::TestWithParam<Regime> {};

TEST_P(DropWeight, RegimeAndEnergyBudget) {
  const std::string path = test::example_path("drop_weight_impact.toml").string();
  ScenarioSpec spec = parse_scenario(test::read_text(path), path);
  for (BodySpec& b : spec.bodies)
    if (b.name == "impactor") b.drop_height = GetParam().drop_height;
  const CompiledScenario sc = compile(spec);
  const RunResult r = run(sc);
  const State& s = r.final_state;
  std::size_t impactor = 0;
  while (sc.model.bodies[impactor].name != "impactor") ++impactor;
  EXPECT_EQ(!s.failures.empty(), GetParam().breaks);
  bool yielded = false;
  for (const BondState& b : s.bonds) yielded = yielded || b.bending.yielded;
  EXPECT_TRUE(yielded);
  if (GetParam().breaks)
    EXPECT_LT(s.body_velocity[impactor].z(), 0.0) << "the weight goes on through";
  else
    EXPECT_GT(s.body_velocity[impactor].z(), 0.0) << "the weight rebounds";
  const double input = sc.initial_state.energy.kinetic_bodies + std::abs(s.energy.work_gravity);
  const double imbalance = s.energy.stored() + s.energy.dissipated() - s.initial_energy - s.energy.work_in();
  EXPECT_LT(std::abs(imbalance), 0.01 * input);
}

INSTANTIATE_TEST_SUITE_P(Regimes, DropWeight,
                         ::testing::Values(Regime{0.25, false}, Regime{1.0, true}),
                         [](const auto& param_info) { return param_info.param.breaks ? "breaks" : "rebounds"; });

}  // namespace
}  // namespace stemdem
