#include "physics/step.hpp"

#include <Eigen/LU>
#include <chrono>
#include <cmath>

#include "physics/bond.hpp"
#include "physics/contact.hpp"
#include "physics/lanes.hpp"
#include "physics/stem_impacts.hpp"
#include "physics/structures.hpp"

namespace stemdem {

namespace {

inline double sign_of(double v) { return static_cast<double>((v > 0.0) - (v < 0.0)); }

// Rotation exp(phi) as a quaternion, phi = w dt [rad]; series for the tiny angles of one step.
inline Quat exp_rotation(const Vec3& phi) {
  const double a2 = phi.squaredNorm();
  double c, s_over_a;  // cos(a/2), sin(a/2)/a
  if (a2 < 1e-8) {
    c = 1.0 - a2 / 8.0 + a2 * a2 / 384.0;
    s_over_a = 0.5 - a2 / 48.0 + a2 * a2 / 3840.0;
  } else {
    const double a = std::sqrt(a2);
    c = std::cos(0.5 * a);
    s_over_a = std::sin(0.5 * a) / a;
  }
  return Quat(c, s_over_a * phi.x(), s_over_a * phi.y(), s_over_a * phi.z());
}

// Velocity of kinematic body b over [t0, t1] (the mean, so that positions follow the integral of
// the prescribed history exactly).
inline Vec3 kinematic_velocity(const Model& m, const BodyParams& b, double t0, double t1) {
  return (kinematic_displacement(b, m.body_velocity_histories, t1) -
          kinematic_displacement(b, m.body_velocity_histories, t0)) / (t1 - t0);
}

// omega = R diag(1/I) R^T L [rad/s] of a turning body (orientation q: principal frame -> world).
inline Vec3 body_spin(const BodyParams& b, const Quat& q, const Vec3& angular_momentum) {
  const Vec3 body_frame = q.conjugate() * angular_momentum;
  return q * body_frame.cwiseQuotient(b.inertia);
}

// Stage kick_bodies: half kick of the rigid bodies: free ones from their forces and torques
// (blocked DOFs stay at rest), kinematic ones take the velocity of the interval [t0, t1].
void kick_bodies(const Model& m, State& s, double half_dt, double t0, double t1) {
  for (int k = 0; k < m.body_count(); ++k) {
    const BodyParams& b = m.bodies[static_cast<std::size_t>(k)];
    const auto i = static_cast<std::size_t>(k);
    if (!b.free) {
      s.body_velocity[i] = kinematic_velocity(m, b, t0, t1);
      continue;
    }
    s.body_velocity[i] += (half_dt / b.mass) * s.body_force[i];
    for (int d = 0; d < 3; ++d)
      if (b.fixed_mask & (1u << d)) s.body_velocity[i](d) = 0.0;
    if (!b.rotates()) continue;
    Vec3& momentum = s.body_angular_momentum[i];
    momentum += half_dt * s.body_torque[i];
    // Blocked rotations (spheres only, whose inertia is isotropic: L and omega are parallel).
    for (int d = 0; d < 3; ++d)
      if (b.fixed_mask & (1u << (3 + d))) momentum(d) = 0.0;
    s.body_angular_velocity[i] = body_spin(b, s.body_orientation[i], momentum);
  }
}

// Free rotation of a rigid body over dt with its angular momentum L (world) held: the splitting
// of the kinetic energy sum_k pi_k^2 / (2 I_k) into its three principal terms, each a rotation
// about one principal axis that is solved exactly, composed symmetrically x(dt/2) y(dt/2) z(dt)
// y(dt/2) x(dt/2) (Dullweber, Leimkuhler & McLachlan 1997, J. Chem. Phys. 107:5840). It is
// symplectic and time-reversible: |L| is kept to round-off, the energy error stays bounded, and
// the intermediate-axis instability is reproduced.
inline Quat rotate_free_body(const BodyParams& b, const Quat& orientation, const Vec3& momentum,
                             double dt) {
  Quat q = orientation;
  Vec3 pi = q.conjugate() * momentum;  // body frame
  auto about = [&](int axis, double tau) {
    const double angle = tau * pi(axis) / b.inertia(axis);
    const double c = std::cos(angle), sn = std::sin(angle);
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    // The body turns by +angle about its axis, so its momentum turns by -angle in the body frame.
    const double pu = c * pi(u) + sn * pi(v), pv = -sn * pi(u) + c * pi(v);
    pi(u) = pu;
    pi(v) = pv;
    Vec3 half_axis = Vec3::Zero();
    half_axis(axis) = std::sin(0.5 * angle);
    q = q * Quat(std::cos(0.5 * angle), half_axis.x(), half_axis.y(), half_axis.z());
  };
  about(0, 0.5 * dt);
  about(1, 0.5 * dt);
  about(2, dt);
  about(1, 0.5 * dt);
  about(0, 0.5 * dt);
  q.normalize();
  return q;
}

// World inverse inertia A = R I^-1 R^T of an axisymmetric body: inv_t 1 + (inv_a - inv_t) a a^T.
inline Mat3 inverse_inertia_world(const Model& m, const State& s, NodeIndex n) {
  const Vec3 a = body_axis(s.orientation[n]);
  const double inv_t = m.node_inv_inertia_transverse[n];
  const double inv_a = m.node_inv_inertia_axial[n];
  return inv_t * Mat3::Identity() + (inv_a - inv_t) * (a * a.transpose());
}

// Prescribed displacement of DOF d of a constrained node at time t (0 when only blocked).
inline double prescribed(const Model& m, const ConstrainedNode& c, int d, double t) {
  return c.motion[d] < 0 ? 0.0 : m.motions[static_cast<std::size_t>(c.motion[d])].displacement(t);
}

// Imposes angular velocity components w_target on the constrained rotational DOFs of a node and
// finds the angular momentum L consistent with them: rows of free DOFs keep their L, rows of
// constrained DOFs satisfy (A L)_d = w_d. Returns the new angular velocity, writes L.
Vec3 impose_rotations(const Model& m, const State& s, const ConstrainedNode& c,
                      const Vec3& w_target, Vec3& L) {
  const Mat3 a = inverse_inertia_world(m, s, c.node);
  Mat3 system = Mat3::Identity();
  Vec3 rhs = L;
  for (int d = 0; d < 3; ++d) {
    if (c.mask & (1u << (3 + d))) {
      system.row(d) = a.row(d);
      rhs(d) = w_target(d);
    }
  }
  L = system.partialPivLu().solve(rhs);
  Vec3 w = a * L;
  for (int d = 0; d < 3; ++d)
    if (c.mask & (1u << (3 + d))) w(d) = w_target(d);  // exact, free of round-off
  return w;
}

// The translations of a node held by an intact anchor stay at rest: a support of x, y and z
// for as long as the anchor holds (it lets go at release; its rotations are free throughout and
// resisted by its spring, stage anchors). Not a ConstrainedNode, which holds for the whole run.
void hold_anchored_nodes(const Model& m, State& s) {
  for (std::size_t a = 0; a < m.anchors.size(); ++a)
    if (anchor_holds(s, a)) s.velocity[m.anchors[a].node].setZero();
}

// Stage constrain_for_drift: velocities of constrained DOFs over the step [t, t + dt].
void constrain_for_drift(const Model& m, State& s, double dt) {
  const double t = s.time;
  for (const ConstrainedNode& c : m.constrained_nodes) {
    for (int d = 0; d < 3; ++d)
      if (c.mask & (1u << d))
        s.velocity[c.node](d) = (prescribed(m, c, d, t + dt) - prescribed(m, c, d, t)) / dt;
    if (c.has_rotation_constraint()) {
      Vec3 w_target = Vec3::Zero();
      for (int d = 0; d < 3; ++d)
        w_target(d) = (prescribed(m, c, 3 + d, t + dt) - prescribed(m, c, 3 + d, t)) / dt;
      s.angular_velocity[c.node] = impose_rotations(m, s, c, w_target, s.angular_momentum[c.node]);
    }
  }
  hold_anchored_nodes(m, s);
}

// Stage constrain_at_time: velocities of constrained DOFs at time t (central difference of the
// prescription).
void constrain_at_time(const Model& m, State& s, double dt) {
  const double t = s.time;
  for (const ConstrainedNode& c : m.constrained_nodes) {
    for (int d = 0; d < 3; ++d)
      if (c.mask & (1u << d))
        s.velocity[c.node](d) =
            (prescribed(m, c, d, t + dt) - prescribed(m, c, d, t - dt)) / (2.0 * dt);
    if (c.has_rotation_constraint()) {
      Vec3 w_target = Vec3::Zero();
      for (int d = 0; d < 3; ++d)
        w_target(d) =
            (prescribed(m, c, 3 + d, t + dt) - prescribed(m, c, 3 + d, t - dt)) / (2.0 * dt);
      s.angular_velocity[c.node] = impose_rotations(m, s, c, w_target, s.angular_momentum[c.node]);
    }
  }
  hold_anchored_nodes(m, s);
}

// The workspace arrays a step needs, at their sizes: a no-op but for the first step of a State
// read from a checkpoint or built by hand, whose workspace is empty.
void size_workspace(const Model& m, State& s) {
  StepWorkspace& w = s.workspace;
  const auto n = m.local_damping > 0.0 ? static_cast<std::size_t>(m.node_count()) : 0;
  if (w.local_damping_force.size() != n) {
    w.local_damping_force.assign(n, Vec3::Zero());
    w.local_damping_torque.assign(n, Vec3::Zero());
  }
  if (w.body_previous_contact_force.size() != m.bodies.size())
    w.body_previous_contact_force.assign(m.bodies.size(), Vec3::Zero());
}

// Stage gravity: the forces start from the weights (nodes and free bodies), torques from zero.
void gravity(const Model& m, State& s) {
  const int n = m.node_count();
  for (int k = 0; k < n; ++k) {
    s.force[k] = m.node_mass[k] * m.gravity;
    s.torque[k].setZero();
  }
  for (int k = 0; k < m.body_count(); ++k) {
    const BodyParams& b = m.bodies[static_cast<std::size_t>(k)];
    const auto i = static_cast<std::size_t>(k);
    s.body_force[i] = b.free ? Vec3(b.mass * m.gravity) : Vec3::Zero();
    s.body_torque[i].setZero();
  }
}

// Stage bonds: every bond's forces and torques on its nodes, its energies, its failure.
void bonds(const Model& m, State& s, double dt_work) { evaluate_bonds(m, s, dt_work); }

// Stage anchors: the root-soil anchorages' moments on their nodes, their energies (added to the
// bonds'), yield and release (structures.hpp).
void anchors(const Model& m, State& s) { evaluate_anchors(m, s); }

// Stage cables: the cables' tension on their nodes, their energy, breaking (structures.hpp).
void cables(const Model& m, State& s) { evaluate_cables(m, s); }

// Stage kinematic_body_work: kinematic bodies do work on what they touch: minus the force on
// them, on their displacement.
void kinematic_body_work(const Model& m, State& s, double dt_work) {
  const std::vector<Vec3>& previous = s.workspace.body_previous_contact_force;
  for (int k = 0; k < m.body_count(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (m.bodies[i].free) continue;
    s.energy.work_prescribed -=
        0.5 * dt_work * (previous[i] + s.body_contact_force[i]).dot(s.body_velocity[i]);
  }
}

// The contact stages (contact.hpp), then the work of the kinematic bodies.
template <class Clock>
void contacts(const Model& m, State& s, double dt_work, Clock& clock) {
  for (std::size_t i = 0; i < s.body_contact_force.size(); ++i) {
    s.workspace.body_previous_contact_force[i] = s.body_contact_force[i];
    s.body_contact_force[i].setZero();
  }
  if (m.contact_laws.empty()) {
    s.workspace.contacts.next.clear();
    s.energy.contact_elastic = 0.0;
  } else {
    clock(Stage::broad_phase, [&] { broad_phase(m, s); });
    clock(Stage::narrow_phase, [&] { narrow_phase(m, s, dt_work); });
    clock(Stage::planes, [&] { planes(m, s, dt_work); });
    clock(Stage::terrain, [&] { terrain(m, s, dt_work); });
    clock(Stage::release, [&] { release(m, s, dt_work); });
  }
  clock(Stage::kinematic_body_work, [&] { kinematic_body_work(m, s, dt_work); });
}

// Stage point_loads: the loads of the current time, and their work over the step.
void point_loads(const Model& m, State& s, double dt_work) {
  const double t = s.time;
  EnergyLedger& e = s.energy;
  for (std::size_t l = 0; l < m.loads.size(); ++l) {
    const PointLoad& load = m.loads[l];
    const double f = load.factor(t);
    const Vec3 force = f * load.force;
    const Vec3 moment = f * load.moment;
    e.work_external_loads += 0.5 * dt_work *
                             ((s.load_force[l] + force).dot(s.velocity[load.node]) +
                              (s.load_moment[l] + moment).dot(s.angular_velocity[load.node]));
    s.load_force[l] = force;
    s.load_moment[l] = moment;
    s.force[load.node] += force;
    s.torque[load.node] += moment;
  }
}

// Stage local_damping: Cundall damping, each component reduced by lambda |F| sign(v); not on
// constrained DOFs, whose force is the measured reaction.
void local_damping(const Model& m, State& s, double dt_work) {
  if (m.local_damping <= 0.0) return;
  const int n = m.node_count();
  const double lambda = m.local_damping;
  std::vector<Vec3>& damping_force = s.workspace.local_damping_force;
  std::vector<Vec3>& damping_torque = s.workspace.local_damping_torque;
  double dissipated = 0.0;
  for (int k = 0; k < n; ++k) {
    Vec3 fd, td;
    for (int d = 0; d < 3; ++d) {
      fd(d) = -lambda * std::abs(s.force[k](d)) * sign_of(s.velocity[k](d));
      td(d) = -lambda * std::abs(s.torque[k](d)) * sign_of(s.angular_velocity[k](d));
    }
    damping_force[k] = fd;
    damping_torque[k] = td;
  }
  for (const ConstrainedNode& c : m.constrained_nodes)
    for (int d = 0; d < 3; ++d) {
      if (c.mask & (1u << d)) damping_force[c.node](d) = 0.0;
      if (c.mask & (1u << (3 + d))) damping_torque[c.node](d) = 0.0;
    }
  for (std::size_t a = 0; a < m.anchors.size(); ++a)
    if (anchor_holds(s, a)) damping_force[m.anchors[a].node].setZero();
  for (int k = 0; k < n; ++k) {
    s.force[k] += damping_force[k];
    s.torque[k] += damping_torque[k];
  }
  // Dissipation over the step: the new damping force on the half-step displacement, which
  // is never negative since the force opposes that very velocity. Per stem too (same values).
  auto node_dissipation = [&](int k) {
    return dt_work * (damping_force[k].dot(s.velocity[k]) + damping_torque[k].dot(s.angular_velocity[k]));
  };
  if (s.stem_impacts.enabled()) {
    std::vector<StemImpact>& stems = s.stem_impacts.stems;
    for (int k = 0; k < n; ++k) {
      const double d = node_dissipation(k);
      dissipated -= d;
      stems[static_cast<std::size_t>(m.node_stem[k])].local_damping -= d;
    }
  } else {
    for (int k = 0; k < n; ++k) dissipated -= node_dissipation(k);
  }
  s.energy.local_damping += dissipated;
}

// Stage reactions: what the support/drive of each constrained DOF must add so that the DOF
// follows its prescription, R = m a_prescribed - F (a from the prescribed displacement history),
// and the work of the reactions over the step.
void reactions(const Model& m, State& s, double dt_work) {
  const double t = s.time;
  const double dt = m.time_step;
  for (std::size_t ci = 0; ci < m.constrained_nodes.size(); ++ci) {
    const ConstrainedNode& c = m.constrained_nodes[ci];
    Vec3 r_force = Vec3::Zero();
    Vec3 r_torque = Vec3::Zero();
    const Mat3 inertia = c.has_rotation_constraint()
                             ? Mat3(inverse_inertia_world(m, s, c.node).inverse())
                             : Mat3::Identity();
    for (int d = 0; d < 3; ++d) {
      if (c.mask & (1u << d)) {
        const double acc = (prescribed(m, c, d, t + dt) - 2.0 * prescribed(m, c, d, t) +
                            prescribed(m, c, d, t - dt)) / (dt * dt);
        r_force(d) = m.node_mass[c.node] * acc - s.force[c.node](d);
      }
      if (c.mask & (1u << (3 + d))) {
        const double acc = (prescribed(m, c, 3 + d, t + dt) - 2.0 * prescribed(m, c, 3 + d, t) +
                            prescribed(m, c, 3 + d, t - dt)) / (dt * dt);
        r_torque(d) = inertia(d, d) * acc - s.torque[c.node](d);
      }
    }
    s.energy.work_prescribed +=
        0.5 * dt_work *
        ((s.reaction_force[ci] + r_force).dot(s.velocity[c.node]) +
         (s.reaction_torque[ci] + r_torque).dot(s.angular_velocity[c.node]));
    s.reaction_force[ci] = r_force;
    s.reaction_torque[ci] = r_torque;
  }
  // Intact anchors hold their node at rest: R = -F (m a = 0), working on the node's velocity as
  // a support's reaction does (at rest: no work). A released anchor holds nothing (0).
  for (std::size_t a = 0; a < m.anchors.size(); ++a) {
    AnchorState& st = s.anchors[a];
    const NodeIndex node = m.anchors[a].node;
    const Vec3 r_force = anchor_holds(s, a) ? Vec3(-s.force[node]) : Vec3::Zero();
    s.energy.work_prescribed += 0.5 * dt_work * (st.reaction_force + r_force).dot(s.velocity[node]);
    st.reaction_force = r_force;
  }
}

// Stage compute_forces: all forces and torques at the current positions, with the velocities of
// the half step (viscous and Cundall terms). dt_work: the step over which works are accumulated
// (0 at the start).
template <class Clock>
void compute_forces(const Model& m, State& s, double dt_work, Clock& clock) {
  size_workspace(m, s);
  clock(Stage::gravity, [&] { gravity(m, s); });
  clock(Stage::bonds, [&] { bonds(m, s, dt_work); });
  clock(Stage::anchors, [&] { anchors(m, s); });
  clock(Stage::cables, [&] { cables(m, s); });
  contacts(m, s, dt_work, clock);
  if (s.stem_impacts.enabled()) finish_stem_impacts(m, s);
  clock(Stage::point_loads, [&] { point_loads(m, s, dt_work); });
  clock(Stage::local_damping, [&] { local_damping(m, s, dt_work); });
  clock(Stage::reactions, [&] { reactions(m, s, dt_work); });
}

// Stage kinetic_energy: of the nodes and the free bodies, at the end of the step.
void kinetic_energy(const Model& m, State& s) {
  double kt = 0.0, kr = 0.0, kb = 0.0;
  for (int k = 0; k < m.node_count(); ++k) {
    kt += 0.5 * m.node_mass[k] * s.velocity[k].squaredNorm();
    kr += 0.5 * s.angular_velocity[k].dot(s.angular_momentum[k]);
  }
  for (int k = 0; k < m.body_count(); ++k) {
    const BodyParams& b = m.bodies[static_cast<std::size_t>(k)];
    if (!b.free) continue;
    const auto i = static_cast<std::size_t>(k);
    kb += 0.5 * b.mass * s.body_velocity[i].squaredNorm();
    if (b.rotates()) kb += 0.5 * s.body_angular_velocity[i].dot(s.body_angular_momentum[i]);
  }
  s.energy.kinetic_translation = kt;
  s.energy.kinetic_rotation = kr;
  s.energy.kinetic_bodies = kb;
}

// Stage kick: half kick of every node, then the angular velocity that goes with the new momentum;
// two nodes at a time, one per lane, with the operations of angular_velocity_of (step.hpp).
// (Plain pointers: Eigen's packet stores may alias anything, which would reload the data pointers
// of the vectors after every store.)
void kick(const Model& m, State& s, double half_dt) {
  using namespace lanes;
  const int n = m.node_count();
  const double* inv_mass = m.node_inv_mass.data();
  const double* inv_axial = m.node_inv_inertia_axial.data();
  const double* inv_transverse = m.node_inv_inertia_transverse.data();
  const Quat* orientation = s.orientation.data();
  const Vec3* force = s.force.data();
  const Vec3* torque = s.torque.data();
  Vec3* velocity = s.velocity.data();
  Vec3* momentum = s.angular_momentum.data();
  Vec3* spin = s.angular_velocity.data();
  int k = 0;
  for (; k + 1 < n; k += 2) {
    const Lanes c = half_dt * Lanes{inv_mass[k], inv_mass[k + 1]};
    const V3<Lanes> v = lanes_of(velocity[k], velocity[k + 1]) +
                        scaled(c, lanes_of(force[k], force[k + 1]));
    const V3<Lanes> l = lanes_of(momentum[k], momentum[k + 1]) +
                        scaled(half_dt, lanes_of(torque[k], torque[k + 1]));
    const Q4<Lanes> q = lanes_of(orientation[k], orientation[k + 1]);
    const V3<Lanes> a{1.0 - 2.0 * (q.y * q.y + q.z * q.z), 2.0 * (q.x * q.y + q.w * q.z),
                      2.0 * (q.x * q.z - q.w * q.y)};  // body_axis
    const Lanes inv_t{inv_transverse[k], inv_transverse[k + 1]};
    const Lanes inv_a{inv_axial[k], inv_axial[k + 1]};
    const V3<Lanes> w = scaled(inv_t, l) + scaled((inv_a - inv_t) * dot(a, l), a);
    for (int j = 0; j < 2; ++j) {
      velocity[k + j] = lane(v, j);
      momentum[k + j] = lane(l, j);
      spin[k + j] = lane(w, j);
    }
  }
  for (; k < n; ++k) {
    velocity[k] += (half_dt * inv_mass[k]) * force[k];
    momentum[k] += half_dt * torque[k];
    spin[k] = angular_velocity_of(orientation[k], inv_axial[k], inv_transverse[k], momentum[k]);
  }
}

// Drift of node k, and its share of the work of gravity.
inline void drift_node(int k, double dt, const double* mass, const Vec3* velocity, const Vec3* spin,
                       Vec3* position, Quat* orientation, Vec3& mass_weighted_displacement) {
  const Vec3 dx = dt * velocity[k];
  position[k] += dx;
  mass_weighted_displacement += mass[k] * dx;
  // Renormalise by one Newton step of 1/sqrt(n) about 1: the norm is 1 to round-off already,
  // so this is exact to (n - 1)^2 and needs no square root.
  Quat q = exp_rotation(dt * spin[k]) * orientation[k];
  q.coeffs() *= 0.5 * (3.0 - q.squaredNorm());
  orientation[k] = q;
}

// Drift of nodes k and k + 1 at once, one per lane, with the operations of drift_node, when both
// turn by little enough for the series of exp_rotation; otherwise false, having changed nothing.
[[gnu::always_inline]] inline bool drift_two_nodes(int k, double dt, const double* mass,
                                                   const Vec3* velocity, const Vec3* spin,
                                                   Vec3* position, Quat* orientation,
                                                   Vec3& mass_weighted_displacement) {
  using namespace lanes;
  const V3<Lanes> phi = scaled(dt, lanes_of(spin[k], spin[k + 1]));
  const Lanes a2 = dot(phi, phi);
  if (!all_lanes(a2 < 1e-8)) return false;
  const Lanes c = 1.0 - a2 / 8.0 + a2 * a2 / 384.0;             // exp_rotation's series
  const Lanes s_over_a = 0.5 - a2 / 48.0 + a2 * a2 / 3840.0;
  Q4<Lanes> q = product(Q4<Lanes>{s_over_a * phi.x, s_over_a * phi.y, s_over_a * phi.z, c},
                        lanes_of(orientation[k], orientation[k + 1]));
  const Lanes renormalise = 0.5 * (3.0 - squared_norm(q));
  q = {q.x * renormalise, q.y * renormalise, q.z * renormalise, q.w * renormalise};
  const V3<Lanes> dx = scaled(dt, lanes_of(velocity[k], velocity[k + 1]));
  for (int l = 0; l < 2; ++l) {
    const Vec3 dx_l = lane(dx, l);
    position[k + l] += dx_l;
    mass_weighted_displacement += mass[k + l] * dx_l;
    orientation[k + l] = lane(q, l);
  }
  return true;
}

// Stage drift: positions and orientations over the step (bodies, then nodes, two at a time), and
// the work of gravity on the displacement.
void drift(const Model& m, State& s, double dt) {
  Vec3 mass_weighted_displacement = Vec3::Zero();
  for (int k = 0; k < m.body_count(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Vec3 dx = dt * s.body_velocity[i];
    s.body_position[i] += dx;
    const BodyParams& b = m.bodies[i];
    if (b.free) {
      mass_weighted_displacement += b.mass * dx;
      if (b.rotates()) {
        s.body_orientation[i] = rotate_free_body(b, s.body_orientation[i], s.body_angular_momentum[i], dt);
        s.body_angular_velocity[i] = body_spin(b, s.body_orientation[i], s.body_angular_momentum[i]);
      }
    }
  }
  const int n = m.node_count();
  const double* mass = m.node_mass.data();
  const Vec3* velocity = s.velocity.data();
  const Vec3* spin = s.angular_velocity.data();
  Vec3* position = s.position.data();
  Quat* orientation = s.orientation.data();
  Vec3& sum = mass_weighted_displacement;
  int k = 0;
  for (; k + 1 < n; k += 2) {
    if (drift_two_nodes(k, dt, mass, velocity, spin, position, orientation, sum)) continue;
    drift_node(k, dt, mass, velocity, spin, position, orientation, sum);
    drift_node(k + 1, dt, mass, velocity, spin, position, orientation, sum);
  }
  if (k < n) drift_node(k, dt, mass, velocity, spin, position, orientation, sum);
  s.energy.work_gravity += m.gravity.dot(mass_weighted_displacement);
}

}  // namespace

State make_initial_state(const Model& m) {
  State s;
  const auto n = static_cast<std::size_t>(m.node_count());
  s.position = m.node_initial_position;
  s.orientation = m.node_initial_orientation;
  s.velocity.assign(n, Vec3::Zero());
  s.angular_momentum.assign(n, Vec3::Zero());
  s.angular_velocity.assign(n, Vec3::Zero());
  s.force.assign(n, Vec3::Zero());
  s.torque.assign(n, Vec3::Zero());
  s.load_force.assign(m.loads.size(), Vec3::Zero());
  s.load_moment.assign(m.loads.size(), Vec3::Zero());
  s.reaction_force.assign(m.constrained_nodes.size(), Vec3::Zero());
  s.reaction_torque.assign(m.constrained_nodes.size(), Vec3::Zero());
  s.bonds.resize(m.bonds.size());
  for (std::size_t b = 0; b < m.bonds.size(); ++b)
    s.bonds[b].bending = initial_bending_state(m.bonds[b].bending);
  s.failures.reserve(m.bonds.size());  // a step appends without allocating
  s.yields.reserve(m.bonds.size());
  s.anchors.resize(m.anchors.size());
  for (std::size_t a = 0; a < m.anchors.size(); ++a)
    s.anchors[a].law = initial_anchor_state(m.anchors[a].law);
  s.cables.resize(m.cables.size());
  const auto nb = m.bodies.size();
  s.body_position = m.body_initial_position;
  s.body_orientation = m.body_initial_orientation;
  s.body_velocity.assign(nb, Vec3::Zero());
  s.body_angular_velocity.assign(nb, Vec3::Zero());
  s.body_angular_momentum.assign(nb, Vec3::Zero());
  s.body_force.assign(nb, Vec3::Zero());
  s.body_torque.assign(nb, Vec3::Zero());
  s.body_contact_force.assign(nb, Vec3::Zero());
  size_stem_impacts(m, s);
  size_workspace(m, s);
  return s;
}

namespace {

// How step() runs a stage: Untimed just calls it (the ordinary path, nothing added); Timed adds
// its wall time to a StepProfile.
struct Untimed {
  template <class StageFunction>
  void operator()(Stage, StageFunction&& run) const {
    run();
  }
};

struct Timed {
  using Clock = std::chrono::steady_clock;
  StepProfile& profile;
  template <class StageFunction>
  void operator()(Stage stage, StageFunction&& run) const {
    const Clock::time_point start = Clock::now();
    run();
    StageTime& t = profile[stage];
    t.seconds += std::chrono::duration<double>(Clock::now() - start).count();
    ++t.calls;
  }
};

template <class Clock>
void run_stages(const Model& m, State& s, Clock& clock) {
  const double dt = m.time_step;
  const double t = s.time;
  clock(Stage::kick, [&] { kick(m, s, 0.5 * dt); });
  clock(Stage::kick_bodies, [&] { kick_bodies(m, s, 0.5 * dt, t, t + dt); });
  clock(Stage::constrain_for_drift, [&] { constrain_for_drift(m, s, dt); });
  clock(Stage::drift, [&] { drift(m, s, dt); });
  s.time = static_cast<double>(s.step + 1) * dt;  // no drift of the clock by summation
  s.step += 1;
  compute_forces(m, s, dt, clock);
  clock(Stage::kick, [&] { kick(m, s, 0.5 * dt); });
  clock(Stage::kick_bodies, [&] { kick_bodies(m, s, 0.5 * dt, s.time - dt, s.time + dt); });
  clock(Stage::constrain_at_time, [&] { constrain_at_time(m, s, dt); });
  clock(Stage::kinetic_energy, [&] { kinetic_energy(m, s); });
}

}  // namespace

void initialize_dynamics(const Model& m, State& s) {
  for (int k = 0; k < m.node_count(); ++k)
    s.angular_momentum[k] = angular_momentum_from_velocity(m, s, k, s.angular_velocity[k]);
  for (int k = 0; k < m.body_count(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    const BodyParams& b = m.bodies[i];
    if (!b.rotates()) continue;
    const Quat& q = s.body_orientation[i];  // L = R I R^T omega
    s.body_angular_momentum[i] = q * (b.inertia.cwiseProduct(q.conjugate() * s.body_angular_velocity[i]));
  }
  if (m.time_step > 0.0) {
    constrain_at_time(m, s, m.time_step);
    for (int k = 0; k < m.body_count(); ++k) {
      const BodyParams& b = m.bodies[static_cast<std::size_t>(k)];
      if (!b.free) s.body_velocity[static_cast<std::size_t>(k)] = kinematic_velocity(m, b, -m.time_step, m.time_step);
    }
  }
  Untimed untimed;
  compute_forces(m, s, 0.0, untimed);
  kinetic_energy(m, s);
  s.initial_energy = s.energy.stored();
}

void step(const Model& m, State& s, StepProfile* profile) {
  if (profile == nullptr) {
    Untimed untimed;
    run_stages(m, s, untimed);
    return;
  }
  Timed timed{*profile};
  const Timed::Clock::time_point start = Timed::Clock::now();
  run_stages(m, s, timed);
  profile->step.seconds += std::chrono::duration<double>(Timed::Clock::now() - start).count();
  ++profile->step.calls;
}

}  // namespace stemdem
