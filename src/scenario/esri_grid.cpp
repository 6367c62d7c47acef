// The ESRI ASCII grid reader of scenario/esri_grid.hpp. The header ends at the first line that
// does not start with a letter; from there every blank-separated token is a value, M x N of them
// in reading order (so that wrapped rows need nothing special).
#include "scenario/esri_grid.hpp"

#include "core/format.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "core/error.hpp"

namespace stemdem {

namespace {

// A blank-separated word of the text, with its 1-based line and column.
struct Token {
  std::string_view text;
  int line = 0;
  int column = 0;
};

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
bool is_letter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }

// The tokens of one line (its '\r' of a CRLF end is a blank like any other).
void tokens_of(std::string_view line, int number, std::vector<Token>& out) {
  out.clear();
  std::size_t k = 0;
  while (k < line.size()) {
    while (k < line.size() && is_blank(line[k])) ++k;
    const std::size_t start = k;
    while (k < line.size() && !is_blank(line[k])) ++k;
    if (k > start)
      out.push_back({line.substr(start, k - start), number, static_cast<int>(start) + 1});
  }
}

// The lines of the text, without their '\n' (a last '\n' ends the last line, it starts none).
std::vector<std::string_view> lines_of(std::string_view text) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) {
      out.push_back(text.substr(start));
      break;
    }
    out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// A finite decimal number making up the whole token (from_chars takes no '+': skipped here).
std::optional<double> number_of(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (error != std::errc() || end != s.data() + s.size() || !std::isfinite(value)) return {};
  return value;
}

std::optional<long long> whole_number_of(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  long long value = 0;
  const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (error != std::errc() || end != s.data() + s.size()) return {};
  return value;
}

enum Key { NCols, NRows, XllCorner, XllCenter, YllCorner, YllCenter, CellSize, NoData, kKeyCount };
constexpr std::array<const char*, kKeyCount> kKeyNames = {"ncols",     "nrows",       "xllcorner",
                                                          "xllcenter", "yllcorner",   "yllcenter",
                                                          "cellsize",  "NODATA_value"};
constexpr std::array<const char*, kKeyCount> kExpected = {
    "a whole number >= 2 (the number of columns)",
    "a whole number >= 2 (the number of rows)",
    "a number [m]",
    "a number [m]",
    "a number [m]",
    "a number [m]",
    "a number > 0 [m]",
    "a number (the value of missing heights)"};
constexpr const char* kAllKeys =
    "ncols, nrows, xllcorner or xllcenter, yllcorner or yllcenter, cellsize, NODATA_value";

std::optional<Key> key_of(std::string_view word) {
  for (int k = 0; k < kKeyCount; ++k) {
    const std::string_view name = kKeyNames[k];
    if (name.size() != word.size()) continue;
    bool same = true;
    for (std::size_t c = 0; c < name.size() && same; ++c) {
      const auto lower = [](char ch) { return ch >= 'A' && ch <= 'Z' ? char(ch - 'A' + 'a') : ch; };
      same = lower(name[c]) == lower(word[c]);
    }
    if (same) return static_cast<Key>(k);
  }
  return {};
}

struct HeaderValue {
  bool given = false;
  double value = 0.0;
  long long whole = 0;  // ncols, nrows
  int line = 0;
};

}  // namespace

HeightGrid parse_esri_grid(std::string_view text, const std::string& file_name) {
  const auto at = [&](int line, int column) { return SourceLocation{file_name, line, column}; };
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // a UTF-8 byte order mark
  const std::vector<std::string_view> lines = lines_of(text);
  const int line_count = static_cast<int>(lines.size());
  std::vector<Token> tokens;

  // --- The header --------------------------------------------------------------------------
  std::array<HeaderValue, kKeyCount> header{};
  int line = 0;  // 0-based index of the line being read
  for (; line < line_count; ++line) {
    tokens_of(lines[line], line + 1, tokens);
    if (tokens.empty()) continue;
    if (!is_letter(tokens[0].text[0])) break;  // the first value
    const Token& word = tokens[0];
    const std::optional<Key> key = key_of(word.text);
    if (!key) {
      throw InputError(
          at(word.line, word.column), shortened(word.text),
          fmt::format("unknown header key '{}': expected one of {}", shortened(word.text), kAllKeys));
    }
    const char* name = kKeyNames[*key];
    HeaderValue& slot = header[*key];
    if (slot.given) {
      throw InputError(at(word.line, word.column), name,
                       fmt::format("duplicate header key '{}' (first given on line {}): expected "
                                   "each header key once",
                                   word.text, slot.line));
    }
    // xllcorner and xllcenter (and the y pair) are two ways to say one thing.
    if (*key >= XllCorner && *key <= YllCenter) {
      const Key other = static_cast<Key>((*key - XllCorner) % 2 == 0 ? *key + 1 : *key - 1);
      if (header[other].given) {
        throw InputError(at(word.line, word.column), name,
                         fmt::format("both '{}' (line {}) and '{}' given: expected one of them",
                                     kKeyNames[other], header[other].line, name));
      }
    }
    if (tokens.size() < 2) {
      throw InputError(
          at(word.line, word.column), name,
          fmt::format("header key '{}' has no value: expected {}", word.text, kExpected[*key]));
    }
    if (tokens.size() > 2) {
      throw InputError(at(tokens[2].line, tokens[2].column), name,
                       fmt::format("'{}' after the value of '{}': expected one value on a header "
                                   "line",
                                   shortened(tokens[2].text), word.text));
    }
    const Token& value = tokens[1];
    const auto bad_value = [&](const char* expected) {
      return InputError(at(value.line, value.column), name,
                        fmt::format("'{}' = '{}': expected {}", word.text, shortened(value.text),
                                    expected));
    };
    if (*key == NCols || *key == NRows) {
      const std::optional<long long> whole = whole_number_of(value.text);
      if (!whole || *whole < 2) throw bad_value(kExpected[*key]);
      // Triangles are numbered by a 32-bit int: 2 (ncols - 1)(nrows - 1) < 2^31.
      if (*whole > (1LL << 30))
        throw bad_value("at most 2^30 (the triangles are counted by a 32-bit int)");
      slot.whole = *whole;
      slot.value = static_cast<double>(*whole);
    } else {
      const std::optional<double> number = number_of(value.text);
      if (!number || (*key == CellSize && !(*number > 0.0))) throw bad_value(kExpected[*key]);
      slot.value = *number;
    }
    slot.given = true;
    slot.line = word.line;
  }

  // The missing keys are reported where the values start (or where the file ends).
  const int data_line = line < line_count ? line + 1 : std::max(1, line_count);
  const auto require = [&](Key key, std::optional<Key> alternative) {
    if (header[key].given || (alternative && header[*alternative].given)) return;
    const std::string what =
        alternative ? fmt::format("'{}' or '{}'", kKeyNames[key], kKeyNames[*alternative])
                    : fmt::format("'{}'", kKeyNames[key]);
    throw InputError(at(data_line, 0), kKeyNames[key],
                     fmt::format("missing header key {} before the values: expected the header "
                                 "keys ncols, nrows, xllcorner or xllcenter, yllcorner or "
                                 "yllcenter, cellsize (and optionally NODATA_value)",
                                 what));
  };
  require(NCols, {});
  require(NRows, {});
  require(XllCorner, XllCenter);
  require(YllCorner, YllCenter);
  require(CellSize, {});
  if (2 * (header[NCols].whole - 1) * (header[NRows].whole - 1) > 0x7fffffffLL) {
    const int later = std::max(header[NCols].line, header[NRows].line);
    throw InputError(at(later, 0), header[NCols].line > header[NRows].line ? "ncols" : "nrows",
                     fmt::format("ncols x nrows = {} x {} is too large: expected at most 2^31 - 1 "
                                 "triangles, 2 (ncols - 1)(nrows - 1)",
                                 header[NCols].whole, header[NRows].whole));
  }

  HeightGrid grid;
  grid.columns = static_cast<int>(header[NCols].whole);
  grid.rows = static_cast<int>(header[NRows].whole);
  grid.spacing = header[CellSize].value;
  grid.x0 = header[XllCenter].given ? header[XllCenter].value
                                    : header[XllCorner].value + 0.5 * grid.spacing;
  grid.y0 = header[YllCenter].given ? header[YllCenter].value
                                    : header[YllCorner].value + 0.5 * grid.spacing;
  const std::size_t expected = static_cast<std::size_t>(grid.columns) * grid.rows;
  const bool has_nodata = header[NoData].given;
  const double nodata = header[NoData].value;

  // --- The values, in reading order: from the north-west corner, row by row ------------------
  std::vector<double> values;
  values.reserve(std::min(expected, text.size() / 2 + 1));  // no more than the text can hold
  std::size_t found = 0;
  int last_line = data_line;  // of the last value read
  std::optional<Token> first_extra;
  for (; line < line_count; ++line) {
    tokens_of(lines[line], line + 1, tokens);
    for (const Token& t : tokens) {
      ++found;
      if (found > expected) {
        if (!first_extra) first_extra = t;
        continue;
      }
      const std::optional<double> z = number_of(t.text);
      if (!z) {
        const std::size_t k = values.size();
        throw InputError(at(t.line, t.column), "",
                         fmt::format("value '{}' (row {} from the top, column {}) is not a number: "
                                     "expected a height [m]{}",
                                     shortened(t.text), k / grid.columns + 1, k % grid.columns + 1,
                                     has_nodata ? " or the NODATA_value" : ""));
      }
      values.push_back(has_nodata && *z == nodata ? std::numeric_limits<double>::quiet_NaN() : *z);
      last_line = t.line;
    }
  }
  if (found < expected) {
    throw InputError(at(last_line, 0), "",
                     fmt::format("found {} values, expected nrows x ncols = {} x {} = {}: the "
                                 "values end on line {}",
                                 found, grid.rows, grid.columns, expected, last_line));
  }
  if (first_extra) {
    throw InputError(at(first_extra->line, first_extra->column), "",
                     fmt::format("found {} values, expected nrows x ncols = {} x {} = {}: the "
                                 "extra ones start here, with '{}'",
                                 found, grid.rows, grid.columns, expected,
                                 shortened(first_extra->text)));
  }
  // The r-th row from the top is row j = rows - 1 - r from the south.
  grid.height.resize(expected);
  for (int r = 0; r < grid.rows; ++r)
    std::copy_n(
        values.begin() + static_cast<std::ptrdiff_t>(r) * grid.columns, grid.columns,
        grid.height.begin() + static_cast<std::ptrdiff_t>(grid.rows - 1 - r) * grid.columns);
  return grid;
}

HeightGrid read_esri_grid(const std::string& path) {
  const SourceLocation where{path, 0, 0};
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                             &std::fclose);
  if (!file) {
    throw InputError(where, "",
                     fmt::format("cannot open the ESRI grid '{}': {}", shortened(path, 2 * kMaxQuotedBytes), std::strerror(errno)));
  }
  // A character device (/dev/zero) would never end.
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!ec && !std::filesystem::is_regular_file(status) && !std::filesystem::is_fifo(status) &&
      !std::filesystem::is_directory(status)) {
    throw InputError(where, "",
                     fmt::format("cannot read the ESRI grid '{}': not a regular file",
                                 shortened(path, 2 * kMaxQuotedBytes)));
  }
  std::string text;
  std::array<char, 1 << 16> buffer;
  std::size_t n = 0;
  errno = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), file.get())) > 0)
    text.append(buffer.data(), n);
  if (std::ferror(file.get())) {
    // A directory opens, then fails here (EISDIR).
    throw InputError(where, "",
                     fmt::format("cannot read the ESRI grid '{}': {}", shortened(path, 2 * kMaxQuotedBytes),
                                 errno != 0 ? std::strerror(errno) : "read error"));
  }
  return parse_esri_grid(text, path);
}

}  // namespace stemdem
