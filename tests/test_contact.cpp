// Contact detection and contact forces: closest points against brute force, the broad phase
// against all pairs, no tunnelling at 30 m/s, one contact per joint, on a tapered stem and on a
// bumpy terrain a stored energy that changes by minus the work of the force, and the two
// regimes of the drop-weight impact with its energy budget. Rocks (models of rigid bodies built by hand): a
// sphere on a height-grid terrain against a plane, in a valley (two patches) and over a ridge
// (an edge contact), friction carried across triangle edges with a balanced ledger, the spheres
// of a clump that never touch each other, a clump at rest on two contacts, and rolling
// resistance against its cap and its stopping distance 0.7 v^2 / (mu_r g).
#include "physics/contact.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "physics/contact_geometry.hpp"
#include "physics/step.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/sanity.hpp"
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
    // compile() refuses a body deeper in a stem than half the smaller radius (scenario/
    // sanity.hpp): such a ball is drawn again; shallow overlaps remain, for the broad phase.
    auto deep = [&](const Vec3& c, double r) {
      for (const auto& [p, q, rs] : {std::tuple{Vec3(0.0, 0.0, 0.0), Vec3(1.0, 0.0, 0.0), 0.04},
                                     std::tuple{Vec3(0.5, -0.5, 0.05), Vec3(0.5, 0.5, 0.05), 0.03}}) {
        const Vec3 x = p + closest_on_segment(c, p, q) * (q - p);
        if (r + rs - (c - x).norm() > kDeepOverlapFraction * std::min(r, rs)) return true;
      }
      return false;
    };
    while (deep(ball.position, *ball.radius)) {
      ball.position = Vec3(u(rng), u(rng) - 0.5, 0.12 * u(rng) - 0.02);
      ball.radius = 0.02 + 0.03 * u(rng);
    }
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
  // stems are apart, intact, so segment pairs never touch). A sphere touches each stem once, at
  // its deepest segment (the first of equally deep ones).
  std::set<std::pair<int, int>> expected;
  const int first_body = m.bond_count() + m.node_count();
  for (int i = 0; i < m.body_count(); ++i) {
    const Vec3 ci = s.body_position[i];
    const double ri = m.bodies[i].radius;
    for (int j = i + 1; j < m.body_count(); ++j)
      if ((ci - s.body_position[j]).norm() < ri + m.bodies[j].radius)
        expected.insert({first_body + i, first_body + j});
    for (const StemInfo& stem : m.stems) {
      int deepest = -1;
      double deepest_overlap = 0.0;
      for (int bnd = stem.first_bond; bnd < stem.first_bond + stem.bond_count; ++bnd) {
        const BondParams& bp = m.bonds[bnd];
        const double t = closest_on_segment(ci, s.position[bp.node_i], s.position[bp.node_j]);
        // The far end of a segment belongs to the next one at a live joint.
        const bool joint = t >= 1.0 && bnd + 1 < stem.first_bond + stem.bond_count;
        const Vec3 p = s.position[bp.node_i] + t * (s.position[bp.node_j] - s.position[bp.node_i]);
        const double overlap = ri + bp.radius - (ci - p).norm();
        if (!joint && overlap > 0.0 && (deepest < 0 || overlap > deepest_overlap)) {
          deepest = bnd;
          deepest_overlap = overlap;
        }
      }
      if (deepest >= 0) expected.insert({first_body + i, deepest});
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

// A block pressed onto a tapered stem (the radius steps at every joint) and moved along it across
// a joint: the contact force is the gradient of the energy the contact stores, so the stored
// energy changes by minus the work of the force (trapezoidal, 0.1 mm steps), or energy appears
// that no force put in. The thicker segment's touch must not be dropped at the joint it ends at
// (the thinner one's capsule does not reach as far), to come back with a finite overlap.
TEST(ContactDetection, StoredEnergyOnATaperedStemChangesByTheWorkOfTheContactForce) {
  ScenarioSpec spec = ball_at_stem(0.0);
  spec.stems[0].diameter.reset();
  spec.stems[0].base_diameter = 0.10;  // [m]: segment radii 49, 47, ... mm, a 2 mm step at each joint
  spec.stems[0].top_diameter = 0.06;
  spec.simulation.gravity = Vec3::Zero();
  const double dx = 1e-4;  // [m]
  double worst = 0.0, largest_stored = 0.0, worst_at = 0.0;
  double previous_stored = -1.0, previous_x = 0.0;
  Vec3 previous_force = Vec3::Zero();
  // Over the joint at x = 0.4 m (nodes every 0.1 m): the block sits 0.5 mm into the thicker
  // segment's capsule there, 1.5 mm clear of the thinner one's.
  for (double x = 0.37; x < 0.43; x += dx) {
    spec.bodies[0].position = Vec3(x, 0.0, 0.05 + 0.043 - 5e-4);  // segment 3: r = 43 mm
    const CompiledScenario sc = compile(spec);
    const State& s = sc.initial_state;
    const double stored = s.energy.contact_elastic;
    const Vec3 force = s.body_contact_force[0];
    largest_stored = std::max(largest_stored, stored);
    if (previous_stored >= 0.0) {
      const double work = 0.5 * (force + previous_force).x() * (x - previous_x);
      const double error = std::abs(stored - previous_stored + work);
      if (error > worst) {
        worst = error;
        worst_at = x;
      }
    }
    previous_stored = stored;
    previous_force = force;
    previous_x = x;
  }
  // 5e7 N/m at 0.5 mm stores 6.25 J; the trapezoidal rule over a smooth path errs by about
  // k dx^2 = 0.5 J at a kink, 1e-3 J elsewhere.
  ASSERT_GT(largest_stored, 1.0);
  EXPECT_LT(worst, 1.0) << "at x = " << worst_at << " m, largest stored " << largest_stored << " J";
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


// --- Rocks: terrain contacts, clumps, rolling resistance ------------------------------------
// Models of rigid bodies alone, built by hand: contact material 0 is the rock, 1 the ground, and
// one law between them (none between rocks unless a test adds it).

constexpr double kG = 9.81;  // [m/s^2]
constexpr double kPi = std::numbers::pi;

Model rock_model(const ContactLaw& law, double dt) {
  Model m;
  m.contact_materials = {"rock", "ground"};
  m.contact_laws = {law};
  m.contact_law_of_pair = {-1, 0, 0, -1};
  m.time_step = dt;
  m.gravity = Vec3(0.0, 0.0, -kG);
  return m;
}

ContactLaw linear_law(double stiffness, double restitution, double friction) {
  ContactLaw law;
  law.normal = NormalLaw::Linear;
  law.stiffness = stiffness;
  law.restitution = restitution;
  law.friction = friction;
  law.tangential_ratio = 0.5;
  return law;
}

// A free sphere of the rock material [m, kg]; its index.
int add_sphere(Model& m, const Vec3& centre, double radius, double mass) {
  BodyParams b;
  b.name = "rock";
  b.shape = BodyShape::Sphere;
  b.radius = radius;
  b.mass = mass;
  b.inertia = Vec3::Constant(0.4 * mass * radius * radius);
  b.free = true;
  b.material = 0;
  return append_body(m, b, centre, Quat::Identity());
}

int add_plane(Model& m, const Vec3& point, const Vec3& normal) {
  BodyParams b;
  b.name = "plane";
  b.shape = BodyShape::Plane;
  b.axis = normal.normalized();
  b.material = 1;
  return append_body(m, b, point, Quat::Identity());
}

// A terrain of columns x rows vertices `spacing` apart from (x0, y0), heights z(x, y) [m].
int add_terrain(Model& m, int columns, int rows, double spacing, double x0, double y0,
                const std::function<double(double, double)>& z) {
  HeightGrid g;
  g.columns = columns;
  g.rows = rows;
  g.spacing = spacing;
  g.x0 = x0;
  g.y0 = y0;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < columns; ++i) g.height.push_back(z(x0 + i * spacing, y0 + j * spacing));
  BodyParams b;
  b.name = "ground";
  b.shape = BodyShape::Terrain;
  b.terrain = static_cast<std::int32_t>(m.terrains.size());
  b.material = 1;
  m.terrains.push_back(std::move(g));
  return append_body(m, b, Vec3::Zero(), Quat::Identity());
}

// The state at time 0 with the bodies' velocities set, ready to step.
State started(const Model& m, const std::vector<std::pair<Vec3, Vec3>>& body_velocities = {}) {
  State s = make_initial_state(m);
  for (std::size_t k = 0; k < body_velocities.size(); ++k) {
    s.body_velocity[k] = body_velocities[k].first;
    s.body_angular_velocity[k] = body_velocities[k].second;
  }
  initialize_dynamics(m, s);
  return s;
}

double normal_force(const Contact& c) { return c.force.dot(c.normal); }
std::int32_t triangle_of(const Contact& c) { return static_cast<std::int32_t>(c.key & 0x7fffffffu); }

// A sphere rolling without slip on a flat grid, at the overlap of its weight and without vertical
// speed, across cell edges and diagonals: the same normal force m g as on a plane at every step,
// and one contact.
TEST(TerrainContact, RollingOnAFlatGridFeelsWhatAPlaneGives) {
  const double r = 0.1, mass = 1.0, k = 1e5, dt = 1e-4;
  const double overlap = mass * kG / k;
  const Vec3 centre(-0.33, -0.21, r - overlap);
  const Vec3 v = 1.0 * Vec3(std::cos(0.54), std::sin(0.54), 0.0);  // [m/s]
  // Rolling at the contact point, midway in the overlap: v + w x (-(r - overlap/2) z) = 0.
  const double arm = r - 0.5 * overlap;
  const Vec3 w(-v.y() / arm, v.x() / arm, 0.0);
  Model on_grid = rock_model(linear_law(k, 1.0, 0.5), dt);
  add_sphere(on_grid, centre, r, mass);
  add_terrain(on_grid, 41, 41, 0.05, -1.0, -1.0, [](double, double) { return 0.0; });
  Model on_plane = rock_model(linear_law(k, 1.0, 0.5), dt);
  add_sphere(on_plane, centre, r, mass);
  add_plane(on_plane, Vec3::Zero(), Vec3::UnitZ());
  State a = started(on_grid, {{v, w}}), b = started(on_plane, {{v, w}});
  std::set<std::int32_t> triangles;
  for (int n = 0; n < 3000; ++n) {  // 0.3 s, 0.3 m: 5 cells along x, 3 along y
    step(on_grid, a);
    step(on_plane, b);
    ASSERT_EQ(a.contacts.active.size(), 1u) << "step " << n;
    ASSERT_EQ(b.contacts.active.size(), 1u) << "step " << n;
    const Contact& c = a.contacts.active[0];
    triangles.insert(triangle_of(c));
    EXPECT_NEAR(normal_force(c), mass * kG, 1e-9 * mass * kG) << "step " << n;
    EXPECT_NEAR(normal_force(c), normal_force(b.contacts.active[0]), 1e-9 * mass * kG) << n;
    EXPECT_NEAR(c.normal.z(), 1.0, 1e-12) << n;
    EXPECT_LT((a.body_position[0] - b.body_position[0]).norm(), 1e-12) << n;
  }
  // From (-0.33, -0.21) to (-0.073, -0.056) it crosses 5 grid lines x = const, 3 lines y = const
  // and 2 diagonals x - y = const: 11 triangles.
  EXPECT_EQ(triangles.size(), 11u) << "the roll crosses cell edges and diagonals";
  EXPECT_NEAR(a.body_position[0].x() - centre.x(), 0.3 * v.x(), 1e-6);  // it rolled on, unslowed
}

// A V-shaped valley of two faces at +-30 deg: a sphere settles at its bottom on two contacts, one
// per face, each pushing m g / (2 cos 30) along its normal.
TEST(TerrainContact, ASphereRestsInAValleyOnOneContactPerFace) {
  const double r = 0.1, mass = 1.0, k = 1e5, dt = 1e-4;
  const double slope = std::tan(kPi / 6.0), cos30 = std::cos(kPi / 6.0), sin30 = 0.5;
  Model m = rock_model(linear_law(k, 0.5, 0.0), dt);
  add_sphere(m, Vec3::Zero(), r, mass);
  add_terrain(m, 17, 17, 0.05, -0.4, -0.4, [&](double x, double) { return slope * std::abs(x); });
  const double force = mass * kG / (2.0 * cos30);  // [N] on each face
  const double z_rest = (r - force / k) / cos30;   // the centre, r - overlap from each face
  State s = make_initial_state(m);
  s.body_position[0] = Vec3(0.002, 0.013, z_rest + 0.003);  // 1.6 mm above the nearer face
  initialize_dynamics(m, s);
  for (int n = 0; n < 6000; ++n) step(m, s);  // 0.6 s: the side mode decays 10x in 0.05 s
  ASSERT_EQ(s.contacts.active.size(), 2u);
  const Vec3 left(sin30, 0.0, cos30), right(-sin30, 0.0, cos30);  // the faces' normals
  const Contact& c0 = s.contacts.active[0];
  const Contact& c1 = s.contacts.active[1];
  EXPECT_NEAR(std::max(c0.normal.dot(left), c1.normal.dot(left)), 1.0, 1e-12);
  EXPECT_NEAR(std::max(c0.normal.dot(right), c1.normal.dot(right)), 1.0, 1e-12);
  EXPECT_NEAR(normal_force(c0), force, 1e-6 * force);
  EXPECT_NEAR(normal_force(c1), force, 1e-6 * force);
  EXPECT_NEAR(s.body_position[0].x(), 0.0, 1e-7);
  EXPECT_NEAR(s.body_position[0].z(), z_rest, 1e-9);
  EXPECT_LT(s.body_velocity[0].norm(), 1e-5);
  EXPECT_LT((s.body_contact_force[0] - Vec3(0.0, 0.0, mass * kG)).norm(), 1e-6 * mass * kG);
}

// On a convex ridge the faces are out of reach of the centre's projection: one edge contact, with
// the vertical normal from the ridge line to the centre.
TEST(TerrainContact, ASphereOverARidgeHasOneVerticalEdgeContact) {
  const double r = 0.1, overlap = 1e-4;
  const double slope = std::tan(kPi / 6.0);
  Model m = rock_model(linear_law(1e5, 1.0, 0.0), 1e-4);
  add_sphere(m, Vec3(0.0, 0.013, r - overlap), r, 1.0);  // y between vertex rows
  add_terrain(m, 17, 17, 0.05, -0.4, -0.4, [&](double x, double) { return -slope * std::abs(x); });
  const State s = started(m);
  ASSERT_EQ(s.contacts.active.size(), 1u);
  const Contact& c = s.contacts.active[0];
  EXPECT_LT((c.normal - Vec3::UnitZ()).norm(), 1e-12);
  EXPECT_NEAR(c.overlap, overlap, 1e-15);
  EXPECT_NEAR(normal_force(c), 1e5 * overlap, 1e-9);
  // Down one face, a face contact with that face's normal.
  Model side = rock_model(linear_law(1e5, 1.0, 0.0), 1e-4);
  add_sphere(side, Vec3(0.2, 0.013, -slope * 0.2 + (r - overlap) / std::cos(kPi / 6.0)), r, 1.0);
  add_terrain(side, 17, 17, 0.05, -0.4, -0.4, [&](double x, double) { return -slope * std::abs(x); });
  const State t = started(side);
  ASSERT_EQ(t.contacts.active.size(), 1u);
  EXPECT_LT((t.contacts.active[0].normal - Vec3(0.5, 0.0, std::cos(kPi / 6.0))).norm(), 1e-12);
  EXPECT_NEAR(t.contacts.active[0].overlap, overlap, 1e-12);
}

// A sphere thrown without spin slides on a flat grid until it rolls (after 2 v0 / (7 mu g)):
// meanwhile friction holds it at mu F_n at every step, across the triangles' edges too, where a
// spring started afresh would need ~12 steps to build up again; and the energy ledger balances
// through every crossing (the spring handed on is not also counted as dissipated).
TEST(TerrainContact, FrictionCarriesOnAcrossTriangleEdges) {
  const double r = 0.02, mass = 0.1, k = 1e4, mu = 0.3, dt = 1e-5, v0 = 0.5;
  const double overlap = mass * kG / k;
  Model m = rock_model(linear_law(k, 1.0, mu), dt);
  add_sphere(m, Vec3(-0.011, -0.007, r - overlap), r, mass);
  add_terrain(m, 51, 51, 0.004, -0.1, -0.1, [](double, double) { return 0.0; });
  State s = started(m, {{v0 * Vec3(std::cos(0.3), std::sin(0.3), 0.0), Vec3::Zero()}});
  const double sliding = 2.0 * v0 / (7.0 * mu * kG);  // [s]
  std::set<std::int32_t> triangles;
  double worst_error = 0.0, worst_jump = 0.0, previous_error = energy_balance_error(s);
  int crossings = 0;
  std::int32_t last = -1;
  while (s.time < 0.9 * sliding) {
    step(m, s);
    ASSERT_EQ(s.contacts.active.size(), 1u) << s.step;
    const Contact& c = s.contacts.active[0];
    const double error = energy_balance_error(s);
    worst_error = std::max(worst_error, error);
    if (last >= 0 && triangle_of(c) != last) {
      ++crossings;
      worst_jump = std::max(worst_jump, std::abs(error - previous_error));
    }
    last = triangle_of(c);
    previous_error = error;
    if (s.time < 1e-3) continue;  // the spring of the new contact builds up first
    triangles.insert(triangle_of(c));
    const Vec3 tangential = c.force - normal_force(c) * c.normal;
    EXPECT_NEAR(tangential.norm(), mu * normal_force(c), 1e-9 * mu * mass * kG) << "step " << s.step;
  }
  EXPECT_GE(crossings, 6);
  EXPECT_GE(triangles.size(), 6u);
  // A crossing that counted the old contact's springs (5.7e-5 J) as friction would add 4.5e-3 of
  // the initial energy (0.0125 J) to the error each time.
  EXPECT_LT(worst_jump, 1e-6) << crossings << " crossings";
  EXPECT_LT(worst_error, 1e-5);
}

// The terrain's contact force on a sphere held still is the gradient of the energy its springs
// store: along any path, the stored energy changes by minus the work of the contact force
// (trapezoidal over steps of 0.2 mm), or energy appears or vanishes that no force put in. A
// bumpy 35 degree slope of 1 m cells whose faces meet at less than 15 degrees (one patch, as on
// examples/rockfall/terrain.asc), swept by a sphere of a log node's radius below the surface,
// across edges, diagonals and vertices.
TEST(TerrainContact, StoredEnergyChangesByTheWorkOfTheContactForce) {
  const double r = 0.2, k = 1e6, dx = 2e-4;
  const double slope = std::tan(35.0 * kPi / 180.0);
  const auto z = [&](double x, double y) {
    return -slope * x + 0.05 * std::sin(1.7 * x + 0.9 * y) + 0.03 * std::cos(2.3 * y - 1.1 * x) +
           0.02 * std::sin(3.1 * x * y / 4.0);
  };
  double worst = 0.0, largest_stored = 0.0;
  Vec3 worst_at = Vec3::Zero();
  for (const double y : {2.3, 3.55, 4.1, 5.72, 6.0}) {
    double previous_stored = -1.0;
    Vec3 previous_force = Vec3::Zero(), previous_centre = Vec3::Zero();
    for (double x = 2.0; x < 6.0; x += dx) {
      Model m = rock_model(linear_law(k, 1.0, 0.0), 1e-4);
      m.gravity = Vec3::Zero();
      const Vec3 centre(x, y + 0.3 * (x - 2.0), z(x, y + 0.3 * (x - 2.0)) + r / std::cos(35.0 * kPi / 180.0) - 0.01);
      add_sphere(m, centre, r, 100.0);
      add_terrain(m, 13, 13, 1.0, 0.0, 0.0, z);
      const State s = started(m);
      const double stored = s.energy.contact_elastic;
      const Vec3 force = s.body_contact_force[0];
      largest_stored = std::max(largest_stored, stored);
      if (previous_stored >= 0.0) {
        const double work = 0.5 * (force + previous_force).dot(centre - previous_centre);
        // Where the force turns within the step (a crease: the deepest face changes) the
        // trapezoidal rule errs by up to half the change of the force times the step; elsewhere
        // by about k dx^2. A jump of the stored energy of a contact of overlap d >> dx (0.5 k d^2,
        // with a force jump of k d) exceeds that by d / dx.
        const double allowed = 0.5 * (force - previous_force).norm() * dx + k * dx * dx;
        const double error = std::abs(stored - previous_stored + work) / allowed;
        if (error > worst) {
          worst = error;
          worst_at = centre;
        }
      }
      previous_stored = stored;
      previous_force = force;
      previous_centre = centre;
    }
  }
  ASSERT_GT(largest_stored, 0.0);
  EXPECT_LT(worst, 1.0) << "at " << worst_at.transpose() << ", largest stored " << largest_stored;
}

// A clump of two overlapping spheres beside a loose sphere, with a law between rocks: the loose
// sphere touches the clump, the clump's own spheres never touch each other.
TEST(ClumpContact, TheSpheresOfOneClumpNeverTouchEachOther) {
  Model m = rock_model(linear_law(1e5, 1.0, 0.3), 1e-4);
  m.contact_law_of_pair = {0, 0, 0, -1};  // rock-rock too
  m.gravity = Vec3::Zero();
  BodyParams clump;
  clump.name = "clump";
  clump.shape = BodyShape::Clump;
  clump.free = true;
  clump.mass = 2.0;
  clump.inertia = Vec3(0.004, 0.01, 0.01);
  clump.radius = 0.13;
  clump.material = 0;
  // Centres 0.1 m apart, radii 0.08 m: 6 cm of overlap.
  append_body(m, clump, Vec3::Zero(), Quat::Identity(),
              {{Vec3(-0.05, 0.0, 0.0), 0.08}, {Vec3(0.05, 0.0, 0.0), 0.08}});
  add_sphere(m, Vec3(0.05, 0.0, 0.1599), 0.08, 1.0);  // 0.1 mm into the clump's second sphere
  State s = started(m, {{Vec3::Zero(), Vec3(0.0, 0.0, 5.0)}, {Vec3::Zero(), Vec3::Zero()}});
  const auto of_clump = [&](ColliderId id) {
    const ColliderRef ref = collider_ref(m, id);
    return ref.kind == ColliderKind::Body && ref.index == 0;
  };
  for (int n = 0; n < 10; ++n) {  // the clump turns under the sphere, its spheres stay apart
    ASSERT_EQ(s.contacts.active.size(), 1u) << n;
    const Contact& c = s.contacts.active[0];
    EXPECT_NE(of_clump(c.a), of_clump(c.b)) << "clump and sphere, step " << n;
    step(m, s);
  }
  // Alone, the clump touches nothing.
  Model alone = rock_model(linear_law(1e5, 1.0, 0.3), 1e-4);
  alone.contact_law_of_pair = {0, 0, 0, -1};
  append_body(alone, clump, Vec3::Zero(), Quat::Identity(),
              {{Vec3(-0.05, 0.0, 0.0), 0.08}, {Vec3(0.05, 0.0, 0.0), 0.08}});
  State t = started(alone, {{Vec3::Zero(), Vec3(0.0, 0.0, 5.0)}});
  for (int n = 0; n < 10; ++n) {
    EXPECT_TRUE(t.contacts.active.empty()) << n;
    step(alone, t);
  }
}

// A dumbbell: two spheres of radius r and mass m at +-d along the body x; its principal moments
// (ascending) 2 (2/5 m r^2) about its axis and 2 (2/5 m r^2 + m d^2) across it.
int add_dumbbell(Model& m, const Vec3& centre, const Quat& orientation, double r, double d,
                 double sphere_mass) {
  BodyParams clump;
  clump.name = "dumbbell";
  clump.shape = BodyShape::Clump;
  clump.free = true;
  clump.mass = 2.0 * sphere_mass;
  const double own = 0.4 * sphere_mass * r * r;
  clump.inertia = Vec3(2.0 * own, 2.0 * (own + sphere_mass * d * d), 2.0 * (own + sphere_mass * d * d));
  clump.radius = d + r;
  clump.material = 0;
  return append_body(m, clump, centre, orientation, {{Vec3(-d, 0.0, 0.0), r}, {Vec3(d, 0.0, 0.0), r}});
}

// Dropped slightly tilted on a plane (without friction, whose undamped tangential springs would
// keep it swaying for long), the dumbbell settles level on two contacts, each carrying half its
// weight, with no net torque.
TEST(ClumpContact, AClumpSettlesOnTwoContactsWithoutTorque) {
  const double r = 0.05, d = 0.1, k = 1e5, weight = 2.0 * kG;
  Model m = rock_model(linear_law(k, 0.3, 0.0), 1e-4);
  // 0.02 rad about y: one sphere 2 mm below the other, its bottom 1 mm above the plane.
  add_dumbbell(m, Vec3(0.0, 0.0, r + 0.003), Quat(Eigen::AngleAxisd(0.02, Vec3::UnitY())), r, d, 1.0);
  add_plane(m, Vec3::Zero(), Vec3::UnitZ());
  State s = started(m);
  for (int n = 0; n < 3000; ++n) step(m, s);  // 0.3 s: the rocking decays 10x in ~0.03 s
  ASSERT_EQ(s.contacts.active.size(), 2u);
  for (const Contact& c : s.contacts.active) EXPECT_NEAR(normal_force(c), 0.5 * weight, 1e-9 * weight);
  EXPECT_LT(s.body_torque[0].norm(), 1e-9 * weight * d);
  EXPECT_LT(s.body_angular_velocity[0].norm(), 1e-9);
  EXPECT_LT(s.body_velocity[0].norm(), 1e-9);
  EXPECT_NEAR((s.body_orientation[0] * Vec3::UnitX()).z(), 0.0, 1e-9) << "level";
  EXPECT_NEAR(s.body_position[0].z(), r - 0.5 * weight / k, 1e-12);
}

// With friction, a dumbbell put level at rest on its two contacts stays there: no torque at any
// step.
TEST(ClumpContact, AClumpAtRestOnTwoContactsFeelsNoTorque) {
  const double r = 0.05, d = 0.1, k = 1e5, weight = 2.0 * kG;
  Model m = rock_model(linear_law(k, 0.3, 0.5), 1e-4);
  add_dumbbell(m, Vec3(0.3, -0.2, r - 0.5 * weight / k), Quat(Eigen::AngleAxisd(0.7, Vec3::UnitZ())),
               r, d, 1.0);
  add_plane(m, Vec3::Zero(), Vec3::UnitZ());
  State s = started(m);
  for (int n = 0; n < 1000; ++n) {
    step(m, s);
    ASSERT_EQ(s.contacts.active.size(), 2u) << n;
    EXPECT_LT(s.body_torque[0].norm(), 1e-9 * weight * d) << n;
    EXPECT_LT((s.body_contact_force[0] - Vec3(0.0, 0.0, weight)).norm(), 1e-9 * weight) << n;
  }
  EXPECT_LT(s.body_angular_velocity[0].norm(), 1e-9);
}

// A sphere rolling on level ground with rolling resistance mu_r: the rolling torque never exceeds
// mu_r R F_n and holds at that cap while it rolls, so that it stops after d = 0.7 v^2 / (mu_r g)
// (its kinetic energy 0.7 m v^2 spent at mu_r m g per metre) and rolls no further.
TEST(RollingResistance, ARollingSphereStopsAfterItsDistanceWithTheTorqueCapped) {
  const double r = 0.1, mass = 1.0, k = 1e5, mu_r = 0.1, v = 1.0, dt = 1e-4;
  ContactLaw law = linear_law(k, 0.5, 0.5);
  law.rolling_resistance = mu_r;
  Model m = rock_model(law, dt);
  const double overlap = mass * kG / k;
  add_sphere(m, Vec3(0.0, 0.0, r - overlap), r, mass);
  add_plane(m, Vec3::Zero(), Vec3::UnitZ());
  // Rolling at the contact point (midway in the overlap): omega = v / (r - overlap / 2) about y.
  State s = started(m, {{Vec3(v, 0.0, 0.0), Vec3(0.0, v / (r - 0.5 * overlap), 0.0)}});
  const double distance = 0.7 * v * v / (mu_r * kG);  // [m]
  const double stopping = v / (mu_r * kG / 1.4);       // [s], decelerating at mu_r g / 1.4
  const double cap = mu_r * r * mass * kG;             // [N m]
  double worst = 0.0, at_cap = 1.0, sum = 0.0, lowest = 1e9, highest = -1e9;
  int samples = 0;
  while (s.time < stopping + 0.5) {
    step(m, s);
    ASSERT_EQ(s.contacts.active.size(), 1u);
    const Contact& c = s.contacts.active[0];
    const double ratio = c.memory.rolling_torque.norm() / (mu_r * r * normal_force(c));
    worst = std::max(worst, ratio);
    if (s.time > 0.01 && s.time < 0.9 * stopping) at_cap = std::min(at_cap, ratio);
    if (s.time > stopping + 0.2) {
      sum += s.body_position[0].x();
      lowest = std::min(lowest, s.body_position[0].x());
      highest = std::max(highest, s.body_position[0].x());
      ++samples;
    }
  }
  EXPECT_LE(worst, 1.0 + 1e-12) << "the rolling torque never exceeds mu_r R F_n";
  EXPECT_GT(at_cap, 1.0 - 1e-9) << "and is at that cap while the sphere rolls";
  // Where it stopped (the mean: it rocks in the elastic range of its springs, see below).
  EXPECT_NEAR(sum / samples, distance, 5e-3 * distance);
  // It rolls no further: its centre stays within the elastic ranges of the rolling spring
  // (R 2 cap / k_r) and of the tangential spring (2 mu F_n / k_t).
  const double k_r = 2.25 * k * mu_r * mu_r * r * r;
  const double elastic = r * 2.0 * cap / k_r + 2.0 * 0.5 * mass * kG / (0.5 * k);
  EXPECT_LT(highest - lowest, elastic);
}

// The viscous part of the rolling resistance (rolling_damping = eta_r, Ai et al. 2011) acts only
// below the cap: the sphere still stops after 0.7 v^2 / (mu_r g), then settles instead of rocking
// in its springs; the energy balance stays closed.
TEST(RollingResistance, RollingDampingSettlesARockAtRestWithoutChangingItsStop) {
  const double r = 0.1, mass = 1.0, k = 1e5, mu_r = 0.1, v = 1.0, dt = 1e-4;
  const double distance = 0.7 * v * v / (mu_r * kG);  // [m]
  const double stopping = v / (mu_r * kG / 1.4);       // [s]
  struct Outcome {
    double position = 0.0, largest_spin_late = 0.0, balance = 0.0;
  };
  auto roll = [&](double eta_r) {
    ContactLaw law = linear_law(k, 0.5, 0.5);
    law.rolling_resistance = mu_r;
    law.rolling_damping = eta_r;
    Model m = rock_model(law, dt);
    const double overlap = mass * kG / k;
    add_sphere(m, Vec3(0.0, 0.0, r - overlap), r, mass);
    add_plane(m, Vec3::Zero(), Vec3::UnitZ());
    State s = started(m, {{Vec3(v, 0.0, 0.0), Vec3(0.0, v / (r - 0.5 * overlap), 0.0)}});
    Outcome out;
    while (s.time < stopping + 1.5) {
      step(m, s);
      out.balance = std::max(out.balance, energy_balance_error(s));
      if (s.time > stopping + 1.0)
        out.largest_spin_late = std::max(out.largest_spin_late, s.body_angular_velocity[0].norm());
    }
    out.position = s.body_position[0].x();
    return out;
  };
  const Outcome rocking = roll(0.0), settled = roll(0.3);
  EXPECT_NEAR(settled.position, distance, 5e-3 * distance);
  EXPECT_GT(rocking.largest_spin_late, 1e-3) << "undamped, it still rocks (the reference)";
  EXPECT_LT(settled.largest_spin_late, 1e-3 * rocking.largest_spin_late);
  EXPECT_LT(settled.balance, 1e-3);
}

}  // namespace
}  // namespace stemdem
