#pragma once
// The bonds' forces as a function of the node configuration, and their tangent stiffness: what the
// static solver (Newton iterations) and the modal analysis (linearised stiffness) are built on.
//
// Degrees of freedom: node n owns 6 of them, 6n..6n+5: its translation (x, y, z) [m] and its
// rotation vector phi [rad] in the world frame, an increment being applied as
//   x' = x + dx,   q' = exp(phi) q   (exp of a rotation vector, left-multiplied: a world spin).
// Generalised forces in the same order: force (x, y, z) [N], torque (x, y, z) [N·m].
//
// Bond law: evaluate_bond (bond.hpp) on a copy of the bond's `committed` state (the last
// equilibrium), so normal, shear and twist are the exact functions of the configuration they are,
// and the bending moment is the trilinear law's exact return mapping of the whole increment from
// the committed rotation (one increment that crosses M_Elast ends exactly on the k_NL envelope).
// Failure is left out here (M_Rupt ignored): the solver checks the converged moments against it.
//
// Tangent: K = -d(generalised force)/d(dof), each bond's 12 x 12 block by central differences of
// the exact law about the configuration (so the trilinear branch at the iterate is the one
// differentiated), assembled into a sparse matrix of size 6 * node_count. Bond damping is not part
// of it (static and modal analyses use the elastic-plastic law only).
#include <span>
#include <vector>

#include <Eigen/SparseCore>

#include "physics/model.hpp"
#include "physics/state.hpp"

namespace stemdem {

inline constexpr int kNodeDofs = 6;

// Adds the forces and torques of every intact bond at `configuration` (its position and
// orientation arrays) to force / torque (node_count entries each), the law advanced from
// committed[b]; trial[b] receives the advanced state (trial may alias nothing of committed).
void bond_forces_at(const Model& model, const State& configuration,
                    std::span<const BondState> committed, std::span<BondState> trial,
                    std::span<Vec3> force, std::span<Vec3> torque);

// The bonds' tangent stiffness about `configuration` from `committed` (see the header comment).
Eigen::SparseMatrix<double> bond_tangent(const Model& model, const State& configuration,
                                         std::span<const BondState> committed);

// Applies a DOF increment (6 * node_count entries) to the positions and orientations of `state`
// (orientations renormalised).
void apply_increment(State& state, const Eigen::VectorXd& increment);

}  // namespace stemdem
