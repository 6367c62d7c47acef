// The bonds' forces as a function of the configuration and their tangent (tangent.hpp).
//
// Forces: evaluate_bond (bond.hpp) from a copy of the committed bond state, failure ignored
// (M_Rupt = +inf), undamped. Tangent: K_b = -dF_b/du_b, per bond, by central differences
//   K[:, k] = -(F(u + h e_k) - F(u - h e_k)) / (2 h),
// h = 1e-7 l0 for a translation, 1e-7 rad for a rotation (a world spin q' = exp(h e_k) q): the
// truncation error is O(h^2) (1e-14 relative), the round-off eps |F| / h, small against |K h|
// for the forces a bond carries near equilibrium.
#include "physics/tangent.hpp"

#include <cmath>
#include <limits>

#include "physics/bond.hpp"

namespace stemdem {

namespace {

// The bond's parameters with failure left out (tangent.hpp: the solver checks M_Rupt itself).
BondParams without_failure(const BondParams& b) {
  BondParams p = b;
  p.bending.m_rupt = std::numeric_limits<double>::infinity();
  return p;
}

// exp of a rotation vector [rad] as a unit quaternion; sin(a/2)/a by its series near 0.
Quat exp_rotation(const Vec3& phi) {
  const double angle = phi.norm();
  const double half = 0.5 * angle;
  const double factor = angle > 1e-6 ? std::sin(half) / angle : 0.5 - angle * angle / 48.0;
  const Vec3 v = factor * phi;
  return Quat(std::cos(half), v.x(), v.y(), v.z());
}

// Moves DOF d (0..5) of node n of `state` by +step.
void perturb(State& state, NodeIndex n, int d, double step) {
  if (d < 3) {
    state.position[static_cast<std::size_t>(n)][d] += step;
  } else {
    Quat& q = state.orientation[static_cast<std::size_t>(n)];
    q = (exp_rotation(step * Vec3::Unit(d - 3)) * q).normalized();
  }
}

}  // namespace

void bond_forces_at(const Model& model, const State& configuration,
                    std::span<const BondState> committed, std::span<BondState> trial,
                    std::span<Vec3> force, std::span<Vec3> torque) {
  for (int b = 0; b < model.bond_count(); ++b) {
    const auto k = static_cast<std::size_t>(b);
    trial[k] = committed[k];
    if (committed[k].bending.broken) continue;
    const BondParams params = without_failure(model.bonds[k]);
    evaluate_bond(params, trial[k], configuration, force.data(), torque.data(), false, 0.0);
  }
}

Eigen::SparseMatrix<double> bond_tangent(const Model& model, const State& configuration,
                                         std::span<const BondState> committed) {
  const int n = model.node_count();
  // A scratch copy of the configuration (positions and orientations: what an undamped
  // evaluate_bond reads; velocities sized so that the pointers it takes are valid), each DOF
  // moved and put back, so that every bond costs O(1).
  State scratch;
  scratch.position = configuration.position;
  scratch.orientation = configuration.orientation;
  scratch.velocity.assign(static_cast<std::size_t>(n), Vec3::Zero());
  scratch.angular_velocity.assign(static_cast<std::size_t>(n), Vec3::Zero());
  scratch.time = configuration.time;
  std::vector<Vec3> force(static_cast<std::size_t>(n), Vec3::Zero());
  std::vector<Vec3> torque(static_cast<std::size_t>(n), Vec3::Zero());

  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(model.bond_count()) * 144);
  for (int b = 0; b < model.bond_count(); ++b) {
    const auto kb = static_cast<std::size_t>(b);
    if (committed[kb].bending.broken) continue;
    const BondParams params = without_failure(model.bonds[kb]);
    const NodeIndex nodes[2] = {params.node_i, params.node_j};
    // The 12 generalised forces of the bond's two nodes at the scratch configuration.
    auto forces = [&](Eigen::Matrix<double, 12, 1>& out) {
      for (const NodeIndex m : nodes) {
        force[static_cast<std::size_t>(m)].setZero();
        torque[static_cast<std::size_t>(m)].setZero();
      }
      BondState s = committed[kb];
      evaluate_bond(params, s, scratch, force.data(), torque.data(), false, 0.0);
      for (int a = 0; a < 2; ++a) {
        out.segment<3>(6 * a) = force[static_cast<std::size_t>(nodes[a])];
        out.segment<3>(6 * a + 3) = torque[static_cast<std::size_t>(nodes[a])];
      }
    };
    const double h_x = 1e-7 * params.rest_length;  // [m]
    const double h_r = 1e-7;                       // [rad]
    Eigen::Matrix<double, 12, 1> plus, minus;
    for (int c = 0; c < 12; ++c) {
      const NodeIndex node = nodes[c / 6];
      const int d = c % 6;
      const double h = d < 3 ? h_x : h_r;
      const Vec3 x0 = scratch.position[static_cast<std::size_t>(node)];
      const Quat q0 = scratch.orientation[static_cast<std::size_t>(node)];
      perturb(scratch, node, d, h);
      // The step a translation really took: x + h is rounded to about 1e-16 |x|, which is 1e-8
      // of h for a node 1 m from the origin (it would scale the whole column by that much).
      const double taken_plus = d < 3 ? scratch.position[static_cast<std::size_t>(node)][d] - x0[d] : h;
      forces(plus);
      scratch.position[static_cast<std::size_t>(node)] = x0;
      scratch.orientation[static_cast<std::size_t>(node)] = q0;
      perturb(scratch, node, d, -h);
      const double taken_minus = d < 3 ? x0[d] - scratch.position[static_cast<std::size_t>(node)][d] : h;
      forces(minus);
      scratch.position[static_cast<std::size_t>(node)] = x0;
      scratch.orientation[static_cast<std::size_t>(node)] = q0;
      const Eigen::Matrix<double, 12, 1> column = -(plus - minus) / (taken_plus + taken_minus);
      const int col = kNodeDofs * node + d;
      for (int r = 0; r < 12; ++r)
        triplets.emplace_back(kNodeDofs * nodes[r / 6] + r % 6, col, column[r]);
    }
  }
  Eigen::SparseMatrix<double> k(kNodeDofs * n, kNodeDofs * n);
  k.setFromTriplets(triplets.begin(), triplets.end());  // duplicates (shared nodes) are summed
  return k;
}

void apply_increment(State& state, const Eigen::VectorXd& increment) {
  for (std::size_t n = 0; n < state.position.size(); ++n) {
    const auto base = static_cast<Eigen::Index>(kNodeDofs * n);
    state.position[n] += increment.segment<3>(base);
    state.orientation[n] =
        (exp_rotation(increment.segment<3>(base + 3)) * state.orientation[n]).normalized();
  }
}

}  // namespace stemdem
