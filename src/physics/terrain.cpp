// The height-grid terrain of physics/terrain.hpp.
//
// Cell (i, j) has the vertices (i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1) and is split along
// its diagonal from (i, j) to (i + 1, j + 1). With the local coordinates u = (x - x0) / h - i and
// v = (y - y0) / h - j in [0, 1] (h the spacing), triangle 0 is u >= v, triangle 1 is v >= u, and
// the height is the linear (barycentric) interpolation of the triangle's three corners:
//   triangle 0 {(i,j), (i+1,j), (i+1,j+1)}: z = z00 + u (z10 - z00) + v (z11 - z10)
//   triangle 1 {(i,j), (i+1,j+1), (i,j+1)}: z = z00 + v (z01 - z00) + u (z11 - z01)
// A point on an edge or a vertex belongs to every triangle that contains it; it has a height
// when any of them has all its corners.
#include "physics/terrain.hpp"

#include <algorithm>
#include <cmath>

namespace stemdem {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The cell index of grid coordinate g (in spacings from the first vertex), clamped to
// [0, cells - 1]. In double before the cast, so that a far-off or infinite coordinate cannot
// overflow the int.
int clamped_cell(double g, int cells) {
  return static_cast<int>(std::clamp(std::floor(g), 0.0, static_cast<double>(cells - 1)));
}

// Height on triangle `k` of cell (i, j) at local coordinates (u, v); NaN when a corner of it has
// no data.
double height_on(const HeightGrid& grid, int i, int j, int k, double u, double v) {
  const double z00 = grid.height_of(i, j), z11 = grid.height_of(i + 1, j + 1);
  if (k == 0) {
    const double z10 = grid.height_of(i + 1, j);
    return z00 + u * (z10 - z00) + v * (z11 - z10);
  }
  const double z01 = grid.height_of(i, j + 1);
  return z00 + v * (z01 - z00) + u * (z11 - z01);
}

}  // namespace

bool triangle_corners(const HeightGrid& grid, std::int32_t triangle, Vec3& a, Vec3& b, Vec3& c) {
  const int cell = triangle / 2;
  const int i = cell % grid.cell_columns(), j = cell / grid.cell_columns();
  a = grid.vertex(i, j);
  if (triangle % 2 == 0) {
    b = grid.vertex(i + 1, j);
    c = grid.vertex(i + 1, j + 1);
  } else {
    b = grid.vertex(i + 1, j + 1);
    c = grid.vertex(i, j + 1);
  }
  return !std::isnan(a.z()) && !std::isnan(b.z()) && !std::isnan(c.z());
}

double surface_height(const HeightGrid& grid, double x, double y) {
  const double gx = (x - grid.x0) / grid.spacing, gy = (y - grid.y0) / grid.spacing;
  // Negated so that NaN coordinates are outside too.
  if (!(gx >= 0.0 && gx <= grid.cell_columns() && gy >= 0.0 && gy <= grid.cell_rows())) return kNaN;
  const int i = clamped_cell(gx, grid.cell_columns()), j = clamped_cell(gy, grid.cell_rows());
  const double u = gx - i, v = gy - j;
  const double z = height_on(grid, i, j, u >= v ? 0 : 1, u, v);
  if (!std::isnan(z)) return z;
  // Over a hole, unless the point is on an edge or vertex that a complete triangle shares: try
  // every triangle of the (up to four) cells whose closure holds the point.
  for (int jj = std::max(0, j - (v == 0.0 ? 1 : 0)); jj <= j + (v == 1.0 ? 1 : 0); ++jj) {
    if (jj >= grid.cell_rows()) continue;
    for (int ii = std::max(0, i - (u == 0.0 ? 1 : 0)); ii <= i + (u == 1.0 ? 1 : 0); ++ii) {
      if (ii >= grid.cell_columns()) continue;
      const double uu = gx - ii, vv = gy - jj;
      for (int k = 0; k < 2; ++k) {
        if ((k == 0 && uu < vv) || (k == 1 && vv < uu)) continue;
        const double zk = height_on(grid, ii, jj, k, uu, vv);
        if (!std::isnan(zk)) return zk;
      }
    }
  }
  return kNaN;
}

bool has_missing_data_near(const HeightGrid& grid, double x, double y, double half_width) {
  const Vec3 lower(x - half_width, y - half_width, 0.0), upper(x + half_width, y + half_width, 0.0);
  // Negated so that NaN coordinates count as outside.
  if (!(lower.x() >= grid.x0 && upper.x() <= grid.x_max() && lower.y() >= grid.y0 &&
        upper.y() <= grid.y_max()))
    return true;
  const CellRange cells = cells_under(grid, lower, upper);
  for (int j = cells.j_lo; j <= cells.j_hi + 1; ++j)
    for (int i = cells.i_lo; i <= cells.i_hi + 1; ++i)
      if (std::isnan(grid.height_of(i, j))) return true;
  return false;
}

CellRange cells_under(const HeightGrid& grid, const Vec3& lower, const Vec3& upper) {
  CellRange out;  // empty
  // Negated so that NaN bounds give an empty range.
  if (!(upper.x() >= grid.x0 && lower.x() <= grid.x_max() && upper.y() >= grid.y0 &&
        lower.y() <= grid.y_max()))
    return out;
  out.i_lo = clamped_cell((lower.x() - grid.x0) / grid.spacing, grid.cell_columns());
  out.i_hi = clamped_cell((upper.x() - grid.x0) / grid.spacing, grid.cell_columns());
  out.j_lo = clamped_cell((lower.y() - grid.y0) / grid.spacing, grid.cell_rows());
  out.j_hi = clamped_cell((upper.y() - grid.y0) / grid.spacing, grid.cell_rows());
  return out;
}

}  // namespace stemdem
