#include "servotraj/coop_plan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "servotraj/errors.hpp"
#include "servotraj/interrupt.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/quartic.hpp"

namespace servotraj {

void CoopPlanInput::validate() const {
  require_positive("[cooperative] vmax", vmax_m_s);
  require_positive("[cooperative] amax", amax_m_s2);
  require_positive("[cooperative] sample_time", sample_time_s);
  require_positive("[servo] kp", kp_per_s);
  require_positive("[servo] kv", kv_per_s);
  require_positive("servo saturation factor", saturation_factor);
  require_positive("objective tolerance", objective_tolerance_m);
  require_positive("[cooperative] segment_time", search.segment_time_s);
  if (sample_time_s > search.segment_time_s)
    throw InvalidInput("[cooperative] sample_time must not exceed segment_time");
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Knot-level minimum time of one arm, with the thesis's discipline: the time-optimal trajectory
// under f, stretched to a whole number of segments (stretching by c scales accelerations by 1/c^2),
// sampled at the knots, given the same lead-in and interpolated with the same quartic.
MonoComparison mono_comparison(const Locus& locus, const ArmParams& arm, double f, const CoopPlanInput& in) {
  const double T = in.search.segment_time_s, Ts = in.sample_time_s;
  MonoInput mi;
  mi.arm = arm;
  mi.speed_limit_m_s = in.vmax_m_s;
  mi.start_m = in.search.start_m;
  mi.min_sin_beta = in.search.min_sin_beta;
  MonoComparison out;
  mi.accel_limit_rad_s2 = 3.0 * f;
  mi.sample_time_s = Ts;
  out.sampled_rule = mono_min_time(locus, mi);

  mi.accel_limit_rad_s2 = f;
  const MonoTrajectory fine = mono_min_time(locus, mi);
  const long n_seg = std::max(1L, static_cast<long>(std::ceil(fine.duration_s / T - 1e-9)));
  mi.sample_time_s = fine.duration_s / static_cast<double>(n_seg);
  const MonoTrajectory at_knots = mono_min_time(locus, mi);
  const Eigen::Index nk = at_knots.q.rows();
  Eigen::MatrixXd knots(nk + 1, 2);
  knots.row(0) = at_knots.q.row(0);  // lead-in
  knots.bottomRows(nk) = at_knots.q;
  Eigen::Vector2d ka(0, 0);
  for (Eigen::Index k = 1; k <= nk; ++k) {
    check_interrupt();  // Ctrl-C (interrupt.hpp)
    const Eigen::RowVector2d v1 =
        k < nk ? Eigen::RowVector2d(knots.row(k + 1) - knots.row(k)) : Eigen::RowVector2d::Zero();
    const Eigen::RowVector2d v0 = knots.row(k) - knots.row(k - 1);
    ka = ka.cwiseMax(((v1 - v0) / (T * T)).cwiseAbs().transpose());
  }
  out.knot_rule_max_knot_accel = ka;
  const QuarticSamples qs = interpolate_quartic(knots, T, Ts);
  MonoTrajectory& kr = out.knot_rule;
  kr.t_s = qs.t_s;
  kr.q = qs.q;
  const Arm a(arm);
  kr.p.resize(qs.q.rows(), 2);
  for (Eigen::Index k = 0; k < qs.q.rows(); ++k) kr.p.row(k) = a.fk(qs.q.row(k).transpose()).transpose();
  kr.duration_s = qs.t_s(qs.t_s.size() - 1);
  kr.max_joint_accel = sampled_accel_max(qs.q, Ts);
  for (Eigen::Index k = 1; k < kr.p.rows(); ++k)
    kr.max_speed_m_s = std::max(kr.max_speed_m_s, (kr.p.row(k) - kr.p.row(k - 1)).norm() / Ts);
  kr.limit_scale = at_knots.limit_scale;
  return out;
}

}  // namespace

CoopPlan plan_cooperative(const Locus& locus, const CoopPlanInput& in_raw) {
  in_raw.validate();
  locus.validate();
  const auto t0 = std::chrono::steady_clock::now();
  CoopPlanInput in = in_raw;
  const double T = in.search.segment_time_s, Ts = in.sample_time_s;
  CoopTimeLaw law{locus.length(), in.vmax_m_s, in.amax_m_s2, locus.corners()};
  const double samples = law.duration_s() / Ts;
  if (!(samples <= kMaxCoopSamples)) {
    std::ostringstream m;
    m << "[cooperative] sample_time " << Ts << " s gives " << samples << " samples over the " << law.duration_s()
      << " s trajectory, more than " << kMaxCoopSamples;
    throw InvalidInput(m.str());
  }
  in.search.objective = cooperative_knots(locus, law, T);
  CoopPlan plan;
  plan.time_law_s = law.duration_s();
  plan.search = search_cooperative(in.search);

  // Fine level: the quartic of (3.25) on every joint of both arms.
  const CoopSearchResult& sr = plan.search;
  Eigen::MatrixXd knots(sr.knots_a.rows(), 4);
  knots << sr.knots_a, sr.knots_b;
  const QuarticSamples qs = interpolate_quartic(knots, T, Ts);
  const Arm arm_a(in.search.robot_a), arm_b(in.search.robot_b);
  const Eigen::Index n = qs.q.rows();
  plan.t_s = qs.t_s;
  plan.q = qs.q;
  plan.duration_s = qs.t_s(n - 1);
  plan.pa.resize(n, 2);
  plan.pb.resize(n, 2);
  plan.pc.resize(n, 2);
  plan.objective.resize(n, 2);
  const Eigen::Vector2d x0 = locus.start();
  for (Eigen::Index k = 0; k < n; ++k) {
    check_interrupt();  // Ctrl-C (interrupt.hpp)
    plan.pa.row(k) = arm_a.fk(qs.q.block<1, 2>(k, 0).transpose()).transpose();
    plan.pb.row(k) = arm_b.fk(qs.q.block<1, 2>(k, 2).transpose()).transpose();
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    check_interrupt();  // Ctrl-C (interrupt.hpp)
    plan.pc.row(k) = x0.transpose() + (plan.pa.row(k) - plan.pa.row(0)) - (plan.pb.row(k) - plan.pb.row(0));
    plan.objective.row(k) = locus.position(law.s_at(qs.t_s(k) - T)).transpose();  // after the lead-in
  }
  plan.max_joint_accel = sampled_accel_max(qs.q, Ts);
  plan.planning_time_s = seconds_since(t0);
  Eigen::Index worst = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double e = (plan.pc.row(k) - plan.objective.row(k)).norm();
    if (e > plan.max_objective_err_m) {
      plan.max_objective_err_m = e;
      worst = k;
    }
    plan.max_path_distance_m = std::max(plan.max_path_distance_m, locus.distance_to(plan.pc.row(k).transpose()));
  }
  plan.objective_tolerance_m = in.objective_tolerance_m;
  if (plan.max_objective_err_m > in.objective_tolerance_m) {
    // The knots meet the objective exactly; between them each joint follows its own quartic (3.25),
    // whose chord error grows with the joint accelerations a fast law asks for, times T^2.
    std::ostringstream m;
    m.precision(3);
    m << "[cooperative] the fine level strays " << 1e3 * plan.max_objective_err_m
      << " mm from the objective at t = " << qs.t_s(worst) << " s, more than the " << 1e3 * in.objective_tolerance_m
      << " mm tolerance: the knots meet "
      << "it, but between knots T = " << T << " s apart the joints' quartics (3.25) cut the locus's bends, and "
      << "more so the faster the time law; lower vmax (now " << in.vmax_m_s << " m/s)";
    throw NoSolution(m.str());
  }

  // Tracking: (3.9) per joint, saturating at the arm's joint acceleration limit ("limited torque").
  const double sat = in.saturation_factor;
  JointServoParams sa{in.kp_per_s, in.kv_per_s, sat * in.search.accel_limit_a_rad_s2};
  JointServoParams sb{in.kp_per_s, in.kv_per_s, sat * in.search.accel_limit_b_rad_s2};
  const Eigen::MatrixXd sim_a = simulate_joint_servo(qs.q.leftCols(2), Ts, sa);
  const Eigen::MatrixXd sim_b = simulate_joint_servo(qs.q.rightCols(2), Ts, sb);
  plan.q_sim.resize(n, 4);
  plan.q_sim << sim_a, sim_b;
  plan.pc_sim.resize(n, 2);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Vector2d pa = arm_a.fk(sim_a.row(k).transpose()), pb = arm_b.fk(sim_b.row(k).transpose());
    plan.pc_sim.row(k) = (x0 + (pa - plan.pa.row(0).transpose()) - (pb - plan.pb.row(0).transpose())).transpose();
    const Eigen::Vector2d e = plan.pc_sim.row(k) - plan.objective.row(k);
    plan.coop_err_x_m = std::max(plan.coop_err_x_m, std::abs(e.x()));
    plan.coop_err_y_m = std::max(plan.coop_err_y_m, std::abs(e.y()));
  }

  plan.has_baselines = in.baselines;
  if (in.baselines) {
    // Equal time: robot A alone on the cooperative knots (same lead-in, holds and quartic).
    Eigen::MatrixXd single_knots(sr.objective.rows(), 2);
    for (Eigen::Index k = 0; k < sr.objective.rows(); ++k) {
      const Eigen::Vector2d p = in.search.start_m + (sr.objective.row(k) - sr.objective.row(0)).transpose();
      single_knots.row(k) = arm_a.ik_checked(p, "locus drawn by robot A alone").transpose();
    }
    const QuarticSamples ss = interpolate_quartic(single_knots, T, Ts);
    plan.single_q = ss.q;
    plan.single_max_joint_accel = sampled_accel_max(ss.q, Ts);
    const Eigen::MatrixXd sim_s = simulate_joint_servo(ss.q, Ts, sa);
    plan.single_p_sim.resize(n, 2);
    const Eigen::Vector2d p0 = arm_a.fk(ss.q.row(0).transpose());
    for (Eigen::Index k = 0; k < n; ++k) {
      const Eigen::Vector2d p = x0 + arm_a.fk(sim_s.row(k).transpose()) - p0;
      plan.single_p_sim.row(k) = p.transpose();
      const Eigen::Vector2d e = p - plan.objective.row(k).transpose();
      plan.single_err_x_m = std::max(plan.single_err_x_m, std::abs(e.x()));
      plan.single_err_y_m = std::max(plan.single_err_y_m, std::abs(e.y()));
    }
    plan.mono_a = mono_comparison(locus, in.search.robot_a, in.search.accel_limit_a_rad_s2, in);
    plan.mono_b = mono_comparison(locus, in.search.robot_b, in.search.accel_limit_b_rad_s2, in);
    MonoInput mi;
    mi.arm = in.search.robot_a;
    mi.accel_limit_rad_s2 = 3.0 * in.search.accel_limit_a_rad_s2;
    mi.speed_limit_m_s = in.vmax_m_s;
    mi.sample_time_s = Ts;
    mi.start_m = in.search.start_m;
    plan.thesis_a = mono_thesis_bisection(locus, mi, 0.01, true);
    plan.thesis_a_plain = mono_thesis_bisection(locus, mi, 0.01, false);
  }
  plan.total_time_s = seconds_since(t0);
  return plan;
}

}  // namespace servotraj
