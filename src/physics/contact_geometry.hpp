#pragma once
// Closest points between the primitive shapes of contact detection: points, segments (the axes of
// stem segments and rigid cylinders) and planes. Pure functions, no state.
//
// Segment-segment closest points: the clamped solution of the 2x2 normal equations of
// |p1 + s d1 - (p2 + t d2)|^2 (Ericson, Real-Time Collision Detection, 2005, section 5.1.9),
// with the parallel case handled by fixing s.
//
// Point-triangle closest point: Ericson, section 5.1.5. With ab = b - a, ac = c - a, the point's
// region among the seven Voronoi regions of the triangle (three vertices, three edges, the face)
// follows from d1 = ab.ap, d2 = ac.ap, d3 = ab.bp, d4 = ac.bp, d5 = ab.cp, d6 = ac.cp and the
// scaled barycentric coordinates va = d3 d6 - d5 d4, vb = d5 d2 - d1 d6, vc = d1 d4 - d3 d2 of
// the point's projection on the triangle's plane.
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

// Which part of a triangle its closest point to another point lies on (the Voronoi region of
// that point). A point on a region's border gets the vertex before the edge, the edge before the
// face.
enum class TriangleFeature { Face, EdgeAB, EdgeBC, EdgeCA, VertexA, VertexB, VertexC };

struct TrianglePoint {
  Vec3 point = Vec3::Zero();  // [m]
  TriangleFeature feature = TriangleFeature::Face;
};

// The point of triangle (a, b, c) closest to p. The triangle must not be degenerate (its corners
// not on one line): the face's coordinates divide by twice its area squared.
inline TrianglePoint closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                         const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a;
  const Vec3 ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, TriangleFeature::VertexA};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, TriangleFeature::VertexB};
  // On AB's side of the triangle, between the perpendiculars to AB through a and b.
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    return {a + (d1 / (d1 - d3)) * ab, TriangleFeature::EdgeAB};
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, TriangleFeature::VertexC};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    return {a + (d2 / (d2 - d6)) * ac, TriangleFeature::EdgeCA};
  // d4 - d3 = bc.bp and d5 - d6 = -bc.cp: between the perpendiculars to BC through b and c.
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
    return {b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), TriangleFeature::EdgeBC};
  const double scale = 1.0 / (va + vb + vc);
  return {a + (vb * scale) * ab + (vc * scale) * ac, TriangleFeature::Face};
}

}  // namespace stemdem
