#pragma once
// Modal analysis of a scenario's stems: the natural frequencies and mode shapes of the bonds'
// linearised stiffness about the initial state with the lumped masses (docs/model.md, section
// "Modal analysis").
//
//   K phi = omega^2 M phi,   f = omega / (2 pi),   T = 1 / f
//   K: bond_tangent (physics/tangent.hpp) about the scenario's initial state (its committed bond
//      states: the current trilinear branch), plus k_root I_3 on the rotations of an intact
//      anchor's node; the held DOFs removed.
//   Held: every fixed or prescribed DOF (Model::constrained_nodes), and the translations of the
//      node of an intact root anchor (what the anchor holds). Not part of K or M: rigid bodies
//      and contacts, cables, loads (their stiffness from a change of direction) and damping.
//   M: diagonal node_mass on the translations; on the rotations the 3 x 3 block
//      R diag(I_axial, I_transverse, I_transverse) R^T (R: the node's body -> world rotation).
// Solved dense (Eigen's GeneralizedSelfAdjointEigenSolver, phi^T M phi = 1), up to
// kMaxModalDofs free DOFs.
//
// Motion of a mode: the shares of its kinetic energy phi^T M phi in the node's body frame (body
// x along the stem): axial (translation along x), bending_vertical (translation along body z and
// rotation about body y: bending in the plane of the axis and body z, which is the vertical plane
// for a stem that is not vertical), bending_horizontal (body y, rotation about body z), twist
// (rotation about x). Within a group of equal frequencies (a round stem bends alike in both
// planes) the modes are combined so that each is as pure as the group allows.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/names.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

inline constexpr int kMaxModalDofs = 3000;  // dense eigensolver: O(n^3) time, O(n^2) memory

enum class ModeMotion { Axial = 0, BendingVertical = 1, BendingHorizontal = 2, Twist = 3 };
inline constexpr int kModeMotionCount = 4;
inline constexpr std::array<NamedValue<ModeMotion>, 4> kModeMotionNames = {{
    {ModeMotion::Axial, "axial"},
    {ModeMotion::BendingVertical, "bending_vertical"},
    {ModeMotion::BendingHorizontal, "bending_horizontal"},
    {ModeMotion::Twist, "twist"},
}};

struct Mode {
  double frequency = 0.0;  // [Hz] (0 for a rigid-body mode of an unheld stem)
  double period = 0.0;     // [s] 1 / frequency (+inf for a rigid-body mode)
  ModeMotion motion = ModeMotion::Axial;               // the largest share
  std::array<double, kModeMotionCount> shares{};       // [-] of the kinetic energy, sum 1
  // 6 * node_count: translations [m] and rotations [rad] per node (tangent.hpp's order), held DOFs
  // 0, scaled so that the largest translation is 1 (the largest rotation for a mode without
  // translation) and that component positive.
  Eigen::VectorXd shape;
};

struct ModalResult {
  std::vector<Mode> modes;  // by increasing frequency
  int free_dofs = 0;
  int held_dofs = 0;
};

// The `count` lowest modes (fewer when the stems have fewer free DOFs). InputError when the
// scenario has no stem node or more than kMaxModalDofs free DOFs.
ModalResult modal_analysis(const CompiledScenario& scenario, int count);

// The DOFs held (1) of each node's 6, as modal_analysis holds them (see the header comment).
std::vector<std::uint8_t> held_dofs(const Model& model, const State& state);

// The kinetic-energy shares of a DOF vector (6 * node_count) at the state's orientations.
std::array<double, kModeMotionCount> motion_shares(const Model& model, const State& state,
                                                   const Eigen::VectorXd& dofs);

}  // namespace stemdem
