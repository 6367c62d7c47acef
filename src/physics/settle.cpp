// Settling before the release (settle.hpp).
#include "physics/settle.hpp"

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "physics/step.hpp"

namespace stemdem {

SettleReport settle(const Model& model, State& s, double duration, double damping) {
  const auto wall_start = std::chrono::steady_clock::now();
  Model m = model;
  m.local_damping = damping;
  // The free bodies held: kinematic at rest, and of a contact material that no law reaches.
  std::vector<std::size_t> held;
  for (std::size_t k = 0; k < m.bodies.size(); ++k)
    if (m.bodies[k].free) held.push_back(k);
  struct Held {
    Vec3 position, velocity, angular_velocity, angular_momentum;
    Quat orientation;
  };
  std::vector<Held> saved;
  // Prescribed bodies (a machine's blade) wait where they are: their histories run from the
  // release.
  for (BodyParams& b : m.bodies)
    for (std::int32_t& h : b.velocity_history) h = -1;
  if (!held.empty()) {
    const std::size_t count = m.contact_materials.size();
    std::vector<std::int32_t> pairs((count + 1) * (count + 1), -1);
    for (std::size_t a = 0; a < count; ++a)
      for (std::size_t b = 0; b < count; ++b)
        if (!m.contact_law_of_pair.empty()) pairs[a * (count + 1) + b] = m.contact_law_of_pair[a * count + b];
    m.contact_materials.push_back("held while settling");
    m.contact_law_of_pair = std::move(pairs);
    for (std::size_t k : held) {
      BodyParams& b = m.bodies[k];
      b.free = false;
      b.material = static_cast<std::int32_t>(count);
      saved.push_back({s.body_position[k], s.body_velocity[k], s.body_angular_velocity[k],
                       s.body_angular_momentum[k], s.body_orientation[k]});
    }
  }
  const auto steps = static_cast<std::int64_t>(std::ceil(duration / m.time_step - 1e-9));
  for (std::int64_t k = 0; k < steps; ++k) step(m, s, nullptr);

  const double shift = s.time;
  for (std::size_t i = 0; i < held.size(); ++i) {
    const std::size_t k = held[i];
    s.body_position[k] = saved[i].position;
    s.body_orientation[k] = saved[i].orientation;
    s.body_velocity[k] = saved[i].velocity;
    s.body_angular_velocity[k] = saved[i].angular_velocity;
    s.body_angular_momentum[k] = saved[i].angular_momentum;
  }
  for (FailureEvent& e : s.failures) e.time -= shift;
  for (YieldEvent& e : s.yields) e.time -= shift;
  for (BondState& b : s.bonds)
    if (b.broken_time >= 0.0) b.broken_time -= shift;
  for (AnchorState& a : s.anchors) {
    if (a.yield_time >= 0.0) a.yield_time -= shift;
    if (a.released_time >= 0.0) a.released_time -= shift;
  }
  for (CableState& c : s.cables)
    if (c.broken_time >= 0.0) c.broken_time -= shift;
  s.time = 0.0;
  s.step = 0;
  s.energy = EnergyLedger{};
  s.workspace = StepWorkspace{};
  initialize_dynamics(model, s);

  SettleReport r;
  r.duration = shift;
  r.steps = steps;
  r.damping = damping;
  r.kinetic_energy = s.energy.kinetic_stems();
  for (const Vec3& v : s.velocity) r.max_speed = std::max(r.max_speed, v.norm());
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return r;
}

}  // namespace stemdem
