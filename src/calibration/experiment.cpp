#include "calibration/experiment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "scenario/toml_reader.hpp"

namespace stemdem {
namespace {

using namespace toml_reader;  // the checked reading layer shared with the scenario parser

// ---------------------------------------------------------------------------------------------
// CSV columns and their units

// A unit of a column: a value v [unit] is v * 10^exponent in SI.
struct Unit {
  std::string_view name;
  int exponent;
  bool listed;  // shown in messages (the Greek mu spelling of micro is accepted, not listed)
};

struct ColumnKind {
  std::string_view name;
  std::string_view si;       // the SI unit, for messages
  std::string_view example;  // a header cell, for messages
  std::vector<Unit> units;
};

// "µ" is U+00B5 MICRO SIGN, "μ" U+03BC GREEK SMALL LETTER MU: they look the same.
const std::vector<ColumnKind>& column_kinds() {
  static const std::vector<ColumnKind> kinds = {
      {"time",
       "s",
       "time [ms]",
       {{"s", 0, true},
        {"ms", -3, true},
        {"us", -6, true},
        {"\u00B5s", -6, true},
        {"\u03BCs", -6, false}}},
      {"displacement",
       "m",
       "displacement [mm]",
       {{"m", 0, true},
        {"cm", -2, true},
        {"mm", -3, true},
        {"um", -6, true},
        {"\u00B5m", -6, true},
        {"\u03BCm", -6, false}}},
      {"force", "N", "force [kN]", {{"N", 0, true}, {"kN", 3, true}, {"MN", 6, true}}},
  };
  return kinds;
}

// Column names are read without regard to (ASCII) case: "Force [kN]" and "FORCE [kN]" are what
// spreadsheets and test machines write. Units keep their case (mN is not MN).
bool same_ignoring_case(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

const ColumnKind* find_column_kind(std::string_view name) {
  for (const auto& c : column_kinds()) {
    if (same_ignoring_case(c.name, name)) return &c;
  }
  return nullptr;
}

std::optional<int> unit_exponent(std::string_view column, std::string_view unit) {
  const ColumnKind* c = find_column_kind(column);
  if (c == nullptr) return std::nullopt;
  for (const auto& u : c->units) {
    if (u.name == unit) return u.exponent;
  }
  return std::nullopt;
}

std::string listed_units(const ColumnKind& c) {
  std::string out;
  for (const auto& u : c.units) {
    if (!u.listed) continue;
    if (!out.empty()) out += ", ";
    out += u.name;
  }
  return out;
}

// Exact powers of ten (every one up to 1e22 is a double).
double power_of_ten(int exponent) {
  double p = 1.0;
  for (int i = 0; i < std::abs(exponent); ++i) p *= 10.0;
  return exponent < 0 ? 1.0 / p : p;
}

// ---------------------------------------------------------------------------------------------
// CSV text

constexpr bool is_blank(char c) { return c == ' ' || c == '\t'; }

struct Cell {
  std::string_view text;  // without the blanks around it
  int column;             // 1-based byte column of its first character (of the cell if empty)
};

struct Line {
  std::string_view text;
  int number;  // 1-based
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<Cell> split_cells(std::string_view line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    const std::string_view raw = line.substr(start, end - start);
    std::size_t lead = 0;
    while (lead < raw.size() && is_blank(raw[lead])) ++lead;
    const std::size_t offset = start + (lead < raw.size() ? lead : 0);
    cells.push_back({trim(raw), static_cast<int>(std::min<std::size_t>(offset + 1, INT_MAX))});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

// The lines that hold something: not blank, not a comment (first non-blank character '#').
// Line numbers count every line. total_lines: how many lines the text has.
std::vector<Line> content_lines(std::string_view text, int& total_lines) {
  std::vector<Line> lines;
  total_lines = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t newline = text.find('\n', start);
    const std::size_t end = newline == std::string_view::npos ? text.size() : newline;
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (total_lines < INT_MAX) ++total_lines;
    const std::string_view content = trim(line);
    if (!content.empty() && content.front() != '#') lines.push_back({line, total_lines});
    if (newline == std::string_view::npos) break;
    start = newline + 1;
  }
  return lines;
}

// The key of a cell in messages: its header, escaped and shortened like any quoted value.
std::string cell_key(std::string_view header) {
  const std::string q = quote(header);
  return q.substr(1, q.size() - 2);
}

// A header cell: `name [unit]`.
struct Column {
  const ColumnKind* kind;
  std::string unit;
  std::string header;  // as written
  int exponent;
  std::size_t cell;  // 1-based position in the header
};

class CsvReader {
 public:
  CsvReader(std::string_view text, std::string file, ExperimentKind kind)
      : text_(text), file_(std::move(file)), kind_(kind) {}

  MeasuredCurve read() {
    std::string_view text = text_;
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // a UTF-8 byte order mark
    int total_lines = 0;
    const std::vector<Line> lines = content_lines(text, total_lines);
    if (lines.empty()) {
      const bool empty = text.find_first_not_of(" \t\r\n") == std::string_view::npos;
      fail(empty ? 0 : total_lines, 0, "",
           fmt::format("{}, expected a header line such as \"{}\" and at least 2 rows of numbers",
                       empty ? "empty file" : "got only comments and blank lines",
                       example_header()));
    }
    read_header(lines.front());
    MeasuredCurve curve;
    curve.file = file_;
    for (std::size_t i = 1; i < lines.size(); ++i) read_row(lines[i], curve);
    const std::size_t rows = lines.size() - 1;
    if (rows < 2) {
      const Line& last = lines.back();
      fail(last.number, 0, "",
           rows == 0 ? std::string("got a header but no data rows, expected at least 2 rows of "
                                   "numbers below the header")
                     : fmt::format("got 1 data row (line {}), expected at least 2 rows of numbers",
                                   last.number));
    }
    return curve;
  }

 private:
  std::string_view example_header() const {
    return kind_ == ExperimentKind::Impact ? "time [ms], force [kN]"
                                           : "displacement [mm], force [kN]";
  }

  [[noreturn]] void fail(int line, int column, const std::string& key,
                         const std::string& message) const {
    throw InputError(SourceLocation{file_, line, column}, key, message);
  }

  void read_header(const Line& line) {
    header_line_ = line.number;
    const std::vector<Cell> cells = split_cells(line.text);
    // A file written with another separator is one cell: say so rather than "no unit".
    const bool other_separator =
        cells.size() == 1 && (line.text.find(';') != std::string_view::npos ||
                              line.text.find('\t') != std::string_view::npos);
    const std::string separator_hint =
        other_separator ? " (cells are separated by commas, not by semicolons or tabs)" : "";
    std::vector<std::string> names;
    for (const auto& c : column_kinds()) names.emplace_back(c.name);
    // A file without a header starts with numbers.
    if (double ignored = 0.0; !cells.front().text.empty()) {
      const std::string_view first = cells.front().text;
      const auto parsed = std::from_chars(first.data(), first.data() + first.size(), ignored);
      if (parsed.ec == std::errc() && parsed.ptr == first.data() + first.size()) {
        fail(line.number, cells.front().column, "",
             fmt::format("got the number {} where the header should be, expected a header line "
                         "first, naming the columns with their units, such as \"{}\"",
                         shortened(first), example_header()));
      }
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const Cell& cell = cells[i];
      const std::string key = cell_key(cell.text);
      auto fail_cell = [&](const std::string& message) {
        fail(line.number, cell.column, key, message + separator_hint);
      };
      if (cell.text.empty()) {
        fail_cell(fmt::format(
            "got an empty header cell (cell {}), expected a column header \"name [unit]\" such "
            "as \"force [kN]\"",
            i + 1));
      }
      const std::size_t open = cell.text.find('[');
      const std::string_view name = trim(cell.text.substr(0, open));
      const ColumnKind* kind = find_column_kind(name);
      const std::string example = kind != nullptr ? std::string(kind->example) : "force [kN]";
      if (open == std::string_view::npos) {
        fail_cell(fmt::format(
            "got {} without a unit, expected a column header \"name [unit]\" such as \"{}\"",
            quote(cell.text), example));
      }
      const std::size_t close = cell.text.find(']', open);
      if (close != cell.text.size() - 1 ||
          cell.text.find('[', open + 1) != std::string_view::npos) {
        fail_cell(fmt::format(
            "got {}, expected a column header \"name [unit]\" (a name, then its unit in brackets, "
            "nothing after) such as \"{}\"",
            quote(cell.text), example));
      }
      if (kind == nullptr) {
        const std::string suggestion = nearest_name(name, names);
        if (name.empty())
          fail_cell(
              fmt::format("got {} without a column name, expected a column header \"name "
                          "[unit]\" such as \"force [kN]\"",
                          quote(cell.text)));
        fail_cell(suggestion.empty() ? fmt::format("unknown column {}; the columns are {}",
                                                   quote(name), join_names(names, true))
                                     : fmt::format("unknown column {}; did you mean {}?",
                                                   quote(name), quote(suggestion)));
      }
      const std::string_view unit = trim(cell.text.substr(open + 1, close - open - 1));
      for (const auto& earlier : columns_) {
        if (earlier.kind == kind) {
          fail_cell(fmt::format(
              "got a second {} column (the first is {}, cell {}), expected each column once",
              quote(name), quote(earlier.header), earlier.cell));
        }
      }
      const auto exponent = unit_exponent(name, unit);
      if (!exponent) {
        fail_cell(fmt::format(
            "{} for column {}, expected one of {}",
            unit.empty() ? std::string("got no unit") : fmt::format("unknown unit {}", quote(unit)),
            quote(name), listed_units(*kind)));
      }
      columns_.push_back({kind, std::string(unit), std::string(cell.text), *exponent, i + 1});
    }
    // The columns this kind of experiment needs.
    const bool impact = kind_ == ExperimentKind::Impact;
    const std::vector<std::string_view> required = {impact ? "time" : "displacement", "force"};
    for (const std::string_view name : required) {
      const bool present = std::any_of(columns_.begin(), columns_.end(),
                                       [&](const Column& c) { return c.kind->name == name; });
      if (present) continue;
      std::vector<std::string> have;
      for (const auto& c : columns_) have.push_back(c.header);
      fail(line.number, 0, std::string(name),
           fmt::format("missing required column {} for {} \"{}\" experiment (which needs {} and "
                       "force), expected a header cell such as \"{}\"; the header has {}{}",
                       quote(name), impact ? "an" : "a", kind_name(kind_), required.front(),
                       find_column_kind(name)->example, join_names(have, true), separator_hint));
    }
  }

  void read_row(const Line& line, MeasuredCurve& curve) {
    const std::vector<Cell> cells = split_cells(line.text);
    if (cells.size() != columns_.size()) {
      std::vector<std::string> headers;
      for (const auto& c : columns_) headers.push_back(c.header);
      fail(line.number, 0, "",
           fmt::format("got {} cell{}, expected {} (one for each column of the header at line {}: "
                       "{}){}",
                       cells.size(), cells.size() == 1 ? "" : "s", columns_.size(), header_line_,
                       join_names(headers, true),
                       cells.size() > columns_.size()
                           ? "; if that is a decimal comma, write 1.5, not 1,5"
                           : ""));
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const Column& column = columns_[i];
      const Cell& cell = cells[i];
      const double value = read_value(line, cell, column);
      std::vector<double>* out = nullptr;
      if (column.kind->name == "time") {
        if (!curve.time.empty() && value <= curve.time.back()) {
          fail(line.number, cell.column, cell_key(column.header),
               fmt::format("got {} {} after {} {} at line {}, expected strictly increasing times",
                           shortened(cell.text), column.unit, shortened(previous_time_), column.unit,
                           previous_time_line_));
        }
        previous_time_ = std::string(cell.text);
        previous_time_line_ = line.number;
        out = &curve.time;
      } else if (column.kind->name == "displacement") {
        out = &curve.displacement;
      } else {
        out = &curve.force;
      }
      out->push_back(value);
    }
  }

  // The cell as a number in SI units.
  double read_value(const Line& line, const Cell& cell, const Column& column) const {
    const std::string key = cell_key(column.header);
    const std::string unit = unit_suffix(column.unit);
    auto fail_cell = [&](const std::string& message) {
      fail(line.number, cell.column, key, message);
    };
    if (cell.text.empty()) fail_cell(fmt::format("got an empty cell, expected a number{}", unit));
    // from_chars takes no leading '+'; a number may have one.
    std::string_view number = cell.text;
    if (number.size() > 1 && number.front() == '+' && number[1] != '-' && number[1] != '+')
      number.remove_prefix(1);
    double raw = 0.0;
    const auto [end, error] = std::from_chars(number.data(), number.data() + number.size(), raw);
    if (end != number.data() + number.size() || error == std::errc::invalid_argument)
      fail_cell(fmt::format("got {}, expected a number{}", quote(cell.text), unit));
    if (error == std::errc::result_out_of_range) {
      fail_cell(
          fmt::format("got {}, expected a number{} within the range of a double",
                      shortened(cell.text), unit));
    }
    if (!std::isfinite(raw)) {
      fail_cell(fmt::format("got {}, expected a finite number{} (nan and inf are not allowed)",
                            shortened(cell.text), unit));
    }
    if (column.exponent == 0) return raw;
    // Shift the decimal exponent in the text rather than multiply by 0.001 (not a double): the
    // result is then the double nearest to the value, 12.5 [mm] exactly 0.0125 [m].
    std::string_view mantissa = number;
    long long exponent = 0;
    bool exponent_read = true;
    if (const std::size_t e = number.find_first_of("eE"); e != std::string_view::npos) {
      mantissa = number.substr(0, e);
      std::string_view digits = number.substr(e + 1);
      if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
      const auto parsed = std::from_chars(digits.data(), digits.data() + digits.size(), exponent);
      exponent_read = parsed.ec == std::errc() && parsed.ptr == digits.data() + digits.size() &&
                      std::abs(exponent) < 100000;
    }
    double si = 0.0;
    if (exponent_read) {
      const std::string shifted =
          fmt::format("{}e{}", mantissa, exponent + static_cast<long long>(column.exponent));
      const auto parsed = std::from_chars(shifted.data(), shifted.data() + shifted.size(), si);
      if (parsed.ec != std::errc() || parsed.ptr != shifted.data() + shifted.size()) {
        fail_cell(
            fmt::format("got {}, expected a number{} whose value in {} is within the range "
                        "of a double",
                        shortened(cell.text), unit, column.kind->si));
      }
    } else {
      si = raw * power_of_ten(column.exponent);  // a zero with a huge exponent: 0e99999999
    }
    if (!std::isfinite(si)) {
      fail_cell(fmt::format("got {}, expected a number{} whose value in {} is finite",
                            shortened(cell.text), unit, column.kind->si));
    }
    return si;
  }

  std::string_view text_;
  std::string file_;
  ExperimentKind kind_;
  std::vector<Column> columns_;
  int header_line_ = 0;
  std::string previous_time_;  // as written
  int previous_time_line_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Experiment file

Table require_section(const Table& root, std::string_view name, std::string_view what) {
  const auto f = root.get(name);
  if (!f) root.fail_missing(name, fmt::format("missing required section [{}] ({})", name, what));
  return read_table(*f, fmt::format("a table [{}]", name));
}

void read_experiment_section(const Table& t, ExperimentSpec& e) {
  t.allow_only({"name", "kind", "weight", "species", "moisture_content", "notes"});
  if (const auto f = t.get("name")) e.name = read_name(*f, "experiment name");
  e.kind = read_named(t.require("kind", {},
                                fmt::format("one of {}", join_names(names_of(kExperimentKindNames), true))),
                      kExperimentKindNames);
  e.weight = t.number_or("weight", e.weight, kPositive);
  e.species = t.string_or("species", "");
  e.moisture_content = t.opt_number("moisture_content", kNonNegative);
  e.notes = t.string_or("notes", "");
}

void read_stem_section(const Table& t, ExperimentSpec& e) {
  t.allow_only({"length", "diameter", "base_diameter", "top_diameter", "density"});
  e.length = t.number("length", kPositive, "m");
  // diameter, or base_diameter + top_diameter
  const Diameters diameters = read_diameters(t);
  e.diameter = diameters.diameter;
  e.base_diameter = diameters.base_diameter;
  e.top_diameter = diameters.top_diameter;
  e.density = t.number_or("density", e.density, kPositive, "kg/m^3");
}

void read_setup_section(const Table& t, ExperimentSpec& e) {
  t.allow_only({"span", "support_radius", "load_position", "nose_radius", "rate", "impactor_mass",
                "impactor_shape", "impactor_radius", "impactor_length", "drop_height",
                "impact_velocity"});
  const bool impact = e.kind == ExperimentKind::Impact;
  const std::string_view kind = kind_name(e.kind);
  const std::string for_kind =
      fmt::format("for {} \"{}\" experiment (experiment.kind)", impact ? "an" : "a", kind);
  std::vector<ForbiddenKey> forbidden;
  if (impact) {
    for (const std::string_view key : {"nose_radius", "rate"}) {
      forbidden.push_back(
          {key, fmt::format("{}: '{}' is only for \"quasi_static\" experiments", for_kind, key)});
    }
  } else {
    for (const std::string_view key : {"impactor_mass", "impactor_shape", "impactor_radius",
                                       "impactor_length", "drop_height", "impact_velocity"}) {
      forbidden.push_back(
          {key, fmt::format("{}: '{}' is only for \"impact\" experiments", for_kind, key)});
    }
  }
  reject_forbidden(t, forbidden);

  e.span = t.number("span", kPositive, "m");
  if (e.span >= e.length) {
    t.get("span")->fail(fmt::format(
        "got {}, expected a span shorter than the stem: span = {} must be < stem.length = {} [m] "
        "(both supports must be under the stem)",
        format_number(e.span), format_number(e.span), format_number(e.length)));
  }
  e.support_radius = t.number("support_radius", kPositive, "m");
  e.load_position = t.number_or("load_position", e.load_position, kOpenUnit);

  auto require_for_kind = [&](std::string_view key, std::string_view unit, std::string_view what,
                              const Range& range) {
    return read_number(
        t.require(key, unit,
                  fmt::format("{} ({}) for {} \"{}\" experiment", expected_number(range, {}), what,
                              impact ? "an" : "a", kind)),
        range, unit);
  };
  if (!impact) {
    e.nose_radius =
        require_for_kind("nose_radius", "m", "the radius of the loading nose", kPositive);
    e.rate = require_for_kind("rate", "m/s", "the speed of the nose", kPositive);
    return;
  }
  e.impactor_mass = require_for_kind("impactor_mass", "kg", "the falling mass", kPositive);
  if (const auto f = t.get("impactor_shape")) e.impactor_shape = read_named(*f, kImpactorShapeNames);
  e.impactor_radius = require_for_kind("impactor_radius", "m", "the radius of its nose", kPositive);
  if (e.impactor_shape == ImpactorShape::Cylinder) {
    e.impactor_length = t.number_or("impactor_length", 3.0 * e.mean_diameter(), kPositive, "m");
  } else {
    reject_forbidden(t, {{"impactor_length",
                          "for a \"sphere\" impactor: 'impactor_length' is only for a "
                          "\"cylinder\" (a sphere's size is its impactor_radius)"}});
  }
  exactly_one(t, "drop_height", "impact_velocity",
              "give the drop height [m] or the impactor's velocity at first contact [m/s]");
  e.drop_height = t.opt_number("drop_height", kNonNegative, "m");
  e.impact_velocity = t.opt_number("impact_velocity", kPositive, "m/s");
}

// The CSV file named by data.file: relative paths are relative to the experiment file's folder.
std::string data_path(const std::string& experiment_file, const std::string& csv) {
  namespace fs = std::filesystem;
  const fs::path path(csv);
  if (path.is_absolute()) return csv;
  return (fs::path(experiment_file).parent_path() / path).string();
}

void read_data_section(const Table& t, ExperimentSpec& e) {
  t.allow_only({"file", "failure_time"});
  if (const auto f = t.get("failure_time"); f && e.kind != ExperimentKind::Impact)
    f->fail("a quasi-static failure is found in the curve (the first fall through half the peak "
            "force after the peak while the displacement does not decrease): 'failure_time' is "
            "only for impact experiments");
  e.failure_time = t.opt_number("failure_time", kNonNegative, "s");
  const Field f = t.require(
      "file", {}, "the path of the CSV file of the measured curve (relative to this file)");
  const std::string path = data_path(e.file, read_name(f, "path of the CSV file"));
  const std::string text = read_text_file(path, "CSV file", "a CSV file", f.where(), f.path);
  e.curve = parse_curve_csv(text, path, e.kind);
  if (e.failure_time && *e.failure_time > e.curve.time.back())
    t.get("failure_time")->fail(fmt::format(
        "got {} s, expected a time within the measured curve (it ends at {} s)", *e.failure_time,
        e.curve.time.back()));
}

ExperimentSpec read_experiment(const Table& root, const std::string& file_name) {
  root.allow_only({"experiment", "stem", "setup", "data"});
  ExperimentSpec e;
  e.file = file_name;
  e.where = SourceLocation{file_name, 0, 0};
  e.name = std::filesystem::path(file_name).stem().string();
  if (e.name.empty()) e.name = "experiment";
  read_experiment_section(require_section(root, "experiment", "with at least 'kind'"), e);
  read_stem_section(require_section(root, "stem", "with 'length' and 'diameter'"), e);
  read_setup_section(
      require_section(root, "setup",
                      e.kind == ExperimentKind::Impact
                          ? "with 'span', 'support_radius', 'impactor_mass', 'impactor_radius' "
                            "and 'drop_height' or 'impact_velocity'"
                          : "with 'span', 'support_radius', 'nose_radius' and 'rate'"),
      e);
  read_data_section(require_section(root, "data", "with 'file', the CSV of the measured curve"), e);
  return e;
}

}  // namespace

std::string_view kind_name(ExperimentKind kind) { return name_of(kExperimentKindNames, kind); }

ExperimentSpec parse_experiment_file(const std::string& path) {
  return parse_experiment(toml_reader::read_text_file(path, "experiment file", "a TOML file",
                                                      SourceLocation{path, 0, 0}),
                          path);
}

ExperimentSpec parse_experiment(const std::string& toml_text, const std::string& file_name) {
  const toml_reader::Context ctx{file_name};
  const toml_reader::DocumentRules rules{
      .max_depth = 64, .depth_note = "an experiment file needs at most 2", .what = "experiment"};
  return toml_reader::read_document(toml_text, ctx, rules, [&](const toml_reader::Table& root) {
    return read_experiment(root, file_name);
  });
}

MeasuredCurve read_curve_csv(const std::string& path, ExperimentKind kind) {
  return parse_curve_csv(
      toml_reader::read_text_file(path, "CSV file", "a CSV file", SourceLocation{path, 0, 0}), path,
      kind);
}

MeasuredCurve parse_curve_csv(const std::string& text, const std::string& file_name,
                              ExperimentKind kind) {
  return CsvReader(text, file_name, kind).read();
}

std::optional<double> si_factor(const std::string& column, const std::string& unit) {
  const auto exponent = unit_exponent(column, unit);
  if (!exponent) return std::nullopt;
  return power_of_ten(*exponent);
}

}  // namespace stemdem
