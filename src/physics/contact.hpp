#pragma once
// Contact detection and contact forces between stem segments, stem nodes and rigid bodies.
//
// Colliders: every live stem segment is a capsule (its axis between its two nodes, the segment
// radius); a stem node whose bonds are all broken is a sphere; sphere and cylinder bodies are
// capsules too (a sphere's axis is a point), and so is each sphere of a clump (the spheres of one
// clump never touch each other); planes are half-spaces; terrains are height grids. A stem node touches planes as
// a sphere of the node radius (the deepest point of a capsule on a plane is an end).
// Broad phase: sort and sweep of the colliders' boxes along x (insertion sort, nearly sorted from
// step to step: linear in the number of colliders) and a pass of nodes and spheres over planes.
// Narrow phase: closest points of the two axes; overlap r_a + r_b - distance. The force on a
// segment is shared by its two nodes by the barycentric position of the contact, with the moment
// of the force about the axis (the tangential part) shared the same way.
// Never in contact: two segments of one stem with only live bonds between them (the stem is in
// one piece there), two kinematic bodies, materials without a contact law.
#include "physics/model.hpp"
#include "physics/state.hpp"

namespace stemdem {

// The contact stages of a step, in this order (step.cpp runs them when the model has contact
// laws, after zeroing State::body_contact_force). dt_work: the step the dissipations are taken
// over (0 at the start).
// broad_phase: free nodes, the boxes of the live colliders, their sort along x and the sweep: the
// candidate pairs (StepWorkspace::contacts.candidates).
void broad_phase(const Model& model, State& state);
// narrow_phase: the candidates that touch: their laws, forces and torques on nodes and bodies,
// contact energies; starts the new contact set.
void narrow_phase(const Model& model, State& state, double dt_work);
// planes: every stem node (a sphere of the node radius) and sphere body against every plane.
void planes(const Model& model, State& state, double dt_work);
// terrain: every stem node (a sphere of the node radius, as on planes) and every sphere of a free
// body against the triangles of the terrain cells under it: one contact per patch (contact.cpp).
void terrain(const Model& model, State& state, double dt_work);
// release: contacts that ended give up what their springs still held; the new set becomes
// State::contacts.active and its stored energy the ledger's contact_elastic.
void release(const Model& model, State& state, double dt_work);

// What a collider id is (for outputs).
enum class ColliderKind : std::uint8_t { Segment, Node, Body };
struct ColliderRef {
  ColliderKind kind;
  std::int32_t index;  // bond, node or body index
  std::int32_t piece;  // body: which of its colliders (a clump's sphere), else 0
};
ColliderRef collider_ref(const Model& model, ColliderId id);
// The first (for most bodies the only) collider of body `body`; a clump's spheres follow it.
ColliderId first_collider_of_body(const Model& model, int body);

// Largest contact stiffness term omega^2 [rad^2/s^2] the contact laws can add to the stability
// bound (stiffness over the lightest mass it can act on).
double contact_omega_squared(const Model& model);

// Steps that resolve the impacts of free bodies (rocks, drop weights): a contact of a free body of
// mass m under a law of stiffness k lasts about T = pi sqrt(m / k), half a period of its spring,
// and the automatic time step is at most T / kStepsPerContact. Without a stem to set a finer step,
// the stability bound alone gives a rock about 14 steps per contact, which leaves the dashpot's
// first-order errors at several per cent of an impact's energy and restitution (docs/model.md,
// section 10). (Stems' own contacts are resolved by the step their bonds need.)
inline constexpr double kStepsPerContact = 200.0;
double contact_resolution_time_step(const Model& model);  // [s]; infinity without free bodies

}  // namespace stemdem
