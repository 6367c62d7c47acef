#pragma once
// Rigid bodies: spheres and clumps of spheres (rock blocks, impactors), planes (ground, slopes),
// height-grid terrains (physics/terrain.hpp) and cylinders (test supports, press noses, drop
// weights). Flat arrays in the Model, like the nodes.
//
// A free body with rotational inertia turns about its centre of mass: its orientation maps the
// principal frame of its inertia tensor (body frame) to the world, its angular momentum is kept in
// the world frame (State::body_angular_momentum) and omega = R diag(1/I) R^T L (docs/model.md,
// "Rigid rocks").
#include <cstdint>
#include <string>

#include "core/piecewise_linear.hpp"
#include "core/types.hpp"

namespace stemdem {

enum class BodyShape : std::uint8_t { Sphere, Plane, Cylinder, Clump, Terrain };

// free: integrated under gravity and contact forces (blocked DOFs allowed: translations of any
// body, rotations of a sphere);
// kinematic: fixed, or translated along prescribed velocity histories; it takes any force.
struct BodyParams {
  bool rotates() const { return free && inertia.x() > 0.0; }
  std::string name;
  BodyShape shape = BodyShape::Sphere;
  double radius = 0.0;               // [m] sphere, cylinder; clump: of its bounding sphere
  double length = 0.0;               // [m] cylinder, along its axis
  Vec3 axis = Vec3::UnitZ();         // plane: unit normal; cylinder: unit axis (fixed in time)
  double mass = 0.0;                 // [kg] free bodies
  // [kg·m^2] principal moments (sphere 2/5 m R^2 each; zero: the body does not turn, as a free
  // cylinder, whose rotation is blocked)
  Vec3 inertia = Vec3::Zero();
  // Clump: its spheres Model::body_sphere_offset/radius[first_sphere, first_sphere + sphere_count)
  // (every other body has one collider of its own and sphere_count 0).
  std::int32_t first_sphere = 0;
  std::int32_t sphere_count = 0;
  std::int32_t terrain = -1;         // terrain: index into Model::terrains
  bool free = false;
  std::uint8_t fixed_mask = 0;       // free bodies: blocked DOFs (bit d = Dof d)
  std::int32_t velocity_history[3] = {-1, -1, -1};  // kinematic: into Model::body_velocity_histories
  std::int32_t material = 0;         // contact material index
};

// Position of a kinematic body at time t: initial + integral of its velocity histories.
inline Vec3 kinematic_displacement(const BodyParams& b, const std::vector<PiecewiseLinear>& histories,
                                   double t) {
  Vec3 d = Vec3::Zero();
  for (int k = 0; k < 3; ++k)
    if (b.velocity_history[k] >= 0) d(k) = histories[static_cast<std::size_t>(b.velocity_history[k])].integral(t);
  return d;
}

}  // namespace stemdem
