#pragma once
// Binary serialization with one description per struct (checkpoints, run snapshots).
//
// A struct is described once, by a function found by argument-dependent lookup:
//   template <class Archive> void describe(Archive& ar, BendingState& v) {
//     ar(v.moment, v.envelope, v.plastic_work, v.yielded, v.broken);
//   }
// and the same description writes (Saver) and reads (Loader) it, so the two can never disagree.
// Encoding: every integer little-endian, doubles as their IEEE-754 bits, bools one byte (0/1),
// strings u32 length + bytes, arrays u64 count + elements, Eigen vectors and quaternions their
// coefficients in storage order. A Loader throws DecodeError when the bytes run out or a value
// is impossible (a bool other than 0/1, a count larger than the bytes left, a failed check).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/types.hpp"

namespace stemdem {

// FNV-1a 64-bit hash.
std::uint64_t fnv1a64(std::string_view bytes);

class DecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Appends little-endian binary values to a byte string.
class ByteWriter {
 public:
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v);
  void u64(std::uint64_t v);
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v);  // bit-exact (memcpy of the IEEE-754 bits)
  void boolean(bool v) { u8(v ? 1 : 0); }
  void str(std::string_view v);
  void count(std::size_t n) { u64(n); }  // element count of an array that follows
  const std::string& bytes() const { return out_; }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

// Reads what ByteWriter wrote.
class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : in_(bytes) {}
  std::uint8_t u8();
  std::uint32_t u32();
  std::uint64_t u64();
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64();
  bool boolean();
  std::string str();
  // An element count, checked against the bytes left (each element takes at least min_bytes).
  std::size_t count(std::size_t min_bytes);
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return in_.size() - pos_; }

 private:
  std::string_view take(std::size_t n);
  std::string_view in_;
  std::size_t pos_ = 0;
};

namespace archive_detail {
template <class T> struct is_vector : std::false_type {};
template <class T, class A> struct is_vector<std::vector<T, A>> : std::true_type {};
template <class T>
constexpr bool is_eigen_fixed = std::is_base_of_v<Eigen::MatrixBase<T>, T>;
}  // namespace archive_detail

// Writes the values a description names.
class Saver {
 public:
  static constexpr bool loading = false;
  explicit Saver(ByteWriter& w) : w_(w) {}
  template <class... T>
  void operator()(T&... values) {
    (put(values), ...);
  }
  // A check of decoded values: nothing to check when writing.
  void check(bool, const std::string&) {}
  ByteWriter& writer() { return w_; }

 private:
  template <class T>
  void put(T& v) {
    using archive_detail::is_eigen_fixed;
    using archive_detail::is_vector;
    if constexpr (std::is_same_v<T, bool>) w_.boolean(v);
    else if constexpr (std::is_same_v<T, double>) w_.f64(v);
    else if constexpr (std::is_enum_v<T>) put_integer(static_cast<std::underlying_type_t<T>>(v));
    else if constexpr (std::is_integral_v<T>) put_integer(v);
    else if constexpr (std::is_same_v<T, std::string>) w_.str(v);
    else if constexpr (std::is_same_v<T, Quat>) for (int k = 0; k < 4; ++k) w_.f64(v.coeffs()(k));
    else if constexpr (is_eigen_fixed<T>) for (Eigen::Index k = 0; k < v.size(); ++k) w_.f64(v(k));
    else if constexpr (is_vector<T>::value) {
      w_.count(v.size());
      for (auto& item : v) put(item);
    } else describe(*this, v);
  }
  template <class I>
  void put_integer(I v) {
    if constexpr (sizeof(I) == 1) w_.u8(static_cast<std::uint8_t>(v));
    else if constexpr (sizeof(I) <= 4) w_.u32(static_cast<std::uint32_t>(v));
    else w_.u64(static_cast<std::uint64_t>(v));
  }
  ByteWriter& w_;
};

// Reads the values a description names, in the same order.
class Loader {
 public:
  static constexpr bool loading = true;
  explicit Loader(ByteReader& r) : r_(r) {}
  template <class... T>
  void operator()(T&... values) {
    (get(values), ...);
  }
  // Refuses decoded values that cannot be (the message names what is wrong).
  void check(bool ok, const std::string& message) {
    if (!ok) throw DecodeError(message);
  }
  ByteReader& reader() { return r_; }

 private:
  template <class T>
  void get(T& v) {
    using archive_detail::is_eigen_fixed;
    using archive_detail::is_vector;
    if constexpr (std::is_same_v<T, bool>) v = r_.boolean();
    else if constexpr (std::is_same_v<T, double>) v = r_.f64();
    else if constexpr (std::is_enum_v<T>) v = static_cast<T>(get_integer<std::underlying_type_t<T>>());
    else if constexpr (std::is_integral_v<T>) v = get_integer<T>();
    else if constexpr (std::is_same_v<T, std::string>) v = r_.str();
    else if constexpr (std::is_same_v<T, Quat>) for (int k = 0; k < 4; ++k) v.coeffs()(k) = r_.f64();
    else if constexpr (is_eigen_fixed<T>) for (Eigen::Index k = 0; k < v.size(); ++k) v(k) = r_.f64();
    else if constexpr (is_vector<T>::value) {
      v.clear();
      v.resize(r_.count(1));
      for (auto& item : v) get(item);
    } else describe(*this, v);
  }
  template <class I>
  I get_integer() {
    if constexpr (sizeof(I) == 1) return static_cast<I>(r_.u8());
    else if constexpr (sizeof(I) <= 4) return static_cast<I>(r_.u32());
    else return static_cast<I>(r_.u64());
  }
  ByteReader& r_;
};

// The bytes of a described value, and the value back (DecodeError if bytes are left over).
template <class T>
std::string to_bytes(const T& value) {
  ByteWriter w;
  Saver s(w);
  s(const_cast<T&>(value));  // a Saver only reads what it is given
  return w.take();
}
template <class T>
T from_bytes(std::string_view bytes) {
  ByteReader r(bytes);
  Loader l(r);
  T value{};
  l(value);
  if (r.remaining() != 0)
    throw DecodeError(std::to_string(r.remaining()) + " bytes left over after the value");
  return value;
}

}  // namespace stemdem
