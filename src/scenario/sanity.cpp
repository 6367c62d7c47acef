#include "scenario/sanity.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "physics/contact_geometry.hpp"
#include "scenario/keys.hpp"
#include "scenario/rules.hpp"

// Memory constants [bytes]. Per node: the Model's 10 arrays (~ 150 B), the State's 7 (~ 170 B),
// the step's workspace (damping, contact boxes and sort keys, ~ 150 B), the rock-stem and
// output buffers; per bond: BondParams (~ 200 B), BondState (~ 130 B) and the rows the outputs
// build (bonds.csv, ParaView). The counts of the push_back-built arrays end with up to twice
// their size reserved. Calibrated against the peak RSS (/usr/bin/time -v) of a log of 10^4, 10^5
// and 10^6 segments lying on a plane (docs/reliability.md, "Memory"): the estimate is within a
// few per cent above the measured RSS at 10^6 segments.

namespace stemdem {

namespace {

constexpr double kBaseBytes = 16.0 * 1024 * 1024;  // the executable, its libraries, small tables
constexpr double kBytesPerNode = 650.0;
constexpr double kBytesPerBond = 650.0;
constexpr double kBytesPerBody = 2048.0;
constexpr double kBytesPerContact = 400.0;
constexpr double kBytesPerHistoryValue = 16.0;  // a double, and the vector's growth slack

using rules::fail;
using rules::where_of;

std::string gigabytes(double bytes) {
  if (bytes >= 1024.0 * 1024 * 1024) return fmt::format("{:.3g} GB", bytes / (1024.0 * 1024 * 1024));
  if (bytes >= 1024.0 * 1024) return fmt::format("{:.3g} MB", bytes / (1024.0 * 1024));
  return fmt::format("{:.0f} bytes", bytes);
}

}  // namespace

Vec3 stem_end(const StemSpec& s) {
  return s.end ? *s.end : s.start + s.direction->normalized() * *s.length;
}

double segments_of_length(const StemSpec& s) {
  return std::round((stem_end(s) - s.start).norm() / *s.segment_length);
}

std::int64_t stem_segment_count(const StemSpec& s) {
  if (s.segments) return *s.segments;
  const double count = segments_of_length(s);
  // compile() refuses a count beyond the bound; here it only has to stay countable.
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::min(count, keys::kSegmentCount.hi)));
}

namespace {

// A stem, a body sphere or a cylinder as contact sees it: an axis with a radius at each end.
struct Capsule {
  Vec3 a, b;
  double ra = 0.0, rb = 0.0;
  double radius_at(double t) const { return ra + t * (rb - ra); }
};

struct Overlap {
  double depth = 0.0;       // [m] r_a + r_b - d
  double smaller = 0.0;     // [m] the smaller radius at the closest points
  Vec3 where = Vec3::Zero();  // [m] the midpoint of the closest points
};

Overlap overlap_of(const Capsule& p, const Capsule& q) {
  const SegmentPair c = closest_between_segments(p.a, p.b, q.a, q.b);
  const Vec3 x = p.a + c.s * (p.b - p.a), y = q.a + c.t * (q.b - q.a);
  const double rp = p.radius_at(c.s), rq = q.radius_at(c.t);
  return {rp + rq - (x - y).norm(), std::min(rp, rq), 0.5 * (x + y)};
}

Capsule stem_capsule(const Model& m, const StemInfo& s) {
  const auto first = static_cast<std::size_t>(s.first_node);
  const auto last = static_cast<std::size_t>(s.first_node + s.node_count - 1);
  return {m.node_initial_position[first], m.node_initial_position[last], m.node_radius[first],
          m.node_radius[last]};
}

// The colliders of a sphere, cylinder or clump body at t = 0 (planes and terrains have none).
std::vector<Capsule> body_capsules(const Model& m, std::size_t k) {
  const BodyParams& b = m.bodies[k];
  const Vec3& x = m.body_initial_position[k];
  switch (b.shape) {
    case BodyShape::Sphere: return {{x, x, b.radius, b.radius}};
    case BodyShape::Cylinder: {
      const Vec3 half = 0.5 * b.length * b.axis;
      return {{x - half, x + half, b.radius, b.radius}};
    }
    case BodyShape::Clump: {
      std::vector<Capsule> out;
      for (std::int32_t s = 0; s < b.sphere_count; ++s) {
        const auto i = static_cast<std::size_t>(b.first_sphere + s);
        const Vec3 c = x + m.body_initial_orientation[k] * m.body_sphere_offset[i];
        out.push_back({c, c, m.body_sphere_radius[i], m.body_sphere_radius[i]});
      }
      return out;
    }
    default: return {};
  }
}

std::string show(const Vec3& v) { return fmt::format("({:.4g}, {:.4g}, {:.4g})", v.x(), v.y(), v.z()); }

std::string wall_time(double seconds) {
  if (seconds < 3600.0) return fmt::format("{:.0f} minutes", seconds / 60.0);
  if (seconds < 86400.0 * 2) return fmt::format("{:.3g} hours", seconds / 3600.0);
  if (seconds < 86400.0 * 730) return fmt::format("{:.3g} days", seconds / 86400.0);
  return fmt::format("{:.3g} years", seconds / (86400.0 * 365.25));
}

}  // namespace

ModelCounts model_counts(const ScenarioSpec& spec) {
  ModelCounts c;
  for (const StemSpec& s : spec.stems) {
    const std::int64_t n = stem_segment_count(s);
    c.bonds += n;
    c.nodes += n + 1;
  }
  for (const BodySpec& b : spec.bodies)
    c.bodies += b.shape == BodyShapeSpec::Clump && !b.spheres.empty()
                    ? static_cast<std::int64_t>(b.spheres.size())
                    : b.shape == BodyShapeSpec::Clump ? 16 : 1;  // a preset: a few spheres
  if (!spec.contact_laws.empty()) c.contact_capacity = c.nodes + c.bonds + c.bodies;
  return c;
}

double estimate_memory_bytes(const ModelCounts& c) {
  return kBaseBytes + kBytesPerNode * static_cast<double>(c.nodes) +
         kBytesPerBond * static_cast<double>(c.bonds) +
         kBytesPerBody * static_cast<double>(c.bodies) +
         kBytesPerContact * static_cast<double>(c.contact_capacity) +
         kBytesPerHistoryValue * static_cast<double>(c.history_rows) *
             static_cast<double>(c.history_columns) +
         8.0 * static_cast<double>(c.bond_samples);
}

std::optional<double> available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string line;
  while (std::getline(meminfo, line)) {
    if (line.rfind("MemAvailable:", 0) != 0) continue;
    std::istringstream in(line.substr(13));
    double kb = 0.0;
    if (in >> kb && kb > 0.0) return kb * 1024.0;
  }
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page > 0) return static_cast<double>(pages) * static_cast<double>(page);
  return std::nullopt;
}

void check_memory(const ModelCounts& counts, std::optional<double> limit, const SourceLocation& where,
                  const std::string& key_path, std::string_view key) {
  const bool given = limit.has_value();
  if (!given) limit = available_memory_bytes();
  if (!limit) return;
  const double estimate = estimate_memory_bytes(counts);
  if (estimate <= *limit) return;
  const std::string history =
      counts.history_rows > 0
          ? fmt::format(", {} history rows of {} columns", counts.history_rows, counts.history_columns)
          : std::string();
  fail(where, key_path, key,
       fmt::format("the model needs about {} of memory ({} nodes, {} bonds, {} bodies, {} contact "
                   "slots{}), more than the {} {}; coarsen the model (fewer segments, a longer "
                   "history_interval) or give --max-memory BYTES (e.g. 32G) to run it anyway",
                   gigabytes(estimate), counts.nodes, counts.bonds, counts.bodies,
                   counts.contact_capacity, history, gigabytes(*limit),
                   given ? "that --max-memory allows" : "this machine has available"));
}

double parse_memory_size(std::string_view text, std::string_view option) {
  const std::string shown(text.substr(0, 100));
  auto refuse = [&] {
    throw InputError(SourceLocation{}, std::string(option),
                     fmt::format("got '{}', expected a number of bytes > 0, optionally followed by "
                                 "K, M, G or T (powers of 1024), e.g. 8G or 500M",
                                 shown));
  };
  std::size_t end = text.size();
  double scale = 1.0;
  auto ends_with = [&](std::string_view suffix) {
    if (end < suffix.size()) return false;
    for (std::size_t k = 0; k < suffix.size(); ++k)
      if (std::tolower(static_cast<unsigned char>(text[end - suffix.size() + k])) != suffix[k]) return false;
    return true;
  };
  if (ends_with("ib")) end -= 2;
  else if (ends_with("b")) end -= 1;
  if (end > 0) {
    const char u = static_cast<char>(std::tolower(static_cast<unsigned char>(text[end - 1])));
    const double k = 1024.0;
    if (u == 'k') scale = k;
    if (u == 'm') scale = k * k;
    if (u == 'g') scale = k * k * k;
    if (u == 't') scale = k * k * k * k;
    if (scale > 1.0) --end;
  }
  double value = 0.0;
  const char* first = text.data();
  const auto [ptr, ec] = std::from_chars(first, first + end, value);
  if (end == 0 || ec != std::errc() || ptr != first + end || !(value > 0.0) || !std::isfinite(value * scale))
    refuse();
  return value * scale;
}

void check_body_placement(const ScenarioSpec& spec, const Model& m) {
  for (std::size_t k = 0; k < m.bodies.size(); ++k) {
    const BodyParams& body = m.bodies[k];
    const std::vector<Capsule> parts = body_capsules(m, k);
    if (parts.empty()) continue;
    const BodySpec& bs = spec.bodies[k];
    const std::string path = fmt::format("bodies[{}]", k);
    const SourceLocation& at = where_of(bs.where, bs.key_where, "position");
    for (std::size_t s = 0; s < m.stems.size(); ++s) {
      if (m.law_between(body.material, m.stem_contact_material[s]) < 0) continue;
      const Capsule stem = stem_capsule(m, m.stems[s]);
      for (const Capsule& part : parts) {
        const Overlap o = overlap_of(part, stem);
        if (o.depth > kDeepOverlapFraction * o.smaller)
          fail(at, path, "position",
               fmt::format("body '{}' starts {:.4g} m deep inside stem '{}' (at {} m; the smaller "
                           "radius there is {:.4g} m): its first contact would throw it out; "
                           "place it touching the stem at most, or farther away",
                           body.name, o.depth, m.stems[s].name, show(o.where), o.smaller));
      }
    }
    if (!body.free) continue;  // fixed and prescribed bodies never touch the ground
    for (std::size_t g = 0; g < m.bodies.size(); ++g) {
      const BodyParams& ground = m.bodies[g];
      if (ground.shape != BodyShape::Plane || m.law_between(body.material, ground.material) < 0) continue;
      for (const Capsule& part : parts) {
        const double below =
            part.ra - std::min(plane_distance(part.a, m.body_initial_position[g], ground.axis),
                               plane_distance(part.b, m.body_initial_position[g], ground.axis));
        if (below > kDeepOverlapFraction * part.ra)
          fail(at, path, "position",
               fmt::format("body '{}' starts {:.4g} m deep inside the ground '{}' (its radius is "
                           "{:.4g} m): its first contact would throw it out; place it on the "
                           "ground at most, or above it",
                           body.name, below, ground.name, part.ra));
      }
    }
  }
}

std::vector<std::string> geometry_warnings(const ScenarioSpec& spec, const Model& m) {
  std::vector<std::string> out;
  for (std::size_t s = 0; s < m.stems.size(); ++s) {
    const StemInfo& stem = m.stems[s];
    const Capsule c = stem_capsule(m, stem);
    const double diameter = 2.0 * std::max(c.ra, c.rb);
    // A stem of one segment is a lone bond, the model's test specimen (examples/
    // single_bond_cyclic.toml: 5 cm long, 8 cm thick): its proportions are the user's choice.
    if (stem.bond_count > 1 && diameter > stem.length)
      out.push_back(fmt::format("stem '{}' (line {} of {}) has a diameter of {:.4g} m, larger than "
                                "its length {:.4g} m: a disc, not a stem; check its diameter (in m) "
                                "and its ends",
                                stem.name, spec.stems[s].where.line, spec.file, diameter, stem.length));
  }
  // Pairs of stems: a box test first, then their axes' closest points.
  std::vector<Vec3> lo(m.stems.size()), hi(m.stems.size());
  std::vector<Capsule> caps;
  for (std::size_t s = 0; s < m.stems.size(); ++s) {
    caps.push_back(stem_capsule(m, m.stems[s]));
    const double r = std::max(caps[s].ra, caps[s].rb);
    lo[s] = caps[s].a.cwiseMin(caps[s].b) - Vec3::Constant(r);
    hi[s] = caps[s].a.cwiseMax(caps[s].b) + Vec3::Constant(r);
  }
  for (std::size_t a = 0; a < caps.size(); ++a)
    for (std::size_t b = a + 1; b < caps.size(); ++b) {
      if ((lo[a].array() > hi[b].array()).any() || (lo[b].array() > hi[a].array()).any()) continue;
      const Overlap o = overlap_of(caps[a], caps[b]);
      if (o.depth > kDeepOverlapFraction * o.smaller)
        out.push_back(fmt::format("stems '{}' and '{}' occupy the same place: they overlap by "
                                  "{:.4g} m at {} m (the smaller radius there is {:.4g} m); their "
                                  "contact would throw them apart at the first step",
                                  m.stems[a].name, m.stems[b].name, o.depth, show(o.where), o.smaller));
    }
  return out;
}

std::vector<std::string> plan_warnings(const ScenarioSpec& spec, const Model& m, std::int64_t step_count) {
  std::vector<std::string> out;
  if (spec.output.vtk_interval && *spec.output.vtk_interval < m.time_step)
    out.push_back(fmt::format("output.vtk_interval is {:.4g} s, shorter than the time step {:.4g} s: "
                              "a ParaView frame is written at every step ({} frames); make it at "
                              "least the time step",
                              *spec.output.vtk_interval, m.time_step, step_count));
  const double node_steps = static_cast<double>(m.node_count()) * static_cast<double>(step_count);
  if (node_steps > kManyNodeSteps)
    out.push_back(fmt::format("the run plans {:.3g} node-steps ({} nodes, {} steps of {:.4g} s): "
                              "about {} of wall time on one core at {:.2g} s per node-step; "
                              "shorten the duration or coarsen the model",
                              node_steps, m.node_count(), step_count, m.time_step,
                              wall_time(node_steps * kSecondsPerNodeStep), kSecondsPerNodeStep));
  return out;
}

}  // namespace stemdem
