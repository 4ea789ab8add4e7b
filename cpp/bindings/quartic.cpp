#include <pybind11/eigen.h>

#include "bindings.hpp"
#include "servotraj/quartic.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_quartic(py::module_& m) {
  py::class_<QuarticSamples>(m, "QuarticSamples", "Joint samples at the sampling time, interpolated from knots (3.25)")
      .def_readonly("t_s", &QuarticSamples::t_s, "sample times from the first knot (s)")
      .def_readonly("q", &QuarticSamples::q, "one row per sample, one column per joint (rad)")
      .def_readonly("f_max", &QuarticSamples::f_max, "largest |f| (3.20) per joint over all segments (rad/s^2)");
  m.def("interpolate_quartic", &interpolate_quartic, py::arg("knots"), py::arg("segment_time_s"),
        py::arg("sample_time_s"),
        "Quartic minimum-acceleration interpolation (3.25) of knot rows (knots[0] == knots[1] starts at rest)");
}

}  // namespace servotraj::bindings
