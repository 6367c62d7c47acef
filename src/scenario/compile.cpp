#include "scenario/compile.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "physics/contact.hpp"
#include "physics/step.hpp"
#include "scenario/esri_grid.hpp"
#include "scenario/keys.hpp"
#include "scenario/layout.hpp"
#include "scenario/rules.hpp"
#include "scenario/sanity.hpp"
#include "scenario/toml_reader.hpp"

// compile() first checks the rules that the spec alone decides (check_scenario_rules, rules.hpp);
// the ones here need the model as it is being built: node selectors (the stem by name, the node
// against the stem's node count), a degree of freedom driven twice, the segment count that
// segment_length gives, the time step against the stability limit. The ranges of single keys are
// the parser's (spec.hpp lists them); a spec built in code must keep to them. The checks of
// scenario/sanity.hpp come in too: the memory estimate before the model is allocated (and again
// with the history's rows once the step is known), bodies deep in a stem or the ground, and the
// warnings (CompiledScenario::warnings).

namespace stemdem {

namespace {

using rules::fail;
using rules::where_of;

using toml_reader::quote;

StemMaterial resolve_material(const MaterialSpec& s) {
  StemMaterial m;
  m.youngs_modulus = s.youngs_modulus;
  m.shear_modulus = s.shear_modulus.value_or(s.youngs_modulus / 16.0);
  m.density = s.density;
  m.modulus_of_rupture = s.modulus_of_rupture;
  m.elastic_limit = s.elastic_limit ? *s.elastic_limit
                                    : s.elastic_limit_ratio.value_or(0.0) * s.modulus_of_rupture;
  m.alpha_nl = s.alpha_nl;
  m.alpha_unld = s.alpha_unld;
  m.shear_factor = s.shear_factor;
  m.damping_normal = s.damping.normal;
  m.damping_shear = s.damping.shear;
  m.damping_twist = s.damping.twist;
  m.damping_bending = s.damping.bending;
  return m;
}

StemGeometry resolve_geometry(const StemSpec& s, std::size_t index) {
  StemGeometry g;
  g.start = s.start;
  g.end = stem_end(s);
  if (s.diameter) {
    g.base_radius = g.top_radius = 0.5 * *s.diameter;
  } else {
    g.base_radius = 0.5 * *s.base_diameter;
    g.top_radius = 0.5 * *s.top_diameter;
  }
  if (s.segments) {
    g.segments = *s.segments;
    return g;
  }
  // segment_length: the nearest whole number of segments, at least 1, and at most the bound of
  // `segments`.
  const double length = (g.end - g.start).norm();
  const double count = segments_of_length(s);
  if (!(count <= keys::kSegmentCount.hi)) {
    fail(where_of(s.where, s.key_where, "segment_length"), fmt::format("stems[{}]", index),
         "segment_length",
         fmt::format("got {} m for a {} m stem: {} segments, expected at most {}",
                     *s.segment_length, length, count, format_number(keys::kSegmentCount.hi)));
  }
  g.segments = std::max(1, static_cast<int>(count));
  return g;
}

// The stem of that name; the message names path.key when there is none.
const StemInfo& stem_named(const Model& m, const std::string& name, const SourceLocation& where,
                           const std::string& path, std::string_view key) {
  for (const StemInfo& s : m.stems)
    if (s.name == name) return s;
  std::vector<std::string> names;
  for (const StemInfo& s : m.stems) names.push_back(s.name);
  rules::fail_unknown(where, path, key, "stem", name, names);
}

const MaterialSpec& material_named(const ScenarioSpec& spec, const std::string& name) {
  for (const MaterialSpec& m : spec.materials)
    if (m.name == name) return m;
  throw std::logic_error("check_scenario_rules() let an unknown material through");
}

ConstrainedNode& constrained_node(Model& m, NodeIndex node) {
  for (ConstrainedNode& c : m.constrained_nodes)
    if (c.node == node) return c;
  ConstrainedNode c;
  c.node = node;
  m.constrained_nodes.push_back(c);
  return m.constrained_nodes.back();
}

PiecewiseLinear to_function(const HistorySpec& h) { return PiecewiseLinear(h.times, h.values); }

// Contact materials: stems' material names first, then bodies' labels, each once.
std::int32_t contact_material(Model& m, const std::string& name) {
  for (std::size_t k = 0; k < m.contact_materials.size(); ++k)
    if (m.contact_materials[k] == name) return static_cast<std::int32_t>(k);
  m.contact_materials.push_back(name);
  return static_cast<std::int32_t>(m.contact_materials.size() - 1);
}

ContactLaw resolve_law(const ContactLawSpec& s) {
  ContactLaw law;
  law.restitution = s.restitution;
  law.friction = s.friction;
  law.tangential_ratio = s.tangential_ratio;
  law.rolling_resistance = s.rolling_resistance.value_or(0.0);
  law.rolling_damping = s.rolling_damping.value_or(0.0);
  switch (s.law) {
    case NormalLawSpec::Linear:
      law.normal = NormalLaw::Linear;
      law.stiffness = *s.stiffness;
      break;
    case NormalLawSpec::Hertz:
      law.normal = NormalLaw::Hertz;
      law.effective_modulus = *s.effective_modulus;
      break;
    case NormalLawSpec::Hysteretic:
      law.normal = NormalLaw::Hysteretic;
      law.stiffness = *s.stiffness;
      law.unloading_stiffness = *s.unloading_stiffness;
      law.restitution = std::sqrt(law.stiffness / law.unloading_stiffness);
      break;
  }
  return law;
}

void add_velocity_histories(Model& m, const BodySpec& s, BodyParams& b) {
  const std::optional<HistorySpec>* histories[3] = {&s.velocity_x, &s.velocity_y, &s.velocity_z};
  for (int d = 0; d < 3; ++d)
    if (*histories[d]) {
      b.velocity_history[d] = static_cast<std::int32_t>(m.body_velocity_histories.size());
      m.body_velocity_histories.push_back(to_function(**histories[d]));
    }
}

// A clump: its spheres (given, or of its preset), turned by the user's rotation; a free one is
// placed at its centre of mass with its principal axes as body frame (physics/clump.hpp).
void add_clump(Model& m, const BodySpec& s, BodyParams& b) {
  std::vector<ClumpSphere> spheres = s.preset ? clump_preset(*s.preset, *s.semi_axes) : s.spheres;
  const Quat user = s.rotation_axis
                        ? Quat(Eigen::AngleAxisd(s.rotation_angle * std::numbers::pi / 180.0,
                                                 s.rotation_axis->normalized()))
                        : Quat::Identity();
  Vec3 position = s.position;
  Quat orientation = user;
  if (b.free) {
    const ClumpMassProperties props = clump_mass_properties(spheres, s.density ? *s.density : 1.0);
    b.mass = s.mass ? *s.mass : props.mass;
    const double scale = b.mass / props.mass;  // a given mass rescales the density
    b.inertia = scale * props.principal_moments;
    for (ClumpSphere& sphere : spheres)
      sphere.centre = props.principal_axes.transpose() * (sphere.centre - props.centre);
    position = s.position + user * props.centre;
    orientation = (user * Quat(props.principal_axes)).normalized();
    for (Dof d : s.fixed) b.fixed_mask |= static_cast<std::uint8_t>(1u << static_cast<int>(d));
  }
  b.radius = 0.0;
  for (const ClumpSphere& sphere : spheres) b.radius = std::max(b.radius, sphere.centre.norm() + sphere.radius);
  add_velocity_histories(m, s, b);
  append_body(m, b, position, orientation, spheres);
}

void add_bodies_and_laws(const ScenarioSpec& spec, Model& m) {
  for (std::size_t k = 0; k < spec.stems.size(); ++k)
    m.stem_contact_material.push_back(contact_material(m, spec.stems[k].material));
  for (std::size_t k = 0; k < spec.bodies.size(); ++k) {
    const BodySpec& s = spec.bodies[k];
    BodyParams b;
    b.name = s.name;
    b.material = contact_material(m, s.material);
    switch (s.shape) {
      case BodyShapeSpec::Sphere: b.shape = BodyShape::Sphere; break;
      case BodyShapeSpec::Plane: b.shape = BodyShape::Plane; break;
      case BodyShapeSpec::Cylinder: b.shape = BodyShape::Cylinder; break;
      case BodyShapeSpec::Clump: b.shape = BodyShape::Clump; break;
      case BodyShapeSpec::Terrain: b.shape = BodyShape::Terrain; break;
    }
    b.free = s.motion == BodyMotionSpec::Free;
    if (b.shape == BodyShape::Clump) {
      add_clump(m, s, b);
      continue;
    }
    if (b.shape == BodyShape::Terrain) {
      b.terrain = static_cast<std::int32_t>(m.terrains.size());
      m.terrains.push_back(read_terrain_grid(s, k));
      append_body(m, b, s.position, Quat::Identity());
      continue;
    }
    if (b.shape != BodyShape::Plane) b.radius = *s.radius;
    if (b.shape == BodyShape::Plane) b.axis = s.normal->normalized();
    if (b.shape == BodyShape::Cylinder) {
      b.axis = s.axis->normalized();
      b.length = *s.length;
    }
    if (b.free) {
      const double volume = b.shape == BodyShape::Sphere
                                ? 4.0 / 3.0 * std::numbers::pi * std::pow(b.radius, 3)
                                : std::numbers::pi * b.radius * b.radius * b.length;
      b.mass = s.mass ? *s.mass : *s.density * volume;
      // A sphere turns (2/5 m R^2); a free cylinder only translates (a guided drop weight).
      if (b.shape == BodyShape::Sphere) b.inertia = Vec3::Constant(0.4 * b.mass * b.radius * b.radius);
      for (Dof d : s.fixed) b.fixed_mask |= static_cast<std::uint8_t>(1u << static_cast<int>(d));
      if (b.shape == BodyShape::Cylinder) b.fixed_mask |= 0b111000;
    }
    add_velocity_histories(m, s, b);
    append_body(m, b, s.position, Quat::Identity());
  }
  const std::size_t count = m.contact_materials.size();
  m.contact_law_of_pair.assign(count * count, -1);
  for (std::size_t k = 0; k < spec.contact_laws.size(); ++k) {
    const ContactLawSpec& s = spec.contact_laws[k];
    const std::int32_t a = contact_material(m, s.material_a), b = contact_material(m, s.material_b);
    if (m.contact_materials.size() != count) {
      // A law between materials nothing uses: no contact can use it.
      m.contact_materials.resize(count);
      continue;
    }
    const auto index = static_cast<std::int32_t>(m.contact_laws.size());
    m.contact_laws.push_back(resolve_law(s));
    m.contact_law_of_pair[static_cast<std::size_t>(a) * count + static_cast<std::size_t>(b)] = index;
    m.contact_law_of_pair[static_cast<std::size_t>(b) * count + static_cast<std::size_t>(a)] = index;
  }
}

// Nothing may start below the terrain or over a hole of its grid: every free body's spheres and
// every stem node inside the grid's extent has its centre above the surface there.
void check_terrain_placement(const ScenarioSpec& spec, const Model& m) {
  for (std::size_t t = 0; t < m.bodies.size(); ++t) {
    if (m.bodies[t].shape != BodyShape::Terrain) continue;
    const HeightGrid& grid = m.terrains[static_cast<std::size_t>(m.bodies[t].terrain)];
    const BodySpec& ground = spec.bodies[t];
    auto check = [&](const Vec3& centre, double radius, const SourceLocation& where,
                     const std::string& path, const std::string& what, std::string_view key = "position") {
      if (centre.x() < grid.x0 || centre.x() > grid.x_max() || centre.y() < grid.y0 || centre.y() > grid.y_max())
        return;
      // Beyond the grid's edge there is no ground either, as over a hole; the message says which.
      if (centre.x() - radius < grid.x0 || centre.x() + radius > grid.x_max() ||
          centre.y() - radius < grid.y0 || centre.y() + radius > grid.y_max())
        fail(where, path, key,
             fmt::format("{} at ({}, {}) reaches beyond the edge of terrain {} (its grid {} "
                         "covers x in [{}, {}], y in [{}, {}] m): expected it over the grid, at "
                         "least its radius {} m from the edge",
                         what, format_number(centre.x()), format_number(centre.y()),
                         quote(ground.name), ground.grid, format_number(grid.x0),
                         format_number(grid.x_max()), format_number(grid.y0),
                         format_number(grid.y_max()), format_number(radius)));
      if (has_missing_data_near(grid, centre.x(), centre.y(), radius))
        fail(where, path, key,
             fmt::format("{} at ({}, {}) is over a cell of terrain {} without data (NODATA_value "
                         "in {}): expected it over cells with heights",
                         what, format_number(centre.x()), format_number(centre.y()),
                         quote(ground.name), ground.grid));
      const double ground_z = surface_height(grid, centre.x(), centre.y());
      if (centre.z() < ground_z)
        fail(where, path, key,
             fmt::format("{} has its centre at z = {} m, below terrain {} (z = {} m there): "
                         "expected it above the ground",
                         what, format_number(centre.z()), quote(ground.name), format_number(ground_z)));
    };
    for (std::size_t k = 0; k < m.bodies.size(); ++k) {
      const BodyParams& b = m.bodies[k];
      if (!b.free || (b.shape != BodyShape::Sphere && b.shape != BodyShape::Clump)) continue;
      const BodySpec& s = spec.bodies[k];
      const SourceLocation& where = where_of(s.where, s.key_where, "position");
      const std::string path = fmt::format("bodies[{}]", k);
      if (b.shape == BodyShape::Sphere) {
        check(m.body_initial_position[k], b.radius, where, path, fmt::format("body {}", quote(b.name)));
        continue;
      }
      for (std::int32_t p = 0; p < b.sphere_count; ++p) {
        const auto i = static_cast<std::size_t>(b.first_sphere + p);
        check(m.body_initial_position[k] + m.body_initial_orientation[k] * m.body_sphere_offset[i],
              m.body_sphere_radius[i], where, path, fmt::format("sphere {} of body {}", p, quote(b.name)));
      }
    }
    for (const StemInfo& stem : m.stems) {
      std::size_t k = 0;
      while (k < spec.stems.size() && spec.stems[k].name != stem.name) ++k;
      const StemSpec& s = spec.stems[k];
      for (int n = 0; n < stem.node_count; ++n) {
        const NodeIndex node = stem.first_node + n;
        check(m.node_initial_position[node], m.node_radius[node], where_of(s.where, s.key_where, "start"),
              fmt::format("stems[{}]", k), fmt::format("node {} of stem {}", n, quote(stem.name)), "start");
      }
    }
  }
}

// The key that chose a resolved selector's node (without the prefix): 'node' or 'at'.
std::string_view chosen_by(const NodeSelectorSpec& sel) { return sel.node ? "node" : "at"; }

std::string node_name(const Model& m, NodeIndex n) {
  const StemInfo& stem = m.stems[m.node_stem[n]];
  return fmt::format("node {} of stem {}", n - stem.first_node, quote(stem.name));
}

// Anchors hold their node themselves (until they let go): not on a node that supports or
// motions constrain, nor two on one node. A cable joins two different points.
void add_anchors_and_cables(const ScenarioSpec& spec, Model& m) {
  for (std::size_t k = 0; k < spec.anchors.size(); ++k) {
    const AnchorSpec& s = spec.anchors[k];
    const std::string key = fmt::format("anchors[{}]", k);
    const NodeIndex node = resolve_node(m, s.node, key);
    const std::string_view by = chosen_by(s.node);
    const SourceLocation& where = where_of(s.node.where, s.node.key_where, by);
    for (const ConstrainedNode& c : m.constrained_nodes)
      if (c.node == node)
        fail(where, key, by,
             fmt::format("{} is already held or driven by a [[supports]] or [[motions]] entry, "
                         "expected a node that nothing else holds: an anchor holds its node's "
                         "translations itself until it lets go",
                         node_name(m, node)));
    for (const AnchorParams& other : m.anchors)
      if (other.node == node)
        fail(where, key, by,
             fmt::format("{} already has an anchor, expected one anchor per node",
                         node_name(m, node)));
    AnchorParams a;
    a.node = node;
    a.law = {.stiffness = s.stiffness, .yield_moment = s.yield_moment,
             .plastic_stiffness = s.plastic_stiffness, .failure_rotation = s.failure_rotation};
    m.anchors.push_back(a);
  }
  for (std::size_t k = 0; k < spec.cables.size(); ++k) {
    const CableSpec& s = spec.cables[k];
    const std::string key = fmt::format("cables[{}]", k);
    CableParams c;
    c.node = resolve_node(m, s.node, key);
    Vec3 other = Vec3::Zero();
    std::string_view other_key = "anchor_point";
    const SourceLocation* other_where = s.key_where.find("anchor_point");
    if (s.to) {
      c.to_node = resolve_node(m, *s.to, key);
      other = m.node_initial_position[c.to_node];
      other_key = chosen_by(*s.to) == "node" ? "to_node" : "to_at";
      other_where = s.to->key_where.find(other_key);
      if (c.to_node == c.node)
        fail(other_where != nullptr ? *other_where : s.where, key, other_key,
             fmt::format("got {} at both ends, expected two different nodes",
                         node_name(m, c.node)));
    } else {
      c.anchor_point = *s.anchor_point;
      other = c.anchor_point;
    }
    c.stiffness = s.stiffness;
    c.breaking_force = s.breaking_force;
    c.bilateral = s.bilateral;
    const double distance = (other - m.node_initial_position[c.node]).norm();
    if (!s.rest_length && !(distance > 0.0))
      fail(other_where != nullptr ? *other_where : s.where, key, other_key,
           fmt::format("the cable's ends are both at {} m, expected ends apart (the rest length "
                       "is their initial distance) or a 'rest_length' > 0",
                       toml_reader::show_vec3(other)));
    c.rest_length = s.rest_length.value_or(distance);
    m.cables.push_back(c);
  }
}

// Most steps a run may plan: beyond 2^52 steps, t + dt no longer moves the time by dt in double
// precision (and a step count is no longer exact as a double).
constexpr double kMaxPlannedSteps = 4503599627370496.0;  // 2^52

// The number of steps of the run, refused when the run cannot be carried out as written: a time
// step of zero, subnormal or not finite (the automatic one, from absurd stiffnesses or masses),
// longer than the duration, or more steps than a double can count.
std::int64_t planned_step_count(const SimulationSpec& sim, double time_step, bool automatic,
                                double stability_limit) {
  const SourceLocation where = automatic ? sim.where : where_of(sim.where, sim.key_where, "time_step");
  if (!(time_step >= std::numeric_limits<double>::min()) || !std::isfinite(time_step))
    fail(where, "simulation", "time_step",
         fmt::format("the automatic time step came out as {:.6g} s (stability limit {:.6g} s): "
                     "the model's stiffnesses or masses are out of range (check youngs_modulus, "
                     "shear_modulus, density, contact stiffness and body masses)",
                     time_step, stability_limit));
  if (time_step > sim.duration)
    fail(where_of(sim.where, sim.key_where, "duration"), "simulation", "duration",
         fmt::format("got {:.6g} s, shorter than one time step ({:.6g} s, {}): the run would be a "
                     "single step past its end; give a duration of at least one step",
                     sim.duration, time_step, automatic ? "automatic" : "time_step"));
  const double steps = std::ceil(sim.duration / time_step - 1e-9);
  if (!(steps <= kMaxPlannedSteps))
    fail(where_of(sim.where, sim.key_where, "duration"), "simulation", "duration",
         fmt::format("{:.6g} s at a time step of {:.6g} s is {:.6g} steps, more than the {:.6g} a "
                     "run can count; shorten the duration or coarsen the model",
                     sim.duration, time_step, steps, kMaxPlannedSteps));
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(steps));
}

}  // namespace

namespace {

// A probe's body, node or nodes (`nodes`: indices of one stem, each once), and what acts on them.
Probe compile_probe(const Model& m, const ProbeSpec& p, const std::string& key) {
  Probe probe;
  probe.name = p.name;
  if (p.body) {
    for (std::size_t k = 0; k < m.bodies.size(); ++k)
      if (m.bodies[k].name == *p.body) probe.body = static_cast<int>(k);
  } else if (!p.nodes.empty()) {
    const StemInfo& stem =
        stem_named(m, p.node.stem, where_of(p.node.where, p.node.key_where, "stem"), key, "stem");
    const int count = stem.node_count;
    const SourceLocation& where = where_of(p.where, p.key_where, "nodes");
    for (const int given : p.nodes) {
      const int k = given < 0 ? count + given : given;
      if (k < 0 || k >= count)
        fail(where, key, "nodes",
             fmt::format("got node {}, expected integers in [{}, {}] (stem {} has {} nodes; "
                         "negative indices count from the end)",
                         given, -count, count - 1, quote(p.node.stem), count));
      const NodeIndex n = stem.first_node + k;
      if (std::find(probe.nodes.begin(), probe.nodes.end(), n) != probe.nodes.end())
        fail(where, key, "nodes",
             fmt::format("got node {} twice, expected each node once", given));
      probe.nodes.push_back(n);
    }
    probe.node = probe.nodes.front();
  } else {
    probe.node = resolve_node(m, p.node, key);
    probe.nodes = {probe.node};
  }
  probe.direction = p.direction.normalized();
  if (probe.body >= 0) return probe;
  for (std::size_t c = 0; c < m.constrained_nodes.size(); ++c)
    if (std::find(probe.nodes.begin(), probe.nodes.end(), m.constrained_nodes[c].node) != probe.nodes.end()) {
      probe.constrained.push_back(static_cast<int>(c));
      if (m.constrained_nodes[c].node == probe.node) probe.constrained_index = static_cast<int>(c);
    }
  for (std::size_t l = 0; l < m.loads.size(); ++l)
    if (std::find(probe.nodes.begin(), probe.nodes.end(), m.loads[l].node) != probe.nodes.end())
      probe.loads.push_back(static_cast<int>(l));
  return probe;
}

}  // namespace

NodeIndex resolve_node(const Model& model, const NodeSelectorSpec& sel, const std::string& key) {
  const KeyLocations& keys = sel.key_where;
  const std::string stem_key = sel.key_prefix + "stem", node_key = sel.key_prefix + "node",
                    at_key = sel.key_prefix + "at";
  const StemInfo& stem =
      stem_named(model, sel.stem, where_of(sel.where, keys, stem_key), key, stem_key);
  const std::string hint = fmt::format(
      "give '{}' (a node index) or '{}' (a fraction of the stem length in [0, 1])", node_key, at_key);
  if (sel.node && sel.at) {
    rules::fail_both(sel.where, key, {node_key, fmt::format("{}", *sel.node), keys.find(node_key)},
                     {at_key, format_number(*sel.at), keys.find(at_key)}, hint);
  }
  const int count = stem.node_count;
  if (sel.node) {
    const int k = *sel.node < 0 ? count + *sel.node : *sel.node;
    if (k < 0 || k >= count) {
      fail(where_of(sel.where, keys, node_key), key, node_key,
           fmt::format("got {}, expected an integer in [{}, {}] (stem {} has {} segments, so {} "
                       "nodes; negative indices count from the end; use '{}' for a position "
                       "along the stem)",
                       *sel.node, -count, count - 1, quote(sel.stem), count - 1, count, at_key));
    }
    return stem.first_node + k;
  }
  if (sel.at) {
    // The nearest node. The range of `at` is the parser's; this keeps a spec built in code from
    // selecting a node outside the stem.
    const long k = std::lround(*sel.at * (count - 1));
    if (!(k >= 0 && k < count)) {
      fail(where_of(sel.where, keys, at_key), key, at_key,
           fmt::format("got {}, expected a fraction of the stem length in [0, 1]",
                       format_number(*sel.at)));
    }
    return stem.first_node + static_cast<NodeIndex>(k);
  }
  fail(sel.where, key, node_key,
       fmt::format("missing required key '{}' or '{}': {}", node_key, at_key, hint));
}

namespace {

// What the static solver (run/equilibrium.hpp) can solve: stems with supports, motions and loads,
// and fixed or prescribed cylinders and spheres in contact; everything whose state depends on
// inertia or on a history of its own is refused (docs/model.md, "Static solver").
void check_static_scenario(const ScenarioSpec& spec) {
  const SimulationSpec& sim = spec.simulation;
  const SourceLocation& at = where_of(sim.where, sim.key_where, "solver");
  auto refuse = [&](const std::string& what) {
    fail(at, "simulation", "solver",
         fmt::format("got \"static\" with {}, expected a scenario without it: the static solver "
                     "finds equilibria of stems under supports, motions, loads and fixed or "
                     "prescribed cylinders and spheres (use solver = \"dynamic\")", what));
  };
  if (!spec.initial_velocities.empty()) refuse("[[initial_velocities]] (no inertia in a static run)");
  if (sim.settling_time) refuse("settling_time (settling is a dynamic run)");
  if (!spec.anchors.empty()) refuse("[[anchors]] (not handled by the static solver)");
  if (!spec.cables.empty()) refuse("[[cables]] (not handled by the static solver)");
  for (const BodySpec& b : spec.bodies) {
    if (b.motion == BodyMotionSpec::Free)
      refuse(fmt::format("the free body '{}' (a free rigid body has no equilibrium of its own)", b.name));
    if (b.shape != BodyShapeSpec::Cylinder && b.shape != BodyShapeSpec::Sphere)
      refuse(fmt::format("the {} body '{}' (static contacts: cylinders and spheres only)",
                         name_of(kBodyShapeNames, b.shape), b.name));
  }
}

}  // namespace

CompiledScenario compile(const ScenarioSpec& input, const CompileOptions& options) {
  if (!input.structures.empty()) {
    CompiledScenario out = compile(expand_structures(input), options);
    out.structure_count = input.structures.size();
    return out;
  }
  const ScenarioSpec& spec = input;
  check_scenario_rules(spec);
  // Before anything is allocated: the message points at the stem of most segments.
  ModelCounts counts = model_counts(spec);
  std::size_t largest = 0;
  for (std::size_t k = 0; k < spec.stems.size(); ++k)
    if (stem_segment_count(spec.stems[k]) > stem_segment_count(spec.stems[largest])) largest = k;
  const SourceLocation memory_where =
      spec.stems.empty() ? SourceLocation{spec.file, 0, 0}
                         : where_of(spec.stems[largest].where, spec.stems[largest].key_where,
                                    spec.stems[largest].segments ? "segments" : "segment_length");
  const std::string memory_path = spec.stems.empty() ? "" : fmt::format("stems[{}]", largest);
  const std::string_view memory_key =
      spec.stems.empty() ? "" : spec.stems[largest].segments ? "segments" : "segment_length";
  check_memory(counts, options.max_memory, memory_where, memory_path, memory_key);
  CompiledScenario out;
  out.spec = spec;
  Model& m = out.model;
  const SimulationSpec& sim = spec.simulation;
  m.gravity = sim.gravity;
  m.local_damping = sim.local_damping;

  for (std::size_t k = 0; k < spec.stems.size(); ++k) {
    const StemSpec& s = spec.stems[k];
    append_stem(m, s.name, resolve_geometry(s, k), resolve_material(material_named(spec, s.material)));
  }

  for (std::size_t k = 0; k < spec.supports.size(); ++k) {
    const SupportSpec& s = spec.supports[k];
    const std::string key = fmt::format("supports[{}]", k);
    ConstrainedNode& c = constrained_node(m, resolve_node(m, s.node, key));
    for (Dof d : s.fixed) c.mask |= static_cast<std::uint8_t>(1u << static_cast<int>(d));
  }
  for (std::size_t k = 0; k < spec.motions.size(); ++k) {
    const MotionSpec& s = spec.motions[k];
    const std::string key = fmt::format("motions[{}]", k);
    const NodeIndex node = resolve_node(m, s.node, key);
    ConstrainedNode& c = constrained_node(m, node);
    const int d = static_cast<int>(s.dof);
    if (c.mask & (1u << d))
      fail(where_of(s.where, s.key_where, "dof"), key, "dof",
           fmt::format("DOF '{}' of this node is already fixed or driven by another entry",
                       kDofNames[d]));
    PrescribedMotion pm;
    pm.node = node;
    pm.dof = s.dof;
    pm.from_velocity = !s.displacement;
    pm.history = to_function(s.displacement ? *s.displacement : *s.velocity);
    c.mask |= static_cast<std::uint8_t>(1u << d);
    c.motion[d] = static_cast<std::int32_t>(m.motions.size());
    m.motions.push_back(pm);
  }
  for (std::size_t k = 0; k < spec.loads.size(); ++k) {
    const LoadSpec& s = spec.loads[k];
    PointLoad load;
    load.node = resolve_node(m, s.node, fmt::format("loads[{}]", k));
    load.force = s.force;
    load.moment = s.moment;
    if (s.ramp) {
      load.ramped = true;
      load.ramp = to_function(*s.ramp);
    }
    m.loads.push_back(load);
  }

  add_anchors_and_cables(spec, m);
  add_bodies_and_laws(spec, m);
  check_terrain_placement(spec, m);
  check_body_placement(spec, m);
  out.warnings = geometry_warnings(spec, m);
  out.verdict = compile_verdict(spec, m);

  // Time step: automatic from the stability limit, or the user's, refused above the limit.
  out.stability = stability_limit(m);
  const double dt_limit = out.stability.critical_time_step;
  if (sim.time_step) {
    out.automatic_time_step = false;
    if (*sim.time_step >= dt_limit)
      fail(where_of(sim.where, sim.key_where, "time_step"), "simulation", "time_step",
           fmt::format("got {:.6g} s, above the stability limit {:.6g} s of this model (highest "
                       "frequency {:.6g} rad/s, {} mode at node {}); use a step below {:.6g} s, "
                       "or remove the key for the automatic step ({:.6g} s: time_step_safety {:.3g} "
                       "times the limit)",
                       *sim.time_step, dt_limit, out.stability.omega_max,
                       out.stability.governing_mode, out.stability.governing_node, dt_limit,
                       sim.time_step_safety * dt_limit, sim.time_step_safety));
    m.time_step = *sim.time_step;
  } else {
    m.time_step = sim.time_step_safety * dt_limit;
    out.contact_resolution_step = contact_resolution_time_step(m);
    if (out.contact_resolution_step < m.time_step) {
      m.time_step = out.contact_resolution_step;
      out.step_set_by_contacts = true;
    }
  }
  out.duration = sim.duration;
  // Nothing that moves or vibrates (fixed bodies alone): no limit, the run is one step.
  if (out.automatic_time_step && m.time_step == std::numeric_limits<double>::infinity())
    m.time_step = sim.duration;
  out.step_count = planned_step_count(sim, m.time_step, out.automatic_time_step, dt_limit);
  out.stop_after_failure = sim.stop_after_failure;
  out.solver = sim.solver;
  if (sim.solver == SolverKind::Static) check_static_scenario(spec);
  out.history_interval = spec.output.history_interval.value_or(sim.duration / 2000.0);
  out.bond_history = spec.output.bond_history;
  out.bond_history_interval = spec.output.bond_history_interval.value_or(0.0);
  // The history the run will keep: a row per interval, at most one per step.
  counts.history_rows =
      1 + std::min<std::int64_t>(out.step_count,
                                 static_cast<std::int64_t>(std::min(
                                     sim.duration / out.history_interval, kMaxPlannedSteps)));
  if (out.bond_history) {  // BondSamples: (1 + 2 bonds) values a row, thinned past its budget
    const double row = 1.0 + 2.0 * static_cast<double>(counts.bonds);
    counts.bond_samples = static_cast<std::int64_t>(
        std::min(static_cast<double>(counts.history_rows) * row, kBondSampleBudget + row));
  }
  counts.history_columns = kHistoryColumnsBase + kHistoryColumnsPerBody * counts.bodies +
                           kHistoryColumnsPerProbe * static_cast<std::int64_t>(spec.output.probes.size());
  check_memory(counts, options.max_memory, spec.output.where, "output", "history_interval");
  for (std::string& w : plan_warnings(spec, m, out.step_count)) out.warnings.push_back(std::move(w));

  State& st = out.initial_state;
  st = make_initial_state(m);
  for (std::size_t k = 0; k < spec.initial_velocities.size(); ++k) {
    const InitialVelocitySpec& s = spec.initial_velocities[k];
    const std::string key = fmt::format("initial_velocities[{}]", k);
    const StemInfo& stem =
        stem_named(m, s.stem, where_of(s.where, s.key_where, "stem"), key, "stem");
    NodeIndex first = stem.first_node, last = stem.first_node + stem.node_count - 1;
    if (s.node) first = last = resolve_node(m, *s.node, key);
    for (NodeIndex n = first; n <= last; ++n) {
      st.velocity[n] = s.velocity;
      st.angular_velocity[n] = s.angular_velocity;
    }
  }
  for (std::size_t k = 0; k < spec.bodies.size(); ++k) {
    const BodySpec& b = spec.bodies[k];
    if (!m.bodies[k].free) continue;
    Vec3 v = b.velocity;
    if (b.drop_height && m.gravity.norm() > 0.0)
      v += std::sqrt(2.0 * m.gravity.norm() * *b.drop_height) * m.gravity.normalized();
    st.body_velocity[k] = v;
    st.body_angular_velocity[k] = m.bodies[k].rotates() ? b.angular_velocity : Vec3::Zero();
  }
  initialize_dynamics(m, st);
  if (sim.settling_time && !spec.motions.empty())
    fail(where_of(sim.where, sim.key_where, "settling_time"), "simulation", "settling_time",
         fmt::format("got {} s with {} [[motions]] entr{}, expected no settling: a prescribed motion "
                     "runs from the initial state, which the settling would move",
                     format_number(*sim.settling_time), spec.motions.size(),
                     spec.motions.size() == 1 ? "y" : "ies"));
  if (sim.settling_time)
    out.settling = settle(m, st, *sim.settling_time, sim.settling_damping.value_or(kDefaultSettlingDamping));

  if (spec.output.probe) out.probe = compile_probe(m, *spec.output.probe, "output.probe");
  for (std::size_t k = 0; k < spec.output.probes.size(); ++k)
    out.extra_probes.push_back(
        compile_probe(m, spec.output.probes[k], fmt::format("output.probes[{}]", k)));
  return out;
}

}  // namespace stemdem
