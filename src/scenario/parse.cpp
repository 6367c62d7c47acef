#include "scenario/parse.hpp"

#include "scenario/keys.hpp"
#include "scenario/toml_reader.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>  // toml++ 3.3 ships toml.h (toml.hpp only exists from 3.4 on)

#include <algorithm>
#include <climits>
#include <filesystem>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

// What the parser checks: the document's sections and tables, unknown keys, each key on its own
// (type, range, required), and the keys that an entry of a given shape, motion or law must not
// have (the spec could not tell them from absent ones). The rules across keys and entries are
// check_scenario_rules()'s (rules.hpp), run by compile(); the parser does not repeat them.

namespace stemdem {
namespace {

using namespace toml_reader;  // the checked reading layer shared with the experiment parser

// ---------------------------------------------------------------------------------------------
// Degrees of freedom

std::optional<Dof> dof_from_name(std::string_view name) {
  for (int i = 0; i < kDofCount; ++i) {
    if (name == kDofNames[i]) return static_cast<Dof>(i);
  }
  return std::nullopt;
}

std::vector<std::string> dof_names() { return {std::begin(kDofNames), std::end(kDofNames)}; }

// The names of groups of degrees of freedom in `fixed`, and the Dof values they stand for.
struct DofGroup {
  std::string_view name;
  Dof first, last;
};
constexpr std::array<DofGroup, 3> kDofGroups{{
    {"all", Dof::X, Dof::RZ},
    {"translations", Dof::X, Dof::Z},
    {"rotations", Dof::RX, Dof::RZ},
}};

[[noreturn]] void fail_dof(const Field& f, const std::string& name,
                           const std::vector<std::string>& valid) {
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
  for (const DofGroup& g : kDofGroups)
    if (name == g.name) return std::pair(static_cast<int>(g.first), static_cast<int>(g.last));
  return std::nullopt;
}

// The fixed degrees of freedom, deduplicated and in x, y, z, rx, ry, rz order.
std::vector<Dof> read_fixed(const Field& f) {
  std::vector<std::string> valid = dof_names();
  for (const DofGroup& g : kDofGroups) valid.emplace_back(g.name);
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
// Enums and histories

template <typename Enum, std::size_t N>
std::string enum_choices(const std::array<NamedValue<Enum>, N>& names) {
  return fmt::format("one of {}", join_names(names_of(names), true));
}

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

// ---------------------------------------------------------------------------------------------
// Reading a table through its key rows (keys.hpp)

// The keys a table may hold: those of its rows, then the ones read by hand.
template <typename Spec, std::size_t N>
std::vector<std::string_view> allowed_keys(const std::array<KeyRow<Spec>, N>& rows,
                                           std::initializer_list<std::string_view> by_hand) {
  std::vector<std::string_view> keys(by_hand);
  for (const KeyRow<Spec>& row : rows) keys.push_back(row.name);
  return keys;
}

template <typename Spec>
std::string expected_value(const KeyRow<Spec>& row) {
  return std::visit(
      [&](auto member) -> std::string {
        using Value = std::remove_cvref_t<decltype(std::declval<Spec>().*member)>;
        if constexpr (std::is_same_v<Value, Vec3> || std::is_same_v<Value, std::optional<Vec3>>)
          return row.nonzero ? "a non-zero array of 3 numbers" : "an array of 3 numbers";
        else if constexpr (std::is_same_v<Value, std::vector<Dof>>)
          return "an array of degree of freedom names";
        else if constexpr (std::is_same_v<Value, std::optional<HistorySpec>>)
          return "a table { times = [...], values = [...] }";
        else if constexpr (std::is_same_v<Value, std::optional<int>>)
          return "an integer";
        else
          return expected_number(row.range, {});
      },
      row.member);
}

template <typename Spec>
void read_value(const Field& f, const KeyRow<Spec>& row, Spec& spec) {
  std::visit(
      [&](auto member) {
        auto& value = spec.*member;
        using Value = std::remove_cvref_t<decltype(value)>;
        if constexpr (std::is_same_v<Value, double> || std::is_same_v<Value, std::optional<double>>)
          value = read_number(f, row.range, row.unit);
        else if constexpr (std::is_same_v<Value, Vec3> || std::is_same_v<Value, std::optional<Vec3>>)
          value = read_vec3(f, row.unit, row.nonzero);
        else if constexpr (std::is_same_v<Value, std::optional<int>>)
          value = static_cast<int>(read_integer(f, static_cast<std::int64_t>(row.range.lo),
                                                static_cast<std::int64_t>(row.range.hi)));
        else if constexpr (std::is_same_v<Value, std::optional<HistorySpec>>)
          value = read_history(f, row.unit);
        else
          value = read_fixed(f);
      },
      row.member);
}

// Reads every row that applies to `spec` (the caller has rejected the keys of those that do
// not), noting where each key was written in `where` (when given).
template <typename Spec, std::size_t N>
void read_keys(const Table& t, const std::array<KeyRow<Spec>, N>& rows, Spec& spec,
               KeyLocations* where) {
  for (const KeyRow<Spec>& row : rows) {
    if (row.applies != nullptr && !row.applies(spec)) continue;
    std::optional<Field> f = t.get(row.name);
    if (!f && row.required) f = t.require(row.name, row.unit, expected_value(row));
    if (!f) continue;
    if (where != nullptr) where->add(row.name, f->where());
    read_value(*f, row, spec);
  }
}

// The keys present in t whose rows do not apply to `spec`, each with why(key).
template <typename Spec, std::size_t N, typename Why>
std::vector<ForbiddenKey> misplaced_keys(const Table& t, const std::array<KeyRow<Spec>, N>& rows,
                                         const Spec& spec, Why&& why) {
  std::vector<ForbiddenKey> misplaced;
  for (const KeyRow<Spec>& row : rows) {
    if (row.applies != nullptr && !row.applies(spec) && t.get(row.name))
      misplaced.push_back({row.name, why(row.name)});
  }
  return misplaced;
}

// The same, the first in the file reported.
template <typename Spec, std::size_t N, typename Why>
void reject_misplaced(const Table& t, const std::array<KeyRow<Spec>, N>& rows, const Spec& spec,
                      Why&& why) {
  reject_forbidden(t, misplaced_keys(t, rows, spec, why));
}

// A name (of the entry itself or of one it refers to), noted in `where`.
std::string read_name_key(const Table& t, std::string_view key, std::string_view expected,
                          std::string_view what, KeyLocations& where) {
  const Field f = t.require(key, {}, expected);
  where.add(key, f.where());
  return read_name(f, what);
}

// ---------------------------------------------------------------------------------------------
// Sections

// `stem` plus `node` or `at`. Which of them is given, and whether they name a node of the stem,
// is checked by compile(), which knows the stems' nodes.
// prefix: of the keys' names ("to_" for the other end of a cable: to_stem, to_node, to_at).
NodeSelectorSpec read_node_selector(const Table& t, bool stem_required = true,
                                    const std::string& prefix = "") {
  NodeSelectorSpec sel;
  sel.where = t.where();
  sel.key_prefix = prefix;
  const std::string stem_key = prefix + "stem", node_key = prefix + "node", at_key = prefix + "at";
  const std::optional<Field> stem =
      stem_required ? std::optional(t.require(stem_key, {}, "the name of a stem")) : t.get(stem_key);
  if (stem) {
    sel.key_where.add(stem_key, stem->where());
    sel.stem = read_name(*stem, "stem name");
  }
  if (const auto f = t.get(node_key)) {
    sel.key_where.add(node_key, f->where());
    sel.node = static_cast<int>(read_integer(
        *f, INT_MIN, INT_MAX,
        fmt::format(" (a node index: 0 is the start, negative values count from the end; use "
                    "'{}' for a position along the stem)",
                    at_key)));
  }
  if (const auto f = t.get(at_key)) {
    sel.key_where.add(at_key, f->where());
    sel.at = read_number(*f, kClosedUnit);  // a fraction of the stem length
  }
  return sel;
}

SimulationSpec read_simulation(const Table& t) {
  t.allow_only(allowed_keys(kSimulationKeys, {"time_step", "solver"}));
  SimulationSpec s;
  s.where = t.where();
  read_keys(t, kSimulationKeys, s, &s.key_where);
  if (const auto f = t.get("solver")) {
    s.key_where.add("solver", f->where());
    s.solver = read_named(*f, kSolverNames);
  }
  if (const auto f = t.get("time_step")) {
    s.key_where.add("time_step", f->where());
    const auto* text = f->node->as_string();
    if (text != nullptr && text->get() == "auto") {
      // automatic: leave empty
    } else if (f->node->is_number()) {
      s.time_step = read_number(*f, kPositive, "s");
    } else {
      f->fail(fmt::format("got {}, expected \"auto\" or a number > 0 [s]", describe(*f->node)));
    }
  }
  return s;
}

MaterialSpec read_material(const Table& t, std::string name) {
  t.allow_only(allowed_keys(kMaterialKeys, {"damping"}));
  MaterialSpec m;
  m.name = std::move(name);
  m.where = t.where();
  read_keys(t, kMaterialKeys, m, &m.key_where);
  if (const auto f = t.get("damping")) {
    const Table damping = read_table(*f, "a table [materials.NAME.damping]");
    damping.allow_only(allowed_keys(kDampingKeys, {}));
    read_keys(damping, kDampingKeys, m.damping, nullptr);
  }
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

StemSpec read_stem(const Table& t) {
  t.allow_only(allowed_keys(kStemKeys, {"name", "material"}));
  StemSpec s;
  s.where = t.where();
  s.name = read_name_key(t, "name", "a unique stem name", "stem name", s.key_where);
  s.material = read_name_key(t, "material", "the name of a material defined in [materials]",
                             "material name", s.key_where);
  read_keys(t, kStemKeys, s, &s.key_where);
  return s;
}

std::vector<std::string_view> selector_and(const auto& rows,
                                           std::initializer_list<std::string_view> by_hand) {
  std::vector<std::string_view> keys = allowed_keys(rows, by_hand);
  keys.insert(keys.begin(), kSelectorKeys.begin(), kSelectorKeys.end());
  return keys;
}

SupportSpec read_support(const Table& t) {
  t.allow_only(selector_and(kSupportKeys, {}));
  SupportSpec s;
  s.where = t.where();
  s.node = read_node_selector(t);
  read_keys(t, kSupportKeys, s, nullptr);
  return s;
}

MotionSpec read_motion(const Table& t) {
  t.allow_only({"stem", "node", "at", "dof", "displacement", "velocity"});
  MotionSpec m;
  m.where = t.where();
  m.node = read_node_selector(t);
  const Field dof = t.require("dof", {}, "one of \"x\", \"y\", \"z\", \"rx\", \"ry\", \"rz\"");
  m.key_where.add("dof", dof.where());
  m.dof = read_dof(dof);
  // The unit of the history follows the degree of freedom.
  const bool rotation = is_rotation(m.dof);
  if (const auto f = t.get("displacement")) {
    m.key_where.add("displacement", f->where());
    m.displacement = read_history(*f, rotation ? "rad" : "m");
  }
  if (const auto f = t.get("velocity")) {
    m.key_where.add("velocity", f->where());
    m.velocity = read_history(*f, rotation ? "rad/s" : "m/s");
  }
  return m;
}

LoadSpec read_load(const Table& t) {
  t.allow_only(selector_and(kLoadKeys, {}));
  LoadSpec l;
  l.where = t.where();
  l.node = read_node_selector(t);
  if (!t.get("force") && !t.get("moment"))
    t.fail_missing("force", "missing required key 'force' [N] or 'moment' [N m] (or both)");
  read_keys(t, kLoadKeys, l, nullptr);
  return l;
}

InitialVelocitySpec read_initial_velocity(const Table& t) {
  t.allow_only(selector_and(kInitialVelocityKeys, {}));
  InitialVelocitySpec v;
  v.where = t.where();
  NodeSelectorSpec sel = read_node_selector(t);
  v.stem = sel.stem;
  v.key_where = sel.key_where;
  if (sel.node || sel.at) v.node = std::move(sel);
  read_keys(t, kInitialVelocityKeys, v, &v.key_where);
  return v;
}

AnchorSpec read_anchor(const Table& t) {
  t.allow_only(selector_and(kAnchorKeys, {}));
  AnchorSpec a;
  a.where = t.where();
  a.node = read_node_selector(t);
  read_keys(t, kAnchorKeys, a, &a.key_where);
  return a;
}

// The other end is a node (to_stem with to_node or to_at) or anchor_point: which of them is
// given, and whether a to_stem goes with the node, is check_scenario_rules()'s.
CableSpec read_cable(const Table& t) {
  t.allow_only(selector_and(kCableKeys, {"to_stem", "to_node", "to_at", "bilateral"}));  // kCableEndKeys
  CableSpec c;
  c.where = t.where();
  c.node = read_node_selector(t);
  if (std::any_of(kCableEndKeys.begin(), kCableEndKeys.end(),
                  [&](std::string_view key) { return t.get(key).has_value(); }))
    c.to = read_node_selector(t, /*stem_required=*/false, "to_");
  read_keys(t, kCableKeys, c, &c.key_where);
  if (const auto f = t.get("bilateral")) {
    c.key_where.add("bilateral", f->where());
    const auto* value = f->node->as_boolean();
    if (value == nullptr)
      f->fail(fmt::format("got {}, expected true (pushes and pulls) or false (a cable: pulls only)",
                          describe(*f->node)));
    c.bilateral = value->get();
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// [[structures]]

// A horizontal point or direction [x, y].
std::array<double, 2> read_xy(const Field& f, std::string_view unit, bool nonzero) {
  const std::string expected = fmt::format("an array of 2 numbers [x, y]{}{}",
                                           nonzero ? " (not both 0)" : "", unit_suffix(unit));
  const toml::array& values = read_array(f, expected);
  if (values.size() != 2) f.fail(fmt::format("got {}, expected {}", describe(*f.node), expected));
  std::array<double, 2> xy{};
  for (std::size_t d = 0; d < 2; ++d) xy[d] = read_number(f.element(d, values[d]), kAnyNumber, unit);
  if (nonzero && xy[0] == 0.0 && xy[1] == 0.0)
    f.fail(fmt::format("got {}, expected {}", show(*f.node), expected));
  return xy;
}

StructureSpec read_structure(const Table& t) {
  t.allow_only(allowed_keys(kStructureKeys, {"name", "kind", "material", "ground", "position",
                                              "downhill", "stump_offsets", "stump_kind",
                                              "stump_material", "anchor", "attachment"}));
  StructureSpec s;
  s.where = t.where();
  s.name = read_name_key(t, "name", "a unique structure name", "structure name", s.key_where);
  const Field kind = t.require("kind", {}, enum_choices(kStructureKindNames));
  s.key_where.add("kind", kind.where());
  s.kind = read_named(kind, kStructureKindNames);
  s.material = read_name_key(t, "material", "the name of a material defined in [materials]",
                             "material name", s.key_where);
  if (t.get("ground"))
    s.ground = read_name_key(t, "ground", "the name of a plane or terrain body", "body name",
                             s.key_where);
  const Field position = t.require("position", "m", "an array of 2 numbers [x, y]");
  s.key_where.add("position", position.where());
  s.position = read_xy(position, "m", false);
  if (const auto f = t.get("downhill")) {
    s.key_where.add("downhill", f->where());
    s.downhill = read_xy(*f, {}, true);
  }
  read_keys(t, kStructureKeys, s, &s.key_where);
  if (const auto f = t.get("stump_offsets")) {
    s.key_where.add("stump_offsets", f->where());
    const std::string expected = "an array of numbers [m] (offsets along the log from its centre)";
    const toml::array& list = read_array(*f, expected);
    if (list.empty()) f->fail(fmt::format("got an empty array, expected {}", expected));
    for (std::size_t k = 0; k < list.size(); ++k)
      s.stump_offsets.push_back(read_number(f->element(k, list[k]), kAnyNumber, "m"));
  }
  if (const auto f = t.get("stump_kind")) {
    s.key_where.add("stump_kind", f->where());
    s.stump_kind = read_named(*f, kStumpKindNames);
  }
  if (t.get("stump_material"))
    s.stump_material = read_name_key(t, "stump_material", "a material name", "material name",
                                     s.key_where);
  if (const auto f = t.get("anchor")) {
    s.key_where.add("anchor", f->where());
    const Table anchor = read_table(
        *f, "a table { stiffness = ..., yield_moment = ..., failure_rotation = ... }");
    anchor.allow_only(allowed_keys(kAnchorKeys, {}));
    AnchorSpec a;
    a.where = anchor.where();
    read_keys(anchor, kAnchorKeys, a, &a.key_where);
    s.anchor = a;
  }
  if (const auto f = t.get("attachment")) {
    s.key_where.add("attachment", f->where());
    s.attachment = read_named(*f, kAttachmentKindNames);
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// [[bodies]], [[contact_laws]] and the probe

// Why `key` does not belong to body b (its row in kBodyKeys does not apply). motion_given:
// whether the file says the motion (else it is the default, "fixed").
std::string body_key_misplaced(const BodySpec& b, std::string_view key, bool motion_given) {
  const std::string_view shape = name_of(kBodyShapeNames, b.shape);
  if (key == "radius") {
    return fmt::format("for a {} ('radius' is only for a sphere or a cylinder{})", shape,
                       b.shape == BodyShapeSpec::Clump ? "; a clump is given by 'spheres' or 'preset'" : "");
  }
  if (key == "semi_axes" || key == "rotation_axis" || key == "rotation_angle" ||
      key == "spheres" || key == "preset")
    return fmt::format("for a {} ('{}' is only for a clump)", shape, key);
  if (key == "grid") return fmt::format("for a {} ('grid' is only for a terrain)", shape);
  if (key == "normal") return fmt::format("for a {} ('normal' is only for a plane)", shape);
  if (key == "axis" || key == "length")
    return fmt::format("for a {} ('{}' is only for a cylinder)", shape, key);
  if (key == "angular_velocity" && b.motion == BodyMotionSpec::Free &&
      b.shape == BodyShapeSpec::Cylinder) {
    return "for a cylinder: a free cylinder only translates ('angular_velocity' is only for "
           "\"free\" spheres and clumps)";
  }
  const std::string for_motion =
      fmt::format("for a \"{}\" body{}", name_of(kBodyMotionNames, b.motion),
                  motion_given ? "" : " (motion = \"fixed\" is the default)");
  if (key == "mass" || key == "density") {
    return fmt::format("{}: '{}' is only for \"free\" bodies (a fixed or prescribed body is not "
                       "moved by forces)",
                       for_motion, key);
  }
  if (key == "velocity") {
    return fmt::format("{}: 'velocity' (the initial velocity) is only for \"free\" bodies{}",
                       for_motion,
                       b.motion == BodyMotionSpec::Prescribed
                           ? "; a prescribed body moves with velocity_x, velocity_y, velocity_z"
                           : "");
  }
  if (key == "angular_velocity")
    return fmt::format("{}: 'angular_velocity' is only for \"free\" spheres and clumps", for_motion);
  if (key == "fixed") {
    return fmt::format("{}: 'fixed' (blocked degrees of freedom) is only for \"free\" bodies",
                       for_motion);
  }
  if (key == "drop_height")
    return fmt::format("{}: 'drop_height' is only for \"free\" bodies", for_motion);
  return fmt::format("{}: '{}' is only for \"prescribed\" bodies", for_motion, key);
}

// A path written in a scenario file: relative ones are relative to that file's folder.
std::string resolve_relative_path(const std::string& scenario_file, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.is_absolute()) return path;
  const std::filesystem::path folder = std::filesystem::path(scenario_file).parent_path();
  return folder.empty() ? path : (folder / p).string();
}

// `spheres = [[x, y, z, r], ...]` of a clump [m].
std::vector<ClumpSphere> read_clump_spheres(const Field& f) {
  const std::string expected = "an array of spheres [x, y, z, radius] in m, such as [[0, 0, 0, 0.5], [0.6, 0, 0, 0.4]]";
  const toml::array& list = read_array(f, expected);
  if (list.empty()) f.fail(fmt::format("got an empty array, expected {}", expected));
  std::vector<ClumpSphere> out;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const Field sphere = f.element(k, list[k]);
    const std::string one = "an array of 4 numbers [x, y, z, radius] in m";
    const toml::array& values = read_array(sphere, one);
    if (values.size() != 4)
      sphere.fail(fmt::format("got {} numbers, expected {}", values.size(), one));
    ClumpSphere s;
    for (int d = 0; d < 3; ++d) s.centre(d) = read_number(sphere.element(static_cast<std::size_t>(d), values[static_cast<std::size_t>(d)]), toml_reader::kAnyNumber, "m");
    s.radius = read_number(sphere.element(3, values[3]), toml_reader::kPositive, "m");
    out.push_back(s);
  }
  return out;
}

BodySpec read_body(const Table& t) {
  t.allow_only(allowed_keys(kBodyKeys, {"name", "shape", "material", "motion", "spheres", "preset", "grid"}));
  BodySpec b;
  b.where = t.where();
  b.name = read_name_key(t, "name", "a unique body name", "body name", b.key_where);
  const Field shape = t.require("shape", {}, enum_choices(kBodyShapeNames));
  b.key_where.add("shape", shape.where());
  b.shape = read_named(shape, kBodyShapeNames);
  b.material = read_name_key(t, "material",
                             "a contact material name (the label used by [[contact_laws]])",
                             "contact material name", b.key_where);
  const auto motion = t.get("motion");
  if (motion) {
    b.key_where.add("motion", motion->where());
    b.motion = read_named(*motion, kBodyMotionNames);
  }
  // The keys read by hand that belong to one shape are misplaced like those of the rows: the
  // first of all of them in the file is reported, in the same words.
  const auto why = [&](std::string_view key) { return body_key_misplaced(b, key, motion.has_value()); };
  std::vector<ForbiddenKey> misplaced = misplaced_keys(t, kBodyKeys, b, why);
  for (const std::string_view key : {"spheres", "preset"})
    if (b.shape != BodyShapeSpec::Clump && t.get(key)) misplaced.push_back({key, why(key)});
  if (b.shape != BodyShapeSpec::Terrain && t.get("grid")) misplaced.push_back({"grid", why("grid")});
  reject_forbidden(t, misplaced);
  read_keys(t, kBodyKeys, b, &b.key_where);
  if (const auto f = t.get("spheres")) {
    b.key_where.add("spheres", f->where());
    b.spheres = read_clump_spheres(*f);
  }
  if (const auto f = t.get("preset")) {
    b.key_where.add("preset", f->where());
    b.preset = read_named(*f, kClumpPresetNames);
  }
  if (const auto f = t.get("grid")) {
    b.key_where.add("grid", f->where());
    b.grid = read_string(*f, "the path of an ESRI ASCII grid file (.asc)");
    if (b.grid.empty()) f->fail("got an empty string, expected the path of an ESRI ASCII grid file (.asc)");
    b.grid_path = resolve_relative_path(t.ctx().file, b.grid);
  }
  return b;
}

// Why `key` does not belong to a law of this kind (its row in kContactLawKeys does not apply).
std::string law_key_misplaced(NormalLawSpec law, std::string_view key) {
  const std::string for_law = fmt::format("for a \"{}\" law", name_of(kNormalLawNames, law));
  if (key == "stiffness") {
    return for_law + " ('stiffness' is only for \"linear\" and \"hysteretic\" laws; a Hertz law "
                     "is given by its 'effective_modulus')";
  }
  if (key == "restitution")
    return for_law + " (its restitution is sqrt(stiffness / unloading_stiffness))";
  return fmt::format("{} ('{}' is only for a \"{}\" law)", for_law, key,
                     key == "unloading_stiffness" ? "hysteretic" : "hertz");
}

ContactLawSpec read_contact_law(const Table& t) {
  t.allow_only(allowed_keys(kContactLawKeys, {"materials", "law"}));
  ContactLawSpec c;
  c.where = t.where();
  const std::string expected =
      "an array of 2 contact material names, such as [\"steel\", \"fresh_spruce\"]";
  const Field materials = t.require("materials", {}, expected);
  const auto& pair = read_array(materials, expected);
  if (pair.size() != 2)
    materials.fail(fmt::format("got {}, expected {}", describe(*materials.node), expected));
  const Field field_a = materials.element(0, pair[0]);
  const Field field_b = materials.element(1, pair[1]);
  c.key_where.add("materials", materials.where());
  c.key_where.add("materials[0]", field_a.where());
  c.key_where.add("materials[1]", field_b.where());
  c.material_a = read_name(field_a, "contact material name");
  c.material_b = read_name(field_b, "contact material name");
  const Field law = t.require("law", {}, enum_choices(kNormalLawNames));
  c.key_where.add("law", law.where());
  c.law = read_named(law, kNormalLawNames);
  reject_misplaced(t, kContactLawKeys, c,
                   [&](std::string_view key) { return law_key_misplaced(c.law, key); });
  read_keys(t, kContactLawKeys, c, &c.key_where);
  return c;
}

// `nodes = [i, j, ...]`: node indices of the probe's stem (a summed probe).
std::vector<int> read_probe_nodes(const Field& f) {
  const std::string expected =
      "a non-empty array of node indices of the probe's stem, such as [4, 6] (negative values "
      "count from the end)";
  const toml::array& list = read_array(f, expected);
  if (list.empty()) f.fail(fmt::format("got an empty array, expected {}", expected));
  std::vector<int> out;
  for (std::size_t k = 0; k < list.size(); ++k)
    out.push_back(static_cast<int>(read_integer(f.element(k, list[k]), INT_MIN, INT_MAX,
                                                " (a node index of the probe's stem)")));
  return out;
}

// The main probe (named = false) or one of [[output.probes]] (with its `name`).
ProbeSpec read_probe(const Table& t, bool named) {
  t.allow_only(named ? selector_and(kProbeKeys, {"body", "nodes", "name"})
                      : selector_and(kProbeKeys, {"body", "nodes"}));
  ProbeSpec p;
  p.where = t.where();
  if (named) p.name = read_name_key(t, "name", "a unique probe name", "probe name", p.key_where);
  if (const auto body = t.get("body")) {
    p.key_where.add("body", body->where());
    p.body = read_name(*body, "body name");
  }
  p.node = read_node_selector(t, /*stem_required=*/false);  // or the body: see rules.cpp
  if (const auto nodes = t.get("nodes")) {
    p.key_where.add("nodes", nodes->where());
    p.nodes = read_probe_nodes(*nodes);
  }
  read_keys(t, kProbeKeys, p, &p.key_where);
  return p;
}

ProbeSpec read_probe(const Field& f) {
  return read_probe(read_table(f,
                               "a table { stem = \"...\", at = 0.5, direction = [0, 0, -1] }, "
                               "{ stem = \"...\", nodes = [4, 6], direction = [0, 0, -1] } or "
                               "{ body = \"...\", direction = [0, 0, -1] }"),
                    /*named=*/false);
}

OutputSpec read_output(const Table& t) {
  t.allow_only(allowed_keys(kOutputKeys, {"probe", "probes", "vtk_format", "bond_history"}));
  OutputSpec o;
  o.where = t.where();
  read_keys(t, kOutputKeys, o, nullptr);
  if (const auto f = t.get("bond_history")) {
    const auto* value = f->node->as_boolean();
    if (value == nullptr)
      f->fail(fmt::format("got {}, expected true (write bond_history.csv, the default) or false "
                          "(no bond_history.csv)",
                          describe(*f->node)));
    o.bond_history = value->get();
    if (const auto interval = t.get("bond_history_interval"); interval && !o.bond_history)
      interval->fail(fmt::format("got {} s with bond_history = false, expected no interval: there "
                                 "is no bond_history.csv to thin",
                                 format_number(*o.bond_history_interval)));
  }
  if (const auto f = t.get("vtk_format")) o.vtk_format = read_named(*f, kVtkFormatNames);
  if (const auto f = t.get("probe")) o.probe = read_probe(*f);
  for_each_entry(t, "probes", [&](const Table& p) { o.probes.push_back(read_probe(p, /*named=*/true)); });
  return o;
}

// An array of exactly N numbers [unit]; `shape` names them ("[x, y]").
template <std::size_t N>
std::array<double, N> read_numbers(const Field& f, std::string_view shape, std::string_view unit) {
  const std::string expected = fmt::format("an array of {} numbers {}{}", N, shape, unit_suffix(unit));
  const auto& array = read_array(f, expected);
  if (array.size() != N) f.fail(fmt::format("got {}, expected {}", describe(*f.node), expected));
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = read_number(f.element(i, array[i]), kAnyNumber, unit);
  return out;
}

VerdictSpec read_verdict(const Table& t) {
  t.allow_only(allowed_keys(kVerdictKeys, {"downhill_direction", "line_point", "domain"}));
  VerdictSpec v;
  v.where = t.where();
  read_keys(t, kVerdictKeys, v, &v.key_where);
  if (const auto f = t.get("downhill_direction")) {
    v.key_where.add("downhill_direction", f->where());
    const auto d = read_numbers<2>(*f, "[x, y]", {});
    if (d[0] == 0.0 && d[1] == 0.0)
      f->fail("got [0, 0], expected a non-zero horizontal direction [x, y] (the way down the slope)");
    v.downhill_direction = Vec2(d[0], d[1]);
  }
  if (const auto f = t.get("line_point")) {
    v.key_where.add("line_point", f->where());
    const auto p = read_numbers<2>(*f, "[x, y]", "m");
    v.line_point = Vec2(p[0], p[1]);
  }
  if (const auto f = t.get("domain")) {
    v.key_where.add("domain", f->where());
    v.domain = read_numbers<4>(*f, "[xmin, xmax, ymin, ymax]", "m");
  }
  return v;
}

ScenarioSpec read_scenario(const toml::table& document, const Context& ctx) {
  const Table root(document, "", ctx);
  root.allow_only({"scenario", "simulation", "materials", "stems", "supports", "motions", "loads",
                   "initial_velocities", "anchors", "cables", "bodies", "contact_laws",
                   "structures", "output", "verdict"});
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

  // A scenario of rigid bodies alone (a rock on a slope) needs no stems and no materials; one
  // with [[structures]] no stems of its own (the structures' are generated).
  const bool structures = root.get("structures").has_value();
  const bool bodies_only = root.get("bodies") && !root.get("stems") && !structures;
  if (!bodies_only || root.get("materials")) spec.materials = read_materials(root);

  for_each_entry(root, "stems", [&](const Table& t) { spec.stems.push_back(read_stem(t)); });
  if (spec.stems.empty() && !bodies_only && !structures) {
    if (const auto f = root.get("stems"))
      f->fail("got an empty array, expected at least one [[stems]] entry");
    root.fail_missing("stems", "missing required section [[stems]]: define at least one stem "
                               "(or, for rigid bodies alone, at least one [[bodies]] entry)");
  }

  for_each_entry(root, "supports", [&](const Table& t) { spec.supports.push_back(read_support(t)); });
  for_each_entry(root, "motions", [&](const Table& t) { spec.motions.push_back(read_motion(t)); });
  for_each_entry(root, "loads", [&](const Table& t) { spec.loads.push_back(read_load(t)); });
  for_each_entry(root, "initial_velocities", [&](const Table& t) {
    spec.initial_velocities.push_back(read_initial_velocity(t));
  });
  for_each_entry(root, "anchors", [&](const Table& t) { spec.anchors.push_back(read_anchor(t)); });
  for_each_entry(root, "cables", [&](const Table& t) { spec.cables.push_back(read_cable(t)); });
  for_each_entry(root, "bodies", [&](const Table& t) { spec.bodies.push_back(read_body(t)); });
  for_each_entry(root, "contact_laws",
                 [&](const Table& t) { spec.contact_laws.push_back(read_contact_law(t)); });
  for_each_entry(root, "structures",
                 [&](const Table& t) { spec.structures.push_back(read_structure(t)); });
  spec.output.where = SourceLocation{ctx.file, 0, 0};
  if (const auto f = root.get("output")) spec.output = read_output(read_table(*f));
  if (const auto f = root.get("verdict")) spec.verdict = read_verdict(read_table(*f));
  return spec;
}

}  // namespace

namespace {
const toml_reader::DocumentRules kScenarioDocument{
    .max_depth = 64, .depth_note = "a scenario needs at most 4", .what = "scenario"};
}  // namespace

ScenarioSpec parse_scenario(std::string_view toml_text, const std::string& file_name) {
  const toml_reader::Context ctx{file_name};
  return toml_reader::read_document(toml_text, ctx, kScenarioDocument, [&](const toml_reader::Table& root) {
    return read_scenario(root.raw(), ctx);
  });
}

toml::table read_scenario_document(std::string_view toml_text, const std::string& file_name) {
  const toml_reader::Context ctx{file_name};
  toml_reader::check_nesting(toml_text, file_name, kScenarioDocument);
  try {
    return toml_reader::parse_toml(toml_text, ctx);  // moved: a copy of a toml++ node drops its line
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    toml_reader::fail_unreadable(ctx, kScenarioDocument, e);
  }
}

ScenarioSpec parse_scenario_document(const toml::table& document, const std::string& file_name) {
  const toml_reader::Context ctx{file_name};
  return read_scenario(document, ctx);
}

ScenarioSpec parse_scenario_file(const std::string& path) {
  return parse_scenario(read_scenario_text(path), path);
}

std::string read_scenario_text(const std::string& path) {
  return toml_reader::read_text_file(path, "scenario file", "a TOML file",
                                     SourceLocation{path, 0, 0});
}

}  // namespace stemdem
