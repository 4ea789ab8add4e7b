// Planning time and tree statistics of the cooperative planner (thesis Ch. 3), default S case,
// and how the search behaves as f is lowered. Prints figures; asserts nothing.
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "servotraj/coop_plan.hpp"
#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"

using namespace servotraj;

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 20;
  const Locus s = make_s_locus(0.01);
  CoopPlanInput in;
  in.baselines = false;
  double best = 1e9;
  CoopPlan plan;
  for (int r = 0; r < reps; ++r) {
    plan = plan_cooperative(s, in);
    best = std::min(best, plan.planning_time_s);
  }
  std::printf("default S: planning (search + fine level) best of %d: %.3f ms; search %.3f ms\n", reps, best * 1e3,
              plan.search.stats.search_time_s * 1e3);
  std::printf("  duration %.3f s (time law %.4f s, %d hold segments), nodes %ld, deleted %ld, fold-backs %ld\n",
              plan.duration_s, plan.time_law_s, plan.search.hold_segments_used, plan.search.stats.nodes_generated,
              plan.search.stats.nodes_deleted, plan.search.stats.fold_backs);
  std::printf(
      "  sampled max joint accel %.4f %.4f %.4f %.4f (3f = 0.9); dev from objective %.4f mm, from path %.4f mm\n",
      plan.max_joint_accel(0), plan.max_joint_accel(1), plan.max_joint_accel(2), plan.max_joint_accel(3),
      plan.max_objective_err_m * 1e3, plan.max_path_distance_m * 1e3);
  in.baselines = true;
  plan = plan_cooperative(s, in);
  std::printf("  with baselines: total %.1f ms; coop err x %.3f y %.3f mm; single err x %.3f y %.3f mm\n",
              plan.total_time_s * 1e3, plan.coop_err_x_m * 1e3, plan.coop_err_y_m * 1e3, plan.single_err_x_m * 1e3,
              plan.single_err_y_m * 1e3);
  for (double sat : {1.0, 3.0}) {
    CoopPlanInput y;
    y.saturation_factor = sat;
    const CoopPlan p = plan_cooperative(s, y);
    std::printf("  saturation %.0f f: coop err x %.3f y %.3f mm; single err x %.3f y %.3f mm\n", sat,
                p.coop_err_x_m * 1e3, p.coop_err_y_m * 1e3, p.single_err_x_m * 1e3, p.single_err_y_m * 1e3);
  }
  std::printf(
      "  mono A knot rule %.3f s (sampled %.3f), sampled rule %.3f s (%.3f); mono B knot %.3f s, sampled %.3f s\n",
      plan.mono_a.knot_rule.duration_s, plan.mono_a.knot_rule.max_joint_accel.maxCoeff(),
      plan.mono_a.sampled_rule.duration_s, plan.mono_a.sampled_rule.max_joint_accel.maxCoeff(),
      plan.mono_b.knot_rule.duration_s, plan.mono_b.sampled_rule.duration_s);
  std::printf("  thesis bisection A: %.3f s, %.1f%% above, max ratio %.2f\n", plan.thesis_a.trajectory.duration_s,
              100 * plan.thesis_a.fraction_above, plan.thesis_a.max_ratio);
  std::printf("  thesis plain bisection A: %.3f s, %.1f%% above, max ratio %.2f\n",
              plan.thesis_a_plain.trajectory.duration_s, 100 * plan.thesis_a_plain.fraction_above,
              plan.thesis_a_plain.max_ratio);
  std::printf("  fairness %.4f rad/s, max speeds A %.4f B %.4f\n", plan.search.fairness_rad_s,
              plan.search.max_speed_a_rad_s, plan.search.max_speed_b_rad_s);
  for (Shortlist mode : {Shortlist::Off, Shortlist::Prune, Shortlist::Order}) {
    for (double f : {0.3, 0.25, 0.2, 0.18, 0.16, 0.15, 0.14, 0.13}) {
      CoopPlanInput x;
      x.baselines = false;
      x.search.shortlist = mode;
      x.search.accel_limit_a_rad_s2 = x.search.accel_limit_b_rad_s2 = f;
      x.search.node_budget = 300000;
      try {
        const CoopPlan p = plan_cooperative(s, x);
        std::printf("mode %d f %.3f: ok %.2f s, nodes %ld, folds %ld, %.2f ms\n", static_cast<int>(mode), f,
                    p.duration_s, p.search.stats.nodes_generated, p.search.stats.fold_backs,
                    p.search.stats.search_time_s * 1e3);
      } catch (const NoSolution& e) {
        std::printf("mode %d f %.3f: %s\n", static_cast<int>(mode), f, e.what());
      }
    }
  }
  return 0;
}
