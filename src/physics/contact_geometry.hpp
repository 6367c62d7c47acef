#pragma once
// Closest points between the primitive shapes of contact detection: points, segments (the axes of
// stem segments and rigid cylinders) and planes. Pure functions, no state.
//
// Segment-segment closest points: the clamped solution of the 2x2 normal equations of
// |p1 + s d1 - (p2 + t d2)|^2 (Ericson, Real-Time Collision Detection, 2005, section 5.1.9),
// with the parallel case handled by fixing s.
#include <algorithm>

#include "core/types.hpp"

namespace stemdem {

// Parameter t in [0, 1] of the point of segment [a, b] closest to p.
inline double closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0.0) return 0.0;
  return std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
}

struct SegmentPair {
  double s = 0.0;  // on the first segment, in [0, 1]
  double t = 0.0;  // on the second
};

inline SegmentPair closest_between_segments(const Vec3& p1, const Vec3& q1, const Vec3& p2,
                                            const Vec3& q2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  SegmentPair out;
  if (a <= 0.0 && e <= 0.0) return out;
  if (a <= 0.0) {
    out.t = std::clamp(f / e, 0.0, 1.0);
    return out;
  }
  const double c = d1.dot(r);
  if (e <= 0.0) {
    out.s = std::clamp(-c / a, 0.0, 1.0);
    return out;
  }
  const double b = d1.dot(d2);
  const double denom = a * e - b * b;
  // Non-parallel: minimise over s first; parallel (denom ~ 0): any s, take 0.
  out.s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  out.t = (b * out.s + f) / e;
  if (out.t < 0.0) {
    out.t = 0.0;
    out.s = std::clamp(-c / a, 0.0, 1.0);
  } else if (out.t > 1.0) {
    out.t = 1.0;
    out.s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return out;
}

// Signed distance of p above the plane through `point` with unit `normal`.
inline double plane_distance(const Vec3& p, const Vec3& point, const Vec3& normal) {
  return (p - point).dot(normal);
}

}  // namespace stemdem
