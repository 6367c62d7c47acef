#pragma once
// Mass properties of a rigid clump: the union of overlapping spheres at a uniform density.
//
// Spheres that do not overlap: exact, each sphere m_k = rho 4/3 pi r_k^3, I_k = 2/5 m_k r_k^2 about
// its centre, moved to the common centre of mass by the parallel-axis theorem (Steiner).
// Overlapping spheres: a deterministic midpoint-rule integration over a voxel grid covering the
// union's bounding box, fine enough that a single sphere's tensor is within 1e-3 of 2/5 m r^2
// (the grid is refined until the union's volume is stable; its resolution is returned).
// Principal axes: Eigen's SelfAdjointEigenSolver on the tensor about the centre, eigenvalues in
// ascending order, axes as a right-handed rotation.
// (The integration method and the presets' construction: the header comment of clump.cpp.)
#include <vector>

#include "core/types.hpp"

namespace stemdem {

struct ClumpSphere {
  Vec3 centre = Vec3::Zero();  // [m]
  double radius = 0.0;         // [m] > 0
};

struct ClumpMassProperties {
  double volume = 0.0;                      // [m^3] of the union
  double mass = 0.0;                        // [kg]
  Vec3 centre = Vec3::Zero();               // [m] centre of mass, in the frame of the input
  Mat3 inertia = Mat3::Zero();              // [kg·m^2] about the centre, input frame axes
  Vec3 principal_moments = Vec3::Zero();    // [kg·m^2] ascending
  // Columns: the principal axes in the input frame (right-handed): a vector in the principal
  // frame p maps to principal_axes * p in the input frame.
  Mat3 principal_axes = Mat3::Identity();
  bool exact = false;                       // true: no overlap, closed forms
  int voxels_per_axis = 0;                  // grid resolution used (0 when exact)
};

// Mass properties of the union at `density` [kg/m^3] > 0. Throws std::invalid_argument for an
// empty list or a radius <= 0 (the scenario checks these first, with a key and a file), and for a
// density <= 0 or a value that is not finite.
ClumpMassProperties clump_mass_properties(const std::vector<ClumpSphere>& spheres, double density);

// The grid of the integration (rows along the bounding box's longest side, integrated exactly):
// it starts at kClumpStartVoxels cells along the longer side of the cross-section and doubles
// until two doublings in a row change the union's volume by less than kClumpVolumeTolerance
// (relative), at most kClumpMaxVoxels cells.
inline constexpr int kClumpStartVoxels = 32;
inline constexpr int kClumpMaxVoxels = 512;
inline constexpr double kClumpVolumeTolerance = 1e-4;

// The same by the integration whether or not the spheres overlap (exact = false): the check of
// the integration against the closed forms. Throws as clump_mass_properties does.
ClumpMassProperties clump_mass_properties_integrated(const std::vector<ClumpSphere>& spheres,
                                                     double density);

// Preset rock shapes, spheres in a frame centred at the origin with the block's axes along x, y, z:
//   elongated: an ellipsoid of semi-axes a >= b >= c approximated by a row of overlapping spheres
//              along x whose radii follow the ellipsoid's section;
//   platy:     a flat block, a layer of overlapping spheres in x-y;
//   box:       a rectangular block of half-sides a, b, c, filled by overlapping spheres on a grid.
// The union lies within the given semi-axes / half-sides and touches them (elongated: a sphere
// cannot be flattened, so the row is inscribed in the spheroid of semi-axes a, c, c: it touches
// x = +-a and z = +-c, and reaches y = +-c only, short of b when b > c).
// Throws std::invalid_argument for a semi-axis <= 0 (or not finite), for elongated unless
// a >= b >= c, for platy unless c <= a and c <= b, and for more than kMaxPresetSpheres spheres.
enum class ClumpPreset { Elongated, Platy, Box };
std::vector<ClumpSphere> clump_preset(ClumpPreset preset, const Vec3& semi_axes);

// The most spheres a preset may build: the count grows with the block's proportions (an
// elongated row with a / c, a platy layer with a b / c^2, a box with its sides over its smallest),
// and a block of 1e308 x 0.6 x 0.6 m would never be built. Far above any rock's.
inline constexpr double kMaxPresetSpheres = 20000.0;
// The number of spheres clump_preset builds, counted without building them; above `cap` it
// returns a number > cap (not the count). Valid semi-axes (as clump_preset wants) only.
double clump_preset_sphere_count(ClumpPreset preset, const Vec3& semi_axes,
                                 double cap = kMaxPresetSpheres);

}  // namespace stemdem
