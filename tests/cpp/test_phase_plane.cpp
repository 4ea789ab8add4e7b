#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/phase_plane.hpp"
#include "servotraj/time_optimal.hpp"

using namespace servotraj;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Rest-to-rest time of a straight move of length d at acceleration a and speed cap v (trapezoid).
double trapezoid_s(double d, double a, double v) {
  if (v * v / a >= d) return 2.0 * std::sqrt(d / a);
  return d / v + v / a;
}

PathLimits box(double ax, double ay) {
  PathLimits l;
  l.amax_m_s2 = Eigen::Vector2d(ax, ay);
  return l;
}
}  // namespace

TEST_CASE("phase-plane rows: range, speed limit and backward bound of one axis row") {
  PhaseBounds b;
  b.add({2.0, 1.0, -4.0, 4.0});  // |2 u + x| <= 4
  double lo, hi;
  REQUIRE(b.accel_range(0.0, lo, hi));
  CHECK(lo == doctest::Approx(-2.0));
  CHECK(hi == doctest::Approx(2.0));
  REQUIRE(b.accel_range(2.0, lo, hi));
  CHECK(lo == doctest::Approx(-3.0));
  CHECK(hi == doctest::Approx(1.0));
  CHECK(b.max_squared_speed() == kInf);  // one row: u absorbs any x
  b.add({0.0, 1.0, -1.0, 1.0});          // |x| <= 1 bounds x only
  CHECK_FALSE(b.accel_range(2.0, lo, hi));
  CHECK(b.max_squared_speed() == doctest::Approx(1.0));
  b.cap(0.25);
  CHECK(b.max_squared_speed() == doctest::Approx(0.25));
  PhaseBounds full;
  for (int k = 0; k < PhaseBounds::kMaxRows; ++k) full.add({1.0, 0.0, -1.0, 1.0});
  CHECK_THROWS_AS(full.add({1.0, 0.0, -1.0, 1.0}), InvalidInput);
}

TEST_CASE("unequal axis box: a line along x is limited by ax, along y by ay, a diagonal by the tighter") {
  const double d = 0.1;
  for (auto [to, expect] : {std::pair<Eigen::Vector2d, double>{{d, 0.0}, 2.0 * std::sqrt(d / 2.0)},
                            {{0.0, d}, 2.0 * std::sqrt(d / 0.5)},
                            // along (1, 1)/sqrt2 the y axis binds: s'' <= 0.5 sqrt2
                            {{d, d}, 2.0 * std::sqrt(std::sqrt(2.0) * d / (0.5 * std::sqrt(2.0)))}}) {
    Locus l;
    l.line_to(to);
    const TimeOptimalLimit lim = time_optimal_limit(l, box(2.0, 0.5));
    CHECK(lim.limit_s == doctest::Approx(expect).epsilon(1e-5));
  }
}

TEST_CASE("per-axis velocity box and per-segment speed caps give the trapezoid time") {
  Locus l;
  l.line_to({0.2, 0.0});
  PathLimits lim = box(1.0, 1.0);
  lim.vmax_m_s = Eigen::Vector2d(0.1, kInf);
  CHECK(time_optimal_limit(l, lim).limit_s == doctest::Approx(trapezoid_s(0.2, 1.0, 0.1)).epsilon(1e-5));
  lim.vmax_m_s = Eigen::Vector2d(kInf, kInf);
  lim.segment_max_speed_m_s = {0.05};
  CHECK(time_optimal_limit(l, lim).limit_s == doctest::Approx(trapezoid_s(0.2, 1.0, 0.05)).epsilon(1e-5));
  // Along y the x speed limit does not bind.
  Locus ly;
  ly.line_to({0.0, 0.2});
  lim.segment_max_speed_m_s.clear();
  lim.vmax_m_s = Eigen::Vector2d(0.01, kInf);
  CHECK(time_optimal_limit(ly, lim).limit_s == doctest::Approx(2.0 * std::sqrt(0.2)).epsilon(1e-5));
  // Two collinear segments with different feeds: the slow one is crossed at its feed.
  Locus two;
  two.line_to({0.1, 0.0}).line_to({0.2, 0.0});
  lim.vmax_m_s = Eigen::Vector2d(kInf, kInf);
  lim.segment_max_speed_m_s = {kInf, 0.02};
  const TimeOptimalProfile p = solve_time_optimal(two, lim, 1e-5);
  for (Eigen::Index i = 0; i < p.s_m.size(); ++i)
    if (p.s_m[i] > 0.1) CHECK(p.speed_m_s[i] <= 0.02 * (1 + 1e-12));
  CHECK(p.speed_m_s.maxCoeff() > 0.2);
}

TEST_CASE("equal per-axis limits give the scalar solver's result to the last bit") {
  const Locus s = make_s_locus();
  const TimeOptimalProfile a = solve_time_optimal(s, 2.0, s.length() / 2000.0);
  const TimeOptimalProfile b = solve_time_optimal(s, box(2.0, 2.0), s.length() / 2000.0);
  CHECK(a.duration_s == b.duration_s);
  CHECK((a.speed_m_s - b.speed_m_s).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("regression: thousands of tiny segments with corners between them do not stall the solver") {
  // A short segment with a corner at both ends got one grid interval with rest at both ends:
  // 'time-optimal solver stalled'. CAM polylines of 0.05-1.5 mm pieces, and pieces below a micrometre.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> len(5e-5, 1.5e-3), turn(-0.6, 0.6);
  std::vector<Eigen::Vector2d> pts{{0.0, 0.0}};
  double heading = 0.0;
  for (int k = 0; k < 4000; ++k) {
    heading += turn(rng);
    const double d = k % 97 == 0 ? 3e-7 : len(rng);
    pts.push_back(pts.back() + d * Eigen::Vector2d(std::cos(heading), std::sin(heading)));
  }
  const Locus l = make_polyline(pts);
  REQUIRE(l.corners().size() > 3000);
  const TimeOptimalProfile p = solve_time_optimal(l, 1.0, l.length() / 2000.0);
  CHECK(std::isfinite(p.duration_s));
  // Every corner is a node at rest.
  for (double c : l.corners()) {
    const auto* b = p.s_m.data();
    const auto k = std::lower_bound(b, b + p.s_m.size(), c - 1e-12) - b;
    CHECK(p.speed_m_s[k] == 0.0);
  }
  const TimeOptimalLimit lim = time_optimal_limit(l, 1.0);
  CHECK(lim.limit_s <= p.duration_s);
  CHECK(lim.limit_s > 0.0);
}

TEST_CASE("a micrometre arc between two lines is solved") {
  Locus l;
  l.line_to({0.01, 0.0});
  l.arc({0.01, 2e-6}, 3.14159265358979323846 / 2);  // radius 2 um, tangent to both lines
  l.line_to({0.01 + 2e-6, 0.02});
  REQUIRE(l.corners().empty());
  const TimeOptimalLimit lim = time_optimal_limit(l, 1.0);
  CHECK(std::isfinite(lim.limit_s));
  // Through the arc at its curvature limit sqrt(sqrt2 a r): almost a stop, so close to two stops.
  CHECK(lim.limit_s == doctest::Approx(2.0 * std::sqrt(0.01) + 2.0 * std::sqrt(0.02 - 2e-6)).epsilon(2e-3));
}

namespace {
// The Cartesian bounds of an axis box with a speed cap on every segment, as time_optimal builds them.
struct BoxBounds {
  AxisAccelBound accel;
  SegmentSpeedBound caps;
  std::vector<const PathBound*> list;
  BoxBounds(const Locus& locus, double a, double v)
      : accel(Eigen::Vector2d(a, 1.5 * a)), caps(locus, std::vector<double>(locus.segment_count(), v)) {
    list = {&accel, &caps};
  }
};

bool same_rows(const std::vector<PhaseRow>& x, const std::vector<PhaseRow>& y) {
  if (x.size() != y.size()) return false;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i].a != y[i].a || x[i].b != y[i].b || x[i].lo != y[i].lo || x[i].hi != y[i].hi) return false;
  return true;
}
}  // namespace

TEST_CASE("a grid built on a coarser grid's nodes is the grid built afresh, to the bit") {
  Locus rect = make_rounded_rectangle(0.10, 0.05, 0.01);
  for (const Locus& locus : {make_s_locus(), make_v_locus(), rect}) {
    const BoxBounds b(locus, 1.0, 0.3);
    const double step = locus.length() / 2000.0;
    const PathGrid coarse = make_path_grid(locus, step, b.list);
    const PathGrid fresh = make_path_grid(locus, step / 2.0, b.list);
    const PathGrid reused = make_path_grid(locus, step / 2.0, b.list, 2, 1e-9, &coarse);
    REQUIRE(fresh.rows.size() == 2 * fresh.u.size());  // the rows are kept
    CHECK(reused.grid.s == fresh.grid.s);
    CHECK(reused.grid.h == fresh.grid.h);
    CHECK(reused.grid.x_cap == fresh.grid.x_cap);
    CHECK(reused.u == fresh.u);
    CHECK(same_rows(reused.rows, fresh.rows));
    // A grid not twice as fine shares no segment's nodes that way and is evaluated afresh.
    const PathGrid other = make_path_grid(locus, step / 3.0, b.list, 2, 1e-9, &coarse);
    CHECK(other.grid.x_cap == make_path_grid(locus, step / 3.0, b.list).grid.x_cap);
  }
}

namespace {
// A bound that adds what `inner` adds but does not say it is the same along lines: the grid then
// evaluates it at every node of a line.
struct EveryNode : PathBound {
  const PathBound& inner;
  explicit EveryNode(const PathBound& b) : inner(b) {}
  void add(const Locus& locus, std::size_t k, double u, PhaseBounds& out) const override {
    inner.add(locus, k, u, out);
  }
};
}  // namespace

TEST_CASE("a line's bounds evaluated once give the grid evaluated at every node, to the bit") {
  Locus rect = make_rounded_rectangle(0.10, 0.05, 0.01);
  Locus skew = make_polyline({{0.0, 0.0}, {0.031, 0.017}, {0.05, -0.002}}, 0.004);
  for (const Locus& locus : {make_v_locus(), rect, skew}) {
    const BoxBounds b(locus, 1.0, 0.3);
    const AxisSpeedBound speed(Eigen::Vector2d(0.2, 0.25));
    const EveryNode accel_each(b.accel), caps_each(b.caps), speed_each(speed);
    const std::vector<const PathBound*> once{&b.accel, &b.caps, &speed}, each{&accel_each, &caps_each, &speed_each};
    const double step = locus.length() / 2000.0;
    const PathGrid g1 = make_path_grid(locus, step, once), g2 = make_path_grid(locus, step, each);
    REQUIRE(g1.rows.size() == 2 * g1.u.size());
    CHECK(g1.grid.x_cap == g2.grid.x_cap);
    CHECK(same_rows(g1.rows, g2.rows));
    CHECK(solve_on_path(locus, g1, once).duration_s == solve_on_path(locus, g2, each).duration_s);
  }
}

TEST_CASE("the passes on a grid's kept rows give what the bounds evaluated at every interval give") {
  const Locus s = make_s_locus();
  const BoxBounds b(s, 1.0, 0.3);
  const PathGrid grid = make_path_grid(s, s.length() / 3000.0, b.list);
  REQUIRE(!grid.rows.empty());
  const PhaseProfile kept = solve_on_path(s, grid, b.list);
  const BoundsAt start = [&](std::size_t i, PhaseBounds& out) { grid.bounds_at(s, b.list, i, out); };
  const PhaseProfile evaluated = solve_phase_plane(grid.grid, start, start, PassRule::Exact);
  CHECK(kept.duration_s == evaluated.duration_s);
  CHECK(kept.x == evaluated.x);
}

TEST_CASE("the certificate refined from a kept braking-guide solve is the one refined from its time alone") {
  const Locus s = make_s_locus();
  const PathLimits lim = box(2.0, 2.0);
  const TimeOptimalSolve kept = solve_time_optimal_kept(s, lim, s.length() / 2000.0);
  const TimeOptimalLimit a = refine_time_optimal_limit(s, lim, kept, 1e-4);
  const TimeOptimalLimit b = refine_time_optimal_limit(s, lim, kept.profile.duration_s, s.length() / 2000.0, 1e-4);
  CHECK(a.limit_s == b.limit_s);
  CHECK(a.refinements == b.refinements);
  // Other limits than the kept solve's: its grid is not reused, and the answer is theirs.
  const PathLimits other = box(2.0, 1.0);
  const TimeOptimalLimit c = refine_time_optimal_limit(s, other, kept, 1e-4);
  const TimeOptimalLimit d = refine_time_optimal_limit(s, other, kept.profile.duration_s, s.length() / 2000.0, 1e-4);
  CHECK(c.limit_s == d.limit_s);
}

TEST_CASE("a micrometre arc of a few radians gets intervals of at most kMaxIntervalTurn_rad, and solves") {
  // Regression (program fuzz): a 5 um arc of 3.5 rad after a corner had four intervals of 0.87 rad;
  // their bounds are read at their starts, and the forward pass braked below rest inside one
  // ("time-optimal solver stalled").
  Locus g(Eigen::Vector2d::Zero());
  g.line_to(Eigen::Vector2d(0.0045, 0.0));
  g.arc(Eigen::Vector2d(0.0045 - 5e-6, 0.0), -3.5);
  REQUIRE(g.segment_count() == 2);
  const BoxBounds b(g, 0.5, 0.5);
  const PathGrid grid = make_path_grid(g, 5e-6, b.list);
  std::size_t on_arc = 0;
  for (std::size_t i = 0; i < grid.segment.size(); ++i) on_arc += grid.segment[i] == 1 ? 1 : 0;
  CHECK(on_arc >= static_cast<std::size_t>(std::ceil(3.5 / kMaxIntervalTurn_rad)));
  const TimeOptimalProfile p = solve_time_optimal(g, 0.5, 5e-6, {0.005, 0.005});
  CHECK(std::isfinite(p.duration_s));
  CHECK(p.duration_s > 0.0045 / 0.005);
}

TEST_CASE("path_grid_max_step is the grid's largest interval, to the bit, without the grid") {
  // The certificate beside the plan starts from this step before the guide's grid exists: a
  // different double would only waste that start, but the two must agree wherever a grid is made.
  Locus tiny_arc(Eigen::Vector2d(0.0, 0.0));  // a 5 um arc turning 3 rad: its turn sets the intervals
  tiny_arc.line_to(Eigen::Vector2d(0.01, 0.0));
  tiny_arc.arc(Eigen::Vector2d(0.01, 5e-6 / 3.0), 3.0);
  const AxisAccelBound accel(Eigen::Vector2d(1.0, 2.0));
  const std::vector<const PathBound*> bounds{&accel};
  for (const Locus& l : {make_s_locus(0.01), make_v_locus(), make_circle({0.0, 0.0}, 0.02),
                         make_rounded_rectangle(0.10, 0.05, 0.01), tiny_arc}) {
    for (double div : {3.0, 2000.0, 4000.0, 50000.0}) {
      for (int min_intervals : {1, 2, 5}) {
        const double step = l.length() / div;
        const PathGrid g = make_path_grid(l, step, bounds, min_intervals);
        CHECK(path_grid_max_step(l, step, min_intervals) == g.max_step_m);
        std::size_t n = 0;
        for (std::size_t k = 0; k < l.segment_count(); ++k) n += path_grid_intervals(l.segment(k), step, min_intervals);
        CHECK(n == g.u.size());
      }
    }
  }
}
