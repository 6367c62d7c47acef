// The closest point on a triangle (physics/contact_geometry.hpp): a point in each of the seven
// Voronoi regions of two triangles, against points worked out by hand, and random points against
// a fine sampling of the triangle (the distance) and the barycentric coordinates of the answer
// (the feature it names).
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "physics/contact_geometry.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

using F = TriangleFeature;

std::string name_of(F f) {
  switch (f) {
    case F::Face:
      return "Face";
    case F::EdgeAB:
      return "EdgeAB";
    case F::EdgeBC:
      return "EdgeBC";
    case F::EdgeCA:
      return "EdgeCA";
    case F::VertexA:
      return "VertexA";
    case F::VertexB:
      return "VertexB";
    case F::VertexC:
      return "VertexC";
  }
  return "?";
}

struct Case {
  Vec3 p;
  Vec3 expected;
  F feature;
};

void check(const Vec3& a, const Vec3& b, const Vec3& c, const Case& k) {
  const TrianglePoint q = closest_on_triangle(k.p, a, b, c);
  EXPECT_EQ(name_of(q.feature), name_of(k.feature)) << k.p.transpose();
  EXPECT_NEAR((q.point - k.expected).norm(), 0.0, 1e-14)
      << k.p.transpose() << " -> " << q.point.transpose();
}

// The right triangle a = (0,0,0), b = (2,0,0), c = (0,2,0) in the plane z = 0. The regions:
// vertex a is x <= 0, y <= 0; vertex b is x >= 2, y <= x - 2; vertex c is y >= 2, x <= y - 2;
// edge ab is y <= 0 with 0 <= x <= 2; edge ca is x <= 0 with 0 <= y <= 2; edge bc is
// x + y >= 2 between the lines y = x - 2 and y = x + 2; the face is the triangle's prism.
TEST(ClosestOnTriangle, EachRegionOfARightTriangle) {
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  const std::vector<Case> cases = {
      {{0.5, 0.5, 3.0}, {0.5, 0.5, 0.0}, F::Face},
      {{0.5, 1.25, -2.0}, {0.5, 1.25, 0.0}, F::Face},
      {{1.0, -1.0, 2.0}, {1.0, 0.0, 0.0}, F::EdgeAB},
      {{2.0, 2.0, 1.0}, {1.0, 1.0, 0.0}, F::EdgeBC},  // (2,2) projects on x + y = 2 at (1,1)
      {{3.0, 2.0, 0.0}, {1.5, 0.5, 0.0}, F::EdgeBC},  // (3,2) - 1.5 (1,1) = (1.5, 0.5)
      {{-1.0, 1.5, -0.5}, {0.0, 1.5, 0.0}, F::EdgeCA},
      {{-1.0, -2.0, 1.0}, {0.0, 0.0, 0.0}, F::VertexA},
      {{3.0, -0.5, 4.0}, {2.0, 0.0, 0.0}, F::VertexB},
      {{-0.5, 3.0, -1.0}, {0.0, 2.0, 0.0}, F::VertexC},
  };
  for (const Case& k : cases) check(a, b, c, k);
}

// The triangle a = (1,0,0), b = (0,1,0), c = (0,0,1) on the plane x + y + z = 1 (unit normal
// n = (1,1,1)/sqrt 3), tilted to every axis.
TEST(ClosestOnTriangle, EachRegionOfATiltedTriangle) {
  const Vec3 a(1, 0, 0), b(0, 1, 0), c(0, 0, 1);
  const double third = 1.0 / 3.0;
  const std::vector<Case> cases = {
      // The centroid plus 2 (1, 1, 1), along n: projects back on the centroid.
      {{third + 2.0, third + 2.0, third + 2.0}, {third, third, third}, F::Face},
      // The middle of ab, moved away from c (in the plane) and along n.
      {{1.0, 1.0, -1.0}, {0.5, 0.5, 0.0}, F::EdgeAB},
      {{1.5, 1.5, 0.0}, {0.5, 0.5, 0.0}, F::EdgeAB},  // (0.5,0.5,0) + (1,1,0): out of the plane too
      {{-1.0, 1.0, 1.0}, {0.0, 0.5, 0.5}, F::EdgeBC},
      {{1.0, -1.0, 1.0}, {0.5, 0.0, 0.5}, F::EdgeCA},
      {{3.0, -1.0, -1.0}, {1.0, 0.0, 0.0}, F::VertexA},  // a + 3 (a - centroid)
      {{-1.0, 3.0, -1.0}, {0.0, 1.0, 0.0}, F::VertexB},
      {{-1.0, -1.0, 3.0}, {0.0, 0.0, 1.0}, F::VertexC},
      // On the triangle: itself.
      {{0.2, 0.3, 0.5}, {0.2, 0.3, 0.5}, F::Face},
  };
  for (const Case& k : cases) check(a, b, c, k);
}

// Random triangles and points: the answer is on the triangle, at the barycentric place its
// feature says, and no sample of a fine barycentric grid of the triangle is nearer.
TEST(ClosestOnTriangle, RandomPointsAgainstSamplingTheTriangle) {
  std::mt19937 rng(static_cast<std::mt19937::result_type>(test::test_seed(13)));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto random_point = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  constexpr int kSteps = 200;
  int seen[7] = {};
  for (int k = 0; k < 300; ++k) {
    const Vec3 a = random_point(), b = random_point(), c = random_point();
    const Vec3 ab = b - a, ac = c - a;
    if (ab.cross(ac).norm() < 0.2) continue;  // not nearly degenerate
    const Vec3 p = 2.0 * random_point();
    const TrianglePoint q = closest_on_triangle(p, a, b, c);
    ++seen[static_cast<int>(q.feature)];
    // q = a + v ab + w ac, by least squares (exact: q is in the plane).
    Eigen::Matrix<double, 3, 2> m;
    m << ab, ac;
    const Vec2 vw = m.colPivHouseholderQr().solve(q.point - a);
    const double v = vw.x(), w = vw.y(), bary_a = 1.0 - v - w;
    EXPECT_LT((a + v * ab + w * ac - q.point).norm(), 1e-12) << k;
    const double eps = 1e-9;
    const auto zero = [&](double x) { return std::abs(x) < eps; };
    const auto one = [&](double x) { return std::abs(x - 1.0) < eps; };
    const auto inside = [&](double x) { return x > -eps && x < 1.0 + eps; };
    switch (q.feature) {
      case F::Face:
        EXPECT_TRUE(bary_a > -eps && v > -eps && w > -eps) << k;
        break;
      case F::EdgeAB:
        EXPECT_TRUE(zero(w) && inside(v)) << k;
        break;
      case F::EdgeBC:
        EXPECT_TRUE(zero(bary_a) && inside(v)) << k;
        break;
      case F::EdgeCA:
        EXPECT_TRUE(zero(v) && inside(w)) << k;
        break;
      case F::VertexA:
        EXPECT_TRUE(one(bary_a)) << k;
        break;
      case F::VertexB:
        EXPECT_TRUE(one(v)) << k;
        break;
      case F::VertexC:
        EXPECT_TRUE(one(w)) << k;
        break;
    }
    const double found = (p - q.point).norm();
    double best = 1e9;
    for (int i = 0; i <= kSteps; ++i)
      for (int j = 0; i + j <= kSteps; ++j) {
        const Vec3 s = a + (double(i) / kSteps) * ab + (double(j) / kSteps) * ac;
        best = std::min(best, (p - s).norm());
      }
    EXPECT_LE(found, best + 1e-12) << k;
    // Every point of the triangle is within |ab| / kSteps + |ac| / kSteps of a sample.
    EXPECT_GE(found, best - (ab.norm() + ac.norm()) / kSteps) << k;
  }
  for (int f = 0; f < 7; ++f) EXPECT_GT(seen[f], 0) << name_of(static_cast<F>(f));
}

}  // namespace
}  // namespace stemdem
