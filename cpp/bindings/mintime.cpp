#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "servotraj/mintime.hpp"
#include "servotraj/mintime_samples.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_mintime(py::module_& m) {
  py::enum_<MintimeVariant>(m, "MintimeVariant", "Rule set of the minimum-time planner")
      .value("Improved", MintimeVariant::Improved, "50/50 split, step back k and bisect the increment (default)")
      .value("Thesis", MintimeVariant::Thesis, "steps a-w of thesis 4.3.2 taken literally");

  py::class_<RobotAxisLimits>(m, "RobotAxisLimits", "One robot's limits per axis, in the common frame")
      .def(py::init<>(), "Defaults: amax (1, 1) m/s^2, no speed limit, unbounded travel")
      .def_readwrite("amax_m_s2", &RobotAxisLimits::amax_m_s2, "acceleration limit per axis (m/s^2)")
      .def_readwrite("vmax_m_s", &RobotAxisLimits::vmax_m_s, "speed limit per axis (m/s), inf for none")
      .def_readwrite("travel_m", &RobotAxisLimits::travel_m,
                     "travel range of the end effector, rows x and y, columns min and max (m)")
      .def_readwrite("jerk_m_s3", &RobotAxisLimits::jerk_m_s3,
                     "jerk limit per axis (m/s^3), inf for none; finite: the jerk-limited planner");

  py::class_<MintimeInput>(m, "MintimeInput", "What the minimum-time planner plans (plain data)")
      .def(py::init<>(), "Defaults: amax 1 m/s^2, T 2 ms, two robots, improved variant")
      .def_readwrite("amax_m_s2", &MintimeInput::amax_m_s2, "per-axis acceleration limit of each robot (m/s^2)")
      .def_readwrite("jerk_m_s3", &MintimeInput::jerk_m_s3,
                     "per-axis jerk limit of each robot (m/s^3), 0 for none; set: the jerk-limited planner")
      .def_readwrite("jerk_curvature_tolerance_m", &MintimeInput::jerk_curvature_tolerance_m,
                     "jerk-limited plans: 0 stops at every curvature jump; > 0 smooths them within it (m)")
      .def_readwrite("sample_time_s", &MintimeInput::sample_time_s, "segmentation time T (s)")
      .def_readwrite("robots", &MintimeInput::robots, "2: cooperative; 1: robot B held still")
      .def_readwrite("variant", &MintimeInput::variant, "rule set")
      .def_readwrite("contribution_min", &MintimeInput::contribution_min, "lower bound of each robot's share (4.15)")
      .def_readwrite("contribution_max", &MintimeInput::contribution_max, "upper bound of each robot's share (4.15)")
      .def_readwrite("start_a_m", &MintimeInput::start_a_m, "robot A's start in the common frame (m)")
      .def_readwrite("start_b_m", &MintimeInput::start_b_m, "robot B's start in the common frame (m)")
      .def_readwrite("plan_margin", &MintimeInput::plan_margin, "safety factor on amax T^2 against rounding")
      .def_readwrite("braking_guide", &MintimeInput::braking_guide,
                     "improved variant: guide steps and fold-backs by the exact braking curve")
      .def_readwrite("speed_cap", &MintimeInput::speed_cap,
                     "improved variant with the guide: hold each step within the curvature speed limit")
      .def_readwrite(
          "chord_tolerance_m", &MintimeInput::chord_tolerance_m,
          "improved variant with the guide: every step's chord within this distance of the path (m); 0: unbounded")
      .def_readwrite("per_robot_limits", &MintimeInput::per_robot_limits,
                     "improved variant: robot_a and robot_b replace amax (per robot and per axis)")
      .def_readwrite("robot_a", &MintimeInput::robot_a, "robot A's limits (with per_robot_limits)")
      .def_readwrite("robot_b", &MintimeInput::robot_b, "robot B's limits (with per_robot_limits)")
      .def_readwrite("split_a", &MintimeInput::split_a,
                     "improved variant: robot A's fixed share of each axis; NaN: the planner's choice")
      .def_readwrite("contribution_bounds", &MintimeInput::contribution_bounds,
                     "improved variant: hold robot A's share of each axis within the (4.15) bounds")
      .def_readwrite("segment_max_speed_m_s", &MintimeInput::segment_max_speed_m_s,
                     "improved variant: relative path speed cap per locus segment (m/s, inf: none); empty: none")
      .def_readwrite("certificate", &MintimeInput::certificate,
                     "also compute the time-optimal limit of the relative motion (reusing the braking guide)")
      .def_readwrite("certificate_beside_plan", &MintimeInput::certificate_beside_plan,
                     "a certificate from the guide is computed in a second thread beside the steps (same numbers)")
      .def_readwrite("sample_columns", &MintimeInput::sample_columns,
                     "false: the result holds s_m only (improved variant, not jerk-limited); write_mintime_samples "
                     "writes the samples and checks the travel")
      .def_readwrite("step_budget", &MintimeInput::step_budget, "budget of path-window evaluations")
      .def_readwrite("time_budget_s", &MintimeInput::time_budget_s, "budget of wall time (s)");

  py::class_<MintimeStats>(m, "MintimeStats", "Counters of the planner's work")
      .def_readonly("fold_backs", &MintimeStats::fold_backs, "no-solution events resolved by stepping back")
      .def_readonly("steps", &MintimeStats::steps, "path-window evaluations")
      .def_readonly("rollout_steps", &MintimeStats::rollout_steps, "samples simulated in trial decelerations")
      .def_readonly("trials", &MintimeStats::trials, "trial decelerations rolled out by the fold-back searches")
      .def_readonly("max_step_back", &MintimeStats::max_step_back, "largest step back (samples)")
      .def_readonly("total_step_back", &MintimeStats::total_step_back, "samples stepped back in total")
      .def_readonly("corner_stops", &MintimeStats::corner_stops, "unfilleted corners passed at rest")
      .def_readonly("arc_fronts", &MintimeStats::arc_fronts,
                    "window fronts decided from one inverse trigonometric call on an arc")
      .def_readonly("certificate_from_guide", &MintimeStats::certificate_from_guide,
                    "1 where the sampled certificate took the braking guide's solve as its first");

  py::class_<MintimeResult>(m, "MintimeResult", "The sampled minimum-time plan")
      .def_readonly("duration_s", &MintimeResult::duration_s, "time to the first sample at the end (s)")
      .def_readonly("path_length_m", &MintimeResult::path_length_m, "locus length (m)")
      .def_readonly("t_s", &MintimeResult::t_s, "sample times (s)")
      .def_readonly("s_m", &MintimeResult::s_m, "arc length of the relative motion (m)")
      .def_readonly("robot_a_m", &MintimeResult::robot_a_m, "robot A's end effector, shape (n, 2) (m)")
      .def_readonly("robot_b_m", &MintimeResult::robot_b_m, "robot B's end effector, shape (n, 2) (m)")
      .def_readonly("relative_m", &MintimeResult::relative_m, "relative motion in the locus frame, shape (n, 2) (m)")
      .def_readonly("contribution_a", &MintimeResult::contribution_a,
                    "robot A's signed share dA_j / dC_j of each step, (n - 1, 2) (NaN: the axis does not move)")
      .def_readonly("split_a", &MintimeResult::split_a, "robot A's share of each axis of the relative motion")
      .def_readonly("relative_amax_m_s2", &MintimeResult::relative_amax_m_s2,
                    "the relative motion's acceleration limit per axis planned with (m/s^2)")
      .def_readonly("relative_vmax_m_s", &MintimeResult::relative_vmax_m_s,
                    "the relative motion's speed limit per axis (m/s; inf: none)")
      .def_readonly("limit_s", &MintimeResult::limit_s, "the certificate (s); NaN when not asked for")
      .def_readonly("limit_grid_step_m", &MintimeResult::limit_grid_step_m, "finest grid step of the certificate (m)")
      .def_readonly("sampled_limit_s", &MintimeResult::sampled_limit_s,
                    "the certificate for the sampled plan (s), a lower bound on duration_s; NaN when not asked for "
                    "and for jerk-limited plans")
      .def_readonly("relative_jerk_m_s3", &MintimeResult::relative_jerk_m_s3,
                    "jerk-limited plans: the relative motion's jerk limit per axis (m/s^3); 0 otherwise")
      .def_readonly("jerk_limit_s", &MintimeResult::jerk_limit_s,
                    "jerk-limited plans: the certificate's lower bound (s), tighter than limit_s; NaN otherwise")
      .def_readonly("stats", &MintimeResult::stats, "planner work counters");

  m.def("write_mintime_samples", &write_mintime_samples, py::arg("locus"), py::arg("input"), py::arg("split_a"),
        py::arg("s").noconvert(), py::arg("robot_a").noconvert(), py::arg("robot_b").noconvert(),
        py::arg("relative").noconvert(), py::call_guard<py::gil_scoped_release>(),
        "Write robot A's and B's end effectors and the relative motion at the arc lengths `s` of an improved-variant "
        "plan (as plan_mintime does) into writable float64 (n, 2) arrays, written in place (e.g. slices of rows of a "
        "whole program's buffer); checks the travel (NoSolution)");
  m.def("sampled_reach", &sampled_reach, py::arg("n"), py::arg("h"), py::arg("v"),
        "The farthest a sampled rest-to-rest move goes in n steps (m): sum_k min(k h, (n + 1 - k) h, v), second "
        "differences within h (m), steps within v (m, inf: none); the sampled certificate's reach");
  m.def("segments_under_way", &segments_under_way, py::arg("locus"), py::arg("s").noconvert(),
        py::arg("segment").noconvert(), py::call_guard<py::gil_scoped_release>(),
        "Write the segment under way at each arc length of `s` (the last whose start is at or before it, clipped "
        "to the locus's segments) into the int64 array `segment`");
  m.def("plan_mintime", &plan_mintime, py::arg("locus"), py::arg("input"), py::call_guard<py::gil_scoped_release>(),
        "Plan the minimum-time rest-to-rest motion of one or two Cartesian robots along `locus`");
}

}  // namespace servotraj::bindings
