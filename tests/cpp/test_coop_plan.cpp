#include <doctest/doctest.h>

#include <cmath>

#include "servotraj/coop_plan.hpp"
#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"

using namespace servotraj;

namespace {

// The default S case of Table 3.1, planned once for the figures below.
const CoopPlan& default_plan() {
  static const CoopPlan p = plan_cooperative(make_s_locus(0.01), CoopPlanInput{});
  return p;
}

// Largest |second difference| / Ts^2 per column, at rest before the first and after the last sample:
// recomputed here so that the test does not trust the planner's own figure.
Eigen::VectorXd sampled_accel(const Eigen::MatrixXd& q, double Ts) {
  Eigen::MatrixXd padded(q.rows() + 2, q.cols());
  padded << q.row(0), q, q.row(q.rows() - 1);
  Eigen::VectorXd m = Eigen::VectorXd::Zero(q.cols());
  for (Eigen::Index k = 1; k + 1 < padded.rows(); ++k)
    m = m.cwiseMax(((padded.row(k + 1) - 2 * padded.row(k) + padded.row(k - 1)).cwiseAbs() / (Ts * Ts)).transpose());
  return m;
}

}  // namespace

TEST_CASE("the default plan lasts 2.8 s: the lead-in and 27 segments of T, no hold segment, 1401 samples") {
  const CoopPlan& p = default_plan();
  CHECK(p.time_law_s == doctest::Approx(2.5 * M_PI * 0.01 / 0.035 + 0.035 / 0.08).epsilon(1e-12));  // 2.6815 s
  CHECK(p.search.knots_a.rows() == 29);  // knot 0, the lead-in's repeat, 27 knots of the trapezoid
  CHECK(p.search.hold_segments_used == 0);
  CHECK(p.duration_s == doctest::Approx(2.8).epsilon(1e-12));
  REQUIRE(p.t_s.size() == 1401);
  CHECK(p.t_s(1) - p.t_s(0) == doctest::Approx(0.002));
  CHECK(p.q.rows() == 1401);
  CHECK(p.q_sim.rows() == 1401);
  CHECK(p.search.stats.fold_backs == 0);
  CHECK(p.search.stats.deepest_level == 27);
  CHECK(p.has_baselines);
}

TEST_CASE("the default plan meets its limits on its samples, recomputed independently") {
  const Locus s = make_s_locus(0.01);
  const CoopPlanInput in;
  const CoopPlan& p = default_plan();
  const double Ts = in.sample_time_s, T = in.search.segment_time_s;
  const Eigen::VectorXd acc = sampled_accel(p.q, Ts);
  CHECK(acc.maxCoeff() <= 3 * 0.3 * (1 + 1e-9));  // (3.24): the quartic keeps the samples within 3f
  CHECK(acc.head(2).maxCoeff() > 0.89);           // and robot A uses it
  CHECK((acc - p.max_joint_accel).cwiseAbs().maxCoeff() < 1e-9);
  // Rest at both ends: after one sample at most 3f Ts of speed.
  const double v_start = (p.q.row(1) - p.q.row(0)).cwiseAbs().maxCoeff() / Ts;
  const double v_end = (p.q.row(p.q.rows() - 1) - p.q.row(p.q.rows() - 2)).cwiseAbs().maxCoeff() / Ts;
  CHECK(v_start <= 3 * 0.3 * Ts * (1 + 1e-9));
  CHECK(v_end <= 3 * 0.3 * Ts * (1 + 1e-9));
  // Own FK and relative motion, against the time law evaluated here.
  const Arm a(in.search.robot_a), b(in.search.robot_b);
  const CoopTimeLaw law{s.length(), in.vmax_m_s, in.amax_m_s2, s.corners()};
  double worst = 0.0;
  for (Eigen::Index k = 0; k < p.q.rows(); ++k) {
    const Eigen::Vector2d pa = a.fk(p.q.block<1, 2>(k, 0).transpose()), pb = b.fk(p.q.block<1, 2>(k, 2).transpose());
    CHECK((pa - p.pa.row(k).transpose()).norm() < 1e-12);
    CHECK((pb - p.pb.row(k).transpose()).norm() < 1e-12);
    const Eigen::Vector2d rel = s.start() + (pa - p.pa.row(0).transpose()) - (pb - p.pb.row(0).transpose());
    worst = std::max(worst, (rel - s.position(law.s_at(p.t_s(k) - T))).norm());
  }
  CHECK(worst < 2e-4);  // the objective tolerance the summary states
  CHECK(worst == doctest::Approx(p.max_objective_err_m).epsilon(1e-9));
  CHECK((p.pc.row(p.pc.rows() - 1).transpose() - s.end()).norm() < 1e-9);
}

TEST_CASE(
    "Table 3.2 baselines on the default: single arm 3.6 s (A) and 4.1 s (B) by the knot rule, 2.352 s and 2.542 s on "
    "the samples") {
  const CoopPlan& p = default_plan();
  CHECK(p.mono_a.knot_rule.duration_s == doctest::Approx(3.6).epsilon(1e-12));
  CHECK(p.mono_b.knot_rule.duration_s == doctest::Approx(4.1).epsilon(1e-12));
  CHECK(p.mono_a.sampled_rule.duration_s == doctest::Approx(2.352).epsilon(1e-12));
  CHECK(p.mono_b.sampled_rule.duration_s == doctest::Approx(2.542).epsilon(1e-12));
  CHECK(sampled_accel(p.mono_b.sampled_rule.q, 0.002).maxCoeff() <= 0.9 * (1 + 1e-9));
  CHECK(sampled_accel(p.mono_a.knot_rule.q, 0.002).maxCoeff() <= 0.9 * (1 + 1e-9));
  CHECK(p.thesis_a.trajectory.duration_s == doctest::Approx(2.36).epsilon(1e-12));
}

TEST_CASE(
    "tracking through (3.9): the pair's simulated error is about 1.2 mm in X and 1.9 mm in Y, the equal-time single "
    "arm's 33 mm and 29 mm") {
  const CoopPlan& p = default_plan();
  CHECK(p.coop_err_x_m == doctest::Approx(1.166e-3).epsilon(1e-3));
  CHECK(p.coop_err_y_m == doctest::Approx(1.903e-3).epsilon(1e-3));
  CHECK(p.single_err_x_m == doctest::Approx(33.22e-3).epsilon(1e-3));
  CHECK(p.single_err_y_m == doctest::Approx(28.98e-3).epsilon(1e-3));
  // The equal-time single arm needs more than 3f, which is why its servo saturates and lags.
  CHECK(p.single_max_joint_accel.maxCoeff() > 2.0);
}

TEST_CASE("without baselines the plan says so and the baseline figures stay empty") {
  CoopPlanInput in;
  in.baselines = false;
  const CoopPlan p = plan_cooperative(make_s_locus(0.01), in);
  CHECK_FALSE(p.has_baselines);
  CHECK(p.mono_a.sampled_rule.t_s.size() == 0);
  CHECK(p.single_q.rows() == 0);
  CHECK(p.duration_s == doctest::Approx(2.8).epsilon(1e-12));
}

TEST_CASE("bad plan parameters are refused with the key's name") {
  const Locus s = make_s_locus(0.01);
  CoopPlanInput in;
  in.sample_time_s = 0.2;  // above T
  CHECK_THROWS_WITH_AS(plan_cooperative(s, in), doctest::Contains("sample_time must not exceed segment_time"),
                       InvalidInput);
  in = CoopPlanInput{};
  in.vmax_m_s = -1.0;
  CHECK_THROWS_WITH_AS(plan_cooperative(s, in), doctest::Contains("[cooperative] vmax"), InvalidInput);
  in = CoopPlanInput{};
  in.kv_per_s = 0.0;
  CHECK_THROWS_WITH_AS(plan_cooperative(s, in), doctest::Contains("[servo] kv"), InvalidInput);
}

TEST_CASE("default S case: knots meet the objective, limits hold at knot level and on the samples") {
  const Locus s = make_s_locus(0.01);
  CoopPlanInput in;
  const CoopPlan p = plan_cooperative(s, in);
  const CoopSearchResult& r = p.search;
  const Arm a(in.search.robot_a), b(in.search.robot_b);
  const Eigen::Vector2d pa0 = a.fk(r.knots_a.row(0).transpose()), pb0 = b.fk(r.knots_b.row(0).transpose());
  for (Eigen::Index k = 0; k < r.knots_a.rows(); ++k) {
    const Eigen::Vector2d rel =
        s.start() + (a.fk(r.knots_a.row(k).transpose()) - pa0) - (b.fk(r.knots_b.row(k).transpose()) - pb0);
    CHECK((rel - r.objective.row(k).transpose()).norm() < 1e-9);
  }
  CHECK(r.max_knot_accel_a.maxCoeff() <= 0.3 * (1 + 1e-9));
  CHECK(r.max_knot_accel_b.maxCoeff() <= 0.3 * (1 + 1e-9));
  CHECK(p.max_joint_accel.maxCoeff() <= 0.9 * (1 + 1e-9));
  CHECK(p.max_objective_err_m < 2e-4);
  CHECK(p.duration_s == doctest::Approx(0.1 * (r.knots_a.rows() - 1)));
  CHECK(p.duration_s < p.mono_a.knot_rule.duration_s);  // the thesis's point, under its discipline
  CHECK(p.mono_a.knot_rule.max_joint_accel.maxCoeff() <= 0.9 * (1 + 1e-9));
  CHECK(p.mono_a.sampled_rule.max_joint_accel.maxCoeff() <= 0.9 * (1 + 1e-9));
  CHECK(p.mono_a.sampled_rule.max_speed_m_s <= 0.035 * (1 + 1e-9));
  CHECK(p.mono_a.knot_rule_max_knot_accel.maxCoeff() <= 0.3 * (1 + 1e-9));
  CHECK(p.thesis_a.max_ratio > 1.0);             // Appendix E taken literally breaks its limit
  CHECK(p.thesis_a_plain.fraction_above > 0.2);  // the plain bisection brakes and bangs: a third of the samples
  CHECK(p.single_err_x_m > 3 * p.coop_err_x_m);
  CHECK(r.stats.nodes_generated > 0);
  CHECK(r.fairness_rad_s < 0.1 * std::max(r.max_speed_a_rad_s, r.max_speed_b_rad_s));
}

TEST_CASE("regression: a trajectory of too many samples is refused before allocating") {
  const Locus s = make_s_locus(0.01);
  CoopPlanInput in;
  in.sample_time_s = 1e-300;
  CHECK_THROWS_WITH_AS(plan_cooperative(s, in), doctest::Contains("[cooperative] sample_time 1e-300 s gives"),
                       InvalidInput);
}

TEST_CASE("regression: a fine level beyond its objective tolerance is refused saying where and why") {
  // Issue 14: vmax 0.045 m/s planned, then failed the independent check with 0.258 mm against 0.2 mm.
  const Locus s = make_s_locus(0.01);
  CoopPlanInput in;
  in.vmax_m_s = 0.045;
  in.baselines = false;
  CHECK_THROWS_WITH_AS(plan_cooperative(s, in), doctest::Contains("strays 0.258 mm from the objective at t = "),
                       NoSolution);
  CHECK_THROWS_WITH_AS(plan_cooperative(s, in), doctest::Contains("more than the 0.2 mm tolerance"), NoSolution);
  in.objective_tolerance_m = 3e-4;  // a looser tolerance accepts the same plan
  const CoopPlan p = plan_cooperative(s, in);
  CHECK(p.max_objective_err_m == doctest::Approx(2.58e-4).epsilon(1e-2));
  CHECK(p.objective_tolerance_m == 3e-4);
  CHECK(p.max_joint_accel.maxCoeff() <= 0.9 * (1 + 1e-9));
}

TEST_CASE("amax 0.16 at vmax 0.035: a verified plan of 3.1 s, 5 of whose segments hold the end point") {
  CoopPlanInput in;
  in.amax_m_s2 = 0.16;
  in.baselines = false;
  const CoopPlan p = plan_cooperative(make_s_locus(0.01), in);
  CHECK(p.duration_s == doctest::Approx(3.1).epsilon(1e-12));
  CHECK(p.search.hold.segments == 5);
  CHECK(p.max_objective_err_m < in.objective_tolerance_m);
  CHECK(sampled_accel(p.q, in.sample_time_s).maxCoeff() <= 0.9 * (1 + 1e-9));
}
