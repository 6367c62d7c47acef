#pragma once
// Rigid bodies: spheres (rock blocks, impactors), planes (ground, slopes) and cylinders (test
// supports, press noses, drop weights). Flat arrays in the Model, like the nodes.
#include <cstdint>
#include <string>

#include "core/piecewise_linear.hpp"
#include "core/types.hpp"

namespace stemdem {

enum class BodyShape : std::uint8_t { Sphere, Plane, Cylinder };

// free: integrated under gravity and contact forces (isotropic inertia; blocked DOFs allowed);
// kinematic: fixed, or translated along prescribed velocity histories; it takes any force.
struct BodyParams {
  std::string name;
  BodyShape shape = BodyShape::Sphere;
  double radius = 0.0;               // [m] sphere, cylinder
  double length = 0.0;               // [m] cylinder, along its axis
  Vec3 axis = Vec3::UnitZ();         // plane: unit normal; cylinder: unit axis (fixed in time)
  double mass = 0.0;                 // [kg] free bodies
  double inertia = 0.0;              // [kg·m^2] isotropic (sphere 2/5 m R^2; cylinder: rotation blocked)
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
