#include <doctest/doctest.h>

#include <cmath>

#include "servotraj/coop_plan.hpp"
#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/profile.hpp"

using namespace servotraj;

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
