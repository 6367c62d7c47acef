// Mass properties of a clump of spheres (the union at a uniform density rho) and preset rocks.
//
// No two spheres overlap (|c_i - c_j| >= r_i + r_j for every pair): closed forms,
//   m_k = rho 4/3 pi r_k^3,  c = sum m_k c_k / m,
//   I = sum [ 2/5 m_k r_k^2 E + m_k (|d_k|^2 E - d_k d_k^T) ],  d_k = c_k - c   (Steiner).
//
// Overlap: the union is integrated over its bounding box. The rows of the grid run along the box's
// longest axis u (the first of the longest when several tie); the cross-section (v, w) is cut into
// n_v x n_w square-ish cells, n cells along its longer side. At each cell's midpoint (v, w) sphere
// k covers the chord u in [u_k - s_k, u_k + s_k], s_k = sqrt(r_k^2 - (v - v_k)^2 - (w - w_k)^2);
// the chords are sorted by their start and merged, and the union's row is integrated exactly in u:
//   int du = b - a,  int u du = (b^2 - a^2) / 2,  int u^2 du = (b^3 - a^3) / 3  per merged piece.
// The midpoint rule in (v, w) then gives the volume, the first moments and the second moments
// (about the box centre, which keeps the sums well scaled); the tensor about the centre of mass is
//   C = S2 - V c c^T,  I = rho (tr(C) E - C).
// Exact along u, the rule's error comes from the cross-section alone, where a chord length falls
// to zero like a square root at a sphere's rim, and it wanders with the grid's phase against the
// rims (a lattice effect): two resolutions can agree by chance. So n starts at kClumpStartVoxels
// and doubles until two doublings in a row change the volume by less than kClumpVolumeTolerance
// (relative), at most kClumpMaxVoxels. A single sphere then ends at n = 512 within 1e-6 of
// 4/3 pi r^3 and 2/5 m r^2 (the requirement is 1e-3: tests/test_clump.cpp). A plane q1 = const
// selects the spheres it cuts and the range of q2 cells each can cover (sorted, swept), so a row
// visits only nearby spheres. The loops run in a fixed order on one thread: the same input gives
// the same bits.
//
// Principal axes: Eigen::SelfAdjointEigenSolver (ascending moments). Each axis is signed so that
// its component of largest magnitude (the first such) is positive; if the three then form a
// left-handed frame, the third is reversed (det = +1).
//
// Presets (centred at the origin, the block's axes along x, y, z; semi-axes / half-sides a, b, c):
//   elongated (a >= b >= c): a row of spheres on the x axis inscribed in the spheroid of semi-axes
//     (a, c, c), which lies inside the ellipsoid (a, b, c). A sphere centred at x0 on the axis of
//     the ellipse x^2/a^2 + z^2/c^2 = 1 touches it with radius c sqrt(1 - x0^2 / (a^2 - c^2)) for
//     |x0| <= a - c^2/a, and the end spheres sit at x0 = +-(a - c^2/a) with the tip's radius of
//     curvature c^2/a, touching x = +-a. From x0 = 0 (radius c) the centres step outwards by
//     kElongatedStep times the current radius (neighbours overlap by the smaller radius at least)
//     up to the end sphere; the row is mirrored to -x. A sphere cannot be flattened, so the union
//     is round in y-z: it reaches y = +-c, not +-b.
//   platy (c <= a, c <= b): one layer at z = 0 of spheres of radius c, centres on a grid over
//     [-(a-c), a-c] x [-(b-c), b-c] spaced at most kPlatySpacing c apart: the union touches
//     x = +-a, y = +-b, z = +-c.
//   box: spheres of radius r = min(a, b, c) / kBoxRadiusDivisor, centres on a grid over
//     [-(a-r), a-r] x [-(b-r), b-r] x [-(c-r), c-r] spaced at most kBoxSpacing r apart: the union
//     touches the six faces and misses the box's edges, corners and the scallops between the
//     spheres' caps on the faces: about 0.88 of the box's volume for a cube, more for a flat or
//     long box (0.93 for half-sides 3, 2, 1, with 935 spheres). The edges set the divisor: each
//     misses (1 - pi/4) r^2 of its section, 16 % of a cube's volume at r = a/2.
#include "physics/clump.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace stemdem {
namespace {

constexpr double kPi = std::numbers::pi;
// Centre spacing of the elongated row, in units of the radius of the sphere stepped from.
constexpr double kElongatedStep = 1.0;
// Largest centre spacing of the platy layer, in units of c.
constexpr double kPlatySpacing = 1.0;
// Box preset: sphere radius = the smallest half-side / kBoxRadiusDivisor; largest centre spacing
// in units of that radius.
constexpr double kBoxRadiusDivisor = 3.0;
constexpr double kBoxSpacing = 1.0;

void check_input(const std::vector<ClumpSphere>& spheres, double density) {
  if (spheres.empty()) throw std::invalid_argument("clump: got no spheres, expected at least one");
  if (!(density > 0.0) || !std::isfinite(density))
    throw std::invalid_argument(
        fmt::format("clump: got density {} kg/m^3, expected a finite value > 0", density));
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    const ClumpSphere& s = spheres[k];
    if (!(s.radius > 0.0) || !std::isfinite(s.radius))
      throw std::invalid_argument(fmt::format(
          "clump: sphere {} has radius {} m, expected a finite value > 0", k, s.radius));
    if (!s.centre.allFinite())
      throw std::invalid_argument(
          fmt::format("clump: sphere {} has centre ({}, {}, {}) m, expected finite coordinates", k,
                      s.centre.x(), s.centre.y(), s.centre.z()));
  }
}

bool any_overlap(const std::vector<ClumpSphere>& spheres) {
  for (std::size_t i = 0; i < spheres.size(); ++i)
    for (std::size_t j = i + 1; j < spheres.size(); ++j)
      if ((spheres[i].centre - spheres[j].centre).norm() < spheres[i].radius + spheres[j].radius)
        return true;
  return false;
}

ClumpMassProperties exact_properties(const std::vector<ClumpSphere>& spheres, double density) {
  ClumpMassProperties p;
  Vec3 weighted = Vec3::Zero();
  for (const ClumpSphere& s : spheres) {
    const double v = 4.0 / 3.0 * kPi * s.radius * s.radius * s.radius;
    p.volume += v;
    weighted += density * v * s.centre;
  }
  p.mass = density * p.volume;
  p.centre = weighted / p.mass;
  for (const ClumpSphere& s : spheres) {
    const double m = density * 4.0 / 3.0 * kPi * s.radius * s.radius * s.radius;
    const Vec3 d = s.centre - p.centre;
    p.inertia += (0.4 * m * s.radius * s.radius + m * d.squaredNorm()) * Mat3::Identity() -
                 m * d * d.transpose();
  }
  p.exact = true;
  p.voxels_per_axis = 0;
  return p;
}

// Sums of the midpoint rule in the permuted frame (q0 along the rows), about the box centre;
// multiplied by the cell area they are the volume, first and second moments.
struct RowSums {
  double v = 0.0;
  std::array<double, 3> s1{};
  std::array<std::array<double, 3>, 3> s2{};
};

// Sphere data in the permuted frame, relative to the box centre.
struct LocalSphere {
  Vec3 q;
  double r2;
};

// A sphere cut by the plane q1 = const: a disc of radius^2 `rest` [m^2], which can cover the
// rows of q2 cells first_cell..last_cell (a conservative range: the midpoint test decides).
struct Active {
  int first_cell;
  int last_cell;
  int sphere;
  double rest;
};

struct Scratch {
  std::vector<LocalSphere> local;
  std::vector<Active> active;  // the spheres that the current q1 cuts, by first_cell
  std::vector<int> current;    // indices into active: the spheres that may cover the current q2
  std::vector<std::pair<double, double>> chords;  // [m] in q0, of the current row
};

struct Grid {
  std::array<int, 3> axis{};       // axis[i]: the input axis of permuted coordinate i
  Vec3 half = Vec3::Zero();        // [m] half-extents of the box, permuted
  Vec3 box_centre = Vec3::Zero();  // [m] input frame
};

Grid make_grid(const std::vector<ClumpSphere>& spheres, Scratch& scratch) {
  Vec3 lo = spheres[0].centre - Vec3::Constant(spheres[0].radius);
  Vec3 hi = spheres[0].centre + Vec3::Constant(spheres[0].radius);
  for (const ClumpSphere& s : spheres) {
    lo = lo.cwiseMin(s.centre - Vec3::Constant(s.radius));
    hi = hi.cwiseMax(s.centre + Vec3::Constant(s.radius));
  }
  const Vec3 extent = hi - lo;
  Grid g;
  g.box_centre = 0.5 * (lo + hi);
  int u = 0;
  for (int i = 1; i < 3; ++i)
    if (extent[i] > extent[u]) u = i;
  g.axis = {u, (u + 1) % 3, (u + 2) % 3};
  for (int i = 0; i < 3; ++i) g.half[i] = 0.5 * extent[g.axis[i]];
  scratch.local.clear();
  for (const ClumpSphere& s : spheres) {
    const Vec3 d = s.centre - g.box_centre;
    scratch.local.push_back({Vec3(d[g.axis[0]], d[g.axis[1]], d[g.axis[2]]), s.radius * s.radius});
  }
  return g;
}

// The midpoint rule with n cells along the cross-section's longer side; returns the cell area.
double integrate_rows(const Grid& g, int n, Scratch& scratch, RowSums& sums) {
  const double long_side = std::max(g.half[1], g.half[2]);
  const auto cells = [&](double half) {
    return std::max(1, static_cast<int>(std::ceil(n * (half / long_side) - 1e-9)));
  };
  const int n1 = g.half[1] >= g.half[2] ? n : cells(g.half[1]);
  const int n2 = g.half[2] >= g.half[1] ? n : cells(g.half[2]);
  const double h1 = 2.0 * g.half[1] / n1;
  const double h2 = 2.0 * g.half[2] / n2;
  sums = RowSums{};
  for (int j = 0; j < n1; ++j) {
    const double y = -g.half[1] + (j + 0.5) * h1;
    scratch.active.clear();
    for (std::size_t k = 0; k < scratch.local.size(); ++k) {
      const LocalSphere& s = scratch.local[k];
      const double dy = y - s.q[1];
      const double rest = s.r2 - dy * dy;
      if (!(rest > 0.0)) continue;
      // Cell k2's midpoint is inside the disc when |z_k2 - q2| < sqrt(rest).
      const double w = std::sqrt(rest);
      const double lo = std::floor((s.q[2] - w + g.half[2]) / h2 - 0.5);
      const double hi = std::ceil((s.q[2] + w + g.half[2]) / h2 - 0.5);
      scratch.active.push_back({static_cast<int>(std::max(0.0, lo)),
                                static_cast<int>(std::min(n2 - 1.0, hi)), static_cast<int>(k),
                                rest});
    }
    if (scratch.active.empty()) continue;
    std::sort(scratch.active.begin(), scratch.active.end(), [](const Active& l, const Active& r) {
      return l.first_cell != r.first_cell ? l.first_cell < r.first_cell : l.sphere < r.sphere;
    });
    scratch.current.clear();
    std::size_t next = 0;
    for (int k2 = 0; k2 < n2; ++k2) {
      const double z = -g.half[2] + (k2 + 0.5) * h2;
      while (next < scratch.active.size() && scratch.active[next].first_cell <= k2)
        scratch.current.push_back(static_cast<int>(next++));
      std::erase_if(scratch.current, [&](int a) { return scratch.active[a].last_cell < k2; });
      scratch.chords.clear();
      for (int a : scratch.current) {
        const Active& act = scratch.active[a];
        const LocalSphere& s = scratch.local[act.sphere];
        const double dz = z - s.q[2];
        const double rest = act.rest - dz * dz;
        if (rest > 0.0) {
          const double w = std::sqrt(rest);
          scratch.chords.emplace_back(s.q[0] - w, s.q[0] + w);
        }
      }
      if (scratch.chords.empty()) continue;
      // Insertion sort by start: few chords, and a stable fixed order.
      auto& c = scratch.chords;
      for (std::size_t i = 1; i < c.size(); ++i) {
        const std::pair<double, double> key = c[i];
        std::size_t m = i;
        while (m > 0 && c[m - 1].first > key.first) {
          c[m] = c[m - 1];
          --m;
        }
        c[m] = key;
      }
      double l0 = 0.0, l1 = 0.0, l2 = 0.0;
      double a = c[0].first, b = c[0].second;
      const auto close_piece = [&]() {
        l0 += b - a;
        l1 += 0.5 * (b * b - a * a);
        l2 += (b * b * b - a * a * a) / 3.0;
      };
      for (std::size_t i = 1; i < c.size(); ++i) {
        if (c[i].first > b) {
          close_piece();
          a = c[i].first;
          b = c[i].second;
        } else {
          b = std::max(b, c[i].second);
        }
      }
      close_piece();
      sums.v += l0;
      sums.s1[0] += l1;
      sums.s1[1] += y * l0;
      sums.s1[2] += z * l0;
      sums.s2[0][0] += l2;
      sums.s2[1][1] += y * y * l0;
      sums.s2[2][2] += z * z * l0;
      sums.s2[0][1] += y * l1;
      sums.s2[0][2] += z * l1;
      sums.s2[1][2] += y * z * l0;
    }
  }
  return h1 * h2;
}

ClumpMassProperties from_sums(const Grid& g, const RowSums& sums, double area, double density,
                              int n) {
  ClumpMassProperties p;
  p.volume = area * sums.v;
  p.mass = density * p.volume;
  Vec3 cq;
  for (int i = 0; i < 3; ++i) cq[i] = sums.s1[i] / sums.v;
  Mat3 c2;  // second moments about the centre of mass [m^5], permuted frame
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      c2(i, j) = area * sums.s2[i][j] - p.volume * cq[i] * cq[j];
      c2(j, i) = c2(i, j);
    }
  const Mat3 iq = density * (c2.trace() * Mat3::Identity() - c2);
  p.centre = g.box_centre;
  for (int i = 0; i < 3; ++i) {
    p.centre[g.axis[i]] += cq[i];
    for (int j = 0; j < 3; ++j) p.inertia(g.axis[i], g.axis[j]) = iq(i, j);
  }
  p.exact = false;
  p.voxels_per_axis = n;
  return p;
}

ClumpMassProperties integrated_properties(const std::vector<ClumpSphere>& spheres, double density) {
  Scratch scratch;
  scratch.local.reserve(spheres.size());
  scratch.active.reserve(spheres.size());
  scratch.current.reserve(spheres.size());
  scratch.chords.reserve(spheres.size());
  const Grid g = make_grid(spheres, scratch);
  RowSums sums;
  int n = kClumpStartVoxels;
  double area = integrate_rows(g, n, scratch, sums);
  double volume = area * sums.v;
  int stable = 0;  // consecutive doublings that changed the volume by less than the tolerance
  while (n < kClumpMaxVoxels && stable < 2) {
    n *= 2;
    area = integrate_rows(g, n, scratch, sums);
    const double finer = area * sums.v;
    stable = std::abs(finer - volume) < kClumpVolumeTolerance * finer ? stable + 1 : 0;
    volume = finer;
  }
  return from_sums(g, sums, area, density, n);
}

void set_principal(ClumpMassProperties& p) {
  const Mat3 sym = 0.5 * (p.inertia + p.inertia.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat3> solver(sym);
  p.principal_moments = solver.eigenvalues();
  Mat3 axes = solver.eigenvectors();
  for (int col = 0; col < 3; ++col) {
    int largest = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(axes(i, col)) > std::abs(axes(largest, col))) largest = i;
    if (axes(largest, col) < 0.0) axes.col(col) *= -1.0;
  }
  if (axes.determinant() < 0.0) axes.col(2) *= -1.0;
  p.principal_axes = axes;
}

void check_semi_axes(const Vec3& s) {
  if (!(s.array() > 0.0).all() || !s.allFinite())
    throw std::invalid_argument(
        fmt::format("clump preset: got semi-axes ({}, {}, {}) m, expected three finite values > 0",
                    s.x(), s.y(), s.z()));
}

// The number of intervals of grid_line (a double: it may be huge before the count is checked).
double grid_intervals(double extent, double max_spacing) {
  if (!(extent > 0.0)) return 0.0;
  return std::max(1.0, std::ceil(2.0 * extent / max_spacing - 1e-9));
}

// Centres spaced at most max_spacing apart over [-extent, extent], symmetric, in ascending order.
std::vector<double> grid_line(double extent, double max_spacing) {
  if (!(extent > 0.0)) return {0.0};
  const int intervals = static_cast<int>(grid_intervals(extent, max_spacing));
  std::vector<double> xs;
  for (int i = 0; i <= intervals; ++i) xs.push_back(-extent + 2.0 * extent * i / intervals);
  return xs;
}

// The half row of the elongated preset, (x0, r) with x0 >= 0 from the middle out; stops once it
// holds more than max_size entries (for counting them).
std::vector<std::pair<double, double>> elongated_half_row(const Vec3& s, double max_size) {
  const double a = s.x(), c = s.z();
  const double tip = a - c * c / a;  // [m] centre of the end sphere
  if (!(tip > 0.0)) return {};
  const double inscribed2 = a * a - c * c;
  const auto radius = [&](double x0) {
    return c * std::sqrt(std::max(0.0, 1.0 - x0 * x0 / inscribed2));
  };
  std::vector<std::pair<double, double>> half_row{{0.0, c}};
  for (double x0 = 0.0; static_cast<double>(half_row.size()) <= max_size;) {
    const double next = x0 + kElongatedStep * radius(x0);
    // A step that does not move x0 (a radius below its precision) would never reach the tip.
    if (next >= tip || !(next > x0)) {
      half_row.emplace_back(tip, a - tip);
      break;
    }
    half_row.emplace_back(next, radius(next));
    x0 = next;
  }
  return half_row;
}

std::vector<ClumpSphere> elongated(const Vec3& s) {
  const std::vector<std::pair<double, double>> half_row =
      elongated_half_row(s, std::numeric_limits<double>::infinity());
  if (half_row.empty()) return {ClumpSphere{Vec3::Zero(), s.x()}};
  std::vector<ClumpSphere> out;
  for (std::size_t i = half_row.size() - 1; i >= 1; --i)
    out.push_back({Vec3(-half_row[i].first, 0.0, 0.0), half_row[i].second});
  for (const auto& [x0, r] : half_row) out.push_back({Vec3(x0, 0.0, 0.0), r});
  return out;
}

std::vector<ClumpSphere> platy(const Vec3& s) {
  const double c = s.z();
  const std::vector<double> xs = grid_line(s.x() - c, kPlatySpacing * c);
  const std::vector<double> ys = grid_line(s.y() - c, kPlatySpacing * c);
  std::vector<ClumpSphere> out;
  for (double y : ys)
    for (double x : xs) out.push_back({Vec3(x, y, 0.0), c});
  return out;
}

std::vector<ClumpSphere> box(const Vec3& s) {
  const double r = s.minCoeff() / kBoxRadiusDivisor;
  const std::vector<double> xs = grid_line(s.x() - r, kBoxSpacing * r);
  const std::vector<double> ys = grid_line(s.y() - r, kBoxSpacing * r);
  const std::vector<double> zs = grid_line(s.z() - r, kBoxSpacing * r);
  std::vector<ClumpSphere> out;
  for (double z : zs)
    for (double y : ys)
      for (double x : xs) out.push_back({Vec3(x, y, z), r});
  return out;
}

}  // namespace

ClumpMassProperties clump_mass_properties(const std::vector<ClumpSphere>& spheres, double density) {
  check_input(spheres, density);
  ClumpMassProperties p = any_overlap(spheres) ? integrated_properties(spheres, density)
                                               : exact_properties(spheres, density);
  set_principal(p);
  return p;
}

ClumpMassProperties clump_mass_properties_integrated(const std::vector<ClumpSphere>& spheres,
                                                     double density) {
  check_input(spheres, density);
  ClumpMassProperties p = integrated_properties(spheres, density);
  set_principal(p);
  return p;
}

double clump_preset_sphere_count(ClumpPreset preset, const Vec3& s, double cap) {
  switch (preset) {
    case ClumpPreset::Elongated: {
      const double half = static_cast<double>(elongated_half_row(s, cap).size());
      return half == 0.0 ? 1.0 : 2.0 * half - 1.0;
    }
    case ClumpPreset::Platy: {
      const double c = s.z();
      return (grid_intervals(s.x() - c, kPlatySpacing * c) + 1.0) *
             (grid_intervals(s.y() - c, kPlatySpacing * c) + 1.0);
    }
    case ClumpPreset::Box: {
      const double r = s.minCoeff() / kBoxRadiusDivisor;
      double count = 1.0;
      for (int d = 0; d < 3; ++d) count *= grid_intervals(s(d) - r, kBoxSpacing * r) + 1.0;
      return count;
    }
  }
  return 0.0;
}

std::vector<ClumpSphere> clump_preset(ClumpPreset preset, const Vec3& semi_axes) {
  check_semi_axes(semi_axes);
  const double a = semi_axes.x(), b = semi_axes.y(), c = semi_axes.z();
  // Checked before the order of the axes: a wrong order gives no count to check.
  const bool ordered = preset == ClumpPreset::Elongated ? a >= b && b >= c
                       : preset == ClumpPreset::Platy   ? c <= a && c <= b
                                                        : true;
  if (ordered && clump_preset_sphere_count(preset, semi_axes) > kMaxPresetSpheres)
    throw std::invalid_argument(fmt::format(
        "clump preset: got semi-axes ({}, {}, {}) m, more than {} spheres: expected a block "
        "less elongated or less flat",
        a, b, c, kMaxPresetSpheres));
  switch (preset) {
    case ClumpPreset::Elongated:
      if (!(a >= b && b >= c))
        throw std::invalid_argument(fmt::format(
            "clump preset elongated: got semi-axes ({}, {}, {}) m, expected a >= b >= c", a, b, c));
      return elongated(semi_axes);
    case ClumpPreset::Platy:
      if (!(c <= a && c <= b))
        throw std::invalid_argument(fmt::format(
            "clump preset platy: got half-sides ({}, {}, {}) m, expected c <= a and c <= b", a, b,
            c));
      return platy(semi_axes);
    case ClumpPreset::Box:
      return box(semi_axes);
  }
  throw std::invalid_argument("clump preset: unknown preset");
}

}  // namespace stemdem
