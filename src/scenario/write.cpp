#include "scenario/write.hpp"

#include <sstream>
#include <toml++/toml.h>  // toml++ 3.3 ships toml.h

namespace stemdem {

namespace {

toml::array vec3(const Vec3& v) { return toml::array{v.x(), v.y(), v.z()}; }

toml::array numbers(const std::vector<double>& values) {
  toml::array a;
  for (const double v : values) a.push_back(v);
  return a;
}

toml::table history(const HistorySpec& h) {
  return toml::table{{"times", numbers(h.times)}, {"values", numbers(h.values)}};
}

toml::array dofs(const std::vector<Dof>& list) {
  toml::array a;
  for (const Dof d : list) a.push_back(kDofNames[static_cast<int>(d)]);
  return a;
}

void put_selector(toml::table& t, const NodeSelectorSpec& s) {
  t.insert("stem", s.stem);
  if (s.node) t.insert("node", static_cast<std::int64_t>(*s.node));
  if (s.at) t.insert("at", *s.at);
}

template <typename T>
void put_optional(toml::table& t, std::string_view key, const std::optional<T>& v) {
  if (v) t.insert(key, *v);
}

toml::table material(const MaterialSpec& m) {
  toml::table t{{"youngs_modulus", m.youngs_modulus},
                {"density", m.density},
                {"modulus_of_rupture", m.modulus_of_rupture},
                {"alpha_nl", m.alpha_nl},
                {"alpha_unld", m.alpha_unld},
                {"shear_factor", m.shear_factor}};
  put_optional(t, "shear_modulus", m.shear_modulus);
  put_optional(t, "elastic_limit", m.elastic_limit);
  put_optional(t, "elastic_limit_ratio", m.elastic_limit_ratio);
  t.insert("damping", toml::table{{"normal", m.damping.normal},
                                  {"shear", m.damping.shear},
                                  {"twist", m.damping.twist},
                                  {"bending", m.damping.bending}});
  return t;
}

toml::table stem(const StemSpec& s) {
  toml::table t{{"name", s.name}, {"material", s.material}, {"start", vec3(s.start)}};
  if (s.end) t.insert("end", vec3(*s.end));
  if (s.direction) t.insert("direction", vec3(*s.direction));
  put_optional(t, "length", s.length);
  put_optional(t, "diameter", s.diameter);
  put_optional(t, "base_diameter", s.base_diameter);
  put_optional(t, "top_diameter", s.top_diameter);
  if (s.segments) t.insert("segments", static_cast<std::int64_t>(*s.segments));
  put_optional(t, "segment_length", s.segment_length);
  return t;
}

const char* shape_name(BodyShapeSpec s) {
  switch (s) {
    case BodyShapeSpec::Sphere:
      return "sphere";
    case BodyShapeSpec::Plane:
      return "plane";
    case BodyShapeSpec::Cylinder:
      return "cylinder";
  }
  return "sphere";
}

const char* motion_name(BodyMotionSpec m) {
  switch (m) {
    case BodyMotionSpec::Free:
      return "free";
    case BodyMotionSpec::Fixed:
      return "fixed";
    case BodyMotionSpec::Prescribed:
      return "prescribed";
  }
  return "fixed";
}

toml::table body(const BodySpec& b) {
  toml::table t{{"name", b.name},
                {"shape", shape_name(b.shape)},
                {"material", b.material},
                {"position", vec3(b.position)},
                {"motion", motion_name(b.motion)}};
  put_optional(t, "radius", b.radius);
  if (b.normal) t.insert("normal", vec3(*b.normal));
  if (b.axis && b.shape == BodyShapeSpec::Cylinder) t.insert("axis", vec3(*b.axis));
  put_optional(t, "length", b.length);
  if (b.motion == BodyMotionSpec::Free) {
    put_optional(t, "mass", b.mass);
    put_optional(t, "density", b.density);
    t.insert("velocity", vec3(b.velocity));
    if (b.shape == BodyShapeSpec::Sphere) t.insert("angular_velocity", vec3(b.angular_velocity));
    put_optional(t, "drop_height", b.drop_height);
    if (!b.fixed.empty()) t.insert("fixed", dofs(b.fixed));
  }
  if (b.velocity_x) t.insert("velocity_x", history(*b.velocity_x));
  if (b.velocity_y) t.insert("velocity_y", history(*b.velocity_y));
  if (b.velocity_z) t.insert("velocity_z", history(*b.velocity_z));
  return t;
}

const char* law_name(NormalLawSpec l) {
  switch (l) {
    case NormalLawSpec::Linear:
      return "linear";
    case NormalLawSpec::Hertz:
      return "hertz";
    case NormalLawSpec::Hysteretic:
      return "hysteretic";
  }
  return "linear";
}

toml::table contact_law(const ContactLawSpec& c) {
  toml::table t{{"materials", toml::array{c.material_a, c.material_b}},
                {"law", law_name(c.law)},
                {"friction", c.friction},
                {"tangential_ratio", c.tangential_ratio}};
  put_optional(t, "stiffness", c.stiffness);
  put_optional(t, "unloading_stiffness", c.unloading_stiffness);
  put_optional(t, "effective_modulus", c.effective_modulus);
  if (c.law != NormalLawSpec::Hysteretic) t.insert("restitution", c.restitution);
  return t;
}

template <typename T, typename Make>
void put_entries(toml::table& root, std::string_view key, const std::vector<T>& list, Make&& make) {
  if (list.empty()) return;
  toml::array a;
  for (const T& item : list) a.push_back(make(item));
  root.insert(key, std::move(a));
}

}  // namespace

std::string scenario_to_toml(const ScenarioSpec& spec, const std::string& header) {
  toml::table root;
  toml::table scenario;
  if (!spec.name.empty()) scenario.insert("name", spec.name);
  if (!spec.description.empty()) scenario.insert("description", spec.description);
  if (!scenario.empty()) root.insert("scenario", std::move(scenario));

  const SimulationSpec& s = spec.simulation;
  toml::table simulation{{"duration", s.duration},
                         {"time_step_safety", s.time_step_safety},
                         {"gravity", vec3(s.gravity)},
                         {"local_damping", s.local_damping}};
  if (s.time_step)
    simulation.insert("time_step", *s.time_step);
  else
    simulation.insert("time_step", "auto");
  put_optional(simulation, "stop_after_failure", s.stop_after_failure);
  root.insert("simulation", std::move(simulation));

  toml::table materials;
  for (const MaterialSpec& m : spec.materials) materials.insert(m.name, material(m));
  root.insert("materials", std::move(materials));

  put_entries(root, "stems", spec.stems, stem);
  put_entries(root, "supports", spec.supports, [](const SupportSpec& x) {
    toml::table t;
    put_selector(t, x.node);
    t.insert("fixed", dofs(x.fixed));
    return t;
  });
  put_entries(root, "motions", spec.motions, [](const MotionSpec& x) {
    toml::table t;
    put_selector(t, x.node);
    t.insert("dof", kDofNames[static_cast<int>(x.dof)]);
    if (x.displacement) t.insert("displacement", history(*x.displacement));
    if (x.velocity) t.insert("velocity", history(*x.velocity));
    return t;
  });
  put_entries(root, "loads", spec.loads, [](const LoadSpec& x) {
    toml::table t;
    put_selector(t, x.node);
    t.insert("force", vec3(x.force));
    t.insert("moment", vec3(x.moment));
    if (x.ramp) t.insert("ramp", history(*x.ramp));
    return t;
  });
  put_entries(root, "initial_velocities", spec.initial_velocities,
              [](const InitialVelocitySpec& x) {
                toml::table t;
                if (x.node)
                  put_selector(t, *x.node);
                else
                  t.insert("stem", x.stem);
                t.insert("velocity", vec3(x.velocity));
                t.insert("angular_velocity", vec3(x.angular_velocity));
                return t;
              });
  put_entries(root, "bodies", spec.bodies, body);
  put_entries(root, "contact_laws", spec.contact_laws, contact_law);

  const OutputSpec& o = spec.output;
  toml::table output;
  put_optional(output, "history_interval", o.history_interval);
  put_optional(output, "checkpoint_interval", o.checkpoint_interval);
  put_optional(output, "vtk_interval", o.vtk_interval);
  if (o.vtk_interval) output.insert("vtk_format", o.vtk_format == VtkFormat::Binary ? "binary" : "ascii");
  if (o.probe) {
    toml::table probe;
    if (o.probe->body)
      probe.insert("body", *o.probe->body);
    else
      put_selector(probe, o.probe->node);
    probe.insert("direction", vec3(o.probe->direction));
    output.insert("probe", std::move(probe));
  }
  if (!output.empty()) root.insert("output", std::move(output));

  std::ostringstream out;
  if (!header.empty()) {
    std::istringstream lines(header);
    for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
    out << "\n";
  }
  out << toml::toml_formatter(root, toml::format_flags::none) << "\n";
  return out.str();
}

}  // namespace stemdem
