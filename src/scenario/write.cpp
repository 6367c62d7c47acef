#include "scenario/write.hpp"

#include <sstream>
#include <toml++/toml.h>  // toml++ 3.3 ships toml.h
#include <type_traits>

#include "scenario/keys.hpp"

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
  t.insert(s.key_prefix + "stem", s.stem);
  if (s.node) t.insert(s.key_prefix + "node", static_cast<std::int64_t>(*s.node));
  if (s.at) t.insert(s.key_prefix + "at", *s.at);
}

// Every row of `rows` that applies to `spec` (keys.hpp): a plain member always, an optional one
// when set, `fixed` when required or not empty.
template <typename Spec, std::size_t N>
void put_keys(toml::table& t, const std::array<KeyRow<Spec>, N>& rows, const Spec& spec) {
  for (const KeyRow<Spec>& row : rows) {
    if (row.applies != nullptr && !row.applies(spec)) continue;
    std::visit(
        [&](auto member) {
          const auto& value = spec.*member;
          using Value = std::remove_cvref_t<decltype(value)>;
          if constexpr (std::is_same_v<Value, double>)
            t.insert(row.name, value);
          else if constexpr (std::is_same_v<Value, Vec3>)
            t.insert(row.name, vec3(value));
          else if constexpr (std::is_same_v<Value, std::vector<Dof>>) {
            if (row.required || !value.empty()) t.insert(row.name, dofs(value));
          } else if (value) {
            if constexpr (std::is_same_v<Value, std::optional<double>>)
              t.insert(row.name, *value);
            else if constexpr (std::is_same_v<Value, std::optional<Vec3>>)
              t.insert(row.name, vec3(*value));
            else if constexpr (std::is_same_v<Value, std::optional<int>>)
              t.insert(row.name, static_cast<std::int64_t>(*value));
            else
              t.insert(row.name, history(*value));
          }
        },
        row.member);
  }
}

template <typename Spec, std::size_t N>
toml::table keys_table(const std::array<KeyRow<Spec>, N>& rows, const Spec& spec) {
  toml::table t;
  put_keys(t, rows, spec);
  return t;
}

toml::table material(const MaterialSpec& m) {
  toml::table t = keys_table(kMaterialKeys, m);
  t.insert("damping", keys_table(kDampingKeys, m.damping));
  return t;
}

toml::table stem(const StemSpec& s) {
  toml::table t{{"name", s.name}, {"material", s.material}};
  put_keys(t, kStemKeys, s);
  return t;
}

toml::table body(const BodySpec& b) {
  toml::table t{{"name", b.name},
                {"shape", name_of(kBodyShapeNames, b.shape)},
                {"material", b.material},
                {"motion", name_of(kBodyMotionNames, b.motion)}};
  put_keys(t, kBodyKeys, b);
  if (!b.spheres.empty()) {
    toml::array spheres;
    for (const ClumpSphere& s : b.spheres)
      spheres.push_back(toml::array{s.centre.x(), s.centre.y(), s.centre.z(), s.radius});
    t.insert("spheres", spheres);
  }
  if (b.preset) t.insert("preset", name_of(kClumpPresetNames, *b.preset));
  if (!b.grid.empty()) t.insert("grid", b.grid);
  return t;
}

toml::table contact_law(const ContactLawSpec& c) {
  toml::table t{{"materials", toml::array{c.material_a, c.material_b}},
                {"law", name_of(kNormalLawNames, c.law)}};
  put_keys(t, kContactLawKeys, c);
  return t;
}

toml::table verdict(const VerdictSpec& v) {
  toml::table t = keys_table(kVerdictKeys, v);
  if (v.downhill_direction)
    t.insert("downhill_direction", toml::array{v.downhill_direction->x(), v.downhill_direction->y()});
  if (v.line_point) t.insert("line_point", toml::array{v.line_point->x(), v.line_point->y()});
  if (v.domain) t.insert("domain", toml::array{(*v.domain)[0], (*v.domain)[1], (*v.domain)[2], (*v.domain)[3]});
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
  toml::table simulation = keys_table(kSimulationKeys, s);
  if (s.time_step)
    simulation.insert("time_step", *s.time_step);
  else
    simulation.insert("time_step", "auto");
  if (s.solver != SolverKind::Dynamic) simulation.insert("solver", name_of(kSolverNames, s.solver));
  root.insert("simulation", std::move(simulation));

  // A scenario of rigid bodies alone has none, and an empty [materials] would not read back.
  toml::table materials;
  for (const MaterialSpec& m : spec.materials) materials.insert(m.name, material(m));
  if (!materials.empty()) root.insert("materials", std::move(materials));

  put_entries(root, "stems", spec.stems, stem);
  put_entries(root, "supports", spec.supports, [](const SupportSpec& x) {
    toml::table t;
    put_selector(t, x.node);
    put_keys(t, kSupportKeys, x);
    return t;
  });
  put_entries(root, "motions", spec.motions, [](const MotionSpec& x) {
    toml::table t;
    put_selector(t, x.node);
    t.insert("dof", kDofNames[static_cast<int>(x.dof)]);  // kDofNames is in Dof order
    if (x.displacement) t.insert("displacement", history(*x.displacement));
    if (x.velocity) t.insert("velocity", history(*x.velocity));
    return t;
  });
  put_entries(root, "loads", spec.loads, [](const LoadSpec& x) {
    toml::table t;
    put_selector(t, x.node);
    put_keys(t, kLoadKeys, x);
    return t;
  });
  put_entries(root, "initial_velocities", spec.initial_velocities,
              [](const InitialVelocitySpec& x) {
                toml::table t;
                if (x.node)
                  put_selector(t, *x.node);
                else
                  t.insert("stem", x.stem);
                put_keys(t, kInitialVelocityKeys, x);
                return t;
              });
  put_entries(root, "anchors", spec.anchors, [](const AnchorSpec& x) {
    toml::table t;
    put_selector(t, x.node);
    put_keys(t, kAnchorKeys, x);
    return t;
  });
  put_entries(root, "cables", spec.cables, [](const CableSpec& x) {
    toml::table t;
    put_selector(t, x.node);
    if (x.to) put_selector(t, *x.to);
    put_keys(t, kCableKeys, x);
    if (x.bilateral) t.insert("bilateral", true);
    return t;
  });
  put_entries(root, "bodies", spec.bodies, body);
  put_entries(root, "contact_laws", spec.contact_laws, contact_law);

  const OutputSpec& o = spec.output;
  toml::table output = keys_table(kOutputKeys, o);
  if (o.vtk_interval) output.insert("vtk_format", name_of(kVtkFormatNames, o.vtk_format));
  if (!o.bond_history) output.insert("bond_history", false);
  const auto probe = [](const ProbeSpec& p) {
    toml::table t;
    if (!p.name.empty()) t.insert("name", p.name);
    if (p.body) {
      t.insert("body", *p.body);
    } else if (!p.nodes.empty()) {
      t.insert("stem", p.node.stem);
      toml::array nodes;
      for (const int n : p.nodes) nodes.push_back(n);
      t.insert("nodes", std::move(nodes));
    } else {
      put_selector(t, p.node);
    }
    put_keys(t, kProbeKeys, p);
    return t;
  };
  if (o.probe) output.insert("probe", probe(*o.probe));
  put_entries(output, "probes", o.probes, probe);
  if (!output.empty()) root.insert("output", std::move(output));
  if (spec.verdict) root.insert("verdict", verdict(*spec.verdict));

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
