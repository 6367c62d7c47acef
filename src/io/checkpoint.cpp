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
#include "physics/state_archive.hpp"

namespace stemdem {

template <class Ar>
void describe(Ar& ar, RunSnapshot& v) {
  ar(v.state, v.runner, v.sections);
}

std::string state_bytes(const State& state) { return to_bytes(state); }

State state_from_bytes(std::string_view bytes) { return from_bytes<State>(bytes); }

// --- The file ----------------------------------------------------------------------------------

std::string encode_checkpoint(const RunSnapshot& snapshot, std::string_view scenario_text,
                              const std::string& scenario_file, double checkpoint_interval) {
  const std::string payload = to_bytes(snapshot);
  ByteWriter w;
  for (const char c : kCheckpointMagic) w.u8(static_cast<std::uint8_t>(c));
  w.u32(kCheckpointFormatVersion);
  w.str(kVersion);
  w.str(kGitRevision);
  w.u64(fnv1a64(scenario_text));
  w.str(scenario_file);
  w.f64(checkpoint_interval);
  w.u64(payload.size());
  std::string out = w.take();
  out += payload;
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
    out.snapshot = from_bytes<RunSnapshot>(bytes.substr(payload_start, static_cast<std::size_t>(payload_size)));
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
  check("anchors", a.anchors.size(), b.anchors.size());
  check("cables", a.cables.size(), b.cables.size());
  check("per-stem impact entries", a.stem_impacts.stems.size(), b.stem_impacts.stems.size());
  for (const std::vector<Vec3>* v :
       {&a.velocity, &a.angular_momentum, &a.angular_velocity, &a.force, &a.torque})
    check("node values", v->size(), b.position.size());
  check("node orientations", a.orientation.size(), b.position.size());
}

}  // namespace stemdem
