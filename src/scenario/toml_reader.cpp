#include "scenario/toml_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

namespace stemdem {
namespace toml_reader {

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

std::string key_text(std::string_view key) {
  // A bare key is cut like a quoted one (it holds ASCII only: no character to split).
  constexpr std::size_t kMaxShown = 60;
  if (!is_bare_key(key)) return quote(key);
  return key.size() <= kMaxShown ? std::string(key) : std::string(key.substr(0, kMaxShown)) + "...";
}

namespace {

template <typename T>
std::string stream_text(const T& value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

std::string show(const toml::node& node, int depth) {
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
// Value ranges

std::string Range::text() const {
  if (std::isinf(lo) && std::isinf(hi)) return "";
  if (std::isinf(hi)) return fmt::format("{} {}", lo_open ? ">" : ">=", format_number(lo));
  if (std::isinf(lo)) return fmt::format("{} {}", hi_open ? "<" : "<=", format_number(hi));
  return fmt::format("in {}{}, {}{}", lo_open ? "(" : "[", format_number(lo), format_number(hi),
                     hi_open ? ")" : "]");
}

std::string Range::broken_bound(double v) const {
  if (lo_open ? v <= lo : v < lo)
    return fmt::format("must be {} {}", lo_open ? ">" : ">=", format_number(lo));
  return fmt::format("must be {} {}", hi_open ? "<" : "<=", format_number(hi));
}

std::string expected_number(const Range& range, std::string_view unit) {
  const std::string bounds = range.text();
  return fmt::format("a number{}{}", bounds.empty() ? "" : " " + bounds, unit_suffix(unit));
}

// ---------------------------------------------------------------------------------------------
// Fields

int clamp_to_int(std::uint32_t v) { return static_cast<int>(std::min<std::uint32_t>(v, INT_MAX)); }

double read_number(const Field& f, const Range& range, std::string_view unit) {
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
  // A positive quantity (a diameter, a density, a rate) below the smallest normal double has
  // lost its precision, and its square is 0: the model built of it would be all zeros and
  // infinities, refused much later for a reason that names another key.
  if (range.lo == 0.0 && range.lo_open && v > 0.0 && v < std::numeric_limits<double>::min()) {
    const std::string u = unit.empty() ? std::string() : fmt::format(" {}", unit);
    f.fail(fmt::format("got {}{}, expected {}: {} = {}{} is below {}, the smallest normal double "
                       "(a subnormal number, which has lost its precision and squares to 0)",
                       format_number(v), u, expected_number(range, unit), f.leaf, format_number(v),
                       u, format_number(std::numeric_limits<double>::min())));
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

std::int64_t read_integer(const Field& f, std::int64_t lo, std::int64_t hi,
                          std::string_view note) {
  std::string bounds;
  if (lo == std::numeric_limits<std::int64_t>::min())
    bounds = fmt::format(" <= {}", hi);
  else if (hi == std::numeric_limits<std::int64_t>::max())
    bounds = fmt::format(" >= {}", lo);
  else
    bounds = fmt::format(" in [{}, {}]", lo, hi);
  const auto* i = f.node->as_integer();
  // 20.0 is a real number in TOML, not the integer 20: say so in those words, and how to write
  // it when it is a whole number.
  if (const auto* real = f.node->as_floating_point()) {
    const double v = real->get();
    const bool whole = std::isfinite(v) && v == std::trunc(v) && std::abs(v) < 1e15;
    const std::string shown = whole ? fmt::format("{:.1f}", v) : format_number(v);
    f.fail(fmt::format("got the real number {}, expected an integer{}{}{}", shown, bounds, note,
                       whole ? fmt::format(": write {} (a whole number without a decimal point "
                                           "or exponent)",
                                           static_cast<long long>(v))
                             : ""));
  }
  if (i == nullptr)
    f.fail(fmt::format("got {}, expected an integer{}{}", describe(*f.node), bounds, note));
  const std::int64_t v = i->get();
  if (v < lo || v > hi) f.fail(fmt::format("got {}, expected an integer{}{}", v, bounds, note));
  return v;
}

std::string read_string(const Field& f, std::string_view expected) {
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

Vec3 read_vec3(const Field& f, std::string_view unit, bool nonzero) {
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

// ---------------------------------------------------------------------------------------------
// Tables

Field Table::require(std::string_view key, std::string_view unit,
                     std::string_view expected) const {
  auto f = get(key);
  if (!f)
    fail_missing(key, fmt::format("missing required key '{}'{}, expected {}", key,
                                  unit_suffix(unit), expected));
  return *f;
}

void Table::allow_only(const std::vector<std::string_view>& allowed) const {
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

Table read_table(const Field& f, std::string_view expected) {
  const auto* t = f.node->as_table();
  if (t == nullptr) f.fail(fmt::format("got {}, expected {}", describe(*f.node), expected));
  return Table(*t, f.path, *f.ctx);
}

[[noreturn]] void fail_both(const Table& t, std::string_view a, std::string_view b,
                            std::string_view hint) {
  Field fa = *t.get(a);
  Field fb = *t.get(b);
  const Field& later = Table::before(fa.node->source(), fb.node->source()) ? fb : fa;
  later.fail(fmt::format("got both {} = {} and {} = {}, expected only one of them: {}", a,
                         show(*fa.node), b, show(*fb.node), hint));
}

bool exactly_one(const Table& t, std::string_view a, std::string_view b, std::string_view hint) {
  const bool has_a = t.get(a).has_value();
  const bool has_b = t.get(b).has_value();
  if (has_a && has_b) fail_both(t, a, b, hint);
  if (!has_a && !has_b)
    t.fail_missing(a, fmt::format("missing required key '{}' or '{}': {}", a, b, hint));
  return has_a;
}

Diameters read_diameters(const Table& t) {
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
  Diameters d;
  if (has_diameter) {
    d.diameter = t.opt_number("diameter", kPositive, "m");
    return d;
  }
  if (!has_base)
    t.fail_missing("base_diameter",
                   "missing required key 'base_diameter' [m]: 'top_diameter' needs it");
  if (!has_top)
    t.fail_missing("top_diameter",
                   "missing required key 'top_diameter' [m]: 'base_diameter' needs it");
  d.base_diameter = t.opt_number("base_diameter", kPositive, "m");
  d.top_diameter = t.opt_number("top_diameter", kPositive, "m");
  return d;
}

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

[[noreturn]] void fail_unknown_name(const Field& f, std::string_view kind, const std::string& name,
                                    const std::vector<std::string>& defined) {
  const std::string suggestion = nearest_name(name, defined);
  if (!suggestion.empty())
    f.fail(fmt::format("unknown {} {}; did you mean {}?", kind, quote(name), quote(suggestion)));
  f.fail(fmt::format("unknown {} {}; defined: {}", kind, quote(name), join_names(defined, true)));
}

// ---------------------------------------------------------------------------------------------
// Documents and files

// toml++ 3.3 recurses once per level of table nesting, and dotted keys (a.b.c...) escape its
// TOML_MAX_NESTED_VALUES limit: a key of some ten thousand components overflows the stack. No
// input file needs more than a handful of levels, so the depth is bounded before parsing with a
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

void check_nesting(std::string_view text, const std::string& file_name, const DocumentRules& rules) {
  if (const auto line = line_nested_too_deeply(text, rules.max_depth)) {
    throw InputError(
        SourceLocation{file_name, static_cast<int>(std::min<std::int64_t>(line, INT_MAX)), 0}, "",
        fmt::format("keys or values nested more than {} levels deep ({})", rules.max_depth,
                    rules.depth_note));
  }
}

namespace {

// A string of the text left open: a "..." or '...' one at the end of its line, a multi-line
// """...""" or '''...''' one at the end of the text.
struct OpenString {
  std::size_t at;  // offset of its opening quote
  bool multi;
  char quote;
};

// The first string left open in the text (comments skipped, escapes followed), if any.
std::optional<OpenString> first_open_string(std::string_view text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
      continue;
    }
    if (c != '"' && c != '\'') continue;
    const std::string_view triple = c == '"' ? R"(""")" : "'''";
    const bool multi = text.substr(i, 3) == triple;
    const std::size_t start = i;
    bool closed = false;
    for (i += multi ? 3 : 1; i < text.size(); ++i) {
      const char d = text[i];
      if (d == '\n' && !multi) return OpenString{start, false, c};
      if (d == '\\' && c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '\n' && !multi) return OpenString{start, false, c};
        ++i;
      } else if (d == c && (!multi || text.substr(i, 3) == triple)) {
        if (multi) {
          i += 2;
          while (i + 1 < text.size() && text[i + 1] == c) ++i;  // quotes just before the closing
        }
        closed = true;
        break;
      }
    }
    if (!closed) return OpenString{start, multi, c};
  }
  return std::nullopt;
}

// toml++ reports an unterminated string at the end of its line, as "unescaped control
// characters" (the line break) or "encountered end-of-file": say what it is, where it starts.
std::optional<InputError> unterminated_string(std::string_view text, const Context& ctx,
                                              const toml::parse_error& e) {
  if (e.description().find("string") == std::string_view::npos) return std::nullopt;
  const auto open = first_open_string(text);
  if (!open) return std::nullopt;
  const std::size_t newline = text.rfind('\n', open->at);
  const std::size_t line_start = newline == std::string_view::npos ? 0 : newline + 1;
  const auto before = text.substr(0, open->at);
  const std::int64_t line = 1 + std::count(before.begin(), before.end(), '\n');
  // Not the string toml++ stopped at: another error.
  const auto error_line = static_cast<std::int64_t>(e.source().begin.line);
  if (open->multi ? line > error_line : line != error_line) return std::nullopt;
  int column = 1;  // in characters, as toml++ counts them
  for (std::size_t k = line_start; k < open->at; ++k)
    column += (static_cast<unsigned char>(text[k]) & 0xC0U) != 0x80U ? 1 : 0;
  std::string_view rest = text.substr(open->at);
  rest = rest.substr(0, std::min(rest.find('\n'), rest.size()));
  if (!rest.empty() && rest.back() == '\r') rest.remove_suffix(1);
  const std::string closing(open->multi ? 3 : 1, open->quote);
  std::string message = fmt::format(
      "TOML syntax error: unterminated string: the {}string that starts here, {}, has no closing "
      "{} before the end of {}",
      open->multi ? "multi-line " : "", shortened(rest, 40), closing,
      open->multi ? "the file" : "its line");
  if (!open->multi) {
    message += fmt::format(
        " (a string in {0}...{0} ends on the line it starts; write {0}{0}{0}...{0}{0}{0} for text "
        "over several lines)",
        open->quote);
    if (open->quote == '"' && rest.find("\\\"") != std::string_view::npos)
      message += "; \\\" inside a string is an escaped quote, not its end";
  }
  return InputError(SourceLocation{ctx.file, static_cast<int>(std::min<std::int64_t>(line, INT_MAX)), column},
                    "", message);
}

}  // namespace

toml::table parse_toml(std::string_view text, const Context& ctx) {
  try {
    return toml::parse(text, std::string_view(ctx.file));
  } catch (const toml::parse_error& e) {
    if (auto open = unterminated_string(text, ctx, e)) throw *open;
    throw InputError(ctx.at(e.source()), "", fmt::format("TOML syntax error: {}", e.description()));
  }
}

void fail_unreadable(const Context& ctx, const DocumentRules& rules, const std::exception& e) {
  throw InputError(SourceLocation{ctx.file, 0, 0}, "",
                   fmt::format("cannot read the {}: {}", rules.what, e.what()));
}

std::string read_text_file(const std::string& path, std::string_view what,
                           std::string_view expected, const SourceLocation& where,
                           const std::string& key) {
  namespace fs = std::filesystem;
  const std::string shown_path = shortened(path, 2 * kMaxQuotedBytes);  // paths get twice the bytes
  if (path.empty()) throw InputError(where, key, fmt::format("no {} name given", what));
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (!fs::exists(status)) {
    throw InputError(where, key,
                     fmt::format("cannot read {} '{}': {}", what, shown_path,
                                 error ? error.message() : "no such file"));
  }
  // Anything but a file or a pipe (a directory, /dev/zero) would fail or never end.
  if (!fs::is_regular_file(status) && !fs::is_fifo(status)) {
    throw InputError(where, key,
                     fmt::format("cannot read {} '{}': it is {}, expected {}", what, shown_path,
                                 fs::is_directory(status) ? "a directory" : "not a regular file",
                                 expected));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(where, key,
                     fmt::format("cannot open {} '{}': {}", what, shown_path,
                                 std::generic_category().message(errno)));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(where, key, fmt::format("error while reading {} '{}'", what, shown_path));
  return text.str();
}

}  // namespace toml_reader
}  // namespace stemdem
