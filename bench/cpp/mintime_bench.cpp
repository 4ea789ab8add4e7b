// Planning time of the minimum-time planner (thesis Ch. 4) and of its braking guide, on the
// benchmark's four loci, one and two robots, T = 2 ms. Prints figures; asserts nothing.
// Usage: mintime_bench [repeats]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "servotraj/locus.hpp"
#include "servotraj/mintime.hpp"
#include "servotraj/time_optimal.hpp"
#include "timing.hpp"

using namespace servotraj;

namespace {

using servotraj::bench::best_ms;

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 10;
  struct Case {
    const char* name;
    Locus locus;
    double amax;
  };
  const Case cases[] = {{"S", make_s_locus(0.01), 1.0},
                        {"V", make_v_locus(), 0.5},
                        {"circle", make_circle({0.0, 0.0}, 0.02), 1.0},
                        {"rrect", make_rounded_rectangle(0.10, 0.05, 0.01), 1.0}};
  for (const Case& c : cases) {
    for (int robots = 1; robots <= 2; ++robots) {
      MintimeInput in;
      in.amax_m_s2 = c.amax;
      in.robots = robots;
      in.sample_time_s = 0.002;
      MintimeResult res;
      const double t_plan = best_ms(reps, [&] { res = plan_mintime(c.locus, in); });
      const double box = c.amax * robots;
      const double t_guide = best_ms(reps, [&] { solve_time_optimal(c.locus, box, c.locus.length() / 4000.0); });
      const TimeOptimalLimit lim = time_optimal_limit(c.locus, box);
      std::printf(
          "%-7s robots %d: plan %7.3f ms (guide solve %6.3f ms), duration %.4f s, limit %.6f s, gap %+.3f%%, "
          "steps %zu, rollout %zu, fold-backs %zu\n",
          c.name, robots, t_plan, t_guide, res.duration_s, lim.limit_s, (res.duration_s / lim.limit_s - 1) * 100,
          res.stats.steps, res.stats.rollout_steps, res.stats.fold_backs);
    }
  }
  return 0;
}
