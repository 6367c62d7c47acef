#pragma once
// Terrain as a height grid: heights z at the vertices of a regular grid in x (east) and y
// (north), z up, as a digital terrain model gives them (an ESRI ASCII grid: scenario/esri_grid).
// Each grid value is a vertex at its cell's centre; the surface between four vertices is two
// triangles split along the diagonal from vertex (i, j) to (i + 1, j + 1) (south-west to
// north-east). A vertex with no data (NaN) removes the triangles that use it: a hole, where
// nothing touches the ground.
//
// Contact detection asks for the triangles under an axis-aligned box (the broad phase over grid
// cells: only the cells the box covers in x and y, never all triangles).
#include <cstdint>
#include <limits>
#include <vector>

#include "core/types.hpp"

namespace stemdem {

struct HeightGrid {
  int columns = 0;       // vertices along x (ESRI ncols), >= 2
  int rows = 0;          // vertices along y (ESRI nrows), >= 2
  double x0 = 0.0;       // [m] x of vertex column 0 (the west edge's cell centres)
  double y0 = 0.0;       // [m] y of vertex row 0 (the south edge's cell centres)
  double spacing = 0.0;  // [m] between neighbouring vertices (ESRI cellsize), > 0
  // [m] row-major from the south: height[j * columns + i] is vertex (i, j) at
  // (x0 + i spacing, y0 + j spacing). NaN where the grid had NODATA_value.
  std::vector<double> height;

  int cell_columns() const { return columns - 1; }
  int cell_rows() const { return rows - 1; }
  // Triangles are numbered 2 * (j * cell_columns() + i) + {0, 1} for cell (i, j): 0 the one
  // below the diagonal (south-east half), 1 the one above it (north-west half).
  std::int32_t triangle_count() const { return 2 * cell_columns() * cell_rows(); }
  double height_of(int i, int j) const { return height[static_cast<std::size_t>(j) * columns + i]; }
  Vec3 vertex(int i, int j) const { return {x0 + i * spacing, y0 + j * spacing, height_of(i, j)}; }
  double x_max() const { return x0 + (columns - 1) * spacing; }
  double y_max() const { return y0 + (rows - 1) * spacing; }
};

// The three corners of a triangle, counter-clockwise seen from above (so that
// (b - a) x (c - a) points up). False when one of them has no data.
bool triangle_corners(const HeightGrid& grid, std::int32_t triangle, Vec3& a, Vec3& b, Vec3& c);

// Height [m] of the triangulated surface at (x, y); NaN outside the grid or over a hole.
double surface_height(const HeightGrid& grid, double x, double y);

// Whether any vertex of the cells that (x, y) +- half_width covers lacks data (NaN), or the
// square reaches outside the grid.
bool has_missing_data_near(const HeightGrid& grid, double x, double y, double half_width);

// The range of cells [i_lo, i_hi] x [j_lo, j_hi] that the box [lower, upper] covers in x and y,
// clamped to the grid; empty (i_lo > i_hi or j_lo > j_hi) when the box is off the grid.
struct CellRange {
  int i_lo = 0, i_hi = -1, j_lo = 0, j_hi = -1;
  bool empty() const { return i_lo > i_hi || j_lo > j_hi; }
};
CellRange cells_under(const HeightGrid& grid, const Vec3& lower, const Vec3& upper);

}  // namespace stemdem
