// A campaign checked against its base scenario (campaign/prepare.cpp): the derived kinetic energy
// against m v^2 / 2 with the sphere's mass from its density and radius, integer keys told from
// numbers written without a point, and the checks of the inputs' ends.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "campaign/parse.hpp"
#include "campaign/prepare.hpp"
#include "physics_fixtures.hpp"
#include "test_support.hpp"

namespace {

using ::testing::HasSubstr;
using namespace stemdem;
using stemdem::test::replaced;
using stemdem::test::TempDir;
using stemdem::test::write_text;

// The small cantilever of the fixtures (for an integer key), under gravity, with a granite
// sphere of radius 0.3 m in free fall.
const std::string kScenario = replaced(stemdem::test::kSmallScenario, "gravity = [0, 0, 0]", "gravity = [0, 0, -9.81]") + R"(
[[bodies]]
name = "rock"
shape = "sphere"
material = "granite"
motion = "free"
position = [0, 2, 1]
radius = 0.3
density = 2650
velocity = [3, 0, -4]
)";

const char* kCampaign = R"([campaign]
scenario = "base.toml"
samples = 8
outputs = ["bodies.rock.final_speed"]

[[inputs]]
name = "energy"
path = "bodies.rock.kinetic_energy"
distribution = "uniform"
min = 1e3
max = 5e4

[[inputs]]
name = "density"
path = "bodies.rock.density"
distribution = "uniform"
min = 2000
max = 3000

[[inputs]]
name = "y"
path = "bodies.rock.position[1]"
distribution = "uniform"
min = 1.5
max = 2.5

[[inputs]]
name = "segments"
path = "stems.stem.segments"
distribution = "uniform"
min = 4
max = 20
)";

class Prepare : public ::testing::Test {
 protected:
  std::unique_ptr<PreparedCampaign> prepare(const std::string& campaign, const std::string& scenario = kScenario) {
    write_text(dir_ / "base.toml", scenario);
    const std::string file = (dir_ / "c.toml").string();
    return prepare_campaign(parse_campaign(campaign, file), campaign);
  }
  const TempDir temp_;
  const std::filesystem::path dir_ = temp_.path();
};

TEST_F(Prepare, AKineticEnergyIsTheSpeedOfTheSamplesMassAlongTheBaseVelocity) {
  const auto c = prepare(kCampaign);
  for (std::int64_t i = 0; i < c->spec.samples; ++i) {
    const auto values = c->sampler.values(i);
    const double energy = std::get<double>(values[0]);  // [J]
    const double density = std::get<double>(values[1]);
    const double mass = density * 4.0 / 3.0 * std::numbers::pi * std::pow(0.3, 3);  // [kg]
    const toml::table doc = sample_document(*c, values);
    const toml::array& v = *doc.at_path("bodies[0].velocity").as_array();
    const double vx = *v[0].value<double>(), vy = *v[1].value<double>(), vz = *v[2].value<double>();
    EXPECT_NEAR(0.5 * mass * (vx * vx + vy * vy + vz * vz), energy, 1e-9 * energy) << i;
    EXPECT_NEAR(vx / vz, 3.0 / -4.0, 1e-12) << "along the base velocity (3, 0, -4)";
    EXPECT_EQ(vy, 0.0);
    EXPECT_GT(vx, 0.0);
    // A number written without a point (position = [0, 2, 1]) takes the drawn fraction; an
    // integer key (segments) the drawn value rounded.
    EXPECT_EQ(doc.at_path("bodies[0].position[1]").value<double>(), std::get<double>(values[2]));
    EXPECT_NE(std::get<double>(values[2]), std::nearbyint(std::get<double>(values[2])));
    EXPECT_EQ(std::get<double>(values[3]), std::nearbyint(std::get<double>(values[3])));
    EXPECT_TRUE(doc.at_path("stems[0].segments").is_integer());
  }
  EXPECT_FALSE(c->spec.inputs[2].integer);
  EXPECT_TRUE(c->spec.inputs[3].integer);
}

TEST_F(Prepare, TheRunOfASampleGivesItsOutputs) {
  const auto c = prepare(kCampaign);
  const SampleRecord r = run_sample(*c, 3);
  ASSERT_EQ(r.status, SampleStatus::Ok) << r.error;
  ASSERT_EQ(r.outputs.size(), 1u);
  // Free fall for 0.01 s from the speed of its energy: |v0 + g t| (no contact on the way).
  const auto values = c->sampler.values(3);
  const double mass = std::get<double>(values[1]) * 4.0 / 3.0 * std::numbers::pi * std::pow(0.3, 3);
  const double speed = std::sqrt(2.0 * std::get<double>(values[0]) / mass);
  const double vx = 0.6 * speed, vz = -0.8 * speed - 9.81 * 0.01;
  EXPECT_NEAR(std::get<double>(r.outputs[0]), std::hypot(vx, vz), 1e-3 * speed);
}

TEST_F(Prepare, AnEndOfAnInputThatTheScenarioRefusesIsAnError) {
  const std::string bad = replaced(kCampaign, "min = 2000", "min = -10");
  try {
    (void)prepare(bad);
    FAIL() << "a negative density must be refused before any sample runs";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "inputs[1]");
    EXPECT_THAT(e.what(), HasSubstr("its value -10 at 'bodies.rock.density' does not fit the base scenario"));
  }
  try {
    (void)prepare(replaced(kCampaign, "min = 1e3", "min = -1e3"));
    FAIL() << "a negative kinetic energy";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "inputs[0]");
    EXPECT_THAT(e.what(), HasSubstr("a kinetic energy is >= 0"));
  }
}

// A path of any length is quoted with its first 100 bytes at most (core/format.hpp: shortened),
// the scenario's key that does not match it too.
TEST_F(Prepare, AVeryLongPathIsQuotedShortened) {
  const std::string key(5000, 'x');
  try {
    (void)prepare(replaced(kCampaign, "bodies.rock.density", "bodies.rock." + key));
    FAIL() << "a path that is not in the scenario";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.key(), "inputs[1].path");
    EXPECT_THAT(message, HasSubstr("got \"bodies.rock." + std::string(88, 'x') + "...\", expected a key "
                                   "of the base scenario"));
    EXPECT_THAT(message, HasSubstr("'bodies.rock' has no key '" + std::string(100, 'x') + "...'"));
    EXPECT_LT(message.size(), 600u) << message;
  }
}

TEST_F(Prepare, TheFingerprintChangesWithTheCampaignAndTheScenario) {
  const std::uint64_t a = prepare(kCampaign)->fingerprint;
  EXPECT_EQ(prepare(kCampaign)->fingerprint, a);
  EXPECT_NE(prepare(replaced(kCampaign, "samples = 8", "samples = 9"))->fingerprint, a);
  EXPECT_NE(prepare(kCampaign, replaced(kScenario, "duration = 0.01", "duration = 0.02"))->fingerprint, a);
}

}  // namespace
