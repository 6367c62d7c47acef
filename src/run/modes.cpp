// Modal analysis (run/modes.hpp): K phi = omega^2 M phi on the free DOFs, dense.
#include "run/modes.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "physics/tangent.hpp"
#include "run/runner.hpp"

namespace stemdem {

namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;

// The 6 x 6 lumped mass block of node n (translations, then world rotations).
Matrix6 node_mass_block(const Model& model, const State& state, NodeIndex n) {
  const auto k = static_cast<std::size_t>(n);
  const Mat3 r = state.orientation[k].toRotationMatrix();
  const Vec3 body(model.node_inertia_axial[k], model.node_inertia_transverse[k],
                  model.node_inertia_transverse[k]);
  Matrix6 m = Matrix6::Zero();
  m.topLeftCorner<3, 3>() = model.node_mass[k] * Mat3::Identity();
  m.bottomRightCorner<3, 3>() = r * body.asDiagonal() * r.transpose();
  return m;
}

// The kinetic-energy forms of the four motions, bilinear in u and v (2 x the kinetic energy of
// the part of each, for u = v): in each node's body frame, see run/modes.hpp.
std::array<double, kModeMotionCount> motion_forms(const Model& model, const State& state,
                                                  const Eigen::VectorXd& u,
                                                  const Eigen::VectorXd& v) {
  std::array<double, kModeMotionCount> e{};
  for (int n = 0; n < model.node_count(); ++n) {
    const auto k = static_cast<std::size_t>(n);
    const Mat3 rt = state.orientation[k].toRotationMatrix().transpose();
    const Vec3 tu = rt * u.segment<3>(6 * n), tv = rt * v.segment<3>(6 * n);
    const Vec3 ru = rt * u.segment<3>(6 * n + 3), rv = rt * v.segment<3>(6 * n + 3);
    const double m = model.node_mass[k];
    const double ia = model.node_inertia_axial[k], it = model.node_inertia_transverse[k];
    e[0] += m * tu.x() * tv.x();
    e[1] += m * tu.z() * tv.z() + it * ru.y() * rv.y();
    e[2] += m * tu.y() * tv.y() + it * ru.z() * rv.z();
    e[3] += ia * ru.x() * rv.x();
  }
  return e;
}

}  // namespace

std::vector<std::uint8_t> held_dofs(const Model& model, const State& state) {
  std::vector<std::uint8_t> held(static_cast<std::size_t>(kNodeDofs * model.node_count()), 0);
  for (const ConstrainedNode& c : model.constrained_nodes)
    for (int d = 0; d < kDofCount; ++d)
      if (c.mask & (1u << d)) held[static_cast<std::size_t>(kNodeDofs * c.node + d)] = 1;
  for (std::size_t a = 0; a < model.anchors.size(); ++a) {
    if (state.anchors[a].law.released) continue;
    for (int d = 0; d < 3; ++d)
      held[static_cast<std::size_t>(kNodeDofs * model.anchors[a].node + d)] = 1;
  }
  return held;
}

std::array<double, kModeMotionCount> motion_shares(const Model& model, const State& state,
                                                   const Eigen::VectorXd& dofs) {
  std::array<double, kModeMotionCount> e = motion_forms(model, state, dofs, dofs);
  double total = 0.0;
  for (const double x : e) total += x;
  if (total > 0.0)
    for (double& x : e) x /= total;
  return e;
}

ModalResult modal_analysis(const CompiledScenario& scenario, int count) {
  const Model& model = scenario.model;
  const State state = initial_snapshot(scenario).state;
  const int n = model.node_count();
  const SourceLocation where{scenario.spec.file};
  if (n == 0) throw InputError(where, "stems", "modal analysis: the scenario has no stem (got 0 nodes)");

  const std::vector<std::uint8_t> held = held_dofs(model, state);
  const int dofs = kNodeDofs * n;
  std::vector<int> free_index(static_cast<std::size_t>(dofs), -1);  // global DOF -> free row
  std::vector<int> global;                                          // free row -> global DOF
  for (int g = 0; g < dofs; ++g)
    if (!held[static_cast<std::size_t>(g)]) {
      free_index[static_cast<std::size_t>(g)] = static_cast<int>(global.size());
      global.push_back(g);
    }
  const int free = static_cast<int>(global.size());
  if (free == 0)
    throw InputError(where, "supports",
                     fmt::format("modal analysis: all {} degrees of freedom of the {} nodes are held "
                                 "(fixed, prescribed or anchored): nothing can vibrate", dofs, n));
  if (free > kMaxModalDofs)
    throw InputError(where, "stems",
                     fmt::format("modal analysis: {} free degrees of freedom ({} nodes), more than the "
                                 "{} the dense eigensolver takes: use fewer segments", free, n,
                                 kMaxModalDofs));

  // Stiffness on the free DOFs, made exactly symmetric (the solver reads one triangle; the
  // central differences leave an asymmetry of round-off size).
  const Eigen::SparseMatrix<double> k_all = bond_tangent(model, state, state.bonds);
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(free, free);
  for (int col = 0; col < k_all.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(k_all, col); it; ++it) {
      const int r = free_index[static_cast<std::size_t>(it.row())];
      const int c = free_index[static_cast<std::size_t>(it.col())];
      if (r >= 0 && c >= 0) k(r, c) += it.value();
    }
  // An intact anchor resists rotation with k_root about every axis (anchor.hpp: overturning and
  // twist alike), elastic about the initial state.
  for (std::size_t a = 0; a < model.anchors.size(); ++a) {
    if (state.anchors[a].law.released) continue;
    for (int d = 3; d < 6; ++d) {
      const int r = free_index[static_cast<std::size_t>(kNodeDofs * model.anchors[a].node + d)];
      if (r >= 0) k(r, r) += model.anchors[a].law.stiffness;
    }
  }
  k = 0.5 * (k + k.transpose()).eval();

  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(free, free);
  for (int node = 0; node < n; ++node) {
    const Matrix6 block = node_mass_block(model, state, node);
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < 6; ++b) {
        const int r = free_index[static_cast<std::size_t>(kNodeDofs * node + a)];
        const int c = free_index[static_cast<std::size_t>(kNodeDofs * node + b)];
        if (r >= 0 && c >= 0) m(r, c) = block(a, b);
      }
  }

  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(
      k, m, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (solver.info() != Eigen::Success)
    throw SimulationError("modal analysis: the eigensolver did not converge");

  const int wanted = std::clamp(count, 0, free);
  // One more than asked for, so that a group of equal frequencies is not cut at the end.
  const int taken = std::min(free, wanted + 1);
  Eigen::MatrixXd phi(dofs, taken);  // M-orthonormal, on all DOFs (held ones 0)
  phi.setZero();
  std::vector<double> omega(static_cast<std::size_t>(taken));
  for (int j = 0; j < taken; ++j) {
    omega[static_cast<std::size_t>(j)] = std::sqrt(std::max(0.0, solver.eigenvalues()[j]));
    for (int r = 0; r < free; ++r) phi(global[static_cast<std::size_t>(r)], j) = solver.eigenvectors()(r, j);
  }

  // Equal frequencies (a relative gap below 1e-6: a round stem's two bending planes, split only by
  // round-off): any combination is a mode, so take the one that diagonalises the weighted sum of
  // the motion forms, which makes pure axial, vertical, horizontal and twist modes where they exist.
  for (int first = 0; first < taken;) {
    int last = first;
    while (last + 1 < taken && omega[static_cast<std::size_t>(last + 1)] - omega[static_cast<std::size_t>(first)] <=
                                   1e-6 * omega[static_cast<std::size_t>(last + 1)])
      ++last;
    const int size = last - first + 1;
    if (size > 1) {
      Eigen::MatrixXd form(size, size);
      for (int a = 0; a < size; ++a)
        for (int b = 0; b < size; ++b) {
          const auto e = motion_forms(model, state, phi.col(first + a), phi.col(first + b));
          form(a, b) = 1.0 * e[0] + 2.0 * e[1] + 3.0 * e[2] + 4.0 * e[3];
        }
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> mix(0.5 * (form + form.transpose()));
      phi.middleCols(first, size) = (phi.middleCols(first, size) * mix.eigenvectors()).eval();
      const double mean = 0.5 * (omega[static_cast<std::size_t>(first)] + omega[static_cast<std::size_t>(last)]);
      for (int a = first; a <= last; ++a) omega[static_cast<std::size_t>(a)] = mean;
    }
    first = last + 1;
  }

  ModalResult result;
  result.free_dofs = free;
  result.held_dofs = dofs - free;
  for (int j = 0; j < wanted; ++j) {
    Mode mode;
    const double w = omega[static_cast<std::size_t>(j)];
    mode.frequency = w / (2.0 * std::numbers::pi);
    mode.period = mode.frequency > 0.0 ? 1.0 / mode.frequency : std::numeric_limits<double>::infinity();
    mode.shares = motion_shares(model, state, phi.col(j));
    mode.motion = static_cast<ModeMotion>(
        std::max_element(mode.shares.begin(), mode.shares.end()) - mode.shares.begin());
    Eigen::VectorXd shape = phi.col(j);
    // Scale: the largest translation 1 (the largest rotation when nothing translates), positive.
    int largest = -1;
    double size = 0.0;
    for (int g = 0; g < dofs; ++g)
      if (g % 6 < 3 && std::abs(shape[g]) > size) size = std::abs(shape[largest = g]);
    if (size <= 1e-6 * shape.cwiseAbs().maxCoeff()) shape.cwiseAbs().maxCoeff(&largest);
    shape /= shape[largest];
    shape.array() += 0.0;  // -0 (a held DOF of a mode scaled by a negative number) -> 0
    mode.shape = std::move(shape);
    result.modes.push_back(std::move(mode));
  }
  return result;
}

}  // namespace stemdem
