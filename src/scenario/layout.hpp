#pragma once
// The layout generator of [[structures]] (docs/scenario.md): expands each structure into plain
// [[stems]], [[anchors]], [[cables]] and [[bodies]] entries, so that compile(), the run and the
// outputs see ordinary entries (and the expanded scenario can be written out and run as is).
//
// kind = "felled_logs". Horizontal frame at `position`: d the downhill unit vector (given, or the
// ground's steepest descent there), c = z x d the contour direction (to the left looking
// downhill), the log axis a = cos(angle) c + sin(angle) d from the log's start (butt) to its end.
// Log i (1 = the lowest) has its centre over position - (i - 1) spacing d. Its nodes rest on the
// ground: node k over the horizontal point u_k a from the centre needs its centre at least at the
// resting height g_k, the lowest z where its sphere (radius r_k) does not overlap the ground
//   plane (unit normal n, n_z > 0):  g = z_plane(x, y) + r / n_z
//   terrain:  the lowest z above the surface where the distance to every triangle is >= r.
// The axis z(u) = z0 + b u is the lowest straight line above every (u_k, g_k) at the log's mass
// centre u_c (frustum centroid): the edge of the upper convex hull of the points over u_c, where a
// straight log comes to rest on two points that straddle its mass centre. Its horizontal extent
// L cos(atan b) depends on b, so b is iterated to a fixed point; z0 is then the largest of
// g_k - b u_k, so that no node overlaps the ground and at least one touches it.
// Stumps (vertical) stand on the downhill side of their log, touching it: the horizontal distance
// delta from the foot F (offset o along the axis) to the stump axis is the smallest with
// sqrt(delta^2 + e_k^2) >= r_bond,k + r_stump for every log segment k (e_k the horizontal distance
// along the axis from F to segment k): the distance between a vertical line and any segment is
// the horizontal distance to its projection. An anchored stump is a stem from its base node (its
// sphere resting on the ground) to stump_height above the ground, with an [[anchors]] entry at
// node 0; a rigid one a fixed cylinder from stump_diameter / 2 below the ground to stump_height
// above it. attachment = "cable" ties each log end to its nearest stump with a [[cables]] entry
// (rest length: the initial distance); "pin" with a bilateral one (a link, pushing too).
#include <cstddef>
#include <optional>

#include "physics/terrain.hpp"
#include "scenario/spec.hpp"

namespace stemdem {

// The spec with every [[structures]] entry replaced by the entries it generates (appended after
// the spec's own, structure by structure: per log the log, then its stumps). Names:
// <name>_log<i> (i = 1 the lowest), <name>_stump<i>_<j> (stump j of log i, from the log's start).
// InputError naming the structure's key when it cannot be laid out.
ScenarioSpec expand_structures(const ScenarioSpec& spec);

// The terrain body's grid read from its file and moved by its position (compile() and the layout
// read it alike). A file that cannot be read is reported at bodies[index].grid.
HeightGrid read_terrain_grid(const BodySpec& body, std::size_t index);

// The ground a structure lies on: a plane or a terrain.
struct LayoutGround {
  std::optional<HeightGrid> grid;    // terrain
  Vec3 point = Vec3::Zero();         // plane: a point [m]
  Vec3 normal = Vec3::UnitZ();       // plane: unit normal, pointing up
};

// Height [m] of the ground surface at (x, y); NaN off the grid or over a hole.
double ground_height(const LayoutGround& ground, double x, double y);
// The resting height [m]: the lowest z of the centre of a sphere of radius r [m] over (x, y)
// that does not overlap the ground (see the header). NaN where the ground has no height.
double resting_height(const LayoutGround& ground, double x, double y, double r);

}  // namespace stemdem
