#include <doctest/doctest.h>

#include <cmath>
#include <tuple>
#include <utility>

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
  in.search.accel_limit_a_rad_s2 = in.search.accel_limit_b_rad_s2 = 0.12;  // below what the S needs: the bound says so
  CHECK_THROWS_WITH_AS(plan_cooperative(s, in), doctest::Contains("no split exists: at knot"), NoSolution);
  in.search.accel_limit_a_rad_s2 = in.search.accel_limit_b_rad_s2 = 0.3;
  in.vmax_m_s = in.amax_m_s2 = 0.08;  // within the bound at the start, but the tree runs empty
  CHECK_THROWS_WITH_AS(plan_cooperative(s, in), doctest::Contains("deepest level"), NoSolution);
  in.vmax_m_s = 0.035;
  in.amax_m_s2 = 0.08;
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

namespace {
CoopSearchInput search_input(double vmax, double amax) {
  const Locus s = make_s_locus(0.01);
  CoopSearchInput in;
  in.objective = cooperative_knots(s, CoopTimeLaw{s.length(), vmax, amax}, in.segment_time_s);
  return in;
}
}  // namespace

TEST_CASE(
    "the acceleration bound holds on the default and on a plan that needs hold segments, and fails where no split "
    "exists") {
  // Feasible cases (planned below and in test_coop_plan) must pass the necessary condition.
  for (auto [vmax, amax] : {std::pair{0.035, 0.08}, {0.045, 0.08}, {0.035, 0.16}}) {
    const CoopReach r = cooperative_reach(search_input(vmax, amax));
    CHECK(r.feasible());
    CHECK(r.knot >= 1);
    CHECK(r.demand_m_s2 > 0.0);
  }
  // Issue 14: vmax 0.06 or 0.08 with amax 0.16 used to exhaust the tree at level 3 after 1.4 s.
  for (double vmax : {0.06, 0.08}) {
    const CoopReach r = cooperative_reach(search_input(vmax, 0.16));
    CHECK_FALSE(r.feasible());
    CHECK(r.knot == 6);
    CHECK(r.demand_m_s2 > 1.1 * r.bound_m_s2);
  }
}

TEST_CASE("regression: a split that does not exist is refused with where and why, not after the budget") {
  // Issue 14: these spent the whole 20 s budget (vmax 0.08, amax 0.08) or ran the tree empty at
  // level 3 (amax 0.16). A node budget far below what the old search used must now be enough.
  for (auto [vmax, amax, what] : {std::tuple{0.06, 0.16, "no split exists: at knot 6 (t = 0.5 s"},
                                  {0.08, 0.16, "no split exists: at knot 6 (t = 0.5 s"},
                                  {0.08, 0.08, "the state tree is exhausted"},
                                  {0.08, 0.08, "the candidates for knot 4 were dropped for: "}}) {
    CoopSearchInput in = search_input(vmax, amax);
    in.node_budget = 5000;
    in.time_budget_s = 1e6;  // the node budget, not the clock, decides (sanitizer builds are slow)
    CHECK_THROWS_WITH_AS(search_cooperative(in), doctest::Contains(what), NoSolution);
  }
}

TEST_CASE("nodes the bound cuts have no completion: the default search is unchanged and cuts nothing") {
  const CoopSearchResult r = search_cooperative(search_input(0.035, 0.08));
  CHECK(r.stats.pruned_by_bound == 0);
  CHECK(r.stats.nodes_generated == 619);  // as before the bound existed
  CHECK(r.stats.fold_backs == 0);
  CHECK(r.knots_a.rows() == 29);
}

TEST_CASE("a state reached again after its subtree ran empty is cut: the same plan from fewer nodes") {
  // vmax 0.045: before the cut the search generated 26210 nodes with 11104 fold-backs.
  const CoopSearchResult r = search_cooperative(search_input(0.045, 0.08));
  CHECK(r.knots_a.rows() == 26);
  CHECK(r.stats.pruned_as_explored > 0);
  CHECK(r.stats.nodes_generated < 20000);
  // The default plan never revisits a dead state.
  CHECK(search_cooperative(search_input(0.035, 0.08)).stats.pruned_as_explored == 0);
}

TEST_CASE("regression: vmax 0.06 amax 0.08 ends with an exhausted tree instead of a spent budget") {
  // Issue 14: 1.4 million nodes and the whole 20 s budget; revisits of dead states made the tree
  // thrash. With them cut it is exhausted after ~156 000 nodes.
  CoopSearchInput in = search_input(0.06, 0.08);
  in.time_budget_s = 1e6;  // the node budget, not the clock, decides (sanitizer builds are slow)
  in.node_budget = 400000;
  CHECK_THROWS_WITH_AS(search_cooperative(in), doctest::Contains("the state tree is exhausted"), NoSolution);
}

TEST_CASE("the hold segments are reported with why: the arms still drift together when the law ends") {
  const CoopSearchResult none = search_cooperative(search_input(0.035, 0.08));
  CHECK(none.hold.segments == 0);
  CHECK(none.hold.end_speed_a_rad_s <= none.hold.stop_speed_a_rad_s);
  CHECK(none.hold.reason.rfind("no hold", 0) == 0);
  // Issue 14: amax 0.16 at vmax 0.035 takes 3.1 s, longer than at amax 0.08, because of 5 holds.
  const CoopSearchResult held = search_cooperative(search_input(0.035, 0.16));
  CHECK(held.hold.segments == 5);
  CHECK(held.hold_segments_used == 5);
  CHECK(held.hold.stop_speed_a_rad_s == doctest::Approx(0.3 * 0.1));
  CHECK(std::max(held.hold.end_speed_a_rad_s, held.hold.end_speed_b_rad_s) > 2 * held.hold.stop_speed_a_rad_s);
  CHECK(held.hold.reason.find("for 5 segments (0.5 s)") != std::string::npos);
  CHECK(held.hold.reason.find("common drift") != std::string::npos);
}
