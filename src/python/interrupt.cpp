// Errors and Ctrl-C of the Python module (src/python/bindings.hpp). InputError and
// SimulationError become stemdem.InputError / stemdem.SimulationError with the message the
// command line prints. SIGINT during a C++ call: the library reads a stop flag, so the handler
// installed here sets it and calls Python's own handler, which only notes the signal; Python
// raises KeyboardInterrupt once the call has returned.
#include <pybind11/pybind11.h>

#include <signal.h>

#include <mutex>

#include "core/error.hpp"
#include "python/bindings.hpp"

namespace stemdem::python {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;
std::mutex g_scope_mutex;
int g_scopes = 0;
struct sigaction g_python_action {};

extern "C" void on_sigint(int signal_number, siginfo_t* info, void* context) {
  g_interrupted = 1;
  // Python's handler: marks the signal for the interpreter (async-signal-safe).
  if (g_python_action.sa_flags & SA_SIGINFO) {
    if (g_python_action.sa_sigaction != nullptr) g_python_action.sa_sigaction(signal_number, info, context);
  } else if (g_python_action.sa_handler != SIG_DFL && g_python_action.sa_handler != SIG_IGN) {
    g_python_action.sa_handler(signal_number);
  }
}

PyObject* g_input_error = nullptr;
PyObject* g_simulation_error = nullptr;

}  // namespace

InterruptScope::InterruptScope() {
  const std::lock_guard<std::mutex> lock(g_scope_mutex);
  if (g_scopes++ > 0) return;
  g_interrupted = 0;
  struct sigaction action {};
  action.sa_sigaction = on_sigint;
  action.sa_flags = SA_SIGINFO;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, &g_python_action);
}

InterruptScope::~InterruptScope() {
  const std::lock_guard<std::mutex> lock(g_scope_mutex);
  if (--g_scopes > 0) return;
  ::sigaction(SIGINT, &g_python_action, nullptr);
}

const volatile std::sig_atomic_t* interrupt_flag() { return &g_interrupted; }
bool interrupt_requested() { return g_interrupted != 0; }

void raise_if_interrupted() {
  if (!interrupt_requested()) return;
  // In the main thread Python's handler raises KeyboardInterrupt here; in another thread the
  // signal waits for the main thread, and this thread's call ends with KeyboardInterrupt too.
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  PyErr_SetNone(PyExc_KeyboardInterrupt);
  throw py::error_already_set();
}

ProgressBridge::ProgressBridge(py::object progress) {
  if (!progress.is_none()) callable_ = std::move(progress);
}

std::function<void(const Progress&)> ProgressBridge::callback() {
  return [this](const Progress& p) {
    if (interrupt_requested()) stop_ = 1;
    if (!callable_ || stop_ != 0) return;
    const py::gil_scoped_acquire gil;
    try {
      callable_(py::cast(p));
    } catch (py::error_already_set& e) {
      error_.emplace(std::move(e));
      stop_ = 1;
    }
  };
}

void ProgressBridge::rethrow() {
  if (error_) {
    py::error_already_set e = std::move(*error_);
    error_.reset();
    throw e;
  }
  raise_if_interrupted();
}

void register_errors(py::module_& m) {
  g_input_error = PyErr_NewExceptionWithDoc(
      "stemdem.InputError",
      "Bad input: a scenario, experiment or campaign that the file readers refuse. str() is the "
      "message `stemdem` prints after 'error: '; file, line, column and key say where.",
      PyExc_Exception, nullptr);
  g_simulation_error = PyErr_NewExceptionWithDoc(
      "stemdem.SimulationError",
      "A run that went wrong (an instability). str() is the message `stemdem` prints after "
      "'simulation failed: '.",
      PyExc_Exception, nullptr);
  m.add_object("InputError", py::handle(g_input_error));
  m.add_object("SimulationError", py::handle(g_simulation_error));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object error = py::reinterpret_steal<py::object>(
          PyObject_CallFunction(g_input_error, "s", e.what()));
      if (!error) throw py::error_already_set();
      error.attr("file") = e.where().file;
      error.attr("line") = e.where().line;
      error.attr("column") = e.where().column;
      error.attr("key") = e.key();
      PyErr_SetObject(g_input_error, error.ptr());
    } catch (const SimulationError& e) {
      PyErr_SetString(g_simulation_error, e.what());
    }
  });
}

}  // namespace stemdem::python
