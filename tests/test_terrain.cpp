// The height-grid terrain: triangle numbering and corners against the cell layout of
// physics/terrain.hpp, upward normals, heights exact on a grid sampled from a plane (whose
// triangulation is that plane), the choice of triangle on a grid with one raised vertex (the two
// halves are then two known planes), holes, the cells under a box against the overlap of the
// cells' rectangles, and the missing-data test.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "physics/terrain.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

// z = kA x + kB y + kC [m]
constexpr double kA = 0.3, kB = -0.2, kC = 5.0;
double plane(double x, double y) { return kA * x + kB * y + kC; }

HeightGrid grid_of(int columns, int rows, double x0, double y0, double spacing) {
  HeightGrid g;
  g.columns = columns;
  g.rows = rows;
  g.x0 = x0;
  g.y0 = y0;
  g.spacing = spacing;
  g.height.assign(static_cast<std::size_t>(columns) * rows, 0.0);
  return g;
}

void set(HeightGrid& g, int i, int j, double z) {
  g.height[static_cast<std::size_t>(j) * g.columns + i] = z;
}

HeightGrid plane_grid(int columns, int rows, double x0, double y0, double spacing) {
  HeightGrid g = grid_of(columns, rows, x0, y0, spacing);
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < columns; ++i) set(g, i, j, plane(x0 + i * spacing, y0 + j * spacing));
  return g;
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(Terrain, TrianglesAreNumberedByCellThenHalf) {
  // 4 x 3 vertices: 3 x 2 cells, 12 triangles.
  HeightGrid g = grid_of(4, 3, 10.0, 20.0, 2.0);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) set(g, i, j, 100.0 * i + j);  // the height names the vertex
  ASSERT_EQ(g.triangle_count(), 12);
  Vec3 a, b, c;
  // Triangle 0: cell (0, 0), south-east half {(0,0), (1,0), (1,1)}.
  ASSERT_TRUE(triangle_corners(g, 0, a, b, c));
  EXPECT_EQ(a, Vec3(10.0, 20.0, 0.0));
  EXPECT_EQ(b, Vec3(12.0, 20.0, 100.0));
  EXPECT_EQ(c, Vec3(12.0, 22.0, 101.0));
  // Triangle 5: 2 * (0 * 3 + 2) + 1, cell (2, 0), north-west half {(2,0), (3,1), (2,1)}.
  ASSERT_TRUE(triangle_corners(g, 5, a, b, c));
  EXPECT_EQ(a, Vec3(14.0, 20.0, 200.0));
  EXPECT_EQ(b, Vec3(16.0, 22.0, 301.0));
  EXPECT_EQ(c, Vec3(14.0, 22.0, 201.0));
  // Triangle 8: 2 * (1 * 3 + 1) + 0, cell (1, 1), south-east half {(1,1), (2,1), (2,2)}.
  ASSERT_TRUE(triangle_corners(g, 8, a, b, c));
  EXPECT_EQ(a, Vec3(12.0, 22.0, 101.0));
  EXPECT_EQ(b, Vec3(14.0, 22.0, 201.0));
  EXPECT_EQ(c, Vec3(14.0, 24.0, 202.0));
  // Triangle 11, the last: cell (2, 1), north-west half {(2,1), (3,2), (2,2)}.
  ASSERT_TRUE(triangle_corners(g, 11, a, b, c));
  EXPECT_EQ(a, Vec3(14.0, 22.0, 201.0));
  EXPECT_EQ(b, Vec3(16.0, 24.0, 302.0));
  EXPECT_EQ(c, Vec3(14.0, 24.0, 202.0));
}

// Whatever the heights, the triangles seen from above are right triangles with legs h: the
// normal (b - a) x (c - a) has z = h^2 > 0 (counter-clockwise).
TEST(Terrain, CornersAreCounterClockwiseSeenFromAbove) {
  HeightGrid g = grid_of(5, 4, -3.0, 7.0, 0.5);
  std::mt19937 rng(static_cast<std::mt19937::result_type>(test::test_seed(11)));
  std::uniform_real_distribution<double> u(-20.0, 20.0);  // steep: slopes up to ~89 degrees
  for (double& z : g.height) z = u(rng);
  for (std::int32_t t = 0; t < g.triangle_count(); ++t) {
    Vec3 a, b, c;
    ASSERT_TRUE(triangle_corners(g, t, a, b, c));
    const Vec3 n = (b - a).cross(c - a);
    EXPECT_EQ(n.z(), 0.25) << t;  // the differences of the x and y are exact
    // The triangle's vertices are on the grid: each is one of the four of its cell.
    const int cell = t / 2, i = cell % 4, j = cell / 4;
    for (const Vec3& v : {a, b, c}) {
      const double gi = (v.x() + 3.0) / 0.5 - i, gj = (v.y() - 7.0) / 0.5 - j;
      EXPECT_TRUE((gi == 0.0 || gi == 1.0) && (gj == 0.0 || gj == 1.0)) << t;
    }
  }
}

// Vertices sampled from a plane: every triangle lies in that plane, so the surface is the plane.
TEST(Terrain, SurfaceHeightIsExactOnAPlane) {
  const double x0 = 10.5, y0 = -3.25, h = 0.5;
  const HeightGrid g = plane_grid(7, 5, x0, y0, h);  // x in [10.5, 13.5], y in [-3.25, -1.25]
  const double tol = 1e-13;
  // Inside triangle 0 (u > v) and triangle 1 (v > u) of cell (2, 1), on its diagonal, on a
  // vertex, on cell edges, and on the grid's four edges and corners.
  const std::vector<std::pair<double, double>> uv = {
      {2.8, 1.1}, {2.1, 1.7}, {2.4, 1.4}, {2.0, 1.0}, {3.0, 1.6}, {2.3, 2.0}, {0.0, 0.0},
      {6.0, 4.0}, {0.0, 4.0}, {6.0, 0.0}, {6.0, 2.7}, {3.3, 4.0}, {0.0, 1.2}, {4.4, 0.0}};
  for (const auto& [gu, gv] : uv) {
    const double x = x0 + gu * h, y = y0 + gv * h;
    EXPECT_NEAR(surface_height(g, x, y), plane(x, y), tol) << gu << ", " << gv;
  }
  std::mt19937 rng(static_cast<std::mt19937::result_type>(test::test_seed(5)));
  std::uniform_real_distribution<double> ux(x0, g.x_max()), uy(y0, g.y_max());
  for (int k = 0; k < 1000; ++k) {
    const double x = ux(rng), y = uy(rng);
    EXPECT_NEAR(surface_height(g, x, y), plane(x, y), tol) << x << ", " << y;
  }
}

// One cell whose south-east vertex (1, 0) is raised by 1 m: triangle 0 {(0,0), (1,0), (1,1)} is
// the plane z = u - v (in spacings), triangle 1 {(0,0), (1,1), (0,1)} is flat, z = 0. A split
// along the other diagonal, (1, 0)-(0, 1), would give the halves z = u and z = 1 - v instead.
TEST(Terrain, SurfaceHeightUsesTheTriangleOnEachSideOfTheDiagonal) {
  HeightGrid g = grid_of(2, 2, 1.0, 2.0, 2.0);
  set(g, 1, 0, 1.0);
  const auto at = [&](double u, double v) {
    return surface_height(g, 1.0 + 2.0 * u, 2.0 + 2.0 * v);
  };
  EXPECT_DOUBLE_EQ(at(0.75, 0.25), 0.5);
  EXPECT_DOUBLE_EQ(at(0.9, 0.0), 0.9);
  EXPECT_DOUBLE_EQ(at(1.0, 0.5), 0.5);
  EXPECT_EQ(at(0.25, 0.75), 0.0);
  EXPECT_EQ(at(0.1, 0.9), 0.0);
  EXPECT_EQ(at(0.5, 0.5), 0.0);  // on the diagonal, both give 0
  EXPECT_EQ(at(0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(at(1.0, 0.0), 1.0);
}

TEST(Terrain, SurfaceHeightIsNaNOutsideTheGrid) {
  const HeightGrid g = plane_grid(4, 3, 0.0, 0.0, 1.0);  // x in [0, 3], y in [0, 2]
  EXPECT_TRUE(std::isnan(surface_height(g, -1e-9, 1.0)));
  EXPECT_TRUE(std::isnan(surface_height(g, 3.0 + 1e-9, 1.0)));
  EXPECT_TRUE(std::isnan(surface_height(g, 1.0, -0.5)));
  EXPECT_TRUE(std::isnan(surface_height(g, 1.0, 2.5)));
  EXPECT_TRUE(std::isnan(surface_height(g, 50.0, 50.0)));
  EXPECT_TRUE(std::isnan(surface_height(g, kNaN, 1.0)));
  EXPECT_TRUE(std::isnan(surface_height(g, 1.0, kNaN)));
  EXPECT_TRUE(std::isnan(surface_height(g, std::numeric_limits<double>::infinity(), 1.0)));
}

// Vertex (1, 1) of a 4 x 4 plane grid has no data. It is a corner of six triangles: both of
// cells (0, 0) and (1, 1), triangle 1 of cell (1, 0), triangle 0 of cell (0, 1).
TEST(Terrain, AVertexWithoutDataMakesAHole) {
  HeightGrid g = plane_grid(4, 4, 0.0, 0.0, 1.0);
  set(g, 1, 1, kNaN);
  Vec3 a, b, c;
  std::vector<std::int32_t> removed;
  for (std::int32_t t = 0; t < g.triangle_count(); ++t)
    if (!triangle_corners(g, t, a, b, c)) removed.push_back(t);
  // Cell (i, j) has triangles 2 (3 j + i) + {0, 1}.
  EXPECT_EQ(removed, (std::vector<std::int32_t>{0, 1, 3, 6, 8, 9}));
  const auto nan_at = [&](double x, double y) { return std::isnan(surface_height(g, x, y)); };
  EXPECT_TRUE(nan_at(0.5, 0.5));  // cell (0, 0)
  EXPECT_TRUE(nan_at(0.9, 0.1));  // cell (0, 0), triangle 0
  EXPECT_TRUE(nan_at(1.5, 1.5));  // cell (1, 1)
  EXPECT_TRUE(nan_at(1.2, 0.7));  // cell (1, 0), triangle 1
  EXPECT_TRUE(nan_at(0.7, 1.2));  // cell (0, 1), triangle 0
  EXPECT_TRUE(nan_at(1.0, 1.0));  // the vertex itself
  EXPECT_TRUE(nan_at(1.0, 1.5));  // an edge from it between two removed triangles
  // The complete triangles around the hole keep their heights, up to their edges.
  EXPECT_NEAR(surface_height(g, 1.7, 0.2), plane(1.7, 0.2), 1e-14);  // cell (1, 0), triangle 0
  EXPECT_NEAR(surface_height(g, 0.2, 1.7), plane(0.2, 1.7), 1e-14);  // cell (0, 1), triangle 1
  EXPECT_NEAR(surface_height(g, 1.5, 0.5), plane(1.5, 0.5), 1e-14);  // diagonal of cell (1, 0)
  EXPECT_NEAR(surface_height(g, 0.5, 1.5), plane(0.5, 1.5), 1e-14);  // diagonal of cell (0, 1)
  EXPECT_NEAR(surface_height(g, 1.5, 0.0), plane(1.5, 0.0), 1e-14);  // south edge of cell (1, 0)
  EXPECT_NEAR(surface_height(g, 2.0, 2.0), plane(2.0, 2.0), 1e-14);  // a corner of cell (1, 1)
  // Vertex (0, 1) is a corner of two removed triangles and of one complete one; vertex (0, 0) is
  // a corner of removed triangles only.
  EXPECT_NEAR(surface_height(g, 0.0, 1.0), plane(0.0, 1.0), 1e-14);
  EXPECT_TRUE(nan_at(0.0, 0.0));
  EXPECT_NEAR(surface_height(g, 2.5, 2.5), plane(2.5, 2.5), 1e-14);  // cell (2, 2)
}

// cells_under against its definition: cell (i, j) is [x0 + i h, x0 + (i + 1) h] x [...]; every
// cell whose rectangle overlaps the box's interior is in the range, and every cell of the range
// touches the box (closed).
TEST(Terrain, CellsUnderABoxAreTheCellsItOverlaps) {
  const HeightGrid g = plane_grid(6, 5, 1.0, 2.0, 0.5);  // cells 5 x 4; x in [1, 3.5], y in [2, 4]
  const auto range = [&](Vec3 lo, Vec3 hi) { return cells_under(g, lo, hi); };
  const auto expect = [](const CellRange& r, int i_lo, int i_hi, int j_lo, int j_hi) {
    EXPECT_EQ(r.i_lo, i_lo);
    EXPECT_EQ(r.i_hi, i_hi);
    EXPECT_EQ(r.j_lo, j_lo);
    EXPECT_EQ(r.j_hi, j_hi);
    EXPECT_FALSE(r.empty());
  };
  // Inside: x in [1.6, 2.2] is cells 1..2, y in [2.3, 2.9] cells 0..1; z plays no part.
  expect(range({1.6, 2.3, -100.0}, {2.2, 2.9, 100.0}), 1, 2, 0, 1);
  expect(range({1.6, 2.3, 50.0}, {1.7, 2.4, 50.1}), 1, 1, 0, 0);
  // Across the west and south edges, across the east and north edges, over all of it.
  expect(range({0.2, 1.0, 0.0}, {1.3, 2.6, 1.0}), 0, 0, 0, 1);
  expect(range({3.2, 3.6, 0.0}, {9.0, 8.0, 1.0}), 4, 4, 3, 3);
  expect(range({-5.0, -5.0, 0.0}, {9.0, 9.0, 1.0}), 0, 4, 0, 3);
  // Touching the grid's east edge from outside.
  expect(range({3.5, 2.1, 0.0}, {4.0, 2.2, 1.0}), 4, 4, 0, 0);
  // Off the grid: beyond any edge, in x or in y alone; NaN bounds.
  EXPECT_TRUE(range({0.0, 2.5, 0.0}, {0.9, 3.0, 1.0}).empty());
  EXPECT_TRUE(range({3.6, 2.5, 0.0}, {4.0, 3.0, 1.0}).empty());
  EXPECT_TRUE(range({1.5, 1.0, 0.0}, {2.0, 1.9, 1.0}).empty());
  EXPECT_TRUE(range({1.5, 4.1, 0.0}, {2.0, 5.0, 1.0}).empty());
  EXPECT_TRUE(range({kNaN, 2.5, 0.0}, {2.0, 3.0, 1.0}).empty());
  EXPECT_TRUE(CellRange{}.empty());

  std::mt19937 rng(static_cast<std::mt19937::result_type>(test::test_seed(9)));
  std::uniform_real_distribution<double> ux(0.0, 4.5), uy(1.0, 5.0), size(0.0, 1.5);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 lo(ux(rng), uy(rng), 0.0);
    const Vec3 hi = lo + Vec3(size(rng), size(rng), 0.0);
    const CellRange r = range(lo, hi);
    for (int j = 0; j < g.cell_rows(); ++j)
      for (int i = 0; i < g.cell_columns(); ++i) {
        const double cx = 1.0 + 0.5 * i, cy = 2.0 + 0.5 * j;  // the cell's south-west corner
        const bool overlaps = cx < hi.x() && cx + 0.5 > lo.x() && cy < hi.y() && cy + 0.5 > lo.y();
        const bool touches =
            cx <= hi.x() && cx + 0.5 >= lo.x() && cy <= hi.y() && cy + 0.5 >= lo.y();
        const bool in = i >= r.i_lo && i <= r.i_hi && j >= r.j_lo && j <= r.j_hi;
        EXPECT_TRUE(!overlaps || in) << k << ": cell " << i << ", " << j << " overlaps";
        EXPECT_TRUE(!in || touches) << k << ": cell " << i << ", " << j << " is apart";
      }
  }
}

// Vertex (3, 2) of a 6 x 5 grid (spacing 0.5 m from (0, 0)) has no data: it is a vertex of cells
// (2..3, 1..2).
TEST(Terrain, MissingDataNearAPoint) {
  HeightGrid g = plane_grid(6, 5, 0.0, 0.0, 0.5);
  const auto near = [&](double gi, double gj, double half) {
    return has_missing_data_near(g, 0.5 * gi, 0.5 * gj, 0.5 * half);
  };
  EXPECT_FALSE(near(2.5, 1.5, 0.2));
  EXPECT_FALSE(near(2.5, 2.0, 2.0));  // touching the south and north edges
  set(g, 3, 2, kNaN);
  EXPECT_FALSE(near(0.5, 0.5, 0.2));  // cell (0, 0)
  EXPECT_FALSE(near(1.5, 1.5, 0.2));  // cell (1, 1): vertices (1..2, 1..2)
  EXPECT_FALSE(near(4.5, 3.5, 0.4));  // cell (4, 3)
  EXPECT_TRUE(near(2.5, 1.5, 0.2));   // cell (2, 1): vertex (3, 2) is its north-east corner
  EXPECT_TRUE(near(3.5, 2.5, 0.2));   // cell (3, 2): its south-west corner
  EXPECT_TRUE(near(3.0, 2.0, 0.0));   // on the vertex
  EXPECT_TRUE(near(1.5, 1.5, 0.7));   // reaches into cell (2, *)
  EXPECT_TRUE(near(4.2, 0.7, 0.4));   // reaches into cell (3, 1)
  // Reaching outside the grid counts as missing data, holes or not.
  set(g, 3, 2, 1.0);
  EXPECT_TRUE(near(0.1, 1.5, 0.2));
  EXPECT_TRUE(near(2.5, 3.9, 0.2));
  EXPECT_TRUE(near(4.9, 1.5, 0.2));
  EXPECT_TRUE(near(2.5, 0.1, 0.2));
  EXPECT_TRUE(near(-10.0, 1.5, 0.2));
  EXPECT_TRUE(has_missing_data_near(g, kNaN, 1.0, 0.1));
}

}  // namespace
}  // namespace stemdem
