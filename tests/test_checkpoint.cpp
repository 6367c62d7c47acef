// Tests of runs that survive (io/checkpoint.hpp, io/manifest.hpp, `stemdem run --resume`,
// SIGINT/SIGTERM):
//   - the serializer: every field of a State and of the runner's progress round-trips bit for bit;
//   - every way a checkpoint file is refused (corrupted, truncated, other version, other scenario);
//   - in-process stop and resume at several points of a run, bit-identical to the whole run;
//   - the real binary killed with SIGKILL at a random moment, or interrupted by SIGTERM / SIGINT,
//     then resumed: its files are byte for byte those of an uninterrupted run;
//   - the run manifest and the scenario copy of a run folder;
//   - determinism: the same scenario gives the same bytes run after run.
// The random bits and moments come from fixed seeds, printed in the test output; set
// STEMDEM_TEST_SEED to try another (test_support.hpp).
#include "io/checkpoint.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "core/version.hpp"
#include "io/outputs.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/default_scenario.hpp"
#include "scenario/parse.hpp"

#include "physics_fixtures.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

using test::Child;
using test::example_path;
using test::finish;
using test::kSmallScenario;
using test::Outcome;
using test::read_text;
using test::replaced;
using test::TempDir;
using test::test_seed;
using test::write_text;

// --- Scenarios -----------------------------------------------------------------------------------

// The three-point bending example, coarser (10 segments: a quarter of the work), with Cundall
// damping and a ramped side load so that every array of the State is in use. It yields, is
// unloaded and reloaded, and breaks: every field of the runner's progress changes.
std::string rich_scenario() {
  std::string text = read_text(example_path("three_point_bending.toml"));
  text = replaced(text, "segments = 20", "segments = 10");
  text = replaced(text, "local_damping = 0.0 ", "local_damping = 0.02 ");
  text = replaced(text, "[output]", R"([[loads]]
stem = "stem"
at = 0.25
force = [0, 20, 0]
ramp = { times = [0, 0.2], values = [0, 1] }

[output])");
  return text;
}

CompiledScenario compile_text(const std::string& text) { return compile(parse_scenario(text, "x.toml")); }

// --- Random values and bitwise comparison -------------------------------------------------------

class Filler {
 public:
  explicit Filler(std::uint64_t seed) : rng_(seed) {}
  double d() {  // any bit pattern: NaNs with payloads, infinities, -0, subnormals
    const std::uint64_t bits = rng_();
    double v = 0.0;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  bool b() { return (rng_() & 1u) != 0; }
  std::int32_t i32() { return static_cast<std::int32_t>(rng_()); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(rng_()); }
  std::uint64_t u64() { return rng_(); }
  std::size_t n() { return 1 + rng_() % 3; }
  Vec2 v2() { return Vec2(d(), d()); }
  Vec3 v3() { return Vec3(d(), d(), d()); }
  Quat q() { return Quat(d(), d(), d(), d()); }
  std::vector<Vec3> vec3s() {
    std::vector<Vec3> v(n());
    for (Vec3& x : v) x = v3();
    return v;
  }

 private:
  std::mt19937_64 rng_;
};

// Every field of a State set to random bits (but the workspace, which a checkpoint leaves out).
// When State gains a field, set it here too.
State random_state(Filler& f) {
  State s;
  s.time = f.d();
  s.step = static_cast<std::int64_t>(f.u64());
  s.position = f.vec3s();
  s.orientation.resize(f.n());
  for (Quat& q : s.orientation) q = f.q();
  s.velocity = f.vec3s();
  s.angular_momentum = f.vec3s();
  s.angular_velocity = f.vec3s();
  s.force = f.vec3s();
  s.torque = f.vec3s();
  s.load_force = f.vec3s();
  s.load_moment = f.vec3s();
  s.reaction_force = f.vec3s();
  s.reaction_torque = f.vec3s();
  s.bonds.resize(f.n());
  for (BondState& b : s.bonds) {
    b.bending.moment = f.v2();
    b.bending.envelope = f.d();
    b.bending.plastic_work = f.d();
    b.bending.yielded = f.b();
    b.bending.broken = f.b();
    b.theta_bending = f.v2();
    b.normal_force = f.d();
    b.shear_force = f.v2();
    b.twist_moment = f.d();
    b.axial_strain = f.d();
    b.broken_time = f.d();
  }
  for (std::vector<BondEvent>* events : {&s.failures, &s.yields}) {
    events->resize(f.n());
    for (BondEvent& e : *events) {
      e.bond = f.i32();
      e.stem = f.i32();
      e.bond_in_stem = f.i32();
      e.time = f.d();
      e.position = f.v3();
      e.moment = f.d();
    }
  }
  s.anchors.resize(f.n());
  for (AnchorState& a : s.anchors) {
    a.law.moment = f.v2();
    a.law.rotation = f.v2();
    a.law.plastic_rotation = f.v2();
    a.law.envelope = f.d();
    a.law.twist_moment = f.d();
    a.law.plastic_work = f.d();
    a.law.yielded = f.b();
    a.law.released = f.b();
    a.reaction_force = f.v3();
    a.peak_moment = f.d();
    a.peak_rotation = f.d();
    a.yield_time = f.d();
    a.released_time = f.d();
  }
  s.cables.resize(f.n());
  for (CableState& c : s.cables) {
    c.force = f.d();
    c.peak_force = f.d();
    c.broken_time = f.d();
    c.broken = f.b();
  }
  s.body_position = f.vec3s();
  s.body_orientation.resize(f.n());
  for (Quat& q : s.body_orientation) q = f.q();
  s.body_velocity = f.vec3s();
  s.body_angular_velocity = f.vec3s();
  s.body_force = f.vec3s();
  s.body_torque = f.vec3s();
  s.body_contact_force = f.vec3s();
  auto random_contact = [&f] {
    Contact c;
    c.key = f.u64();
    c.a = f.u32();
    c.b = f.u32();
    c.memory.tangential_force = f.v3();
    c.memory.max_overlap = f.d();
    c.memory.elastic_normal_force = f.d();
    c.memory.overlap = f.d();
    c.point = f.v3();
    c.normal = f.v3();
    c.force = f.v3();
    c.overlap = f.d();
    c.stored = f.d();
    return c;
  };
  for (std::size_t k = f.n(); k > 0; --k) s.contacts.active.push_back(random_contact());
  for (std::size_t k = f.n(); k > 0; --k)
    s.contacts.boxes.push_back(ColliderBox{f.u32(), f.v3(), f.v3()});
  EnergyLedger& e = s.energy;
  for (double* x : {&e.kinetic_translation, &e.kinetic_rotation, &e.elastic_normal,
                    &e.elastic_shear, &e.elastic_twist, &e.elastic_bending, &e.plastic_work,
                    &e.bond_damping, &e.local_damping, &e.fracture_released,
                    &e.work_external_loads, &e.work_gravity, &e.work_prescribed,
                    &e.kinetic_bodies, &e.contact_elastic, &e.contact_damping, &e.contact_plastic,
                    &e.friction})
    *x = f.d();
  s.initial_energy = f.d();
  s.stem_impacts.stems.resize(f.n());
  for (StemImpact& si : s.stem_impacts.stems) {
    for (double* x : {&si.rock_work, &si.elastic, &si.elastic_peak, &si.plastic, &si.bond_damping,
                      &si.local_damping, &si.contact_damping, &si.contact_plastic, &si.friction,
                      &si.fracture, &si.peak_contact_force, &si.peak_utilisation_squared})
      *x = f.d();
    si.impact_count = f.i32();
    si.touching = f.b();
    si.touching_now = f.b();
    for (double& x : si.impact_times) x = f.d();
  }
  StemImpacts& si = s.stem_impacts;
  for (double* x : {&si.rock_work_other, &si.contact_damping_other, &si.contact_plastic_other,
                    &si.friction_other})
    *x = f.d();
  return s;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec2& a, const Vec2& b) { return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()); }
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}
bool same_bits(const Quat& a, const Quat& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z()) &&
         same_bits(a.w(), b.w());
}
bool same_bits(const BondState& a, const BondState& b) {
  return same_bits(a.bending.moment, b.bending.moment) &&
         same_bits(a.bending.envelope, b.bending.envelope) &&
         same_bits(a.bending.plastic_work, b.bending.plastic_work) &&
         a.bending.yielded == b.bending.yielded && a.bending.broken == b.bending.broken &&
         same_bits(a.theta_bending, b.theta_bending) && same_bits(a.normal_force, b.normal_force) &&
         same_bits(a.shear_force, b.shear_force) && same_bits(a.twist_moment, b.twist_moment) &&
         same_bits(a.axial_strain, b.axial_strain) && same_bits(a.broken_time, b.broken_time);
}
bool same_bits(const FailureEvent& a, const FailureEvent& b) {
  return a.bond == b.bond && a.stem == b.stem && a.bond_in_stem == b.bond_in_stem &&
         same_bits(a.time, b.time) && same_bits(a.position, b.position) &&
         same_bits(a.moment, b.moment);
}
bool same_bits(const AnchorState& a, const AnchorState& b) {
  const AnchorLawState &x = a.law, &y = b.law;
  return same_bits(x.moment, y.moment) && same_bits(x.rotation, y.rotation) &&
         same_bits(x.plastic_rotation, y.plastic_rotation) && same_bits(x.envelope, y.envelope) &&
         same_bits(x.twist_moment, y.twist_moment) && same_bits(x.plastic_work, y.plastic_work) &&
         x.yielded == y.yielded && x.released == y.released &&
         same_bits(a.reaction_force, b.reaction_force) && same_bits(a.peak_moment, b.peak_moment) &&
         same_bits(a.peak_rotation, b.peak_rotation) && same_bits(a.yield_time, b.yield_time) &&
         same_bits(a.released_time, b.released_time);
}
bool same_bits(const CableState& a, const CableState& b) {
  return same_bits(a.force, b.force) && same_bits(a.peak_force, b.peak_force) &&
         same_bits(a.broken_time, b.broken_time) && a.broken == b.broken;
}
bool same_bits(const Contact& a, const Contact& b) {
  return a.key == b.key && a.a == b.a && a.b == b.b &&
         same_bits(a.memory.tangential_force, b.memory.tangential_force) &&
         same_bits(a.memory.max_overlap, b.memory.max_overlap) &&
         same_bits(a.memory.elastic_normal_force, b.memory.elastic_normal_force) &&
         same_bits(a.memory.overlap, b.memory.overlap) && same_bits(a.point, b.point) &&
         same_bits(a.normal, b.normal) && same_bits(a.force, b.force) &&
         same_bits(a.overlap, b.overlap) && same_bits(a.stored, b.stored);
}
bool same_bits(const ColliderBox& a, const ColliderBox& b) {
  return a.id == b.id && same_bits(a.lower, b.lower) && same_bits(a.upper, b.upper);
}
template <typename T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (!same_bits(a[k], b[k])) return false;
  return true;
}

// Field by field, so that a field the serializer forgets shows up by name.
void expect_same_state(const State& a, const State& b) {
#define STEMDEM_EXPECT_SAME(field) EXPECT_TRUE(same_bits(a.field, b.field)) << #field
  STEMDEM_EXPECT_SAME(time);
  EXPECT_EQ(a.step, b.step);
  STEMDEM_EXPECT_SAME(position);
  STEMDEM_EXPECT_SAME(orientation);
  STEMDEM_EXPECT_SAME(velocity);
  STEMDEM_EXPECT_SAME(angular_momentum);
  STEMDEM_EXPECT_SAME(angular_velocity);
  STEMDEM_EXPECT_SAME(force);
  STEMDEM_EXPECT_SAME(torque);
  STEMDEM_EXPECT_SAME(load_force);
  STEMDEM_EXPECT_SAME(load_moment);
  STEMDEM_EXPECT_SAME(reaction_force);
  STEMDEM_EXPECT_SAME(reaction_torque);
  STEMDEM_EXPECT_SAME(bonds);
  STEMDEM_EXPECT_SAME(failures);
  STEMDEM_EXPECT_SAME(yields);
  STEMDEM_EXPECT_SAME(anchors);
  STEMDEM_EXPECT_SAME(cables);
  STEMDEM_EXPECT_SAME(body_position);
  STEMDEM_EXPECT_SAME(body_orientation);
  STEMDEM_EXPECT_SAME(body_velocity);
  STEMDEM_EXPECT_SAME(body_angular_velocity);
  STEMDEM_EXPECT_SAME(body_force);
  STEMDEM_EXPECT_SAME(body_torque);
  STEMDEM_EXPECT_SAME(body_contact_force);
  STEMDEM_EXPECT_SAME(contacts.active);
  STEMDEM_EXPECT_SAME(contacts.boxes);
  STEMDEM_EXPECT_SAME(energy.kinetic_translation);
  STEMDEM_EXPECT_SAME(energy.kinetic_rotation);
  STEMDEM_EXPECT_SAME(energy.elastic_normal);
  STEMDEM_EXPECT_SAME(energy.elastic_shear);
  STEMDEM_EXPECT_SAME(energy.elastic_twist);
  STEMDEM_EXPECT_SAME(energy.elastic_bending);
  STEMDEM_EXPECT_SAME(energy.plastic_work);
  STEMDEM_EXPECT_SAME(energy.bond_damping);
  STEMDEM_EXPECT_SAME(energy.local_damping);
  STEMDEM_EXPECT_SAME(energy.fracture_released);
  STEMDEM_EXPECT_SAME(energy.work_external_loads);
  STEMDEM_EXPECT_SAME(energy.work_gravity);
  STEMDEM_EXPECT_SAME(energy.work_prescribed);
  STEMDEM_EXPECT_SAME(energy.kinetic_bodies);
  STEMDEM_EXPECT_SAME(energy.contact_elastic);
  STEMDEM_EXPECT_SAME(energy.contact_damping);
  STEMDEM_EXPECT_SAME(energy.contact_plastic);
  STEMDEM_EXPECT_SAME(energy.friction);
  STEMDEM_EXPECT_SAME(initial_energy);
  ASSERT_EQ(a.stem_impacts.stems.size(), b.stem_impacts.stems.size());
  for (std::size_t k = 0; k < a.stem_impacts.stems.size(); ++k) {
    const StemImpact &x = a.stem_impacts.stems[k], &y = b.stem_impacts.stems[k];
    for (auto field : {&StemImpact::rock_work, &StemImpact::elastic, &StemImpact::elastic_peak,
                       &StemImpact::plastic, &StemImpact::bond_damping, &StemImpact::local_damping,
                       &StemImpact::contact_damping, &StemImpact::contact_plastic,
                       &StemImpact::friction, &StemImpact::fracture,
                       &StemImpact::peak_contact_force, &StemImpact::peak_utilisation_squared})
      EXPECT_TRUE(same_bits(x.*field, y.*field)) << "stem_impacts " << k;
    EXPECT_EQ(x.impact_count, y.impact_count);
    EXPECT_EQ(x.touching, y.touching);
    EXPECT_EQ(x.touching_now, y.touching_now);
    for (int i = 0; i < kMaxImpactTimes; ++i)
      EXPECT_TRUE(same_bits(x.impact_times[static_cast<std::size_t>(i)],
                            y.impact_times[static_cast<std::size_t>(i)]));
  }
  STEMDEM_EXPECT_SAME(stem_impacts.rock_work_other);
  STEMDEM_EXPECT_SAME(stem_impacts.contact_damping_other);
  STEMDEM_EXPECT_SAME(stem_impacts.contact_plastic_other);
  STEMDEM_EXPECT_SAME(stem_impacts.friction_other);
#undef STEMDEM_EXPECT_SAME
}

void expect_same_runner_and_parts(const RunSnapshot& a, const RunSnapshot& b) {
  EXPECT_TRUE(same_bits(a.runner.next_sample, b.runner.next_sample)) << "next_sample";
  EXPECT_EQ(a.runner.end_step, b.runner.end_step);
  EXPECT_EQ(a.runner.stopped_after_failure, b.runner.stopped_after_failure);
  EXPECT_EQ(a.runner.failures_seen, b.runner.failures_seen);
  EXPECT_TRUE(same_bits(a.runner.wall_seconds, b.runner.wall_seconds)) << "wall_seconds";
  ASSERT_EQ(a.sections.size(), b.sections.size());
  for (std::size_t k = 0; k < a.sections.size(); ++k) {
    EXPECT_EQ(a.sections[k].name, b.sections[k].name);
    EXPECT_EQ(a.sections[k].bytes, b.sections[k].bytes) << a.sections[k].name;
  }
}

// --- The serializer -------------------------------------------------------------------------------

TEST(Checkpoint, EveryFieldOfAStateRoundTripsBitForBit) {
  const std::uint64_t first = test_seed(1);
  for (std::uint64_t seed = first; seed < first + 20; ++seed) {
    Filler f(seed);
    const State s = random_state(f);
    const std::string bytes = state_bytes(s);
    const State back = state_from_bytes(bytes);
    expect_same_state(s, back);
    EXPECT_EQ(state_bytes(back), bytes);
  }
}

TEST(Checkpoint, BinaryValuesAreLittleEndianAndDoublesBitExact) {
  ByteWriter w;
  w.u32(0x04030201u);
  w.f64(-0.0);
  w.f64(1.0);
  const std::string& b = w.bytes();
  ASSERT_EQ(b.size(), 20u);
  EXPECT_EQ(b.substr(0, 4), std::string("\x01\x02\x03\x04", 4));
  EXPECT_EQ(b.substr(4, 8), std::string("\0\0\0\0\0\0\0\x80", 8));  // sign bit only
  EXPECT_EQ(b.substr(12, 8), std::string("\0\0\0\0\0\0\xf0\x3f", 8));
  ByteReader r(b);
  EXPECT_EQ(r.u32(), 0x04030201u);
  EXPECT_TRUE(std::signbit(r.f64()));
  EXPECT_EQ(r.f64(), 1.0);
  EXPECT_THROW(r.u8(), CheckpointDecodeError);
}

TEST(Checkpoint, SnapshotOfARealRunRoundTripsThroughTheFileFormat) {
  const std::string text = rich_scenario();
  const CompiledScenario sc = compile_text(text);
  // Stop after the failure, so that failures, yield and peak are all set.
  volatile std::sig_atomic_t stop = 0;
  RunSnapshot saved;
  RunOptions options;
  options.checkpoint_interval = 0.05;
  options.on_checkpoint = [&](const RunSnapshot& s) {
    saved = s;
    if (!s.state.failures.empty()) stop = 1;
  };
  options.stop_requested = &stop;
  const RunResult r = run(sc, options);
  ASSERT_FALSE(saved.state.failures.empty());
  ASSERT_FALSE(saved.state.yields.empty());
  ASSERT_GT(saved.state.energy.local_damping, 0.0);
  ASSERT_FALSE(saved.state.load_force.empty());
  const Checkpoint back =
      decode_checkpoint(encode_checkpoint(saved, text, "x.toml", 0.05), "c.bin", text, "x.toml");
  expect_same_state(saved.state, back.snapshot.state);
  expect_same_runner_and_parts(saved, back.snapshot);
  EXPECT_EQ(back.info.stemdem_version, kVersion);
  EXPECT_EQ(back.info.git_revision, kGitRevision);
  EXPECT_EQ(back.info.scenario_file, "x.toml");
  EXPECT_EQ(back.info.scenario_hash, fnv1a64(text));
  EXPECT_EQ(back.info.checkpoint_interval, 0.05);
  EXPECT_EQ(back.info.format_version, kCheckpointFormatVersion);
}

TEST(Checkpoint, RandomRunnerProgressAndRecorderPartsRoundTrip) {
  Filler f(test_seed(7));
  RunSnapshot s;
  s.state = random_state(f);
  RunnerProgress& p = s.runner;
  p.next_sample = f.d();
  p.end_step = static_cast<std::int64_t>(f.u64());
  p.stopped_after_failure = true;
  p.failures_seen = 3;
  p.wall_seconds = f.d();
  for (const char* name : {"history", "probe", "paraview"}) {
    std::string bytes;
    for (std::size_t k = 0; k < f.n(); ++k) bytes.push_back(static_cast<char>(f.u32() & 0xff));
    s.sections.push_back({name, bytes});
  }
  const Checkpoint back = decode_checkpoint(encode_checkpoint(s, "text", "f"), "c", "text", "f");
  expect_same_state(s.state, back.snapshot.state);
  expect_same_runner_and_parts(s, back.snapshot);
}

// Each recorder's part decodes back to the same recorder: a run resumed from a snapshot that went
// through the file format ends with the outputs of the uninterrupted run (the Resume tests below
// check the whole chain; this one names a recorder whose part does not decode).
TEST(Checkpoint, ARecorderPartThatDoesNotDecodeIsRefusedByName) {
  const CompiledScenario sc = compile_text(kSmallScenario);
  RunSnapshot saved;
  bool have = false;
  RunOptions options;
  options.checkpoint_interval = 1e-3;
  options.on_checkpoint = [&](const RunSnapshot& at) {
    if (!have) saved = at;
    have = true;
  };
  run(sc, options);
  ASSERT_TRUE(have);
  for (RecorderSection& part : saved.sections)
    if (part.name == "probe") part.bytes.resize(part.bytes.size() / 2);
  try {
    run(sc, saved);
    FAIL() << "a truncated recorder part was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("'probe' part does not decode"));
  }
  saved.sections.erase(saved.sections.begin());
  try {
    run(sc, saved);
    FAIL() << "a snapshot without the history part was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("no 'history' part"));
  }
}

// --- Refused checkpoint files -------------------------------------------------------------------

class RefusedCheckpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    text_ = kSmallScenario;
    const CompiledScenario sc = compile_text(text_);
    bytes_ = encode_checkpoint(initial_snapshot(sc), text_, "small.toml");
    path_ = (dir_.path() / "checkpoint.bin").string();
  }
  // The message of reading `bytes` from a file, "" if it is accepted.
  std::string refusal(const std::string& bytes, const std::string& text) const {
    write_text(path_, bytes);
    try {
      read_checkpoint(path_, text, "scenario.toml");
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), StartsWith(path_ + ": ")) << "the message names the file";
      return e.what();
    }
    return "";
  }
  std::string refusal(const std::string& bytes) const { return refusal(bytes, text_); }

  TempDir dir_;
  std::string text_, bytes_, path_;
};

TEST_F(RefusedCheckpoint, AnIntactFileIsAccepted) { EXPECT_EQ(refusal(bytes_), ""); }

TEST_F(RefusedCheckpoint, ACorruptedByteAnywhereInThePayloadOrChecksum) {
  std::mt19937_64 rng(test_seed(20160325));
  // The payload starts after the header (the scenario file name is its last string).
  const std::size_t payload = bytes_.find("small.toml") + 10 + 8 + 8;
  for (int trial = 0; trial < 20; ++trial) {
    std::string bad = bytes_;
    const std::size_t at = payload + rng() % (bad.size() - payload);
    bad[at] = static_cast<char>(bad[at] ^ static_cast<char>(1 + rng() % 255));
    EXPECT_THAT(refusal(bad), HasSubstr("corrupted checkpoint: checksum mismatch")) << "byte " << at;
  }
}

TEST_F(RefusedCheckpoint, ATruncatedFile) {
  for (const std::size_t size : {std::size_t{0}, std::size_t{5}, std::size_t{20},
                                 bytes_.size() / 2, bytes_.size() - 8, bytes_.size() - 1}) {
    const std::string message = refusal(bytes_.substr(0, size));
    EXPECT_THAT(message, HasSubstr("truncated checkpoint")) << size << " bytes";
  }
  EXPECT_THAT(refusal(bytes_.substr(0, bytes_.size() - 1)),
              HasSubstr(std::to_string(bytes_.size() - 1) + " bytes"));
  EXPECT_THAT(refusal(bytes_ + "x"), HasSubstr("corrupted checkpoint: 1 unexpected bytes"));
}

TEST_F(RefusedCheckpoint, AnotherStemdemVersion) {
  std::string bad = bytes_;
  const std::size_t at = bad.find(kVersion);
  ASSERT_EQ(at, 16u) << "magic, format version, length of the version string";
  bad[at] = bad[at] == '9' ? '8' : '9';
  const std::string message = refusal(bad);
  EXPECT_THAT(message, HasSubstr("checkpoint written by stemdem " + bad.substr(at, std::strlen(kVersion))));
  EXPECT_THAT(message, HasSubstr(std::string("this is stemdem ") + kVersion));
}

TEST_F(RefusedCheckpoint, AnotherFormatVersion) {
  std::string bad = bytes_;
  bad[8] = static_cast<char>(kCheckpointFormatVersion + 1);
  EXPECT_THAT(refusal(bad), HasSubstr(fmt::format("checkpoint format version {}",
                                                  kCheckpointFormatVersion + 1)));
}

TEST_F(RefusedCheckpoint, AnotherScenario) {
  const std::string message = refusal(bytes_, text_ + "# one more comment\n");
  EXPECT_THAT(message, HasSubstr("checkpoint of a different scenario"));
  EXPECT_THAT(message, HasSubstr("scenario.toml"));
}

TEST_F(RefusedCheckpoint, NotACheckpointOrNoFile) {
  EXPECT_THAT(refusal(text_), HasSubstr("not a stemdem checkpoint"));
  try {
    read_checkpoint((dir_.path() / "missing.bin").string(), text_, "s");
    ADD_FAILURE() << "a missing file was read";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing.bin: cannot read checkpoint: no such file"));
  }
}

TEST_F(RefusedCheckpoint, ASnapshotOfAnotherModelDoesNotFit) {
  const CompiledScenario other = compile_text(replaced(text_, "segments = 10", "segments = 12"));
  const CompiledScenario sc = compile_text(text_);
  EXPECT_NO_THROW(check_snapshot_fits(sc, initial_snapshot(sc), "c.bin"));
  try {
    check_snapshot_fits(sc, initial_snapshot(other), "c.bin");
    ADD_FAILURE() << "a snapshot of 13 nodes fits a model of 11";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("c.bin: checkpoint does not fit the scenario: it has 13 nodes"));
  }
}

// --- Checkpoints with a valid checksum but edited values ----------------------------------------

// A snapshot of `text` stopped at `fraction` of its end (with its recorders' parts).
RunSnapshot snapshot_at(const CompiledScenario& sc, double fraction) {
  RunSnapshot saved;
  volatile std::sig_atomic_t stop = 0;
  RunOptions options;
  options.on_checkpoint = [&](const RunSnapshot& s) { saved = s; };
  options.checkpoint_interval = 1e9;
  options.stop_requested = &stop;
  const double end = static_cast<double>(sc.step_count) * sc.model.time_step;
  options.recorders = {};
  options.on_progress = {};
  struct StopAt final : Recorder {
    StopAt(double t, volatile std::sig_atomic_t& flag) : t_(t), flag_(flag) {}
    void on_step(const StepView& v) override {
      if (v.state.time >= t_) flag_ = SIGTERM;
    }
    double t_;
    volatile std::sig_atomic_t& flag_;
  } stop_at(fraction * end, stop);
  options.recorders.push_back(&stop_at);
  run(sc, options);
  return saved;
}

// Each edit of one field of a real checkpoint is refused naming that field.
TEST(EditedCheckpoint, EveryIndexCountAndTimeIsCheckedAgainstTheModel) {
  const std::string text = rich_scenario();
  const CompiledScenario sc = compile_text(text);
  const RunSnapshot after_failure = snapshot_at(sc, 0.99);
  ASSERT_FALSE(after_failure.state.failures.empty());
  ASSERT_FALSE(after_failure.state.yields.empty());
  EXPECT_NO_THROW(check_snapshot_fits(sc, after_failure, "c.bin"));
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<std::string, std::function<void(RunSnapshot&)>>> edits = {
      {"failures[0].stem", [](RunSnapshot& s) { s.state.failures[0].stem = 7; }},
      {"failures[0].bond", [](RunSnapshot& s) { s.state.failures[0].bond = -1; }},
      {"yields[0].bond_in_stem", [](RunSnapshot& s) { s.state.yields[0].bond_in_stem = 99; }},
      {"failures[0].time", [&](RunSnapshot& s) { s.state.failures[0].time = inf; }},
      {"yields[0].time", [](RunSnapshot& s) { s.state.yields[0].time = s.state.time + 1.0; }},
      {"next_sample", [](RunSnapshot& s) { s.runner.next_sample = -1.0; }},
      {"next_sample", [&](RunSnapshot& s) { s.runner.next_sample = inf; }},
      {"end_step", [&](RunSnapshot& s) { s.runner.end_step = sc.step_count + 1; }},
      {"failures_seen", [](RunSnapshot& s) { s.runner.failures_seen = 99; }},
      {"orientation[3]", [](RunSnapshot& s) { s.state.orientation[3].coeffs() *= 2.0; }},
      {"position[2]", [](RunSnapshot& s) { s.state.position[2].x() = std::nan(""); }},
      {"bonds[1].envelope", [](RunSnapshot& s) { s.state.bonds[1].bending.envelope = -1.0; }},
      {"time", [&](RunSnapshot& s) { s.state.time = -inf; }},
      {"wall_seconds", [](RunSnapshot& s) { s.runner.wall_seconds = -5.0; }},
      {"energy.plastic_work", [&](RunSnapshot& s) { s.state.energy.plastic_work = inf; }},
  };
  for (const auto& [field, edit] : edits) {
    SCOPED_TRACE(field);
    RunSnapshot edited = after_failure;
    edit(edited);
    // Through the file format, with its checksum recomputed: a valid file.
    const Checkpoint back =
        decode_checkpoint(encode_checkpoint(edited, text, "x.toml"), "c.bin", text, "x.toml");
    try {
      check_snapshot_fits(sc, back.snapshot, "c.bin");
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("c.bin: checkpoint field '" + field + "'"));
    }
  }
}

TEST(EditedCheckpoint, ContactIdsAndBoxesAreCheckedAgainstTheColliders) {
  const std::string text = read_text(example_path("press_three_point.toml"));
  const CompiledScenario sc = compile_text(text);
  const RunSnapshot during = snapshot_at(sc, 0.05);
  ASSERT_FALSE(during.state.contacts.active.empty());
  EXPECT_NO_THROW(check_snapshot_fits(sc, during, "c.bin"));
  RunSnapshot edited = during;
  edited.state.contacts.active[0].b = 1u << 30;
  EXPECT_THROW(check_snapshot_fits(sc, edited, "c.bin"), InputError);
  edited = during;
  edited.state.contacts.boxes[1].id = edited.state.contacts.boxes[0].id;
  try {
    check_snapshot_fits(sc, edited, "c.bin");
    ADD_FAILURE() << "a collider listed twice was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("checkpoint field 'contact boxes[1].id'"));
    EXPECT_THAT(e.what(), HasSubstr("listed twice"));
  }
}

// Random bytes of a real checkpoint changed, the checksum recomputed (a fixed seed): each file is
// refused with an InputError, or fits and resumes (an unstable one may then throw
// SimulationError); nothing crashes or hangs (the sanitizer build runs it too).
TEST(EditedCheckpoint, MutatedBytesWithTheirChecksumRecomputedAreRefusedOrResumeCleanly) {
  const std::string text = read_text(example_path("press_three_point.toml"));
  const CompiledScenario sc = compile_text(text);
  const std::string bytes = encode_checkpoint(snapshot_at(sc, 0.05), text, "x.toml");
  std::mt19937_64 rng(test_seed(15));
  constexpr int kTrials = 500;
  int refused = 0, resumed = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    std::string mutated = bytes;
    const int changes = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < changes; ++k)
      mutated[rng() % (mutated.size() - 8)] = static_cast<char>(rng());
    const std::uint64_t checksum = fnv1a64(std::string_view(mutated).substr(0, mutated.size() - 8));
    for (int b = 0; b < 8; ++b)
      mutated[mutated.size() - 8 + static_cast<std::size_t>(b)] = static_cast<char>(checksum >> (8 * b));
    try {
      Checkpoint c = decode_checkpoint(mutated, "c.bin", text, "x.toml");
      check_snapshot_fits(sc, c.snapshot, "c.bin");
      Runner runner(sc, std::move(c.snapshot), RunOptions{});
      runner.advance(runner.state().step + 50);
      const RunResult r = runner.finish();  // and every output of it
      EXPECT_FALSE(summary_json(sc, r).dump().empty());
      EXPECT_FALSE((history_csv(r.history) + bonds_csv(sc, r.final_state) +
                    shape_csv(sc.model, r.positions_at_peak) + trajectory_csv(r.trajectories))
                       .empty());
      ++resumed;
    } catch (const InputError&) {
      ++refused;
    } catch (const SimulationError&) {
      ++resumed;
    }
  }
  EXPECT_EQ(refused + resumed, kTrials);
  std::cout << refused << " of " << kTrials << " mutated checkpoints refused\n";
  EXPECT_GT(refused, 0) << "some mutations must be refused";
}

// --- Stop and resume in-process -----------------------------------------------------------------

std::string history_and_bonds(const CompiledScenario& sc, const RunResult& r) {
  return history_csv(r.history) + bonds_csv(sc, r.final_state);
}

void expect_same_result(const CompiledScenario& sc, const RunResult& a, const RunResult& b) {
  EXPECT_EQ(history_csv(a.history), history_csv(b.history));
  EXPECT_EQ(bonds_csv(sc, a.final_state), bonds_csv(sc, b.final_state));
  EXPECT_EQ(state_bytes(a.final_state), state_bytes(b.final_state));
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_TRUE(same_bits(a.peak_load, b.peak_load));
  EXPECT_TRUE(same_bits(a.deflection_at_peak, b.deflection_at_peak));
  EXPECT_TRUE(same_bits(a.elastic_stiffness, b.elastic_stiffness));
  EXPECT_TRUE(same_bits(a.first_yield_load, b.first_yield_load));
  EXPECT_TRUE(same_bits(a.first_yield_time, b.first_yield_time));
  EXPECT_EQ(a.stopped_after_failure, b.stopped_after_failure);
  nlohmann::json sa = summary_json(sc, a), sb = summary_json(sc, b);
  for (nlohmann::json* j : {&sa, &sb})
    for (const char* key : {"wall_time", "node_steps_per_second"}) j->erase(key);
  EXPECT_EQ(sa, sb);
}

// Runs `text` whole, then again stopped at each of `fractions` of its end time (-1: just after the
// first failure) and resumed, from where it stopped and from its first checkpoint: the same
// result, bit for bit.
void expect_resumed_anywhere_as_whole(const std::string& text, const std::vector<double>& fractions) {
  const CompiledScenario sc = compile_text(text);
  const RunResult whole = run(sc);
  for (const double fraction : fractions) {
    SCOPED_TRACE(fraction);
    volatile std::sig_atomic_t stop = 0;
    std::vector<std::string> files;  // the first checkpoint and those from the stop on
    RunOptions options;
    options.checkpoint_interval = whole.end_time / 1000.0;
    options.on_checkpoint = [&](const RunSnapshot& s) {
      if (files.empty() || stop != 0) files.push_back(encode_checkpoint(s, text, "x.toml"));
      if (fraction < 0 ? !s.state.failures.empty() : s.state.time >= fraction * whole.end_time)
        stop = SIGTERM;
    };
    options.stop_requested = &stop;
    const RunResult first = run(sc, options);
    ASSERT_TRUE(first.interrupted);
    ASSERT_GE(files.size(), 2u);
    if (fraction < 0) {
      EXPECT_FALSE(first.final_state.failures.empty());
    }
    // From where it stopped, and from the first periodic checkpoint.
    for (const std::string* file : {&files.back(), &files.front()}) {
      Checkpoint c = decode_checkpoint(*file, "c.bin", text, "x.toml");
      EXPECT_LT(c.snapshot.state.step, whole.steps);
      const RunResult rest = run(sc, std::move(c.snapshot));
      EXPECT_FALSE(rest.interrupted);
      EXPECT_GT(rest.start_step, 0);
      expect_same_result(sc, whole, rest);
    }
  }
}

TEST(Resume, ThreePointBendingStoppedAnywhereIsBitIdenticalToTheWholeRun) {
  // Before the first yield, during the unloading, after the failure (-1), 2 ms before the end.
  const std::string text = rich_scenario();
  const RunResult whole = run(compile_text(text));
  ASSERT_FALSE(whole.final_state.failures.empty());
  ASSERT_TRUE(whole.stopped_after_failure);
  expect_resumed_anywhere_as_whole(text, {0.1, 0.5, -1.0});
}

TEST(Resume, DropWeightImpactStoppedAnywhereIsBitIdenticalToTheWholeRun) {
  // Rigid bodies and contacts: during the impact (contact from the start, for about half of the
  // run), and during the rebound.
  const std::string text = read_text(example_path("drop_weight_impact.toml"));
  const RunResult whole = run(compile_text(text));
  ASSERT_FALSE(whole.final_state.body_position.empty());
  expect_resumed_anywhere_as_whole(text, {0.1, 0.3, 0.8});
}

// A rock into a clamped log (the example, cut to its first impacts): the per-stem impact ledger
// (physics/stem_impacts.hpp) goes on across a resume: summary.json "stems" is the same.
TEST(Resume, ARockIntoALogStoppedDuringItsImpactsIsBitIdenticalToTheWholeRun) {
  const std::string text = replaced(read_text(example_path("rockfall/sphere_into_log.toml")),
                                    "duration = 4.5", "duration = 2.0");
  const RunResult whole = run(compile_text(text));
  ASSERT_EQ(whole.stems.size(), 1u);
  ASSERT_GE(whole.stems[0].impact_count, 1);
  const double impact = whole.stems[0].impact_times[0] / whole.end_time;
  expect_resumed_anywhere_as_whole(text, {0.5 * impact, impact + 0.01, 0.9});
}

// A stump anchored at its base and guyed by a cable to the ground, pushed over by a load that
// rises until the cable breaks and the anchor yields and lets go: both kinds of structure, in
// every phase of their laws.
std::string structures_scenario() {
  return R"([simulation]
duration = 0.22

[materials.spruce]
youngs_modulus = 13e9
density = 900
modulus_of_rupture = 50e6
elastic_limit_ratio = 0.6

[[stems]]
name = "stump"
material = "spruce"
start = [0, 0, 0]
end = [0, 0, 1.5]
diameter = 0.3
segments = 3

[[anchors]]
stem = "stump"
node = 0
stiffness = 2e6
yield_moment = 1e4
plastic_stiffness = 2e5
failure_rotation = 0.03

[[cables]]
stem = "stump"
node = -1
anchor_point = [-3, 0, 0]
stiffness = 2e5
breaking_force = 1e3

[[loads]]
stem = "stump"
node = -1
force = [3e4, 0, 0]
ramp = { times = [0, 0.5], values = [0, 1] }

[output]
history_interval = 0.002
)";
}

TEST(Resume, AnAnchoredStumpAndACableStoppedAnywhereAreBitIdenticalToTheWholeRun) {
  const std::string text = structures_scenario();
  const RunResult whole = run(compile_text(text));
  const AnchorState& a = whole.final_state.anchors.at(0);
  const CableState& c = whole.final_state.cables.at(0);
  ASSERT_TRUE(c.broken);
  ASSERT_TRUE(a.law.released);
  // Before anything gives, after the cable broke (the anchor plastic), after the release.
  ASSERT_LT(c.broken_time, a.yield_time);
  ASSERT_LT(a.yield_time, 0.7 * whole.end_time);
  ASSERT_GT(a.released_time, 0.7 * whole.end_time);
  ASSERT_LT(a.released_time, 0.85 * whole.end_time);
  const double broken = c.broken_time / whole.end_time;
  expect_resumed_anywhere_as_whole(text, {0.5 * broken, 0.5 * (broken + 0.7), 0.85});
}

TEST(Resume, AnInterruptedRunReportsWhereItStopped) {
  const CompiledScenario sc = compile_text(rich_scenario());
  volatile std::sig_atomic_t stop = SIGINT;  // at the first check
  RunSnapshot last;
  RunOptions options;
  options.on_checkpoint = [&](const RunSnapshot& s) { last = s; };
  options.stop_requested = &stop;
  const RunResult r = run(sc, options);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.steps, 1) << "the flag is read at every step";
  EXPECT_EQ(last.state.step, 1) << "a checkpoint is written when a run is stopped";
  EXPECT_EQ(r.history.at(r.history.row_count() - 1, 0), r.end_time) << "the curve up to there";
  EXPECT_TRUE(summary_json(sc, r)["interrupted"].get<bool>());
  EXPECT_FALSE(summary_json(sc, run(compile_text(kSmallScenario)))["interrupted"].get<bool>());
}

// --- Determinism ----------------------------------------------------------------------------------

// The same scenario gives the same bytes run after run: history.csv, bonds.csv and the final
// State. (No threads are used yet; when they are, 1 against 2 threads belongs here too.)
TEST(Determinism, TheSameScenarioGivesBitIdenticalOutputsRunAfterRun) {
  const CompiledScenario sc = compile_text(rich_scenario());
  std::vector<std::uint64_t> outputs, states;
  for (int k = 0; k < 2; ++k) {
    const RunResult r = run(sc);
    outputs.push_back(fnv1a64(history_and_bonds(sc, r)));
    states.push_back(fnv1a64(state_bytes(r.final_state)));
  }
  EXPECT_EQ(outputs[0], outputs[1]);
  EXPECT_EQ(states[0], states[1]);
  // A fresh compile of the same text too.
  const CompiledScenario again = compile_text(rich_scenario());
  const RunResult r = run(again);
  EXPECT_EQ(fnv1a64(history_and_bonds(again, r)), outputs[0]);
  EXPECT_EQ(fnv1a64(state_bytes(r.final_state)), states[0]);
}

// --- The real binary --------------------------------------------------------------------------------

class Binary : public ::testing::Test {
 protected:
  // Starts `stemdem ARGS` in the temporary folder, stdout and stderr to files there.
  Child spawn(const std::vector<std::string>& args) const { return test::spawn_stemdem(dir_.path(), args); }

  Outcome stemdem(const std::vector<std::string>& args) const { return test::run_stemdem(dir_.path(), args); }

  fs::path path(const std::string& name) const { return dir_.path() / name; }

  // Waits until `file` exists (a checkpoint appears by rename: whole), or the child has ended.
  static bool wait_for(const fs::path& file, const Child& c) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < give_up) {
      if (fs::exists(file)) return true;
      int status = 0;
      if (::waitpid(c.pid, &status, WNOHANG) == c.pid) {
        ADD_FAILURE() << "stemdem ended before writing " << file << ":\n" << read_text(c.err);
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ADD_FAILURE() << "no " << file << " after 60 s";
    return false;
  }

  // Runs `scenario` with checkpoints, uninterrupted, into `name`; returns its wall time.
  double reference_run(const std::string& scenario, const std::string& name) {
    const auto start = std::chrono::steady_clock::now();
    const Outcome o = stemdem({"run", scenario, "--quiet", "--out", name, "--checkpoint-interval", kInterval});
    EXPECT_EQ(o.exit_code(), 0) << o.err;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  // The files of two run folders are those of the same run: every CSV and every ParaView file
  // byte for byte, the same scenario copy, summary.json but for its wall times, the same final
  // State.
  void expect_same_run(const std::string& a, const std::string& b) const {
    int paraview = 0;
    for (const auto& entry : fs::directory_iterator(path(a) / "paraview")) {
      ++paraview;
      const fs::path other = path(b) / "paraview" / entry.path().filename();
      EXPECT_TRUE(read_text(entry.path()) == read_text(other))
          << "paraview/" << entry.path().filename().string() << " differs";
    }
    EXPECT_EQ(paraview, std::distance(fs::directory_iterator(path(b) / "paraview"), fs::directory_iterator{}))
        << "the same ParaView files";
    EXPECT_GE(paraview, 10) << "the examples write ParaView frames";
    int csv = 0;
    for (const auto& entry : fs::directory_iterator(path(a))) {
      if (entry.path().extension() != ".csv") continue;
      ++csv;
      const fs::path other = path(b) / entry.path().filename();
      EXPECT_TRUE(read_text(entry.path()) == read_text(other)) << entry.path().filename() << " differs";
    }
    EXPECT_GE(csv, 2) << "history.csv and bonds.csv at least";
    EXPECT_EQ(read_text(path(a) / "scenario.toml"), read_text(path(b) / "scenario.toml"));
    nlohmann::json sa = nlohmann::json::parse(read_text(path(a) / "summary.json"));
    nlohmann::json sb = nlohmann::json::parse(read_text(path(b) / "summary.json"));
    for (nlohmann::json* j : {&sa, &sb})
      for (const char* key : {"wall_time", "node_steps_per_second"}) j->erase(key);
    EXPECT_EQ(sa, sb);
    const std::string text = read_text(path(a) / "scenario.toml");
    const Checkpoint ca = read_checkpoint((path(a) / kCheckpointFileName).string(), text, "a");
    const Checkpoint cb = read_checkpoint((path(b) / kCheckpointFileName).string(), text, "b");
    EXPECT_TRUE(state_bytes(ca.snapshot.state) == state_bytes(cb.snapshot.state))
        << "the final states differ";
  }

  // Interrupts a run of `scenario` with `sig` at a random moment after its first checkpoint,
  // checks what it leaves, resumes it and compares it with an uninterrupted run.
  void interrupt_and_resume(int sig, const std::string& scenario = bending()) {
    const double wall = reference_run(scenario, "whole");
    std::mt19937_64 rng(test_seed(20160326));
    const auto start = std::chrono::steady_clock::now();
    const Child c = spawn({"run", scenario, "--out", "cut", "--checkpoint-interval", kInterval});
    ASSERT_TRUE(wait_for(path("cut") / kCheckpointFileName, c));
    const double first = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double delay = std::uniform_real_distribution<double>(0.0, std::max(0.0, 0.6 * (wall - first)))(rng);
    std::cout << fmt::format("[ moment   ] first checkpoint after {:.3f} s, signal {} {:.3f} s later "
                             "(the whole run takes {:.3f} s)\n", first, sig, delay, wall);
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    ::kill(c.pid, sig);
    const Outcome o = finish(c);
    if (sig == SIGKILL) {
      EXPECT_TRUE(WIFSIGNALED(o.status) || o.exit_code() == 0);
      if (!WIFSIGNALED(o.status)) std::cout << "[ note     ] the run ended before SIGKILL\n";
    } else {
      ASSERT_TRUE(o.exited()) << "status " << o.status;
      if (o.exit_code() == 0) {
        std::cout << "[ note     ] the run ended before the signal\n";
      } else {
        EXPECT_EQ(o.exit_code(), 128 + sig) << o.err;
        EXPECT_THAT(o.err, HasSubstr(sig == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"));
        EXPECT_THAT(o.err, HasSubstr("resume with: stemdem run --resume cut"));
        const nlohmann::json summary = nlohmann::json::parse(read_text(path("cut") / "summary.json"));
        EXPECT_TRUE(summary["interrupted"].get<bool>());
        const nlohmann::json whole = nlohmann::json::parse(read_text(path("whole") / "summary.json"));
        EXPECT_LT(summary["end_time"].get<double>(), whole["end_time"].get<double>());
        const nlohmann::json manifest = nlohmann::json::parse(read_text(path("cut") / "manifest.json"));
        EXPECT_EQ(manifest["status"], "interrupted");
        EXPECT_TRUE(manifest["end_time"].is_string());
        EXPECT_TRUE(fs::exists(path("cut") / "history.csv"));
        EXPECT_TRUE(fs::exists(path("cut") / "bonds.csv"));
      }
    }
    const std::string text = read_text(path("cut") / "scenario.toml");
    const std::int64_t from =
        read_checkpoint((path("cut") / kCheckpointFileName).string(), text, "s").snapshot.state.step;
    const Outcome resumed = stemdem({"run", "--resume", "cut"});
    ASSERT_EQ(resumed.exit_code(), 0) << resumed.err;
    EXPECT_THAT(resumed.out, HasSubstr(fmt::format("resuming from cut/checkpoint.bin at step {}", from)));
    const nlohmann::json manifest = nlohmann::json::parse(read_text(path("cut") / "manifest.json"));
    EXPECT_TRUE(manifest["resumed"].get<bool>());
    EXPECT_EQ(manifest["resumed_from_step"].get<std::int64_t>(), from);
    EXPECT_EQ(manifest["status"], "stopped after failure");
    EXPECT_EQ(manifest["checkpoint_interval"].get<double>(), 0.05) << "kept from the first part";
    expect_same_run("whole", "cut");
  }

  // The three-point bending example: about a second, to failure at 0.74 s; 14 checkpoints.
  static std::string bending() { return example_path("three_point_bending.toml").string(); }
  // The press test of the same, with cylinder supports and nose: bodies and contacts too.
  static std::string press() { return example_path("press_three_point.toml").string(); }
  static constexpr const char* kInterval = "0.05";
  TempDir dir_;
};

TEST_F(Binary, KilledAtARandomMomentAndResumedGivesTheSameFiles) { interrupt_and_resume(SIGKILL); }

TEST_F(Binary, APressTestWithBodiesKilledAndResumedGivesTheSameFiles) {
  interrupt_and_resume(SIGKILL, press());
}

TEST_F(Binary, SigtermWritesACheckpointAndOutputsExits143AndResumes) {
  interrupt_and_resume(SIGTERM);
}

TEST_F(Binary, SigintWritesACheckpointAndOutputsExits130AndResumes) { interrupt_and_resume(SIGINT); }

TEST_F(Binary, DefaultRunWritesItsScenarioAndManifest) {
  const Outcome o = stemdem({"run", "--quiet", "--out", "d"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  EXPECT_EQ(read_text(path("d") / "scenario.toml"), std::string(default_scenario_toml()));
  EXPECT_FALSE(fs::exists(path("d") / kCheckpointFileName)) << "no checkpoints asked for";
  const nlohmann::json m = nlohmann::json::parse(read_text(path("d") / "manifest.json"));
  EXPECT_EQ(m["stemdem_version"], kVersion);
  EXPECT_EQ(m["git_revision"], kGitRevision);
  EXPECT_EQ(m["scenario_file"], kDefaultScenarioName);
  EXPECT_EQ(m["scenario_copy"], "scenario.toml");
  EXPECT_EQ(m["scenario"], resolved_inputs_json(compile(
                              parse_scenario(default_scenario_toml(), kDefaultScenarioName))));
  EXPECT_GT(m["dt"].get<double>(), 0.0);
  EXPECT_EQ(m["threads"], 1);
  EXPECT_FALSE(m["host"].get<std::string>().empty());
  const std::string iso = "[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z";
  EXPECT_THAT(m["start_time"].get<std::string>(), ::testing::MatchesRegex(iso));
  EXPECT_THAT(m["end_time"].get<std::string>(), ::testing::MatchesRegex(iso));
  EXPECT_LE(m["start_time"].get<std::string>(), m["end_time"].get<std::string>());
  EXPECT_THAT(m["status"].get<std::string>(), ::testing::AnyOf("completed", "stopped after failure"));
  EXPECT_FALSE(m["resumed"].get<bool>());
  EXPECT_TRUE(m["checkpoint_interval"].is_null());
}

TEST_F(Binary, ManifestOfACompletedRunAndTheIntervalOfTheScenarioFile) {
  write_text(path("small.toml"), std::string(kSmallScenario) + "checkpoint_interval = 0.004\n");
  Outcome o = stemdem({"run", "small.toml", "--out", "s"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("manifest.json, scenario.toml, checkpoint.bin"));
  nlohmann::json m = nlohmann::json::parse(read_text(path("s") / "manifest.json"));
  EXPECT_EQ(m["status"], "completed");
  EXPECT_EQ(m["scenario_file"], "small.toml");
  EXPECT_EQ(m["checkpoint_interval"].get<double>(), 0.004);
  EXPECT_EQ(read_text(path("s") / "scenario.toml"), read_text(path("small.toml")));
  EXPECT_TRUE(fs::exists(path("s") / kCheckpointFileName));
  // The command line overrides the file.
  o = stemdem({"run", "small.toml", "--out", "s", "--checkpoint-interval", "0.003", "-q"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  m = nlohmann::json::parse(read_text(path("s") / "manifest.json"));
  EXPECT_EQ(m["checkpoint_interval"].get<double>(), 0.003);
  // Resuming a completed run writes the same files again.
  const std::string history = read_text(path("s") / "history.csv");
  o = stemdem({"run", "--resume", "s", "-q"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  EXPECT_TRUE(read_text(path("s") / "history.csv") == history);
}

TEST_F(Binary, ANewRunInAFolderRemovesTheCheckpointOfTheOldOne) {
  write_text(path("small.toml"), kSmallScenario);
  ASSERT_EQ(stemdem({"run", "small.toml", "-q", "--out", "s", "--checkpoint-interval", "0.004"}).exit_code(), 0);
  ASSERT_TRUE(fs::exists(path("s") / kCheckpointFileName));
  ASSERT_EQ(stemdem({"run", "small.toml", "-q", "--out", "s"}).exit_code(), 0);
  EXPECT_FALSE(fs::exists(path("s") / kCheckpointFileName));
  const Outcome o = stemdem({"run", "--resume", "s"});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("s/checkpoint.bin: cannot read checkpoint: no such file"));
}

TEST_F(Binary, ResumeRefusesAnEditedScenarioOrADamagedCheckpoint) {
  write_text(path("small.toml"), kSmallScenario);
  ASSERT_EQ(stemdem({"run", "small.toml", "-q", "--out", "s", "--checkpoint-interval", "0.004"}).exit_code(), 0);
  const std::string original = read_text(path("s") / "scenario.toml");
  write_text(path("s") / "scenario.toml", original + "# edited\n");
  Outcome o = stemdem({"run", "--resume", "s"});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("error: s/checkpoint.bin: checkpoint of a different scenario"));
  EXPECT_THAT(o.err, HasSubstr("s/scenario.toml"));
  write_text(path("s") / "scenario.toml", original);
  std::string bytes = read_text(path("s") / kCheckpointFileName);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
  write_text(path("s") / kCheckpointFileName, bytes);
  o = stemdem({"run", "--resume", "s"});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("error: s/checkpoint.bin: corrupted checkpoint"));
}

TEST_F(Binary, BadResumeAndIntervalOptionsExitWith2) {
  write_text(path("small.toml"), kSmallScenario);
  Outcome o = stemdem({"run", "--resume", "no_such_folder"});
  EXPECT_EQ(o.exit_code(), 2);
  EXPECT_THAT(o.err, HasSubstr("no_such_folder: cannot resume: no such run folder"));
  EXPECT_EQ(stemdem({"run", "small.toml", "--resume", "s"}).exit_code(), 2);
  EXPECT_EQ(stemdem({"run", "--out", "x", "--resume", "s"}).exit_code(), 2);
  for (const char* bad : {"0", "-1", "abc"})
    EXPECT_EQ(stemdem({"run", "small.toml", "--checkpoint-interval", bad}).exit_code(), 2) << bad;
  EXPECT_FALSE(fs::exists(path("out"))) << "nothing written for bad input";
  o = stemdem({"run", "--help"});
  EXPECT_THAT(o.out, HasSubstr("--resume"));
  EXPECT_THAT(o.out, HasSubstr("--checkpoint-interval"));
}

// The stop handlers are in place before the set-up: a signal while a large model compiles (200 000
// segments: about 0.5 s in the release build; the handler is installed before the scenario is even
// read) ends the command at once with nothing written.
TEST_F(Binary, ASignalDuringTheCompilationEndsTheRunWithNothingWritten) {
  std::string text = read_text(example_path("three_point_bending.toml"));
  text = replaced(text, "segments = 20 ", "segments = 200000 ");
  write_text(path("big.toml"), text);
  const Child c = spawn({"run", "big.toml", "--out", "big"});
  // The signal goes once the child catches SIGTERM (its handler is in place: /proc's SigCgt
  // mask), not after a guessed delay: a sanitizer build takes longer than that to reach main().
  const auto caught = [&] {
    std::ifstream status("/proc/" + std::to_string(c.pid) + "/status");
    for (std::string line; std::getline(status, line);)
      if (line.rfind("SigCgt:", 0) == 0)
        return ((std::stoull(line.substr(7), nullptr, 16) >> (SIGTERM - 1)) & 1u) != 0;
    return false;
  };
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!caught() && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  ::kill(c.pid, SIGTERM);
  const Outcome o = finish(c);
  ASSERT_TRUE(o.exited()) << "status " << o.status;
  EXPECT_EQ(o.exit_code(), 128 + SIGTERM) << o.err;
  EXPECT_THAT(o.err, HasSubstr("stopped by signal 15 before the run started: nothing written"));
  EXPECT_FALSE(fs::exists(path("big")));
}

TEST_F(Binary, AFailedRunRecordsItInTheManifest) {
  write_text(path("small.toml"), kSmallScenario);
  // The output cannot be written: a folder of that name, with a file in it (a new run removes
  // the files of an earlier one, and an empty folder with them).
  fs::create_directories(path("s") / "history.csv");
  write_text(path("s") / "history.csv" / "keep", "");
  const Outcome o = stemdem({"run", "small.toml", "-q", "--out", "s"});
  EXPECT_EQ(o.exit_code(), 1);
  const nlohmann::json m = nlohmann::json::parse(read_text(path("s") / "manifest.json"));
  EXPECT_THAT(m["status"].get<std::string>(), StartsWith("failed: "));
  EXPECT_THAT(m["status"].get<std::string>(), HasSubstr("history.csv"));
  EXPECT_TRUE(m["end_time"].is_string());
}

}  // namespace
}  // namespace stemdem
