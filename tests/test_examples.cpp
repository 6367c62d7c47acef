// Tests of the example scenarios in examples/: every file there (listed at run time, so a new
// example is covered without touching this file) reads, compiles and runs; the examples with a
// closed-form answer reproduce it, computed here from the example's own inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "physics/step.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/default_scenario.hpp"
#include "scenario/parse.hpp"
#include "validation/cases.hpp"

#include "test_support.hpp"

namespace stemdem {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

using test::examples_dir;
using test::read_text;

// The scenarios of examples/ and examples/rockfall/ (examples/calibration/ holds experiments).
std::vector<fs::path> example_files() {
  std::vector<fs::path> out;
  for (const fs::path& folder : {examples_dir(), examples_dir() / "rockfall"})
    for (const fs::directory_entry& e : fs::directory_iterator(folder))
      if (e.is_regular_file() && e.path().extension() == ".toml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

ScenarioSpec read_example(const std::string& name) {
  return parse_scenario_file((examples_dir() / name).string());
}

// --- Inputs of an example, as beam theory needs them ------------------------------------------

struct Beam {
  double length, area, inertia, radius;
  double e, g, kappa, rho, mor, sigma_el;
};

const MaterialSpec& material_of(const ScenarioSpec& spec, const StemSpec& stem) {
  for (const MaterialSpec& m : spec.materials)
    if (m.name == stem.material) return m;
  throw std::runtime_error("no material " + stem.material);
}

Beam beam_of(const ScenarioSpec& spec) {
  const StemSpec& s = spec.stems.at(0);
  const MaterialSpec& m = material_of(spec, s);
  Beam b{};
  b.length = s.end ? (*s.end - s.start).norm() : s.length.value();
  b.radius = 0.5 * s.diameter.value();  // the examples with a formula are not tapered
  b.area = kPi * b.radius * b.radius;
  b.inertia = kPi * std::pow(b.radius, 4) / 4.0;
  b.e = m.youngs_modulus;
  b.g = m.shear_modulus.value_or(m.youngs_modulus / 16.0);  // documented default
  b.kappa = m.shear_factor;
  b.rho = m.density;
  b.mor = m.modulus_of_rupture;
  b.sigma_el = m.elastic_limit ? *m.elastic_limit : *m.elastic_limit_ratio * m.modulus_of_rupture;
  return b;
}

// The full value of the (single) load of a static example: force times the last ramp value.
Vec3 full_load(const ScenarioSpec& spec) {
  const LoadSpec& l = spec.loads.at(0);
  return l.force * (l.ramp ? l.ramp->values.back() : 1.0);
}

bool is_elastic_everywhere(const State& s) {
  for (const BondState& b : s.bonds)
    if (b.bending.yielded || b.bending.broken) return false;
  return true;
}

// --- Every example -----------------------------------------------------------------------------

TEST(Examples, DirectoryHoldsTheDocumentedExamples) {
  std::vector<std::string> names;
  for (const fs::path& p : example_files()) names.push_back(p.filename().string());
  for (const char* expected : {"three_point_bending.toml", "cantilever_tip_load.toml",
                               "simply_supported_central_load.toml", "free_vibration.toml",
                               "single_bond_cyclic.toml", "drop_weight_impact.toml"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
}

TEST(Examples, EveryExampleParsesCompilesAndRunsToItsEnd) {
  const std::vector<fs::path> files = example_files();
  ASSERT_FALSE(files.empty());
  for (const fs::path& path : files) {
    SCOPED_TRACE(path.string());
    ScenarioSpec spec;
    ASSERT_NO_THROW(spec = parse_scenario_file(path.string()));
    CompiledScenario sc;
    ASSERT_NO_THROW(sc = compile(spec));
    EXPECT_GT(sc.step_count, 0);
    RunResult r;
    ASSERT_NO_THROW(r = run(sc));
    // Either the whole duration, or stopped after a failure as the scenario asked.
    if (r.stopped_after_failure) {
      ASSERT_TRUE(spec.simulation.stop_after_failure);
      EXPECT_FALSE(r.final_state.failures.empty());
    } else {
      EXPECT_EQ(r.steps, sc.step_count);
      EXPECT_GE(r.end_time, spec.simulation.duration * (1.0 - 1e-9));
    }
    EXPECT_GE(r.history.row_count(), 10u);
    for (double v : r.history.values) ASSERT_TRUE(std::isfinite(v));
  }
}

TEST(Examples, EveryExampleUsesFreshConiferWoodProperties) {
  // Fresh (green) conifer wood: MOE 10.6-15.6 GPa, MOR 43-59 MPa, density about 800-1000 kg/m^3.
  for (const fs::path& path : example_files()) {
    SCOPED_TRACE(path.string());
    const ScenarioSpec spec = parse_scenario_file(path.string());
    if (spec.stems.empty()) continue;  // a rock on a terrain: no wood
    ASSERT_FALSE(spec.materials.empty());
    for (const MaterialSpec& m : spec.materials) {
      SCOPED_TRACE(m.name);
      EXPECT_GE(m.youngs_modulus, 10.6e9);
      EXPECT_LE(m.youngs_modulus, 15.6e9);
      EXPECT_GE(m.modulus_of_rupture, 43e6);
      EXPECT_LE(m.modulus_of_rupture, 59e6);
      EXPECT_GE(m.density, 800.0);
      EXPECT_LE(m.density, 1000.0);
    }
  }
}

TEST(Examples, BuiltInDefaultIsByteIdenticalToFelledLogsStopExampleAndItsTerrain) {
  const std::string file = read_text(examples_dir() / "rockfall" / "felled_logs_stop.toml");
  ASSERT_FALSE(file.empty());
  EXPECT_EQ(std::string(default_scenario_toml()), file);
  const std::string grid = read_text(examples_dir() / "rockfall" / "terrain.asc");
  ASSERT_FALSE(grid.empty());
  ASSERT_EQ(default_scenario_files().size(), 1u);
  EXPECT_EQ(default_scenario_files()[0].name, "terrain.asc");
  EXPECT_EQ(std::string(default_scenario_files()[0].text), grid);
  // Where the default's relative path 'terrain.asc' resolves to, and nothing else.
  EXPECT_EQ(std::string(built_in_file("<built-in>/examples/rockfall/terrain.asc").value()), grid);
  EXPECT_FALSE(built_in_file("terrain.asc").has_value()) << "a file on disk is not a built-in one";
}

TEST(Examples, BuiltInDefaultParsesAndCompilesWithItsBuiltInTerrain) {
  const ScenarioSpec spec = parse_scenario(default_scenario_toml(), kDefaultScenarioName);
  EXPECT_EQ(spec.file, kDefaultScenarioName);
  ASSERT_EQ(spec.structures.size(), 1u);
  // The same model as the example file read from disk (its grid read from the folder).
  const std::string path = (examples_dir() / "rockfall" / "felled_logs_stop.toml").string();
  const CompiledScenario from_disk = compile(parse_scenario(read_text(path), path));
  const CompiledScenario sc = compile(spec);
  EXPECT_EQ(sc.model.stems.size(), 9u) << "3 logs and 6 stumps";
  EXPECT_EQ(sc.model.bond_count(), from_disk.model.bond_count());
  ASSERT_EQ(sc.model.terrains.size(), 1u);
  EXPECT_EQ(sc.model.terrains[0].height, from_disk.model.terrains[0].height);
  EXPECT_EQ(sc.initial_state.position, from_disk.initial_state.position) << "the same settled state";
  EXPECT_TRUE(sc.verdict.has_value());
  EXPECT_GT(sc.step_count, 0);
}

// --- Closed-form answers -----------------------------------------------------------------------

TEST(Examples, CantileverTipDeflectionMatchesTimoshenkoWithinOnePercent) {
  const ScenarioSpec spec = read_example("cantilever_tip_load.toml");
  const Beam b = beam_of(spec);
  const double force = full_load(spec).norm();
  ASSERT_GT(force, 0.0);
  // Timoshenko cantilever: bending F L^3 / (3 E I) plus shear F L / (kappa G A).
  const double expected = force * std::pow(b.length, 3) / (3.0 * b.e * b.inertia) +
                          force * b.length / (b.kappa * b.g * b.area);

  const CompiledScenario sc = compile(spec);
  ASSERT_TRUE(sc.probe);
  EXPECT_EQ(sc.probe->node, sc.model.node_count() - 1) << "the probe is at the tip";
  const RunResult r = run(sc);
  EXPECT_TRUE(is_elastic_everywhere(r.final_state)) << "the formula is elastic";
  const double deflection = r.history.series("deflection").back();
  EXPECT_NEAR(deflection, expected, 0.01 * expected);
  // Settled: the probe reads the whole tip force.
  EXPECT_NEAR(r.history.series("load").back(), force, 1e-9 * force);
}

TEST(Examples, SimplySupportedMidSpanDeflectionMatchesTimoshenkoWithinOnePercent) {
  const ScenarioSpec spec = read_example("simply_supported_central_load.toml");
  const Beam b = beam_of(spec);
  const double force = full_load(spec).norm();
  ASSERT_GT(force, 0.0);
  // Central load on a simple span: F L^3 / (48 E I) + F L / (4 kappa G A).
  const double expected = force * std::pow(b.length, 3) / (48.0 * b.e * b.inertia) +
                          force * b.length / (4.0 * b.kappa * b.g * b.area);

  const CompiledScenario sc = compile(spec);
  ASSERT_TRUE(sc.probe);
  const Vec3 probe_position = sc.model.node_initial_position[sc.probe->node];
  EXPECT_NEAR(probe_position.x(), 0.5 * b.length, 1e-12) << "the probe is at mid-span";
  const RunResult r = run(sc);
  EXPECT_TRUE(is_elastic_everywhere(r.final_state));
  const double deflection = r.history.series("deflection").back();
  EXPECT_NEAR(deflection, expected, 0.01 * expected);
}

TEST(Examples, FreeVibrationPeriodMatchesEulerBernoulliWithinThreePercent) {
  const ScenarioSpec spec = read_example("free_vibration.toml");
  // The formula is for an undamped, unloaded cantilever.
  ASSERT_EQ(spec.simulation.local_damping, 0.0);
  ASSERT_TRUE(spec.loads.empty());
  ASSERT_EQ(spec.simulation.gravity, Vec3::Zero());
  const Beam b = beam_of(spec);
  const double beta_l = 1.875104068711961;  // first root of cos(x) cosh(x) = -1
  const double f1 = beta_l * beta_l / (2.0 * kPi * b.length * b.length) *
                    std::sqrt(b.e * b.inertia / (b.rho * b.area));
  const double expected_period = 1.0 / f1;

  const CompiledScenario sc = compile(spec);
  ASSERT_TRUE(sc.probe);
  EXPECT_EQ(sc.probe->node, sc.model.node_count() - 1) << "the probe is at the tip";
  EXPECT_GE(sc.duration, 3.0 * expected_period) << "several periods";
  const RunResult r = run(sc);
  const std::vector<double> t = r.history.series("time");
  const std::vector<double> x = r.history.series("deflection");
  double amplitude = 0.0;
  for (double v : x) amplitude = std::max(amplitude, std::abs(v));
  ASSERT_GT(amplitude, 0.0);
  const double period = period_from_zero_crossings(t, x, 0.3 * amplitude);
  ASSERT_TRUE(std::isfinite(period)) << "too few zero crossings";
  EXPECT_NEAR(period, expected_period, 0.03 * expected_period);
  EXPECT_TRUE(is_elastic_everywhere(r.final_state));
}

TEST(Examples, SingleBondCyclicYieldsBothWaysThenBreaksAtModulusOfRupture) {
  const ScenarioSpec spec = read_example("single_bond_cyclic.toml");
  const Beam b = beam_of(spec);
  ASSERT_EQ(spec.stems[0].segments.value_or(0), 1) << "one bond";
  const double m_rupt = b.mor * b.inertia / b.radius;         // MOR I / r
  const double m_elast = b.sigma_el * b.inertia / b.radius;  // sigma_el I / r

  const CompiledScenario sc = compile(spec);
  // As run by `stemdem run`: the bond ends broken.
  const RunResult r = run(sc);
  EXPECT_TRUE(r.final_state.bonds[0].bending.broken);
  ASSERT_EQ(r.final_state.failures.size(), 1u);

  // Stepped by hand to see the moment of every step.
  State s = sc.initial_state;
  Vec2 first_direction = Vec2::Zero();  // direction of the moment at the first yield
  double peak = 0.0, most_positive = 0.0, most_negative = 0.0;
  bool reverse_yield = false, broke = false;
  while (s.step < sc.step_count && !broke) {
    const double envelope_before = s.bonds[0].bending.envelope;
    step(sc.model, s);
    const BendingState& bs = s.bonds[0].bending;
    if (bs.broken) {
      broke = true;
      break;
    }
    peak = std::max(peak, bs.moment.norm());
    if (bs.yielded && first_direction.isZero()) first_direction = bs.moment.normalized();
    const double along = first_direction.dot(bs.moment);
    most_positive = std::max(most_positive, along);
    most_negative = std::min(most_negative, along);
    if (along < 0.0 && bs.envelope > envelope_before) reverse_yield = true;
  }
  EXPECT_TRUE(broke);
  EXPECT_TRUE(reverse_yield) << "the reversal takes the bond past its (grown) elastic limit";
  EXPECT_LT(most_negative, -m_elast);
  EXPECT_GT(most_positive, m_elast);
  EXPECT_LE(peak, m_rupt);
  EXPECT_NEAR(peak, m_rupt, 0.01 * m_rupt);
  // It broke loading forwards again, after the reverse yield.
  EXPECT_NEAR(most_positive, m_rupt, 0.01 * m_rupt);
  EXPECT_GT(-most_negative, m_elast);
  EXPECT_LT(-most_negative, m_rupt);
}

}  // namespace
}  // namespace stemdem
