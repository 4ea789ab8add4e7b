#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "servotraj/coop_plan.hpp"
#include "servotraj/locus.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_coop(py::module_& m) {
  py::enum_<Shortlist>(m, "Shortlist", "Use of the shortlisting criterion (3.16)")
      .value("Off", Shortlist::Off, "every feasible candidate becomes a child")
      .value("Prune", Shortlist::Prune, "drop candidates above the single-robot acceleration plus the allowance")
      .value("Order", Shortlist::Order, "keep all, try the shortlisted ones first")
      .value("Margin", Shortlist::Margin, "keep all, rank by Z plus margin_weight times B's used share of f");

  using S = CoopSearchInput;
  py::class_<S>(m, "CoopSearchInput",
                "What the state-tree search needs (plain data); plan_coop fills in the objective knots from the locus")
      .def(py::init<>(), "Defaults of Table 3.1: MK2 and MK3, f 0.3 rad/s^2, start (0.25, 0.30) m, T 0.1 s, grid 11")
      .def_readwrite("robot_a", &S::robot_a, "robot A, whose joint velocities are the free parameters")
      .def_readwrite("robot_b", &S::robot_b, "robot B, which completes the cooperative motion")
      .def_readwrite("accel_limit_a_rad_s2", &S::accel_limit_a_rad_s2,
                     "knot-level joint acceleration bound f of robot A (3.7)")
      .def_readwrite("accel_limit_b_rad_s2", &S::accel_limit_b_rad_s2,
                     "knot-level joint acceleration bound f of robot B (3.7)")
      .def_readwrite("start_m", &S::start_m, "common start of both end effectors (common frame, m)")
      .def_readwrite("segment_time_s", &S::segment_time_s, "segmentation time T (s)")
      .def_readwrite("grid", &S::grid, "values of k1 and of k2 on [-1, 1] (3.10); odd keeps k = 0")
      .def_readwrite("shortlist", &S::shortlist, "use of (3.16)")
      .def_readwrite("allowance_rad_s2", &S::allowance_rad_s2, "a_allowance of (3.16) (rad/s^2)")
      .def_readwrite("margin_weight", &S::margin_weight, "Shortlist.Margin: weight of max|a_B| / f_B beside Z (rad/s)")
      .def_readwrite("tie_break", &S::tie_break, "weight of the two arms' speeds beside Z (3.8)")
      .def_readwrite("braking_check", &S::braking_check, "drop children whose joints can no longer stop in time")
      .def_readwrite("hold_segments", &S::hold_segments,
                     "extra segments after the trajectory in which the arms may come to rest")
      .def_readwrite("min_sin_beta", &S::min_sin_beta,
                     "smallest |sin(beta)| allowed on either arm (singularity margin)")
      .def_readwrite("node_budget", &S::node_budget, "most children generated before giving up")
      .def_readwrite("time_budget_s", &S::time_budget_s, "most wall time before giving up (s)")
      .def_readwrite("progress", &S::progress,
                     "called now and then with (deepest level, levels needed, nodes); or None")
      .def("validate", &S::validate, "Raise InputError for a non-positive or inconsistent parameter");

  py::class_<CoopSearchStats>(m, "CoopSearchStats", "Counters of the state tree (Fig. 3.4)")
      .def_readonly("nodes_generated", &CoopSearchStats::nodes_generated, "children appended to the tree")
      .def_readonly("nodes_deleted", &CoopSearchStats::nodes_deleted, "nodes deleted for having no children (3.4.3 c)")
      .def_readonly("fold_backs", &CoopSearchStats::fold_backs, "moves to the parent level after a level ran empty")
      .def_readonly("expansions", &CoopSearchStats::expansions, "nodes whose children were generated")
      .def_readonly("candidates", &CoopSearchStats::candidates, "candidates evaluated (grid points times expansions)")
      .def_readonly("shortlisted_out", &CoopSearchStats::shortlisted_out,
                    "feasible candidates the shortlisting dropped or moved back")
      .def_readonly("deepest_level", &CoopSearchStats::deepest_level, "deepest level reached (knots after the lead-in)")
      .def_readonly("levels_needed", &CoopSearchStats::levels_needed, "levels of the shortest complete plan")
      .def_readonly("search_time_s", &CoopSearchStats::search_time_s, "wall time of the search (s)")
      .def_readonly("pruned_by_bound", &CoopSearchStats::pruned_by_bound,
                    "nodes cut unexpanded because the acceleration bound proves they have no completion")
      .def_readonly("pruned_as_explored", &CoopSearchStats::pruned_as_explored,
                    "children cut because an earlier path reached the same state and found no completion");

  py::class_<CoopHold>(m, "CoopHold", "The hold segments after the cooperative trajectory, and why they were needed")
      .def_readonly("segments", &CoopHold::segments, "hold segments used, each of T")
      .def_readonly("end_speed_a_rad_s", &CoopHold::end_speed_a_rad_s,
                    "largest joint speed of robot A at the knot where the trajectory ends (rad/s)")
      .def_readonly("end_speed_b_rad_s", &CoopHold::end_speed_b_rad_s, "same for robot B (rad/s)")
      .def_readonly("stop_speed_a_rad_s", &CoopHold::stop_speed_a_rad_s,
                    "largest joint speed robot A stops from in one segment, f_A T (rad/s)")
      .def_readonly("stop_speed_b_rad_s", &CoopHold::stop_speed_b_rad_s, "same for robot B (rad/s)")
      .def_readonly("reason", &CoopHold::reason, "one sentence saying whether and why the arms hold the end point");

  using R = CoopSearchResult;
  py::class_<R>(m, "CoopSearchResult",
                "The knot-level plan: joint positions of both arms at every knot, lead-in included")
      .def_readonly("knots_a", &R::knots_a, "robot A (alpha, beta) per knot, rows 0 and 1 equal (lead-in) (rad)")
      .def_readonly("knots_b", &R::knots_b, "robot B (alpha, beta) per knot (rad)")
      .def_readonly("objective", &R::objective, "cooperative objective per knot, locus frame (m)")
      .def_readonly("hold_segments_used", &R::hold_segments_used, "extra segments the arms needed to come to rest")
      .def_readonly("fairness_rad_s", &R::fairness_rad_s,
                    "Z of (3.8) on the whole plan: |max speed of A - max speed of B|")
      .def_readonly("mean_segment_z_rad_s", &R::mean_segment_z_rad_s, "Z of (3.8) per segment, averaged")
      .def_readonly("max_speed_a_rad_s", &R::max_speed_a_rad_s, "largest joint speed of A at knot level (rad/s)")
      .def_readonly("max_speed_b_rad_s", &R::max_speed_b_rad_s, "largest joint speed of B at knot level (rad/s)")
      .def_readonly("max_knot_accel_a", &R::max_knot_accel_a,
                    "largest |second difference| / T^2 per joint of A, final stop included")
      .def_readonly("max_knot_accel_b", &R::max_knot_accel_b, "same for B")
      .def_readonly("single_accel_a", &R::single_accel_a,
                    "knot-level joint accelerations of A doing the task alone (per knot)")
      .def_readonly("single_accel_b", &R::single_accel_b, "same for B alone")
      .def_readonly("hold", &R::hold, "the hold segments and why they were needed")
      .def_readonly("stats", &R::stats, "tree statistics");

  py::class_<CoopPlanInput>(m, "CoopPlanInput",
                            "Everything the cooperative planner needs besides the locus (plain data)")
      .def(py::init<>(),
           "Defaults of Table 3.1 and the assumed servo: vmax 0.035 m/s, amax 0.08 m/s^2, Ts 2 ms, Kp 30, Kv 120")
      .def_readwrite("search", &CoopPlanInput::search, "arms, limits f, start, T, grid, shortlisting, budgets")
      .def_readwrite("vmax_m_s", &CoopPlanInput::vmax_m_s, "cooperative speed limit (3.5) (m/s)")
      .def_readwrite("amax_m_s2", &CoopPlanInput::amax_m_s2, "cooperative acceleration limit (3.6) (m/s^2)")
      .def_readwrite("sample_time_s", &CoopPlanInput::sample_time_s, "sampling time Ts of the fine level (s)")
      .def_readwrite("kp_per_s", &CoopPlanInput::kp_per_s, "servo position gain Kp of (3.9) (1/s), assumed")
      .def_readwrite("kv_per_s", &CoopPlanInput::kv_per_s, "servo velocity gain Kv of (3.9) (1/s), assumed")
      .def_readwrite("saturation_factor", &CoopPlanInput::saturation_factor,
                     "the servo saturates at this multiple of each arm's f (1: the joint_accel_limit itself)")
      .def_readwrite("baselines", &CoopPlanInput::baselines,
                     "also plan the single-arm baselines and the equal-time comparison")
      .def_readwrite("objective_tolerance_m", &CoopPlanInput::objective_tolerance_m,
                     "largest |relative motion - objective| allowed on the samples (m)")
      .def("validate", &CoopPlanInput::validate, "Raise InputError for a non-positive parameter");

  py::class_<MonoComparison>(m, "MonoComparison", "The single-arm side of Table 3.2 for one arm")
      .def_readonly("knot_rule", &MonoComparison::knot_rule,
                    "minimum time with knot-level f and the same lead-in and quartic (thesis discipline)")
      .def_readonly("sampled_rule", &MonoComparison::sampled_rule, "minimum time with the true bound 3f on the samples")
      .def_readonly("knot_rule_max_knot_accel", &MonoComparison::knot_rule_max_knot_accel,
                    "knot-level |second difference| / T^2 of knot_rule, per joint (rad/s^2)");

  py::class_<CoopPlan>(m, "CoopPlan",
                       "The cooperative plan at the sampling time, with its simulation and its baselines")
      .def_readonly("search", &CoopPlan::search, "knot-level plan and tree statistics")
      .def_readonly("time_law_s", &CoopPlan::time_law_s, "duration of the cooperative trapezoid alone (s)")
      .def_readonly("duration_s", &CoopPlan::duration_s, "plan duration: lead-in, segments, hold segments (s)")
      .def_readonly("t_s", &CoopPlan::t_s, "sample times (s)")
      .def_readonly("q", &CoopPlan::q, "alpha_a, beta_a, alpha_b, beta_b per sample (rad)")
      .def_readonly("pa", &CoopPlan::pa, "robot A's end effector per sample, common frame (m)")
      .def_readonly("pb", &CoopPlan::pb, "robot B's end effector per sample, common frame (m)")
      .def_readonly("pc", &CoopPlan::pc, "relative motion x0 + (pa - pa(0)) - (pb - pb(0)) per sample (m)")
      .def_readonly("objective", &CoopPlan::objective,
                    "the objective cooperative trajectory per sample, locus frame (m)")
      .def_readonly("max_joint_accel", &CoopPlan::max_joint_accel,
                    "largest sampled |second difference| / Ts^2 per joint (rad/s^2)")
      .def_readonly("max_objective_err_m", &CoopPlan::max_objective_err_m,
                    "largest |pc - objective| on the samples (m)")
      .def_readonly("max_path_distance_m", &CoopPlan::max_path_distance_m, "largest distance of pc from the locus (m)")
      .def_readonly("objective_tolerance_m", &CoopPlan::objective_tolerance_m,
                    "the tolerance max_objective_err_m was held to (m)")
      .def_readonly("q_sim", &CoopPlan::q_sim, "joint outputs of (3.9) with saturation (rad)")
      .def_readonly("pc_sim", &CoopPlan::pc_sim, "simulated relative motion (m)")
      .def_readonly("coop_err_x_m", &CoopPlan::coop_err_x_m, "largest simulated |X error| against the objective (m)")
      .def_readonly("coop_err_y_m", &CoopPlan::coop_err_y_m, "largest simulated |Y error| against the objective (m)")
      .def_readonly("single_q", &CoopPlan::single_q,
                    "robot A alone on the same time law (equal time), quartic samples (rad)")
      .def_readonly("single_p_sim", &CoopPlan::single_p_sim,
                    "its simulated end effector, mapped to the locus frame (m)")
      .def_readonly("single_max_joint_accel", &CoopPlan::single_max_joint_accel,
                    "sampled |joint acceleration| of the equal-time single arm (rad/s^2)")
      .def_readonly("single_err_x_m", &CoopPlan::single_err_x_m,
                    "largest simulated |X error| of the equal-time single arm (m)")
      .def_readonly("single_err_y_m", &CoopPlan::single_err_y_m,
                    "largest simulated |Y error| of the equal-time single arm (m)")
      .def_readonly("mono_a", &CoopPlan::mono_a, "robot A alone at minimum time")
      .def_readonly("mono_b", &CoopPlan::mono_b, "robot B alone at minimum time")
      .def_readonly("thesis_a", &CoopPlan::thesis_a,
                    "Appendix E for robot A, bound 3f on the samples, bisection on the accelerating side")
      .def_readonly("thesis_a_plain", &CoopPlan::thesis_a_plain,
                    "the same with the plain bisection that treats the index as increasing")
      .def_readonly("has_baselines", &CoopPlan::has_baselines,
                    "the single-arm baselines and the equal-time comparison were planned")
      .def_readonly("planning_time_s", &CoopPlan::planning_time_s, "search plus fine level (s)")
      .def_readonly("total_time_s", &CoopPlan::total_time_s, "everything including simulations and baselines (s)");

  m.def("plan_coop", &plan_cooperative, py::arg("locus"), py::arg("input"),
        "Plan the cooperative trajectory of Chapter 3 along a locus (raises InputError or NoSolutionError)");
}

}  // namespace servotraj::bindings
