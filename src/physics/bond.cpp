#include "physics/bond.hpp"

#include <algorithm>
#include <cmath>

#include "physics/lanes.hpp"

namespace stemdem {

Vec3 rotation_vector_large(double w, const Vec3& v) {
  const double s = v.norm();
  return (2.0 * std::atan2(s, w) / s) * v;
}

namespace {

// The bond arithmetic is written once over a lane type (lanes.hpp): T = double for one bond,
// T = Lanes for two at once. evaluate_all takes bonds in pairs and falls back to one at a time
// for a pair outside the common case; the results are the same bits either way.
using namespace lanes;

// --- Loading bonds into lanes ----------------------------------------------------------------

// The node arrays a bond reads, as plain pointers: a store through Eigen's packets may alias
// anything, so State's vectors would have their data pointers reloaded after every store.
struct Nodes {
  const Vec3* position;
  const Quat* orientation;
  const Vec3* velocity;
  const Vec3* angular_velocity;
  double time;
  explicit Nodes(const State& st)
      : position(st.position.data()), orientation(st.orientation.data()),
        velocity(st.velocity.data()), angular_velocity(st.angular_velocity.data()),
        time(st.time) {}
};

// One bond (T = double) or two (T = Lanes): their values, lane by lane.
template <class T>
struct Bonds;
template <>
struct Bonds<double> {
  const BondParams* params[1];
  const BondState* states[1];
  template <class Get>
  double operator()(Get&& get) const {
    return get(*params[0], *states[0]);
  }
};
template <>
struct Bonds<Lanes> {
  const BondParams* params[2];
  const BondState* states[2];
  template <class Get>
  Lanes operator()(Get&& get) const {
    return Lanes{get(*params[0], *states[0]), get(*params[1], *states[1])};
  }
};

template <class T>
STEMDEM_LANES_INLINE T param(const Bonds<T>& bonds, double BondParams::*field) {
  return bonds([field](const BondParams& b, const BondState&) { return b.*field; });
}
// The values of `array` at node i (at_i) or node j of the bonds.
template <class T>
STEMDEM_LANES_INLINE V3<T> at_node(const Bonds<T>& bonds, const Vec3* array, bool at_i) {
  auto node = [at_i](const BondParams& b) { return at_i ? b.node_i : b.node_j; };
  return {bonds([&](const BondParams& b, const BondState&) { return array[node(b)].x(); }),
          bonds([&](const BondParams& b, const BondState&) { return array[node(b)].y(); }),
          bonds([&](const BondParams& b, const BondState&) { return array[node(b)].z(); })};
}
template <class T>
STEMDEM_LANES_INLINE Q4<T> at_node(const Bonds<T>& bonds, const Quat* array, bool at_i) {
  auto node = [at_i](const BondParams& b) { return at_i ? b.node_i : b.node_j; };
  return {bonds([&](const BondParams& b, const BondState&) { return array[node(b)].x(); }),
          bonds([&](const BondParams& b, const BondState&) { return array[node(b)].y(); }),
          bonds([&](const BondParams& b, const BondState&) { return array[node(b)].z(); }),
          bonds([&](const BondParams& b, const BondState&) { return array[node(b)].w(); })};
}

// --- The bond --------------------------------------------------------------------------------

// What depends on the two node orientations alone: the mid frame and the relative rotation.
template <class T>
struct Frame {
  M3<T> r_m;         // R_m, bond frame -> world
  V3<T> theta;       // [rad] log(q_i^-1 q_j) by the series of rotation_vector (bond.hpp)
  T w;               // scalar part of q_i^-1 q_j (made >= 0) and its vector part, for the
  V3<T> v;           // exact form where the series does not hold
  bool series_holds;  // in every lane
};

template <class T>
STEMDEM_LANES_INLINE Frame<T> frame_of(const Q4<T>& qi, const Q4<T>& qj) {
  Q4<T> q = product(Q4<T>{-qi.x, -qi.y, -qi.z, qi.w}, qj);  // q_i^-1 q_j
  const T sign = sign_below_zero(q.w);                        // q and -q: the same rotation
  q = {sign * q.x, sign * q.y, sign * q.z, sign * q.w};
  // Half rotation: (1 + w, v) normalised; for a unit q its norm is sqrt(2 (1 + w)).
  const T one_plus_w = 1.0 + q.w;
  const T inv_norm = 1.0 / square_root(2.0 * one_plus_w);
  const Q4<T> half{inv_norm * q.x, inv_norm * q.y, inv_norm * q.z, inv_norm * one_plus_w};
  Frame<T> f;
  f.r_m = rotation_matrix(product(qi, half));
  // rotation_vector (bond.hpp), the series: angle / |v| = (2 / w) atan(t) / t, t = |v| / w.
  f.w = q.w;
  f.v = {q.x, q.y, q.z};
  const T s2 = dot(f.v, f.v);
  f.series_holds = all_lanes(s2 < 0.0025 * q.w * q.w);
  const T inv_w = 1.0 / q.w;
  const T t2 = s2 * inv_w * inv_w;
  const T factor =
      (2.0 * inv_w) *
      (1.0 - t2 * (1.0 / 3.0 - t2 * (1.0 / 5.0 - t2 * (1.0 / 7.0 - t2 * (1.0 / 9.0)))));
  f.theta = scaled(factor, f.v);
  return f;
}

// The forces and moments of a bond in its frame, back in the world, with its stored energies.
template <class T>
struct Forces {
  V3<T> d;                  // [m] x_j - x_i
  T u_x;                    // [m] axial extension
  V3<T> f_local, m_local;   // [N], [N·m] bond frame, elastic + viscous
  V3<T> f_world, m_world;   // [N], [N·m]
  V3<T> arm_torque;         // [N·m] (d/2) x f_world
  T normal, shear, twist;   // [J] stored
  T damping;                // [J] viscous dissipation over dt
};

// moment_y, moment_z: [N·m] the bending moment, bond frame.
template <class T, bool kDamped>
STEMDEM_LANES_INLINE Forces<T> forces_of(const Bonds<T>& bonds, const Nodes& st,
                                        const Frame<T>& frame, T moment_y, T moment_z, double dt) {
  Forces<T> f;
  const M3<T>& r_m = frame.r_m;
  f.d = at_node(bonds, st.position, false) - at_node(bonds, st.position, true);
  const V3<T> d_local = transpose_times(r_m, f.d);
  const T k_normal = param(bonds, &BondParams::k_normal);
  const T k_shear = param(bonds, &BondParams::k_shear);
  const T k_twist = param(bonds, &BondParams::k_twist);
  f.u_x = d_local.x - param(bonds, &BondParams::rest_length);
  f.f_local = {k_normal * f.u_x, k_shear * d_local.y, k_shear * d_local.z};
  f.normal = 0.5 * k_normal * f.u_x * f.u_x;
  f.shear = 0.5 * k_shear * (d_local.y * d_local.y + d_local.z * d_local.z);
  const T twist = k_twist * frame.theta.x;
  f.twist = 0.5 * twist * frame.theta.x;
  f.m_local = {twist, moment_y, moment_z};
  f.damping = T{};
  if constexpr (kDamped) {
    // Rates in the bond frame: the frame turns with the mean spin of the two nodes.
    const V3<T> wi = at_node(bonds, st.angular_velocity, true);
    const V3<T> wj = at_node(bonds, st.angular_velocity, false);
    const V3<T> w_mean = scaled(0.5, wi + wj);
    const V3<T> vi = at_node(bonds, st.velocity, true);
    const V3<T> vj = at_node(bonds, st.velocity, false);
    const V3<T> v_rel = (vj - vi) - cross(w_mean, f.d);
    const V3<T> v_local = transpose_times(r_m, v_rel);
    const V3<T> w_local = transpose_times(r_m, wj - wi);
    const T c_shear = param(bonds, &BondParams::c_shear);
    const T c_bending = param(bonds, &BondParams::c_bending);
    const V3<T> fd{param(bonds, &BondParams::c_normal) * v_local.x, c_shear * v_local.y,
                   c_shear * v_local.z};
    const V3<T> md{param(bonds, &BondParams::c_twist) * w_local.x, c_bending * w_local.y,
                   c_bending * w_local.z};
    f.f_local = f.f_local + fd;
    f.m_local = f.m_local + md;
    f.damping = (dot(fd, v_local) + dot(md, w_local)) * dt;
  }
  f.f_world = times(r_m, f.f_local);
  f.m_world = times(r_m, f.m_local);
  f.arm_torque = scaled(0.5, cross(f.d, f.f_world));
  return f;
}

// Lane k of the forces onto the two nodes of its bond b, and the outputs into its state.
template <class T>
STEMDEM_LANES_INLINE void apply(const Forces<T>& f, int k, const BondParams& b, BondState& s,
                               Vec3* force, Vec3* torque) {
  s.normal_force = lane(f.f_local.x, k);
  s.shear_force = Vec2(lane(f.f_local.y, k), lane(f.f_local.z, k));
  s.twist_moment = lane(f.m_local.x, k);
  s.axial_strain = lane(f.u_x, k) / b.rest_length;
  const Vec3 f_world = lane(f.f_world, k);
  const Vec3 m_world = lane(f.m_world, k);
  const Vec3 arm_torque = lane(f.arm_torque, k);
  force[b.node_i] += f_world;
  force[b.node_j] -= f_world;
  torque[b.node_i] += arm_torque + m_world;
  torque[b.node_j] += arm_torque - m_world;
}

// One bond, every case: broken, beyond the series, plastic, failing.
template <bool kDamped>
STEMDEM_LANES_INLINE BondEnergy evaluate(const BondParams& b, BondState& s, const Nodes& st,
                                        Vec3* force, Vec3* torque, double dt) {
  BondEnergy e;
  if (s.bending.broken) return e;
  const Bonds<double> bond{{&b}, {&s}};
  Frame<double> frame =
      frame_of(at_node(bond, st.orientation, true), at_node(bond, st.orientation, false));
  if (!frame.series_holds) {
    const Vec3 theta = rotation_vector_large(frame.w, Vec3(frame.v.x, frame.v.y, frame.v.z));
    frame.theta = {theta.x(), theta.y(), theta.z()};
  }
  const Vec2 theta_b(frame.theta.y, frame.theta.z);
  const BendingIncrement inc = update_bending(b.bending, s.bending, theta_b - s.theta_bending);
  s.theta_bending = theta_b;
  const Forces<double> f = forces_of<double, kDamped>(bond, st, frame, s.bending.moment.x(),
                                                      s.bending.moment.y(), dt);
  e.plastic = inc.plastic_work;
  e.just_yielded = inc.just_yielded;
  if (inc.just_broke) {
    // Everything the bond stored goes: bending, and the normal, shear and twist energy too.
    e.released = inc.released_energy + f.normal + f.shear + f.twist;
    e.just_broke = true;
    s.broken_time = st.time;
    s.normal_force = 0.0;
    s.shear_force.setZero();
    s.twist_moment = 0.0;
    return e;  // carries nothing from now on
  }
  e.normal = f.normal;
  e.shear = f.shear;
  e.twist = f.twist;
  e.bending = bending_energy(b.bending, s.bending);
  e.damping = f.damping;
  apply(f, 0, b, s, force, torque);
  return e;
}

// Bonds b[0] and b[1] at once when both are in the common case: intact, within the series, and
// elastic (the trial moment inside the envelope: update_bending's fast path, lane by lane).
// Otherwise returns false, having changed nothing.
template <bool kDamped>
STEMDEM_LANES_INLINE bool evaluate_two(const BondParams* b, BondState* s, const Nodes& st,
                                      Vec3* force, Vec3* torque, double dt, BondEnergy* e) {
  if (s[0].bending.broken || s[1].bending.broken) return false;
  const Bonds<Lanes> bonds{{&b[0], &b[1]}, {&s[0], &s[1]}};
  const Frame<Lanes> frame =
      frame_of(at_node(bonds, st.orientation, true), at_node(bonds, st.orientation, false));
  if (!frame.series_holds) return false;
  const Lanes k = bonds([](const BondParams& p, const BondState& q) {
    return current_stiffness(p.bending, q.bending);
  });
  auto state = [&bonds](auto get) {
    return bonds([&get](const BondParams&, const BondState& q) { return get(q); });
  };
  const Lanes moment_y = state([](const BondState& q) { return q.bending.moment.x(); });
  const Lanes moment_z = state([](const BondState& q) { return q.bending.moment.y(); });
  const Lanes last_y = state([](const BondState& q) { return q.theta_bending.x(); });
  const Lanes last_z = state([](const BondState& q) { return q.theta_bending.y(); });
  const Lanes envelope = state([](const BondState& q) { return q.bending.envelope; });
  const Lanes trial_y = moment_y + k * (frame.theta.y - last_y);
  const Lanes trial_z = moment_z + k * (frame.theta.z - last_z);
  if (!all_lanes(trial_y * trial_y + trial_z * trial_z <= envelope * envelope)) return false;

  const Forces<Lanes> f = forces_of<Lanes, kDamped>(bonds, st, frame, trial_y, trial_z, dt);
  const Lanes bending = 0.5 * (trial_y * trial_y + trial_z * trial_z) / k;  // bending_energy
  for (int k_lane = 0; k_lane < 2; ++k_lane) {
    s[k_lane].bending.moment = Vec2(trial_y[k_lane], trial_z[k_lane]);
    s[k_lane].theta_bending = Vec2(frame.theta.y[k_lane], frame.theta.z[k_lane]);
    e[k_lane].normal = f.normal[k_lane];
    e[k_lane].shear = f.shear[k_lane];
    e[k_lane].twist = f.twist[k_lane];
    e[k_lane].bending = bending[k_lane];
    e[k_lane].damping = f.damping[k_lane];
    apply(f, k_lane, b[k_lane], s[k_lane], force, torque);
  }
  return true;
}

}  // namespace

BondEnergy evaluate_bond(const BondParams& b, BondState& s, const State& st, Vec3* force,
                         Vec3* torque, bool damped, double dt) {
  const Nodes nodes(st);
  return damped ? evaluate<true>(b, s, nodes, force, torque, dt)
                : evaluate<false>(b, s, nodes, force, torque, dt);
}

namespace {

// What happened to bond b now: which stem, where, at what moment [N·m]. The step appends it to
// State::failures or State::yields (reserved for all bonds: no allocation).
BondEvent bond_event(const Model& m, const State& s, BondIndex b, double moment) {
  const BondParams& bp = m.bonds[b];
  BondEvent ev;
  ev.bond = b;
  ev.stem = m.node_stem[bp.node_i];
  ev.bond_in_stem = b - m.stems[ev.stem].first_bond;
  ev.time = s.time;
  ev.position = 0.5 * (s.position[bp.node_i] + s.position[bp.node_j]);
  ev.moment = moment;
  return ev;
}

// kTrack: also into State::stem_impacts (physics/stem_impacts.hpp), the same values, so that the
// ledger's sums keep their order of additions.
template <bool kDamped, bool kTrack>
void evaluate_all(const Model& m, State& s, double dt_work) {
  EnergyLedger& e = s.energy;
  double e_normal = 0.0, e_shear = 0.0, e_twist = 0.0, e_bending = 0.0;
  const double dt_bond = dt_work > 0.0 ? m.time_step : 0.0;
  const Nodes nodes(s);
  Vec3* force = s.force.data();
  Vec3* torque = s.torque.data();
  const BondParams* params = m.bonds.data();
  BondState* states = s.bonds.data();
  const int count = m.bond_count();
  if constexpr (kTrack)
    for (StemImpact& si : s.stem_impacts.stems) si.elastic = 0.0;  // anchors and cables add theirs
  auto account = [&](int b, const BondEnergy& be) __attribute__((always_inline)) {
    e_normal += be.normal;
    e_shear += be.shear;
    e_twist += be.twist;
    e_bending += be.bending;
    e.plastic_work += be.plastic;
    e.bond_damping += be.damping;
    if (be.just_yielded) s.yields.push_back(bond_event(m, s, b, params[b].bending.m_elast));
    if (be.just_broke) {
      e.fracture_released += be.released;
      s.failures.push_back(bond_event(m, s, b, params[b].bending.m_rupt));
    }
    if constexpr (kTrack) {
      StemImpact& si = s.stem_impacts.stems[static_cast<std::size_t>(m.node_stem[params[b].node_i])];
      si.elastic += be.normal + be.shear + be.twist + be.bending;
      si.plastic += be.plastic;
      si.bond_damping += be.damping;
      const BendingState& bending = states[b].bending;
      if (be.just_broke) si.fracture += be.released;
      // (|M| / M_Rupt)^2 above the peak, without a division for the bonds below it.
      const double m_rupt = params[b].bending.m_rupt;
      const double moment_squared = bending.broken ? m_rupt * m_rupt : bending.moment.squaredNorm();
      if (moment_squared > si.peak_utilisation_squared * (m_rupt * m_rupt))
        si.peak_utilisation_squared = std::min(1.0, moment_squared / (m_rupt * m_rupt));
    }
  };
  int b = 0;
  for (; b + 1 < count; b += 2) {
    BondEnergy pair[2];
    if (evaluate_two<kDamped>(params + b, states + b, nodes, force, torque, dt_bond, pair)) {
      account(b, pair[0]);
      account(b + 1, pair[1]);
    } else {
      for (const int one : {b, b + 1})
        account(one, evaluate<kDamped>(params[one], states[one], nodes, force, torque, dt_bond));
    }
  }
  if (b < count) account(b, evaluate<kDamped>(params[b], states[b], nodes, force, torque, dt_bond));
  e.elastic_normal = e_normal;
  e.elastic_shear = e_shear;
  e.elastic_twist = e_twist;
  e.elastic_bending = e_bending;
}

}  // namespace

void evaluate_bonds(const Model& m, State& s, double dt_work) {
  const bool track = s.stem_impacts.enabled();
  if (m.has_bond_damping)
    track ? evaluate_all<true, true>(m, s, dt_work) : evaluate_all<true, false>(m, s, dt_work);
  else
    track ? evaluate_all<false, true>(m, s, dt_work) : evaluate_all<false, false>(m, s, dt_work);
}

}  // namespace stemdem
