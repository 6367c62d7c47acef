// The compiled part of the Python module `stemdem` (docs/python.md): stemdem._stemdem. The
// package's __init__.py (src/python/stemdem/__init__.py) wraps what it returns into Result and
// friends.
#include "core/version.hpp"
#include "python/bindings.hpp"

PYBIND11_MODULE(_stemdem, m) {
  namespace python = stemdem::python;
  m.doc() = "stemdem: discrete element simulation of fresh wood stems (compiled part)";
  m.attr("__version__") = std::string(stemdem::kVersion);
  python::register_errors(m);
  python::bind_scenario(m);
  python::bind_run(m);
  python::bind_simulation(m);
  python::bind_studies(m);
}
