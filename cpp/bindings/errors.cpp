#include "servotraj/errors.hpp"

#include "bindings.hpp"
#include "servotraj/interrupt.hpp"

#include <atomic>

namespace py = pybind11;

namespace servotraj::bindings {
namespace {

// Set from Python (request_interrupt) when the main thread has taken Ctrl-C while a worker
// thread runs the core: PyErr_CheckSignals only runs handlers in the main thread.
std::atomic<bool> g_requested{false};

// The exception a signal handler raised inside the poll (KeyboardInterrupt, or the CLI's own for
// SIGTERM), kept for the translator; owned references, touched with the GIL held only.
thread_local PyObject* t_type = nullptr;
thread_local PyObject* t_value = nullptr;
thread_local PyObject* t_trace = nullptr;

// The thread that runs Python's signal handlers (threading.main_thread(), set at import).
unsigned long g_main_thread = 0;

bool poll_python() {
  if (g_requested.load(std::memory_order_relaxed)) return true;
  // PyErr_CheckSignals runs the handlers in the main thread only (elsewhere it returns 0), so
  // another thread does not take the GIL for it: the certificate's thread beside the plan is new
  // at every call, and its first poll made a Python thread state and waited for the GIL.
  if (PyThread_get_thread_ident() != g_main_thread) return false;
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() == 0) return false;
  Py_XDECREF(t_type);
  Py_XDECREF(t_value);
  Py_XDECREF(t_trace);
  PyErr_Fetch(&t_type, &t_value, &t_trace);
  return true;
}

}  // namespace

void bind_errors(py::module_& m) {
  static py::exception<void> base(m, "ServotrajError", PyExc_Exception);
  static py::exception<InvalidInput> input(m, "InputError", base.ptr());
  static py::exception<NoSolution> nosol(m, "NoSolutionError", base.ptr());
  base.attr("__doc__") = "Base of every servotraj error.";
  input.attr("__doc__") = "A parameter or input file is out of its domain; the message names it (CLI exit 2).";
  nosol.attr("__doc__") =
      "The limits admit no plan, or a budget ran out; the message says how far it got (CLI exit 1).";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidInput& e) {
      py::set_error(input, e.what());
    } catch (const NoSolution& e) {
      py::set_error(nosol, e.what());
    } catch (const Interrupted&) {
      // The handler's own exception if one ran in the poll, else Ctrl-C's.
      if (t_type != nullptr) {
        PyErr_Restore(t_type, t_value, t_trace);
        t_type = t_value = t_trace = nullptr;
      } else {
        PyErr_SetNone(PyExc_KeyboardInterrupt);
      }
    }
  });
  g_main_thread = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
  set_interrupt_poll(poll_python);
  m.def(
      "request_interrupt", [] { g_requested.store(true); },
      "Make the core's next interrupt poll stop the running planner (it raises KeyboardInterrupt)");
  m.def(
      "clear_interrupt", [] { g_requested.store(false); },
      "Withdraw request_interrupt(), before the next planner call");
}

}  // namespace servotraj::bindings
