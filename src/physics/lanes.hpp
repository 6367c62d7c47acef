#pragma once
// Arithmetic over lanes, for the hot loops of a step (bond.cpp, step.cpp): written once for a lane
// type T, double (one bond or node) or Lanes (two, one in each lane of a 128-bit register; a
// GCC/Clang vector extension). IEEE arithmetic is exact lane by lane and nothing here may fuse or
// reassociate (no -ffast-math; no FMA contraction, which needs -mfma), so two at once give the
// bits of one at a time.
// Every composite operation (quaternion product and norm, rotation matrix, products with it, dot,
// cross) is evaluated in the order Eigen 3.4 evaluates the same expression on Vec3, Mat3 and
// Quat, so that the results are those of the Eigen formulation: tests/test_bond.cpp compares the
// bond loop with that formulation bit for bit, and the step tests and output hashes the rest.
// Internal to the physics sources.
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "core/types.hpp"

// The hot loops are straight-line code only if all of it is inlined: GCC otherwise keeps the
// larger helpers out of line and passes their results through memory.
#define STEMDEM_LANES_INLINE [[gnu::always_inline]] inline

namespace stemdem::lanes {

using Lanes = double __attribute__((vector_size(16)));

inline double square_root(double x) { return std::sqrt(x); }
inline Lanes square_root(Lanes x) {
#if defined(__SSE2__)
  return _mm_sqrt_pd(x);
#else
  return Lanes{std::sqrt(x[0]), std::sqrt(x[1])};
#endif
}
// -1 where x < 0, else 1 (lane by lane).
inline double sign_below_zero(double x) { return x < 0.0 ? -1.0 : 1.0; }
inline Lanes sign_below_zero(Lanes x) { return x < 0.0 ? Lanes{-1.0, -1.0} : Lanes{1.0, 1.0}; }
inline bool all_lanes(bool c) { return c; }
template <class Mask>
inline bool all_lanes(Mask c) {
  return c[0] != 0 && c[1] != 0;
}

template <class T>
struct V3 {
  T x, y, z;
};
template <class T>
struct Q4 {
  T x, y, z, w;
};
template <class T>
struct M3 {
  T m00, m01, m02, m10, m11, m12, m20, m21, m22;  // m<row><column>
};

template <class T>
STEMDEM_LANES_INLINE V3<T> operator-(const V3<T>& a, const V3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
STEMDEM_LANES_INLINE V3<T> operator+(const V3<T>& a, const V3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T, class S>
STEMDEM_LANES_INLINE V3<T> scaled(S c, const V3<T>& a) {
  return {c * a.x, c * a.y, c * a.z};
}
// Eigen: (a0 b0 + a1 b1) + a2 b2.
template <class T>
STEMDEM_LANES_INLINE T dot(const V3<T>& a, const V3<T>& b) {
  return (a.x * b.x + a.y * b.y) + a.z * b.z;
}
template <class T>
STEMDEM_LANES_INLINE V3<T> cross(const V3<T>& a, const V3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// a b, as Eigen's SSE2 product of double quaternions groups it.
template <class T>
STEMDEM_LANES_INLINE Q4<T> product(const Q4<T>& a, const Q4<T>& b) {
  return {(a.w * b.x + a.y * b.z) - (a.z * b.y - a.x * b.w),
          (a.w * b.y + a.y * b.w) + (a.z * b.x - a.x * b.z),
          (a.w * b.z - a.y * b.x) + (a.z * b.w + a.x * b.y),
          (a.w * b.w - a.y * b.y) - (a.z * b.z + a.x * b.x)};
}
// Eigen's squared norm of a quaternion: (x^2 + z^2) + (y^2 + w^2).
template <class T>
STEMDEM_LANES_INLINE T squared_norm(const Q4<T>& q) {
  return (q.x * q.x + q.z * q.z) + (q.y * q.y + q.w * q.w);
}
// Eigen's QuaternionBase::toRotationMatrix.
template <class T>
STEMDEM_LANES_INLINE M3<T> rotation_matrix(const Q4<T>& q) {
  const T tx = 2.0 * q.x, ty = 2.0 * q.y, tz = 2.0 * q.z;
  const T twx = tx * q.w, twy = ty * q.w, twz = tz * q.w;
  const T txx = tx * q.x, txy = ty * q.x, txz = tz * q.x;
  const T tyy = ty * q.y, tyz = tz * q.y, tzz = tz * q.z;
  return {1.0 - (tyy + tzz), txy - twz, txz + twy,
          txy + twz, 1.0 - (txx + tzz), tyz - twx,
          txz - twy, tyz + twx, 1.0 - (txx + tyy)};
}
// R^T v: every row (a0 b0 + a1 b1) + a2 b2.
template <class T>
STEMDEM_LANES_INLINE V3<T> transpose_times(const M3<T>& r, const V3<T>& v) {
  return {(r.m00 * v.x + r.m10 * v.y) + r.m20 * v.z, (r.m01 * v.x + r.m11 * v.y) + r.m21 * v.z,
          (r.m02 * v.x + r.m12 * v.y) + r.m22 * v.z};
}
// R v: Eigen takes rows 0 and 1 as a packet, (a0 b0 + a1 b1) + a2 b2, and row 2 alone,
// a0 b0 + (a1 b1 + a2 b2).
template <class T>
STEMDEM_LANES_INLINE V3<T> times(const M3<T>& r, const V3<T>& v) {
  return {(r.m00 * v.x + r.m01 * v.y) + r.m02 * v.z, (r.m10 * v.x + r.m11 * v.y) + r.m12 * v.z,
          r.m20 * v.x + (r.m21 * v.y + r.m22 * v.z)};
}

// The value of lane k (k = 0 for T = double).
inline double lane(double x, int) { return x; }
inline double lane(Lanes x, int k) { return x[k]; }
template <class T>
STEMDEM_LANES_INLINE Vec3 lane(const V3<T>& v, int k) {
  return Vec3(lane(v.x, k), lane(v.y, k), lane(v.z, k));
}
// Lanes of two Eigen values.
inline V3<Lanes> lanes_of(const Vec3& a, const Vec3& b) {
  return {Lanes{a.x(), b.x()}, Lanes{a.y(), b.y()}, Lanes{a.z(), b.z()}};
}
inline Q4<Lanes> lanes_of(const Quat& a, const Quat& b) {
  return {Lanes{a.x(), b.x()}, Lanes{a.y(), b.y()}, Lanes{a.z(), b.z()}, Lanes{a.w(), b.w()}};
}
template <class T>
STEMDEM_LANES_INLINE Quat lane(const Q4<T>& q, int k) {
  return Quat(lane(q.w, k), lane(q.x, k), lane(q.y, k), lane(q.z, k));
}

}  // namespace stemdem::lanes
