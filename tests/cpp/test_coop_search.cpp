#include <doctest/doctest.h>

#include <cmath>

#include "servotraj/coop_plan.hpp"
#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/profile.hpp"

using namespace servotraj;

TEST_CASE("the cooperative trapezoid of Table 3.1 lasts L / vmax + vmax / amax = 2.6815 s") {
  const Locus s = make_s_locus(0.01);
  const CoopTimeLaw law{s.length(), 0.035, 0.08};
  CHECK(law.duration_s() == doctest::Approx(2.5 * M_PI * 0.01 / 0.035 + 0.035 / 0.08).epsilon(1e-12));
  CHECK(law.duration_s() == doctest::Approx(2.6815).epsilon(1e-4));
  CHECK(law.s_at(law.duration_s()) == doctest::Approx(s.length()));
  CHECK(cooperative_knots(s, law, 0.1).size() == 28);
}

TEST_CASE("default S case: knots meet the objective, limits hold at knot level and on the samples") {
  const Locus s = make_s_locus(0.01);
  CoopPlanInput in;
  const CoopPlan p = plan_cooperative(s, in);
  const CoopSearchResult& r = p.search;
  const Arm a(in.search.robot_a), b(in.search.robot_b);
  const Eigen::Vector2d pa0 = a.fk(r.knots_a.row(0).transpose()), pb0 = b.fk(r.knots_b.row(0).transpose());
  for (Eigen::Index k = 0; k < r.knots_a.rows(); ++k) {
    const Eigen::Vector2d rel = s.start() + (a.fk(r.knots_a.row(k).transpose()) - pa0) - (b.fk(r.knots_b.row(k).transpose()) - pb0);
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
  CHECK(p.thesis_a.max_ratio > 1.0);  // Appendix E taken literally breaks its limit
  CHECK(p.thesis_a_plain.fraction_above > 0.2);  // the plain bisection brakes and bangs: a third of the samples
  CHECK(p.single_err_x_m > 3 * p.coop_err_x_m);
  CHECK(r.stats.nodes_generated > 0);
  CHECK(r.fairness_rad_s < 0.1 * std::max(r.max_speed_a_rad_s, r.max_speed_b_rad_s));
}

TEST_CASE("shortlisting changes the node count, and infeasible limits exhaust the tree with how far it got") {
  const Locus s = make_s_locus(0.01);
  CoopPlanInput in;
  in.baselines = false;
  const long off = plan_cooperative(s, in).search.stats.nodes_generated;
  in.search.shortlist = Shortlist::Prune;
  in.search.allowance_rad_s2 = 0.1;
  const long pruned = plan_cooperative(s, in).search.stats.nodes_generated;
  CHECK(pruned < off);
  in.search.shortlist = Shortlist::Off;
  in.search.accel_limit_a_rad_s2 = in.search.accel_limit_b_rad_s2 = 0.12;
  CHECK_THROWS_WITH_AS(plan_cooperative(s, in), doctest::Contains("deepest level"), NoSolution);
  in.search.accel_limit_a_rad_s2 = in.search.accel_limit_b_rad_s2 = 0.3;
  in.search.node_budget = 10;
  CHECK_THROWS_WITH_AS(plan_cooperative(s, in), doctest::Contains("node budget"), NoSolution);
}

TEST_CASE("a start outside a workspace or at a singularity is bad input") {
  const Locus s = make_s_locus(0.01);
  CoopPlanInput in;
  in.search.start_m = {0.25, 0.60};
  CHECK_THROWS_AS(plan_cooperative(s, in), InvalidInput);
  in.search.start_m = {0.0, 0.495};  // robot A stretched out
  CHECK_THROWS_AS(plan_cooperative(s, in), InvalidInput);
}

TEST_CASE("margin ordering rescues a fine grid near the feasibility limit where plain Z ordering thrashes") {
  const Locus s = make_s_locus(0.01);
  CoopPlanInput in;
  in.baselines = false;
  in.search.grid = 21;
  in.search.accel_limit_a_rad_s2 = in.search.accel_limit_b_rad_s2 = 0.18;
  in.search.node_budget = 5000;
  in.search.time_budget_s = 1e6;  // the node budget, not the clock, must decide (sanitizer builds are slow)
  CHECK_THROWS_WITH_AS(plan_cooperative(s, in), doctest::Contains("node budget"), NoSolution);
  in.search.shortlist = Shortlist::Margin;
  const CoopPlan p = plan_cooperative(s, in);
  CHECK(p.search.stats.nodes_generated < 5000);
  CHECK(p.max_joint_accel.maxCoeff() <= 3 * 0.18 * (1 + 1e-9));
}

TEST_CASE("the time law comes to rest at sharp corners: one trapezoid per piece") {
  const Locus l = make_polyline({{0, 0}, {0.02, 0}, {0.02, 0.02}});
  CoopTimeLaw law{l.length(), 0.035, 0.08, l.corners()};
  REQUIRE(law.stops_m.size() == 1);
  const double one = 0.02 / 0.035 + 0.035 / 0.08;  // each 2 cm leg is a full trapezoid
  CHECK(law.duration_s() == doctest::Approx(2 * one));
  CHECK(law.s_at(one) == doctest::Approx(0.02));
  CHECK(law.s_at(one - 1e-3) == doctest::Approx(0.02 - 0.5 * 0.08 * 1e-6));  // braking into the corner
  CHECK(law.s_at(2 * one) == doctest::Approx(0.04));
  CHECK(trapezoid_duration(0.01, 0.035, 0.08) == doctest::Approx(2 * std::sqrt(0.01 / 0.08)));  // triangle
}

TEST_CASE("regression: a trajectory shorter than one segment keeps its end knot") {
  // ceil(total / T - 1e-9) is 0 when total / T is below 1e-9: the end knot used to be lost, and the
  // planner refused with "needs at least two knots".
  const Locus s = make_s_locus(0.01);
  const CoopTimeLaw law{s.length(), 0.035, 0.08};
  const auto knots = cooperative_knots(s, law, 1e300);
  REQUIRE(knots.size() == 2);
  CHECK((knots.back() - s.end()).norm() < 1e-12);
}

TEST_CASE("regression: a trajectory of too many segments or samples is refused before allocating") {
  // vmax = 1e-9 m/s used to build 7.8e8 knots (12 GB) and hang; 1e-300 cast inf to long.
  const Locus s = make_s_locus(0.01);
  for (double vmax : {1e-9, 1e-300}) {
    const CoopTimeLaw law{s.length(), vmax, 0.08};
    CHECK_THROWS_WITH_AS(cooperative_knots(s, law, 0.1), doctest::Contains("more than 100000"), InvalidInput);
  }
  CoopPlanInput in;
  in.sample_time_s = 1e-300;
  CHECK_THROWS_WITH_AS(plan_cooperative(s, in), doctest::Contains("[cooperative] sample_time 1e-300 s gives"),
                       InvalidInput);
}
