#pragma once
// The checked TOML reading layer shared by the input-file parsers (the scenario file,
// scenario/parse.cpp, and the experiment file, calibration/experiment.cpp), so that both reject
// bad input the same way: every value is read through a Field or a Table that knows its file,
// line, column and dotted key, and every failure is an InputError of the form
//   file:line:column: key 'a.b': got <value>, expected <what> [unit]
// Also here: parsing TOML text into a document (syntax errors, over-deep nesting and resource
// exhaustion become InputError) and reading a whole input file.
#include <fmt/format.h>

#include <toml++/toml.h>  // toml++ 3.3 ships toml.h (toml.hpp only exists from 3.4 on)

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "core/format.hpp"  // format_number: how messages show numbers
#include "core/names.hpp"   // nearest_name: the suggestions of messages
#include "core/types.hpp"

namespace stemdem {
namespace toml_reader {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// Showing what the user wrote. Messages quote the offending value, so it must come out short
// and unambiguous whatever the file holds (long strings, control characters, huge arrays).

// In double quotes, with control characters escaped, cut after 60 bytes (at a character start).
std::string quote(std::string_view s);
bool is_bare_key(std::string_view s);
// A key as it would be written in TOML: bare when possible, quoted otherwise; cut after 60 bytes
// like a quoted value.
std::string key_text(std::string_view key);
// The value in TOML-like notation; arrays are shortened.
std::string show(const toml::node& node, int depth = 0);
// "got <this>": the kind of value as well when the kind is what is wrong.
std::string describe(const toml::node& node);
// " [unit]", or "" without a unit.
std::string unit_suffix(std::string_view unit);
std::string show_vec3(const Vec3& v);
// names as a list for a message: quoted (user-defined names, which may hold anything) or as
// TOML keys (the valid keys of a table).
std::string join_names(const std::vector<std::string>& names, bool quoted);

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
  std::string text() const;
  // The one bound that v breaks, for example "must be < 1".
  std::string broken_bound(double v) const;
};

inline constexpr Range kAnyNumber{};
inline constexpr Range kPositive{.lo = 0.0, .lo_open = true};
inline constexpr Range kNonNegative{.lo = 0.0};
inline constexpr Range kClosedUnit{.lo = 0.0, .hi = 1.0};                     // [0, 1]
inline constexpr Range kHalfOpenUnit{.lo = 0.0, .hi = 1.0, .hi_open = true};  // [0, 1)
inline constexpr Range kOpenUnit{.lo = 0.0, .hi = 1.0, .lo_open = true, .hi_open = true};  // (0, 1)
inline constexpr Range kLeftOpenUnit{.lo = 0.0, .hi = 1.0, .lo_open = true};               // (0, 1]

// "a number > 0 [m]"
std::string expected_number(const Range& range, std::string_view unit);

// ---------------------------------------------------------------------------------------------
// Where things are. Every value is read through a Field (the node plus its dotted key path) or
// a Table, so that every error can name the file, line, column and key without extra effort.

int clamp_to_int(std::uint32_t v);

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

// The one number reader: type, finiteness and range checks with uniform messages. A value of a
// range > 0 below the smallest normal double (subnormal) is refused too.
double read_number(const Field& f, const Range& range = kAnyNumber, std::string_view unit = {});
// note: appended to every failure (what the range means, or what to write instead). A real
// number (20.0) is refused as one: "got the real number 20.0, expected an integer ...".
std::int64_t read_integer(const Field& f, std::int64_t lo, std::int64_t hi,
                          std::string_view note = {});
std::string read_string(const Field& f, std::string_view expected = "a string");
// A non-empty string; `what` names it in messages ("stem name").
std::string read_name(const Field& f, std::string_view what);
const toml::array& read_array(const Field& f, std::string_view expected);
Vec3 read_vec3(const Field& f, std::string_view unit, bool nonzero = false);
// One of a few keywords; returns its index in `choices`.
std::size_t read_choice(const Field& f, const std::vector<std::string>& choices);
// One of the names of an enum's name table (core/names.hpp); returns the value it names.
template <class Enum, std::size_t N>
Enum read_named(const Field& f, const std::array<NamedValue<Enum>, N>& table) {
  return table[read_choice(f, names_of(table))].value;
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
  Field require(std::string_view key, std::string_view unit, std::string_view expected) const;

  // Rejects any key not in `allowed`, suggesting the nearest; the first such key in the file is
  // reported so that fixing errors top to bottom works.
  void allow_only(std::initializer_list<std::string_view> allowed) const {
    allow_only(std::vector<std::string_view>(allowed));
  }
  void allow_only(const std::vector<std::string_view>& allowed) const;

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

Table read_table(const Field& f, std::string_view expected = "a table");

// Of two keys that exclude each other, the one further down the file is the offending one.
[[noreturn]] void fail_both(const Table& t, std::string_view a, std::string_view b,
                            std::string_view hint);

// Exactly one of a and b; returns true when it is a.
bool exactly_one(const Table& t, std::string_view a, std::string_view b, std::string_view hint);

// A stem's diameter: `diameter` [m] > 0, or `base_diameter` and `top_diameter` [m] > 0 for a
// linear taper, read from an experiment file. (A scenario's stems are read key by key; the same
// rule holds for them in scenario/rules.cpp, on the spec, so that it covers stems built in code.)
struct Diameters {
  std::optional<double> diameter, base_diameter, top_diameter;
};
Diameters read_diameters(const Table& t);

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

// A key that this kind of entry must not have, and why.
struct ForbiddenKey {
  std::string_view key;
  std::string why;  // completes "got V, expected no 'key' ..."
};

// Rejects the first (in the file) of the keys present in t that are not allowed here.
void reject_forbidden(const Table& t, const std::vector<ForbiddenKey>& keys);

// A name that is not among those defined earlier in the file, with the nearest suggested (or
// the defined ones listed). kind: "material", "stem", ...
[[noreturn]] void fail_unknown_name(const Field& f, std::string_view kind, const std::string& name,
                                    const std::vector<std::string>& defined);

// ---------------------------------------------------------------------------------------------
// Documents and files

// The line where keys or values are nested more than max_depth levels deep, or 0 (see the
// definition for why this is checked before toml++ sees the text).
std::int64_t line_nested_too_deeply(std::string_view text, int max_depth);

struct DocumentRules {
  int max_depth = 64;           // levels of nesting allowed
  std::string_view depth_note;  // why that is plenty: "a scenario needs at most 4"
  std::string_view what;        // "scenario": "cannot read the scenario: ..."
};

// Throws InputError at the line where the text is nested deeper than rules.max_depth.
void check_nesting(std::string_view text, const std::string& file_name, const DocumentRules& rules);
// Parses TOML text; a syntax error becomes an InputError at its line and column (an unterminated
// string at the line and column where it starts, said in those words).
toml::table parse_toml(std::string_view text, const Context& ctx);
// Resource exhaustion while reading a document, as an InputError naming the file.
[[noreturn]] void fail_unreadable(const Context& ctx, const DocumentRules& rules,
                                  const std::exception& e);

// Checks the nesting, parses the text and returns read(root table); any failure is an InputError
// (those thrown by `read` pass through unchanged).
template <typename Read>
auto read_document(std::string_view text, const Context& ctx, const DocumentRules& rules,
                   Read&& read) {
  check_nesting(text, ctx.file, rules);
  try {
    const toml::table document = parse_toml(text, ctx);
    return read(Table(document, "", ctx));
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // Only resource exhaustion gets here; callers expect InputError from a bad file.
    fail_unreadable(ctx, rules, e);
  }
}

// The whole text of the file at `path`. On failure throws InputError at `where` with `key`
// (by default the file itself): "cannot read <what> '<path>': <reason>". what: "scenario file";
// expected: what the file should be, "a TOML file".
std::string read_text_file(const std::string& path, std::string_view what,
                           std::string_view expected, const SourceLocation& where,
                           const std::string& key = {});

}  // namespace toml_reader
}  // namespace stemdem
