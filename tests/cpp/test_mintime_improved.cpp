#include <doctest/doctest.h>

#include "servotraj/locus.hpp"
#include "servotraj/mintime.hpp"
#include "servotraj/mintime_improved.hpp"

using namespace servotraj;
using Eigen::Vector2d;

namespace {

// Plans S, V, the circle and the rounded rectangle (1 and 2 robots, at each period) with a
// reference switch on and then off, requires the same samples, duration and fold-backs both ways,
// and hands both results to `more`. Resets the switch whatever happens.
template <class More>
void same_samples_as_reference(void (*set_reference)(bool), std::initializer_list<double> periods_s, More more) {
  struct Reset {
    void (*set)(bool);
    ~Reset() { set(false); }
  } reset{set_reference};
  const Locus s = make_s_locus(0.01), v = make_v_locus(), circle = make_circle(Vector2d::Zero(), 0.02),
              rect = make_rounded_rectangle(0.10, 0.05, 0.01);
  struct Case {
    const Locus* locus;
    double amax;
  };
  for (const Case& c : {Case{&s, 1.0}, Case{&v, 0.5}, Case{&circle, 1.0}, Case{&rect, 1.0}}) {
    for (int robots : {1, 2}) {
      for (double T : periods_s) {
        MintimeInput in;
        in.amax_m_s2 = c.amax;
        in.robots = robots;
        in.sample_time_s = T;
        in.certificate = false;
        set_reference(true);
        const MintimeResult ref = plan_mintime(*c.locus, in);
        set_reference(false);
        const MintimeResult fast = plan_mintime(*c.locus, in);
        CAPTURE(c.locus->length());
        CAPTURE(robots);
        CAPTURE(T);
        REQUIRE(ref.stats.fold_backs > 0);
        REQUIRE(fast.s_m.size() == ref.s_m.size());
        CHECK((fast.s_m.array() == ref.s_m.array()).all());
        CHECK(fast.duration_s == ref.duration_s);
        CHECK(fast.stats.fold_backs == ref.stats.fold_backs);
        more(ref, fast);
      }
    }
  }
}

}  // namespace

// The increment search tries the window's far end after the bisection (only where every midpoint
// passed) instead of before it: the samples must be those of the plain order to the bit, with
// fewer trials.
TEST_CASE("fold-back increment search: far end tried last gives the plain order's samples with fewer trials") {
  same_samples_as_reference(detail::set_reference_increment_search, {0.002, 0.0005},
                            [](const MintimeResult& ref, const MintimeResult& fast) {
                              CHECK(fast.stats.trials < ref.stats.trials);
                              CHECK(fast.stats.rollout_steps < ref.stats.rollout_steps);
                            });
}

// A fold-back whose guessed step back works leaves the trial of the sample after it to the
// increment search, which decides it (an increment at or below that sample's arc length fails)
// on nearly every fold-back: the samples must be those of the plain order (that trial first) to
// the bit, with fewer trials.
TEST_CASE("fold-back step-back search: the next sample's trial left to the increment search gives the same samples") {
  std::size_t ref_trials = 0, fast_trials = 0;
  same_samples_as_reference(detail::set_reference_step_back_search, {0.002, 0.001, 0.0005},
                            [&](const MintimeResult& ref, const MintimeResult& fast) {
                              CHECK(fast.stats.trials <= ref.stats.trials);
                              ref_trials += ref.stats.trials;
                              fast_trials += fast.stats.trials;
                            });
  // 2269 against 2211 when written: the deferred trial is saved on most fold-backs.
  CHECK(fast_trials + 40 < ref_trials);
}
