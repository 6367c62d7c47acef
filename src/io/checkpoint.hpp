#pragma once
// Checkpoints: a RunSnapshot (the State without its workspace, and the runner's RunProgress) in a
// binary file, to continue a run bit-identically (`stemdem run --resume DIR`).
//
// File layout (every integer little-endian, doubles as their IEEE-754 bits):
//   8 bytes   magic "SDMCHKPT"
//   u32       format version (kCheckpointFormatVersion)
//   str       stemdem version that wrote it (kVersion)      str = u32 length + bytes
//   str       git revision (kGitRevision), for the record
//   u64       FNV-1a 64 hash of the scenario text
//   str       scenario file name as given to the run (for its outputs)
//   f64       checkpoint interval of the run [s] (0: none), for its resumption
//   u64       payload size in bytes
//   payload   RunSnapshot: State, then RunProgress
//   u64       FNV-1a 64 of every byte before it (header and payload)
// A file that is not a checkpoint, of another format or stemdem version, of another scenario,
// truncated or corrupted is refused with an InputError naming the file and what is wrong.
//
// Serialization is one write/read pair per struct, below: when a struct gains a field, extend
// its pair (and bump kCheckpointFormatVersion); static_asserts on the struct sizes in
// checkpoint.cpp fail the build until then.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "physics/state.hpp"
#include "run/runner.hpp"

namespace stemdem {

inline constexpr char kCheckpointMagic[8] = {'S', 'D', 'M', 'C', 'H', 'K', 'P', 'T'};
inline constexpr std::uint32_t kCheckpointFormatVersion = 3;
inline constexpr const char* kCheckpointFileName = "checkpoint.bin";

// FNV-1a 64-bit hash.
std::uint64_t fnv1a64(std::string_view bytes);

// Appends little-endian binary values to a byte string.
class ByteWriter {
 public:
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v);
  void u64(std::uint64_t v);
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v);  // bit-exact (memcpy of the IEEE-754 bits)
  void boolean(bool v) { u8(v ? 1 : 0); }
  void str(std::string_view v);
  void count(std::size_t n) { u64(n); }  // element count of an array that follows
  const std::string& bytes() const { return out_; }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

// Reads what ByteWriter wrote; throws CheckpointDecodeError when the bytes run out or a value is
// impossible (a bool other than 0/1, a count larger than the bytes left).
class CheckpointDecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : in_(bytes) {}
  std::uint8_t u8();
  std::uint32_t u32();
  std::uint64_t u64();
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64();
  bool boolean();
  std::string str();
  // An element count, checked against the bytes left (each element takes at least min_bytes).
  std::size_t count(std::size_t min_bytes);
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return in_.size() - pos_; }

 private:
  std::string_view take(std::size_t n);
  std::string_view in_;
  std::size_t pos_ = 0;
};

// One pair per struct. read_binary fills a default-constructed value.
void write_binary(ByteWriter& w, const BendingState& v);
void read_binary(ByteReader& r, BendingState& v);
void write_binary(ByteWriter& w, const BondState& v);
void read_binary(ByteReader& r, BondState& v);
void write_binary(ByteWriter& w, const FailureEvent& v);
void read_binary(ByteReader& r, FailureEvent& v);
void write_binary(ByteWriter& w, const EnergyLedger& v);
void read_binary(ByteReader& r, EnergyLedger& v);
void write_binary(ByteWriter& w, const ContactMemory& v);
void read_binary(ByteReader& r, ContactMemory& v);
void write_binary(ByteWriter& w, const Contact& v);
void read_binary(ByteReader& r, Contact& v);
void write_binary(ByteWriter& w, const ColliderBox& v);
void read_binary(ByteReader& r, ColliderBox& v);
void write_binary(ByteWriter& w, const ContactSet& v);
void read_binary(ByteReader& r, ContactSet& v);
void write_binary(ByteWriter& w, const State& v);
void read_binary(ByteReader& r, State& v);
void write_binary(ByteWriter& w, const HistoryTable& v);
void read_binary(ByteReader& r, HistoryTable& v);
void write_binary(ByteWriter& w, const BondSamples& v);
void read_binary(ByteReader& r, BondSamples& v);
void write_binary(ByteWriter& w, const RunProgress& v);
void read_binary(ByteReader& r, RunProgress& v);
void write_binary(ByteWriter& w, const RunSnapshot& v);
void read_binary(ByteReader& r, RunSnapshot& v);

// The bytes of a State alone (to compare states bit for bit) and back.
std::string state_bytes(const State& state);
State state_from_bytes(std::string_view bytes);

// What a checkpoint says about where it came from.
struct CheckpointInfo {
  std::uint32_t format_version = 0;
  std::string stemdem_version;
  std::string git_revision;
  std::uint64_t scenario_hash = 0;
  std::string scenario_file;  // as the run was given it (a path, or the built-in's name)
  double checkpoint_interval = 0.0;  // [s] of the run that wrote it, 0: none
};

struct Checkpoint {
  CheckpointInfo info;
  RunSnapshot snapshot;
};

// The bytes of a checkpoint file. scenario_text: the TOML the run was compiled from.
std::string encode_checkpoint(const RunSnapshot& snapshot, std::string_view scenario_text,
                              const std::string& scenario_file, double checkpoint_interval = 0.0);
// Checks and decodes a checkpoint file's bytes; `path` is for messages. The scenario text must
// be the one it was written for (scenario_label names it in the message when it is not).
Checkpoint decode_checkpoint(std::string_view bytes, const std::string& path,
                             std::string_view scenario_text, const std::string& scenario_label);

// Writes the file atomically (temporary file, then rename).
void write_checkpoint(const std::string& path, const RunSnapshot& snapshot,
                      std::string_view scenario_text, const std::string& scenario_file,
                      double checkpoint_interval = 0.0);
// Reads and checks a checkpoint file (InputError naming the file and the problem).
Checkpoint read_checkpoint(const std::string& path, std::string_view scenario_text,
                           const std::string& scenario_label);

// Checks that a snapshot has the sizes of the scenario's state (InputError naming `path`).
void check_snapshot_fits(const CompiledScenario& scenario, const RunSnapshot& snapshot,
                         const std::string& path);

}  // namespace stemdem
