#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "servotraj/coop_plan.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/quartic.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

namespace {
py::dict mono_dict(const MonoTrajectory& t) {
  py::dict d;
  d["t_s"] = t.t_s;
  d["q"] = t.q;
  d["p"] = t.p;
  d["duration_s"] = t.duration_s;
  d["max_joint_accel"] = t.max_joint_accel;
  d["max_speed_m_s"] = t.max_speed_m_s;
  d["limit_scale"] = t.limit_scale;
  return d;
}
}  // namespace

void bind_coop(py::module_& m) {
  py::enum_<Shortlist>(m, "Shortlist", "Use of the shortlisting criterion (3.16)")
      .value("Off", Shortlist::Off, "every feasible candidate becomes a child")
      .value("Prune", Shortlist::Prune, "drop candidates above the single-robot acceleration plus the allowance")
      .value("Order", Shortlist::Order, "keep all, try the shortlisted ones first")
      .value("Margin", Shortlist::Margin, "keep all, rank by Z plus margin_weight times B's used share of f");
  m.def("interpolate_quartic", [](const Eigen::MatrixXd& knots, double T, double Ts) {
          const QuarticSamples s = interpolate_quartic(knots, T, Ts);
          return py::make_tuple(s.t_s, s.q, s.f_max);
        }, py::arg("knots"), py::arg("segment_time_s"), py::arg("sample_time_s"),
        "Quartic minimum-acceleration interpolation (3.25) of knot rows; returns (t, q, f_max)");
  m.def("simulate_joint_servo", [](const Eigen::MatrixXd& ref, double Ts, double kp, double kv, double lim) {
          return simulate_joint_servo(ref, Ts, JointServoParams{kp, kv, lim});
        }, py::arg("reference"), py::arg("sample_time_s"), py::arg("kp"), py::arg("kv"), py::arg("accel_limit"),
        "Second-order servo (3.9) per column, acceleration clamped to accel_limit; returns the outputs");
  m.def("mono_min_time", [](const Locus& locus, const ArmParams& arm, double accel, double speed, double Ts,
                            const Eigen::Vector2d& start) {
          MonoInput in;
          in.arm = arm;
          in.accel_limit_rad_s2 = accel;
          in.speed_limit_m_s = speed;
          in.sample_time_s = Ts;
          in.start_m = start;
          return mono_dict(mono_min_time(locus, in));
        }, py::arg("locus"), py::arg("arm"), py::arg("accel_limit"), py::arg("speed_limit"), py::arg("sample_time_s"),
        py::arg("start_m"), "Single-arm minimum time by forward/backward passes, checked on its samples (App. E)");
  m.def("plan_coop", [](const Locus& locus, const ArmParams& a, const ArmParams& b, double fa, double fb,
                        const Eigen::Vector2d& start, double vmax, double amax, double T, double Ts, int grid,
                        Shortlist shortlist, double allowance, double tie_break, bool braking, int hold, long budget,
                        double time_budget, double margin_weight, double kp, double kv, double saturation, bool baselines,
                        std::function<void(int, int, long)> progress) {
          CoopPlanInput in;
          in.search.robot_a = a;
          in.search.robot_b = b;
          in.search.accel_limit_a_rad_s2 = fa;
          in.search.accel_limit_b_rad_s2 = fb;
          in.search.start_m = start;
          in.search.segment_time_s = T;
          in.search.grid = grid;
          in.search.shortlist = shortlist;
          in.search.allowance_rad_s2 = allowance;
          in.search.tie_break = tie_break;
          in.search.braking_check = braking;
          in.search.hold_segments = hold;
          in.search.node_budget = budget;
          in.search.time_budget_s = time_budget;
          in.search.margin_weight = margin_weight;
          in.search.progress = progress;
          in.vmax_m_s = vmax;
          in.amax_m_s2 = amax;
          in.sample_time_s = Ts;
          in.kp_per_s = kp;
          in.kv_per_s = kv;
          in.saturation_factor = saturation;
          in.baselines = baselines;
          const CoopPlan p = plan_cooperative(locus, in);
          const CoopSearchStats& st = p.search.stats;
          py::dict stats;
          stats["nodes_generated"] = st.nodes_generated;
          stats["nodes_deleted"] = st.nodes_deleted;
          stats["fold_backs"] = st.fold_backs;
          stats["expansions"] = st.expansions;
          stats["candidates"] = st.candidates;
          stats["shortlisted_out"] = st.shortlisted_out;
          stats["deepest_level"] = st.deepest_level;
          stats["levels_needed"] = st.levels_needed;
          stats["search_time_s"] = st.search_time_s;
          py::dict d;
          d["stats"] = stats;
          d["knots_a"] = p.search.knots_a;
          d["knots_b"] = p.search.knots_b;
          d["knot_objective"] = p.search.objective;
          d["hold_segments_used"] = p.search.hold_segments_used;
          d["fairness_rad_s"] = p.search.fairness_rad_s;
          d["mean_segment_z_rad_s"] = p.search.mean_segment_z_rad_s;
          d["max_speed_a_rad_s"] = p.search.max_speed_a_rad_s;
          d["max_speed_b_rad_s"] = p.search.max_speed_b_rad_s;
          d["max_knot_accel_a"] = p.search.max_knot_accel_a;
          d["max_knot_accel_b"] = p.search.max_knot_accel_b;
          d["single_accel_a"] = p.search.single_accel_a;
          d["single_accel_b"] = p.search.single_accel_b;
          d["time_law_s"] = p.time_law_s;
          d["duration_s"] = p.duration_s;
          d["t_s"] = p.t_s;
          d["q"] = p.q;
          d["pa"] = p.pa;
          d["pb"] = p.pb;
          d["pc"] = p.pc;
          d["objective"] = p.objective;
          d["max_joint_accel"] = p.max_joint_accel;
          d["max_objective_err_m"] = p.max_objective_err_m;
          d["max_path_distance_m"] = p.max_path_distance_m;
          d["q_sim"] = p.q_sim;
          d["pc_sim"] = p.pc_sim;
          d["coop_err_x_m"] = p.coop_err_x_m;
          d["coop_err_y_m"] = p.coop_err_y_m;
          d["planning_time_s"] = p.planning_time_s;
          d["total_time_s"] = p.total_time_s;
          if (baselines) {
            d["single_q"] = p.single_q;
            d["single_p_sim"] = p.single_p_sim;
            d["single_max_joint_accel"] = p.single_max_joint_accel;
            d["single_err_x_m"] = p.single_err_x_m;
            d["single_err_y_m"] = p.single_err_y_m;
            for (auto [name, mc] : {std::pair<const char*, const MonoComparison*>{"mono_a", &p.mono_a}, {"mono_b", &p.mono_b}}) {
              py::dict md;
              md["knot_rule"] = mono_dict(mc->knot_rule);
              md["sampled_rule"] = mono_dict(mc->sampled_rule);
              md["knot_rule_max_knot_accel"] = mc->knot_rule_max_knot_accel;
              d[name] = md;
            }
            py::dict th = mono_dict(p.thesis_a.trajectory);
            th["fraction_above"] = p.thesis_a.fraction_above;
            th["max_ratio"] = p.thesis_a.max_ratio;
            th["steps"] = p.thesis_a.steps;
            d["thesis_a"] = th;
            py::dict tp = mono_dict(p.thesis_a_plain.trajectory);
            tp["fraction_above"] = p.thesis_a_plain.fraction_above;
            tp["max_ratio"] = p.thesis_a_plain.max_ratio;
            tp["steps"] = p.thesis_a_plain.steps;
            d["thesis_a_plain"] = tp;
          }
          return d;
        },
        py::arg("locus"), py::arg("robot_a"), py::arg("robot_b"), py::arg("accel_limit_a"), py::arg("accel_limit_b"),
        py::arg("start_m"), py::arg("vmax"), py::arg("amax"), py::arg("segment_time"), py::arg("sample_time"),
        py::arg("grid") = 11, py::arg("shortlist") = Shortlist::Off, py::arg("allowance") = 0.1,
        py::arg("tie_break") = 0.05, py::arg("braking_check") = true, py::arg("hold_segments") = 5,
        py::arg("node_budget") = 2000000, py::arg("time_budget_s") = 20.0, py::arg("margin_weight") = 0.05, py::arg("kp") = 30.0, py::arg("kv") = 120.0,
        py::arg("saturation_factor") = 1.0, py::arg("baselines") = true, py::arg("progress") = nullptr,
        "Plan the cooperative trajectory of Chapter 3 along a locus; returns a dict of arrays and figures");
}

}  // namespace servotraj::bindings
