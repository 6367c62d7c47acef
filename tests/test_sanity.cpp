// Tests of scenario/sanity: the memory estimate is affine in the counts (its slopes checked by
// finite differences against each other, not against its constants), --max-memory sizes parse
// to their powers of 1024, a model over the limit is refused naming the estimate, the limit and
// the counts; bodies deep in a stem or the ground are errors naming both; the geometry and plan
// warnings fire on the cases they describe and stay silent a little on the other side of them.
#include "scenario/sanity.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scenario/compile.hpp"
#include "scenario/parse.hpp"
#include "validation/cases.hpp"

#include "physics_fixtures.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;
using ::testing::SizeIs;

// --- Memory estimate -----------------------------------------------------------------------

TEST(MemoryEstimate, GrowsLinearlyWithEveryCount) {
  const ModelCounts zero;
  const double base = estimate_memory_bytes(zero);
  EXPECT_GT(base, 0.0);
  auto with = [](std::int64_t ModelCounts::*field, std::int64_t n) {
    ModelCounts c;
    c.*field = n;
    if (field == &ModelCounts::history_rows) c.history_columns = 10;
    return c;
  };
  for (auto field : {&ModelCounts::nodes, &ModelCounts::bonds, &ModelCounts::bodies,
                     &ModelCounts::contact_capacity, &ModelCounts::history_rows}) {
    const double one = estimate_memory_bytes(with(field, 1000)) - base;
    EXPECT_GT(one, 0.0);
    // Doubling and a thousandfold: exactly proportional (affine in the count).
    EXPECT_DOUBLE_EQ(estimate_memory_bytes(with(field, 2000)) - base, 2.0 * one);
    EXPECT_NEAR(estimate_memory_bytes(with(field, 1000000)) - base, 1000.0 * one, 1e-9 * 1000.0 * one);
  }
  // The terms add up.
  ModelCounts all;
  all.nodes = 11;
  all.bonds = 10;
  all.bodies = 2;
  all.contact_capacity = 23;
  const double sum = estimate_memory_bytes(with(&ModelCounts::nodes, 11)) +
                     estimate_memory_bytes(with(&ModelCounts::bonds, 10)) +
                     estimate_memory_bytes(with(&ModelCounts::bodies, 2)) +
                     estimate_memory_bytes(with(&ModelCounts::contact_capacity, 23)) - 3.0 * base;
  EXPECT_NEAR(estimate_memory_bytes(all), sum, 1e-6);
}

TEST(MemoryEstimate, CountsOfASpecAreItsNodesBondsBodiesAndContacts) {
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("a", 1.0, 0.08, 20), 1e-3);
  StemSpec b = straight_stem("b", 2.0, 0.08, 1);
  b.segments.reset();
  b.segment_length = 0.25;  // 8 segments
  b.start = Vec3(0, 1, 0);
  b.end = Vec3(2, 1, 0);
  spec.stems.push_back(b);
  ModelCounts c = model_counts(spec);
  EXPECT_EQ(c.nodes, 21 + 9);
  EXPECT_EQ(c.bonds, 20 + 8);
  EXPECT_EQ(c.bodies, 0);
  EXPECT_EQ(c.contact_capacity, 0);  // no contact law: no contacts
  BodySpec ground;
  ground.name = "ground";
  ground.shape = BodyShapeSpec::Plane;
  ground.material = "soil";
  ground.normal = Vec3::UnitZ();
  spec.bodies.push_back(ground);
  ContactLawSpec law;
  law.material_a = "wood";
  law.material_b = "soil";
  spec.contact_laws.push_back(law);
  c = model_counts(spec);
  EXPECT_EQ(c.bodies, 1);
  EXPECT_EQ(c.contact_capacity, 30 + 28 + 1);
}

TEST(MemorySize, SuffixesArePowersOf1024) {
  EXPECT_DOUBLE_EQ(parse_memory_size("1000", "--max-memory"), 1000.0);
  EXPECT_DOUBLE_EQ(parse_memory_size("1.5e9", "--max-memory"), 1.5e9);
  EXPECT_DOUBLE_EQ(parse_memory_size("2K", "--max-memory"), 2048.0);
  EXPECT_DOUBLE_EQ(parse_memory_size("500M", "--max-memory"), 500.0 * 1048576.0);
  EXPECT_DOUBLE_EQ(parse_memory_size("8G", "--max-memory"), 8.0 * 1073741824.0);
  EXPECT_DOUBLE_EQ(parse_memory_size("8gb", "--max-memory"), 8.0 * 1073741824.0);
  EXPECT_DOUBLE_EQ(parse_memory_size("8GiB", "--max-memory"), 8.0 * 1073741824.0);
  EXPECT_DOUBLE_EQ(parse_memory_size("1T", "--max-memory"), 1099511627776.0);
  for (const char* bad : {"", "G", "-1G", "0", "8X", "eight", "8 G", "nan", "1e400"}) {
    try {
      parse_memory_size(bad, "--max-memory");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), "--max-memory");
      EXPECT_THAT(e.what(), HasSubstr("K, M, G or T"));
    }
  }
}

TEST(MemoryEstimate, AModelOverTheLimitIsRefusedWithTheEstimateTheLimitAndTheCounts) {
  const ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("beam", 1.0, 0.08, 20), 1e-3);
  EXPECT_NO_THROW(compile(spec, CompileOptions{1e12}));
  try {
    compile(spec, CompileOptions{1000.0});
    ADD_FAILURE() << "a 1000 byte limit accepted the model";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "stems[0].segments");
    EXPECT_THAT(e.what(), HasSubstr("21 nodes, 20 bonds, 0 bodies"));
    EXPECT_THAT(e.what(), HasSubstr("more than the 1000 bytes that --max-memory allows"));
    EXPECT_THAT(e.what(), HasSubstr("needs about"));
  }
  // The machine's own limit: a small model fits.
  const std::optional<double> available = available_memory_bytes();
  ASSERT_TRUE(available.has_value());
  EXPECT_GT(*available, estimate_memory_bytes(model_counts(spec)));
  EXPECT_NO_THROW(compile(spec));
}

TEST(MemoryEstimate, AHistoryTooLongForTheLimitIsRefusedAtTheHistoryInterval) {
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("beam", 1.0, 0.08, 20), 1.0);
  spec.simulation.time_step = 1e-6;  // 10^6 steps
  const double model = estimate_memory_bytes(model_counts(spec));
  spec.output.history_interval = 1e-9;  // a row every step: 10^6 rows
  try {
    compile(spec, CompileOptions{model + 1e6});
    ADD_FAILURE() << "the history's memory was not counted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "output.history_interval");
    EXPECT_THAT(e.what(), HasSubstr("1000001 history rows"));
  }
}

// --- Bodies placed inside a stem or the ground ---------------------------------------------

// A 1 m stem of 8 cm along x at z = 0, a sphere of radius 0.1 m above it, and a ground plane
// under it, with contact laws between all three.
ScenarioSpec stem_sphere_ground(double sphere_z, double ground_z) {
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("log", 1.0, 0.08, 10), 1e-3);
  BodySpec ground;
  ground.name = "ground";
  ground.shape = BodyShapeSpec::Plane;
  ground.material = "soil";
  ground.position = Vec3(0, 0, ground_z);
  ground.normal = Vec3::UnitZ();
  spec.bodies.push_back(ground);
  BodySpec rock;
  rock.name = "rock";
  rock.shape = BodyShapeSpec::Sphere;
  rock.material = "granite";
  rock.motion = BodyMotionSpec::Free;
  rock.radius = 0.1;
  rock.density = 2650.0;
  rock.position = Vec3(0.5, 0, sphere_z);
  spec.bodies.push_back(rock);
  for (auto [a, b] : {std::pair{"granite", "wood"}, {"granite", "soil"}, {"wood", "soil"}}) {
    ContactLawSpec law;
    law.material_a = a;
    law.material_b = b;
    law.law = NormalLawSpec::Linear;
    law.stiffness = 1e6;
    spec.contact_laws.push_back(law);
  }
  return spec;
}

TEST(BodyPlacement, ASphereDeepInsideAStemIsAnErrorNamingBoth) {
  // Radii 0.1 + 0.04: touching at z = 0.14. Overlap 0.01 m < half of 0.04 m: accepted.
  EXPECT_NO_THROW(compile(stem_sphere_ground(0.13, -1.0)));
  try {
    compile(stem_sphere_ground(0.05, -1.0));  // overlap 0.09 m, more than the stem's radius
    ADD_FAILURE() << "a sphere 0.09 m deep in the log was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "bodies[1].position");
    EXPECT_THAT(e.what(), HasSubstr("body 'rock' starts 0.09 m deep inside stem 'log'"));
    EXPECT_THAT(e.what(), Not(HasSubstr("time step")));
  }
}

TEST(BodyPlacement, ASphereDeepInTheGroundIsAnErrorNamingBoth) {
  // The log lifted out of the way; the rock's centre 0.04 m above the plane: 0.06 m deep, more
  // than half its radius (0.05 m).
  ScenarioSpec deep = stem_sphere_ground(1.0, 0.96);
  deep.stems[0].start = Vec3(0, 0, 2.0);  // the log out of the way, above the ground
  deep.stems[0].end = Vec3(1, 0, 2.0);
  try {
    compile(deep);
    ADD_FAILURE() << "a sphere 0.06 m deep in the ground was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "bodies[1].position");
    EXPECT_THAT(e.what(), HasSubstr("body 'rock' starts 0.06 m deep inside the ground 'ground'"));
  }
  ScenarioSpec shallow = deep;
  shallow.bodies[0].position = Vec3(0, 0, 0.94);  // 0.04 m deep: less than half the radius
  EXPECT_NO_THROW(compile(shallow));
}

TEST(BodyPlacement, WithoutAContactLawAnOverlapIsNotAContact) {
  ScenarioSpec spec = stem_sphere_ground(0.05, -1.0);
  spec.contact_laws.erase(spec.contact_laws.begin());  // granite-wood
  EXPECT_NO_THROW(compile(spec));
}

// --- Warnings ------------------------------------------------------------------------------

TEST(SanityWarnings, BodiesAndStemsThatTouchGiveNone) {
  const CompiledScenario sc = compile(stem_sphere_ground(0.14, -0.04));  // all touching
  EXPECT_THAT(sc.warnings, IsEmpty());
}

TEST(SanityWarnings, ADiameterLargerThanTheLengthOfAStemOfSegmentsIsWarnedOf) {
  ScenarioSpec thick = beam_scenario(validation_wood(), straight_stem("disc", 0.1, 0.12, 4), 1e-3);
  const CompiledScenario sc = compile(thick);
  ASSERT_THAT(sc.warnings, SizeIs(1));
  EXPECT_THAT(sc.warnings[0], HasSubstr("stem 'disc'"));
  EXPECT_THAT(sc.warnings[0], HasSubstr("diameter of 0.12 m, larger than its length 0.1 m"));
  thick.stems[0].diameter = 0.099;
  EXPECT_THAT(compile(thick).warnings, IsEmpty());
  // One segment: a lone bond, a specimen of any proportions.
  EXPECT_THAT(compile(beam_scenario(validation_wood(), straight_stem("bond", 0.05, 0.08, 1), 1e-3)).warnings,
              IsEmpty());
}

TEST(SanityWarnings, TwoStemsInTheSamePlaceAreWarnedOfByName) {
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("a", 1.0, 0.08, 10), 1e-3);
  StemSpec b = straight_stem("b", 1.0, 0.08, 10);
  b.start = Vec3(0.5, -0.5, 0.03);  // crossing a, axes 0.03 m apart: overlap 0.05 m > 0.02 m
  b.end = Vec3(0.5, 0.5, 0.03);
  spec.stems.push_back(b);
  const CompiledScenario sc = compile(spec);
  ASSERT_THAT(sc.warnings, SizeIs(1));
  EXPECT_THAT(sc.warnings[0], HasSubstr("stems 'a' and 'b' occupy the same place"));
  EXPECT_THAT(sc.warnings[0], HasSubstr("overlap by 0.05 m"));
  // Resting on each other (axes 0.08 m apart) or a little into each other (0.07 m): no warning.
  for (double z : {0.08, 0.07}) {
    spec.stems[1].start.z() = z;
    spec.stems[1].end->z() = z;
    EXPECT_THAT(compile(spec).warnings, IsEmpty()) << z;
  }
}

TEST(SanityWarnings, AParaViewIntervalShorterThanTheStepIsWarnedOf) {
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("beam", 1.0, 0.08, 10), 1e-3);
  spec.simulation.time_step = 1e-5;
  spec.output.vtk_interval = 0.5e-5;
  const CompiledScenario sc = compile(spec);
  ASSERT_THAT(sc.warnings, SizeIs(1));
  EXPECT_THAT(sc.warnings[0], HasSubstr("output.vtk_interval is 5e-06 s, shorter than the time step 1e-05 s"));
  spec.output.vtk_interval = 1e-5;
  EXPECT_THAT(compile(spec).warnings, IsEmpty());
}

TEST(SanityWarnings, APlanOfMoreThan1e12NodeStepsIsWarnedOfWithItsWallTime) {
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("beam", 1.0, 0.08, 9), 1.0);
  spec.output.history_interval = 0.1;
  // 10 nodes: 1e11 steps of 1e-11 s are 1e12 node-steps (not more); 2e11 are 2e12.
  spec.simulation.time_step = 1e-11;
  EXPECT_THAT(compile(spec).warnings, IsEmpty());
  spec.simulation.duration = 2.0;
  const CompiledScenario sc = compile(spec);
  ASSERT_THAT(sc.warnings, SizeIs(1));
  EXPECT_THAT(sc.warnings[0], HasSubstr("plans 2e+12 node-steps (10 nodes, 200000000000 steps"));
  // Wall time: 2e12 node-steps at kSecondsPerNodeStep.
  const double days = 2e12 * kSecondsPerNodeStep / 86400.0;
  EXPECT_THAT(sc.warnings[0], HasSubstr(fmt::format("about {:.3g} days", days)));
}

}  // namespace
}  // namespace stemdem
