#pragma once
// The stages of a step for the structures that tie stems to the ground and to each other
// (docs/model.md section 11):
//   anchors  root-soil anchorage of a node (physics/anchor.hpp): the rotation of the node from
//            its initial orientation, phi = log(q0^-1 q), through the elasto-plastic law; the
//            moment acts on the node in the mid frame R_m = R(q0 (q0^-1 q)^(1/2)), as a bond's on
//            its node j: T -= R_m (T_x, M_y, M_z). While intact, the node's translations are
//            held by the constraint stages of step.cpp (velocity 0, reaction R = -F).
//   cables   tension-only axial springs: d = x_b - x_a, F = k (|d| - L0) when |d| > L0, else 0;
//            f = F d / |d| on a, -f on b (nothing on a fixed point). A cable breaks, once, when
//            F reaches its breaking force, and carries nothing from that step on. A bilateral
//            one (a link) pushes too: F = k (|d| - L0) of either sign, breaking at |F|.
// Energies (no ledger terms of their own): anchors' springs in elastic_bending (overturning)
// and elastic_twist, their plastic work in plastic_work; cables in elastic_normal; what either
// stored when it let go in fracture_released.
#include "physics/model.hpp"
#include "physics/state.hpp"

namespace stemdem {

// Stage anchors: moments of the intact anchors on their nodes, their energies, yield, release.
// Runs after the bonds (which set the elastic terms it adds to).
void evaluate_anchors(const Model& model, State& state);

// Stage cables: forces of the intact cables on their nodes, their energy, their breaking.
void evaluate_cables(const Model& model, State& state);

// Whether anchor a still holds its node (not released yet).
inline bool anchor_holds(const State& state, std::size_t a) { return !state.anchors[a].law.released; }

}  // namespace stemdem
