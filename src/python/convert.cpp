// Conversions between the library's results and Python objects (src/python/bindings.hpp).
#include <fmt/format.h>

#include "io/outputs.hpp"
#include "python/bindings.hpp"

namespace stemdem::python {

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list out;
      for (const auto& e : j) out.append(to_python(e));
      return out;
    }
    case nlohmann::json::value_t::object: {
      py::dict out;
      for (const auto& [k, v] : j.items()) out[py::str(k)] = to_python(v);
      return out;
    }
    default: return py::none();
  }
}

py::object to_python(const toml::node& n) {
  if (const auto* t = n.as_table()) {
    py::dict out;
    for (const auto& [k, v] : *t) out[py::str(std::string(k.str()))] = to_python(v);
    return out;
  }
  if (const auto* a = n.as_array()) {
    py::list out;
    for (const auto& e : *a) out.append(to_python(e));
    return out;
  }
  if (const auto* v = n.as_integer()) return py::int_(v->get());
  if (const auto* v = n.as_floating_point()) return py::float_(v->get());
  if (const auto* v = n.as_string()) return py::str(v->get());
  if (const auto* v = n.as_boolean()) return py::bool_(v->get());
  // Dates and times (no scenario key takes one): their TOML text.
  std::ostringstream text;
  n.visit([&](const auto& value) { text << value; });
  return py::str(text.str());
}

NumberKind number_kind(py::handle value) {
  if (py::isinstance<py::bool_>(value) || py::isinstance<py::str>(value)) return NumberKind::None;
  if (py::isinstance<py::int_>(value)) return NumberKind::Integer;
  if (py::isinstance<py::float_>(value)) return NumberKind::Real;  // numpy.float64 is one
  if (py::hasattr(value, "__len__")) return NumberKind::None;       // arrays, even of one number
  if (py::hasattr(value, "__index__")) return NumberKind::Integer;  // numpy integers
  if (py::hasattr(value, "__float__")) return NumberKind::Real;     // other numpy floats
  return NumberKind::None;
}

namespace {

void push_python_value(toml::array& array, py::handle value);

// The TOML node a Python value is written as, built in place by `put`.
template <class Put>
void convert_value(py::handle value, Put&& put) {
  const NumberKind kind = number_kind(value);
  if (py::isinstance<py::bool_>(value)) {
    put(value.cast<bool>());
  } else if (kind == NumberKind::Integer) {
    put(py::int_(py::reinterpret_borrow<py::object>(value)).cast<std::int64_t>());
  } else if (kind == NumberKind::Real) {
    put(py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>());
  } else if (py::isinstance<py::str>(value)) {
    put(value.cast<std::string>());
  } else if (py::isinstance<py::dict>(value)) {
    put(to_toml_table(value.cast<py::dict>()));
  } else if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value) ||
             py::hasattr(value, "tolist")) {
    py::object items = py::hasattr(value, "tolist") ? value.attr("tolist")() : py::reinterpret_borrow<py::object>(value);
    toml::array array;
    for (py::handle item : items) push_python_value(array, item);
    put(std::move(array));
  } else {
    throw py::type_error(fmt::format("a scenario value is a number, a string, a bool, a list or a dict, "
                                     "not {}", py::str(py::type::of(value)).cast<std::string>()));
  }
}

void push_python_value(toml::array& array, py::handle value) {
  convert_value(value, [&](auto&& v) { array.push_back(std::forward<decltype(v)>(v)); });
}

}  // namespace

toml::table to_toml_table(const py::dict& dict) {
  toml::table table;
  for (const auto& [k, v] : dict) {
    if (!py::isinstance<py::str>(k))
      throw py::type_error(fmt::format("a scenario's keys are strings, not {}", py::repr(k).cast<std::string>()));
    put_python_value(table, k.cast<std::string>(), v);
  }
  return table;
}

void put_python_value(toml::table& table, const std::string& key, py::handle value) {
  convert_value(value, [&](auto&& v) { table.insert_or_assign(key, std::forward<decltype(v)>(v)); });
}

py::dict table_columns(const HistoryTable& t) {
  py::dict out;
  const std::size_t rows = t.row_count();
  for (std::size_t c = 0; c < t.column_count(); ++c) {
    py::array_t<double> column(static_cast<py::ssize_t>(rows));
    double* data = column.mutable_data();
    for (std::size_t r = 0; r < rows; ++r) data[r] = t.at(r, c);
    out[py::str(t.names[c])] = std::move(column);
  }
  return out;
}

py::dict table_units(const HistoryTable& t) {
  py::dict out;
  for (std::size_t c = 0; c < t.column_count(); ++c) out[py::str(t.names[c])] = t.units[c];
  return out;
}

py::array_t<double> vec3_rows(const std::vector<Vec3>& rows) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), py::ssize_t{3}});
  auto view = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (int k = 0; k < 3; ++k) view(static_cast<py::ssize_t>(i), k) = rows[i][k];
  return out;
}

py::tuple vec3_tuple(const Vec3& v) { return py::make_tuple(v.x(), v.y(), v.z()); }

namespace {

template <class T, class Get>
py::array column_of(const std::vector<BondRow>& rows, Get&& get) {
  py::array_t<T> out(static_cast<py::ssize_t>(rows.size()));
  T* data = out.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i) data[i] = get(rows[i]);
  return out;
}

py::dict bonds_dict(const CompiledScenario& sc, const State& state) {
  const std::vector<BondRow> rows = bond_rows(sc, state);
  py::list stems;
  for (const BondRow& r : rows) stems.append(r.stem);
  py::dict out;
  out["stem"] = py::module_::import("numpy").attr("array")(stems, "str");
  out["bond"] = column_of<std::int64_t>(rows, [](const BondRow& r) { return r.bond; });
  out["node_i"] = column_of<std::int64_t>(rows, [](const BondRow& r) { return r.node_i; });
  out["node_j"] = column_of<std::int64_t>(rows, [](const BondRow& r) { return r.node_j; });
  out["midpoint_x"] = column_of<double>(rows, [](const BondRow& r) { return r.midpoint.x(); });
  out["midpoint_y"] = column_of<double>(rows, [](const BondRow& r) { return r.midpoint.y(); });
  out["midpoint_z"] = column_of<double>(rows, [](const BondRow& r) { return r.midpoint.z(); });
  out["normal_force"] = column_of<double>(rows, [](const BondRow& r) { return r.normal_force; });
  out["shear_force_y"] = column_of<double>(rows, [](const BondRow& r) { return r.shear_force.x(); });
  out["shear_force_z"] = column_of<double>(rows, [](const BondRow& r) { return r.shear_force.y(); });
  out["twist_moment"] = column_of<double>(rows, [](const BondRow& r) { return r.twist_moment; });
  out["bending_moment"] = column_of<double>(rows, [](const BondRow& r) { return r.bending_moment; });
  out["bending_moment_y"] = column_of<double>(rows, [](const BondRow& r) { return r.bending_moment_yz.x(); });
  out["bending_moment_z"] = column_of<double>(rows, [](const BondRow& r) { return r.bending_moment_yz.y(); });
  out["envelope"] = column_of<double>(rows, [](const BondRow& r) { return r.envelope; });
  out["m_elast"] = column_of<double>(rows, [](const BondRow& r) { return r.m_elast; });
  out["m_rupt"] = column_of<double>(rows, [](const BondRow& r) { return r.m_rupt; });
  out["utilisation"] = column_of<double>(rows, [](const BondRow& r) { return r.utilisation; });
  out["yielded"] = column_of<bool>(rows, [](const BondRow& r) { return r.yielded; });
  out["broken"] = column_of<bool>(rows, [](const BondRow& r) { return r.broken; });
  out["broken_time"] = column_of<double>(rows, [](const BondRow& r) { return r.broken_time; });
  out["plastic_work"] = column_of<double>(rows, [](const BondRow& r) { return r.plastic_work; });
  return out;
}

py::object shape_dict(const Model& m, const std::vector<Vec3>& positions) {
  if (positions.empty()) return py::none();
  const auto n = static_cast<py::ssize_t>(positions.size());
  py::list stems;
  py::array_t<std::int64_t> node(n);
  py::array_t<double> x0(n), y0(n), z0(n), x(n), y(n), z(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const StemInfo& stem = m.stems[m.node_stem[k]];
    stems.append(stem.name);
    node.mutable_at(i) = static_cast<std::int64_t>(i) - stem.first_node;
    x0.mutable_at(i) = m.node_initial_position[k].x();
    y0.mutable_at(i) = m.node_initial_position[k].y();
    z0.mutable_at(i) = m.node_initial_position[k].z();
    x.mutable_at(i) = positions[k].x();
    y.mutable_at(i) = positions[k].y();
    z.mutable_at(i) = positions[k].z();
  }
  py::dict out;
  out["stem"] = py::module_::import("numpy").attr("array")(stems, "str");
  out["node"] = node;
  out["x0"] = x0;
  out["y0"] = y0;
  out["z0"] = z0;
  out["x"] = x;
  out["y"] = y;
  out["z"] = z;
  return out;
}

py::dict trajectories_dict(const std::vector<RockTrajectory>& rocks) {
  py::dict out;
  for (const RockTrajectory& t : rocks) {
    py::dict d;
    d["time"] = py::array_t<double>(static_cast<py::ssize_t>(t.time.size()), t.time.data());
    d["position"] = vec3_rows(t.position);
    d["velocity"] = vec3_rows(t.velocity);
    d["angular_velocity"] = vec3_rows(t.angular_velocity);
    d["kinetic_translation"] =
        py::array_t<double>(static_cast<py::ssize_t>(t.kinetic_translation.size()), t.kinetic_translation.data());
    d["kinetic_rotation"] =
        py::array_t<double>(static_cast<py::ssize_t>(t.kinetic_rotation.size()), t.kinetic_rotation.data());
    py::array_t<std::int64_t> contacts(static_cast<py::ssize_t>(t.contacts.size()));
    for (std::size_t i = 0; i < t.contacts.size(); ++i) contacts.mutable_at(static_cast<py::ssize_t>(i)) = t.contacts[i];
    d["contacts"] = contacts;
    d["ground_height"] =
        py::array_t<double>(static_cast<py::ssize_t>(t.ground_height.size()), t.ground_height.data());
    out[py::str(t.name)] = d;
  }
  return out;
}

py::list events(const Model& m, const std::vector<BondEvent>& list) {
  py::list out;
  for (const BondEvent& e : list) {
    py::dict d;
    d["stem"] = m.stems[static_cast<std::size_t>(e.stem)].name;
    d["bond"] = e.bond_in_stem;
    d["time"] = e.time;
    d["position"] = vec3_tuple(e.position);
    d["moment"] = e.moment;
    out.append(d);
  }
  return out;
}

}  // namespace

std::string path_text(const py::handle& path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

py::dict result_dict(const CompiledScenario& sc, const RunResult& r, const std::optional<std::string>& out,
                     const std::vector<std::string>& files) {
  py::dict d;
  py::dict summary = to_python(summary_json(sc, r));
  d["summary"] = summary;
  d["history"] = table_columns(r.history);
  d["history_units"] = table_units(r.history);
  d["bond_history"] = table_columns(r.bond_history);
  d["bond_history_units"] = table_units(r.bond_history);
  d["bonds"] = bonds_dict(sc, r.final_state);
  d["shape_at_peak"] = shape_dict(sc.model, r.positions_at_peak);
  d["trajectories"] = trajectories_dict(r.trajectories);
  d["failures"] = events(sc.model, r.failures());
  d["yields"] = events(sc.model, r.yields());
  d["peak_load"] = r.peak_load;
  d["deflection_at_peak"] = r.deflection_at_peak;
  d["elastic_stiffness"] = r.elastic_stiffness;
  d["first_yield_load"] = r.first_yield_load;
  d["first_yield_deflection"] = r.first_yield_deflection;
  d["first_yield_time"] = r.first_yield_time;
  d["end_time"] = r.end_time;
  d["steps"] = r.steps;
  d["wall_seconds"] = r.wall_seconds;
  d["stopped_after_failure"] = r.stopped_after_failure;
  d["stop_reason"] = r.stop_reason;
  d["interrupted"] = r.interrupted;
  py::list probes;
  for (const ProbePeak& p : r.probes) {
    py::dict probe;
    probe["name"] = p.name;
    probe["peak_load"] = p.peak_load;
    probe["deflection_at_peak"] = p.deflection_at_peak;
    probes.append(probe);
  }
  d["probes"] = probes;
  d["time_step"] = sc.model.time_step;
  d["out"] = out ? py::object(py::str(*out)) : py::object(py::none());
  py::list written;
  for (const std::string& f : files) written.append(f);
  d["files"] = written;
  return d;
}

}  // namespace stemdem::python
