#pragma once
// Static equilibrium by dynamic relaxation: the model's own explicit dynamics with Cundall local
// damping, stepped until the unbalanced forces vanish. The validation's static cases use it, so
// the numbers they check are those of the simulator itself.
#include "physics/model.hpp"
#include "physics/state.hpp"

namespace stemdem {

struct RelaxationResult {
  std::int64_t steps = 0;
  double residual = 0.0;  // largest unbalanced force on a free DOF / reference force
  bool converged = false;
};

// Steps until max |F| on free translational DOFs < tolerance * reference_force and the same for
// torques with reference_force * reference_length, checking every check_every steps.
RelaxationResult relax_to_static(const Model& model, State& state, double reference_force,
                                 double reference_length, double tolerance,
                                 std::int64_t max_steps);

}  // namespace stemdem
