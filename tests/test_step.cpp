// The integrator against exact answers: free flight under gravity, free rotation, prescribed
// motions followed exactly, reactions of a static cantilever; a step allocates nothing.
#include "physics/step.hpp"

#include <gtest/gtest.h>

#include "physics_fixtures.hpp"
#include "test_support.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>

#include "physics/timestep.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"

// Counts heap allocations of this test binary, to check that a step allocates nothing. (GCC
// cannot see that this operator new and these deletes pair malloc with free.)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace stemdem {
namespace {

using test::wood;

Model stem(int segments, double length = 1.0) {
  Model m;
  StemGeometry g;
  g.end = Vec3(length, 0.0, 0.0);
  g.base_radius = g.top_radius = 0.04;
  g.segments = segments;
  append_stem(m, "s", g, wood());
  m.time_step = 0.4 * stability_limit(m).critical_time_step;
  return m;
}

TEST(Step, FreeFlightUnderGravityIsExact) {
  Model m = stem(3);
  m.gravity = Vec3(0.0, 0.0, -9.81);
  State s = make_initial_state(m);
  const Vec3 v0(1.0, -0.5, 3.0);
  for (Vec3& v : s.velocity) v = v0;
  initialize_dynamics(m, s);
  for (int k = 0; k < 1000; ++k) step(m, s);
  const double t = s.time;
  for (int n = 0; n < m.node_count(); ++n) {
    const Vec3 expected = m.node_initial_position[n] + v0 * t + 0.5 * m.gravity * t * t;
    EXPECT_NEAR((s.position[n] - expected).norm(), 0.0, 1e-12);
  }
  double mass = 0.0;
  for (double x : m.node_mass) mass += x;
  // Gravity work = m g . displacement; it went into kinetic energy.
  EXPECT_NEAR(s.energy.work_gravity, mass * m.gravity.dot(v0 * t + 0.5 * m.gravity * t * t), 1e-9);
  EXPECT_NEAR(s.energy.kinetic() - s.initial_energy, s.energy.work_gravity, 1e-9);
}

TEST(Step, FreeRotationKeepsAngularMomentum) {
  Model m = stem(4);
  m.gravity = Vec3::Zero();
  State s = make_initial_state(m);
  for (int n = 0; n < m.node_count(); ++n) {
    // A rigid spin about the stem axis: no deformation, every node turns alike.
    s.angular_velocity[n] = Vec3(50.0, 0.0, 0.0);
  }
  initialize_dynamics(m, s);
  const Vec3 l0 = s.angular_momentum[2];
  const double e0 = s.energy.kinetic();
  for (int k = 0; k < 2000; ++k) step(m, s);
  EXPECT_NEAR((s.angular_momentum[2] - l0).norm(), 0.0, 1e-9 * l0.norm());
  EXPECT_NEAR(s.energy.kinetic(), e0, 1e-9 * e0);
  // Turned by 50 rad/s * t about x.
  const Quat expected(Eigen::AngleAxisd(50.0 * s.time, Vec3::UnitX()));
  EXPECT_NEAR(s.orientation[2].angularDistance(expected), 0.0, 1e-9);
}

TEST(Step, PrescribedDisplacementIsFollowedExactly) {
  Model m = stem(4);
  m.gravity = Vec3::Zero();
  ConstrainedNode c;
  c.node = 2;
  c.mask = 1u << 2;  // z
  c.motion[2] = 0;
  m.constrained_nodes.push_back(c);
  PrescribedMotion pm;
  pm.node = 2;
  pm.dof = Dof::Z;
  pm.history = PiecewiseLinear({0.0, 1e-3, 2e-3}, {0.0, -1e-4, 5e-5});
  m.motions.push_back(pm);
  State s = make_initial_state(m);
  initialize_dynamics(m, s);
  while (s.time < 3e-3) {
    step(m, s);
    ASSERT_NEAR(s.position[2].z(), pm.displacement(s.time), 1e-15);
  }
}

TEST(Step, EachNodeDriftsAsIfAlone) {
  // The drift takes nodes two at a time where it can (one per lane of a register); what a node
  // becomes must not depend on its neighbour. In one of two otherwise equal states every node
  // 4k + 1 spins too fast for the series of exp(w dt), so that its pair with node 4k drifts one
  // node at a time: node 4k, and every node that is not spun, drift to the same bits in both.
  Model m = stem(200);
  m.gravity = Vec3::Zero();
  State slow = make_initial_state(m);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < m.node_count(); ++n) {
    slow.orientation[n] = Quat(u(rng), u(rng), u(rng), u(rng)).normalized();
    slow.velocity[n] = Vec3(u(rng), u(rng), u(rng));
    slow.angular_velocity[n] = 50.0 * Vec3(u(rng), u(rng), u(rng));  // [rad/s]
  }
  State fast = slow;
  for (int n = 1; n < m.node_count(); n += 4) fast.angular_velocity[n] *= 1e3;
  ASSERT_GT(fast.angular_velocity[1].norm() * m.time_step, 1e-4);
  // The same start: the velocities give the momenta; the forces, of the positions alone (no
  // damping), are the same in both.
  initialize_dynamics(m, slow);
  initialize_dynamics(m, fast);
  step(m, slow);
  step(m, fast);
  auto same = [](const auto& a, const auto& b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (int n = 0; n < m.node_count(); ++n) {
    if (n % 4 == 1) continue;
    EXPECT_TRUE(same(slow.position[n], fast.position[n])) << "node " << n;
    EXPECT_TRUE(same(slow.orientation[n], fast.orientation[n])) << "node " << n;
  }
}

TEST(Step, BlockedDofsStayPutAndReactionsBalanceTheLoad) {
  Model m = stem(10);
  m.gravity = Vec3::Zero();
  m.local_damping = 0.7;
  ConstrainedNode clamp;
  clamp.node = 0;
  clamp.mask = 0b111111;
  m.constrained_nodes.push_back(clamp);
  PointLoad load;
  load.node = 10;
  load.force = Vec3(0.0, 20.0, -50.0);
  m.loads.push_back(load);
  State s = make_initial_state(m);
  initialize_dynamics(m, s);
  for (int k = 0; k < 60000; ++k) step(m, s);
  EXPECT_EQ(s.position[0], m.node_initial_position[0]);
  EXPECT_EQ(s.orientation[0].coeffs(), m.node_initial_orientation[0].coeffs());
  // Static equilibrium: the clamp takes the force and its moment about the clamp.
  EXPECT_NEAR((s.reaction_force[0] + load.force).norm(), 0.0, 1e-6 * load.force.norm());
  const Vec3 arm = s.position[10] - s.position[0];
  EXPECT_NEAR((s.reaction_torque[0] + arm.cross(load.force)).norm(), 0.0, 1e-6 * load.force.norm());
}

TEST(Step, AllocatesNothing) {
  // Everything a step touches: bonds with damping, Cundall damping, a support, a prescribed
  // motion, a ramped load, gravity, and a bond failure on the way.
  Model m = stem(20);
  m.local_damping = 0.1;
  for (BondParams& b : m.bonds) b.c_bending = 1.0;
  m.has_bond_damping = true;
  ConstrainedNode clamp;
  clamp.node = 0;
  clamp.mask = 0b111111;
  m.constrained_nodes.push_back(clamp);
  ConstrainedNode drive;
  drive.node = 20;
  drive.mask = 1u << 2;
  drive.motion[2] = 0;
  m.constrained_nodes.push_back(drive);
  PrescribedMotion pm;
  pm.node = 20;
  pm.dof = Dof::Z;
  pm.from_velocity = true;
  pm.history = PiecewiseLinear({0.0, 1e-3}, {0.0, -20.0});
  m.motions.push_back(pm);
  PointLoad load;
  load.node = 10;
  load.force = Vec3(0.0, 100.0, 0.0);
  load.ramped = true;
  load.ramp = PiecewiseLinear({0.0, 1e-3}, {0.0, 1.0});
  m.loads.push_back(load);
  State s = make_initial_state(m);
  initialize_dynamics(m, s);
  const long before = g_allocations.load();
  for (int k = 0; k < 20000 && s.failures.empty(); ++k) step(m, s);
  for (int k = 0; k < 100; ++k) step(m, s);
  EXPECT_FALSE(s.failures.empty()) << "the drive should have broken a bond on the way";
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(Step, AllocatesNothingThroughContactWithRigidBodies) {
  // The drop weight on its two supports (contacts with a free body and kinematic ones, through
  // the impact and the rebound) and the press (a moving kinematic nose), 20 000 steps of each.
  // The first pass grows the contact arrays to what the run needs; the State is then set back to
  // its start by copy assignment, which keeps the capacities, and the second pass, the same run,
  // is counted.
  for (const char* example : {"drop_weight_impact.toml", "press_three_point.toml"}) {
    SCOPED_TRACE(example);
    const CompiledScenario sc = compile(parse_scenario_file(test::example_path(example).string()));
    const std::int64_t steps = std::min<std::int64_t>(sc.step_count, 20000);
    State s = sc.initial_state;
    std::size_t most_contacts = 0;
    for (std::int64_t k = 0; k < steps; ++k) {
      step(sc.model, s);
      most_contacts = std::max(most_contacts, s.contacts.active.size());
    }
    ASSERT_GT(most_contacts, 2u) << "the run should be in contact";
    s = sc.initial_state;
    const long before = g_allocations.load();
    for (std::int64_t k = 0; k < steps; ++k) step(sc.model, s);
    EXPECT_EQ(g_allocations.load() - before, 0) << "over " << steps << " steps";
  }
}

}  // namespace
}  // namespace stemdem
