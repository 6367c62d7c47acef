#include "scenario/rules.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_set>
#include <utility>

#include "core/format.hpp"
#include "physics/clump.hpp"
#include "scenario/toml_reader.hpp"

namespace stemdem {

namespace rules {

using toml_reader::join_names;
using toml_reader::quote;

void fail(const SourceLocation& where, const std::string& path, std::string_view key,
          const std::string& message) {
  throw InputError(where, key.empty() ? path : fmt::format("{}.{}", path, key), message);
}

void fail_both(const SourceLocation& item, const std::string& path, const Shown& a,
               const Shown& b, std::string_view hint) {
  const bool a_is_later = a.where != nullptr && b.where != nullptr &&
                          std::pair(b.where->line, b.where->column) <
                              std::pair(a.where->line, a.where->column);
  const Shown& later = a_is_later ? a : b;
  fail(later.where != nullptr ? *later.where : item, path, later.key,
       fmt::format("got both {} = {} and {} = {}, expected only one of them: {}", a.key, a.value,
                   b.key, b.value, hint));
}

void fail_unknown(const SourceLocation& where, const std::string& path, std::string_view key,
                  std::string_view kind, const std::string& name,
                  const std::vector<std::string>& defined) {
  const std::string suggestion = nearest_name(name, defined);
  if (!suggestion.empty()) {
    fail(where, path, key,
         fmt::format("unknown {} {}; did you mean {}?", kind, quote(name), quote(suggestion)));
  }
  fail(where, path, key,
       fmt::format("unknown {} {}; defined: {}", kind, quote(name), join_names(defined, true)));
}

}  // namespace rules

namespace {

using rules::fail;
using rules::fail_both;
using rules::Shown;
using rules::where_of;

using toml_reader::quote;
using toml_reader::show_vec3;

// A history as the messages show it (as toml_reader::show shows a table).
constexpr const char* kHistoryShown = "{...}";

// Names in file order, each once, with a fast membership test (a file may hold many).
class NameSet {
 public:
  // False when the name is already there.
  bool add(const std::string& name) {
    if (!set_.insert(name).second) return false;
    names_.push_back(name);
    return true;
  }
  bool contains(const std::string& name) const { return set_.count(name) != 0; }
  const std::vector<std::string>& names() const { return names_; }

 private:
  std::unordered_set<std::string> set_;
  std::vector<std::string> names_;
};

void check_material(const MaterialSpec& m) {
  const std::string path = "materials." + toml_reader::key_text(m.name);
  const KeyLocations& keys = m.key_where;
  const char* hint =
      "give the elastic-limit stress [Pa] or its ratio to modulus_of_rupture in (0, 1)";
  if (m.elastic_limit && m.elastic_limit_ratio) {
    fail_both(m.where, path,
              {"elastic_limit", format_number(*m.elastic_limit), keys.find("elastic_limit")},
              {"elastic_limit_ratio", format_number(*m.elastic_limit_ratio),
               keys.find("elastic_limit_ratio")},
              hint);
  }
  if (!m.elastic_limit && !m.elastic_limit_ratio) {
    fail(m.where, path, "elastic_limit",
         fmt::format("missing required key 'elastic_limit' or 'elastic_limit_ratio': {}", hint));
  }
  // A ratio is below 1 by its range.
  if (m.elastic_limit && *m.elastic_limit >= m.modulus_of_rupture) {
    fail(where_of(m.where, keys, "elastic_limit"), path, "elastic_limit",
         fmt::format("modulus_of_rupture ({}) must be greater than elastic_limit ({})",
                     format_number(m.modulus_of_rupture), format_number(*m.elastic_limit)));
  }
  // Reported at alpha_unld, or at the table when alpha_unld is the default (1).
  if (m.alpha_unld <= m.alpha_nl) {
    fail(where_of(m.where, keys, "alpha_unld"), path, "alpha_unld",
         fmt::format("alpha_unld ({}) must be greater than alpha_nl ({})",
                     format_number(m.alpha_unld), format_number(m.alpha_nl)));
  }
}

// stems: the names of the earlier stems (this one is added).
void check_stem(const StemSpec& s, std::size_t index, const NameSet& materials, NameSet& stems) {
  const std::string path = fmt::format("stems[{}]", index);
  const KeyLocations& keys = s.key_where;
  if (!stems.add(s.name)) {
    fail(where_of(s.where, keys, "name"), path, "name",
         fmt::format("got {}, expected a stem name not used by an earlier stem", quote(s.name)));
  }
  if (!materials.contains(s.material))
    rules::fail_unknown(where_of(s.where, keys, "material"), path, "material", "material",
                        s.material, materials.names());

  // The axis: end, or direction and length.
  if (s.end && (s.direction || s.length)) {
    fail_both(s.where, path, {"end", show_vec3(*s.end), keys.find("end")},
              s.direction ? Shown{"direction", show_vec3(*s.direction), keys.find("direction")}
                          : Shown{"length", format_number(*s.length), keys.find("length")},
              "give either 'end', or 'direction' and 'length'");
  }
  if (s.end) {
    const double length = (*s.end - s.start).norm();
    if (length == 0.0) {  // also when the difference underflows
      fail(where_of(s.where, keys, "end"), path, "end",
           fmt::format("got {} equal to start, expected an end different from start (the stem "
                       "would have zero length)",
                       show_vec3(*s.end)));
    }
    if (!std::isfinite(length)) {
      fail(where_of(s.where, keys, "end"), path, "end",
           fmt::format("got {}, expected an end whose distance from start {} is a finite number",
                       show_vec3(*s.end), show_vec3(s.start)));
    }
  } else if (!s.direction && !s.length) {
    fail(s.where, path, "end", "missing required key 'end' [m] (or 'direction' and 'length')");
  } else if (!s.direction) {
    fail(s.where, path, "direction",
         "missing required key 'direction': 'length' needs a 'direction'");
  } else if (!s.length) {
    fail(s.where, path, "length", "missing required key 'length' [m]: 'direction' needs a 'length'");
  }

  // The diameter: diameter, or base_diameter and top_diameter (a taper).
  if (s.diameter && (s.base_diameter || s.top_diameter)) {
    fail_both(s.where, path, {"diameter", format_number(*s.diameter), keys.find("diameter")},
              s.base_diameter ? Shown{"base_diameter", format_number(*s.base_diameter),
                                      keys.find("base_diameter")}
                              : Shown{"top_diameter", format_number(*s.top_diameter),
                                      keys.find("top_diameter")},
              "give either 'diameter', or 'base_diameter' and 'top_diameter' for a taper");
  }
  if (!s.diameter) {
    if (!s.base_diameter && !s.top_diameter) {
      fail(s.where, path, "diameter",
           "missing required key 'diameter' [m] (or 'base_diameter' and 'top_diameter')");
    }
    if (!s.base_diameter)
      fail(s.where, path, "base_diameter",
           "missing required key 'base_diameter' [m]: 'top_diameter' needs it");
    if (!s.top_diameter)
      fail(s.where, path, "top_diameter",
           "missing required key 'top_diameter' [m]: 'base_diameter' needs it");
  }

  // The discretisation: segments or segment_length.
  const char* hint = "give the number of segments or their length [m]";
  if (s.segments && s.segment_length) {
    fail_both(s.where, path, {"segments", fmt::format("{}", *s.segments), keys.find("segments")},
              {"segment_length", format_number(*s.segment_length), keys.find("segment_length")},
              hint);
  }
  if (!s.segments && !s.segment_length) {
    fail(s.where, path, "segments",
         fmt::format("missing required key 'segments' or 'segment_length': {}", hint));
  }
}

void check_motion(const MotionSpec& m, std::size_t index) {
  const std::string path = fmt::format("motions[{}]", index);
  const char* hint = "prescribe a displacement history or a velocity history";
  if (m.displacement && m.velocity) {
    fail_both(m.where, path, {"displacement", kHistoryShown, m.key_where.find("displacement")},
              {"velocity", kHistoryShown, m.key_where.find("velocity")}, hint);
  }
  if (!m.displacement && !m.velocity) {
    fail(m.where, path, "displacement",
         fmt::format("missing required key 'displacement' or 'velocity': {}", hint));
  }
}

void check_anchor(const AnchorSpec& a, std::size_t index) {
  const std::string path = fmt::format("anchors[{}]", index);
  const KeyLocations& keys = a.key_where;
  // k_p is the slope past the yield; the law's hardening k k_p / (k - k_p) needs k_p < k.
  if (a.plastic_stiffness >= a.stiffness)
    fail(where_of(a.where, keys, "plastic_stiffness"), path, "plastic_stiffness",
         fmt::format("got {} N m/rad, expected a plastic_stiffness below stiffness ({} N m/rad): "
                     "it is the slope of the moment-rotation curve past the yield moment",
                     format_number(a.plastic_stiffness), format_number(a.stiffness)));
  const double yield_rotation = a.yield_moment / a.stiffness;
  if (!(a.failure_rotation > yield_rotation))
    fail(where_of(a.where, keys, "failure_rotation"), path, "failure_rotation",
         fmt::format("got {} rad, expected a failure_rotation above the yield rotation "
                     "yield_moment / stiffness = {} / {} = {} rad",
                     format_number(a.failure_rotation), format_number(a.yield_moment),
                     format_number(a.stiffness), format_number(yield_rotation)));
}

// The other end: a node (to_stem with to_node or to_at) or anchor_point, exactly one.
void check_cable(const CableSpec& c, std::size_t index) {
  const std::string path = fmt::format("cables[{}]", index);
  const KeyLocations& keys = c.key_where;
  const char* hint = "the other end is a node ('to_stem' with 'to_node' or 'to_at') or a fixed "
                     "point ('anchor_point')";
  if (c.to && c.anchor_point) {
    const NodeSelectorSpec& to = *c.to;
    const Shown end = !to.stem.empty() ? Shown{"to_stem", quote(to.stem), to.key_where.find("to_stem")}
                      : to.node ? Shown{"to_node", fmt::format("{}", *to.node), to.key_where.find("to_node")}
                                : Shown{"to_at", format_number(to.at.value_or(0.0)), to.key_where.find("to_at")};
    fail_both(c.where, path, end,
              {"anchor_point", show_vec3(*c.anchor_point), keys.find("anchor_point")}, hint);
  }
  if (!c.to && !c.anchor_point)
    fail(c.where, path, "anchor_point",
         fmt::format("missing required key 'anchor_point' [m] or 'to_stem' (with 'to_node' or "
                     "'to_at'): {}", hint));
  if (c.to && c.to->stem.empty())
    fail(c.where, path, "to_stem",
         fmt::format("missing required key 'to_stem': '{}' needs the stem of the other end",
                     c.to->node ? "to_node" : "to_at"));
}

// bodies: the names of the earlier bodies (this one is added).
void check_body(const BodySpec& b, std::size_t index, const NameSet& stems, NameSet& bodies) {
  const std::string path = fmt::format("bodies[{}]", index);
  const KeyLocations& keys = b.key_where;
  if (stems.contains(b.name)) {
    fail(where_of(b.where, keys, "name"), path, "name",
         fmt::format("got {}, expected a body name different from the stem names ({} is a stem)",
                     quote(b.name), quote(b.name)));
  }
  if (!bodies.add(b.name)) {
    fail(where_of(b.where, keys, "name"), path, "name",
         fmt::format("got {}, expected a body name not used by an earlier body", quote(b.name)));
  }

  // The geometry keys each shape needs.
  const std::string_view shape = name_of(kBodyShapeNames, b.shape);
  const bool plane = b.shape == BodyShapeSpec::Plane;
  const bool cylinder = b.shape == BodyShapeSpec::Cylinder;
  const bool clump = b.shape == BodyShapeSpec::Clump;
  const bool terrain = b.shape == BodyShapeSpec::Terrain;
  if ((b.shape == BodyShapeSpec::Sphere || cylinder) && !b.radius) {
    fail(b.where, path, "radius",
         fmt::format("missing required key 'radius' [m] for a {}, expected a number > 0", shape));
  }
  if (plane && !b.normal) {
    fail(b.where, path, "normal",
         "missing required key 'normal' for a plane, expected a non-zero array of 3 numbers (the "
         "outward normal)");
  }
  if (cylinder && !b.axis) {
    fail(b.where, path, "axis",
         "missing required key 'axis' for a cylinder, expected a non-zero array of 3 numbers (the "
         "axis direction)");
  }
  if (cylinder && !b.length) {
    fail(b.where, path, "length",
         "missing required key 'length' [m] for a cylinder, expected a number > 0 (along the "
         "axis)");
  }

  if (clump) {
    const char* hint = "a clump is given by its spheres ('spheres = [[x, y, z, r], ...]') or by a "
                       "preset shape ('preset' with 'semi_axes')";
    if (!b.spheres.empty() && b.preset) {
      fail_both(b.where, path, {"spheres", "[...]", keys.find("spheres")},
                {"preset", quote(std::string(name_of(kClumpPresetNames, *b.preset))), keys.find("preset")}, hint);
    }
    if (b.spheres.empty() && !b.preset)
      fail(b.where, path, "spheres", fmt::format("missing required key 'spheres' or 'preset': {}", hint));
    if (b.preset && !b.semi_axes)
      fail(b.where, path, "semi_axes",
           "missing required key 'semi_axes' [m] for a preset clump, expected 3 numbers > 0 (the "
           "block's half-sizes along its x, y, z)");
    // A clump of given spheres has no use for semi_axes: an error rather than a key ignored.
    if (b.semi_axes && !b.preset)
      fail(where_of(b.where, keys, "semi_axes"), path, "semi_axes",
           fmt::format("got {}, expected no 'semi_axes' for a clump given by its 'spheres' "
                       "('semi_axes' is only for a preset clump)",
                       show_vec3(*b.semi_axes)));
    if (b.semi_axes && !(b.semi_axes->minCoeff() > 0.0))
      fail(where_of(b.where, keys, "semi_axes"), path, "semi_axes",
           fmt::format("got {}, expected 3 numbers > 0 [m]", show_vec3(*b.semi_axes)));
    // The order of the semi-axes that each preset is built for (physics/clump.hpp).
    if (b.preset && b.semi_axes) {
      const double a = b.semi_axes->x(), m = b.semi_axes->y(), c = b.semi_axes->z();
      if (*b.preset == ClumpPreset::Elongated && !(a >= m && m >= c))
        fail(where_of(b.where, keys, "semi_axes"), path, "semi_axes",
             fmt::format("got {}, expected a >= b >= c for an \"elongated\" clump (its row of "
                         "spheres lies along x, its longest axis)",
                         show_vec3(*b.semi_axes)));
      if (*b.preset == ClumpPreset::Platy && !(c <= a && c <= m))
        fail(where_of(b.where, keys, "semi_axes"), path, "semi_axes",
             fmt::format("got {}, expected c <= a and c <= b for a \"platy\" clump (its "
                         "thickness 2c along z is its smallest size)",
                         show_vec3(*b.semi_axes)));
      // The spheres' count grows with the proportions: 1e308 x 0.6 x 0.6 m would never be built.
      if (clump_preset_sphere_count(*b.preset, *b.semi_axes) > kMaxPresetSpheres)
        fail(where_of(b.where, keys, "semi_axes"), path, "semi_axes",
             fmt::format("got {}, expected proportions that the \"{}\" preset can build: it "
                         "would take more than {} spheres; make the block less {} (or give its "
                         "'spheres')",
                         show_vec3(*b.semi_axes), name_of(kClumpPresetNames, *b.preset),
                         format_number(kMaxPresetSpheres),
                         *b.preset == ClumpPreset::Platy ? "flat" : "elongated"));
    }
    if (b.rotation_angle != 0.0 && !b.rotation_axis)
      fail(where_of(b.where, keys, "rotation_angle"), path, "rotation_angle",
           fmt::format("got {} deg without 'rotation_axis', expected a 'rotation_axis' to turn "
                       "the clump about (or no 'rotation_angle')",
                       format_number(b.rotation_angle)));
    if (b.motion == BodyMotionSpec::Free)
      for (Dof d : b.fixed)
        if (static_cast<int>(d) >= 3)
          fail(where_of(b.where, keys, "fixed"), path, "fixed",
               fmt::format("got \"{}\", expected only translations (\"x\", \"y\", \"z\") for a clump: "
                           "its rotations are those of its full inertia tensor",
                           kDofNames[static_cast<int>(d)]));
  }
  if (terrain) {
    if (b.grid.empty())
      fail(b.where, path, "grid",
           "missing required key 'grid' for a terrain, expected the path of an ESRI ASCII grid "
           "file (.asc), relative to the scenario file");
    if (b.motion != BodyMotionSpec::Fixed)
      fail(where_of(b.where, keys, "motion"), path, "motion",
           fmt::format("got \"{}\", expected \"fixed\" for a terrain (the ground does not move)",
                       name_of(kBodyMotionNames, b.motion)));
  }

  // The keys each motion needs.
  if (b.motion == BodyMotionSpec::Free) {
    if (plane) {
      fail(where_of(b.where, keys, "motion"), path, "motion",
           "got \"free\", expected \"fixed\" or \"prescribed\" for a plane (a plane cannot move "
           "freely; use a sphere or a cylinder)");
    }
    const char* hint =
        "a free body needs its mass [kg], or its density [kg/m^3] to compute it from its volume";
    if (b.mass && b.density) {
      fail_both(b.where, path, {"mass", format_number(*b.mass), keys.find("mass")},
                {"density", format_number(*b.density), keys.find("density")}, hint);
    }
    if (!b.mass && !b.density)
      fail(b.where, path, "mass",
           fmt::format("missing required key 'mass' or 'density': {}", hint));
  }
  if (b.motion == BodyMotionSpec::Prescribed && !b.velocity_x && !b.velocity_y && !b.velocity_z) {
    fail(b.where, path, "velocity_x",
         "missing required key 'velocity_x', 'velocity_y' or 'velocity_z': a \"prescribed\" body "
         "needs at least one velocity history [m/s] (or use motion = \"fixed\")");
  }
}

// The material pairs that have a law (in alphabetical order within the pair), and that law.
using LawPairs = std::map<std::pair<std::string, std::string>, const ContactLawSpec*>;

// in_use: the contact materials of the stems and bodies. pairs: those of the earlier laws (this
// one is added).
void check_contact_law(const ContactLawSpec& c, std::size_t index, const NameSet& in_use,
                       LawPairs& pairs) {
  const std::string path = fmt::format("contact_laws[{}]", index);
  const KeyLocations& keys = c.key_where;

  // A law between two materials that nothing uses would never apply: most likely a typo.
  if (!in_use.contains(c.material_a) && !in_use.contains(c.material_b)) {
    const std::string names =
        c.material_a == c.material_b
            ? quote(c.material_a)
            : fmt::format("{} or {}", quote(c.material_a), quote(c.material_b));
    const std::string suggestion_a = nearest_name(c.material_a, in_use.names());
    const std::string suggestion_b = nearest_name(c.material_b, in_use.names());
    const bool blame_b = suggestion_a.empty() && !suggestion_b.empty();
    const std::string_view culprit = suggestion_a.empty() && suggestion_b.empty() ? "materials"
                                     : blame_b                                    ? "materials[1]"
                                                                                  : "materials[0]";
    const std::string& suggestion = blame_b ? suggestion_b : suggestion_a;
    fail(where_of(c.where, keys, culprit), path, culprit,
         fmt::format("no stem or body uses material {}, so this law would never apply; the "
                     "materials in use are {} (a stem's is its [materials] name, a body's its "
                     "'material'){}",
                     names, toml_reader::join_names(in_use.names(), true),
                     suggestion.empty() ? "" : fmt::format("; did you mean {}?", quote(suggestion))));
  }
  if (c.rolling_damping && !(c.rolling_resistance.value_or(0.0) > 0.0))
    fail(where_of(c.where, keys, "rolling_damping"), path, "rolling_damping",
         fmt::format("got rolling_damping = {} without a rolling_resistance > 0: the viscous part "
                     "damps the rolling spring, which needs rolling_resistance (mu_r)",
                     format_number(*c.rolling_damping)));
  const auto [earlier, added] = pairs.emplace(std::minmax(c.material_a, c.material_b), &c);
  if (!added) {
    const SourceLocation& there = earlier->second->where;
    const std::string which = there.line > 0 ? fmt::format("the law at line {}", there.line)
                                             : std::string("a law");
    fail(where_of(c.where, keys, "materials"), path, "materials",
         fmt::format("got [{}, {}], expected a pair of materials without a law yet: {} is already "
                     "between {} and {} (the order does not matter)",
                     quote(c.material_a), quote(c.material_b), which,
                     quote(earlier->first.first), quote(earlier->first.second)));
  }

  // The keys each law needs.
  const std::string_view law = name_of(kNormalLawNames, c.law);
  auto missing = [&](std::string_view key, std::string_view unit, std::string_view what) {
    fail(c.where, path, key,
         fmt::format("missing required key '{}' [{}], expected a number > 0 ({}) for a \"{}\" law",
                     key, unit, what, law));
  };
  const bool hysteretic = c.law == NormalLawSpec::Hysteretic;
  if (c.law == NormalLawSpec::Hertz) {
    if (!c.effective_modulus) missing("effective_modulus", "Pa", "the effective modulus E*");
  } else if (!c.stiffness) {
    missing("stiffness", "N/m", hysteretic ? "the loading stiffness" : "the stiffness");
  }
  if (hysteretic) {
    if (!c.unloading_stiffness)
      missing("unloading_stiffness", "N/m", "the unloading stiffness, > stiffness");
    if (*c.unloading_stiffness <= *c.stiffness) {
      fail(where_of(c.where, keys, "unloading_stiffness"), path, "unloading_stiffness",
           fmt::format("got {}, expected a number > stiffness ({}) [N/m]: the unloading stiffness "
                       "must exceed the loading stiffness (the restitution is sqrt(stiffness / "
                       "unloading_stiffness) < 1)",
                       format_number(*c.unloading_stiffness), format_number(*c.stiffness)));
    }
  }
}

// The probe is a body or a node of a stem (which node: compile(), that knows the stems' nodes).
// `nodes` (a summed probe) is with `stem` alone. names: of the earlier [[output.probes]].
void check_probe(const ProbeSpec& p, const std::string& path, const NameSet& bodies, NameSet* names) {
  const NodeSelectorSpec& node = p.node;
  if (names != nullptr && !names->add(p.name))
    fail(where_of(p.where, p.key_where, "name"), path, "name",
         fmt::format("got {}, expected a probe name not used by an earlier probe", quote(p.name)));
  if (!p.nodes.empty()) {
    const Shown nodes{"nodes", fmt::format("[{}]", fmt::join(p.nodes, ", ")), p.key_where.find("nodes")};
    const char* hint = "a summed probe is 'stem' with 'nodes'; a single node is 'stem' with 'node' or 'at'";
    if (p.body) fail_both(p.where, path, nodes, {"body", quote(*p.body), p.key_where.find("body")}, hint);
    if (node.node)
      fail_both(p.where, path, nodes,
                {"node", fmt::format("{}", *node.node), node.key_where.find("node")}, hint);
    if (node.at)
      fail_both(p.where, path, nodes, {"at", format_number(*node.at), node.key_where.find("at")}, hint);
  }
  if (!p.body) {
    if (node.stem.empty()) {
      fail(p.where, path, "stem",
           "missing required key 'stem' (with 'node' or 'at') or 'body': the probe is a node of a "
           "stem or a body (or 'stem' with 'nodes': several nodes of a stem, summed)");
    }
    return;
  }
  const Shown body{"body", quote(*p.body), p.key_where.find("body")};
  const char* hint = "the probe is either a body ('body') or a node ('stem' with 'node' or 'at')";
  if (!node.stem.empty())
    fail_both(p.where, path, body, {"stem", quote(node.stem), node.key_where.find("stem")}, hint);
  if (node.node) {
    fail_both(p.where, path, body,
              {"node", fmt::format("{}", *node.node), node.key_where.find("node")}, hint);
  }
  if (node.at)
    fail_both(p.where, path, body, {"at", format_number(*node.at), node.key_where.find("at")}, hint);
  if (!bodies.contains(*p.body)) {
    const SourceLocation& where = where_of(p.where, p.key_where, "body");
    if (bodies.names().empty())
      fail(where, path, "body", fmt::format("unknown body {}; no [[bodies]] are defined", quote(*p.body)));
    rules::fail_unknown(where, path, "body", "body", *p.body, bodies.names());
  }
}

// [verdict]: a rock to judge, one way to place the line, a domain that is a box.
void check_verdict(const VerdictSpec& v, const ScenarioSpec& spec) {
  const std::string path = "verdict";
  const KeyLocations& keys = v.key_where;
  const bool has_rock = std::any_of(spec.bodies.begin(), spec.bodies.end(), [](const BodySpec& b) {
    return b.motion == BodyMotionSpec::Free &&
           (b.shape == BodyShapeSpec::Sphere || b.shape == BodyShapeSpec::Clump);
  });
  if (!has_rock)
    fail(v.where, path, "",
         "got a [verdict] table but no rock to judge, expected at least one [[bodies]] entry "
         "with shape = \"sphere\" or \"clump\" and motion = \"free\"");
  if (v.line_point && v.line_offset)
    fail_both(v.where, path,
              {"line_point", fmt::format("[{}, {}]", format_number(v.line_point->x()),
                                         format_number(v.line_point->y())),
               keys.find("line_point")},
              {"line_offset", format_number(*v.line_offset), keys.find("line_offset")},
              "give the line's point, or its offset from the stems' most downhill point");
  if (v.domain) {
    const std::array<double, 4>& d = *v.domain;
    if (!(d[0] < d[1]) || !(d[2] < d[3]))
      fail(where_of(v.where, keys, "domain"), path, "domain",
           fmt::format("got [{}, {}, {}, {}], expected [xmin, xmax, ymin, ymax] with xmin < xmax "
                       "and ymin < ymax [m]",
                       format_number(d[0]), format_number(d[1]), format_number(d[2]),
                       format_number(d[3])));
  }
}

}  // namespace

void check_scenario_rules(const ScenarioSpec& spec) {
  NameSet materials, stems, bodies, contact_materials;  // contact materials in use
  for (const MaterialSpec& m : spec.materials) {
    check_material(m);
    materials.add(m.name);
  }
  for (std::size_t k = 0; k < spec.stems.size(); ++k) {
    check_stem(spec.stems[k], k, materials, stems);
    contact_materials.add(spec.stems[k].material);
  }
  for (std::size_t k = 0; k < spec.motions.size(); ++k) check_motion(spec.motions[k], k);
  for (std::size_t k = 0; k < spec.anchors.size(); ++k) check_anchor(spec.anchors[k], k);
  for (std::size_t k = 0; k < spec.cables.size(); ++k) check_cable(spec.cables[k], k);
  const BodySpec* first_terrain = nullptr;
  for (std::size_t k = 0; k < spec.bodies.size(); ++k) {
    const BodySpec& b = spec.bodies[k];
    check_body(b, k, stems, bodies);
    contact_materials.add(b.material);
    if (b.shape != BodyShapeSpec::Terrain) continue;
    if (first_terrain != nullptr)
      fail(where_of(b.where, b.key_where, "shape"), fmt::format("bodies[{}]", k), "shape",
           fmt::format("got a second terrain, expected at most one per scenario (body {} is the "
                       "terrain; merge the grids into one)",
                       quote(first_terrain->name)));
    first_terrain = &b;
  }
  LawPairs law_pairs;
  for (std::size_t k = 0; k < spec.contact_laws.size(); ++k)
    check_contact_law(spec.contact_laws[k], k, contact_materials, law_pairs);
  if (spec.output.probe) check_probe(*spec.output.probe, "output.probe", bodies, nullptr);
  NameSet probe_names;
  for (std::size_t k = 0; k < spec.output.probes.size(); ++k)
    check_probe(spec.output.probes[k], fmt::format("output.probes[{}]", k), bodies, &probe_names);
  if (spec.verdict) check_verdict(*spec.verdict, spec);
}

}  // namespace stemdem
