// Tests of compile(): ScenarioSpec (built here in C++) -> Model + initial State. Defaults are
// resolved as documented, the geometry and masses match closed forms computed here, node
// selectors pick the documented node, and inconsistent inputs are InputErrors naming the key.
#include "scenario/compile.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "scenario/parse.hpp"
#include "validation/cases.hpp"

#include "physics_fixtures.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

using ::testing::HasSubstr;
using test::replaced;
constexpr double kPi = std::numbers::pi;


NodeSelectorSpec at_of(const std::string& stem, double at) {
  NodeSelectorSpec s;
  s.stem = stem;
  s.at = at;
  return s;
}

SupportSpec support(NodeSelectorSpec node, std::vector<Dof> fixed) {
  SupportSpec s;
  s.node = std::move(node);
  s.fixed = std::move(fixed);
  return s;
}

MotionSpec motion(NodeSelectorSpec node, Dof dof) {
  MotionSpec m;
  m.node = std::move(node);
  m.dof = dof;
  HistorySpec h;
  h.times = {0.0, 1.0};
  h.values = {0.0, -0.01};
  m.displacement = h;
  return m;
}

// A 1 m x 8 cm stem of 20 segments, 1 ms long run.
ScenarioSpec beam(const MaterialSpec& material = validation_wood()) {
  return beam_scenario(material, straight_stem("beam", 1.0, 0.08, 20), 1e-3);
}

// The InputError that compile throws (fails the test if none).
InputError compile_error(const ScenarioSpec& spec) {
  try {
    compile(spec);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "compile() accepted the scenario";
  return InputError({}, "", "");
}

const std::vector<Dof> kAll = {Dof::X, Dof::Y, Dof::Z, Dof::RX, Dof::RY, Dof::RZ};

double relative(double a, double b) { return std::abs(a - b) / std::abs(b); }

// --- Materials -----------------------------------------------------------------------------

TEST(CompileMaterial, ShearModulusDefaultsToYoungsModulusOverSixteen) {
  MaterialSpec mat = validation_wood();
  mat.shear_modulus.reset();
  const CompiledScenario sc = compile(beam(mat));
  const double g = mat.youngs_modulus / 16.0;
  EXPECT_DOUBLE_EQ(sc.model.stems[0].material.shear_modulus, g);
  // And the bonds use it: k_shear = kappa G A / l0, k_twist = G J / l0.
  const double r = 0.04, l0 = 0.05;
  const double area = kPi * r * r, polar = kPi * std::pow(r, 4) / 2.0;
  const BondParams& b = sc.model.bonds[0];
  EXPECT_LT(relative(b.k_shear, mat.shear_factor * g * area / l0), 1e-12);
  EXPECT_LT(relative(b.k_twist, g * polar / l0), 1e-12);
}

TEST(CompileMaterial, GivenShearModulusIsUsedAsIs) {
  MaterialSpec mat = validation_wood();
  mat.shear_modulus = 0.9e9;
  const CompiledScenario sc = compile(beam(mat));
  EXPECT_DOUBLE_EQ(sc.model.stems[0].material.shear_modulus, 0.9e9);
}

TEST(CompileMaterial, ElasticLimitRatioResolvesToRatioTimesModulusOfRupture) {
  MaterialSpec mat = validation_wood();
  mat.elastic_limit.reset();
  mat.elastic_limit_ratio = 0.55;
  const CompiledScenario sc = compile(beam(mat));
  const double sigma_el = 0.55 * mat.modulus_of_rupture;
  EXPECT_DOUBLE_EQ(sc.model.stems[0].material.elastic_limit, sigma_el);
  // M_Elast = sigma_el I / r, M_Rupt = MOR I / r for every bond.
  const double r = 0.04, inertia = kPi * std::pow(r, 4) / 4.0;
  for (const BondParams& b : sc.model.bonds) {
    EXPECT_LT(relative(b.bending.m_elast, sigma_el * inertia / r), 1e-12);
    EXPECT_LT(relative(b.bending.m_rupt, mat.modulus_of_rupture * inertia / r), 1e-12);
  }
}

TEST(CompileMaterial, ElasticLimitStressIsUsedAsIs) {
  MaterialSpec mat = validation_wood();
  mat.elastic_limit = 25e6;
  const CompiledScenario sc = compile(beam(mat));
  EXPECT_DOUBLE_EQ(sc.model.stems[0].material.elastic_limit, 25e6);
}

TEST(CompileMaterial, UnknownMaterialNameIsInputErrorNamingTheStemKey) {
  ScenarioSpec spec = beam();
  spec.stems[0].material = "oak";
  const InputError e = compile_error(spec);
  EXPECT_EQ(e.key(), "stems[0].material");
  EXPECT_THAT(e.what(), HasSubstr("oak"));
}

// --- Rules on a spec built in code ---------------------------------------------------------
// compile() checks the rules across keys and entries (scenario/rules.hpp) whatever made the
// spec; one built in code has no file locations, so the messages name the key only. (The same
// rules read from a file, with their lines: tests/test_parse.cpp, BrokenRule.)

TEST(CompileRules, ElasticLimitAtModulusOfRuptureIsInputErrorNamingTheKey) {
  MaterialSpec mat = validation_wood();
  mat.elastic_limit = mat.modulus_of_rupture;
  const InputError e = compile_error(beam(mat));
  EXPECT_EQ(e.key(), "materials.wood.elastic_limit");
  EXPECT_THAT(e.what(), HasSubstr("modulus_of_rupture (50000000) must be greater than "
                                  "elastic_limit (50000000)"));
  EXPECT_EQ(e.where().line, 0);
}

TEST(CompileRules, AlphaUnldNotAboveAlphaNlIsInputError) {
  MaterialSpec mat = validation_wood();
  mat.alpha_nl = 0.5;
  mat.alpha_unld = 0.5;
  const InputError e = compile_error(beam(mat));
  EXPECT_EQ(e.key(), "materials.wood.alpha_unld");
  EXPECT_THAT(e.what(), HasSubstr("alpha_unld (0.5) must be greater than alpha_nl (0.5)"));
}

TEST(CompileRules, BothOrNeitherElasticLimitIsInputError) {
  MaterialSpec both = validation_wood();
  both.elastic_limit_ratio = 0.6;
  EXPECT_THAT(compile_error(beam(both)).what(),
              HasSubstr("got both elastic_limit = 30000000 and elastic_limit_ratio = 0.6"));
  MaterialSpec neither = validation_wood();
  neither.elastic_limit.reset();
  EXPECT_EQ(compile_error(beam(neither)).key(), "materials.wood.elastic_limit");
}

TEST(CompileRules, StemWithoutAxisDiameterOrSegmentsIsInputErrorNamingTheKey) {
  ScenarioSpec no_end = beam();
  no_end.stems[0].end.reset();
  EXPECT_EQ(compile_error(no_end).key(), "stems[0].end");
  ScenarioSpec no_length = beam();
  no_length.stems[0].end.reset();
  no_length.stems[0].direction = Vec3(1.0, 0.0, 0.0);
  EXPECT_EQ(compile_error(no_length).key(), "stems[0].length");
  ScenarioSpec no_top = beam();
  no_top.stems[0].diameter.reset();
  no_top.stems[0].base_diameter = 0.1;
  EXPECT_EQ(compile_error(no_top).key(), "stems[0].top_diameter");
  ScenarioSpec both = beam();
  both.stems[0].segment_length = 0.1;
  EXPECT_THAT(compile_error(both).what(),
              HasSubstr("got both segments = 20 and segment_length = 0.1"));
}

TEST(CompileRules, StemNameUsedTwiceIsInputError) {
  ScenarioSpec spec = beam();
  spec.stems.push_back(spec.stems[0]);
  const InputError e = compile_error(spec);
  EXPECT_EQ(e.key(), "stems[1].name");
  EXPECT_THAT(e.what(), HasSubstr("expected a stem name not used by an earlier stem"));
}

TEST(CompileRules, SelectorWithNeitherOrBothOfNodeAndAtIsInputError) {
  ScenarioSpec neither = beam();
  SupportSpec s;
  s.node.stem = "beam";
  s.fixed = {Dof::Z};
  neither.supports.push_back(s);
  EXPECT_EQ(compile_error(neither).key(), "supports[0].node");
  ScenarioSpec both = neither;
  both.supports[0].node.node = 0;
  both.supports[0].node.at = 0.5;
  const InputError e = compile_error(both);
  EXPECT_THAT(e.what(), HasSubstr("got both node = 0 and at = 0.5, expected only one of them"));
}

TEST(CompileRules, UnknownStemOfASelectorIsInputErrorWithTheNearestName) {
  ScenarioSpec spec = beam();
  spec.loads.push_back(LoadSpec{});
  spec.loads[0].node = node_of("bean", 0);
  const InputError e = compile_error(spec);
  EXPECT_EQ(e.key(), "loads[0].stem");
  EXPECT_THAT(e.what(), HasSubstr("unknown stem \"bean\"; did you mean \"beam\"?"));
}

BodySpec free_sphere() {
  BodySpec b;
  b.name = "rock";
  b.shape = BodyShapeSpec::Sphere;
  b.material = "granite";
  b.radius = 0.1;
  b.motion = BodyMotionSpec::Free;
  b.mass = 10.0;
  return b;
}

TEST(CompileRules, FreeBodyNeedsExactlyOneOfMassAndDensity) {
  ScenarioSpec both = beam();
  both.bodies.push_back(free_sphere());
  both.bodies[0].density = 2700.0;
  EXPECT_THAT(compile_error(both).what(), HasSubstr("got both mass = 10 and density = 2700"));
  ScenarioSpec neither = beam();
  neither.bodies.push_back(free_sphere());
  neither.bodies[0].mass.reset();
  EXPECT_EQ(compile_error(neither).key(), "bodies[0].mass");
}

TEST(CompileRules, FreePlaneIsInputError) {
  ScenarioSpec spec = beam();
  BodySpec plane;
  plane.name = "ground";
  plane.shape = BodyShapeSpec::Plane;
  plane.material = "soil";
  plane.normal = Vec3::UnitZ();
  plane.motion = BodyMotionSpec::Free;
  plane.mass = 1.0;
  spec.bodies.push_back(plane);
  const InputError e = compile_error(spec);
  EXPECT_EQ(e.key(), "bodies[0].motion");
  EXPECT_THAT(e.what(), HasSubstr("a plane cannot move freely"));
}

TEST(CompileRules, ShapeAndLawKeysThatAreMissingAreInputErrors) {
  ScenarioSpec no_radius = beam();
  no_radius.bodies.push_back(free_sphere());
  no_radius.bodies[0].radius.reset();
  EXPECT_EQ(compile_error(no_radius).key(), "bodies[0].radius");
  ScenarioSpec no_stiffness = beam();
  no_stiffness.bodies.push_back(free_sphere());
  ContactLawSpec law;
  law.material_a = "granite";
  law.material_b = "wood";
  law.law = NormalLawSpec::Hysteretic;
  law.stiffness = 1e7;
  no_stiffness.contact_laws.push_back(law);
  EXPECT_EQ(compile_error(no_stiffness).key(), "contact_laws[0].unloading_stiffness");
  no_stiffness.contact_laws[0].unloading_stiffness = 1e7;
  EXPECT_THAT(compile_error(no_stiffness).what(),
              HasSubstr("got 10000000, expected a number > stiffness (10000000) [N/m]"));
}

TEST(CompileRules, ProbeOfAnUnknownBodyIsInputError) {
  ScenarioSpec spec = beam();
  spec.bodies.push_back(free_sphere());
  ProbeSpec probe;
  probe.body = "rok";
  spec.output.probe = probe;
  const InputError e = compile_error(spec);
  EXPECT_EQ(e.key(), "output.probe.body");
  EXPECT_THAT(e.what(), HasSubstr("unknown body \"rok\"; did you mean \"rock\"?"));
}

// --- Rocks: clumps --------------------------------------------------------------------------

// Rigid bodies alone (no stems, no [materials]), with a law between the rock and the soil so that
// the time step is finite.
ScenarioSpec rocks_only() {
  ScenarioSpec spec;
  spec.file = "rocks.toml";
  spec.simulation.duration = 1e-3;
  ContactLawSpec law;
  law.material_a = "granite";
  law.material_b = "soil";
  law.stiffness = 1e7;
  spec.contact_laws.push_back(law);
  BodySpec ground;
  ground.name = "ground";
  ground.shape = BodyShapeSpec::Plane;
  ground.material = "soil";
  ground.normal = Vec3::UnitZ();
  ground.position = Vec3(0.0, 0.0, -5.0);
  spec.bodies.push_back(ground);
  return spec;
}

// Three spheres that do not overlap (so the mass properties have closed forms), in the clump's
// own frame: centres relative to `position` [m], radii [m].
const std::vector<ClumpSphere> kThreeSpheres = {
    {Vec3(0.1, -0.05, 0.02), 0.1}, {Vec3(0.35, 0.1, 0.0), 0.12}, {Vec3(0.1, 0.2, 0.25), 0.06}};

BodySpec free_clump(const std::vector<ClumpSphere>& spheres) {
  BodySpec b;
  b.name = "block";
  b.shape = BodyShapeSpec::Clump;
  b.material = "granite";
  b.position = Vec3(1.0, 2.0, 3.0);
  b.spheres = spheres;
  b.rotation_axis = Vec3(1.0, 2.0, 2.0);  // normalised by compile
  b.rotation_angle = 40.0;                // [deg]
  b.motion = BodyMotionSpec::Free;
  b.density = 2500.0;
  return b;
}

// The user's rotation: 40 deg about (1, 2, 2) / 3.
Mat3 user_rotation() {
  return Eigen::AngleAxisd(40.0 * kPi / 180.0, Vec3(1.0, 2.0, 2.0) / 3.0).toRotationMatrix();
}

// Mass [kg], centre of mass [m] and inertia tensor about it [kg m^2] of separate spheres in the
// frame they are given in: sum of the spheres' 2/5 m r^2 and Steiner's m (|d|^2 E - d d^T).
struct Rigid {
  double mass = 0.0;
  Vec3 centre = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
};
Rigid separate_spheres(const std::vector<ClumpSphere>& spheres, double density) {
  Rigid r;
  for (const ClumpSphere& s : spheres) {
    const double m = density * 4.0 / 3.0 * kPi * std::pow(s.radius, 3);
    r.mass += m;
    r.centre += m * s.centre;
  }
  r.centre /= r.mass;
  for (const ClumpSphere& s : spheres) {
    const double m = density * 4.0 / 3.0 * kPi * std::pow(s.radius, 3);
    const Vec3 d = s.centre - r.centre;
    r.inertia += (0.4 * m * s.radius * s.radius + m * d.squaredNorm()) * Mat3::Identity() -
                 m * d * d.transpose();
  }
  return r;
}

// World positions [m] of the spheres of body k.
std::vector<Vec3> sphere_centres(const Model& m, std::size_t k) {
  const BodyParams& b = m.bodies[k];
  std::vector<Vec3> out;
  for (std::int32_t p = 0; p < b.sphere_count; ++p)
    out.push_back(m.body_initial_position[k] +
                  m.body_initial_orientation[k] *
                      m.body_sphere_offset[static_cast<std::size_t>(b.first_sphere + p)]);
  return out;
}

TEST(CompileClump, MassCentreInertiaAndSpheresOfAFreeClump) {
  ScenarioSpec spec = rocks_only();
  spec.bodies.push_back(free_clump(kThreeSpheres));
  spec.bodies[1].angular_velocity = Vec3(0.3, -2.0, 1.0);  // [rad/s]
  const CompiledScenario sc = compile(spec);
  const Model& m = sc.model;
  ASSERT_EQ(m.body_count(), 2);
  const BodyParams& b = m.bodies[1];
  EXPECT_EQ(b.shape, BodyShape::Clump);
  EXPECT_TRUE(b.free && b.rotates());
  ASSERT_EQ(b.sphere_count, 3);
  EXPECT_EQ(m.body_first_collider[1] + 3, m.body_collider_count());  // one collider per sphere

  const Rigid truth = separate_spheres(kThreeSpheres, 2500.0);
  const Mat3 r_user = user_rotation();
  EXPECT_LT(relative(b.mass, truth.mass), 1e-14);
  // The body sits at its centre of mass: position + R_user c.
  EXPECT_LT((m.body_initial_position[1] - (Vec3(1, 2, 3) + r_user * truth.centre)).norm(), 1e-14);
  // Principal moments, ascending, and a body frame in which the world tensor is R diag(I) R^T.
  EXPECT_LE(b.inertia.x(), b.inertia.y());
  EXPECT_LE(b.inertia.y(), b.inertia.z());
  const Mat3 r = m.body_initial_orientation[1].toRotationMatrix();
  EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
  const Mat3 world = r * b.inertia.asDiagonal() * r.transpose();
  const Mat3 expected = r_user * truth.inertia * r_user.transpose();
  EXPECT_LT((world - expected).norm(), 1e-12 * expected.norm()) << world << "\n\n" << expected;
  // Every sphere where the user put it: position + R_user * its given centre, with its radius.
  const std::vector<Vec3> centres = sphere_centres(m, 1);
  double reach = 0.0;
  for (std::size_t k = 0; k < kThreeSpheres.size(); ++k) {
    EXPECT_LT((centres[k] - (Vec3(1, 2, 3) + r_user * kThreeSpheres[k].centre)).norm(), 1e-14) << k;
    EXPECT_EQ(m.body_sphere_radius[static_cast<std::size_t>(b.first_sphere) + k], kThreeSpheres[k].radius);
    reach = std::max(reach, (kThreeSpheres[k].centre - truth.centre).norm() + kThreeSpheres[k].radius);
  }
  EXPECT_NEAR(b.radius, reach, 1e-14);  // the bounding sphere about the centre of mass
  // The initial spin: L = I_world omega.
  const State& s = sc.initial_state;
  EXPECT_EQ(s.body_angular_velocity[1], Vec3(0.3, -2.0, 1.0));
  const Vec3 momentum = expected * Vec3(0.3, -2.0, 1.0);
  EXPECT_LT((s.body_angular_momentum[1] - momentum).norm(), 1e-12 * momentum.norm());
}

TEST(CompileClump, AGivenMassRescalesTheInertia) {
  ScenarioSpec by_density = rocks_only();
  by_density.bodies.push_back(free_clump(kThreeSpheres));
  ScenarioSpec by_mass = by_density;
  by_mass.bodies[1].density.reset();
  by_mass.bodies[1].mass = 7.0;  // [kg]
  const Model a = compile(by_density).model, b = compile(by_mass).model;
  const double scale = 7.0 / separate_spheres(kThreeSpheres, 2500.0).mass;
  EXPECT_EQ(b.bodies[1].mass, 7.0);
  for (int d = 0; d < 3; ++d)
    EXPECT_LT(relative(b.bodies[1].inertia(d), scale * a.bodies[1].inertia(d)), 1e-14) << d;
  // Same shape: same centre and frame.
  EXPECT_EQ(b.body_initial_position[1], a.body_initial_position[1]);
  // (The eigenvectors of a scaled tensor may differ in the last bits.)
  EXPECT_LT((b.body_initial_orientation[1].toRotationMatrix() -
             a.body_initial_orientation[1].toRotationMatrix()).norm(), 1e-14);
}

TEST(CompileClump, AFixedClumpKeepsItsFrameAndItsSpheresWhereGiven) {
  ScenarioSpec spec = rocks_only();
  BodySpec b = free_clump(kThreeSpheres);
  b.motion = BodyMotionSpec::Fixed;
  b.density.reset();
  spec.bodies.push_back(b);
  const Model m = compile(spec).model;
  EXPECT_FALSE(m.bodies[1].free);
  EXPECT_EQ(m.body_initial_position[1], Vec3(1, 2, 3));
  const std::vector<Vec3> centres = sphere_centres(m, 1);
  for (std::size_t k = 0; k < kThreeSpheres.size(); ++k)
    EXPECT_LT((centres[k] - (Vec3(1, 2, 3) + user_rotation() * kThreeSpheres[k].centre)).norm(), 1e-14) << k;
}

TEST(CompileClump, APresetIsItsSpheresTurnedAndPlaced) {
  ScenarioSpec spec = rocks_only();
  BodySpec b = free_clump({});
  b.preset = ClumpPreset::Elongated;
  b.semi_axes = Vec3(0.4, 0.2, 0.15);
  spec.bodies.push_back(b);
  const Model m = compile(spec).model;
  const std::vector<ClumpSphere> given = clump_preset(ClumpPreset::Elongated, *b.semi_axes);
  ASSERT_EQ(m.bodies[1].sphere_count, static_cast<std::int32_t>(given.size()));
  const std::vector<Vec3> centres = sphere_centres(m, 1);
  for (std::size_t k = 0; k < given.size(); ++k)
    EXPECT_LT((centres[k] - (Vec3(1, 2, 3) + user_rotation() * given[k].centre)).norm(), 1e-13) << k;
  // The row lies along the preset's x: its smallest principal moment is about R_user x.
  const Vec3 long_axis = m.body_initial_orientation[1] * Vec3::UnitX();
  EXPECT_NEAR(std::abs(long_axis.dot(user_rotation() * Vec3::UnitX())), 1.0, 1e-9);
}

// --- Rocks: terrains ------------------------------------------------------------------------

// A 4 x 3 grid of 2 m cells whose lower-left corner is at (100, 200): vertex (i, j) at
// (101 + 2 i, 201 + 2 j); rows from the north, so the first row is j = 2.
constexpr const char* kSmallGrid =
    "ncols 4\nnrows 3\nxllcorner 100\nyllcorner 200\ncellsize 2\nNODATA_value -9999\n"
    "1 2 3 4\n5 6 7 8\n9 10 11 12\n";

TEST(CompileTerrain, ThePositionMovesTheGridAndItsHeights) {
  const test::TempDir dir;
  ScenarioSpec spec = rocks_only();
  BodySpec t;
  t.name = "slope";
  t.shape = BodyShapeSpec::Terrain;
  t.material = "soil";
  t.position = Vec3(-100.0, -200.0, 5.0);
  t.grid = "small.asc";
  t.grid_path = dir.write("small.asc", kSmallGrid);
  spec.bodies.push_back(t);
  const Model m = compile(spec).model;
  ASSERT_EQ(m.terrains.size(), 1U);
  EXPECT_EQ(m.bodies[1].shape, BodyShape::Terrain);
  EXPECT_EQ(m.bodies[1].terrain, 0);
  EXPECT_FALSE(m.bodies[1].free);
  const HeightGrid& g = m.terrains[0];
  EXPECT_EQ(g.columns, 4);
  EXPECT_EQ(g.rows, 3);
  EXPECT_EQ(g.spacing, 2.0);
  EXPECT_EQ(g.x0, 1.0);  // 100 + 2/2 - 100
  EXPECT_EQ(g.y0, 1.0);
  EXPECT_EQ(g.height_of(0, 2), 1.0 + 5.0);   // the north-west value
  EXPECT_EQ(g.height_of(3, 2), 4.0 + 5.0);
  EXPECT_EQ(g.height_of(0, 0), 9.0 + 5.0);   // the south-west value
  EXPECT_EQ(g.height_of(3, 0), 12.0 + 5.0);
  EXPECT_EQ(g.height_of(1, 1), 6.0 + 5.0);
}

// The errors of terrain scenarios, read from files as a user has them: each names the file, the
// line and the key.
class TerrainFile : public ::testing::Test {
 protected:
  // The scenario `text` and the grid `grid` in the folder; the error of compiling it.
  InputError error_of(const std::string& text, const std::string& grid) {
    dir_.write("dem.asc", grid);
    path_ = dir_.write("rocks.toml", text);
    return compile_error(parse_scenario_file(path_));
  }
  test::TempDir dir_;
  std::string path_;
};

// 6 x 6 vertices 1 m apart from (0, 0), flat at z = 0; NODATA at vertex (3, 3) when asked.
std::string flat_grid(bool hole) {
  std::string out = "ncols 6\nnrows 6\nxllcenter 0\nyllcenter 0\ncellsize 1\nNODATA_value -9999\n";
  for (int r = 0; r < 6; ++r) {
    for (int i = 0; i < 6; ++i) out += (hole && r == 6 - 1 - 3 && i == 3) ? "-9999 " : "0 ";
    out += "\n";
  }
  return out;
}

// A terrain and a free rock (and `more`): the rock's position is the one to edit.
std::string terrain_scenario(const std::string& rock_position, const std::string& more = "") {
  return "[simulation]\nduration = 0.001\n\n"
         "[[bodies]]\nname = \"ground\"\nshape = \"terrain\"\nmaterial = \"soil\"\n"
         "position = [0, 0, 0]\ngrid = \"dem.asc\"\n\n"
         "[[bodies]]\nname = \"rock\"\nshape = \"sphere\"\nmaterial = \"granite\"\n"
         "position = " + rock_position + "\nradius = 0.4\nmotion = \"free\"\ndensity = 2700\n\n" +
         more +
         "[[contact_laws]]\nmaterials = [\"granite\", \"soil\"]\nlaw = \"linear\"\nstiffness = 1e7\n";
}

void expect_at(const InputError& e, const std::string& file, int line, const std::string& key,
               const std::string& part) {
  EXPECT_EQ(e.where().file, file);
  EXPECT_EQ(e.where().line, line) << e.what();
  EXPECT_EQ(e.key(), key) << e.what();
  EXPECT_THAT(e.what(), HasSubstr(part));
}

TEST_F(TerrainFile, ARockOverAHoleOfTheGrid) {
  const std::string text = terrain_scenario("[3, 3, 2]");
  expect_at(error_of(text, flat_grid(true)), path_, test::line_of(text, "position = [3, 3, 2]"),
            "bodies[1].position",
            "body \"rock\" at (3, 3) is over a cell of terrain \"ground\" without data "
            "(NODATA_value in dem.asc)");
  // A clump whose centre of mass is over data, one of its spheres over the hole.
  const std::string clump =
      replaced(replaced(text, "shape = \"sphere\"", "shape = \"clump\""), "radius = 0.4",
               "spheres = [[-1, 0, 0, 0.3], [0, 0, 0, 0.3], [1.5, 0, 0, 0.3]]");
  const std::string moved = replaced(clump, "[3, 3, 2]", "[1.5, 3, 2]");
  expect_at(error_of(moved, flat_grid(true)), path_, test::line_of(moved, "position = [1.5, 3, 2]"),
            "bodies[1].position", "sphere 2 of body \"rock\" at (3, 3) is over a cell");
  // Away from the hole it compiles.
  dir_.write("dem.asc", flat_grid(true));
  EXPECT_NO_THROW(compile(parse_scenario_file(dir_.write("ok.toml", terrain_scenario("[1, 1, 2]")))));
}

TEST_F(TerrainFile, ARockWithItsCentreBelowTheTerrain) {
  const std::string text = terrain_scenario("[2.5, 2, -0.1]");
  expect_at(error_of(text, flat_grid(false)), path_, test::line_of(text, "position = [2.5"),
            "bodies[1].position",
            "body \"rock\" has its centre at z = -0.1 m, below terrain \"ground\" (z = 0 m there)");
}

TEST_F(TerrainFile, ARockReachingBeyondTheEdgeOfTheGrid) {
  const std::string text = terrain_scenario("[0.2, 2, 1]");
  expect_at(error_of(text, flat_grid(false)), path_, test::line_of(text, "position = [0.2"),
            "bodies[1].position",
            "body \"rock\" at (0.2, 2) reaches beyond the edge of terrain \"ground\" (its grid "
            "dem.asc covers x in [0, 5], y in [0, 5] m)");
}

TEST_F(TerrainFile, AStemNodeBelowTheTerrain) {
  const std::string stem =
      "[materials.spruce]\nyoungs_modulus = 13e9\ndensity = 900\nmodulus_of_rupture = 50e6\n"
      "elastic_limit = 30e6\n\n"
      "[[stems]]\nname = \"log\"\nmaterial = \"spruce\"\nstart = [1, 1, -0.2]\nend = [4, 1, -0.2]\n"
      "diameter = 0.2\nsegments = 6\n\n";
  const std::string text = terrain_scenario("[3, 3, 2]", stem);
  expect_at(error_of(text, flat_grid(false)), path_, test::line_of(text, "start = [1, 1, -0.2]"),
            "stems[0].start",
            "node 0 of stem \"log\" has its centre at z = -0.2 m, below terrain \"ground\"");
}

TEST_F(TerrainFile, AGridFileThatDoesNotExist) {
  const std::string text = replaced(terrain_scenario("[3, 3, 2]"), "dem.asc", "dme.asc");
  const InputError e = error_of(text, flat_grid(false));
  expect_at(e, path_, test::line_of(text, "grid = "), "bodies[0].grid",
            "cannot read ESRI grid '" + (dir_.path() / "dme.asc").string() + "'");
  EXPECT_THAT(e.what(), HasSubstr("No such file"));
}

TEST_F(TerrainFile, AMalformedGridIsReportedAtItsOwnLine) {
  std::string grid = flat_grid(false);
  grid = replaced(grid, "0 0 0 0 0 0 \n0 0 0 0 0 0 \n",
                  "0 0 0 0 0 0 \n0 0 x 0 0 0 \n");  // the 8th line
  const InputError e = error_of(terrain_scenario("[3, 3, 2]"), grid);
  EXPECT_EQ(e.where().file, (dir_.path() / "dem.asc").string());
  EXPECT_EQ(e.where().line, 8);
  EXPECT_EQ(e.where().column, 5);
  EXPECT_THAT(e.what(), HasSubstr("value 'x' (row 2 from the top, column 3) is not a number"));
}

// --- Geometry and masses --------------------------------------------------------------------

TEST(CompileGeometry, TaperedStemHasLinearlyVaryingNodeRadii) {
  ScenarioSpec spec = beam();
  StemSpec& s = spec.stems[0];
  s.diameter.reset();
  s.base_diameter = 0.10;
  s.top_diameter = 0.06;
  s.end = Vec3(2.0, 0.0, 0.0);
  s.segments = 8;
  const CompiledScenario sc = compile(spec);
  const Model& m = sc.model;
  ASSERT_EQ(m.node_count(), 9);
  for (int k = 0; k <= 8; ++k) {
    const double expected = 0.05 + (0.03 - 0.05) * k / 8.0;
    EXPECT_NEAR(m.node_radius[k], expected, 1e-15) << "node " << k;
    EXPECT_NEAR(m.node_initial_position[k].x(), 2.0 * k / 8.0, 1e-15);
  }
  // Each bond has the mean radius of its two nodes.
  for (int k = 0; k < 8; ++k)
    EXPECT_NEAR(m.bonds[k].radius, 0.5 * (m.node_radius[k] + m.node_radius[k + 1]), 1e-15);
}

// The lumped mass of a segment is rho pi rbar^2 l0 with rbar the segment's mean radius: the
// midpoint rule for the frustum, short of the frustum's rho pi l0 (ra^2 + ra rb + rb^2) / 3 by
// rho pi l0 (ra - rb)^2 / 12. Summed over n equal segments of a linear taper from r_b to r_t:
//   mass = rho pi L [(r_b^2 + r_b r_t + r_t^2) / 3 - (r_t - r_b)^2 / (12 n^2)].
TEST(CompileGeometry, TaperedStemMassIsTheMidpointRuleOfTheFrustum) {
  const double rho = validation_wood().density, length = 2.0, rb = 0.05, rt = 0.03;
  for (int n : {1, 3, 8, 50}) {
    SCOPED_TRACE(fmt::format("{} segments", n));
    ScenarioSpec spec = beam();
    StemSpec& s = spec.stems[0];
    s.diameter.reset();
    s.base_diameter = 2.0 * rb;
    s.top_diameter = 2.0 * rt;
    s.end = Vec3(length, 0.0, 0.0);
    s.segments = n;
    const CompiledScenario sc = compile(spec);
    double total = 0.0;
    for (double mass : sc.model.node_mass) total += mass;
    const double frustum = rho * kPi * length * (rb * rb + rb * rt + rt * rt) / 3.0;
    const double deficit = rho * kPi * length * (rt - rb) * (rt - rb) / (12.0 * n * n);
    EXPECT_LT(relative(total, frustum - deficit), 1e-12);
    // So it tends to the frustum's mass as 1/n^2.
    EXPECT_LT(total, frustum);
    EXPECT_LT(relative(total, frustum), 1.0 / (n * n));
    // Half of each segment goes to each of its end nodes.
    const double r0 = 0.5 * (sc.model.node_radius[0] + sc.model.node_radius[1]);
    EXPECT_LT(relative(sc.model.node_mass[0], 0.5 * rho * kPi * r0 * r0 * length / n), 1e-12);
  }
}

TEST(CompileGeometry, UniformStemMassIsDensityTimesCylinderVolume) {
  const CompiledScenario sc = compile(beam());
  double total = 0.0;
  for (double mass : sc.model.node_mass) total += mass;
  EXPECT_LT(relative(total, validation_wood().density * kPi * 0.04 * 0.04 * 1.0), 1e-12);
}

TEST(CompileGeometry, DirectionAndLengthGiveTheSameStemAsEnd) {
  ScenarioSpec spec = beam();
  StemSpec& s = spec.stems[0];
  s.end.reset();
  s.start = Vec3(1.0, 2.0, 3.0);
  s.direction = Vec3(0.0, 3.0, 4.0);  // not a unit vector
  s.length = 2.5;
  const CompiledScenario sc = compile(spec);
  const Vec3 last = sc.model.node_initial_position.back();
  EXPECT_NEAR((last - Vec3(1.0, 2.0 + 1.5, 3.0 + 2.0)).norm(), 0.0, 1e-14);
  EXPECT_DOUBLE_EQ(sc.model.stems[0].length, 2.5);
}

struct RoundingCase {
  double segment_length;
  int segments;  // round(1 m / segment_length), at least 1
};

class SegmentLengthRounding : public ::testing::TestWithParam<RoundingCase> {};

TEST_P(SegmentLengthRounding, RoundsToNearestSegmentCountAtLeastOne) {
  ScenarioSpec spec = beam();
  spec.stems[0].segments.reset();
  spec.stems[0].segment_length = GetParam().segment_length;
  const CompiledScenario sc = compile(spec);
  EXPECT_EQ(sc.model.bond_count(), GetParam().segments);
  EXPECT_EQ(sc.model.stems[0].node_count, GetParam().segments + 1);
  EXPECT_NEAR(sc.model.bonds[0].rest_length, 1.0 / GetParam().segments, 1e-15);
}

INSTANTIATE_TEST_SUITE_P(CompileGeometry, SegmentLengthRounding,
                         ::testing::Values(RoundingCase{0.3, 3},     // 3.33 -> 3
                                           RoundingCase{0.28, 4},    // 3.57 -> 4
                                           RoundingCase{0.22, 5},    // 4.55 -> 5
                                           RoundingCase{0.05, 20},   // exact
                                           RoundingCase{0.045, 22},  // 22.2 -> 22
                                           RoundingCase{0.7, 1},     // 1.43 -> 1
                                           RoundingCase{5.0, 1}));   // 0.2 -> 0 -> at least 1

// --- Node selectors -------------------------------------------------------------------------

TEST(CompileSelectors, AtOneHalfSelectsTheMiddleNodeOfTheRightStem) {
  ScenarioSpec spec = beam();
  StemSpec second = straight_stem("second", 2.0, 0.05, 20);
  second.start = Vec3(0.0, 1.0, 0.0);
  second.end = Vec3(2.0, 1.0, 0.0);
  spec.stems.push_back(second);
  const CompiledScenario sc = compile(spec);
  const Model& m = sc.model;
  const NodeIndex first_of_second = m.stems[1].first_node;
  EXPECT_EQ(first_of_second, 21);
  EXPECT_EQ(resolve_node(m, at_of("beam", 0.5), "probe"), 10);
  EXPECT_EQ(resolve_node(m, at_of("second", 0.5), "probe"), first_of_second + 10);
  EXPECT_NEAR(m.node_initial_position[first_of_second + 10].x(), 1.0, 1e-15);
  EXPECT_EQ(resolve_node(m, at_of("second", 0.0), "probe"), first_of_second);
  EXPECT_EQ(resolve_node(m, at_of("second", 1.0), "probe"), first_of_second + 20);
  // The nearest node: 0.26 of 20 segments is 5.2 -> node 5.
  EXPECT_EQ(resolve_node(m, at_of("beam", 0.26), "probe"), 5);
}

TEST(CompileSelectors, NegativeNodeIndexCountsFromTheEnd) {
  const CompiledScenario sc = compile(beam());
  EXPECT_EQ(resolve_node(sc.model, node_of("beam", -1), "k"), 20);
  EXPECT_EQ(resolve_node(sc.model, node_of("beam", -21), "k"), 0);
}

TEST(CompileSelectors, OutOfRangeNodeOrUnknownStemIsInputErrorNamingTheKey) {
  const CompiledScenario sc = compile(beam());
  try {
    resolve_node(sc.model, node_of("beam", 21), "supports[3]");
    ADD_FAILURE() << "node 21 of 21 nodes accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "supports[3].node");
  }
  try {
    resolve_node(sc.model, node_of("trunk", 0), "loads[0]");
    ADD_FAILURE() << "unknown stem accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "loads[0].stem");
  }
}

TEST(CompileSelectors, ProbeAtHalfIsTheMiddleNodeWithUnitDirectionAndItsLoads) {
  ScenarioSpec spec = beam();
  LoadSpec load;
  load.node = node_of("beam", 10);
  load.force = Vec3(0.0, 0.0, -1.0);
  spec.loads.push_back(load);
  spec.supports.push_back(support(node_of("beam", 10), {Dof::Y}));
  ProbeSpec probe;
  probe.node = at_of("beam", 0.5);
  probe.direction = Vec3(0.0, 0.0, -2.0);
  spec.output.probe = probe;
  const CompiledScenario sc = compile(spec);
  ASSERT_TRUE(sc.probe);
  EXPECT_EQ(sc.probe->node, 10);
  EXPECT_NEAR((sc.probe->direction - Vec3(0.0, 0.0, -1.0)).norm(), 0.0, 1e-15);
  ASSERT_GE(sc.probe->constrained_index, 0);
  const auto index = static_cast<std::size_t>(sc.probe->constrained_index);
  EXPECT_EQ(sc.model.constrained_nodes[index].node, 10);
  EXPECT_EQ(sc.probe->loads, std::vector<int>{0});
}

// --- Supports and motions -------------------------------------------------------------------

TEST(CompileConstraints, MotionOnADofFixedBySupportIsInputErrorNamingMotionsDof) {
  ScenarioSpec spec = beam();
  spec.supports.push_back(support(node_of("beam", 10), {Dof::Z}));
  spec.motions.push_back(motion(at_of("beam", 0.5), Dof::Z));  // the same node, by `at`
  const InputError e = compile_error(spec);
  EXPECT_EQ(e.key(), "motions[0].dof");
  EXPECT_THAT(e.what(), HasSubstr("motions[0].dof"));
}

TEST(CompileConstraints, MotionOnAClampedNodeIsInputError) {
  ScenarioSpec spec = beam();
  spec.supports.push_back(support(node_of("beam", 0), kAll));
  spec.motions.push_back(motion(node_of("beam", 0), Dof::RY));
  EXPECT_EQ(compile_error(spec).key(), "motions[0].dof");
}

TEST(CompileConstraints, SecondMotionOnTheSameDofIsInputErrorNamingIt) {
  ScenarioSpec spec = beam();
  spec.motions.push_back(motion(node_of("beam", 5), Dof::Z));
  spec.motions.push_back(motion(node_of("beam", 5), Dof::Z));
  EXPECT_EQ(compile_error(spec).key(), "motions[1].dof");
}

TEST(CompileConstraints, MotionOnAnotherDofOfASupportedNodeSharesItsConstrainedNode) {
  ScenarioSpec spec = beam();
  spec.supports.push_back(support(node_of("beam", 10), {Dof::Y}));
  spec.motions.push_back(motion(node_of("beam", 10), Dof::Z));
  const CompiledScenario sc = compile(spec);
  ASSERT_EQ(sc.model.constrained_nodes.size(), 1u);
  const ConstrainedNode& c = sc.model.constrained_nodes[0];
  EXPECT_EQ(c.node, 10);
  EXPECT_EQ(c.mask, (1u << 1) | (1u << 2));
  EXPECT_EQ(c.motion[2], 0);
  EXPECT_EQ(c.motion[1], -1);
}

// --- Anchors and cables ---------------------------------------------------------------------

AnchorSpec anchor(NodeSelectorSpec node, double stiffness = 2e5) {
  AnchorSpec a;
  a.node = std::move(node);
  a.stiffness = stiffness;
  a.yield_moment = 2e4;
  a.plastic_stiffness = 1e4;
  a.failure_rotation = 0.3;
  return a;
}

TEST(CompileStructures, AnchorsAndCablesReachTheModelAndTheState) {
  ScenarioSpec spec = beam();
  spec.anchors.push_back(anchor(at_of("beam", 0.25)));
  CableSpec fixed;
  fixed.node = node_of("beam", -1);
  fixed.anchor_point = Vec3(1.0, 0.0, 0.3);
  fixed.stiffness = 1e5;
  fixed.breaking_force = 5e4;
  spec.cables.push_back(fixed);
  CableSpec joined;
  joined.node = node_of("beam", 2);
  NodeSelectorSpec to = node_of("beam", 12);
  to.key_prefix = "to_";
  joined.to = to;
  joined.stiffness = 2e5;
  joined.breaking_force = 3e4;
  joined.rest_length = 0.4;
  spec.cables.push_back(joined);
  const CompiledScenario sc = compile(spec);
  const Model& m = sc.model;
  ASSERT_EQ(m.anchors.size(), 1u);
  EXPECT_EQ(m.anchors[0].node, 5);
  EXPECT_EQ(m.anchors[0].law.stiffness, 2e5);
  EXPECT_EQ(m.anchors[0].law.yield_moment, 2e4);
  EXPECT_EQ(m.anchors[0].law.plastic_stiffness, 1e4);
  EXPECT_EQ(m.anchors[0].law.failure_rotation, 0.3);
  EXPECT_TRUE(m.constrained_nodes.empty()) << "an anchor is not a ConstrainedNode";
  ASSERT_EQ(m.cables.size(), 2u);
  EXPECT_EQ(m.cables[0].node, 20);
  EXPECT_EQ(m.cables[0].to_node, -1);
  EXPECT_EQ(m.cables[0].anchor_point, Vec3(1.0, 0.0, 0.3));
  EXPECT_DOUBLE_EQ(m.cables[0].rest_length, 0.3);  // the initial distance from (1, 0, 0)
  EXPECT_EQ(m.cables[1].node, 2);
  EXPECT_EQ(m.cables[1].to_node, 12);
  EXPECT_EQ(m.cables[1].rest_length, 0.4);
  // The state starts intact, at rest, with the envelope at the yield moment.
  const State& s = sc.initial_state;
  ASSERT_EQ(s.anchors.size(), 1u);
  EXPECT_EQ(s.anchors[0].law.envelope, 2e4);
  EXPECT_FALSE(s.anchors[0].law.released);
  EXPECT_EQ(s.anchors[0].released_time, -1.0);
  EXPECT_EQ(s.anchors[0].yield_time, -1.0);
  ASSERT_EQ(s.cables.size(), 2u);
  EXPECT_EQ(s.cables[0].force, 0.0);
  EXPECT_EQ(s.cables[1].broken_time, -1.0);
}

TEST(CompileStructures, AnchorsAndCablesEnterTheStabilityLimit) {
  // A stiff anchor on node 5: omega_max^2 >= k / I_t there; a stiff cable on node 20: >= k / m.
  ScenarioSpec with_anchor = beam();
  with_anchor.anchors.push_back(anchor(node_of("beam", 5), 1e12));
  const CompiledScenario a = compile(with_anchor);
  EXPECT_GE(a.stability.omega_max, std::sqrt(1e12 / a.model.node_inertia_transverse[5]));
  EXPECT_EQ(a.stability.governing_node, 5);
  EXPECT_EQ(a.stability.governing_mode, "bending rotation");
  ScenarioSpec with_cable = beam();
  CableSpec c;
  c.node = node_of("beam", -1);
  c.anchor_point = Vec3(1.0, 0.0, 1.0);
  c.stiffness = 1e12;
  c.breaking_force = 1e6;
  with_cable.cables.push_back(c);
  const CompiledScenario b = compile(with_cable);
  EXPECT_GE(b.stability.omega_max, std::sqrt(1e12 / b.model.node_mass[20]));
  EXPECT_EQ(b.stability.governing_node, 20);
  EXPECT_EQ(b.stability.governing_mode, "axial");
  // Without them, the limit of the beam alone, well above.
  EXPECT_LT(compile(beam()).stability.omega_max, 0.1 * b.stability.omega_max);
}

TEST(CompileStructures, AnAnchoredNodeIsHeldAtRestFromTheStart) {
  ScenarioSpec spec = beam();
  spec.anchors.push_back(anchor(node_of("beam", 0)));
  InitialVelocitySpec iv;
  iv.stem = "beam";
  iv.velocity = Vec3(0.0, 0.0, 0.05);
  spec.initial_velocities.push_back(iv);
  const CompiledScenario sc = compile(spec);
  EXPECT_EQ(sc.initial_state.velocity[0], Vec3::Zero()) << "held by its anchor";
  EXPECT_EQ(sc.initial_state.velocity[1], Vec3(0.0, 0.0, 0.05));
}

// --- Time step ------------------------------------------------------------------------------

TEST(CompileTimeStep, AutomaticStepIsTheSafetyFractionOfTheStabilityLimit) {
  ScenarioSpec spec = beam();
  spec.simulation.time_step_safety = 0.3;
  const CompiledScenario sc = compile(spec);
  EXPECT_TRUE(sc.automatic_time_step);
  ASSERT_GT(sc.stability.critical_time_step, 0.0);
  EXPECT_DOUBLE_EQ(sc.model.time_step, 0.3 * sc.stability.critical_time_step);
  // The fewest steps that cover the duration.
  const double dt = sc.model.time_step, duration = spec.simulation.duration;
  EXPECT_GE(static_cast<double>(sc.step_count) * dt, duration * (1.0 - 1e-9));
  EXPECT_LT(static_cast<double>(sc.step_count - 1) * dt, duration);
  EXPECT_DOUBLE_EQ(sc.history_interval, spec.simulation.duration / 2000.0);
}

TEST(CompileTimeStep, StepAtOrAboveTheStabilityLimitIsInputErrorGivingTheLimit) {
  const double limit = compile(beam()).stability.critical_time_step;
  for (double factor : {1.0, 1.5, 100.0}) {
    SCOPED_TRACE(factor);
    ScenarioSpec spec = beam();
    spec.simulation.time_step = factor * limit;
    const InputError e = compile_error(spec);
    EXPECT_EQ(e.key(), "simulation.time_step");
    EXPECT_THAT(e.what(), HasSubstr("stability limit"));
    EXPECT_THAT(e.what(), HasSubstr(fmt::format("{:.6g}", limit)));
    // What to use is the limit itself, not the automatic step (a fraction of it).
    EXPECT_THAT(e.what(), HasSubstr(fmt::format("use a step below {:.6g} s", limit)));
    EXPECT_THAT(e.what(), HasSubstr(fmt::format("automatic step ({:.6g} s: time_step_safety",
                                                spec.simulation.time_step_safety * limit)));
  }
}

TEST(CompileTimeStep, StepJustBelowTheStabilityLimitIsAccepted) {
  const double limit = compile(beam()).stability.critical_time_step;
  ScenarioSpec spec = beam();
  spec.simulation.time_step = 0.99 * limit;
  const CompiledScenario sc = compile(spec);
  EXPECT_FALSE(sc.automatic_time_step);
  EXPECT_DOUBLE_EQ(sc.model.time_step, 0.99 * limit);
}

// A run that cannot be carried out as written is refused before it starts, naming the numbers
// (it used to report success after 0 steps, or plan a step count that overflowed).
TEST(CompileTimeStep, ADurationShorterThanOneStepIsInputErrorNamingTheStep) {
  ScenarioSpec spec = beam();
  const double dt = compile(spec).model.time_step;
  spec.simulation.duration = 0.5 * dt;
  const InputError e = compile_error(spec);
  EXPECT_EQ(e.key(), "simulation.duration");
  EXPECT_THAT(e.what(), HasSubstr(fmt::format("shorter than one time step ({:.6g} s", dt)));
  spec.simulation.duration = dt;  // one step exactly
  EXPECT_EQ(compile(spec).step_count, 1);
}

TEST(CompileTimeStep, MoreStepsThanADoubleCountsIsInputErrorNamingTheCount) {
  ScenarioSpec spec = beam();
  spec.simulation.time_step = 1e-300;  // [s] below the limit, 1e297 steps for a 1 ms run
  const InputError e = compile_error(spec);
  EXPECT_EQ(e.key(), "simulation.duration");
  EXPECT_THAT(e.what(), HasSubstr(fmt::format("{:.6g} steps", std::ceil(spec.simulation.duration / 1e-300))));
}

TEST(CompileTimeStep, AbsurdMaterialsAreRefusedByTheirStepNotRunInZeroSteps) {
  ScenarioSpec spec = beam();
  spec.materials[0].density = 1e-320;  // [kg/m^3] subnormal: node masses round to 0, dt to 0
  InputError e = compile_error(spec);
  EXPECT_THAT(e.what(), HasSubstr("the automatic time step came out as 0 s"));
  EXPECT_THAT(e.what(), HasSubstr("density"));
  spec = beam();
  spec.materials[0].youngs_modulus = 1e300;  // [Pa] dt about 1e-150 s
  e = compile_error(spec);
  EXPECT_EQ(e.key(), "simulation.duration");
  EXPECT_THAT(e.what(), HasSubstr("more than the 4.5036e+15 a run can count"));
}

// --- Initial state --------------------------------------------------------------------------

TEST(CompileInitialState, InitialVelocityOfAStemSetsEveryFreeNodeAndSparesBlockedDofs) {
  ScenarioSpec spec = beam();
  spec.supports.push_back(support(node_of("beam", 0), kAll));
  InitialVelocitySpec iv;
  iv.stem = "beam";
  iv.velocity = Vec3(0.0, 0.0, 0.05);
  spec.initial_velocities.push_back(iv);
  const CompiledScenario sc = compile(spec);
  const State& s = sc.initial_state;
  EXPECT_EQ(s.velocity[0], Vec3::Zero()) << "the clamped node stays at rest";
  for (int k = 1; k <= 20; ++k) EXPECT_EQ(s.velocity[k], Vec3(0.0, 0.0, 0.05)) << "node " << k;
  // Kinetic energy of the free nodes, 1/2 m v^2.
  double mass = 0.0;
  for (int k = 1; k <= 20; ++k) mass += sc.model.node_mass[k];
  EXPECT_LT(relative(s.initial_energy, 0.5 * mass * 0.05 * 0.05), 1e-12);
}

TEST(CompileInitialState, InitialVelocityOfOneNodeSetsOnlyThatNode) {
  ScenarioSpec spec = beam();
  InitialVelocitySpec iv;
  iv.stem = "beam";
  iv.node = node_of("beam", -1);
  iv.velocity = Vec3(0.1, 0.0, 0.0);
  spec.initial_velocities.push_back(iv);
  const CompiledScenario sc = compile(spec);
  for (int k = 0; k < 20; ++k) EXPECT_EQ(sc.initial_state.velocity[k], Vec3::Zero());
  EXPECT_EQ(sc.initial_state.velocity[20], Vec3(0.1, 0.0, 0.0));
}

}  // namespace
}  // namespace stemdem

namespace stemdem {
namespace {

// A settling would move the nodes a prescribed motion starts from: refused, at settling_time.
TEST(CompileSettling, RefusedWithPrescribedMotions) {
  const std::string text = R"([simulation]
duration = 0.01
settling_time = 0.5

[materials.wood]
youngs_modulus = 10e9
density = 800
modulus_of_rupture = 50e6
elastic_limit_ratio = 0.6

[[stems]]
name = "beam"
material = "wood"
start = [0, 0, 0]
end = [1, 0, 0]
diameter = 0.05
segments = 4

[[motions]]
stem = "beam"
node = 0
dof = "z"
velocity = { times = [0], values = [0.1] }
)";
  const InputError e = test::error_of([&] { compile(parse_scenario(text, "s.toml")); }, text);
  EXPECT_EQ(e.key(), "simulation.settling_time");
  EXPECT_EQ(e.where().line, test::line_of(text, "settling_time"));
  EXPECT_THAT(e.what(), ::testing::HasSubstr("got 0.5 s with 1 [[motions]] entry, expected no settling"));
}

}  // namespace
}  // namespace stemdem
