// Tests of the binary archive (core/archive.hpp): one description writes and reads a struct,
// the encoding is the documented one, and impossible bytes are refused.
#include "core/archive.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace stemdem {
namespace {

enum class Colour : std::uint8_t { Red = 1, Green = 7 };

// A struct with a field of every kind an archive knows.
struct Sample {
  bool flag = false;
  std::int32_t small = 0;
  std::int64_t big = 0;
  std::uint8_t byte = 0;
  double value = 0.0;
  Colour colour = Colour::Red;
  std::string text;
  Vec2 v2 = Vec2::Zero();
  Vec3 v3 = Vec3::Zero();
  Quat q = Quat::Identity();
  std::vector<double> values;
  std::vector<std::vector<Vec3>> nested;
  int positive = 1;  // checked > 0 when read
};

template <class Ar>
void describe(Ar& ar, Sample& s) {
  ar(s.flag, s.small, s.big, s.byte, s.value, s.colour, s.text, s.v2, s.v3, s.q, s.values,
     s.nested, s.positive);
  ar.check(s.positive > 0, "positive is " + std::to_string(s.positive));
}

Sample filled() {
  Sample s;
  s.flag = true;
  s.small = -123456;
  s.big = std::numeric_limits<std::int64_t>::min() + 5;
  s.byte = 250;
  s.value = -0.0;
  s.colour = Colour::Green;
  s.text = std::string("a\0b", 3);
  s.v2 = Vec2(1.5, -2.5);
  s.v3 = Vec3(std::numeric_limits<double>::denorm_min(), 3.0, -4.0);
  s.q = Quat(0.5, -0.5, 0.5, 0.5);
  s.values = {1.0, std::numeric_limits<double>::infinity(), 1e-300};
  s.nested = {{Vec3(1, 2, 3)}, {}, {Vec3(4, 5, 6), Vec3(7, 8, 9)}};
  s.positive = 3;
  return s;
}

TEST(Archive, OneDescriptionWritesAndReadsEveryKindOfFieldBitForBit) {
  const Sample a = filled();
  const std::string bytes = to_bytes(a);
  const Sample b = from_bytes<Sample>(bytes);
  EXPECT_EQ(b.flag, a.flag);
  EXPECT_EQ(b.small, a.small);
  EXPECT_EQ(b.big, a.big);
  EXPECT_EQ(b.byte, a.byte);
  EXPECT_TRUE(std::signbit(b.value));
  EXPECT_EQ(b.colour, a.colour);
  EXPECT_EQ(b.text, a.text);
  EXPECT_EQ(b.v2, a.v2);
  EXPECT_EQ(b.v3, a.v3);
  EXPECT_EQ(b.q.coeffs(), a.q.coeffs());
  EXPECT_EQ(b.values, a.values);
  EXPECT_EQ(b.nested, a.nested);
  EXPECT_EQ(b.positive, a.positive);
  EXPECT_EQ(to_bytes(b), bytes);
}

TEST(Archive, TheEncodingIsLittleEndianWithCountsAndLengthsInFront) {
  struct Two {
    std::uint32_t word = 0x04030201u;
    std::vector<std::uint8_t> bytes{9, 8};
  };
  Two t;
  ByteWriter w;
  Saver ar(w);
  ar(t.word, t.bytes);
  EXPECT_EQ(w.bytes(), std::string("\x01\x02\x03\x04" "\x02\0\0\0\0\0\0\0" "\x09\x08", 14));
}

TEST(Archive, ImpossibleBytesAreRefused) {
  std::string bytes = to_bytes(filled());
  // The bool in front is 0 or 1.
  std::string bad_bool = bytes;
  bad_bool[0] = 2;
  EXPECT_THROW(from_bytes<Sample>(bad_bool), DecodeError);
  // Truncated anywhere.
  for (std::size_t n = 0; n < bytes.size(); n += 7)
    EXPECT_THROW(from_bytes<Sample>(bytes.substr(0, n)), DecodeError) << n;
  // Bytes left over.
  EXPECT_THROW(from_bytes<Sample>(bytes + "x"), DecodeError);
  // A count larger than the bytes left is refused before anything is allocated.
  ByteWriter w;
  w.count(std::uint64_t{1} << 60);
  EXPECT_THROW(from_bytes<std::vector<double>>(w.bytes()), DecodeError);
}

TEST(Archive, AFailedCheckOfADescriptionIsADecodeErrorWithItsMessage) {
  Sample s = filled();
  s.positive = -2;
  const std::string bytes = to_bytes(s);  // a Saver checks nothing
  try {
    from_bytes<Sample>(bytes);
    FAIL() << "a failed check was accepted";
  } catch (const DecodeError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("positive is -2"));
  }
}

TEST(Archive, Fnv1a64OfKnownStrings) {
  // The published FNV-1a 64 test values.
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ull);
}

}  // namespace
}  // namespace stemdem
