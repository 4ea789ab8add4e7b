#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "servotraj/time_optimal.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_time_optimal(py::module_& m) {
  py::class_<TimeOptimalProfile>(m, "TimeOptimalProfile", "A time-optimal speed profile on one arc-length grid")
      .def_readonly("duration_s", &TimeOptimalProfile::duration_s, "rest-to-rest time along the path (s)")
      .def_readonly("grid_step_m", &TimeOptimalProfile::grid_step_m, "largest grid interval (m)")
      .def_readonly("s_m", &TimeOptimalProfile::s_m, "grid arc lengths (m)")
      .def_readonly("speed_m_s", &TimeOptimalProfile::speed_m_s, "optimal path speed at each grid point (m/s)")
      .def_readonly("max_speed_m_s", &TimeOptimalProfile::max_speed_m_s,
                    "curvature speed limit at each grid point (m/s); 0 at corners and ends");
  py::class_<TimeOptimalLimit>(m, "TimeOptimalLimit", "The time-optimal limit from successively refined grids")
      .def_readonly("limit_s", &TimeOptimalLimit::limit_s, "Richardson-extrapolated time (s)")
      .def_readonly("finest_s", &TimeOptimalLimit::finest_s, "time on the finest grid (s)")
      .def_readonly("grid_step_m", &TimeOptimalLimit::grid_step_m, "finest grid step (m)")
      .def_readonly("change_rel", &TimeOptimalLimit::change_rel, "relative change between the two finest grids")
      .def_readonly("refinements", &TimeOptimalLimit::refinements, "number of grids solved");
  m.def("solve_time_optimal", &solve_time_optimal, py::arg("locus"), py::arg("amax_m_s2"), py::arg("grid_step_m"),
        py::arg("segment_max_speed_m_s") = std::vector<double>{},
        "Exact phase-plane time-optimal profile along `locus` under |x''|, |y''| <= amax, on one grid, "
        "with an optional extra speed limit per segment (m/s)");
  m.def("time_optimal_limit", &time_optimal_limit, py::arg("locus"), py::arg("amax_m_s2"), py::arg("rel_tol") = 2e-6,
        py::arg("min_step_m") = 2e-8,
        "The rest-to-rest time-optimal limit along `locus` under a per-axis box amax, refined until converged");
}

}  // namespace servotraj::bindings
