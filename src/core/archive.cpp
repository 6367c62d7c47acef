#include "core/archive.hpp"

#include <fmt/format.h>

#include <cstring>

namespace stemdem {

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 1099511628211ull;
  }
  return h;
}

void ByteWriter::u32(std::uint32_t v) {
  for (int k = 0; k < 4; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
}

void ByteWriter::u64(std::uint64_t v) {
  for (int k = 0; k < 8; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
}

void ByteWriter::f64(double v) {
  std::uint64_t bits = 0;
  static_assert(sizeof bits == sizeof v);
  std::memcpy(&bits, &v, sizeof v);
  u64(bits);
}

void ByteWriter::str(std::string_view v) {
  u32(static_cast<std::uint32_t>(v.size()));
  out_.append(v);
}

std::string_view ByteReader::take(std::size_t n) {
  if (n > remaining())
    throw DecodeError(
        fmt::format("the data ends at byte {} where {} more were expected", in_.size(), n));
  const std::string_view out = in_.substr(pos_, n);
  pos_ += n;
  return out;
}

std::uint8_t ByteReader::u8() { return static_cast<std::uint8_t>(take(1)[0]); }

std::uint32_t ByteReader::u32() {
  const std::string_view b = take(4);
  std::uint32_t v = 0;
  for (int k = 0; k < 4; ++k) v |= std::uint32_t{static_cast<std::uint8_t>(b[static_cast<std::size_t>(k)])} << (8 * k);
  return v;
}

std::uint64_t ByteReader::u64() {
  const std::string_view b = take(8);
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= std::uint64_t{static_cast<std::uint8_t>(b[static_cast<std::size_t>(k)])} << (8 * k);
  return v;
}

double ByteReader::f64() {
  const std::uint64_t bits = u64();
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

bool ByteReader::boolean() {
  const std::size_t at = pos_;
  const std::uint8_t v = u8();
  if (v > 1) throw DecodeError(fmt::format("byte {} should be a bool (0 or 1), is {}", at, v));
  return v == 1;
}

std::string ByteReader::str() {
  const std::uint32_t n = u32();
  return std::string(take(n));
}

std::size_t ByteReader::count(std::size_t min_bytes) {
  const std::size_t at = pos_;
  const std::uint64_t n = u64();
  if (min_bytes > 0 && n > remaining() / min_bytes)
    throw DecodeError(
        fmt::format("byte {}: an array of {} elements does not fit in the {} bytes left", at, n,
                    remaining()));
  return static_cast<std::size_t>(n);
}

}  // namespace stemdem
