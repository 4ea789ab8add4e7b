#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "servotraj/coop_mintime.hpp"
#include "servotraj/locus.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_coop_mintime(py::module_& m) {
  py::class_<JointLimits>(m, "JointLimits", "Joint bounds of one arm, true on the samples")
      .def(py::init<>(), "Defaults: |q''| <= 0.9 rad/s^2 and |q'| <= 1 rad/s on both joints")
      .def_readwrite("accel_max_rad_s2", &JointLimits::accel_max_rad_s2, "|q''| per joint (rad/s^2)")
      .def_readwrite("vel_max_rad_s", &JointLimits::vel_max_rad_s, "|q'| per joint (rad/s), inf: none");
  py::enum_<CoopMovers>(m, "CoopMovers", "Which arms move")
      .value("Both", CoopMovers::Both, "the pair, split searched")
      .value("OnlyA", CoopMovers::OnlyA, "robot A alone, B holds the workpiece still")
      .value("OnlyB", CoopMovers::OnlyB, "robot B alone under a still tool");
  py::class_<CoopMinTimeInput>(m, "CoopMinTimeInput",
                               "Everything the minimum-time cooperative planner needs besides the locus")
      .def(py::init<>(), "Defaults: Table 3.1's arms, 0.9 rad/s^2, 1 rad/s, start (0.25, 0.30) m, no speed cap")
      .def_readwrite("robot_a", &CoopMinTimeInput::robot_a, "robot A (tool)")
      .def_readwrite("robot_b", &CoopMinTimeInput::robot_b, "robot B (workpiece)")
      .def_readwrite("limits_a", &CoopMinTimeInput::limits_a, "robot A's joint bounds")
      .def_readwrite("limits_b", &CoopMinTimeInput::limits_b, "robot B's joint bounds")
      .def_readwrite("start_m", &CoopMinTimeInput::start_m, "common start of both end effectors (m)")
      .def_readwrite("vmax_m_s", &CoopMinTimeInput::vmax_m_s, "cap on the relative speed (m/s), 0: none")
      .def_readwrite("sample_time_s", &CoopMinTimeInput::sample_time_s, "sampling time Ts (s)")
      .def_readwrite("tolerance_m", &CoopMinTimeInput::tolerance_m,
                     "largest distance of the relative motion from the locus (m)")
      .def_readwrite("min_sin_beta", &CoopMinTimeInput::min_sin_beta, "smallest |sin(beta)| allowed")
      .def_readwrite("basis", &CoopMinTimeInput::basis, "basis functions of the split")
      .def_readwrite("local_basis", &CoopMinTimeInput::local_basis,
                     "local (quadratic B-spline) functions of the split after the sines, searched last")
      .def_readwrite("search_intervals", &CoopMinTimeInput::search_intervals, "phase-plane intervals inside the search")
      .def_readwrite("final_intervals", &CoopMinTimeInput::final_intervals, "phase-plane intervals of the final plan")
      .def_readwrite("evaluation_budget", &CoopMinTimeInput::evaluation_budget, "most inner solves of the search")
      .def_readwrite("polish_intervals", &CoopMinTimeInput::polish_intervals,
                     "intervals of the pair's polish grid (split and time law together), 0: no polish")
      .def_readwrite("polish_iterations", &CoopMinTimeInput::polish_iterations, "most Newton steps of the polish")
      .def("validate", &CoopMinTimeInput::validate, "Raises InvalidInput for a bad parameter");
  py::class_<CoopMinTimePlan>(m, "CoopMinTimePlan", "A sampled minimum-time plan of the pair or of one arm")
      .def_readonly("movers", &CoopMinTimePlan::movers, "which arms move")
      .def_readonly("t_s", &CoopMinTimePlan::t_s, "sample times (s)")
      .def_readonly("s_m", &CoopMinTimePlan::s_m, "arc length of the relative motion per sample (m)")
      .def_readonly("q", &CoopMinTimePlan::q, "alpha_a, beta_a, alpha_b, beta_b per sample (rad)")
      .def_readonly("pa", &CoopMinTimePlan::pa, "robot A's end effector per sample (m)")
      .def_readonly("pb", &CoopMinTimePlan::pb, "robot B's end effector per sample (m)")
      .def_readonly("pc", &CoopMinTimePlan::pc, "relative motion per sample, locus frame (m)")
      .def_readonly("duration_s", &CoopMinTimePlan::duration_s, "time of the last sample (s)")
      .def_readonly("inner_time_s", &CoopMinTimePlan::inner_time_s, "phase-plane time before sampling (s)")
      .def_readonly("max_joint_accel", &CoopMinTimePlan::max_joint_accel, "largest sampled |q''| per joint (rad/s^2)")
      .def_readonly("max_joint_vel", &CoopMinTimePlan::max_joint_vel, "largest sampled |q'| per joint (rad/s)")
      .def_readonly("max_relative_speed_m_s", &CoopMinTimePlan::max_relative_speed_m_s,
                    "largest sampled relative speed (m/s)")
      .def_readonly("max_locus_distance_m", &CoopMinTimePlan::max_locus_distance_m, "largest |pc - locus(s)| (m)")
      .def_readonly("lambda_", &CoopMinTimePlan::lambda, "share of the relative motion taken by B")
      .def_readonly("coefficients", &CoopMinTimePlan::coefficients, "basis coefficients of the split (m)")
      .def_readonly("limit_scale", &CoopMinTimePlan::limit_scale, "fraction of the bounds planned with")
      .def_readonly("evaluations", &CoopMinTimePlan::evaluations, "inner solves of the search")
      .def_readonly("polished", &CoopMinTimePlan::polished, "the plan follows the polished split, not the searched one")
      .def_readonly("polish_iterations", &CoopMinTimePlan::polish_iterations, "Newton steps of the polish (0: not run)")
      .def_readonly("basis_time_s", &CoopMinTimePlan::basis_time_s,
                    "phase-plane time of the searched split on the polish grid (s), 0: no polish")
      .def_readonly("polish_time_s", &CoopMinTimePlan::polish_time_s,
                    "the polish's time on its grid (s; inf: it could not start), 0: no polish")
      .def_readonly("planning_time_s", &CoopMinTimePlan::planning_time_s, "wall time of the call (s)");
  m.def(
      "coop_split_time",
      [](const Locus& locus, const CoopMinTimeInput& input, double lambda, const Eigen::MatrixXd& coefficients,
         int intervals) {
        Eigen::VectorXd g;
        double t = 0.0;
        {
          py::gil_scoped_release release;
          t = coop_split_time(locus, input, lambda, coefficients, intervals, &g);
        }
        return py::make_tuple(t, g);
      },
      py::arg("locus"), py::arg("input"), py::arg("lambda_"), py::arg("coefficients"), py::arg("intervals"),
      "(time s, gradient) of the search's inner objective for one split: lambda and basis x 2 "
      "coefficients on `intervals` phase-plane intervals; time inf when the split is not reachable");
  m.def("plan_coop_min_time", &plan_coop_min_time, py::arg("locus"), py::arg("input"),
        py::arg("movers") = CoopMovers::Both, py::call_guard<py::gil_scoped_release>(),
        "Minimum-time rest-to-rest motion along `locus`: the pair with its split searched, or one arm "
        "with the other still; raises InvalidInput or NoSolution with a reason");
}

}  // namespace servotraj::bindings
