#include "servotraj/errors.hpp"
#include "bindings.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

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
    }
  });
}

}  // namespace servotraj::bindings
