#include "physics/contact.hpp"

#include <algorithm>
#include <cmath>
#include <array>
#include <limits>
#include <numbers>

#include "physics/contact_geometry.hpp"
#include "physics/stem_impacts.hpp"

namespace stemdem {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A collider as the pipeline sees it: a capsule (axis p-q, radius) with its dynamics.
struct Capsule {
  Vec3 p, q;
  double radius;
  std::int32_t material;
};

ColliderId node_id(const Model& m, NodeIndex n) { return static_cast<ColliderId>(m.bond_count() + n); }

// Centre [m] of sphere `piece` of a clump (or the centre of any other body) in the world.
Vec3 piece_centre(const Model& m, const State& s, std::size_t body, std::int32_t piece) {
  const BodyParams& b = m.bodies[body];
  if (b.shape != BodyShape::Clump) return s.body_position[body];
  return s.body_position[body] +
         s.body_orientation[body] * m.body_sphere_offset[static_cast<std::size_t>(b.first_sphere + piece)];
}
double piece_radius(const Model& m, std::size_t body, std::int32_t piece) {
  const BodyParams& b = m.bodies[body];
  if (b.shape != BodyShape::Clump) return b.radius;
  return m.body_sphere_radius[static_cast<std::size_t>(b.first_sphere + piece)];
}

std::uint64_t key_of(ColliderId a, ColliderId b) {
  const ColliderId lo = std::min(a, b), hi = std::max(a, b);
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

Capsule capsule_of(const Model& m, const State& s, ColliderId id) {
  const ColliderRef ref = collider_ref(m, id);
  switch (ref.kind) {
    case ColliderKind::Segment: {
      const BondParams& b = m.bonds[static_cast<std::size_t>(ref.index)];
      return {s.position[b.node_i], s.position[b.node_j], b.radius,
              m.stem_contact_material[static_cast<std::size_t>(m.node_stem[b.node_i])]};
    }
    case ColliderKind::Node: {
      const Vec3& x = s.position[ref.index];
      return {x, x, m.node_radius[ref.index],
              m.stem_contact_material[static_cast<std::size_t>(m.node_stem[ref.index])]};
    }
    case ColliderKind::Body: {
      const auto k = static_cast<std::size_t>(ref.index);
      const BodyParams& b = m.bodies[k];
      const Vec3& x = s.body_position[k];
      if (b.shape == BodyShape::Cylinder) {
        const Vec3 half = 0.5 * b.length * b.axis;
        return {x - half, x + half, b.radius, b.material};
      }
      if (b.shape == BodyShape::Clump) {
        const Vec3 c = piece_centre(m, s, k, ref.piece);
        return {c, c, piece_radius(m, k, ref.piece), b.material};
      }
      return {x, x, b.radius, b.material};
    }
  }
  return {};
}

// Velocity [m/s] at `point` of collider `id`, at axis parameter t; inverse mass seen there.
struct PointDynamics {
  Vec3 velocity;
  double inverse_mass;
  Vec3 angular_velocity;  // [rad/s] (rolling resistance)
  // [1/(kg·m^2)] inverse rotational inertia about the contact point (rolling damping): of a
  // turning body about an axis through the point, its mean principal moment plus m d^2; of a node
  // its transverse inertia plus m d^2; a segment shares its nodes' as it shares their masses.
  double inverse_rolling_inertia;
};

double node_inverse_rolling_inertia(const Model& m, const State& s, NodeIndex n, const Vec3& point) {
  return 1.0 / (m.node_inertia_transverse[n] + m.node_mass[n] * (point - s.position[n]).squaredNorm());
}

PointDynamics dynamics_at(const Model& m, const State& s, ColliderId id, double t, const Vec3& point) {
  const ColliderRef ref = collider_ref(m, id);
  switch (ref.kind) {
    case ColliderKind::Segment: {
      const BondParams& b = m.bonds[static_cast<std::size_t>(ref.index)];
      const NodeIndex i = b.node_i, j = b.node_j;
      const Vec3 axis_point = (1.0 - t) * s.position[i] + t * s.position[j];
      const Vec3 w = (1.0 - t) * s.angular_velocity[i] + t * s.angular_velocity[j];
      const Vec3 v = (1.0 - t) * s.velocity[i] + t * s.velocity[j] + w.cross(point - axis_point);
      return {v, (1.0 - t) * (1.0 - t) * m.node_inv_mass[i] + t * t * m.node_inv_mass[j], w,
              (1.0 - t) * (1.0 - t) * node_inverse_rolling_inertia(m, s, i, point) +
                  t * t * node_inverse_rolling_inertia(m, s, j, point)};
    }
    case ColliderKind::Node:
      return {s.velocity[ref.index] + s.angular_velocity[ref.index].cross(point - s.position[ref.index]),
              m.node_inv_mass[ref.index], s.angular_velocity[ref.index],
              node_inverse_rolling_inertia(m, s, ref.index, point)};
    case ColliderKind::Body: {
      const auto k = static_cast<std::size_t>(ref.index);
      const BodyParams& b = m.bodies[k];
      const Vec3 v = s.body_velocity[k] + s.body_angular_velocity[k].cross(point - s.body_position[k]);
      const double about_point =
          b.inertia.sum() / 3.0 + b.mass * (point - s.body_position[k]).squaredNorm();
      return {v, b.free ? 1.0 / b.mass : 0.0, s.body_angular_velocity[k],
              b.rotates() ? 1.0 / about_point : 0.0};
    }
  }
  return {Vec3::Zero(), 0.0, Vec3::Zero(), 0.0};
}

// Adds force F applied at `point` (axis parameter t) to collider `id`.
void apply_force(const Model& m, State& s, ColliderId id, double t, const Vec3& point, const Vec3& f) {
  const ColliderRef ref = collider_ref(m, id);
  switch (ref.kind) {
    case ColliderKind::Segment: {
      const BondParams& b = m.bonds[static_cast<std::size_t>(ref.index)];
      const NodeIndex i = b.node_i, j = b.node_j;
      const Vec3 axis_point = (1.0 - t) * s.position[i] + t * s.position[j];
      const Vec3 moment = (point - axis_point).cross(f);
      s.force[i] += (1.0 - t) * f;
      s.force[j] += t * f;
      s.torque[i] += (1.0 - t) * moment;
      s.torque[j] += t * moment;
      return;
    }
    case ColliderKind::Node:
      s.force[ref.index] += f;
      s.torque[ref.index] += (point - s.position[ref.index]).cross(f);
      return;
    case ColliderKind::Body: {
      const auto k = static_cast<std::size_t>(ref.index);
      s.body_force[k] += f;
      s.body_contact_force[k] += f;
      s.body_torque[k] += (point - s.body_position[k]).cross(f);
      return;
    }
  }
}

// Adds a pure torque [N·m] to collider `id` (shared by a segment's nodes as a force would be).
void apply_torque(const Model& m, State& s, ColliderId id, double t, const Vec3& torque) {
  const ColliderRef ref = collider_ref(m, id);
  switch (ref.kind) {
    case ColliderKind::Segment: {
      const BondParams& b = m.bonds[static_cast<std::size_t>(ref.index)];
      s.torque[b.node_i] += (1.0 - t) * torque;
      s.torque[b.node_j] += t * torque;
      return;
    }
    case ColliderKind::Node: s.torque[ref.index] += torque; return;
    case ColliderKind::Body: s.body_torque[static_cast<std::size_t>(ref.index)] += torque; return;
  }
}

// What touches the ground (planes, terrain) as spheres, in this order: every stem node (a sphere of
// the node radius) and every sphere of a free sphere or clump. touch(collider, centre [m],
// radius [m], contact material).
template <class Touch>
void for_each_ground_sphere(const Model& m, const State& s, Touch&& touch) {
  for (NodeIndex n = 0; n < m.node_count(); ++n)
    touch(node_id(m, n), s.position[n], m.node_radius[n],
          m.stem_contact_material[static_cast<std::size_t>(m.node_stem[n])]);
  for (int k = 0; k < m.body_count(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    const BodyParams& b = m.bodies[i];
    if (!b.free || (b.shape != BodyShape::Sphere && b.shape != BodyShape::Clump)) continue;
    for (std::int32_t piece = 0; piece < std::max<std::int32_t>(1, b.sphere_count); ++piece)
      touch(first_collider_of_body(m, k) + static_cast<ColliderId>(piece), piece_centre(m, s, i, piece),
            piece_radius(m, i, piece), b.material);
  }
}

// A sphere body or a sphere of a clump.
bool is_rock_sphere(const Model& m, ColliderId id) {
  const ColliderRef ref = collider_ref(m, id);
  if (ref.kind != ColliderKind::Body) return false;
  const BodyShape shape = m.bodies[static_cast<std::size_t>(ref.index)].shape;
  return shape == BodyShape::Sphere || shape == BodyShape::Clump;
}

bool is_kinematic_body(const Model& m, ColliderId id) {
  const ColliderRef ref = collider_ref(m, id);
  return ref.kind == ColliderKind::Body && !m.bodies[static_cast<std::size_t>(ref.index)].free;
}

// Two segments of one stem with only live bonds between them are one piece: no contact; nor
// between two spheres of one clump.
bool same_piece(const Model& m, const State& s, ColliderId a, ColliderId b) {
  const ColliderRef ra = collider_ref(m, a), rb = collider_ref(m, b);
  if (ra.kind == ColliderKind::Body && rb.kind == ColliderKind::Body) return ra.index == rb.index;
  if (ra.kind != ColliderKind::Segment || rb.kind != ColliderKind::Segment) return false;
  const NodeIndex na = m.bonds[static_cast<std::size_t>(ra.index)].node_i;
  const NodeIndex nb = m.bonds[static_cast<std::size_t>(rb.index)].node_i;
  if (m.node_stem[na] != m.node_stem[nb]) return false;
  const int lo = std::min(ra.index, rb.index), hi = std::max(ra.index, rb.index);
  for (int k = lo + 1; k < hi; ++k)
    if (s.bonds[static_cast<std::size_t>(k)].bending.broken) return false;
  return true;
}

// True when the contact point is the far end (t = 1) of a segment whose stem goes on there with a
// live bond of the same radius. Only then is the touch at the joint handed on unchanged: both
// capsules end in the same sphere there, so the next segment's touch at its start has the same
// overlap. Where the radius steps (a tapered log), the two capsules' spheres at the joint differ:
// the thicker one's touch, dropped at t = 1, would vanish with a finite overlap (the thinner one
// may not reach the partner at all) and come back with one as soon as the point left the end,
// a spring charged with energy that no force put in. A log pressed against a stump on
// examples/rockfall/terrain.asc cycled so, gaining tens of joules. With a step both touches count:
// each overlap is continuous in the positions, so the force is that of a potential.
bool ends_at_live_joint(const Model& m, const State& s, ColliderId id, double t) {
  if (t < 1.0) return false;
  const ColliderRef ref = collider_ref(m, id);
  if (ref.kind != ColliderKind::Segment) return false;
  const auto next = static_cast<std::size_t>(ref.index + 1);
  if (next >= m.bonds.size()) return false;
  const BondParams& here = m.bonds[static_cast<std::size_t>(ref.index)];
  return m.bonds[next].node_i == here.node_j && !s.bonds[next].bending.broken &&
         m.bonds[next].radius == here.radius;
}

using Touch = ContactTouch;

bool touch_capsules(const Capsule& a, const Capsule& b, Touch& out) {
  const SegmentPair st = closest_between_segments(a.p, a.q, b.p, b.q);
  const Vec3 ca = a.p + st.s * (a.q - a.p), cb = b.p + st.t * (b.q - b.p);
  const Vec3 d = ca - cb;
  const double dist = d.norm();
  out.overlap = a.radius + b.radius - dist;
  if (out.overlap <= 0.0 || dist <= 0.0) return false;
  out.normal = d / dist;
  out.point = cb + out.normal * (b.radius - 0.5 * out.overlap);
  out.t_a = st.s;
  out.t_b = st.t;
  out.r_eff = a.radius * b.radius / (a.radius + b.radius);
  return true;
}

// The rock-stem work of contact c (force c.force on c.a now, old_force the step before, zero
// for a new contact), its dissipation, peak force and touch, into State::stem_impacts
// (physics/stem_impacts.hpp). da, db: the dynamics of c.a and c.b at the contact point.
void account_stem_impact(const Model& m, State& s, const Contact& c, const Vec3& old_force,
                         const PointDynamics& da, const PointDynamics& db,
                         const Vec3& rolling_torque, double damping, double plastic,
                         double friction, double dt_work) {
  StemImpacts& impacts = s.stem_impacts;
  const ColliderRef ra = collider_ref(m, c.a), rb = collider_ref(m, c.b);
  const int stem_a = stem_of(m, ra), stem_b = stem_of(m, rb);
  if (dt_work > 0.0) account_contact_dissipation(impacts, stem_a, stem_b, damping, plastic, friction);
  for (const bool rock_is_a : {true, false}) {
    if (rock_of(m, rock_is_a ? ra : rb) < 0) continue;
    const double sign = rock_is_a ? 1.0 : -1.0;  // the forces are on a
    const PointDynamics& rock = rock_is_a ? da : db;
    const double work_on_rock =
        sign * (0.5 * dt_work * (old_force + c.force).dot(rock.velocity) +
                dt_work * rolling_torque.dot(rock.angular_velocity));
    const int stem = rock_is_a ? stem_b : stem_a;
    if (stem < 0) {
      impacts.rock_work_other -= work_on_rock;
      continue;
    }
    StemImpact& si = impacts.stems[static_cast<std::size_t>(stem)];
    si.rock_work -= work_on_rock;
    si.peak_contact_force = std::max(si.peak_contact_force, c.force.norm());
    si.touching_now = true;
  }
}

// The contact of a and b found by the narrow phase or a plane: its law with the memory of the
// step before, its force on both, its energies; appended to the new contact set.
// key: the contact's key (default: that of the pair a, b); inherited: the memory to start from
// when the key is new (default: none, a fresh contact).
void resolve(const Model& m, State& s, ColliderId a, ColliderId b, const Touch& touch,
             std::int32_t law_index, double dt_work, std::uint64_t key = 0,
             const ContactMemory* inherited = nullptr) {
  const PointDynamics da = dynamics_at(m, s, a, touch.t_a, touch.point);
  const PointDynamics db = dynamics_at(m, s, b, touch.t_b, touch.point);
  const double inverse_mass = da.inverse_mass + db.inverse_mass;
  if (inverse_mass <= 0.0) return;
  const std::vector<Contact>& active = s.contacts.active;
  ContactScratch& scratch = s.workspace.contacts;
  EnergyLedger& e = s.energy;
  Contact c;
  c.key = key != 0 ? key : key_of(a, b);
  c.a = a;
  c.b = b;
  const auto it = std::lower_bound(active.begin(), active.end(), c.key,
                                   [](const Contact& x, std::uint64_t k) { return x.key < k; });
  c.memory = (it != active.end() && it->key == c.key)
                 ? it->memory
                 : (inherited != nullptr ? *inherited : ContactMemory{});
  c.point = touch.point;
  c.normal = touch.normal;
  c.overlap = touch.overlap;
  const ContactLaw& law = m.contact_laws[static_cast<std::size_t>(law_index)];
  const ContactResult r =
      evaluate_contact(law, c.memory, touch.overlap,
                       touch.normal, da.velocity - db.velocity, 1.0 / inverse_mass, touch.r_eff,
                       m.time_step);
  c.force = r.force;
  c.stored = r.stored;
  double friction = r.friction, damping = r.damping;
  Vec3 rolling_torque = Vec3::Zero();  // [N·m] on a
  if (law.rolling_resistance > 0.0) {
    const double inverse_inertia = da.inverse_rolling_inertia + db.inverse_rolling_inertia;
    const RollingResult roll =
        evaluate_rolling(law, c.memory, touch.normal, da.angular_velocity - db.angular_velocity,
                         r.normal_force, touch.overlap, touch.r_eff,
                         inverse_inertia > 0.0 ? 1.0 / inverse_inertia : 0.0, m.time_step);
    c.stored += roll.stored;
    friction += roll.dissipated;
    damping += roll.damping;
    apply_torque(m, s, a, touch.t_a, roll.torque);
    apply_torque(m, s, b, touch.t_b, -roll.torque);
    rolling_torque = roll.torque;
  }
  scratch.stored += c.stored;
  if (dt_work > 0.0) {
    e.contact_damping += damping;
    e.contact_plastic += r.plastic;
    e.friction += friction;
  }
  if (s.stem_impacts.enabled()) {
    const bool continues = it != active.end() && it->key == c.key;
    account_stem_impact(m, s, c, continues ? it->force : Vec3(Vec3::Zero()), da, db,
                        rolling_torque, damping, r.plastic, friction, dt_work);
  }
  apply_force(m, s, a, touch.t_a, touch.point, r.force);
  apply_force(m, s, b, touch.t_b, touch.point, -r.force);
  scratch.next.push_back(c);
}

}  // namespace

ColliderId first_collider_of_body(const Model& m, int body) {
  return static_cast<ColliderId>(m.bond_count() + m.node_count() +
                                 m.body_first_collider[static_cast<std::size_t>(body)]);
}

ColliderRef collider_ref(const Model& m, ColliderId id) {
  const auto b = static_cast<ColliderId>(m.bond_count());
  const auto n = static_cast<ColliderId>(m.node_count());
  if (id < b) return {ColliderKind::Segment, static_cast<std::int32_t>(id), 0};
  if (id < b + n) return {ColliderKind::Node, static_cast<std::int32_t>(id - b), 0};
  const std::size_t collider = id - b - n;
  const std::int32_t body = m.collider_body[collider];
  return {ColliderKind::Body, body,
          static_cast<std::int32_t>(collider) - m.body_first_collider[static_cast<std::size_t>(body)]};
}

double contact_omega_squared(const Model& m) {
  if (m.contact_laws.empty()) return 0.0;
  double lightest_node = kInf, lightest_body = kInf, smallest_radius = kInf;
  for (double mass : m.node_mass) lightest_node = std::min(lightest_node, mass);
  for (double r : m.node_radius) smallest_radius = std::min(smallest_radius, r);
  for (const BodyParams& b : m.bodies) {
    if (b.free) lightest_body = std::min(lightest_body, b.mass);
    if (b.shape != BodyShape::Plane && b.shape != BodyShape::Terrain && b.shape != BodyShape::Clump)
      smallest_radius = std::min(smallest_radius, b.radius);
  }
  for (double r : m.body_sphere_radius) smallest_radius = std::min(smallest_radius, r);
  const double lightest = std::min(lightest_node, lightest_body);
  if (!std::isfinite(lightest)) return 0.0;
  double worst = 0.0;
  for (const ContactLaw& law : m.contact_laws) {
    // Hertz stiffens with the overlap: take it at a tenth of the smallest radius, an overlap
    // that an impact at tens of m/s does not reach.
    const double r = std::isfinite(smallest_radius) ? smallest_radius : 0.1;
    const double k = normal_stiffness(law, 0.1 * r, 0.5 * r) * (1.0 + law.tangential_ratio);
    // Two contacts on the lightest mass, against an immovable partner: 2 k / m.
    worst = std::max(worst, 2.0 * k / lightest);
  }
  return worst;
}

double contact_resolution_time_step(const Model& m) {
  double step = kInf;
  const std::size_t materials = m.contact_materials.size();
  for (std::size_t k = 0; k < m.bodies.size(); ++k) {
    const BodyParams& b = m.bodies[k];
    if (!b.free) continue;
    double radius = b.shape == BodyShape::Clump ? kInf : b.radius;
    for (std::int32_t p = 0; p < b.sphere_count; ++p)
      radius = std::min(radius, m.body_sphere_radius[static_cast<std::size_t>(b.first_sphere + p)]);
    for (std::size_t other = 0; other < materials; ++other) {
      const std::int32_t law = m.law_between(b.material, static_cast<std::int32_t>(other));
      if (law < 0) continue;
      // As contact_omega_squared: Hertz at an overlap of a tenth of the radius.
      const double k_n = normal_stiffness(m.contact_laws[static_cast<std::size_t>(law)], 0.1 * radius, 0.5 * radius);
      if (k_n > 0.0) step = std::min(step, std::numbers::pi * std::sqrt(b.mass / k_n) / kStepsPerContact);
    }
  }
  return step;
}

void broad_phase(const Model& m, State& s) {
  ContactSet& cs = s.contacts;
  ContactScratch& scratch = s.workspace.contacts;
  const int nodes = m.node_count();
  const int bonds = m.bond_count();
  // Free nodes: no live bond left.
  scratch.node_is_free.assign(static_cast<std::size_t>(nodes), 1);
  for (int b = 0; b < bonds; ++b)
    if (!s.bonds[static_cast<std::size_t>(b)].bending.broken) {
      scratch.node_is_free[static_cast<std::size_t>(m.bonds[b].node_i)] = 0;
      scratch.node_is_free[static_cast<std::size_t>(m.bonds[b].node_j)] = 0;
    }

  // Boxes: every potential capsule collider keeps its slot; inactive ones get an empty box far
  // away, so the order (nearly sorted from the last step) survives.
  const std::size_t total = static_cast<std::size_t>(bonds + nodes + m.body_collider_count());
  if (cs.boxes.size() != total) {
    cs.boxes.clear();
    for (std::size_t id = 0; id < total; ++id)
      cs.boxes.push_back({static_cast<ColliderId>(id), Vec3::Zero(), Vec3::Zero()});
  }
  for (ColliderBox& box : cs.boxes) {
    const ColliderRef ref = collider_ref(m, box.id);
    bool active = true;
    if (ref.kind == ColliderKind::Segment) active = !s.bonds[static_cast<std::size_t>(ref.index)].bending.broken;
    if (ref.kind == ColliderKind::Node) active = scratch.node_is_free[static_cast<std::size_t>(ref.index)] != 0;
    if (ref.kind == ColliderKind::Body) {
      const BodyShape shape = m.bodies[static_cast<std::size_t>(ref.index)].shape;
      active = shape != BodyShape::Plane && shape != BodyShape::Terrain;
    }
    if (!active) {
      box.lower = Vec3::Constant(kInf);
      box.upper = Vec3::Constant(kInf);
      continue;
    }
    const Capsule c = capsule_of(m, s, box.id);
    const Vec3 r = Vec3::Constant(c.radius + m.contact_margin);
    box.lower = c.p.cwiseMin(c.q) - r;
    box.upper = c.p.cwiseMax(c.q) + r;
  }
  // Insertion sort by lower x: linear when nearly sorted.
  for (std::size_t i = 1; i < cs.boxes.size(); ++i) {
    ColliderBox key = cs.boxes[i];
    std::size_t j = i;
    while (j > 0 && cs.boxes[j - 1].lower.x() > key.lower.x()) {
      cs.boxes[j] = cs.boxes[j - 1];
      --j;
    }
    cs.boxes[j] = key;
  }
  // The sweep. (Plain pointer and count: a push_back could change any vector for all the compiler
  // knows, and the count of boxes would be recomputed, a division, at every test.)
  scratch.candidates.clear();
  const ColliderBox* sorted = cs.boxes.data();
  const std::size_t count = cs.boxes.size();
  for (std::size_t i = 0; i < count; ++i) {
    const ColliderBox& a = sorted[i];
    if (!std::isfinite(a.lower.x())) break;  // inactive ones are sorted last
    for (std::size_t j = i + 1; j < count; ++j) {
      const ColliderBox& b = sorted[j];
      if (b.lower.x() > a.upper.x()) break;
      if (b.lower.y() > a.upper.y() || a.lower.y() > b.upper.y() || b.lower.z() > a.upper.z() ||
          a.lower.z() > b.upper.z())
        continue;
      scratch.candidates.push_back(key_of(a.id, b.id));
    }
  }
}

// The segment of a touch between a segment and anything else, and the other collider; false for
// any other pair.
bool segment_and_other(const Model& m, ColliderId a, ColliderId b, ColliderId& segment, ColliderId& other) {
  const bool a_segment = collider_ref(m, a).kind == ColliderKind::Segment;
  const bool b_segment = collider_ref(m, b).kind == ColliderKind::Segment;
  if (a_segment == b_segment) return false;
  segment = a_segment ? a : b;
  other = a_segment ? b : a;
  return true;
}

// A contact of a body with a stem that moves across a joint changes segment, so its key changes:
// the memory of the contact it continues (the same collider on another segment of the same piece
// of stem, a contact that ended this step) goes with it: the crushed depth of a hysteretic
// contact, the tangential and rolling springs. Null when there is none.
const Contact* contact_across_joint(const Model& m, const State& s, const PendingTouch& p) {
  ColliderId segment = 0, other = 0;
  if (!segment_and_other(m, p.a, p.b, segment, other)) return nullptr;
  const ContactScratch& scratch = s.workspace.contacts;
  for (const Contact& old : s.contacts.active) {
    ColliderId old_segment = 0, old_other = 0;
    if (!segment_and_other(m, old.a, old.b, old_segment, old_other) || old_other != other) continue;
    if (old_segment == segment || !same_piece(m, s, old_segment, segment)) continue;
    bool continues = false;
    for (const PendingTouch& q : scratch.pending) continues = continues || (q.key == old.key && q.law >= 0);
    bool taken = false;
    for (const std::uint64_t k : scratch.inherited) taken = taken || k == old.key;
    if (continues || taken) continue;
    return &old;
  }
  return nullptr;
}

void narrow_phase(const Model& m, State& s, double dt_work) {
  ContactScratch& scratch = s.workspace.contacts;
  scratch.next.clear();
  scratch.pending.clear();
  scratch.inherited.clear();
  scratch.stored = 0.0;
  for (const std::uint64_t key : scratch.candidates) {
    const auto a = static_cast<ColliderId>(key >> 32), b = static_cast<ColliderId>(key & 0xffffffffu);
    if (is_kinematic_body(m, a) && is_kinematic_body(m, b)) continue;
    const Capsule ca = capsule_of(m, s, a), cb = capsule_of(m, s, b);
    const std::int32_t law = m.law_between(ca.material, cb.material);
    if (law < 0 || same_piece(m, s, a, b)) continue;
    Touch touch;
    if (!touch_capsules(ca, cb, touch)) continue;
    // Where two live segments of a chain meet, the joint belongs to the segment that starts there:
    // the one ending there leaves it (else both capsules would push at the same point).
    if (ends_at_live_joint(m, s, a, touch.t_a) || ends_at_live_joint(m, s, b, touch.t_b)) continue;
    scratch.pending.push_back({a, b, touch, law, key});
  }
  // A rock's sphere touches a piece of stem once: at its deepest segment. The piece's surface is
  // the union of its segments' capsules, so the overlap with it is the largest of theirs, not their
  // sum (a rock on a joint would otherwise be pushed by two springs, one of them new and charged
  // with the whole overlap). Cylinders (supports, noses) keep a contact per segment, as the
  // laboratory examples were validated with (docs/model.md, section 10).
  for (std::size_t i = 0; i < scratch.pending.size(); ++i) {
    PendingTouch& p = scratch.pending[i];
    ColliderId segment = 0, other = 0;
    if (p.law < 0 || !segment_and_other(m, p.a, p.b, segment, other) || !is_rock_sphere(m, other)) continue;
    for (std::size_t j = i + 1; j < scratch.pending.size(); ++j) {
      PendingTouch& q = scratch.pending[j];
      ColliderId q_segment = 0, q_other = 0;
      if (q.law < 0 || !segment_and_other(m, q.a, q.b, q_segment, q_other) || q_other != other ||
          !same_piece(m, s, segment, q_segment))
        continue;
      // The shallower one goes (a tie keeps the earlier one).
      if (q.touch.overlap > p.touch.overlap) {
        p.law = -1;
        break;
      }
      q.law = -1;
    }
  }
  // Resolved in the order of the candidates, once it is known which old contacts continue.
  const std::vector<Contact>& active = s.contacts.active;
  for (const PendingTouch& p : scratch.pending) {
    if (p.law < 0) continue;
    const auto it = std::lower_bound(active.begin(), active.end(), p.key,
                                     [](const Contact& x, std::uint64_t k) { return x.key < k; });
    const Contact* continued = nullptr;
    if (it == active.end() || it->key != p.key) {
      continued = contact_across_joint(m, s, p);
      if (continued != nullptr) scratch.inherited.push_back(continued->key);
    }
    resolve(m, s, p.a, p.b, p.touch, p.law, dt_work, 0, continued != nullptr ? &continued->memory : nullptr);
  }
}

void planes(const Model& m, State& s, double dt_work) {
  for (int p = 0; p < m.body_count(); ++p) {
    const BodyParams& plane = m.bodies[static_cast<std::size_t>(p)];
    if (plane.shape != BodyShape::Plane) continue;
    const Vec3& origin = s.body_position[static_cast<std::size_t>(p)];
    const ColliderId plane_collider = first_collider_of_body(m, p);
    auto against_plane = [&](ColliderId id, const Vec3& centre, double radius, std::int32_t material) {
      const std::int32_t law = m.law_between(material, plane.material);
      if (law < 0) return;
      const double overlap = radius - plane_distance(centre, origin, plane.axis);
      if (overlap <= 0.0) return;
      Touch touch;
      touch.overlap = overlap;
      touch.normal = plane.axis;
      touch.point = centre - plane.axis * (radius - 0.5 * overlap);
      touch.t_a = touch.t_b = 0.0;
      touch.r_eff = radius;
      resolve(m, s, id, plane_collider, touch, law, dt_work);
    };
    for_each_ground_sphere(m, s, against_plane);
  }
}

namespace {

// Terrain contacts: a key of its own kind, (collider << 32) | kTerrainKeyBit | triangle, so that the
// contacts of one collider with the terrain are one range of the sorted set.
constexpr std::uint32_t kTerrainKeyBit = 0x80000000u;
std::uint64_t terrain_key(ColliderId collider, std::int32_t triangle) {
  return (static_cast<std::uint64_t>(collider) << 32) | kTerrainKeyBit |
         static_cast<std::uint32_t>(triangle);
}

// Face contacts of one collider whose normals are closer than this are one patch of the terrain:
// one contact, the deepest (a rock on a finely gridded slope is then pushed by one spring, not one
// per triangle it covers).
const double kPatchCosine = std::cos(15.0 * std::numbers::pi / 180.0);
// At most this many patches per collider (a sphere in the bottom of a gully touches two or three).
constexpr int kMaxPatches = 8;

struct TerrainTouch {
  Touch touch;
  std::int32_t triangle;
};

// The contacts of a sphere (centre, radius) with the terrain: one per patch of face contacts
// (the sphere's centre projects inside the triangle along its normal, at a height in (-r, r)
// above it); without any face contact, the deepest edge or vertex contact (a convex ridge or a
// peak), so that a sphere rolling over a flat or smooth grid feels no bumps at the triangles'
// edges. Returns how many were written to `out`, deepest first.
int terrain_touches(const HeightGrid& grid, const Vec3& centre, double radius,
                    std::array<TerrainTouch, kMaxPatches>& out) {
  const Vec3 reach = Vec3::Constant(radius);
  const CellRange cells = cells_under(grid, centre - reach, centre + reach);
  if (cells.empty()) return 0;
  // Every point of a triangle is at or below its highest corner, so a sphere whose lowest point
  // is above every corner of the cells under it touches none of their triangles: the stumps'
  // nodes and a log's nodes between its supports stop here. The 1 um margin stays far above the
  // round-off of the tests below, so that what they find is unchanged to the last bit.
  double top = -std::numeric_limits<double>::infinity();  // holes (NaN) are left out
  for (int j = cells.j_lo; j <= cells.j_hi + 1; ++j)
    for (int i = cells.i_lo; i <= cells.i_hi + 1; ++i) top = std::max(top, grid.height_of(i, j));
  constexpr double kClearMargin = 1e-6;  // [m]
  if (centre.z() - radius > top + kClearMargin) return 0;
  int count = 0;
  TerrainTouch edge{};
  bool has_edge = false;
  for (int j = cells.j_lo; j <= cells.j_hi; ++j)
    for (int i = cells.i_lo; i <= cells.i_hi; ++i)
      for (int half = 0; half < 2; ++half) {
        const std::int32_t triangle = 2 * (j * grid.cell_columns() + i) + half;
        Vec3 a, b, c;
        if (!triangle_corners(grid, triangle, a, b, c)) continue;
        const Vec3 up = (b - a).cross(c - a).normalized();
        const double height = (centre - a).dot(up);
        if (height >= radius || height <= -radius) continue;
        const TrianglePoint closest = closest_on_triangle(centre, a, b, c);
        TerrainTouch t;
        t.triangle = triangle;
        t.touch.t_a = t.touch.t_b = 0.0;
        t.touch.r_eff = radius;
        if (closest.feature == TriangleFeature::Face) {
          t.touch.overlap = radius - height;
          t.touch.normal = up;
        } else {
          if (height <= 0.0) continue;
          const Vec3 d = centre - closest.point;
          const double distance = d.norm();
          if (distance >= radius || distance <= 0.0) continue;
          t.touch.overlap = radius - distance;
          t.touch.normal = d / distance;
          t.touch.point = centre - t.touch.normal * (radius - 0.5 * t.touch.overlap);
          if (!has_edge || t.touch.overlap > edge.touch.overlap) edge = t;
          has_edge = true;
          continue;
        }
        t.touch.point = centre - t.touch.normal * (radius - 0.5 * t.touch.overlap);
        // Into the patches: a deeper contact takes the place of its patch's (cells are visited in
        // a fixed order, so ties keep the first triangle).
        int patch = 0;
        while (patch < count && out[static_cast<std::size_t>(patch)].touch.normal.dot(t.touch.normal) < kPatchCosine)
          ++patch;
        if (patch < count) {
          if (t.touch.overlap > out[static_cast<std::size_t>(patch)].touch.overlap)
            out[static_cast<std::size_t>(patch)] = t;
        } else if (count < kMaxPatches) {
          out[static_cast<std::size_t>(count++)] = t;
        }
      }
  if (count == 0 && has_edge) out[static_cast<std::size_t>(count++)] = edge;
  // Deepest first (an insertion sort: at most kMaxPatches).
  for (int k = 1; k < count; ++k)
    for (int j = k; j > 0; --j) {
      TerrainTouch& x = out[static_cast<std::size_t>(j - 1)];
      TerrainTouch& y = out[static_cast<std::size_t>(j)];
      const bool before = y.touch.overlap != x.touch.overlap ? y.touch.overlap > x.touch.overlap
                                                             : y.triangle < x.triangle;
      if (!before) break;
      std::swap(x, y);
    }
  return count;
}

}  // namespace

void terrain(const Model& m, State& s, double dt_work) {
  ContactScratch& scratch = s.workspace.contacts;
  for (int p = 0; p < m.body_count(); ++p) {
    const BodyParams& ground = m.bodies[static_cast<std::size_t>(p)];
    if (ground.shape != BodyShape::Terrain) continue;
    const HeightGrid& grid = m.terrains[static_cast<std::size_t>(ground.terrain)];
    const ColliderId ground_collider = first_collider_of_body(m, p);
    auto against_terrain = [&](ColliderId id, const Vec3& centre, double radius, std::int32_t material) {
      const std::int32_t law = m.law_between(material, ground.material);
      if (law < 0) return;
      std::array<TerrainTouch, kMaxPatches> touches;
      const int count = terrain_touches(grid, centre, radius, touches);
      if (count == 0) return;
      // A contact that moves onto the next triangle of its patch keeps its memory (its tangential
      // and rolling springs): a new key takes over the nearest old contact of this collider that
      // did not continue itself.
      const std::vector<Contact>& active = s.contacts.active;
      const auto first = std::lower_bound(active.begin(), active.end(), terrain_key(id, 0),
                                          [](const Contact& x, std::uint64_t k) { return x.key < k; });
      auto last = first;
      while (last != active.end() && (last->key >> 32) == id) ++last;
      std::array<bool, kMaxPatches> taken{};
      for (int k = 0; k < count; ++k) {
        const std::uint64_t key = terrain_key(id, touches[static_cast<std::size_t>(k)].triangle);
        for (auto it = first; it != last; ++it)
          if (it->key == key && it - first < kMaxPatches) taken[static_cast<std::size_t>(it - first)] = true;
      }
      for (int k = 0; k < count; ++k) {
        const TerrainTouch& t = touches[static_cast<std::size_t>(k)];
        const std::uint64_t key = terrain_key(id, t.triangle);
        const Contact* inherit = nullptr;
        bool continues = false;
        for (auto it = first; it != last; ++it) continues = continues || it->key == key;
        if (!continues) {
          double best = kPatchCosine;
          for (auto it = first; it != last && it - first < kMaxPatches; ++it) {
            const auto slot = static_cast<std::size_t>(it - first);
            if (taken[slot] || it->normal.dot(t.touch.normal) < best) continue;
            best = it->normal.dot(t.touch.normal);
            inherit = &*it;
          }
          if (inherit != nullptr) {
            taken[static_cast<std::size_t>(inherit - &*first)] = true;
            scratch.inherited.push_back(inherit->key);
          }
        }
        resolve(m, s, id, ground_collider, t.touch, law, dt_work, key,
                inherit != nullptr ? &inherit->memory : nullptr);
      }
    };
    for_each_ground_sphere(m, s, against_terrain);
  }
}

namespace {

// An ended contact of a rock: the last half of its trapezoidal work on the rock (its force of the
// step before, on the rock's velocity now at its point), into State::stem_impacts.
void account_ended_rock_contact(const Model& m, State& s, const Contact& old, double dt_work) {
  StemImpacts& impacts = s.stem_impacts;
  const ColliderRef ra = collider_ref(m, old.a), rb = collider_ref(m, old.b);
  for (const bool rock_is_a : {true, false}) {
    const int rock = rock_of(m, rock_is_a ? ra : rb);
    if (rock < 0) continue;
    const auto k = static_cast<std::size_t>(rock);
    const Vec3 v = s.body_velocity[k] + s.body_angular_velocity[k].cross(old.point - s.body_position[k]);
    const double work_on_rock = (rock_is_a ? 1.0 : -1.0) * 0.5 * dt_work * old.force.dot(v);
    const int stem = stem_of(m, rock_is_a ? rb : ra);
    if (stem < 0)
      impacts.rock_work_other -= work_on_rock;
    else
      impacts.stems[static_cast<std::size_t>(stem)].rock_work -= work_on_rock;
  }
}

}  // namespace

void release(const Model& m, State& s, double dt_work) {
  ContactSet& cs = s.contacts;
  ContactScratch& scratch = s.workspace.contacts;
  EnergyLedger& e = s.energy;
  std::sort(scratch.next.begin(), scratch.next.end(),
            [](const Contact& x, const Contact& y) { return x.key < y.key; });
  std::sort(scratch.inherited.begin(), scratch.inherited.end());
  if (dt_work > 0.0) {
    const bool track = s.stem_impacts.enabled();
    std::size_t j = 0;
    for (const Contact& old : cs.active) {
      while (j < scratch.next.size() && scratch.next[j].key < old.key) ++j;
      if (j >= scratch.next.size() || scratch.next[j].key != old.key) {
        // Its half step of work ends with it, whoever takes over its springs.
        if (track) account_ended_rock_contact(m, s, old, dt_work);
        // An ended terrain contact whose springs a new one took over gives up nothing.
        if (std::binary_search(scratch.inherited.begin(), scratch.inherited.end(), old.key)) continue;
        e.friction += old.stored;
        if (track)
          account_contact_dissipation(s.stem_impacts, stem_of(m, collider_ref(m, old.a)),
                                      stem_of(m, collider_ref(m, old.b)), 0.0, 0.0, old.stored);
      }
    }
  }
  scratch.inherited.clear();
  std::swap(cs.active, scratch.next);
  e.contact_elastic = scratch.stored;
}

}  // namespace stemdem
