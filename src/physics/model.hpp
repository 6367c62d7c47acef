#pragma once
// The compiled, immutable model: flat arrays of nodes and bonds (ids are indices), boundary
// conditions, loads and run settings. Built once by scenario/compile (or by append_stem in tests);
// a step never changes it. The mutable side is State (state.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "core/piecewise_linear.hpp"
#include "core/types.hpp"
#include "physics/anchor.hpp"
#include "physics/body.hpp"
#include "physics/clump.hpp"
#include "physics/contact_law.hpp"
#include "physics/terrain.hpp"
#include "physics/trilinear.hpp"

namespace stemdem {

// Material of a stem, with every default resolved. SI units.
struct StemMaterial {
  double youngs_modulus = 0.0;        // E [Pa]
  double shear_modulus = 0.0;         // G [Pa]
  double density = 0.0;               // rho [kg/m^3]
  double modulus_of_rupture = 0.0;    // MOR [Pa]
  double elastic_limit = 0.0;         // sigma_el [Pa]
  double alpha_nl = 0.0;              // k_NL / k_Elast
  double alpha_unld = 1.0;            // k_Unld / k_Elast
  double shear_factor = 0.89;         // kappa
  double damping_normal = 0.0;        // fractions of critical damping, per bond mode
  double damping_shear = 0.0;
  double damping_twist = 0.0;
  double damping_bending = 0.0;
};

struct StemGeometry {
  Vec3 start = Vec3::Zero();  // [m]
  Vec3 end = Vec3::UnitX();   // [m]
  double base_radius = 0.0;   // [m] at start
  double top_radius = 0.0;    // [m] at end
  int segments = 1;
};

struct BondParams {
  NodeIndex node_i = 0;
  NodeIndex node_j = 0;
  double rest_length = 0.0;  // l0 [m]
  double radius = 0.0;       // r [m], mean of the two node radii
  double k_normal = 0.0;     // E A / l0 [N/m]
  double k_shear = 0.0;      // kappa G A / l0 [N/m]
  double k_twist = 0.0;      // G J / l0 [N·m/rad]
  TrilinearParams bending;   // k_Elast = E I / l0 ...
  double c_normal = 0.0;     // viscous coefficients [N·s/m], [N·m·s/rad]
  double c_shear = 0.0;
  double c_twist = 0.0;
  double c_bending = 0.0;
};

struct StemInfo {
  std::string name;
  NodeIndex first_node = 0;
  int node_count = 0;
  BondIndex first_bond = 0;
  int bond_count = 0;
  double length = 0.0;  // [m]
  StemMaterial material;
};

// A prescribed motion of one world DOF of a node: position = initial + displacement(t).
struct PrescribedMotion {
  NodeIndex node = 0;
  Dof dof = Dof::X;
  bool from_velocity = false;  // history is a velocity, integrated exactly
  PiecewiseLinear history;     // [m], [rad] or [m/s], [rad/s]
  double displacement(double t) const { return from_velocity ? history.integral(t) : history(t); }
};

struct PointLoad {
  NodeIndex node = 0;
  Vec3 force = Vec3::Zero();   // [N]
  Vec3 moment = Vec3::Zero();  // [N·m]
  bool ramped = false;
  PiecewiseLinear ramp;        // multiplier
  double factor(double t) const { return ramped ? ramp(t) : 1.0; }
};

// A node with blocked or prescribed DOFs. motion[d] is an index into Model::motions or -1.
struct ConstrainedNode {
  NodeIndex node = 0;
  std::uint8_t mask = 0;  // bit d set: DOF d is constrained (fixed or prescribed)
  std::int32_t motion[kDofCount] = {-1, -1, -1, -1, -1, -1};
  bool has_rotation_constraint() const { return (mask & 0b111000) != 0; }
};

// Root-soil anchorage of a node (physics/anchor.hpp): while intact it holds the node's
// translations and resists its rotation from node_initial_orientation; at release it lets go.
struct AnchorParams {
  NodeIndex node = 0;
  AnchorLaw law;
};

// A cable: an axial spring acting in tension only, F = k (d - L0) for d > L0, between a node and
// another node or a fixed point; it breaks, once, when F reaches breaking_force.
struct CableParams {
  NodeIndex node = 0;
  NodeIndex to_node = -1;                // the other end's node, or -1: the fixed point
  Vec3 anchor_point = Vec3::Zero();      // [m] the fixed end (to_node < 0)
  double stiffness = 0.0;                // k = E A / L [N/m]
  double breaking_force = 0.0;           // [N]
  double rest_length = 0.0;              // L0 [m]
  bool bilateral = false;                // pushes too: F = k (d - L0) either way
};

struct Model {
  // Nodes (flat arrays, one entry per node).
  std::vector<double> node_mass;                // [kg]
  std::vector<double> node_inertia_axial;       // [kg·m^2] about the stem axis (body x)
  std::vector<double> node_inertia_transverse;  // [kg·m^2] about body y and z
  std::vector<double> node_radius;              // [m]
  std::vector<Vec3> node_initial_position;      // [m]
  std::vector<Quat> node_initial_orientation;   // body -> world; body x along the stem
  std::vector<StemIndex> node_stem;
  std::vector<double> node_inv_mass;                // 1 / mass, and inverse inertias: the
  std::vector<double> node_inv_inertia_axial;       // step multiplies, it never divides
  std::vector<double> node_inv_inertia_transverse;

  std::vector<BondParams> bonds;
  std::vector<StemInfo> stems;

  std::vector<ConstrainedNode> constrained_nodes;
  std::vector<PrescribedMotion> motions;
  std::vector<PointLoad> loads;
  std::vector<AnchorParams> anchors;
  std::vector<CableParams> cables;

  // Rigid bodies and contacts.
  std::vector<BodyParams> bodies;
  std::vector<Vec3> body_initial_position;            // [m] centre (of mass, for a free body)
  std::vector<Quat> body_initial_orientation;         // body (principal) frame -> world
  std::vector<Vec3> body_sphere_offset;               // [m] clump spheres' centres, body frame
  std::vector<double> body_sphere_radius;             // [m]
  std::vector<HeightGrid> terrains;                   // of the terrain bodies, world frame
  std::vector<PiecewiseLinear> body_velocity_histories;  // [m/s] of kinematic bodies
  std::vector<std::string> contact_materials;          // index = contact material id
  std::vector<std::int32_t> stem_contact_material;     // per stem
  std::vector<ContactLaw> contact_laws;
  std::vector<std::int32_t> contact_law_of_pair;       // [a * materials + b]: law index or -1
  double contact_margin = 0.0;                         // [m] added to boxes (none needed: dt small)

  int body_count() const { return static_cast<int>(bodies.size()); }
  // Contact colliders of the bodies: one per body, but one per sphere of a clump; collider k of
  // body b is body_first_collider[b] + k (body_collider_count() in all).
  std::vector<std::int32_t> body_first_collider;
  std::vector<std::int32_t> collider_body;  // the inverse: body of each body collider
  int body_collider_count() const { return static_cast<int>(collider_body.size()); }
  // Law index between two contact materials, -1 when they do not touch.
  std::int32_t law_between(std::int32_t a, std::int32_t b) const {
    if (contact_laws.empty()) return -1;
    return contact_law_of_pair[static_cast<std::size_t>(a) * contact_materials.size() +
                               static_cast<std::size_t>(b)];
  }

  Vec3 gravity = Vec3(0.0, 0.0, -9.81);  // [m/s^2]
  double local_damping = 0.0;            // Cundall lambda
  bool has_bond_damping = false;
  double time_step = 0.0;                // [s]

  int node_count() const { return static_cast<int>(node_mass.size()); }
  int bond_count() const { return static_cast<int>(bonds.size()); }
};

// Adds a straight stem (nodes, bonds, masses, inertias) to the model; returns its index.
// Node frames: body x along the axis, body z as close to world Z as the axis allows.
StemIndex append_stem(Model& model, const std::string& name, const StemGeometry& geometry,
                      const StemMaterial& material);

// Adds a rigid body at `position` (its centre of mass when it is free) turned by `orientation`
// (body frame -> world) with its colliders; a clump's `spheres` are in the body frame. Returns its
// index. params.first_sphere and sphere_count are set here.
int append_body(Model& model, BodyParams params, const Vec3& position, const Quat& orientation,
                const std::vector<ClumpSphere>& spheres = {});

// Stiffnesses and strengths of a segment of radius r and length l0 (the viscous coefficients
// need the node masses and are set by append_stem).
BondParams make_bond_params(const StemMaterial& m, double radius, double rest_length);

// The orientation whose body x is `axis` and whose body z is as close to world Z as possible.
Quat frame_along(const Vec3& axis);

}  // namespace stemdem
