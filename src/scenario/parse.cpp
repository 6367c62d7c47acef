#include "scenario/parse.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>  // toml++ 3.3 ships toml.h (toml.hpp only exists from 3.4 on)

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

namespace stemdem {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// Showing what the user wrote. Messages quote the offending value, so it must come out short
// and unambiguous whatever the file holds (long strings, control characters, huge arrays).

std::string format_number(double v) { return fmt::format("{}", v); }  // shortest round trip

std::string quote(std::string_view s) {
  constexpr std::size_t kMaxShown = 60;
  std::string out = "\"";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto byte = static_cast<unsigned char>(s[i]);
    // Cut only before the first byte of a character so that the message stays valid UTF-8.
    if (i >= kMaxShown && (byte & 0xC0U) != 0x80U) {
      out += "...";
      break;
    }
    switch (s[i]) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (byte < 0x20U || byte == 0x7FU)
          out += fmt::format("\\u{:04X}", unsigned{byte});
        else
          out += s[i];
    }
  }
  return out + "\"";
}

bool is_bare_key(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

// A key as it would be written in TOML: bare when possible, quoted otherwise.
std::string key_text(std::string_view key) {
  return is_bare_key(key) ? std::string(key) : quote(key);
}

template <typename T>
std::string stream_text(const T& value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// The value in TOML-like notation; arrays are shortened.
std::string show(const toml::node& node, int depth = 0) {
  switch (node.type()) {
    case toml::node_type::string: return quote(node.as_string()->get());
    case toml::node_type::integer: return fmt::format("{}", node.as_integer()->get());
    case toml::node_type::floating_point: return format_number(node.as_floating_point()->get());
    case toml::node_type::boolean: return node.as_boolean()->get() ? "true" : "false";
    case toml::node_type::date: return stream_text(node.as_date()->get());
    case toml::node_type::time: return stream_text(node.as_time()->get());
    case toml::node_type::date_time: return stream_text(node.as_date_time()->get());
    case toml::node_type::array: {
      const auto& array = *node.as_array();
      if (depth >= 2 && !array.empty()) return "[...]";
      constexpr std::size_t kMaxItems = 6;
      std::string out = "[";
      for (std::size_t i = 0; i < array.size(); ++i) {
        if (i > 0) out += ", ";
        if (i == kMaxItems) {
          out += "...";
          break;
        }
        out += show(array[i], depth + 1);
      }
      return out + "]";
    }
    case toml::node_type::table: return "{...}";
    case toml::node_type::none: break;
  }
  return "nothing";
}

// "got <this>": the kind of value as well when the kind is what is wrong.
std::string describe(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string: return "a string " + show(node);
    case toml::node_type::boolean: return "a boolean " + show(node);
    case toml::node_type::date: return "a date " + show(node);
    case toml::node_type::time: return "a time " + show(node);
    case toml::node_type::date_time: return "a date-time " + show(node);
    case toml::node_type::array:
      return node.as_array()->empty() ? "an empty array" : "an array " + show(node);
    case toml::node_type::table: return "a table";
    default: return show(node);  // a number speaks for itself
  }
}

std::string unit_suffix(std::string_view unit) {
  return unit.empty() ? std::string() : fmt::format(" [{}]", unit);
}

std::string show_vec3(const Vec3& v) {
  return fmt::format("[{}, {}, {}]", format_number(v.x()), format_number(v.y()),
                     format_number(v.z()));
}

// names as a list for a message: quoted (user-defined names, which may hold anything) or as
// TOML keys (the valid keys of a table).
std::string join_names(const std::vector<std::string>& names, bool quoted) {
  constexpr std::size_t kMaxListed = 12;
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < kMaxListed; ++i) {
    if (i > 0) out += ", ";
    out += quoted ? quote(names[i]) : key_text(names[i]);
  }
  if (names.size() > kMaxListed) out += fmt::format(", ... ({} in all)", names.size());
  return out;
}

// ---------------------------------------------------------------------------------------------
// Value ranges, written the way the spec comments write them: "> 0", "in [0, 1)".

struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;
  bool hi_open = false;

  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  bool two_sided() const { return !std::isinf(lo) && !std::isinf(hi); }
  std::string text() const {
    if (std::isinf(lo) && std::isinf(hi)) return "";
    if (std::isinf(hi)) return fmt::format("{} {}", lo_open ? ">" : ">=", format_number(lo));
    if (std::isinf(lo)) return fmt::format("{} {}", hi_open ? "<" : "<=", format_number(hi));
    return fmt::format("in {}{}, {}{}", lo_open ? "(" : "[", format_number(lo), format_number(hi),
                       hi_open ? ")" : "]");
  }
  // The one bound that v breaks, for example "must be < 1".
  std::string broken_bound(double v) const {
    if (lo_open ? v <= lo : v < lo)
      return fmt::format("must be {} {}", lo_open ? ">" : ">=", format_number(lo));
    return fmt::format("must be {} {}", hi_open ? "<" : "<=", format_number(hi));
  }
};

constexpr Range kAnyNumber{};
constexpr Range kPositive{.lo = 0.0, .lo_open = true};
constexpr Range kNonNegative{.lo = 0.0};
constexpr Range kClosedUnit{.lo = 0.0, .hi = 1.0};                                  // [0, 1]
constexpr Range kHalfOpenUnit{.lo = 0.0, .hi = 1.0, .hi_open = true};               // [0, 1)
constexpr Range kOpenUnit{.lo = 0.0, .hi = 1.0, .lo_open = true, .hi_open = true};  // (0, 1)
constexpr Range kLeftOpenUnit{.lo = 0.0, .hi = 1.0, .lo_open = true};               // (0, 1]

std::string expected_number(const Range& range, std::string_view unit) {
  const std::string bounds = range.text();
  return fmt::format("a number{}{}", bounds.empty() ? "" : " " + bounds, unit_suffix(unit));
}

// ---------------------------------------------------------------------------------------------
// Where things are. Every value is read through a Field (the node plus its dotted key path) or
// a Table, so that every error can name the file, line, column and key without extra effort.

int clamp_to_int(std::uint32_t v) { return static_cast<int>(std::min<std::uint32_t>(v, INT_MAX)); }

struct Context {
  std::string file;
  SourceLocation at(const toml::source_region& region) const {
    return {file, clamp_to_int(region.begin.line), clamp_to_int(region.begin.column)};
  }
};

struct Field {
  const toml::node* node;
  std::string path;  // "stems[0].diameter"
  std::string leaf;  // "diameter"
  const Context* ctx;

  SourceLocation where() const { return ctx->at(node->source()); }
  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(where(), path, message);
  }
  Field element(std::size_t i, const toml::node& child) const {
    return {&child, fmt::format("{}[{}]", path, i), fmt::format("{}[{}]", leaf, i), ctx};
  }
};

// The one number reader: type, finiteness and range checks with uniform messages.
double read_number(const Field& f, const Range& range = kAnyNumber, std::string_view unit = {}) {
  double v = 0.0;
  if (const auto* i = f.node->as_integer())
    v = static_cast<double>(i->get());
  else if (const auto* d = f.node->as_floating_point())
    v = d->get();
  else
    f.fail(fmt::format("got {}, expected {}", describe(*f.node), expected_number(range, unit)));
  if (!std::isfinite(v)) {
    f.fail(fmt::format("got {}, expected a finite number{} (nan and inf are not allowed)",
                       format_number(v), unit_suffix(unit)));
  }
  if (!range.contains(v)) {
    std::string message =
        fmt::format("got {}, expected {}", format_number(v), expected_number(range, unit));
    // For an interval the reader may not see at once which end is violated.
    if (range.two_sided())
      message += fmt::format(": {} = {} {}", f.leaf, format_number(v), range.broken_bound(v));
    f.fail(message);
  }
  return v;
}

// note: appended to every failure (what the range means, or what to write instead).
std::int64_t read_integer(const Field& f, std::int64_t lo, std::int64_t hi,
                          std::string_view note = {}) {
  std::string bounds;
  if (lo == std::numeric_limits<std::int64_t>::min())
    bounds = fmt::format(" <= {}", hi);
  else if (hi == std::numeric_limits<std::int64_t>::max())
    bounds = fmt::format(" >= {}", lo);
  else
    bounds = fmt::format(" in [{}, {}]", lo, hi);
  const auto* i = f.node->as_integer();
  if (i == nullptr)
    f.fail(fmt::format("got {}, expected an integer{}{}", describe(*f.node), bounds, note));
  const std::int64_t v = i->get();
  if (v < lo || v > hi) f.fail(fmt::format("got {}, expected an integer{}{}", v, bounds, note));
  return v;
}

std::string read_string(const Field& f, std::string_view expected = "a string") {
  const auto* s = f.node->as_string();
  if (s == nullptr) f.fail(fmt::format("got {}, expected {}", describe(*f.node), expected));
  return s->get();
}

std::string read_name(const Field& f, std::string_view what) {
  std::string name = read_string(f, fmt::format("a string (the {})", what));
  if (name.empty()) f.fail(fmt::format("got an empty string, expected a non-empty {}", what));
  return name;
}

const toml::array& read_array(const Field& f, std::string_view expected) {
  const auto* a = f.node->as_array();
  if (a == nullptr) f.fail(fmt::format("got {}, expected {}", describe(*f.node), expected));
  return *a;
}

Vec3 read_vec3(const Field& f, std::string_view unit, bool nonzero = false) {
  const std::string expected = fmt::format("an array of 3 numbers{}", unit_suffix(unit));
  const auto& array = read_array(f, expected);
  if (array.size() != 3) f.fail(fmt::format("got {}, expected {}", describe(*f.node), expected));
  Vec3 v;
  for (std::size_t i = 0; i < 3; ++i)
    v(static_cast<Eigen::Index>(i)) = read_number(f.element(i, array[i]), kAnyNumber, unit);
  // Component test rather than norm(): the norm of huge components overflows.
  if (nonzero && v.cwiseAbs().maxCoeff() == 0.0) {
    f.fail(fmt::format("got {}, expected a non-zero vector{}", show_vec3(v), unit_suffix(unit)));
  }
  return v;
}

// ---------------------------------------------------------------------------------------------
// Tables

class Table {
 public:
  Table(const toml::table& table, std::string path, const Context& ctx)
      : table_(&table), path_(std::move(path)), ctx_(&ctx) {}

  const Context& ctx() const { return *ctx_; }
  SourceLocation where() const { return ctx_->at(table_->source()); }
  const toml::table& raw() const { return *table_; }

  std::string child_path(std::string_view key) const {
    return path_.empty() ? key_text(key) : fmt::format("{}.{}", path_, key_text(key));
  }
  std::optional<Field> get(std::string_view key) const {
    const toml::node* node = table_->get(key);
    if (node == nullptr) return std::nullopt;
    return Field{node, child_path(key), std::string(key), ctx_};
  }
  // A missing key is reported at the table that should hold it.
  [[noreturn]] void fail_missing(std::string_view key, const std::string& message) const {
    throw InputError(where(), child_path(key), message);
  }
  Field require(std::string_view key, std::string_view unit, std::string_view expected) const {
    auto f = get(key);
    if (!f)
      fail_missing(key, fmt::format("missing required key '{}'{}, expected {}", key,
                                    unit_suffix(unit), expected));
    return *f;
  }

  // Rejects any key not in `allowed`, suggesting the nearest; the first such key in the file is
  // reported so that fixing errors top to bottom works.
  void allow_only(std::initializer_list<std::string_view> allowed) const {
    const toml::key* first = nullptr;
    for (auto&& [key, value] : *table_) {
      (void)value;
      if (std::find(allowed.begin(), allowed.end(), key.str()) != allowed.end()) continue;
      if (first == nullptr || before(key.source(), first->source())) first = &key;
    }
    if (first == nullptr) return;
    std::vector<std::string> names(allowed.begin(), allowed.end());
    const std::string suggestion = nearest_name(first->str(), names);
    const std::string message = suggestion.empty()
                                    ? fmt::format("unknown key '{}'; valid keys here: {}",
                                                  key_text(first->str()), join_names(names, false))
                                    : fmt::format("unknown key '{}'; did you mean '{}'?",
                                                  key_text(first->str()), suggestion);
    throw InputError(ctx_->at(first->source()), child_path(first->str()), message);
  }

  // Thin typed wrappers, so that each spec field is one line at the call site.
  std::optional<double> opt_number(std::string_view key, const Range& range,
                                   std::string_view unit = {}) const {
    auto f = get(key);
    return f ? std::optional<double>(read_number(*f, range, unit)) : std::nullopt;
  }
  double number(std::string_view key, const Range& range, std::string_view unit = {}) const {
    return read_number(require(key, unit, expected_number(range, {})), range, unit);
  }
  double number_or(std::string_view key, double fallback, const Range& range,
                   std::string_view unit = {}) const {
    return opt_number(key, range, unit).value_or(fallback);
  }
  std::optional<Vec3> opt_vec3(std::string_view key, std::string_view unit,
                               bool nonzero = false) const {
    auto f = get(key);
    return f ? std::optional<Vec3>(read_vec3(*f, unit, nonzero)) : std::nullopt;
  }
  std::string string_or(std::string_view key, std::string fallback) const {
    auto f = get(key);
    return f ? read_string(*f) : std::move(fallback);
  }

  static bool before(const toml::source_region& a, const toml::source_region& b) {
    return std::pair(a.begin.line, a.begin.column) < std::pair(b.begin.line, b.begin.column);
  }

 private:
  const toml::table* table_;
  std::string path_;
  const Context* ctx_;
};

Table read_table(const Field& f, std::string_view expected = "a table") {
  const auto* t = f.node->as_table();
  if (t == nullptr) f.fail(fmt::format("got {}, expected {}", describe(*f.node), expected));
  return Table(*t, f.path, *f.ctx);
}

// Of two keys that exclude each other, the one further down the file is the offending one.
[[noreturn]] void fail_both(const Table& t, std::string_view a, std::string_view b,
                            std::string_view hint) {
  Field fa = *t.get(a);
  Field fb = *t.get(b);
  const Field& later = Table::before(fa.node->source(), fb.node->source()) ? fb : fa;
  later.fail(fmt::format("got both {} = {} and {} = {}, expected only one of them: {}", a,
                         show(*fa.node), b, show(*fb.node), hint));
}

// Exactly one of a and b; returns true when it is a.
bool exactly_one(const Table& t, std::string_view a, std::string_view b, std::string_view hint) {
  const bool has_a = t.get(a).has_value();
  const bool has_b = t.get(b).has_value();
  if (has_a && has_b) fail_both(t, a, b, hint);
  if (!has_a && !has_b)
    t.fail_missing(a, fmt::format("missing required key '{}' or '{}': {}", a, b, hint));
  return has_a;
}

// [[name]] entries: an array whose elements are tables, each visited with its path "name[i]".
template <typename Visit>
void for_each_entry(const Table& root, std::string_view name, Visit&& visit) {
  const auto f = root.get(name);
  if (!f) return;
  if (f->node->is_table()) {
    f->fail(fmt::format(
        "got a table, expected an array of tables: write [[{}]] (double brackets) for each entry",
        name));
  }
  const auto& array = read_array(*f, fmt::format("an array of tables [[{}]]", name));
  for (std::size_t i = 0; i < array.size(); ++i) visit(read_table(f->element(i, array[i])));
}

// ---------------------------------------------------------------------------------------------
// Names of things defined earlier in the file (materials, stems), looked up with suggestions.

[[noreturn]] void fail_unknown_name(const Field& f, std::string_view kind, const std::string& name,
                                    const std::vector<std::string>& defined) {
  const std::string suggestion = nearest_name(name, defined);
  if (!suggestion.empty())
    f.fail(fmt::format("unknown {} {}; did you mean {}?", kind, quote(name), quote(suggestion)));
  f.fail(fmt::format("unknown {} {}; defined: {}", kind, quote(name), join_names(defined, true)));
}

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
  const bool has_diameter = t.get("diameter").has_value();
  const bool has_base = t.get("base_diameter").has_value();
  const bool has_top = t.get("top_diameter").has_value();
  const char* taper_hint =
      "give either 'diameter', or 'base_diameter' and 'top_diameter' for a taper";
  if (has_diameter && (has_base || has_top))
    fail_both(t, "diameter", has_base ? "base_diameter" : "top_diameter", taper_hint);
  if (!has_diameter && !has_base && !has_top) {
    t.fail_missing("diameter",
                   "missing required key 'diameter' [m] (or 'base_diameter' and 'top_diameter')");
  }
  if (has_diameter) {
    s.diameter = t.opt_number("diameter", kPositive, "m");
  } else {
    if (!has_base)
      t.fail_missing("base_diameter",
                     "missing required key 'base_diameter' [m]: 'top_diameter' needs it");
    if (!has_top)
      t.fail_missing("top_diameter",
                     "missing required key 'top_diameter' [m]: 'base_diameter' needs it");
    s.base_diameter = t.opt_number("base_diameter", kPositive, "m");
    s.top_diameter = t.opt_number("top_diameter", kPositive, "m");
  }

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

// One of a few keywords; returns its index in `choices` (the order of the spec's enum).
std::size_t read_choice(const Field& f, const std::vector<std::string>& choices) {
  const std::string list = join_names(choices, true);
  const std::string word = read_string(f, fmt::format("one of {}", list));
  const auto it = std::find(choices.begin(), choices.end(), word);
  if (it != choices.end()) return static_cast<std::size_t>(it - choices.begin());
  const std::string suggestion = nearest_name(word, choices);
  f.fail(
      fmt::format("got {}, expected one of {}{}", quote(word), list,
                  suggestion.empty() ? "" : fmt::format("; did you mean {}?", quote(suggestion))));
}

// A key that this kind of entry must not have, and why.
struct ForbiddenKey {
  std::string_view key;
  std::string why;  // completes "got V, expected no 'key' ..."
};

// Rejects the first (in the file) of the keys present in t that are not allowed here.
void reject_forbidden(const Table& t, const std::vector<ForbiddenKey>& keys) {
  std::optional<Field> first;
  const ForbiddenKey* first_key = nullptr;
  for (const auto& k : keys) {
    const auto f = t.get(k.key);
    if (f && (!first || Table::before(f->node->source(), first->node->source()))) {
      first = f;
      first_key = &k;
    }
  }
  if (first) {
    first->fail(fmt::format("got {}, expected no '{}' {}", show(*first->node), first_key->key,
                            first_key->why));
  }
}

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

// toml++ 3.3 recurses once per level of table nesting, and dotted keys (a.b.c...) escape its
// TOML_MAX_NESTED_VALUES limit: a key of some ten thousand components overflows the stack. No
// scenario needs more than a handful of levels, so the depth is bounded before parsing with a
// rough scan that knows just enough TOML (strings, comments, headers, inline tables, arrays).
// Returns the line where the bound is exceeded, or 0.
std::int64_t line_nested_too_deeply(std::string_view text, int max_depth) {
  struct Frame {
    bool table;    // inline table (else array)
    bool in_key;   // before the '=' of the current entry
    int key_dots;  // dots in that entry's key
  };
  std::vector<Frame> frames;
  std::int64_t line = 1;
  int header_dots = 0;  // of the [table] header that applies
  bool in_header = false;
  bool top_in_key = true;
  int top_key_dots = 0;
  auto depth = [&] {
    int d = header_dots + top_key_dots;
    for (const auto& f : frames) d += 1 + f.key_dots;
    return d;
  };
  auto skip_string = [&](std::size_t& i) {
    const char q = text[i];
    const std::string_view triple = q == '"' ? R"(""")" : "'''";
    const bool multi = text.substr(i, 3) == triple;
    for (i += multi ? 3 : 1; i < text.size(); ++i) {
      const char c = text[i];
      if (c == '\n') {
        if (!multi) {  // unterminated (toml++ will say so): leave the line end to the caller
          --i;
          return;
        }
        ++line;
      } else if (c == '\\' && q == '"') {
        if (++i < text.size() && text[i] == '\n') ++line;
      } else if (c == q && (!multi || text.substr(i, 3) == triple)) {
        if (multi) {
          i += 2;
          while (i + 1 < text.size() && text[i + 1] == q)
            ++i;  // quotes just before the closing ones
        }
        return;
      }
    }
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      if (frames.empty()) top_in_key = true, top_key_dots = 0, in_header = false;
      continue;
    }
    if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
      continue;
    }
    if (c == '"' || c == '\'') {
      skip_string(i);
      continue;
    }
    const bool in_key =
        frames.empty() ? (in_header || top_in_key) : (frames.back().table && frames.back().in_key);
    if (in_key) {
      if (c == '.') {
        if (frames.empty())
          ++(in_header ? header_dots : top_key_dots);
        else
          ++frames.back().key_dots;
      } else if (c == '=' && !in_header) {
        if (frames.empty())
          top_in_key = false;
        else
          frames.back().in_key = false;
      } else if (c == '[' && frames.empty() && !in_header) {
        in_header = true;
        header_dots = 0;
      } else if (c == ']' && in_header) {
        in_header = false;
      } else if (c == '}' && !frames.empty()) {
        frames.pop_back();
      }
    } else if (c == '{' || c == '[') {
      frames.push_back({c == '{', c == '{', 0});
    } else if ((c == '}' || c == ']') && !frames.empty()) {
      frames.pop_back();
    } else if (c == ',' && !frames.empty() && frames.back().table) {
      frames.back().in_key = true;
      frames.back().key_dots = 0;
    }
    if (depth() > max_depth) return line;
  }
  return 0;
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

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string nearest_name(std::string_view word, const std::vector<std::string>& candidates) {
  // The distance is quadratic in the lengths; nobody mistypes a name this long, and a hostile
  // file must not be able to stall the parser.
  constexpr std::size_t kMaxLength = 256;
  if (word.size() > kMaxLength) return {};
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  std::string best;
  std::size_t best_distance = limit + 1;
  for (const auto& candidate : candidates) {
    if (candidate.size() > kMaxLength) continue;
    const std::size_t length_gap = candidate.size() > word.size() ? candidate.size() - word.size()
                                                                  : word.size() - candidate.size();
    if (length_gap >= best_distance) continue;  // the distance is at least the length gap
    const std::size_t distance = edit_distance(word, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  }
  return best;
}

ScenarioSpec parse_scenario(std::string_view toml_text, const std::string& file_name) {
  const Context ctx{file_name};
  constexpr int kMaxDepth = 64;
  if (const auto line = line_nested_too_deeply(toml_text, kMaxDepth)) {
    throw InputError(
        SourceLocation{file_name, static_cast<int>(std::min<std::int64_t>(line, INT_MAX)), 0}, "",
        fmt::format("keys or values nested more than {} levels deep (a scenario needs at most 4)",
                    kMaxDepth));
  }
  try {
    const toml::table document = toml::parse(toml_text, std::string_view(file_name));
    return read_scenario(document, ctx);
  } catch (const InputError&) {
    throw;
  } catch (const toml::parse_error& e) {
    throw InputError(ctx.at(e.source()), "", fmt::format("TOML syntax error: {}", e.description()));
  } catch (const std::exception& e) {
    // Only resource exhaustion gets here; callers expect InputError from a bad file.
    throw InputError(SourceLocation{file_name, 0, 0}, "",
                     fmt::format("cannot read the scenario: {}", e.what()));
  }
}

ScenarioSpec parse_scenario_file(const std::string& path) {
  return parse_scenario(read_scenario_text(path), path);
}

std::string read_scenario_text(const std::string& path) {
  namespace fs = std::filesystem;
  const SourceLocation where{path, 0, 0};
  if (path.empty()) throw InputError(where, "", "no scenario file name given");
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (!fs::exists(status)) {
    throw InputError(where, "",
                     fmt::format("cannot read scenario file '{}': {}", path,
                                 error ? error.message() : "no such file"));
  }
  // Anything but a file or a pipe (a directory, /dev/zero) would fail or never end.
  if (!fs::is_regular_file(status) && !fs::is_fifo(status)) {
    throw InputError(
        where, "",
        fmt::format("cannot read scenario file '{}': it is {}, expected a TOML file", path,
                    fs::is_directory(status) ? "a directory" : "not a regular file"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(where, "",
                     fmt::format("cannot open scenario file '{}': {}", path,
                                 std::generic_category().message(errno)));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw InputError(where, "", fmt::format("error while reading scenario file '{}'", path));
  return text.str();
}

}  // namespace stemdem
