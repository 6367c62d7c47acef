#include "io/checkpoint.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/version.hpp"
#include "io/csv.hpp"
#include "physics/energy_terms.hpp"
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

namespace {

// A checkpoint with a correct checksum can still hold values edited by hand (or written by a
// bug): every index, count and time a resumed run relies on is checked against the model, as the
// scenario reader checks a scenario, and refused naming the field.
class SnapshotChecker {
 public:
  SnapshotChecker(const std::string& path) : path_(path) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw InputError(SourceLocation{path_, 0, 0}, "",
                     fmt::format("checkpoint field '{}' {}: the checkpoint was edited or "
                                 "damaged; resume from another one or start the run again",
                                 field, what));
  }
  void finite(const std::string& field, double v) const {
    if (!std::isfinite(v)) fail(field, fmt::format("is {}, not a finite number", v));
  }
  template <class V>
  void finite_all(const std::string& field, const std::vector<V>& values) const {
    for (std::size_t k = 0; k < values.size(); ++k)
      if (!values[k].allFinite()) fail(fmt::format("{}[{}]", field, k), "is not finite");
  }
  void unit(const std::string& field, const std::vector<Quat>& values) const {
    for (std::size_t k = 0; k < values.size(); ++k)
      if (!values[k].coeffs().allFinite() || std::abs(values[k].norm() - 1.0) > 1e-6)
        fail(fmt::format("{}[{}]", field, k),
             fmt::format("has norm {}, not a unit quaternion", values[k].norm()));
  }
  template <class I>
  void index(const std::string& field, I v, std::size_t count, const char* of) const {
    if (v < 0 || static_cast<std::uint64_t>(v) >= count)
      fail(field, fmt::format("is {}, the scenario has {} {}", v, count, of));
  }
  void time(const std::string& field, double v, double now) const {
    finite(field, v);
    if (v < 0.0 || v > now) fail(field, fmt::format("is {} s, outside the run so far [0, {}] s", v, now));
  }

 private:
  const std::string& path_;
};

void check_events(const SnapshotChecker& c, const Model& m, const State& s, const char* name,
                  const std::vector<BondEvent>& events) {
  if (events.size() > s.bonds.size())
    c.fail(name, fmt::format("has {} events, more than the {} bonds", events.size(), s.bonds.size()));
  for (std::size_t k = 0; k < events.size(); ++k) {
    const BondEvent& e = events[k];
    const std::string at = fmt::format("{}[{}]", name, k);
    c.index(at + ".bond", e.bond, m.bonds.size(), "bonds");
    c.index(at + ".stem", e.stem, m.stems.size(), "stems");
    const StemInfo& stem = m.stems[static_cast<std::size_t>(e.stem)];
    c.index(at + ".bond_in_stem", e.bond_in_stem, static_cast<std::size_t>(stem.bond_count),
            "bonds in that stem");
    c.time(at + ".time", e.time, s.time);
    c.finite(at + ".moment", e.moment);
    if (!e.position.allFinite()) c.fail(at + ".position", "is not finite");
  }
}

void check_snapshot_values(const CompiledScenario& sc, const RunSnapshot& snapshot,
                           const std::string& path) {
  const SnapshotChecker c(path);
  const Model& m = sc.model;
  const State& s = snapshot.state;
  c.finite("time", s.time);
  if (s.time < 0.0) c.fail("time", fmt::format("is {} s, before the start", s.time));
  if (s.step < 0) c.fail("step", fmt::format("is {}, negative", s.step));
  for (const auto& [name, values] :
       {std::pair{"position", &s.position}, {"velocity", &s.velocity},
        {"angular_momentum", &s.angular_momentum}, {"angular_velocity", &s.angular_velocity},
        {"force", &s.force}, {"torque", &s.torque}, {"load_force", &s.load_force},
        {"load_moment", &s.load_moment}, {"reaction_force", &s.reaction_force},
        {"reaction_torque", &s.reaction_torque}, {"body_position", &s.body_position},
        {"body_velocity", &s.body_velocity}, {"body_angular_velocity", &s.body_angular_velocity},
        {"body_angular_momentum", &s.body_angular_momentum}, {"body_force", &s.body_force},
        {"body_torque", &s.body_torque}, {"body_contact_force", &s.body_contact_force}})
    c.finite_all(name, *values);
  c.unit("orientation", s.orientation);
  c.unit("body_orientation", s.body_orientation);
  for (std::size_t k = 0; k < s.bonds.size(); ++k) {
    const BondState& b = s.bonds[k];
    const std::string at = fmt::format("bonds[{}]", k);
    if (!b.bending.moment.allFinite() || !b.theta_bending.allFinite() || !b.shear_force.allFinite())
      c.fail(at, "has a moment, rotation or shear force that is not finite");
    c.finite(at + ".envelope", b.bending.envelope);
    if (b.bending.envelope < 0.0) c.fail(at + ".envelope", fmt::format("is {}, negative", b.bending.envelope));
    c.finite(at + ".plastic_work", b.bending.plastic_work);
    if (b.broken_time >= 0.0 || b.bending.broken) c.time(at + ".broken_time", b.broken_time, s.time);
  }
  check_events(c, m, s, "failures", s.failures);
  check_events(c, m, s, "yields", s.yields);
  const std::size_t colliders =
      m.bonds.size() + static_cast<std::size_t>(m.node_count() + m.body_collider_count());
  for (std::size_t k = 0; k < s.contacts.active.size(); ++k) {
    const Contact& ct = s.contacts.active[k];
    const std::string at = fmt::format("contacts[{}]", k);
    c.index(at + ".a", ct.a, colliders, "colliders");
    c.index(at + ".b", ct.b, colliders, "colliders");
    if (k > 0 && !(s.contacts.active[k - 1].key < ct.key))
      c.fail(at + ".key", "is not above the one before (the contacts are sorted by key)");
    if (!ct.force.allFinite() || !ct.point.allFinite() || !ct.normal.allFinite() ||
        !std::isfinite(ct.overlap) || !std::isfinite(ct.stored) ||
        !ct.memory.tangential_force.allFinite())
      c.fail(at, "has a force, point, normal or overlap that is not finite");
  }
  if (s.contacts.boxes.size() > colliders)
    c.fail("contact boxes", fmt::format("are {}, the scenario has {} colliders",
                                        s.contacts.boxes.size(), colliders));
  std::vector<bool> seen(colliders, false);
  for (std::size_t k = 0; k < s.contacts.boxes.size(); ++k) {
    const ColliderBox& box = s.contacts.boxes[k];
    const std::string at = fmt::format("contact boxes[{}].id", k);
    c.index(at, box.id, colliders, "colliders");
    if (seen[box.id]) c.fail(at, fmt::format("is {}, listed twice", box.id));
    seen[box.id] = true;
  }
  for (std::size_t k = 0; k < s.stem_impacts.stems.size(); ++k)
    if (s.stem_impacts.stems[k].impact_count < 0)
      c.fail(fmt::format("stem_impacts[{}].impact_count", k),
             fmt::format("is {}, negative", s.stem_impacts.stems[k].impact_count));
  for (std::size_t k = 0; k < s.anchors.size(); ++k) {
    if (s.anchors[k].yield_time >= 0.0) c.time(fmt::format("anchors[{}].yield_time", k), s.anchors[k].yield_time, s.time);
    if (s.anchors[k].released_time >= 0.0)
      c.time(fmt::format("anchors[{}].released_time", k), s.anchors[k].released_time, s.time);
  }
  for (std::size_t k = 0; k < s.cables.size(); ++k)
    if (s.cables[k].broken_time >= 0.0)
      c.time(fmt::format("cables[{}].broken_time", k), s.cables[k].broken_time, s.time);
  for (const EnergyTerm& term : kEnergyTerms) c.finite(fmt::format("energy.{}", term.name), s.energy.*term.member);
  c.finite("initial_energy", s.initial_energy);

  const RunnerProgress& p = snapshot.runner;
  c.finite("next_sample", p.next_sample);
  if (p.next_sample < s.time - sc.history_interval || p.next_sample > s.time + 2.0 * sc.history_interval)
    c.fail("next_sample", fmt::format("is {} s, not within a history interval ({} s) of the time {} s",
                                      p.next_sample, sc.history_interval, s.time));
  if (p.end_step < s.step || p.end_step > sc.step_count)
    c.fail("end_step", fmt::format("is {}, outside [step {}, planned steps {}]", p.end_step, s.step,
                                   sc.step_count));
  if (p.failures_seen > s.failures.size())
    c.fail("failures_seen", fmt::format("is {}, the checkpoint has {} failures", p.failures_seen,
                                        s.failures.size()));
  c.finite("wall_seconds", p.wall_seconds);
  if (p.wall_seconds < 0.0) c.fail("wall_seconds", fmt::format("is {} s, negative", p.wall_seconds));
}

}  // namespace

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
  check_snapshot_values(sc, snapshot, path);
}

}  // namespace stemdem
