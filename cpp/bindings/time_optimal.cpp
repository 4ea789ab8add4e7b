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
  py::class_<PathLimits>(m, "PathLimits",
                         "Bounds on a point moving along a path: per-axis acceleration and speed, per-segment speed")
      .def(py::init<>(), "Defaults: amax (1, 1) m/s^2, no speed limits")
      .def_readwrite("amax_m_s2", &PathLimits::amax_m_s2, "per-axis acceleration limit (m/s^2)")
      .def_readwrite("vmax_m_s", &PathLimits::vmax_m_s, "per-axis speed limit (m/s), inf for none")
      .def_readwrite("segment_max_speed_m_s", &PathLimits::segment_max_speed_m_s,
                     "path speed cap per segment (m/s, inf: none); empty: none");
  m.def("solve_time_optimal",
        static_cast<TimeOptimalProfile (*)(const Locus&, double, double, const std::vector<double>&)>(
            &solve_time_optimal),
        py::arg("locus"), py::arg("amax_m_s2"), py::arg("grid_step_m"),
        py::arg("segment_max_speed_m_s") = std::vector<double>{}, py::call_guard<py::gil_scoped_release>(),
        "Exact phase-plane time-optimal profile along `locus` under |x''|, |y''| <= amax, on one grid, "
        "with an optional extra speed limit per segment (m/s)");
  m.def("solve_time_optimal",
        static_cast<TimeOptimalProfile (*)(const Locus&, const PathLimits&, double)>(&solve_time_optimal),
        py::arg("locus"), py::arg("limits"), py::arg("grid_step_m"), py::call_guard<py::gil_scoped_release>(),
        "Exact phase-plane time-optimal profile along `locus` under `limits` (PathLimits), on one grid");
  m.def("feasible_time_s", &feasible_time_s, py::arg("locus"), py::arg("box_m_s2"),
        "An upper bound on the time-optimal limit (s) in the per-axis box box_m_s2, in closed form: a plan "
        "feasible by construction (rest at every joint, each segment a trapezoid at box / sqrt(2))");
  m.def("chord_samples", &chord_samples, py::arg("locus"), py::arg("chord_tolerance_m"),
        "The samples a chord tolerance alone implies: every arc's length over the longest chord within the "
        "tolerance of it, sqrt(8 r tol), summed (0 for tol <= 0)");
  m.def("time_optimal_limit",
        static_cast<TimeOptimalLimit (*)(const Locus&, double, double, double)>(&time_optimal_limit), py::arg("locus"),
        py::arg("amax_m_s2"), py::arg("rel_tol") = 2e-6, py::arg("min_step_m") = 2e-8,
        py::call_guard<py::gil_scoped_release>(),
        "The rest-to-rest time-optimal limit along `locus` under a per-axis box amax, refined until converged");
  m.def("time_optimal_limit",
        static_cast<TimeOptimalLimit (*)(const Locus&, const PathLimits&, double, double)>(&time_optimal_limit),
        py::arg("locus"), py::arg("limits"), py::arg("rel_tol") = 2e-6, py::arg("min_step_m") = 2e-8,
        py::call_guard<py::gil_scoped_release>(),
        "The rest-to-rest time-optimal limit along `locus` under `limits` (PathLimits), refined until converged");
  m.def("refine_time_optimal_limit",
        static_cast<TimeOptimalLimit (*)(const Locus&, const PathLimits&, double, double, double, double)>(
            &refine_time_optimal_limit),
        py::arg("locus"), py::arg("limits"), py::arg("coarse_s"), py::arg("coarse_step_m"), py::arg("rel_tol") = 2e-6,
        py::arg("min_step_m") = 2e-8, py::call_guard<py::gil_scoped_release>(),
        "The limit under `limits` continued from a solve already made (coarse_s on a grid of coarse_step_m), "
        "halving until two successive Richardson-extrapolated times agree within rel_tol");
}

}  // namespace servotraj::bindings
