#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/time_optimal.hpp"
#include "servotraj/time_optimal_bound.hpp"

using namespace servotraj;
using Eigen::Vector2d;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

// The grid of the mintime certificate (L / 2000, intervals turning by at most 2 mrad) and the
// tolerance it states there: the bound lies at most this far below the converged limit.
constexpr double kPer = 2000.0, kTurn = 2e-3, kTight = 5e-4;
// On a clothoid the speed limit also moves with the curvature's change, not only with the turn.
constexpr double kTightClothoid = 1e-3;

// A random locus of lines, tangent arcs and clothoids (smooth joints and sharp corners mixed).
Locus random_locus(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Locus l(Vector2d(U(rng) * 0.01, U(rng) * 0.01));
  double heading = U(rng) * 2 * kPi;
  const int pieces = 1 + static_cast<int>(U(rng) * 5);
  for (int p = 0; p < pieces; ++p) {
    const double kind = U(rng);
    if (U(rng) < 0.25) heading += (U(rng) - 0.5) * 2.0;  // a corner (or a small kink)
    if (kind < 0.35) {
      const double len = 0.005 + 0.05 * U(rng);
      const Vector2d end = l.end() + len * Vector2d(std::cos(heading), std::sin(heading));
      l.line_to(end);
    } else if (kind < 0.75) {
      const double r = 0.003 + 0.03 * U(rng), sweep = (U(rng) < 0.5 ? -1 : 1) * (0.3 + 3.0 * U(rng));
      // The centre on the left (ccw) or right (cw) of the current heading.
      const Vector2d left(-std::sin(heading), std::cos(heading));
      l.arc(l.end() + (sweep > 0 ? r : -r) * left, sweep);
      heading += sweep;
    } else {
      const double k0 = (U(rng) - 0.5) * 200.0, rate = (U(rng) - 0.5) * 2e4, len = 0.005 + 0.03 * U(rng);
      l.append_segment(make_clothoid(l.end(), heading, k0, rate, len));
      heading += k0 * len + 0.5 * rate * len * len;
    }
  }
  return l;
}

}  // namespace

TEST_CASE(
    "the one-grid bound lies below the converged limit and within 0.05% of it (0.1% with clothoids) on random loci") {
  // Lines, arcs of 3-33 mm and clothoids up to 450 /m, corners, unequal axes, speed boxes, feeds.
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int checked = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    const Locus locus = random_locus(rng);
    PathLimits lim;
    lim.amax_m_s2 = Vector2d(0.5 + 2.0 * U(rng), 0.5 + 2.0 * U(rng));  // unequal axes (two robots' sums)
    if (U(rng) < 0.4) lim.vmax_m_s = Vector2d(0.05 + 0.2 * U(rng), U(rng) < 0.5 ? kInf : 0.05 + 0.2 * U(rng));
    if (U(rng) < 0.4)
      for (std::size_t k = 0; k < locus.segment_count(); ++k)
        lim.segment_max_speed_m_s.push_back(U(rng) < 0.3 ? kInf : 0.03 + 0.2 * U(rng));
    const TimeOptimalLimit ref = time_optimal_limit(locus, lim, 1e-6);
    const TimeOptimalLowerBound b = time_optimal_lower_bound(locus, lim, locus.length() / kPer, kTurn);
    CAPTURE(trial);
    CAPTURE(ref.limit_s);
    CAPTURE(b.lower_s);
    // The bound is a proof; the reference is converged to some 1e-6 (its own error, both signs).
    CHECK(b.lower_s <= ref.limit_s * (1.0 + 5e-6));
    CHECK(b.lower_s <= ref.finest_s);
    bool clothoid = false;
    for (std::size_t k = 0; k < locus.segment_count(); ++k)
      clothoid = clothoid || locus.segment(k).kind == SegmentKind::Clothoid;
    CHECK(b.lower_s >= ref.limit_s * (1.0 - (clothoid ? kTightClothoid : kTight)));
    worst = std::max(worst, 1.0 - b.lower_s / ref.limit_s);
    ++checked;
  }
  CHECK(checked == 40);
  MESSAGE("largest relative gap below the limit: " << worst);
}

TEST_CASE("the bound on the thesis's S and V, a circle and a rounded rectangle, one and two robots") {
  const double amax = 1.0;
  std::vector<Locus> loci = {make_s_locus(), make_v_locus(), make_circle(Vector2d::Zero(), 0.02),
                             make_rounded_rectangle(0.1, 0.05, 0.01)};
  for (const Locus& locus : loci) {
    for (double robots : {1.0, 2.0}) {
      PathLimits lim;
      lim.amax_m_s2 = Vector2d::Constant(robots * amax);
      const TimeOptimalLimit ref = time_optimal_limit(locus, lim, 1e-6);
      double prev_gap = 1.0;
      for (double turn : {4e-3, 2e-3, 1e-3}) {
        const TimeOptimalLowerBound b = time_optimal_lower_bound(locus, lim, locus.length() / kPer, turn);
        CAPTURE(turn);
        CHECK(b.lower_s <= ref.limit_s * (1.0 + 5e-6));
        // First order in the angle: within kTight at the certificate's 2 mrad, and tighter below it.
        const double gap = 1.0 - b.lower_s / ref.limit_s;
        if (turn <= kTurn) CHECK(gap <= kTight);
        CHECK(gap < prev_gap);
        prev_gap = gap;
      }
    }
  }
}

TEST_CASE("lines take two intervals each, and the bound along them is exact") {
  // The V: two lines and a fillet; its lines' intervals do not depend on the step.
  const Locus v = make_v_locus();
  PathLimits lim;
  const TimeOptimalLowerBound a = time_optimal_lower_bound(v, lim, v.length() / 2000.0, 2e-3);
  const TimeOptimalLowerBound b = time_optimal_lower_bound(v, lim, v.length() / 2000.0, 1e-3);
  // Only the fillet's intervals double (to rounding up of its count).
  CHECK(b.intervals - 4 <= 2 * (a.intervals - 4));
  CHECK(b.intervals - 4 + 2 >= 2 * (a.intervals - 4));
  CHECK(a.grid_step_m <= v.length() / 2000.0);  // the fillet's interval, not half a leg
  Locus two(Vector2d::Zero());
  two.line_to(Vector2d(0.02, 0.01)).line_to(Vector2d(0.05, 0.025));  // collinear pieces: one trapezoid
  const double exact =
      rest_to_rest_line_time(make_polyline({Vector2d::Zero(), Vector2d(0.05, 0.025)}).segment(0), lim, kInf);
  const TimeOptimalLowerBound t = time_optimal_lower_bound(two, lim, 1.0);
  CHECK(t.lower_s == doctest::Approx(exact).epsilon(1e-10));
  CHECK(t.lower_s <= exact);
  CHECK(t.grid_step_m == doctest::Approx(two.segment(1).length_m / 2.0));  // lines only: the longest one's half
}

TEST_CASE("on a line the bound approaches the closed-form trapezoid from below") {
  Locus line(Vector2d::Zero());
  line.line_to(Vector2d(0.03, 0.04));
  PathLimits lim;
  lim.amax_m_s2 = Vector2d(1.0, 2.0);
  lim.vmax_m_s = Vector2d(0.08, kInf);
  const double exact = rest_to_rest_line_time(line.segment(0), lim, kInf);
  const TimeOptimalLowerBound b = time_optimal_lower_bound(line, lim, line.length() / 4000.0);
  CHECK(b.lower_s <= exact);
  CHECK(b.lower_s == doctest::Approx(exact).epsilon(1e-10));  // exact along a line
}

TEST_CASE("a sharp corner is passed at rest by the bound too") {
  Locus corner(Vector2d::Zero());
  corner.line_to(Vector2d(0.05, 0.0)).line_to(Vector2d(0.05, 0.05));
  PathLimits lim;
  const double one = rest_to_rest_line_time(corner.segment(0), lim, kInf);
  const TimeOptimalLowerBound b = time_optimal_lower_bound(corner, lim, corner.length() / 4000.0);
  CHECK(b.lower_s <= 2.0 * one);
  CHECK(b.lower_s == doctest::Approx(2.0 * one).epsilon(1e-10));
}

TEST_CASE("the bound refuses bad limits, steps and caps naming them") {
  const Locus s = make_s_locus();
  PathLimits lim;
  CHECK_THROWS_AS(time_optimal_lower_bound(s, lim, 0.0), InvalidInput);
  CHECK_THROWS_AS(time_optimal_lower_bound(s, lim, 1e-4, 0.0), InvalidInput);
  lim.amax_m_s2 = Vector2d(-1.0, 1.0);
  CHECK_THROWS_AS(time_optimal_lower_bound(s, lim, 1e-4), InvalidInput);
  lim = PathLimits{};
  lim.segment_max_speed_m_s = {0.1};
  CHECK_THROWS_AS(time_optimal_lower_bound(s, lim, 1e-4), InvalidInput);
  lim.segment_max_speed_m_s = {0.1, 0.0};  // a segment at rest: no motion through it
  CHECK_THROWS_AS(time_optimal_lower_bound(s, lim, 1e-4), NoSolution);
}

TEST_CASE("the bound holds one segment's relaxed rows at a time, not the whole grid's (cert-mem)") {
  // Regression (wild sweep): LinuxCNC's zigzag test program blends 2 mm legs with hairpin arcs, each
  // some 1 600 intervals at 2 mrad whatever its length; every interval's rows were kept for the whole
  // solve (161 bytes each): 1 GB for a 16 s plan. Now only the largest segment's are held at once.
  Locus zigzag(Vector2d::Zero());
  const double r = 1e-4;
  for (int leg = 0; leg < 40; ++leg) {
    const double dir = leg % 2 == 0 ? 1.0 : -1.0, y = 2.0 * r * leg;
    zigzag.line_to(Vector2d(dir > 0 ? 0.002 : 0.0, y));
    zigzag.arc(Vector2d(dir > 0 ? 0.002 : 0.0, y + r), dir * kPi);  // the hairpin: ccw at the right end
  }
  PathLimits lim;
  const TimeOptimalLowerBound b = time_optimal_lower_bound(zigzag, lim, zigzag.length() / kPer, kTurn);
  CHECK(b.held_intervals == static_cast<std::size_t>(std::ceil(kPi / kTurn)));  // one hairpin's
  CHECK(b.intervals >= 40 * b.held_intervals);
  CHECK(b.lower_s > 0.0);
  CHECK(b.lower_s < kInf);
}

TEST_CASE("a small grid keeps every interval's rows for both passes: the same bound as building them per segment") {
  // perf-call: the forward pass built every segment's rows again (the same doubles), a third of the
  // certificate's bound on the thesis's loci. Now a grid of at most kLowerBoundKeepAllIntervals keeps
  // them from the backward pass; the bound must be the same double as the per-segment build's.
  std::mt19937 rng(20261217);
  std::vector<Locus> loci{make_s_locus(0.01), make_v_locus(), make_circle(Vector2d::Zero(), 0.02),
                          make_rounded_rectangle(0.10, 0.05, 0.01)};
  for (int i = 0; i < 40; ++i) loci.push_back(random_locus(rng));
  PathLimits lim;
  PathLimits capped;
  capped.vmax_m_s = Vector2d(0.3, 0.2);
  int kept = 0;
  for (const Locus& l : loci)
    for (const PathLimits* p : {&lim, &capped})
      for (double per : {500.0, kPer, 4000.0}) {
        detail::set_lower_bound_keep_all_intervals(detail::kLowerBoundKeepAllIntervals);
        const TimeOptimalLowerBound all = time_optimal_lower_bound(l, *p, l.length() / per, kTurn);
        detail::set_lower_bound_keep_all_intervals(0);
        const TimeOptimalLowerBound one = time_optimal_lower_bound(l, *p, l.length() / per, kTurn);
        detail::set_lower_bound_keep_all_intervals(detail::kLowerBoundKeepAllIntervals);
        CHECK(all.lower_s == one.lower_s);
        CHECK(all.intervals == one.intervals);
        if (all.intervals <= detail::kLowerBoundKeepAllIntervals) {
          CHECK(all.held_intervals == all.intervals);
          kept += l.segment_count() > 1 ? 1 : 0;
        }
      }
  CHECK(kept > 100);  // the per-segment build was compared on grids of several segments
}
