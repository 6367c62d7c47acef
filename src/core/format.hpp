#pragma once
// Numbers as text, the same everywhere a user reads one: in CSV and JSON files and in the
// messages about input files; and the user's own text as messages quote it.
#include <fmt/format.h>

#include <cstddef>
#include <string>
#include <string_view>

namespace stemdem {

// The shortest text that reads back to the same double (fmt's "{}": 0.1, 1e-06, 12000).
inline std::string format_number(double v) { return fmt::format("{}", v); }

// The most bytes of a user's text (a key, a CSV cell, a word of a file) that a message quotes: a
// damaged file can hold a "key" or a cell of megabytes.
inline constexpr std::size_t kMaxQuotedBytes = 100;

// text, or its first max_bytes followed by "..." when it is longer; cut before the first byte of
// a character, so that the message stays valid UTF-8.
inline std::string shortened(std::string_view text, std::size_t max_bytes = kMaxQuotedBytes) {
  if (text.size() <= max_bytes) return std::string(text);
  std::size_t cut = max_bytes;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0U) == 0x80U) --cut;
  return std::string(text.substr(0, cut)) + "...";
}

}  // namespace stemdem
