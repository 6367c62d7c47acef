#include "core/error.hpp"

#include <fmt/format.h>

#include "core/format.hpp"

namespace stemdem {

std::string format_location(const SourceLocation& where) {
  // A path gets twice the bytes of other quoted text: users may well have long ones.
  std::string out = where.file.empty() ? std::string("<input>") : shortened(where.file, 2 * kMaxQuotedBytes);
  if (where.line > 0) out += fmt::format(":{}", where.line);
  if (where.line > 0 && where.column > 0) out += fmt::format(":{}", where.column);
  return out;
}

static std::string compose(const SourceLocation& where, const std::string& key,
                           const std::string& message) {
  if (key.empty()) return fmt::format("{}: {}", format_location(where), message);
  // The key of a damaged file can be huge (its components are shortened, not their number).
  return fmt::format("{}: key '{}': {}", format_location(where), shortened(key), message);
}

InputError::InputError(SourceLocation where, std::string key, const std::string& message)
    : std::runtime_error(compose(where, key, message)), where_(std::move(where)), key_(std::move(key)) {}

}  // namespace stemdem
