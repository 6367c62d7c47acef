#include "io/checkpoint.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/version.hpp"
#include "io/csv.hpp"

namespace stemdem {

// Every field of these structs must be written and read by its pair below. When a struct changes
// size, one of these fails: extend the pair, bump kCheckpointFormatVersion, then update the size.
// (Sizes of x86-64 / AArch64 with libstdc++: std::vector is 24 bytes, Vec2 is 16-byte aligned.)
static_assert(sizeof(BendingState) == 48,
              "BendingState changed: update write_binary/read_binary(BendingState) in "
              "src/io/checkpoint.cpp, bump kCheckpointFormatVersion, then this size");
static_assert(sizeof(BondState) == 128,
              "BondState changed: update write_binary/read_binary(BondState) in "
              "src/io/checkpoint.cpp, bump kCheckpointFormatVersion, then this size");
static_assert(sizeof(FailureEvent) == 56,
              "FailureEvent changed: update write_binary/read_binary(FailureEvent) in "
              "src/io/checkpoint.cpp, bump kCheckpointFormatVersion, then this size");
static_assert(sizeof(EnergyLedger) == 18 * sizeof(double),
              "EnergyLedger changed: update write_binary/read_binary(EnergyLedger) in "
              "src/io/checkpoint.cpp, bump kCheckpointFormatVersion, then this size");
static_assert(sizeof(ContactMemory) == 48,
              "ContactMemory changed: update write_binary/read_binary(ContactMemory) in "
              "src/io/checkpoint.cpp, bump kCheckpointFormatVersion, then this size");
static_assert(sizeof(Contact) == 152,
              "Contact changed: update write_binary/read_binary(Contact) in "
              "src/io/checkpoint.cpp, bump kCheckpointFormatVersion, then this size");
static_assert(sizeof(ColliderBox) == 56,
              "ColliderBox changed: update write_binary/read_binary(ColliderBox) in "
              "src/io/checkpoint.cpp, bump kCheckpointFormatVersion, then this size");
static_assert(sizeof(ContactSet) == 2 * 24,
              "ContactSet changed: update write_binary/read_binary(ContactSet) in "
              "src/io/checkpoint.cpp, bump kCheckpointFormatVersion, then this size");
// State::workspace is not stored: a step writes it before it reads it (physics/state.hpp).
static_assert(sizeof(State) == 16 + 20 * 24 + sizeof(ContactSet) + sizeof(EnergyLedger) + 8 +
                                   sizeof(StepWorkspace),
              "State changed: update write_binary/read_binary(State) in src/io/checkpoint.cpp, "
              "bump kCheckpointFormatVersion, then this size");
static_assert(sizeof(HistoryTable) == 3 * 24,
              "HistoryTable changed: update write_binary/read_binary(HistoryTable) in "
              "src/io/checkpoint.cpp, bump kCheckpointFormatVersion, then this size");
static_assert(sizeof(BondSamples) == 24 + 16,
              "BondSamples changed: update write_binary/read_binary(BondSamples) in "
              "src/io/checkpoint.cpp, bump kCheckpointFormatVersion, then this size");
static_assert(sizeof(RunProgress) == sizeof(HistoryTable) + 80 + sizeof(BondSamples) + 2 * 24,
              "RunProgress changed: update write_binary/read_binary(RunProgress) in "
              "src/io/checkpoint.cpp, bump kCheckpointFormatVersion, then this size");

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 1099511628211ull;
  }
  return h;
}

// --- ByteWriter / ByteReader -------------------------------------------------------------------

void ByteWriter::u32(std::uint32_t v) {
  for (int k = 0; k < 4; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
}

void ByteWriter::u64(std::uint64_t v) {
  for (int k = 0; k < 8; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
}

void ByteWriter::f64(double v) {
  std::uint64_t bits = 0;
  static_assert(sizeof bits == sizeof v);
  std::memcpy(&bits, &v, sizeof v);
  u64(bits);
}

void ByteWriter::str(std::string_view v) {
  u32(static_cast<std::uint32_t>(v.size()));
  out_.append(v);
}

std::string_view ByteReader::take(std::size_t n) {
  if (n > remaining())
    throw CheckpointDecodeError(
        fmt::format("the data ends at byte {} where {} more were expected", in_.size(), n));
  const std::string_view out = in_.substr(pos_, n);
  pos_ += n;
  return out;
}

std::uint8_t ByteReader::u8() { return static_cast<std::uint8_t>(take(1)[0]); }

std::uint32_t ByteReader::u32() {
  const std::string_view b = take(4);
  std::uint32_t v = 0;
  for (int k = 0; k < 4; ++k) v |= std::uint32_t{static_cast<std::uint8_t>(b[static_cast<std::size_t>(k)])} << (8 * k);
  return v;
}

std::uint64_t ByteReader::u64() {
  const std::string_view b = take(8);
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= std::uint64_t{static_cast<std::uint8_t>(b[static_cast<std::size_t>(k)])} << (8 * k);
  return v;
}

double ByteReader::f64() {
  const std::uint64_t bits = u64();
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

bool ByteReader::boolean() {
  const std::size_t at = pos_;
  const std::uint8_t v = u8();
  if (v > 1) throw CheckpointDecodeError(fmt::format("byte {} should be a bool (0 or 1), is {}", at, v));
  return v == 1;
}

std::string ByteReader::str() {
  const std::uint32_t n = u32();
  return std::string(take(n));
}

std::size_t ByteReader::count(std::size_t min_bytes) {
  const std::size_t at = pos_;
  const std::uint64_t n = u64();
  if (min_bytes > 0 && n > remaining() / min_bytes)
    throw CheckpointDecodeError(
        fmt::format("byte {}: an array of {} elements does not fit in the {} bytes left", at, n,
                    remaining()));
  return static_cast<std::size_t>(n);
}

// --- Small values and arrays -------------------------------------------------------------------

namespace {

void write_binary(ByteWriter& w, double v) { w.f64(v); }
void read_binary(ByteReader& r, double& v) { v = r.f64(); }
void write_binary(ByteWriter& w, const std::string& v) { w.str(v); }
void read_binary(ByteReader& r, std::string& v) { v = r.str(); }

void write_binary(ByteWriter& w, const Vec2& v) {
  w.f64(v.x());
  w.f64(v.y());
}
void read_binary(ByteReader& r, Vec2& v) {
  v.x() = r.f64();
  v.y() = r.f64();
}
void write_binary(ByteWriter& w, const Vec3& v) {
  for (int k = 0; k < 3; ++k) w.f64(v(k));
}
void read_binary(ByteReader& r, Vec3& v) {
  for (int k = 0; k < 3; ++k) v(k) = r.f64();
}
void write_binary(ByteWriter& w, const Quat& q) {  // x, y, z, w (Eigen's storage order)
  for (int k = 0; k < 4; ++k) w.f64(q.coeffs()(k));
}
void read_binary(ByteReader& r, Quat& q) {
  for (int k = 0; k < 4; ++k) q.coeffs()(k) = r.f64();
}

template <typename T>
void write_binary(ByteWriter& w, const std::vector<T>& v) {
  w.count(v.size());
  for (const T& item : v) write_binary(w, item);
}
template <typename T>
void read_binary(ByteReader& r, std::vector<T>& v) {
  v.clear();
  v.resize(r.count(1));
  for (T& item : v) read_binary(r, item);
}

}  // namespace

// --- One pair per struct -----------------------------------------------------------------------

void write_binary(ByteWriter& w, const BendingState& v) {
  write_binary(w, v.moment);
  w.f64(v.envelope);
  w.f64(v.plastic_work);
  w.boolean(v.yielded);
  w.boolean(v.broken);
}
void read_binary(ByteReader& r, BendingState& v) {
  read_binary(r, v.moment);
  v.envelope = r.f64();
  v.plastic_work = r.f64();
  v.yielded = r.boolean();
  v.broken = r.boolean();
}

void write_binary(ByteWriter& w, const BondState& v) {
  write_binary(w, v.bending);
  write_binary(w, v.theta_bending);
  w.f64(v.normal_force);
  write_binary(w, v.shear_force);
  w.f64(v.twist_moment);
  w.f64(v.axial_strain);
  w.f64(v.broken_time);
}
void read_binary(ByteReader& r, BondState& v) {
  read_binary(r, v.bending);
  read_binary(r, v.theta_bending);
  v.normal_force = r.f64();
  read_binary(r, v.shear_force);
  v.twist_moment = r.f64();
  v.axial_strain = r.f64();
  v.broken_time = r.f64();
}

void write_binary(ByteWriter& w, const FailureEvent& v) {
  w.i32(v.bond);
  w.i32(v.stem);
  w.i32(v.bond_in_stem);
  w.f64(v.time);
  write_binary(w, v.position);
  w.f64(v.moment);
}
void read_binary(ByteReader& r, FailureEvent& v) {
  v.bond = r.i32();
  v.stem = r.i32();
  v.bond_in_stem = r.i32();
  v.time = r.f64();
  read_binary(r, v.position);
  v.moment = r.f64();
}

void write_binary(ByteWriter& w, const EnergyLedger& v) {
  for (const double x :
       {v.kinetic_translation, v.kinetic_rotation, v.elastic_normal, v.elastic_shear,
        v.elastic_twist, v.elastic_bending, v.plastic_work, v.bond_damping, v.local_damping,
        v.fracture_released, v.work_external_loads, v.work_gravity, v.work_prescribed,
        v.kinetic_bodies, v.contact_elastic, v.contact_damping, v.contact_plastic, v.friction})
    w.f64(x);
}
void read_binary(ByteReader& r, EnergyLedger& v) {
  for (double* x :
       {&v.kinetic_translation, &v.kinetic_rotation, &v.elastic_normal, &v.elastic_shear,
        &v.elastic_twist, &v.elastic_bending, &v.plastic_work, &v.bond_damping, &v.local_damping,
        &v.fracture_released, &v.work_external_loads, &v.work_gravity, &v.work_prescribed,
        &v.kinetic_bodies, &v.contact_elastic, &v.contact_damping, &v.contact_plastic, &v.friction})
    *x = r.f64();
}

void write_binary(ByteWriter& w, const ContactMemory& v) {
  write_binary(w, v.tangential_force);
  w.f64(v.max_overlap);
  w.f64(v.elastic_normal_force);
  w.f64(v.overlap);
}
void read_binary(ByteReader& r, ContactMemory& v) {
  read_binary(r, v.tangential_force);
  v.max_overlap = r.f64();
  v.elastic_normal_force = r.f64();
  v.overlap = r.f64();
}

void write_binary(ByteWriter& w, const Contact& v) {
  w.u64(v.key);
  w.u32(v.a);
  w.u32(v.b);
  write_binary(w, v.memory);
  write_binary(w, v.point);
  write_binary(w, v.normal);
  write_binary(w, v.force);
  w.f64(v.overlap);
  w.f64(v.stored);
}
void read_binary(ByteReader& r, Contact& v) {
  v.key = r.u64();
  v.a = r.u32();
  v.b = r.u32();
  read_binary(r, v.memory);
  read_binary(r, v.point);
  read_binary(r, v.normal);
  read_binary(r, v.force);
  v.overlap = r.f64();
  v.stored = r.f64();
}

void write_binary(ByteWriter& w, const ColliderBox& v) {
  w.u32(v.id);
  write_binary(w, v.lower);
  write_binary(w, v.upper);
}
void read_binary(ByteReader& r, ColliderBox& v) {
  v.id = r.u32();
  read_binary(r, v.lower);
  read_binary(r, v.upper);
}

// The boxes too: their order carries over between steps (physics/contact_state.hpp).
void write_binary(ByteWriter& w, const ContactSet& v) {
  write_binary(w, v.active);
  write_binary(w, v.boxes);
}
void read_binary(ByteReader& r, ContactSet& v) {
  read_binary(r, v.active);
  read_binary(r, v.boxes);
}

void write_binary(ByteWriter& w, const State& v) {
  w.f64(v.time);
  w.i64(v.step);
  write_binary(w, v.position);
  write_binary(w, v.orientation);
  write_binary(w, v.velocity);
  write_binary(w, v.angular_momentum);
  write_binary(w, v.angular_velocity);
  write_binary(w, v.force);
  write_binary(w, v.torque);
  write_binary(w, v.load_force);
  write_binary(w, v.load_moment);
  write_binary(w, v.reaction_force);
  write_binary(w, v.reaction_torque);
  write_binary(w, v.bonds);
  write_binary(w, v.failures);
  write_binary(w, v.body_position);
  write_binary(w, v.body_orientation);
  write_binary(w, v.body_velocity);
  write_binary(w, v.body_angular_velocity);
  write_binary(w, v.body_force);
  write_binary(w, v.body_torque);
  write_binary(w, v.body_contact_force);
  write_binary(w, v.contacts);
  write_binary(w, v.energy);
  w.f64(v.initial_energy);
}
void read_binary(ByteReader& r, State& v) {
  v.time = r.f64();
  v.step = r.i64();
  read_binary(r, v.position);
  read_binary(r, v.orientation);
  read_binary(r, v.velocity);
  read_binary(r, v.angular_momentum);
  read_binary(r, v.angular_velocity);
  read_binary(r, v.force);
  read_binary(r, v.torque);
  read_binary(r, v.load_force);
  read_binary(r, v.load_moment);
  read_binary(r, v.reaction_force);
  read_binary(r, v.reaction_torque);
  read_binary(r, v.bonds);
  read_binary(r, v.failures);
  v.failures.reserve(v.bonds.size());  // as make_initial_state: a step appends without allocating
  read_binary(r, v.body_position);
  read_binary(r, v.body_orientation);
  read_binary(r, v.body_velocity);
  read_binary(r, v.body_angular_velocity);
  read_binary(r, v.body_force);
  read_binary(r, v.body_torque);
  read_binary(r, v.body_contact_force);
  read_binary(r, v.contacts);
  read_binary(r, v.energy);
  v.initial_energy = r.f64();
}

void write_binary(ByteWriter& w, const HistoryTable& v) {
  write_binary(w, v.names);
  write_binary(w, v.units);
  write_binary(w, v.values);
}
void read_binary(ByteReader& r, HistoryTable& v) {
  read_binary(r, v.names);
  read_binary(r, v.units);
  read_binary(r, v.values);
  if (v.units.size() != v.names.size() || v.names.empty() || v.values.size() % v.names.size() != 0)
    throw CheckpointDecodeError(fmt::format(
        "the history table has {} names, {} units and {} values", v.names.size(), v.units.size(),
        v.values.size()));
}

void write_binary(ByteWriter& w, const BondSamples& v) {
  write_binary(w, v.values);
  w.i64(v.stride);
  w.i64(v.offered);
}
void read_binary(ByteReader& r, BondSamples& v) {
  read_binary(r, v.values);
  v.stride = r.i64();
  v.offered = r.i64();
  if (v.stride < 1) throw CheckpointDecodeError(fmt::format("bond sample stride {}", v.stride));
}

void write_binary(ByteWriter& w, const RunProgress& v) {
  write_binary(w, v.history);
  w.f64(v.next_sample);
  w.i64(v.end_step);
  w.boolean(v.stopped_after_failure);
  w.u64(v.failures_seen);
  w.boolean(v.yielded);
  w.f64(v.first_yield_time);
  w.f64(v.first_yield_load);
  w.f64(v.peak_load);
  w.f64(v.deflection_at_peak);
  w.f64(v.wall_seconds);
  write_binary(w, v.bond_samples);
  write_binary(w, v.positions_at_peak);
  write_binary(w, v.vtk_frame_times);
}
void read_binary(ByteReader& r, RunProgress& v) {
  read_binary(r, v.history);
  v.next_sample = r.f64();
  v.end_step = r.i64();
  v.stopped_after_failure = r.boolean();
  v.failures_seen = static_cast<std::size_t>(r.u64());
  v.yielded = r.boolean();
  v.first_yield_time = r.f64();
  v.first_yield_load = r.f64();
  v.peak_load = r.f64();
  v.deflection_at_peak = r.f64();
  v.wall_seconds = r.f64();
  read_binary(r, v.bond_samples);
  read_binary(r, v.positions_at_peak);
  read_binary(r, v.vtk_frame_times);
}

void write_binary(ByteWriter& w, const RunSnapshot& v) {
  write_binary(w, v.state);
  write_binary(w, v.progress);
}
void read_binary(ByteReader& r, RunSnapshot& v) {
  read_binary(r, v.state);
  read_binary(r, v.progress);
}

std::string state_bytes(const State& state) {
  ByteWriter w;
  write_binary(w, state);
  return w.take();
}

State state_from_bytes(std::string_view bytes) {
  ByteReader r(bytes);
  State s;
  read_binary(r, s);
  if (r.remaining() != 0)
    throw CheckpointDecodeError(fmt::format("{} bytes left over after the state", r.remaining()));
  return s;
}

// --- The file ----------------------------------------------------------------------------------

std::string encode_checkpoint(const RunSnapshot& snapshot, std::string_view scenario_text,
                              const std::string& scenario_file, double checkpoint_interval) {
  ByteWriter payload;
  write_binary(payload, snapshot);
  ByteWriter w;
  for (const char c : kCheckpointMagic) w.u8(static_cast<std::uint8_t>(c));
  w.u32(kCheckpointFormatVersion);
  w.str(kVersion);
  w.str(kGitRevision);
  w.u64(fnv1a64(scenario_text));
  w.str(scenario_file);
  w.f64(checkpoint_interval);
  w.u64(payload.bytes().size());
  std::string out = w.take();
  out += payload.bytes();
  const std::uint64_t checksum = fnv1a64(out);
  ByteWriter tail;
  tail.u64(checksum);
  out += tail.bytes();
  return out;
}

Checkpoint decode_checkpoint(std::string_view bytes, const std::string& path,
                             std::string_view scenario_text, const std::string& scenario_label) {
  auto fail = [&path](const std::string& message) -> void {
    throw InputError(SourceLocation{path, 0, 0}, "", message);
  };
  const std::string_view magic(kCheckpointMagic, sizeof kCheckpointMagic);
  if (bytes.substr(0, magic.size()) != magic) {
    if (bytes.size() < magic.size() && magic.substr(0, bytes.size()) == bytes)
      fail(fmt::format("truncated checkpoint: the file has only {} bytes", bytes.size()));
    fail(fmt::format("not a stemdem checkpoint: it does not start with the signature '{}'", magic));
  }
  Checkpoint out;
  CheckpointInfo& info = out.info;
  ByteReader r(bytes);
  std::uint64_t payload_size = 0;
  try {
    r.u64();  // the magic
    info.format_version = r.u32();
    if (info.format_version != kCheckpointFormatVersion)
      fail(fmt::format("checkpoint format version {}, this stemdem {} reads format version {}: "
                       "resume it with the stemdem version that wrote it",
                       info.format_version, kVersion, kCheckpointFormatVersion));
    info.stemdem_version = r.str();
    info.git_revision = r.str();
    info.scenario_hash = r.u64();
    info.scenario_file = r.str();
    info.checkpoint_interval = r.f64();
    payload_size = r.u64();
  } catch (const CheckpointDecodeError&) {
    fail(fmt::format("truncated checkpoint: the file ends inside its header ({} bytes)",
                     bytes.size()));
  }
  const std::size_t payload_start = r.position();
  if (payload_size > r.remaining() || r.remaining() - payload_size < 8)
    fail(fmt::format("truncated checkpoint: the file has {} bytes, its header announces {}",
                     bytes.size(), payload_start + payload_size + 8));
  if (r.remaining() - payload_size > 8)
    fail(fmt::format("corrupted checkpoint: {} unexpected bytes after its end",
                     r.remaining() - payload_size - 8));
  if (info.stemdem_version != kVersion)
    fail(fmt::format("checkpoint written by stemdem {}, this is stemdem {}: a run continues "
                     "bit-identically only with the version that started it (resume it with "
                     "stemdem {}, or run the scenario again from the start)",
                     info.stemdem_version, kVersion, info.stemdem_version));
  const std::uint64_t scenario_hash = fnv1a64(scenario_text);
  if (info.scenario_hash != scenario_hash)
    fail(fmt::format("checkpoint of a different scenario: it was written for a scenario text "
                     "with hash {:016x}, {} has hash {:016x} (was it edited after the run "
                     "started?)",
                     info.scenario_hash, scenario_label, scenario_hash));
  const std::size_t checksum_at = payload_start + static_cast<std::size_t>(payload_size);
  ByteReader tail(bytes.substr(checksum_at));
  const std::uint64_t stored = tail.u64();
  const std::uint64_t computed = fnv1a64(bytes.substr(0, checksum_at));
  if (stored != computed)
    fail(fmt::format("corrupted checkpoint: checksum mismatch (stored {:016x}, computed "
                     "{:016x}); the file was damaged after it was written",
                     stored, computed));
  try {
    ByteReader p(bytes.substr(payload_start, static_cast<std::size_t>(payload_size)));
    read_binary(p, out.snapshot);
    if (p.remaining() != 0)
      throw CheckpointDecodeError(fmt::format("{} bytes left over", p.remaining()));
  } catch (const CheckpointDecodeError& e) {
    fail(fmt::format("corrupted checkpoint: its data does not decode ({})", e.what()));
  }
  return out;
}

void write_checkpoint(const std::string& path, const RunSnapshot& snapshot,
                      std::string_view scenario_text, const std::string& scenario_file,
                      double checkpoint_interval) {
  write_file_atomically(path, encode_checkpoint(snapshot, scenario_text, scenario_file,
                                                checkpoint_interval));
}

Checkpoint read_checkpoint(const std::string& path, std::string_view scenario_text,
                           const std::string& scenario_label) {
  const SourceLocation where{path, 0, 0};
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(where, "",
                     std::filesystem::exists(path, ec)
                         ? "cannot read checkpoint: not a regular file"
                         : "cannot read checkpoint: no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(where, "", fmt::format("cannot open checkpoint: {}", std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(where, "", "error while reading the checkpoint");
  return decode_checkpoint(text.str(), path, scenario_text, scenario_label);
}

void check_snapshot_fits(const CompiledScenario& sc, const RunSnapshot& snapshot,
                         const std::string& path) {
  const State& a = snapshot.state;
  const State& b = sc.initial_state;
  auto check = [&path](const char* what, std::size_t got, std::size_t expected) {
    if (got != expected)
      throw InputError(SourceLocation{path, 0, 0}, "",
                       fmt::format("checkpoint does not fit the scenario: it has {} {}, the "
                                   "scenario {}",
                                   got, what, expected));
  };
  check("nodes", a.position.size(), b.position.size());
  check("bonds", a.bonds.size(), b.bonds.size());
  check("point loads", a.load_force.size(), b.load_force.size());
  check("constrained nodes", a.reaction_force.size(), b.reaction_force.size());
  check("bodies", a.body_position.size(), b.body_position.size());
  for (const std::vector<Vec3>* v :
       {&a.velocity, &a.angular_momentum, &a.angular_velocity, &a.force, &a.torque})
    check("node values", v->size(), b.position.size());
  check("node orientations", a.orientation.size(), b.position.size());
}

}  // namespace stemdem
