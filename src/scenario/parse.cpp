#include "scenario/parse.hpp"

#include "scenario/toml_reader.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>  // toml++ 3.3 ships toml.h (toml.hpp only exists from 3.4 on)

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

namespace stemdem {
namespace {

using namespace toml_reader;  // the checked reading layer shared with the experiment parser

// ---------------------------------------------------------------------------------------------
// Names of things defined earlier in the file (materials, stems), looked up with suggestions.

class StemRegistry {
 public:
  // False when the name is taken.
  bool add(const std::string& name, std::int64_t segments) {
    if (!segments_.emplace(name, segments).second) return false;
    names_.push_back(name);
    return true;
  }
  std::int64_t segments_of(const Field& f, const std::string& name) const {
    const auto it = segments_.find(name);
    if (it == segments_.end()) fail_unknown_name(f, "stem", name, names_);
    return it->second;
  }

 private:
  std::unordered_map<std::string, std::int64_t> segments_;
  std::vector<std::string> names_;  // in file order, for suggestions
};

// ---------------------------------------------------------------------------------------------
// Degrees of freedom

std::optional<Dof> dof_from_name(std::string_view name) {
  for (int i = 0; i < kDofCount; ++i) {
    if (name == kDofNames[i]) return static_cast<Dof>(i);
  }
  return std::nullopt;
}

std::vector<std::string> dof_names() { return {std::begin(kDofNames), std::end(kDofNames)}; }

[[noreturn]] void fail_dof(const Field& f, const std::string& name,
                           std::vector<std::string> valid) {
  const std::string suggestion = nearest_name(name, valid);
  f.fail(
      fmt::format("got {}, expected one of {}{}", quote(name), join_names(valid, true),
                  suggestion.empty() ? "" : fmt::format("; did you mean {}?", quote(suggestion))));
}

Dof read_dof(const Field& f) {
  const std::string name = read_string(f, "a degree of freedom name (x, y, z, rx, ry, rz)");
  const auto dof = dof_from_name(name);
  if (!dof) fail_dof(f, name, dof_names());
  return *dof;
}

// The degrees of freedom a name in `fixed` stands for, as a range of Dof values.
std::optional<std::pair<int, int>> dof_range(std::string_view name) {
  if (const auto dof = dof_from_name(name))
    return std::pair(static_cast<int>(*dof), static_cast<int>(*dof));
  if (name == "all") return std::pair(0, kDofCount - 1);
  if (name == "translations") return std::pair(0, 2);
  if (name == "rotations") return std::pair(3, kDofCount - 1);
  return std::nullopt;
}

// The fixed degrees of freedom, deduplicated and in x, y, z, rx, ry, rz order.
std::vector<Dof> read_fixed(const Field& f) {
  std::vector<std::string> valid = dof_names();
  valid.insert(valid.end(), {"all", "translations", "rotations"});
  const std::string expected =
      "an array of degree of freedom names such as [\"x\", \"y\", \"rz\"] or [\"all\"]";
  const auto& array = read_array(f, expected);
  if (array.empty()) f.fail(fmt::format("got an empty array, expected {}", expected));
  bool blocked[kDofCount] = {};
  for (std::size_t i = 0; i < array.size(); ++i) {
    const Field item = f.element(i, array[i]);
    const std::string name = read_string(item, "a degree of freedom name");
    const auto range = dof_range(name);
    if (!range) fail_dof(item, name, valid);
    for (int k = range->first; k <= range->second; ++k) blocked[k] = true;
  }
  std::vector<Dof> fixed;
  for (int k = 0; k < kDofCount; ++k) {
    if (blocked[k]) fixed.push_back(static_cast<Dof>(k));
  }
  return fixed;
}

bool is_rotation(Dof dof) { return static_cast<int>(dof) >= 3; }

// ---------------------------------------------------------------------------------------------
// Sections

HistorySpec read_history(const Field& f, std::string_view value_unit) {
  const Table t = read_table(f, "a table { times = [...], values = [...] }");
  t.allow_only({"times", "values"});
  const std::string expected = "an array of numbers";
  const Field times_field = t.require("times", "s", expected);
  const Field values_field = t.require("values", value_unit, expected);
  const auto& times = read_array(times_field, expected);
  const auto& values = read_array(values_field, expected);
  if (times.empty()) times_field.fail("got an empty array, expected at least one point [s]");
  if (values.size() != times.size()) {
    values_field.fail(fmt::format("got {} value{} for {} time{}, expected as many values as times",
                                  values.size(), values.size() == 1 ? "" : "s", times.size(),
                                  times.size() == 1 ? "" : "s"));
  }
  HistorySpec history;
  history.where = f.where();
  for (std::size_t i = 0; i < times.size(); ++i) {
    const Field item = times_field.element(i, times[i]);
    const double t_i = read_number(item, kAnyNumber, "s");
    if (i > 0 && t_i <= history.times.back()) {
      item.fail(fmt::format("got {} after {}, expected strictly increasing times [s]",
                            format_number(t_i), format_number(history.times.back())));
    }
    history.times.push_back(t_i);
    history.values.push_back(
        read_number(values_field.element(i, values[i]), kAnyNumber, value_unit));
  }
  return history;
}

// Reads `stem` plus `node` or `at` from t. With optional_node, neither node nor at is fine.
NodeSelectorSpec read_node_selector(const Table& t, const StemRegistry& stems,
                                    bool optional_node = false) {
  NodeSelectorSpec sel;
  sel.where = t.where();
  const Field stem_field = t.require("stem", {}, "the name of a stem");
  sel.stem = read_name(stem_field, "stem name");
  const std::int64_t segments = stems.segments_of(stem_field, sel.stem);
  const auto node = t.get("node");
  const auto at = t.get("at");
  const char* hint = "give 'node' (a node index) or 'at' (a fraction of the stem length in [0, 1])";
  if (node && at) fail_both(t, "node", "at", hint);
  if (node) {
    const std::int64_t nodes = segments + 1;
    sel.node = static_cast<int>(read_integer(
        *node, -nodes, nodes - 1,
        fmt::format(
            " (stem \"{}\" has {} segments, so {} nodes; negative indices count from the end; "
            "use 'at' for a position along the stem)",
            sel.stem, segments, nodes)));
  } else if (at) {
    sel.at = read_number(*at, kClosedUnit);  // a fraction of the stem length
  } else if (!optional_node) {
    t.fail_missing("node", fmt::format("missing required key 'node' or 'at': {}", hint));
  }
  return sel;
}

SimulationSpec read_simulation(const Table& t) {
  t.allow_only({"duration", "time_step", "time_step_safety", "gravity", "local_damping",
                "stop_after_failure"});
  SimulationSpec s;
  s.where = t.where();
  s.duration = t.number("duration", kPositive, "s");
  if (const auto f = t.get("time_step")) {
    const auto* text = f->node->as_string();
    if (text != nullptr && text->get() == "auto") {
      // automatic: leave empty
    } else if (f->node->is_number()) {
      s.time_step = read_number(*f, kPositive, "s");
    } else {
      f->fail(fmt::format("got {}, expected \"auto\" or a number > 0 [s]", describe(*f->node)));
    }
  }
  s.time_step_safety = t.number_or("time_step_safety", s.time_step_safety, kLeftOpenUnit);
  s.gravity = t.opt_vec3("gravity", "m/s^2").value_or(s.gravity);
  s.local_damping = t.number_or("local_damping", s.local_damping, kHalfOpenUnit);
  s.stop_after_failure = t.opt_number("stop_after_failure", kNonNegative, "s");
  return s;
}

BondDampingSpec read_damping(const Table& t) {
  t.allow_only({"normal", "shear", "twist", "bending"});
  BondDampingSpec d;
  // Fractions of critical damping.
  d.normal = t.number_or("normal", d.normal, kClosedUnit);
  d.shear = t.number_or("shear", d.shear, kClosedUnit);
  d.twist = t.number_or("twist", d.twist, kClosedUnit);
  d.bending = t.number_or("bending", d.bending, kClosedUnit);
  return d;
}

MaterialSpec read_material(const Table& t, std::string name) {
  t.allow_only({"youngs_modulus", "shear_modulus", "density", "modulus_of_rupture", "elastic_limit",
                "elastic_limit_ratio", "alpha_nl", "alpha_unld", "shear_factor", "damping"});
  MaterialSpec m;
  m.name = std::move(name);
  m.where = t.where();
  m.youngs_modulus = t.number("youngs_modulus", kPositive, "Pa");
  m.shear_modulus = t.opt_number("shear_modulus", kPositive, "Pa");
  m.density = t.number("density", kPositive, "kg/m^3");
  m.modulus_of_rupture = t.number("modulus_of_rupture", kPositive, "Pa");
  exactly_one(t, "elastic_limit", "elastic_limit_ratio",
              "give the elastic-limit stress [Pa] or its ratio to modulus_of_rupture in (0, 1)");
  m.elastic_limit = t.opt_number("elastic_limit", kPositive, "Pa");
  m.elastic_limit_ratio = t.opt_number("elastic_limit_ratio", kOpenUnit);
  if (m.elastic_limit && *m.elastic_limit >= m.modulus_of_rupture) {
    t.get("elastic_limit")
        ->fail(fmt::format("modulus_of_rupture ({}) must be greater than elastic_limit ({})",
                           format_number(m.modulus_of_rupture), format_number(*m.elastic_limit)));
  }
  m.alpha_nl = t.number_or("alpha_nl", m.alpha_nl, kHalfOpenUnit);
  m.alpha_unld = t.number_or("alpha_unld", m.alpha_unld, kPositive);
  if (m.alpha_unld <= m.alpha_nl) {
    // alpha_unld may be absent (default 1), but then alpha_nl < 1 already holds.
    t.get("alpha_unld")
        ->fail(fmt::format("alpha_unld ({}) must be greater than alpha_nl ({})",
                           format_number(m.alpha_unld), format_number(m.alpha_nl)));
  }
  m.shear_factor = t.number_or("shear_factor", m.shear_factor, kLeftOpenUnit);
  if (const auto f = t.get("damping"))
    m.damping = read_damping(read_table(*f, "a table [materials.NAME.damping]"));
  return m;
}

std::vector<MaterialSpec> read_materials(const Table& root) {
  const char* how = "define at least one material as a table [materials.NAME]";
  const auto f = root.get("materials");
  if (!f)
    root.fail_missing("materials", fmt::format("missing required section [materials]: {}", how));
  const Table materials = read_table(*f, fmt::format("a table of materials: {}", how));
  // toml++ keeps keys sorted; restore file order so that the spec lists materials as written.
  std::vector<std::pair<const toml::key*, const toml::node*>> entries;
  for (auto&& [key, value] : materials.raw()) entries.emplace_back(&key, &value);
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    return Table::before(a.first->source(), b.first->source());
  });
  std::vector<MaterialSpec> out;
  for (const auto& [key, value] : entries) {
    const std::string name(key->str());
    const Field entry{value, materials.child_path(name), name, &root.ctx()};
    const Table table = read_table(
        entry, "a table of material properties (each material is a table [materials.NAME])");
    out.push_back(read_material(table, name));
  }
  if (out.empty()) f->fail(fmt::format("got no material, expected at least one: {}", how));
  return out;
}

// Number of segments of a stem (the rule compile() applies to segment_length), to check node
// indices. Clamped to int so that a tiny segment_length cannot overflow.
std::int64_t segment_count(const StemSpec& s, double length) {
  if (s.segments) return *s.segments;
  const double n = std::round(length / *s.segment_length);
  return static_cast<std::int64_t>(std::clamp(n, 1.0, static_cast<double>(INT_MAX)));
}

StemSpec read_stem(const Table& t, const std::vector<std::string>& materials, StemRegistry& stems) {
  t.allow_only({"name", "material", "start", "end", "direction", "length", "diameter",
                "base_diameter", "top_diameter", "segments", "segment_length"});
  StemSpec s;
  s.where = t.where();
  const Field name_field = t.require("name", {}, "a unique stem name");
  s.name = read_name(name_field, "stem name");
  const Field material_field =
      t.require("material", {}, "the name of a material defined in [materials]");
  s.material = read_name(material_field, "material name");
  if (std::find(materials.begin(), materials.end(), s.material) == materials.end()) {
    fail_unknown_name(material_field, "material", s.material, materials);
  }
  s.start = read_vec3(t.require("start", "m", "an array of 3 numbers"), "m");

  // Axis: end, or direction + length.
  const bool has_end = t.get("end").has_value();
  const bool has_direction = t.get("direction").has_value();
  const bool has_length = t.get("length").has_value();
  const char* axis_hint = "give either 'end', or 'direction' and 'length'";
  if (has_end && (has_direction || has_length))
    fail_both(t, "end", has_direction ? "direction" : "length", axis_hint);
  if (!has_end && !has_direction && !has_length) {
    t.fail_missing("end", "missing required key 'end' [m] (or 'direction' and 'length')");
  }
  double length = 0.0;
  if (has_end) {
    const Field end_field = *t.get("end");
    s.end = read_vec3(end_field, "m");
    length = (*s.end - s.start).norm();
    if (length == 0.0) {  // also when the difference underflows
      end_field.fail(
          fmt::format("got {} equal to start, expected an end different from start (the stem "
                      "would have zero length)",
                      show_vec3(*s.end)));
    }
    if (!std::isfinite(length)) {
      end_field.fail(
          fmt::format("got {}, expected an end whose distance from start {} is a finite number",
                      show_vec3(*s.end), show_vec3(s.start)));
    }
  } else {
    if (!has_direction)
      t.fail_missing("direction", "missing required key 'direction': 'length' needs a 'direction'");
    if (!has_length)
      t.fail_missing("length", "missing required key 'length' [m]: 'direction' needs a 'length'");
    s.direction = t.opt_vec3("direction", {}, /*nonzero=*/true);
    s.length = t.opt_number("length", kPositive, "m");
    length = *s.length;
  }

  // Diameter: diameter, or base_diameter + top_diameter.
  const Diameters diameters = read_diameters(t);
  s.diameter = diameters.diameter;
  s.base_diameter = diameters.base_diameter;
  s.top_diameter = diameters.top_diameter;

  if (exactly_one(t, "segments", "segment_length",
                  "give the number of segments or their length [m]")) {
    const Field f = *t.get("segments");
    const std::int64_t n = read_integer(f, 1, std::numeric_limits<std::int64_t>::max());
    if (n > INT_MAX) f.fail(fmt::format("got {}, expected at most {} segments", n, INT_MAX));
    s.segments = static_cast<int>(n);
  } else {
    s.segment_length = t.opt_number("segment_length", kPositive, "m");
  }

  if (!stems.add(s.name, segment_count(s, length))) {
    name_field.fail(
        fmt::format("got {}, expected a stem name not used by an earlier stem", quote(s.name)));
  }
  return s;
}

SupportSpec read_support(const Table& t, const StemRegistry& stems) {
  t.allow_only({"stem", "node", "at", "fixed"});
  SupportSpec s;
  s.where = t.where();
  s.node = read_node_selector(t, stems);
  s.fixed = read_fixed(t.require("fixed", {}, "an array of degree of freedom names"));
  return s;
}

MotionSpec read_motion(const Table& t, const StemRegistry& stems) {
  t.allow_only({"stem", "node", "at", "dof", "displacement", "velocity"});
  MotionSpec m;
  m.where = t.where();
  m.node = read_node_selector(t, stems);
  m.dof = read_dof(t.require("dof", {}, "one of \"x\", \"y\", \"z\", \"rx\", \"ry\", \"rz\""));
  const bool rotation = is_rotation(m.dof);
  if (exactly_one(t, "displacement", "velocity",
                  "prescribe a displacement history or a velocity history")) {
    m.displacement = read_history(*t.get("displacement"), rotation ? "rad" : "m");
  } else {
    m.velocity = read_history(*t.get("velocity"), rotation ? "rad/s" : "m/s");
  }
  return m;
}

LoadSpec read_load(const Table& t, const StemRegistry& stems) {
  t.allow_only({"stem", "node", "at", "force", "moment", "ramp"});
  LoadSpec l;
  l.where = t.where();
  l.node = read_node_selector(t, stems);
  const auto force = t.opt_vec3("force", "N");
  const auto moment = t.opt_vec3("moment", "N m");
  if (!force && !moment)
    t.fail_missing("force", "missing required key 'force' [N] or 'moment' [N m] (or both)");
  l.force = force.value_or(Vec3::Zero());
  l.moment = moment.value_or(Vec3::Zero());
  if (const auto f = t.get("ramp")) l.ramp = read_history(*f, {});
  return l;
}

InitialVelocitySpec read_initial_velocity(const Table& t, const StemRegistry& stems) {
  t.allow_only({"stem", "node", "at", "velocity", "angular_velocity"});
  InitialVelocitySpec v;
  v.where = t.where();
  NodeSelectorSpec sel = read_node_selector(t, stems, /*optional_node=*/true);
  v.stem = sel.stem;
  if (sel.node || sel.at) v.node = std::move(sel);
  v.velocity = t.opt_vec3("velocity", "m/s").value_or(Vec3::Zero());
  v.angular_velocity = t.opt_vec3("angular_velocity", "rad/s").value_or(Vec3::Zero());
  return v;
}

// ---------------------------------------------------------------------------------------------
// [[bodies]], [[contact_laws]] and the body of a probe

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

const std::vector<std::string>& body_shape_names() {
  static const std::vector<std::string> names = {"sphere", "plane", "cylinder"};  // BodyShapeSpec
  return names;
}
const std::vector<std::string>& body_motion_names() {
  static const std::vector<std::string> names = {"free", "fixed", "prescribed"};  // BodyMotionSpec
  return names;
}
const std::vector<std::string>& normal_law_names() {
  static const std::vector<std::string> names = {"linear", "hertz", "hysteretic"};  // NormalLawSpec
  return names;
}

// bodies: the names of the earlier bodies (this one is added).
BodySpec read_body(const Table& t, const NameSet& stems, NameSet& bodies) {
  t.allow_only({"name", "shape", "material", "position", "radius", "normal", "axis", "length",
                "motion", "mass", "density", "velocity", "angular_velocity", "drop_height", "fixed",
                "velocity_x", "velocity_y", "velocity_z"});
  BodySpec b;
  b.where = t.where();
  const Field name_field = t.require("name", {}, "a unique body name");
  b.name = read_name(name_field, "body name");
  if (stems.contains(b.name)) {
    name_field.fail(
        fmt::format("got {}, expected a body name different from the stem names ({} is a stem)",
                    quote(b.name), quote(b.name)));
  }
  if (!bodies.add(b.name)) {
    name_field.fail(
        fmt::format("got {}, expected a body name not used by an earlier body", quote(b.name)));
  }

  const std::vector<std::string>& shapes = body_shape_names();
  const std::size_t shape_index = read_choice(
      t.require("shape", {}, fmt::format("one of {}", join_names(shapes, true))), shapes);
  b.shape = static_cast<BodyShapeSpec>(shape_index);
  const std::string& shape = shapes[shape_index];
  b.material = read_name(
      t.require("material", {}, "a contact material name (the label used by [[contact_laws]])"),
      "contact material name");
  b.position = read_vec3(t.require("position", "m", "an array of 3 numbers"), "m");

  // The geometry keys of each shape.
  const bool sphere = b.shape == BodyShapeSpec::Sphere;
  const bool plane = b.shape == BodyShapeSpec::Plane;
  const bool cylinder = b.shape == BodyShapeSpec::Cylinder;
  const std::string for_shape = fmt::format("for a {}", shape);
  std::vector<ForbiddenKey> forbidden;
  if (plane)
    forbidden.push_back({"radius", for_shape + " ('radius' is only for a sphere or a cylinder)"});
  if (!plane) forbidden.push_back({"normal", for_shape + " ('normal' is only for a plane)"});
  if (!cylinder) {
    forbidden.push_back({"axis", for_shape + " ('axis' is only for a cylinder)"});
    forbidden.push_back({"length", for_shape + " ('length' is only for a cylinder)"});
  }
  reject_forbidden(t, forbidden);
  auto require_for_shape = [&](std::string_view key, std::string_view unit,
                               std::string_view expected) {
    if (!t.get(key)) {
      t.fail_missing(key, fmt::format("missing required key '{}'{} for a {}, expected {}", key,
                                      unit_suffix(unit), shape, expected));
    }
  };
  if (sphere || cylinder) {
    require_for_shape("radius", "m", "a number > 0");
    b.radius = t.opt_number("radius", kPositive, "m");
  }
  if (plane) {
    require_for_shape("normal", {}, "a non-zero array of 3 numbers (the outward normal)");
    b.normal = t.opt_vec3("normal", {}, /*nonzero=*/true);
  }
  if (cylinder) {
    require_for_shape("axis", {}, "a non-zero array of 3 numbers (the axis direction)");
    b.axis = t.opt_vec3("axis", {}, /*nonzero=*/true);
    require_for_shape("length", "m", "a number > 0 (along the axis)");
    b.length = t.opt_number("length", kPositive, "m");
  }

  // How it moves, and the keys of each kind of motion.
  const std::vector<std::string>& motions = body_motion_names();
  const auto motion_field = t.get("motion");
  if (motion_field) b.motion = static_cast<BodyMotionSpec>(read_choice(*motion_field, motions));
  const std::string& motion = motions[static_cast<std::size_t>(b.motion)];
  if (plane && b.motion == BodyMotionSpec::Free) {
    motion_field->fail(
        "got \"free\", expected \"fixed\" or \"prescribed\" for a plane (a plane cannot move "
        "freely; use a sphere or a cylinder)");
  }
  const std::string for_motion = fmt::format(
      "for a \"{}\" body{}", motion, motion_field ? "" : " (motion = \"fixed\" is the default)");
  forbidden.clear();
  if (b.motion != BodyMotionSpec::Free) {
    const std::string not_moved =
        "is only for \"free\" bodies (a fixed or prescribed body is not moved by forces)";
    forbidden.push_back({"mass", fmt::format("{}: 'mass' {}", for_motion, not_moved)});
    forbidden.push_back({"density", fmt::format("{}: 'density' {}", for_motion, not_moved)});
    forbidden.push_back(
        {"velocity",
         fmt::format("{}: 'velocity' (the initial velocity) is only for \"free\" bodies{}",
                     for_motion,
                     b.motion == BodyMotionSpec::Prescribed
                         ? "; a prescribed body moves with velocity_x, velocity_y, velocity_z"
                         : "")});
    forbidden.push_back(
        {"angular_velocity",
         fmt::format("{}: 'angular_velocity' is only for \"free\" spheres", for_motion)});
    forbidden.push_back(
        {"drop_height", fmt::format("{}: 'drop_height' is only for \"free\" bodies", for_motion)});
    forbidden.push_back(
        {"fixed",
         fmt::format("{}: 'fixed' (blocked degrees of freedom) is only for \"free\" bodies",
                     for_motion)});
  } else if (cylinder) {
    forbidden.push_back(
        {"angular_velocity",
         "for a cylinder: a free cylinder only translates ('angular_velocity' is only for \"free\" "
         "spheres)"});
  }
  if (b.motion != BodyMotionSpec::Prescribed) {
    for (const std::string_view key : {"velocity_x", "velocity_y", "velocity_z"}) {
      forbidden.push_back(
          {key, fmt::format("{}: '{}' is only for \"prescribed\" bodies", for_motion, key)});
    }
  }
  reject_forbidden(t, forbidden);

  if (b.motion == BodyMotionSpec::Free) {
    exactly_one(t, "mass", "density",
                "a free body needs its mass [kg], or its density [kg/m^3] to compute it from its "
                "volume");
    b.mass = t.opt_number("mass", kPositive, "kg");
    b.density = t.opt_number("density", kPositive, "kg/m^3");
    b.velocity = t.opt_vec3("velocity", "m/s").value_or(Vec3::Zero());
    b.angular_velocity = t.opt_vec3("angular_velocity", "rad/s").value_or(Vec3::Zero());
    b.drop_height = t.opt_number("drop_height", kNonNegative, "m");
    if (const auto f = t.get("fixed")) b.fixed = read_fixed(*f);
  } else if (b.motion == BodyMotionSpec::Prescribed) {
    if (!t.get("velocity_x") && !t.get("velocity_y") && !t.get("velocity_z")) {
      t.fail_missing("velocity_x",
                     "missing required key 'velocity_x', 'velocity_y' or 'velocity_z': a "
                     "\"prescribed\" body needs at least one velocity history [m/s] (or use "
                     "motion = \"fixed\")");
    }
    if (const auto f = t.get("velocity_x")) b.velocity_x = read_history(*f, "m/s");
    if (const auto f = t.get("velocity_y")) b.velocity_y = read_history(*f, "m/s");
    if (const auto f = t.get("velocity_z")) b.velocity_z = read_history(*f, "m/s");
  }
  return b;
}

// The material pairs that have a law (in alphabetical order within the pair), and the line of
// that law.
using LawPairs = std::map<std::pair<std::string, std::string>, int>;

// in_use: the contact materials of the stems and bodies (a law between two other materials
// never applies, so it is most likely a typo). pairs: those of the laws read so far (this one is
// added).
ContactLawSpec read_contact_law(const Table& t, const NameSet& in_use, LawPairs& pairs) {
  t.allow_only({"materials", "law", "stiffness", "unloading_stiffness", "effective_modulus",
                "restitution", "friction", "tangential_ratio"});
  ContactLawSpec c;
  c.where = t.where();
  const std::string expected =
      "an array of 2 contact material names, such as [\"steel\", \"fresh_spruce\"]";
  const Field materials_field = t.require("materials", {}, expected);
  const auto& pair = read_array(materials_field, expected);
  if (pair.size() != 2) {
    materials_field.fail(
        fmt::format("got {}, expected {}", describe(*materials_field.node), expected));
  }
  const Field field_a = materials_field.element(0, pair[0]);
  const Field field_b = materials_field.element(1, pair[1]);
  c.material_a = read_name(field_a, "contact material name");
  c.material_b = read_name(field_b, "contact material name");
  if (!in_use.contains(c.material_a) && !in_use.contains(c.material_b)) {
    const std::string names =
        c.material_a == c.material_b
            ? quote(c.material_a)
            : fmt::format("{} or {}", quote(c.material_a), quote(c.material_b));
    const std::string suggestion_a = nearest_name(c.material_a, in_use.names());
    const std::string suggestion_b = nearest_name(c.material_b, in_use.names());
    const bool blame_b = suggestion_a.empty() && !suggestion_b.empty();
    const Field& culprit = suggestion_a.empty() && suggestion_b.empty() ? materials_field
                           : blame_b                                    ? field_b
                                                                        : field_a;
    const std::string& suggestion = blame_b ? suggestion_b : suggestion_a;
    culprit.fail(fmt::format(
        "no stem or body uses material {}, so this law would never apply; the materials in use "
        "are {} (a stem's is its [materials] name, a body's its 'material'){}",
        names, join_names(in_use.names(), true),
        suggestion.empty() ? "" : fmt::format("; did you mean {}?", quote(suggestion))));
  }
  const auto [earlier, added] =
      pairs.emplace(std::minmax(c.material_a, c.material_b), c.where.line);
  if (!added) {
    materials_field.fail(fmt::format(
        "got {}, expected a pair of materials without a law yet: the law at line {} is already "
        "between {} and {} (the order does not matter)",
        show(*materials_field.node), earlier->second, quote(earlier->first.first),
        quote(earlier->first.second)));
  }

  const std::vector<std::string>& laws = normal_law_names();
  const std::size_t law_index =
      read_choice(t.require("law", {}, fmt::format("one of {}", join_names(laws, true))), laws);
  c.law = static_cast<NormalLawSpec>(law_index);
  const std::string for_law = fmt::format("for a \"{}\" law", laws[law_index]);
  const bool hertz = c.law == NormalLawSpec::Hertz;
  const bool hysteretic = c.law == NormalLawSpec::Hysteretic;
  std::vector<ForbiddenKey> forbidden;
  if (hertz) {
    forbidden.push_back(
        {"stiffness", for_law + " ('stiffness' is only for \"linear\" and \"hysteretic\" laws; "
                                "a Hertz law is given by its 'effective_modulus')"});
  }
  if (!hysteretic) {
    forbidden.push_back({"unloading_stiffness",
                         for_law + " ('unloading_stiffness' is only for a \"hysteretic\" law)"});
  }
  if (!hertz) {
    forbidden.push_back(
        {"effective_modulus", for_law + " ('effective_modulus' is only for a \"hertz\" law)"});
  }
  if (hysteretic) {
    forbidden.push_back(
        {"restitution", for_law + " (its restitution is sqrt(stiffness / unloading_stiffness))"});
  }
  reject_forbidden(t, forbidden);
  auto require_for_law = [&](std::string_view key, std::string_view unit, std::string_view what) {
    return t.require(key, unit,
                     fmt::format("a number > 0 ({}) for a \"{}\" law", what, laws[law_index]));
  };
  if (hertz) {
    c.effective_modulus = read_number(
        require_for_law("effective_modulus", "Pa", "the effective modulus E*"), kPositive, "Pa");
  } else {
    c.stiffness = read_number(
        require_for_law("stiffness", "N/m", hysteretic ? "the loading stiffness" : "the stiffness"),
        kPositive, "N/m");
  }
  if (hysteretic) {
    const Field f =
        require_for_law("unloading_stiffness", "N/m", "the unloading stiffness, > stiffness");
    c.unloading_stiffness = read_number(f, kPositive, "N/m");
    if (*c.unloading_stiffness <= *c.stiffness) {
      f.fail(fmt::format(
          "got {}, expected a number > stiffness ({}) [N/m]: the unloading stiffness must exceed "
          "the loading stiffness (the restitution is sqrt(stiffness / unloading_stiffness) < 1)",
          format_number(*c.unloading_stiffness), format_number(*c.stiffness)));
    }
  } else {
    c.restitution = t.number_or("restitution", c.restitution, kLeftOpenUnit);
  }
  c.friction = t.number_or("friction", c.friction, kNonNegative);
  c.tangential_ratio = t.number_or("tangential_ratio", c.tangential_ratio, kClosedUnit);
  return c;
}

// The `body` of a probe (instead of a node selector), or nothing when the probe is a node.
std::optional<std::string> read_probe_body(const Table& probe,
                                           const std::vector<std::string>& bodies) {
  const auto f = probe.get("body");
  if (!f) {
    if (!probe.get("stem")) {
      probe.fail_missing(
          "stem",
          "missing required key 'stem' (with 'node' or 'at') or 'body': the probe is a "
          "node of a stem or a body");
    }
    return std::nullopt;
  }
  for (const std::string_view key : {"stem", "node", "at"}) {
    if (probe.get(key)) {
      fail_both(probe, "body", key,
                "the probe is either a body ('body') or a node ('stem' with 'node' or 'at')");
    }
  }
  std::string name = read_name(*f, "body name");
  if (std::find(bodies.begin(), bodies.end(), name) == bodies.end()) {
    if (bodies.empty())
      f->fail(fmt::format("unknown body {}; no [[bodies]] are defined", quote(name)));
    fail_unknown_name(*f, "body", name, bodies);
  }
  return name;
}

OutputSpec read_output(const Table& t, const StemRegistry& stems,
                       const std::vector<std::string>& bodies) {
  t.allow_only({"history_interval", "probe", "vtk_interval", "vtk_format", "checkpoint_interval"});
  OutputSpec o;
  o.where = t.where();
  o.history_interval = t.opt_number("history_interval", kPositive, "s");
  o.checkpoint_interval = t.opt_number("checkpoint_interval", kPositive, "s");
  o.vtk_interval = t.opt_number("vtk_interval", kPositive, "s");
  if (const auto f = t.get("vtk_format"))
    o.vtk_format = static_cast<VtkFormat>(read_choice(*f, {"binary", "ascii"}));  // VtkFormat
  if (const auto f = t.get("probe")) {
    const Table probe =
        read_table(*f,
                   "a table { stem = \"...\", at = 0.5, direction = [0, 0, -1] } or "
                   "{ body = \"...\", direction = [0, 0, -1] }");
    probe.allow_only({"stem", "node", "at", "body", "direction"});
    ProbeSpec p;
    p.where = probe.where();
    p.body = read_probe_body(probe, bodies);
    if (!p.body) p.node = read_node_selector(probe, stems);
    p.direction = probe.opt_vec3("direction", {}, /*nonzero=*/true).value_or(p.direction);
    o.probe = std::move(p);
  }
  return o;
}

ScenarioSpec read_scenario(const toml::table& document, const Context& ctx) {
  const Table root(document, "", ctx);
  root.allow_only({"scenario", "simulation", "materials", "stems", "supports", "motions", "loads",
                   "initial_velocities", "bodies", "contact_laws", "output"});
  ScenarioSpec spec;
  spec.file = ctx.file;
  if (const auto f = root.get("scenario")) {
    const Table t = read_table(*f);
    t.allow_only({"name", "description"});
    spec.name = t.string_or("name", "");
    spec.description = t.string_or("description", "");
  }

  const auto simulation = root.get("simulation");
  if (!simulation)
    root.fail_missing("simulation",
                      "missing required section [simulation] (with at least 'duration' [s])");
  spec.simulation = read_simulation(read_table(*simulation));

  spec.materials = read_materials(root);
  std::vector<std::string> material_names;
  for (const auto& m : spec.materials) material_names.push_back(m.name);

  StemRegistry stems;
  for_each_entry(root, "stems", [&](const Table& t) {
    spec.stems.push_back(read_stem(t, material_names, stems));
  });
  if (spec.stems.empty()) {
    if (const auto f = root.get("stems"))
      f->fail("got an empty array, expected at least one [[stems]] entry");
    root.fail_missing("stems", "missing required section [[stems]]: define at least one stem");
  }

  for_each_entry(root, "supports",
                 [&](const Table& t) { spec.supports.push_back(read_support(t, stems)); });
  for_each_entry(root, "motions",
                 [&](const Table& t) { spec.motions.push_back(read_motion(t, stems)); });
  for_each_entry(root, "loads", [&](const Table& t) { spec.loads.push_back(read_load(t, stems)); });
  for_each_entry(root, "initial_velocities", [&](const Table& t) {
    spec.initial_velocities.push_back(read_initial_velocity(t, stems));
  });
  NameSet stem_names, body_names, contact_materials;  // contact materials in use
  for (const auto& s : spec.stems) {
    stem_names.add(s.name);
    contact_materials.add(s.material);
  }
  for_each_entry(root, "bodies", [&](const Table& t) {
    spec.bodies.push_back(read_body(t, stem_names, body_names));
    contact_materials.add(spec.bodies.back().material);
  });
  LawPairs law_pairs;
  for_each_entry(root, "contact_laws", [&](const Table& t) {
    spec.contact_laws.push_back(read_contact_law(t, contact_materials, law_pairs));
  });
  spec.output.where = SourceLocation{ctx.file, 0, 0};
  if (const auto f = root.get("output"))
    spec.output = read_output(read_table(*f), stems, body_names.names());
  return spec;
}

}  // namespace

ScenarioSpec parse_scenario(std::string_view toml_text, const std::string& file_name) {
  const toml_reader::Context ctx{file_name};
  const toml_reader::DocumentRules rules{
      .max_depth = 64, .depth_note = "a scenario needs at most 4", .what = "scenario"};
  return toml_reader::read_document(toml_text, ctx, rules, [&](const toml_reader::Table& root) {
    return read_scenario(root.raw(), ctx);
  });
}

ScenarioSpec parse_scenario_file(const std::string& path) {
  return parse_scenario(read_scenario_text(path), path);
}

std::string read_scenario_text(const std::string& path) {
  return toml_reader::read_text_file(path, "scenario file", "a TOML file",
                                     SourceLocation{path, 0, 0});
}

}  // namespace stemdem
