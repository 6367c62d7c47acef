#pragma once
// What the binding files of the Python module share (docs/python.md). The module is a thin layer
// over the library: each function here converts between the library's typed results and Python
// objects, and nothing computes a result of its own.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <csignal>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "run/results.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"

namespace stemdem::python {

namespace py = pybind11;

// --- conversions (convert.cpp) ----------------------------------------------------------------
py::object to_python(const nlohmann::json& value);
py::object to_python(const toml::node& node);
// The kind of number a Python value is (numpy scalars included; bool and sequences are not
// numbers): what both the TOML conversion and the scenario's number edits go by.
enum class NumberKind { None, Integer, Real };
NumberKind number_kind(py::handle value);
// Python value -> the TOML node it is written as (int, float, str, bool, list, dict); TypeError
// for anything else.
toml::table to_toml_table(const py::dict& dict);
void put_python_value(toml::table& table, const std::string& key, py::handle value);
// Columns of a table: name -> 1-D float64 array, and name -> unit.
py::dict table_columns(const HistoryTable& table);
py::dict table_units(const HistoryTable& table);
// (n, 3) float64 array (a copy).
py::array_t<double> vec3_rows(const std::vector<Vec3>& rows);
py::tuple vec3_tuple(const Vec3& v);
// A str or os.PathLike as the path text it names (os.fspath).
std::string path_text(const py::handle& path);

// Everything a run gives, as the dict that stemdem.Result wraps (src/python/stemdem/__init__.py):
// summary (summary.json), history, bonds, trajectories, events, ... out and files when written.
py::dict result_dict(const CompiledScenario& scenario, const RunResult& result,
                     const std::optional<std::string>& out = std::nullopt,
                     const std::vector<std::string>& files = {});

// --- errors and Ctrl-C (interrupt.cpp) ---------------------------------------------------------
void register_errors(py::module_& module);

// While one exists (any thread), SIGINT sets interrupt_requested() and is passed on to Python's
// own handler, so that the C++ code can stop and Python raises KeyboardInterrupt afterwards.
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
};
const volatile std::sig_atomic_t* interrupt_flag();
bool interrupt_requested();
// With the GIL held, after the C++ call returned: raises KeyboardInterrupt when SIGINT came.
void raise_if_interrupted();

// The progress argument of run(): None, a callable taking a Progress, or True (the CLI's line on
// stderr). Makes the RunOptions::on_progress of a run, and its stop flag (set by Ctrl-C and by an
// exception of the callable, which rethrow() then raises).
class ProgressBridge {
 public:
  explicit ProgressBridge(py::object progress);
  std::function<void(const Progress&)> callback();
  // Without a callable, Ctrl-C's flag itself (the run stops at its next step); with one, a flag
  // of this run that the callback sets (about once a second) on Ctrl-C or on its exception.
  const volatile std::sig_atomic_t* stop_flag() const { return callable_ ? &stop_ : interrupt_flag(); }
  // With the GIL held: the callable's exception, else KeyboardInterrupt after Ctrl-C.
  void rethrow();

 private:
  py::object callable_;
  bool print_ = false;
  bool line_open_ = false;
  double last_line_ = 0.0;
  volatile std::sig_atomic_t stop_ = 0;
  std::optional<py::error_already_set> error_;
};

// --- the scenario (scenario_binding.cpp) ------------------------------------------------------
// stemdem.Scenario: a scenario's TOML document, editable by key path, checked after every edit as
// the file reader checks a file.
class Scenario {
 public:
  Scenario(const Scenario& other);
  Scenario& operator=(const Scenario& other);
  Scenario(Scenario&&) = default;
  Scenario& operator=(Scenario&&) = default;
  ~Scenario() = default;
  // The document of `text` (InputError naming `name` if it does not parse); checked.
  static Scenario from_text(std::string text, std::string name);
  static Scenario from_file(const std::string& path);
  static Scenario from_dict(const py::dict& dict, std::string name);
  static Scenario built_in();
  const std::string& name() const { return name_; }
  // The text the runs are given: the file's as read until an edit, then the edited document's.
  std::string text() const;
  // The parsed scenario (InputError as from the file).
  ScenarioSpec spec() const;
  // Parses it and compiles it without its settling, as `stemdem run` checks a file before it
  // runs (InputError at the first problem).
  void check() const;
  py::object get(const std::string& path) const;
  void set(const std::string& path, py::handle value);
  bool contains(const std::string& path) const;
  py::object to_dict() const;
  const toml::table& document() const { return document_; }

 private:
  // A value set by path: a number through set_key (a vector's length, integers kept), else the
  // node in `holder` under "value".
  struct Edit {
    std::string path;
    std::optional<double> number;
    toml::table holder;
  };
  Scenario(toml::table document, std::string name, std::optional<std::string> text);
  static void apply(toml::table& document, const Edit& edit);
  // The document as read, with the edits made again: the nodes read from the text keep their
  // lines for the messages (a copy of a toml++ document loses them).
  toml::table rebuilt() const;

  toml::table document_;
  std::string name_;
  std::optional<std::string> base_text_;  // the text read (none: built from a dict)
  toml::table base_document_;             // from a dict: the document built (no lines to keep)
  std::vector<Edit> edits_;
};

// --- the parts of the module -------------------------------------------------------------------
void bind_scenario(py::module_& module);
void bind_run(py::module_& module);
void bind_simulation(py::module_& module);
void bind_studies(py::module_& module);

}  // namespace stemdem::python
