// stemdem.Scenario (src/python/bindings.hpp): a scenario file as an editable document. Key paths
// are the campaigns' (campaign/overrides.hpp, docs/campaigns.md "Paths"); every edit is checked
// by the scenario parser and the rules across keys, so a bad value is refused with the message
// the file reader gives, and the scenario is left as it was.
#include <fmt/format.h>

#include <sstream>

#include "campaign/overrides.hpp"
#include "python/bindings.hpp"
#include "scenario/default_scenario.hpp"
#include "scenario/layout.hpp"
#include "scenario/parse.hpp"
#include "scenario/rules.hpp"

namespace stemdem::python {
namespace {

bool is_number_vector(const toml::node& n) {
  const toml::array* a = n.as_array();
  if (a == nullptr || a->empty()) return false;
  for (const auto& e : *a)
    if (!e.is_integer() && !e.is_floating_point()) return false;
  return true;
}

}  // namespace

Scenario::Scenario(toml::table document, std::string name, std::optional<std::string> text)
    : document_(std::move(document)), name_(std::move(name)), base_text_(std::move(text)) {
  if (!base_text_) base_document_ = document_;
}

Scenario::Scenario(const Scenario& other)
    : name_(other.name_), base_text_(other.base_text_), base_document_(other.base_document_),
      edits_(other.edits_) {
  document_ = rebuilt();
}

Scenario& Scenario::operator=(const Scenario& other) {
  if (this != &other) *this = Scenario(other);
  return *this;
}

Scenario Scenario::from_text(std::string text, std::string name) {
  toml::table document = read_scenario_document(text, name);
  Scenario s(std::move(document), std::move(name), std::move(text));
  s.check();
  return s;
}

Scenario Scenario::from_file(const std::string& path) { return from_text(read_scenario_text(path), path); }

Scenario Scenario::from_dict(const py::dict& dict, std::string name) {
  Scenario s(to_toml_table(dict), std::move(name), std::nullopt);
  s.check();
  return s;
}

Scenario Scenario::built_in() {
  return from_text(std::string(default_scenario_toml()), kDefaultScenarioName);
}

std::string Scenario::text() const {
  if (base_text_ && edits_.empty()) return *base_text_;
  std::ostringstream out;
  out << toml::toml_formatter(document_) << "\n";
  return out.str();
}

ScenarioSpec Scenario::spec() const { return parse_scenario_document(document_, name_); }

void Scenario::check() const {
  ScenarioSpec parsed = spec();
  // The checks of compile() (the rules across keys, node selectors, files read, the time step
  // against the stability limit) without the settling, which can take seconds.
  parsed.simulation.settling_time.reset();
  const py::gil_scoped_release release;
  (void)compile(parsed);
}

void Scenario::apply(toml::table& document, const Edit& edit) {
  if (edit.number) {
    set_key(document, edit.path, *edit.number);
    return;
  }
  std::string why;
  if (!put_node(document, edit.path, *edit.holder.get("value"), &why)) throw py::key_error(why);
}

toml::table Scenario::rebuilt() const {
  toml::table document = base_text_ ? read_scenario_document(*base_text_, name_) : base_document_;
  for (const Edit& e : edits_) apply(document, e);
  return document;
}

py::object Scenario::get(const std::string& path) const {
  std::string why;
  const toml::node* node = node_at(document_, path, &why);
  if (node == nullptr) throw py::key_error(why);
  return to_python(*node);
}

bool Scenario::contains(const std::string& path) const {
  std::string why;
  return node_at(document_, path, &why) != nullptr;
}

void Scenario::set(const std::string& path, py::handle value) {
  Edit edit;
  edit.path = path;
  std::string why;
  const toml::node* node = node_at(document_, path, &why);
  if (node != nullptr && number_kind(value) != NumberKind::None &&
      (node->is_integer() || node->is_floating_point() || is_number_vector(*node))) {
    // A number keeps an integer key an integer when it is whole, and sets a vector's length
    // along its direction, as a campaign's input does.
    edit.number = py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
  } else {
    put_python_value(edit.holder, "value", value);
  }
  try {
    apply(document_, edit);
    check();
  } catch (...) {
    document_ = rebuilt();  // as it was, without this edit
    throw;
  }
  edits_.push_back(std::move(edit));
}

py::object Scenario::to_dict() const { return to_python(document_); }

void bind_scenario(py::module_& m) {
  py::class_<Scenario>(m, "Scenario", R"(A scenario: a TOML scenario file (docs/scenario.md) as an editable document.

Scenario(path) reads a file; Scenario.from_toml(text), Scenario.from_dict(d) and
Scenario.default() build one otherwise. Every constructor and every edit checks the scenario as
`stemdem run` checks a file, raising stemdem.InputError with the same message.

    sc = stemdem.Scenario("examples/drop_weight_break.toml")
    sc["materials.fresh_spruce.modulus_of_rupture"] = 48e6     # [Pa]
    sc["bodies.weight.position[2]"]                           # a vector's component
)")
      .def(py::init([](const py::object& path) {
             return Scenario::from_file(path_text(path));
           }),
           py::arg("path"), "Reads and checks a scenario file (relative paths in it resolve from its folder).")
      .def_static("from_file", [](const py::object& path) {
             return Scenario::from_file(path_text(path));
           }, py::arg("path"), "Reads and checks a scenario file.")
      .def_static("from_toml", &Scenario::from_text, py::arg("text"), py::arg("name") = "<string>",
                  "A scenario from TOML text; `name` is used in messages, and relative paths resolve "
                  "from its folder (the working directory for the default).")
      .def_static("from_dict", &Scenario::from_dict, py::arg("d"), py::arg("name") = "<dict>",
                  "A scenario from a dict shaped like the TOML (tables as dicts, arrays of tables as "
                  "lists of dicts, vectors as lists of numbers).")
      .def_static("default", &Scenario::built_in,
                  "The built-in default scenario (what `stemdem run` runs without a file).")
      .def_property_readonly("name", &Scenario::name, "The file name used in messages.")
      .def("__getitem__", &Scenario::get, py::arg("path"))
      .def("__setitem__", &Scenario::set, py::arg("path"), py::arg("value"))
      .def("__contains__", &Scenario::contains, py::arg("path"))
      .def("to_toml", &Scenario::text, "The scenario as TOML text (reads back to the same scenario).")
      .def("to_dict", &Scenario::to_dict, "The scenario as a dict (what from_dict takes).")
      .def("copy", [](const Scenario& s) { return s; }, "An independent copy.")
      .def("__copy__", [](const Scenario& s) { return s; })
      .def("__deepcopy__", [](const Scenario& s, py::handle) { return s; }, py::arg("memo"))
      .def("info", [](const Scenario& s) {
             const ScenarioSpec spec = s.spec();
             std::optional<CompiledScenario> c;
             {
               const py::gil_scoped_release release;
               c.emplace(compile(spec));
             }
             py::dict d;
             d["stems"] = c->model.stems.size();
             d["nodes"] = c->model.node_count();
             d["bonds"] = c->model.bond_count();
             d["bodies"] = c->model.body_count();
             d["time_step"] = c->model.time_step;
             d["stability_limit"] = c->stability.critical_time_step;
             d["steps"] = c->step_count;
             d["duration"] = c->duration;
             d["automatic_time_step"] = c->automatic_time_step;
             return d;
           },
           "Compiles the model (with its settling) and returns what `stemdem run` prints before it "
           "runs: stems, nodes, bonds, bodies, time_step [s], stability_limit [s], steps planned, "
           "duration [s].")
      .def("__repr__", [](const Scenario& s) { return fmt::format("<stemdem.Scenario '{}'>", s.name()); });
}

}  // namespace stemdem::python
