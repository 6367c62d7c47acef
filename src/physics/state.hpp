#pragma once
// The mutable state of a run, in two parts:
//   State          what a run needs to continue bit-identically: what a checkpoint stores;
//   StepWorkspace  what a step fills before it reads it (State::workspace): scratch arrays and
//                  the caches of the last step, not stored, rebuilt by the next step.
// Flat arrays indexed like the Model's.
#include <array>
#include <cstdint>
#include <vector>

#include "core/types.hpp"
#include "physics/contact_state.hpp"
#include "physics/anchor.hpp"
#include "physics/model.hpp"
#include "physics/trilinear.hpp"

namespace stemdem {

// Per-bond state: the trilinear bending state plus what was last computed (for output). The last
// computed forces stay here, not in the workspace: bonds.csv and the ParaView frames read them,
// and a resumed run with no step left to take (a checkpoint written at the end) writes them from
// the checkpoint.
struct BondState {
  BendingState bending;
  Vec2 theta_bending = Vec2::Zero();  // [rad] last relative bending rotation (bond frame y, z)
  double normal_force = 0.0;          // [N] tension positive, elastic + viscous
  Vec2 shear_force = Vec2::Zero();    // [N] bond frame y, z
  double twist_moment = 0.0;          // [N·m]
  double axial_strain = 0.0;          // [-] u_x / l0
  double broken_time = -1.0;          // [s], -1 while intact
};

// Per-anchor state (same order as Model::anchors): the law's state plus what the outputs read.
struct AnchorState {
  AnchorLawState law;
  Vec3 reaction_force = Vec3::Zero();  // [N] what holds the node's translations (0 once released)
  double peak_moment = 0.0;            // [N·m] largest |M| of the overturning moment so far
  double peak_rotation = 0.0;          // [rad] largest |phi_o| so far
  double yield_time = -1.0;            // [s] first yield, -1: never
  double released_time = -1.0;         // [s] release (uprooting), -1 while intact
};

// Per-cable state (same order as Model::cables).
struct CableState {
  double force = 0.0;          // [N] tension now (0 when slack or broken; < 0: a bilateral one pushing)
  double peak_force = 0.0;     // [N] largest |force| so far (the break's, once broken)
  double broken_time = -1.0;   // [s], -1 while intact
  bool broken = false;
};

// Energy terms [J], cumulative since the start. Stored energies are current values.
// Balance: kinetic + elastic + plastic + dissipated + released = initial + work_in.
// Anchors and cables have no terms of their own (docs/model.md section 11): an anchor's springs
// count in elastic_bending (overturning) and elastic_twist, its plastic rotation in plastic_work;
// a cable's spring in elastic_normal; what either held when it let go in fracture_released.
struct EnergyLedger {
  double kinetic_translation = 0.0;
  double kinetic_rotation = 0.0;
  double elastic_normal = 0.0;        // bonds' axial springs, and cables
  double elastic_shear = 0.0;
  double elastic_twist = 0.0;         // bonds, and anchors' twist springs
  double elastic_bending = 0.0;       // bonds, and anchors' overturning springs
  double plastic_work = 0.0;          // bending plasticity of bonds, plastic rotation of anchors
  double bond_damping = 0.0;          // viscous bond damping, dissipated
  double local_damping = 0.0;         // Cundall damping, dissipated
  double fracture_released = 0.0;     // elastic energy of bonds when they broke, of anchors
                                      // when they let go, of cables when they broke
  double work_external_loads = 0.0;   // point forces and moments
  double work_gravity = 0.0;
  double work_prescribed = 0.0;       // reactions of blocked and prescribed DOFs, and the work
                                      // of prescribed (kinematic) bodies on what they touch
  double kinetic_bodies = 0.0;        // free rigid bodies (translation + rotation)
  double contact_elastic = 0.0;       // stored in the contact springs
  double contact_damping = 0.0;       // dissipated by contact dashpots
  double contact_plastic = 0.0;       // dissipated by plastic indentation (hysteretic law)
  double friction = 0.0;              // dissipated by sliding (and tangential springs released)

  double kinetic_stems() const { return kinetic_translation + kinetic_rotation; }
  double kinetic() const { return kinetic_translation + kinetic_rotation + kinetic_bodies; }
  double elastic() const {
    return elastic_normal + elastic_shear + elastic_twist + elastic_bending + contact_elastic;
  }
  double dissipated() const {
    return plastic_work + bond_damping + local_damping + fracture_released + contact_damping +
           contact_plastic + friction;
  }
  double work_in() const { return work_external_loads + work_gravity + work_prescribed; }
  double stored() const { return kinetic() + elastic(); }
};

// What the rocks did to one stem (docs/model.md, section "Energy per stem"), accumulated by the
// step where the ledger's terms are summed, so that the sum over stems (and StemImpacts' bucket
// of contacts without a stem) is the ledger's term to rounding. A rock: a free sphere or clump
// that turns. A contact between two stems gives each half; a cable between two stems too.
inline constexpr int kMaxImpactTimes = 16;  // impact times kept per stem (the count goes on)
struct StemImpact {
  double rock_work = 0.0;           // [J] work of the rock-stem contacts on the rocks, positive
                                    // when the rocks lose energy (trapezoidal, as the kicks)
  double elastic = 0.0;             // [J] now: its bonds, the anchors at its nodes, its cables
  double elastic_peak = 0.0;        // [J] largest `elastic` so far
  double plastic = 0.0;             // [J] bonds' bending plasticity, anchors' plastic rotation
  double bond_damping = 0.0;        // [J] its bonds' viscous damping
  double local_damping = 0.0;       // [J] Cundall damping of its nodes
  double contact_damping = 0.0;     // [J] dashpots of the contacts it is part of
  double contact_plastic = 0.0;     // [J] plastic indentation of those contacts
  double friction = 0.0;            // [J] sliding of those contacts (springs released included)
  double fracture = 0.0;            // [J] released by its bonds, anchors and cables letting go
  double peak_contact_force = 0.0;  // [N] largest |F| of a rock-stem contact
  double peak_utilisation_squared = 0.0;  // [-] largest (|M| / M_Rupt)^2 of its bonds (1: broken)
  std::int32_t impact_count = 0;    // a rock starts touching it after not touching it
  bool touching = false;            // a rock touched it at the end of the last step
  bool touching_now = false;        // set by this step's contacts (false between steps)
  std::array<double, kMaxImpactTimes> impact_times{};  // [s] the first kMaxImpactTimes impacts
};

// Per stem, when the model has a rock and stems; empty otherwise (nothing is accumulated).
struct StemImpacts {
  std::vector<StemImpact> stems;   // same order as Model::stems
  double rock_work_other = 0.0;    // [J] rocks' work lost to what is not a stem (the ground, ...)
  double contact_damping_other = 0.0;  // [J] contacts without a stem: dashpots,
  double contact_plastic_other = 0.0;  //     plastic indentation,
  double friction_other = 0.0;         //     sliding
  bool enabled() const { return !stems.empty(); }
};

// A bond's first yield or its failure, reported by the step as it happens (at most one of each
// per bond, so the arrays are reserved for all bonds and a step appends without allocating).
struct BondEvent {
  BondIndex bond = 0;
  StemIndex stem = 0;
  int bond_in_stem = 0;
  double time = 0.0;             // [s]
  Vec3 position = Vec3::Zero();  // [m] bond midpoint then
  double moment = 0.0;           // [N·m] bending moment norm then: M_Elast (yield), M_Rupt (failure)
};
using FailureEvent = BondEvent;
using YieldEvent = BondEvent;

// The scratch of a step. Every array here is written by a step before it is read, so its
// contents never carry over from one step to the next: a checkpoint leaves it out, and a State
// read back from one (or built by hand) starts with an empty workspace that the next step sizes.
// It is kept between steps only so that a step allocates nothing once its capacity has grown.
struct StepWorkspace {
  std::vector<Vec3> local_damping_force;   // [N] Cundall part of force, of the last step
  std::vector<Vec3> local_damping_torque;  // [N·m] (both empty when the model has no Cundall damping)
  std::vector<Vec3> body_previous_contact_force;  // [N] of the step before (work of kinematic bodies)
  ContactScratch contacts;
};

struct State {
  double time = 0.0;      // [s]
  std::int64_t step = 0;
  std::vector<Vec3> position;          // [m]
  std::vector<Quat> orientation;       // body -> world
  std::vector<Vec3> velocity;          // [m/s]
  std::vector<Vec3> angular_momentum;  // [kg·m^2/s] world
  // [rad/s] world, as the last step left it (constrained DOFs at their prescribed rate exactly,
  // which R I^-1 R^T L reproduces only to round-off): the outputs read it, and
  // initialize_dynamics takes the initial spin from it.
  std::vector<Vec3> angular_velocity;
  // [N], [N·m] total, at the current time: the first half kick of the next step uses them.
  std::vector<Vec3> force;
  std::vector<Vec3> torque;
  // Point loads of the current time, per PointLoad: their work over the next step is the mean of
  // these and the new ones.
  std::vector<Vec3> load_force;        // [N]
  std::vector<Vec3> load_moment;       // [N·m]
  // Reaction of the supports/drives of each ConstrainedNode (same order), world frame; their work
  // over the next step is the mean of these and the new ones.
  std::vector<Vec3> reaction_force;    // [N]
  std::vector<Vec3> reaction_torque;   // [N·m]
  std::vector<BondState> bonds;
  std::vector<FailureEvent> failures;
  std::vector<YieldEvent> yields;      // first yield of each bond that left the elastic range
  std::vector<AnchorState> anchors;    // root-soil anchorages, their yield and release times
  std::vector<CableState> cables;      // cables, their break times
  // Rigid bodies (same order as Model::bodies).
  std::vector<Vec3> body_position;          // [m]
  std::vector<Quat> body_orientation;
  std::vector<Vec3> body_velocity;          // [m/s]
  std::vector<Vec3> body_angular_velocity;  // [rad/s] world
  std::vector<Vec3> body_angular_momentum;  // [kg·m^2/s] world, about the centre (turning bodies)
  std::vector<Vec3> body_force;             // [N] contact forces (+ gravity for free bodies)
  std::vector<Vec3> body_torque;            // [N·m]
  std::vector<Vec3> body_contact_force;     // [N] contact forces alone, on each body
  ContactSet contacts;
  EnergyLedger energy;
  double initial_energy = 0.0;  // [J] kinetic + elastic at the start
  StemImpacts stem_impacts;     // what the rocks did to each stem (empty without rocks)

  StepWorkspace workspace;  // not part of what continues a run (see StepWorkspace)
};

// The state at time 0: initial positions and orientations, at rest. The caller may then set
// velocity / angular_velocity and must call initialize_dynamics (step.hpp) before stepping.
State make_initial_state(const Model& model);

}  // namespace stemdem
