#include "validation/static_solve.hpp"

#include <algorithm>
#include <cmath>

#include "physics/step.hpp"

namespace stemdem {

namespace {

double residual_of(const Model& m, const State& s, double f_ref, double l_ref) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(m.node_count()), 0);
  for (const ConstrainedNode& c : m.constrained_nodes) mask[static_cast<std::size_t>(c.node)] = c.mask;
  double worst = 0.0;
  for (int k = 0; k < m.node_count(); ++k) {
    // The total force minus the Cundall part: what is left unbalanced by the physics.
    Vec3 f = s.force[k], t = s.torque[k];
    if (!s.workspace.local_damping_force.empty()) {
      f -= s.workspace.local_damping_force[k];
      t -= s.workspace.local_damping_torque[k];
    }
    for (int d = 0; d < 3; ++d) {
      if (!(mask[k] & (1u << d))) worst = std::max(worst, std::abs(f(d)) / f_ref);
      if (!(mask[k] & (1u << (3 + d)))) worst = std::max(worst, std::abs(t(d)) / (f_ref * l_ref));
    }
  }
  return worst;
}

}  // namespace

RelaxationResult relax_to_static(const Model& m, State& s, double f_ref, double l_ref,
                                 double tolerance, std::int64_t max_steps) {
  RelaxationResult r;
  const std::int64_t check_every = 200;
  for (std::int64_t k = 0; k < max_steps; ++k) {
    step(m, s);
    if ((k + 1) % check_every == 0) {
      r.residual = residual_of(m, s, f_ref, l_ref);
      if (r.residual < tolerance) {
        r.converged = true;
        r.steps = k + 1;
        return r;
      }
    }
  }
  r.steps = max_steps;
  r.residual = residual_of(m, s, f_ref, l_ref);
  return r;
}

}  // namespace stemdem
