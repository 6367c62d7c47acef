#pragma once
// Checkpoints: a RunSnapshot (the whole State, the runner's loop variables and every recorder's
// part, run/recorder.hpp) in a binary file, to continue a run bit-identically
// (`stemdem run --resume DIR`).
//
// File layout (every integer little-endian, doubles as their IEEE-754 bits; core/archive.hpp):
//   8 bytes   magic "SDMCHKPT"
//   u32       format version (kCheckpointFormatVersion)
//   str       stemdem version that wrote it (kVersion)      str = u32 length + bytes
//   str       git revision (kGitRevision), for the record
//   u64       FNV-1a 64 hash of the scenario text
//   str       scenario file name as given to the run (for its outputs)
//   f64       checkpoint interval of the run [s] (0: none), for its resumption
//   u64       payload size in bytes
//   payload   RunSnapshot: State, RunnerProgress, then the recorders' parts (name, bytes)
//   u64       FNV-1a 64 of every byte before it (header and payload)
// A file that is not a checkpoint, of another format or stemdem version, of another scenario,
// truncated or corrupted is refused with an InputError naming the file and what is wrong.
//
// Every struct is described once (physics/state_archive.hpp, run/recorder.hpp, each recorder's
// describe_saved): the same description writes and reads it. When one changes, bump
// kCheckpointFormatVersion.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/archive.hpp"
#include "physics/state.hpp"
#include "run/recorder.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

inline constexpr char kCheckpointMagic[8] = {'S', 'D', 'M', 'C', 'H', 'K', 'P', 'T'};
inline constexpr std::uint32_t kCheckpointFormatVersion = 11;  // 8: the probe part holds the peaks of [[output.probes]]; 9: the bond samples' next time; 10: whether each body touches; 11: the runner's stop_reason
inline constexpr const char* kCheckpointFileName = "checkpoint.bin";

// A decode error of a checkpoint's data (core/archive.hpp's).
using CheckpointDecodeError = DecodeError;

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
