#pragma once
// Settling before the release: the structures come to rest under gravity before t = 0, so that
// a rock meets logs lying on the ground and against their stumps, not logs still falling into
// place. The model is stepped for `duration` with Cundall local damping `damping` (the factor
// lambda of docs/model.md: the force on each degree of freedom reduced by lambda |F| in the
// direction of its velocity, which takes out energy without slowing a static equilibrium) in
// place of the model's own; every free rigid body (the rocks) is held where it is, at rest, and
// touches nothing; prescribed bodies wait at rest where they are (their histories start at the
// release). Point loads act as over [0, duration]; prescribed node motions are refused by
// compile() (their histories are relative to the initial state). Then the state becomes a state at t = 0: step 0, the held bodies back with
// their initial velocities, the energy ledger from zero and its initial energy the kinetic and
// elastic energy of the settled state (initialize_dynamics). Bond failures, yields and anchor
// and cable events of the settling keep their times shifted by -duration (negative: before the
// release).
#include <cstdint>

#include "physics/model.hpp"
#include "physics/state.hpp"

namespace stemdem {

struct SettleReport {
  double duration = 0.0;       // [s] simulated
  std::int64_t steps = 0;
  double damping = 0.0;        // the Cundall factor used
  double kinetic_energy = 0.0; // [J] of the stems at the end (rigid bodies not counted)
  double max_speed = 0.0;      // [m/s] of the fastest node at the end
  double wall_seconds = 0.0;   // [s]
};

// state: ready to step (initialize_dynamics done). Steps ceil(duration / model.time_step) steps.
SettleReport settle(const Model& model, State& state, double duration, double damping);

}  // namespace stemdem
