#include <doctest/doctest.h>

#include <vector>

#include <chrono>
#include <thread>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <tuple>

#include <Eigen/Geometry>

#include "servotraj/blend.hpp"
#include "servotraj/errors.hpp"
#include "servotraj/interrupt.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/mintime.hpp"
#include "servotraj/time_optimal.hpp"

using namespace servotraj;

namespace {

// Largest |second difference| / (amax T^2) of one robot, the plan padded with its first and last
// sample (at rest before and after); computed here, not by the planner.
double worst_accel_ratio(const Eigen::MatrixX2d& p, double amax, double T) {
  double worst = 0.0;
  const Eigen::Index n = p.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::RowVector2d prev = p.row(i == 0 ? 0 : i - 1), next = p.row(i + 1 == n ? n - 1 : i + 1);
    const Eigen::RowVector2d d2 = next - 2.0 * p.row(i) + prev;
    worst = std::max(worst, d2.cwiseAbs().maxCoeff() / (amax * T * T));
  }
  return worst;
}

double max_deviation(const Locus& l, const MintimeResult& r) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < r.relative_m.rows(); ++i)
    worst = std::max(worst, l.distance_to(r.relative_m.row(i).transpose()));
  return worst;
}

// The S and V cases of Tables 4.1-4.3: one and two robots at the thesis's per-axis limits.
struct TableCase {
  const Locus* locus;
  double amax;
  int robots;
};

std::vector<TableCase> table_cases(const Locus& s, const Locus& v) {
  return {{&s, 1.0, 1}, {&s, 1.0, 2}, {&v, 0.5, 1}, {&v, 0.5, 2}};
}

void check_constraints(const Locus& l, const MintimeInput& in, const MintimeResult& r) {
  const double T = in.sample_time_s;
  CHECK(worst_accel_ratio(r.robot_a_m, in.amax_m_s2, T) <= 1.0 + 1e-9);
  CHECK(worst_accel_ratio(r.robot_b_m, in.amax_m_s2, T) <= 1.0 + 1e-9);
  CHECK(max_deviation(l, r) < 1e-12);
  // Rest at both ends, and the relative motion starts and ends on the locus's ends.
  CHECK((r.relative_m.row(0).transpose() - l.start()).norm() < 1e-15);
  CHECK((r.relative_m.row(r.relative_m.rows() - 1).transpose() - l.end()).norm() < 1e-12);
  CHECK(r.duration_s == doctest::Approx(T * static_cast<double>(r.t_s.size() - 1)));
  if (in.robots == 1) CHECK((r.robot_b_m.rowwise() - r.robot_b_m.row(0)).cwiseAbs().maxCoeff() == 0.0);
}

}  // namespace

TEST_CASE("improved planner: S and V within 0.5% of the time-optimal limit at T = 2 ms, limits met on the samples") {
  const Locus s = make_s_locus(0.01), v = make_v_locus();
  for (const TableCase& c : table_cases(s, v)) {
    MintimeInput in;
    in.amax_m_s2 = c.amax;
    in.robots = c.robots;
    const MintimeResult r = plan_mintime(*c.locus, in);
    const double limit = time_optimal_limit(*c.locus, c.robots == 2 ? 2 * c.amax : c.amax).limit_s;
    CAPTURE(c.robots);
    CAPTURE(r.duration_s);
    CAPTURE(limit);
    CHECK(r.duration_s <= limit * 1.005);
    // The sampled problem is about one sample shorter than the continuous one, no more.
    CHECK(r.duration_s >= limit - 1.5 * in.sample_time_s);
    check_constraints(*c.locus, in, r);
    if (c.robots == 2) {
      for (const double c :
           std::vector<double>(r.contribution_a.data(), r.contribution_a.data() + r.contribution_a.size()))
        if (std::isfinite(c)) CHECK(c == doctest::Approx(0.5).epsilon(1e-6));
    }
  }
}

TEST_CASE("the braking guide keeps the durations and saves fold-backs") {
  // Both robot counts: with one robot and no guide, a trial deceleration on the window's analytic
  // front once passed where the recorded one (polished fronts) failed, and the S and the V then
  // folded back forever (regression); the search is now redone with exact trials.
  const Locus s = make_s_locus(0.01), v = make_v_locus();
  for (const Locus* l : {&s, &v}) {
    for (int robots = 1; robots <= 2; ++robots) {
      MintimeInput guided, plain;
      guided.robots = plain.robots = robots;
      guided.amax_m_s2 = plain.amax_m_s2 = l == &v ? 0.5 : 1.0;
      plain.braking_guide = false;
      const MintimeResult a = plan_mintime(*l, guided), b = plan_mintime(*l, plain);
      CAPTURE(robots);
      CHECK(std::abs(a.duration_s - b.duration_s) <= 1.5 * guided.sample_time_s);
      CHECK(a.stats.fold_backs * 3 < b.stats.fold_backs);
      CHECK(a.stats.steps < b.stats.steps);
      check_constraints(*l, guided, a);
      check_constraints(*l, plain, b);
    }
  }
}

TEST_CASE("two robots take about 1/sqrt(2) of the single-robot time") {
  const Locus s = make_s_locus(0.01);
  MintimeInput one, two;
  one.robots = 1;
  two.robots = 2;
  const double ratio = plan_mintime(s, two).duration_s / plan_mintime(s, one).duration_s;
  CHECK(ratio == doctest::Approx(1.0 / std::sqrt(2.0)).epsilon(0.01));
}

TEST_CASE("improved planner closes in on the limit as T shrinks") {
  const Locus s = make_s_locus(0.01);
  const double limit = time_optimal_limit(s, 2.0).limit_s;
  MintimeInput in;
  in.sample_time_s = 0.002;
  const double gap2 = std::abs(plan_mintime(s, in).duration_s / limit - 1);
  in.sample_time_s = 0.001;
  const double gap1 = std::abs(plan_mintime(s, in).duration_s / limit - 1);
  CHECK(gap1 < gap2);
  CHECK(gap1 < 0.0025);
}

TEST_CASE("thesis variant: limits met on the samples, contributions within (4.15), slower than the limit") {
  const Locus s = make_s_locus(0.01), v = make_v_locus();
  for (const TableCase& c : table_cases(s, v)) {
    MintimeInput in;
    in.amax_m_s2 = c.amax;
    in.robots = c.robots;
    in.variant = MintimeVariant::Thesis;
    const MintimeResult r = plan_mintime(*c.locus, in);
    const double limit = time_optimal_limit(*c.locus, c.robots == 2 ? 2 * c.amax : c.amax).limit_s;
    CAPTURE(c.robots);
    CAPTURE(r.duration_s);
    CHECK(r.duration_s >= limit - 1.5 * in.sample_time_s);
    CHECK(r.duration_s <= 1.5 * limit);
    CHECK(r.stats.fold_backs > 0);
    check_constraints(*c.locus, in, r);
    if (c.robots == 2)
      for (const double c :
           std::vector<double>(r.contribution_a.data(), r.contribution_a.data() + r.contribution_a.size()))
        if (std::isfinite(c)) {
          CHECK(c >= 0.35 - 1e-9);
          CHECK(c <= 0.65 + 1e-9);
        }
  }
}

TEST_CASE("an unfilleted corner is passed at rest, both variants") {
  const Locus l = make_polyline({Eigen::Vector2d(0, 0), Eigen::Vector2d(0.02, 0), Eigen::Vector2d(0.02, 0.02)}, 0.0);
  for (auto variant : {MintimeVariant::Improved, MintimeVariant::Thesis}) {
    MintimeInput in;
    in.variant = variant;
    const MintimeResult r = plan_mintime(l, in);
    CHECK(r.stats.corner_stops == 1);
    check_constraints(l, in, r);
    // The corner sample is held for one period: zero velocity there.
    int holds = 0;
    for (Eigen::Index i = 1; i < r.s_m.size(); ++i)
      if (r.s_m[i] == r.s_m[i - 1] && std::abs(r.s_m[i] - 0.02) < 1e-12) ++holds;
    CHECK(holds == 1);
    // Two rest-to-rest legs along an axis with relative box 2a: 2 * 2 sqrt(0.02 / 2).
    if (variant == MintimeVariant::Improved) CHECK(r.duration_s <= 4 * std::sqrt(0.01) * 1.01);
  }
}

TEST_CASE("a budget too small gives NoSolution saying how far it got") {
  MintimeInput in;
  in.step_budget = 200;
  try {
    plan_mintime(make_s_locus(0.01), in);
    FAIL("expected NoSolution");
  } catch (const NoSolution& e) {
    const std::string msg = e.what();
    CHECK(msg.find("budget") != std::string::npos);
    CHECK(msg.find("got to s =") != std::string::npos);
  }
}

TEST_CASE("bad inputs are refused naming the parameter") {
  const Locus s = make_s_locus(0.01);
  MintimeInput in;
  in.amax_m_s2 = -1;
  CHECK_THROWS_AS(plan_mintime(s, in), InvalidInput);
  in = MintimeInput{};
  in.sample_time_s = std::nan("");
  CHECK_THROWS_AS(plan_mintime(s, in), InvalidInput);
  in = MintimeInput{};
  in.robots = 3;
  CHECK_THROWS_AS(plan_mintime(s, in), InvalidInput);
  in = MintimeInput{};
  in.contribution_min = 0.7;
  CHECK_THROWS_AS(plan_mintime(s, in), InvalidInput);
  CHECK_THROWS_AS(parse_mintime_variant("literal"), InvalidInput);
  CHECK(parse_mintime_variant("thesis") == MintimeVariant::Thesis);
  CHECK(to_string(MintimeVariant::Improved) == "improved");
}

namespace {

// Largest (step speed / continuous curvature speed limit)^2 over every step of the plan, the
// limit being A r (|n_x| + |n_y|) of the arc normal n at 33 points of each step (inf on lines),
// with A the box of the relative motion; evaluated from the locus here, not by the planner.
double worst_curvature_speed_ratio(const Locus& l, const MintimeResult& r, double box, double T) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i + 1 < r.s_m.size(); ++i) {
    const double a = r.s_m[i], b = r.s_m[i + 1], v2 = (b - a) * (b - a) / (T * T);
    for (int k = 0; k <= 32; ++k) {
      const double s = a + (b - a) * k / 32.0;
      const Segment& seg = l.segment(l.segment_at(s));
      if (seg.kind != SegmentKind::Arc) continue;
      const Eigen::Vector2d t = l.tangent(s);
      worst = std::max(worst, v2 / (box * seg.radius_m * (std::abs(t.x()) + std::abs(t.y()))));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE(
    "speed cap: every step within the continuous curvature speed limit, and the rounded rectangle within 0.5% of its "
    "limit") {
  const Locus rrect = make_rounded_rectangle(0.10, 0.05, 0.01), s = make_s_locus(0.01),
              circle = make_circle({0.0, 0.0}, 0.02);
  for (const Locus* l : {&rrect, &s, &circle}) {
    for (int robots = 1; robots <= 2; ++robots) {
      MintimeInput capped, free;
      capped.amax_m_s2 = free.amax_m_s2 = 1.0;
      capped.robots = free.robots = robots;
      free.speed_cap = false;
      const MintimeResult rc = plan_mintime(*l, capped), rf = plan_mintime(*l, free);
      const double box = robots * 1.0, T = capped.sample_time_s;
      const double limit = time_optimal_limit(*l, box).limit_s;
      CAPTURE(robots);
      CAPTURE(rc.duration_s);
      CAPTURE(rf.duration_s);
      CAPTURE(limit);
      CHECK(worst_curvature_speed_ratio(*l, rc, box, T) <= 1.0 + 1e-9);
      CHECK(std::abs(rc.duration_s / limit - 1.0) <= 0.005);
      check_constraints(*l, capped, rc);
      if (l == &rrect) {
        // Regression: without the cap the steps that straddle a line-arc joint enter the arcs too
        // fast, and the plan is 0.5-0.7% below the continuous limit.
        CHECK(worst_curvature_speed_ratio(*l, rf, box, T) > 1.01);
        CHECK(rf.duration_s < limit * 0.995);
      }
    }
  }
}

TEST_CASE("chord tolerance: at a coarse sample time every chord stays within it; unbounded, chords cut across") {
  const Locus s = make_s_locus(0.01), rrect = make_rounded_rectangle(0.10, 0.05, 0.01), v = make_v_locus();
  for (const Locus* l : {&s, &rrect, &v}) {
    MintimeInput bounded, free;
    bounded.sample_time_s = free.sample_time_s = 0.02;
    free.chord_tolerance_m = 0.0;
    const MintimeResult rb = plan_mintime(*l, bounded), rf = plan_mintime(*l, free);
    // Distance from the locus of 9 points inside every chord, by the locus's own distance.
    auto worst_chord = [&](const MintimeResult& r) {
      double worst = 0.0;
      for (Eigen::Index i = 0; i + 1 < r.relative_m.rows(); ++i)
        for (int k = 1; k <= 9; ++k) {
          const Eigen::Vector2d p =
              r.relative_m.row(i).transpose() + 0.1 * k * (r.relative_m.row(i + 1) - r.relative_m.row(i)).transpose();
          worst = std::max(worst, l->distance_to(p));
        }
      return worst;
    };
    CAPTURE(rb.duration_s);
    CAPTURE(rf.duration_s);
    CHECK(worst_chord(rb) <= bounded.chord_tolerance_m * (1 + 1e-9));
    CHECK(worst_chord(rf) > 10.0 * bounded.chord_tolerance_m);
    check_constraints(*l, bounded, rb);
  }
  // At the default 2 ms the default tolerance does not bind: the same plan as without it.
  MintimeInput def, free;
  free.chord_tolerance_m = 0.0;
  CHECK(plan_mintime(s, def).duration_s == plan_mintime(s, free).duration_s);
  MintimeInput bad;
  bad.chord_tolerance_m = -1e-6;
  CHECK_THROWS_AS(plan_mintime(s, bad), InvalidInput);
}

TEST_CASE("regression: a recorded deceleration cut short below the guide cannot fold back forever") {
  // The V at T = 0.05 s with two robots exhausted 20 million path evaluations (384 616 fold-backs)
  // when every fold-back switched at the same sample and cut its deceleration short again.
  MintimeInput in;
  in.amax_m_s2 = 1.0;
  in.sample_time_s = 0.05;
  in.chord_tolerance_m = 0.0;
  const Locus v = make_v_locus();
  const MintimeResult r = plan_mintime(v, in);
  CHECK(r.stats.fold_backs < 100);
  check_constraints(v, in, r);
}

namespace {

// Largest |first difference| / T per axis of one robot (m/s); computed here, not by the planner.
Eigen::Vector2d max_axis_speed(const Eigen::MatrixX2d& p, double T) {
  Eigen::Vector2d worst(0, 0);
  for (Eigen::Index i = 1; i < p.rows(); ++i)
    worst = worst.cwiseMax((p.row(i) - p.row(i - 1)).transpose().cwiseAbs() / T);
  return worst;
}

// Largest |second difference| / T^2 per axis of one robot, padded with rest (m/s^2).
Eigen::Vector2d max_axis_accel(const Eigen::MatrixX2d& p, double T) {
  Eigen::Vector2d worst(0, 0);
  const Eigen::Index n = p.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::RowVector2d prev = p.row(i == 0 ? 0 : i - 1), next = p.row(i + 1 == n ? n - 1 : i + 1);
    worst = worst.cwiseMax((next - 2.0 * p.row(i) + prev).transpose().cwiseAbs() / (T * T));
  }
  return worst;
}

MintimeInput unequal_robots() {
  MintimeInput in;
  in.per_robot_limits = true;
  in.robot_a.amax_m_s2 = Eigen::Vector2d(2.0, 0.5);
  in.robot_b.amax_m_s2 = Eigen::Vector2d(0.5, 2.0);
  return in;
}

}  // namespace

TEST_CASE("regression: a 30 um piece between two corners is planned (two robots folded back forever)") {
  // The window reached the corner but too fast to land; maximum deceleration stalled short of it
  // and the plan resumed at speed from the same sample: 4e6 fold-backs, budget exhausted.
  const double d = 3.25e-5 / std::sqrt(2.0);
  Locus l(Eigen::Vector2d(0.001923, -0.005926));
  l.line_to({0.001923 + d, -0.005926 + d}).line_to({0.001923 + d + 1e-3, -0.005926 + d});
  for (int robots : {1, 2}) {
    MintimeInput in;
    in.robots = robots;
    in.step_budget = 200000;
    const MintimeResult r = plan_mintime(l, in);
    check_constraints(l, in, r);
    CHECK(r.stats.fold_backs < 10);
  }
}

namespace {

// A CAM spiral as corner blending leaves it (grbl_HSM_test.nc's pattern): n arcs of 2 pi / 100 whose
// radius grows 4 um per arc from 7.2 mm, tangent 2.17 um flats between them, starting at angle a0
// about the first centre; the feed drops from 0.25 to 0.025 m/s on the last arc, one feed per segment.
Locus spiral_with_feed_drop(int n_fast, double a0, std::vector<double>& feed) {
  const double sweep = 2.0 * 3.14159265358979323846 / 100.0, flat = 2.17e-6;
  double heading = a0 + 0.5 * 3.14159265358979323846;
  Eigen::Vector2d p = 7.2e-3 * Eigen::Vector2d(std::cos(a0), std::sin(a0));
  Locus l(p);
  feed.clear();
  for (int k = 0; k <= n_fast; ++k) {
    const double F = k < n_fast ? 0.25 : 0.025, r = 7.2e-3 + 4e-6 * k;
    const Eigen::Vector2d c = p + r * Eigen::Vector2d(-std::sin(heading), std::cos(heading));
    p = c + Eigen::Rotation2Dd(sweep) * (p - c);
    l.arc_to(p, c, true, 1e-12);
    feed.push_back(F);
    heading += sweep;
    if (k == n_fast) break;
    p += flat * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    l.line_to(p);
    feed.push_back(F);
  }
  return l;
}

}  // namespace

TEST_CASE("regression: a feed drop on the last arc of a blended spiral is planned (the fold-back stalled there)") {
  // The window's step cap, computed over the whole window, fell short of its nearest point, which
  // the rollout's cap over the shorter step accepted: a sample the recorded deceleration laid down
  // had an empty window, and the fold-back search settled on the sample before it, forever
  // (before the shared step_allowed: 3 of these 63 exhausted any budget, e.g. n = 32, a0 = 0.962).
  for (int n = 22; n <= 42; ++n)
    for (double a0 : {0.962, 0.5, 2.0}) {
      CAPTURE(n);
      CAPTURE(a0);
      MintimeInput in;
      const Locus l = spiral_with_feed_drop(n, a0, in.segment_max_speed_m_s);
      in.step_budget = 500000;
      const MintimeResult r = plan_mintime(l, in);
      check_constraints(l, in, r);
      CHECK(r.stats.fold_backs < 30);
    }
}

TEST_CASE("random blended polylines with tiny moves and feed changes are planned without stalling") {
  // CAM-like contours: 15% of the moves 2-12 um (merged by the blending where they sit between
  // corners), small and sharp turns, feeds that change on 5% of the moves. Before the shared
  // step_allowed, about one in ten of them folded back without end.
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> u01(0.0, 1.0), sharp(-2.5, 2.5);
  std::normal_distribution<double> gentle(0.0, 0.3);
  const double feeds[] = {0.01, 0.025, 0.05, 0.1, 0.25};
  std::uniform_int_distribution<int> pick(0, 4);
  for (int trial = 0; trial < 60; ++trial) {
    CAPTURE(trial);
    Eigen::Vector2d p(0.0, 0.0);
    double heading = 2.0 * 3.14159265358979323846 * u01(rng), F = feeds[pick(rng)];
    Locus l(p);
    std::vector<double> feed_of_move;
    for (int k = 0; k < 200; ++k) {
      const double len =
          u01(rng) < 0.15 ? std::pow(10.0, -5.7 + 0.8 * u01(rng)) : std::pow(10.0, -4.0 + 1.3 * u01(rng));
      heading += u01(rng) < 0.7 ? gentle(rng) : sharp(rng);
      p += len * Eigen::Vector2d(std::cos(heading), std::sin(heading));
      if (u01(rng) < 0.05) F = feeds[pick(rng)];
      l.line_to(p, k);
      feed_of_move.push_back(F);
    }
    const Locus b = blend_corners(l, 1e-5);
    MintimeInput in;
    for (std::size_t i = 0; i < b.segment_count(); ++i)
      in.segment_max_speed_m_s.push_back(feed_of_move[static_cast<std::size_t>(std::max(0, b.segment(i).tag))]);
    in.step_budget = 3000000;
    const MintimeResult r = plan_mintime(b, in);
    check_constraints(b, in, r);
  }
}

TEST_CASE("thousands of tiny segments (0.05-1.5 mm, some below a micrometre) are planned without stalling") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> len(5e-5, 1.5e-3), turn(-0.4, 0.4);
  std::vector<Eigen::Vector2d> pts{{0.0, 0.0}};
  double heading = 0.0;
  for (int k = 0; k < 2000; ++k) {
    heading += k % 3 == 0 ? turn(rng) : 0.0;
    const double step = k % 89 == 0 ? 4e-7 : len(rng);
    pts.push_back(pts.back() + step * Eigen::Vector2d(std::cos(heading), std::sin(heading)));
  }
  const Locus l = make_polyline(pts);
  MintimeInput in;
  const MintimeResult r = plan_mintime(l, in);
  check_constraints(l, in, r);
  CHECK(r.stats.corner_stops == l.corners().size());
  // Every corner is passed at rest: the sample at the corner is held.
  const double lim = time_optimal_limit(l, 2.0 * in.amax_m_s2).limit_s;
  CHECK(r.duration_s >= lim - 2.0 * in.sample_time_s * static_cast<double>(r.stats.corner_stops + 1));
}

TEST_CASE("unequal robots: the per-axis split in proportion to amax beats every fixed chord split") {
  // Robot A is strong in x, robot B in y: the pair's relative box is (2.5, 2.5), while a fixed
  // share r of the chord gives min(a_A / r, a_B / (1 - r)) per axis, at best 1.25 at r = 0.4 or 0.6.
  const Locus s = make_s_locus();
  MintimeInput in = unequal_robots();
  const MintimeResult best = plan_mintime(s, in);
  CHECK(best.split_a.x() == doctest::Approx(0.8));
  CHECK(best.split_a.y() == doctest::Approx(0.2));
  CHECK(best.relative_amax_m_s2.x() == doctest::Approx(2.5));
  CHECK(max_axis_accel(best.robot_a_m, in.sample_time_s).x() <= 2.0 * (1 + 1e-9));
  CHECK(max_axis_accel(best.robot_a_m, in.sample_time_s).y() <= 0.5 * (1 + 1e-9));
  CHECK(max_axis_accel(best.robot_b_m, in.sample_time_s).x() <= 0.5 * (1 + 1e-9));
  CHECK(max_axis_accel(best.robot_b_m, in.sample_time_s).y() <= 2.0 * (1 + 1e-9));
  double best_fixed = std::numeric_limits<double>::infinity();
  for (double r = 0.1; r < 0.95; r += 0.1) {
    MintimeInput f = unequal_robots();
    f.split_a = Eigen::Vector2d(r, r);
    const MintimeResult fr = plan_mintime(s, f);
    CHECK(max_axis_accel(fr.robot_a_m, f.sample_time_s).x() <= 2.0 * (1 + 1e-9));
    CHECK(max_axis_accel(fr.robot_b_m, f.sample_time_s).x() <= 0.5 * (1 + 1e-9));
    best_fixed = std::min(best_fixed, fr.duration_s);
  }
  MESSAGE("unequal robots on the S: per-axis split " << best.duration_s << " s, best fixed chord split " << best_fixed
                                                     << " s (" << 100.0 * (1.0 - best.duration_s / best_fixed)
                                                     << "% faster)");
  // The relative box doubles: the time falls by about 1 - 1/sqrt(2).
  CHECK(best.duration_s < 0.75 * best_fixed);
}

TEST_CASE("per-robot speed limits and feed caps hold on the samples") {
  const Locus v = make_v_locus();
  MintimeInput in;
  in.per_robot_limits = true;
  in.robot_a.amax_m_s2 = Eigen::Vector2d(1.0, 1.0);
  in.robot_b.amax_m_s2 = Eigen::Vector2d(0.5, 0.5);
  in.robot_a.vmax_m_s = Eigen::Vector2d(0.04, 0.03);
  in.robot_b.vmax_m_s = Eigen::Vector2d(0.03, 0.02);
  const MintimeResult r = plan_mintime(v, in);
  const double T = in.sample_time_s;
  for (const auto& [p, vm, am] : {std::tuple{&r.robot_a_m, in.robot_a.vmax_m_s, in.robot_a.amax_m_s2},
                                  std::tuple{&r.robot_b_m, in.robot_b.vmax_m_s, in.robot_b.amax_m_s2}}) {
    const Eigen::Vector2d vs = max_axis_speed(*p, T), as = max_axis_accel(*p, T);
    for (int j = 0; j < 2; ++j) {
      CHECK(vs[j] <= vm[j] * (1 + 1e-9));
      CHECK(as[j] <= am[j] * (1 + 1e-9));
    }
  }
  // The speed limit binds: the plan is slower than without it.
  MintimeInput free = in;
  free.robot_a.vmax_m_s = free.robot_b.vmax_m_s = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  CHECK(plan_mintime(v, free).duration_s < r.duration_s - 0.05);

  // A feed cap per segment: the relative motion's speed over each step within the caps it covers.
  MintimeInput fed;
  fed.segment_max_speed_m_s.assign(v.segment_count(), std::numeric_limits<double>::infinity());
  fed.segment_max_speed_m_s.front() = 0.02;
  const MintimeResult f = plan_mintime(v, fed);
  const double first_end = v.segment_start(1);
  for (Eigen::Index i = 1; i < f.s_m.size(); ++i)
    if (f.s_m[i] <= first_end) CHECK((f.relative_m.row(i) - f.relative_m.row(i - 1)).norm() / T <= 0.02 * (1 + 1e-9));
  CHECK(f.duration_s > plan_mintime(v, MintimeInput{}).duration_s + 1.0);
}

TEST_CASE("machine limits: bad values are refused naming the key, and travel is checked") {
  MintimeInput in = unequal_robots();
  in.robot_b.vmax_m_s.x() = 0.0;
  CHECK_THROWS_WITH_AS(plan_mintime(make_s_locus(), in), doctest::Contains("robot_b vmax x"), InvalidInput);
  in = unequal_robots();
  in.variant = MintimeVariant::Thesis;
  CHECK_THROWS_AS(plan_mintime(make_s_locus(), in), InvalidInput);
  in = unequal_robots();
  in.robot_a.travel_m << 0.0, 0.152, -1.0, 1.0;  // robot A starts at x = 0.15 and must move further
  CHECK_THROWS_WITH_AS(plan_mintime(make_s_locus(), in), doctest::Contains("robot A leaves its x travel"), NoSolution);
  in = MintimeInput{};
  in.segment_max_speed_m_s = {1.0};
  CHECK_THROWS_WITH_AS(plan_mintime(make_s_locus(), in), doctest::Contains("one cap per locus segment"), InvalidInput);
}

TEST_CASE("the certificate comes with the plan: a proven bound on one grid, or exact lines between corners") {
  MintimeInput in;
  in.certificate = true;
  const Locus s = make_s_locus();
  const MintimeResult rs = plan_mintime(s, in);
  // time_optimal_lower_bound: below the converged limit, within the 5e-4 the certificate states.
  const double s_limit = time_optimal_limit(s, 2.0, 2e-7).limit_s;
  CHECK(rs.limit_s <= s_limit * (1.0 + 1e-7));
  CHECK(rs.limit_s >= s_limit * (1.0 - 5e-4));
  // The same precision on a tight circle and a rectangle with tight corners (turning fast).
  for (const Locus& l : {make_circle(Eigen::Vector2d::Zero(), 0.005), make_rounded_rectangle(0.1, 0.05, 0.002)}) {
    const MintimeResult r = plan_mintime(l, in);
    const double lim = time_optimal_limit(l, 2.0, 2e-7).limit_s;
    CHECK(r.limit_s <= lim * (1.0 + 1e-7));
    CHECK(r.limit_s >= lim * (1.0 - 5e-4));
  }
  // A polyline with a corner at every joint: the sum of the pieces' exact trapezoids, the limit the
  // refined grid converges to.
  std::vector<Eigen::Vector2d> pts{{0, 0}, {0.01, 0.0}, {0.012, 0.003}, {0.0125, 0.0031}, {0.02, -0.004}};
  const Locus p = make_polyline(pts);
  const MintimeResult rp = plan_mintime(p, in);
  CHECK(rp.limit_s == doctest::Approx(time_optimal_limit(p, 2.0, 1e-7).limit_s).epsilon(1e-5));
  CHECK(rp.duration_s >= rp.limit_s - in.sample_time_s * 5);
  in.certificate = false;
  CHECK(std::isnan(plan_mintime(s, in).limit_s));
}

TEST_CASE("the certificate beside the planner's steps (a second thread) equals the one computed before them") {
  // Same problem, same numbers to the bit: limit_s, its grid, the sampled certificate and every sample.
  const Locus circle = make_circle({0.0, 0.0}, 0.02);
  const Locus line = make_polyline({{0.0, 0.0}, {0.03, 0.01}});
  for (const Locus* l : {&circle, &line}) {
    for (int robots : {1, 2}) {
      MintimeInput in;
      in.certificate = true;
      in.robots = robots;
      in.certificate_beside_plan = false;
      const MintimeResult a = plan_mintime(*l, in);
      in.certificate_beside_plan = true;
      const MintimeResult b = plan_mintime(*l, in);
      CHECK(std::isfinite(a.limit_s));
      CHECK(a.limit_s == b.limit_s);
      CHECK(a.limit_grid_step_m == b.limit_grid_step_m);
      CHECK(
          (a.sampled_limit_s == b.sampled_limit_s || (std::isnan(a.sampled_limit_s) && std::isnan(b.sampled_limit_s))));
      CHECK(std::isfinite(a.sampled_limit_s));
      CHECK(a.duration_s == b.duration_s);
      CHECK(a.s_m.size() == b.s_m.size());
      CHECK((a.s_m.array() == b.s_m.array()).all());
    }
  }
  // The planner's error still comes out (and the certificate's thread is joined): a budget too small.
  MintimeInput in;
  in.certificate = true;
  in.step_budget = 50;
  CHECK_THROWS_AS(plan_mintime(circle, in), NoSolution);
}

TEST_CASE("the certificate started before the guide's solve equals the one computed after it") {
  // Beside the plan, the first one-grid bound is computed from the coarse guide grid's step before
  // the guide exists; where the guide is then solved on a finer grid (more samples than 2000: the
  // small T) that bound is dropped and made again. Every number the same as in one thread.
  for (const Locus& l : {make_s_locus(0.01), make_rounded_rectangle(0.10, 0.05, 0.01), make_v_locus()}) {
    for (int robots : {1, 2}) {
      for (double T : {0.002, 0.00025}) {
        MintimeInput in;
        in.certificate = true;
        in.robots = robots;
        in.sample_time_s = T;
        in.certificate_beside_plan = false;
        const MintimeResult a = plan_mintime(l, in);
        in.certificate_beside_plan = true;
        const MintimeResult b = plan_mintime(l, in);
        CHECK(std::isfinite(a.limit_s));
        CHECK(a.limit_s == b.limit_s);
        CHECK(a.limit_grid_step_m == b.limit_grid_step_m);
        CHECK(a.sampled_limit_s == b.sampled_limit_s);
        CHECK(a.duration_s == b.duration_s);
      }
    }
  }
  // At a feed whose time alone is above 2000 samples the guide is surely refined: the certificate
  // then starts after the guide's solve, beside the steps, as before. The same numbers again.
  const Locus circle = make_circle({0.0, 0.0}, 0.02);
  for (double feed : {0.01, 0.5}) {
    MintimeInput in;
    in.certificate = true;
    in.segment_max_speed_m_s.assign(circle.segment_count(), feed);
    in.certificate_beside_plan = false;
    const MintimeResult a = plan_mintime(circle, in);
    in.certificate_beside_plan = true;
    const MintimeResult b = plan_mintime(circle, in);
    CHECK(std::isfinite(a.limit_s));
    CHECK(a.limit_s == b.limit_s);
    CHECK(a.limit_grid_step_m == b.limit_grid_step_m);
    CHECK(a.sampled_limit_s == b.sampled_limit_s);
    CHECK(a.duration_s == b.duration_s);
  }
}

TEST_CASE("a call that fails in the guide's solve returns while its certificate waits for the guide") {
  // The certificate's thread, started before the guide, waits for it; an interrupt in the calling
  // thread's guide solve abandons that wait (broken_promise in the thread, joined), and the call
  // throws Interrupted instead of hanging. The poll stops the calling thread only.
  const std::thread::id caller = std::this_thread::get_id();
  bool stop = false;
  int polls = 0;
  struct Unhook {
    ~Unhook() { set_interrupt_poll({}); }
  } unhook;
  set_interrupt_poll([&] {
    if (std::this_thread::get_id() != caller) return false;
    ++polls;
    return stop;
  });
  // Up to the call before a poll: the guide's first check_interrupt then polls (after 20 ms).
  while (polls == 0) check_interrupt();
  for (int i = 0; i < 63; ++i) check_interrupt();
  std::this_thread::sleep_for(std::chrono::milliseconds(25));
  stop = true;
  MintimeInput in;
  in.certificate = true;
  in.certificate_beside_plan = true;
  CHECK_THROWS_AS(plan_mintime(make_circle({0.0, 0.0}, 0.02), in), Interrupted);
  set_interrupt_poll({});
  CHECK(std::isfinite(plan_mintime(make_circle({0.0, 0.0}, 0.02), in).limit_s));
}

TEST_CASE("the sampled certificate at T = 1 ms reads the guide's solve where it is the certificate's, to the bit") {
  // Below T = 2 ms the guide's grid (L / 2000) is too coarse for the step count, which solves the
  // certificate's problem on it and then on a finer grid; the first is the guide's when the limits
  // are the same (no chord caps) or its chord caps bind nowhere (the default tolerance): the same
  // numbers either way, and the same as with a certificate computed before the steps.
  std::size_t reused = 0;
  for (const Locus& l : {make_s_locus(0.01), make_rounded_rectangle(0.10, 0.05, 0.01)}) {
    for (int robots : {1, 2}) {
      MintimeInput in;
      in.certificate = true;
      in.robots = robots;
      in.sample_time_s = 0.001;
      const MintimeResult capped = plan_mintime(l, in);
      in.chord_tolerance_m = 0.0;
      const MintimeResult uncapped = plan_mintime(l, in);
      in.certificate_beside_plan = false;
      const MintimeResult before = plan_mintime(l, in);
      CHECK(std::isfinite(capped.sampled_limit_s));
      CHECK(capped.sampled_limit_s == uncapped.sampled_limit_s);
      CHECK(capped.sampled_limit_s == before.sampled_limit_s);
      CHECK(capped.limit_s == uncapped.limit_s);
      CHECK(capped.sampled_limit_s <= capped.duration_s);
      // Whether the guide's solve was the first of the sampled certificate's: the same with and
      // without the chord caps, beside the steps and before them.
      CHECK(uncapped.stats.certificate_from_guide == capped.stats.certificate_from_guide);
      CHECK(before.stats.certificate_from_guide == capped.stats.certificate_from_guide);
      reused += capped.stats.certificate_from_guide;
    }
  }
  // The branch under test ran (3 of the 4 here: the rectangle's one-robot guide has a grid finer
  // than L / 2000, so its certificate makes both solves).
  CHECK(reused >= 2);
}

TEST_CASE("a program's certificate (corners) beside the planner's steps equals the one computed before them") {
  // Rest-to-rest pieces of every kind: a lone line (its trapezoid), line-arc-line at a binding feed
  // (the bracket), and a fast arc piece (its own solve); same numbers to the bit.
  Locus l(Eigen::Vector2d(0.0, 0.0));
  l.line_to(Eigen::Vector2d(0.02, 0.0));
  l.line_to(Eigen::Vector2d(0.02, 0.01));  // corner
  l.arc(Eigen::Vector2d(0.01, 0.01), 1.5707963267948966);
  l.line_to(Eigen::Vector2d(0.0, 0.02));
  l.line_to(Eigen::Vector2d(0.005, 0.03));
  l.arc(Eigen::Vector2d(0.015, 0.03), -1.0);
  REQUIRE(l.corners().size() >= 2);
  for (int robots : {1, 2}) {
    for (double feed : {0.02, 5.0}) {
      MintimeInput in;
      in.certificate = true;
      in.robots = robots;
      in.segment_max_speed_m_s.assign(l.segment_count(), feed);
      in.certificate_beside_plan = false;
      const MintimeResult a = plan_mintime(l, in);
      in.certificate_beside_plan = true;
      const MintimeResult b = plan_mintime(l, in);
      CHECK(std::isfinite(a.limit_s));
      CHECK(std::isfinite(a.sampled_limit_s));
      CHECK(a.limit_s == b.limit_s);
      CHECK(a.limit_grid_step_m == b.limit_grid_step_m);
      CHECK(a.sampled_limit_s == b.sampled_limit_s);
      CHECK(a.duration_s == b.duration_s);
      CHECK((a.s_m.array() == b.s_m.array()).all());
      CHECK((a.robot_a_m.array() == b.robot_a_m.array()).all());
    }
  }
  // The planner's error still comes out, the certificate's thread joined: a budget too small.
  MintimeInput in;
  in.certificate = true;
  in.step_budget = 50;
  CHECK_THROWS_AS(plan_mintime(l, in), NoSolution);
}

namespace {
// The exact solves of l's rest-to-rest pieces of three segments each (line, arc, line) on a fine
// grid, summed: above the limit (the solve converges from above). caps: l's segment caps, or none.
double pieces_solved_finely(const Locus& l, const PathLimits& cert, const std::vector<double>& caps) {
  double total = 0.0;
  for (std::size_t first = 0; first + 3 <= l.segment_count(); first += 3) {
    Locus p(l.segment(first).start);
    PathLimits sub = cert;
    for (std::size_t k = first; k < first + 3; ++k) {
      const Segment& seg = l.segment(k);
      if (seg.kind == SegmentKind::Line)
        p.line_to(seg.end);
      else
        p.arc(seg.center, seg.sweep_rad);
      if (!caps.empty()) sub.segment_max_speed_m_s.push_back(caps[k]);
    }
    total += solve_time_optimal(p, sub, p.length() / 200000.0).duration_s;
  }
  return total;
}
}  // namespace

TEST_CASE("a solved piece's certificate is the one-grid lower bound: below the exact solve, within 5e-4 of it") {
  // Two rest-to-rest pieces (line, tangent arc, line) at a sharp corner that feed_bracket leaves:
  // no feed, a feed change inside each piece (relaxed for the sampled count), unequal robots.
  const double kPi = 3.14159265358979323846;
  Locus l;
  l.line_to({0.03, 0.0}).arc({0.03, 0.005}, kPi / 2).line_to({0.035, 0.03});
  l.line_to({0.005, 0.03}).arc({0.005, 0.025}, kPi / 2).line_to({0.0, 0.0});
  REQUIRE(l.corners().size() == 1);
  for (int variant = 0; variant < 3; ++variant) {
    CAPTURE(variant);
    MintimeInput in;
    in.certificate = true;
    PathLimits cert;
    cert.amax_m_s2 = Eigen::Vector2d::Constant(2.0);
    if (variant >= 1) in.segment_max_speed_m_s = {0.3, 0.08, 0.3, 0.2, 0.05, 0.2};
    if (variant == 2) {
      in.per_robot_limits = true;
      in.robot_a.amax_m_s2 = {1.5, 0.7};
      in.robot_b.amax_m_s2 = {0.5, 1.1};
      in.robot_a.vmax_m_s = {0.2, 0.15};
      in.robot_b.vmax_m_s = {0.1, 0.2};
      cert.amax_m_s2 = {2.0, 1.8};
      cert.vmax_m_s = {0.3, 0.35};
    }
    const MintimeResult r = plan_mintime(l, in);
    const double upper = pieces_solved_finely(l, cert, in.segment_max_speed_m_s);
    CHECK(r.limit_s <= upper * (1 + 1e-9));
    CHECK(r.limit_s >= upper * (1 - 5e-4));
    CHECK(r.duration_s >= r.sampled_limit_s);
  }
}

TEST_CASE("pieces at one binding feed: the certificate is bracketed within 1e-4 of the solve, from below") {
  // Two rest-to-rest pieces (line, tangent arc, line) meeting at a sharp corner, at a feed that
  // binds everywhere but the ramps (F^2 well below r amax on the arcs): feed_bracket's case; and at
  // a feed the arcs are too tight for (they slow the plan: bracketed, or solved where too loose).
  for (const double F : {0.005, 0.1}) {
    CAPTURE(F);
    const double kPi = 3.14159265358979323846;
    Locus l;
    l.line_to({0.03, 0.0}).arc({0.03, 0.005}, kPi / 2).line_to({0.035, 0.03});
    l.line_to({0.005, 0.03}).arc({0.005, 0.025}, kPi / 2).line_to({0.0, 0.0});
    REQUIRE(l.corners().size() == 1);
    MintimeInput in;
    in.certificate = true;
    in.segment_max_speed_m_s.assign(l.segment_count(), F);
    const MintimeResult r = plan_mintime(l, in);
    // The pieces solved on their own (box 2 amax for two robots), for reference: the exact solve on
    // a fine grid lies above the limit (it converges from above), and the certificate is a lower
    // bound by proof (bracketed or the one-grid bound). A Richardson estimate (time_optimal_limit)
    // is no such reference: at F = 0.1 it lies 7.6e-9 below the limit, the one-grid bound 7e-12 above
    // this solve (rounding).
    PathLimits cert;
    cert.amax_m_s2 = Eigen::Vector2d::Constant(2.0);
    const double solved = pieces_solved_finely(l, cert, in.segment_max_speed_m_s);
    CHECK(r.limit_s <= solved * (1 + 1e-9));
    CHECK(r.limit_s >= solved * (1 - 1e-4));
    if (F < 0.01) CHECK(r.limit_s == doctest::Approx(l.length() / F).epsilon(1e-3));
    // The plan: at the feed along the lines between the ramps (steps of F T), never above it.
    const double T = in.sample_time_s;
    int cruising = 0;
    for (Eigen::Index i = 1; i < r.s_m.size(); ++i) {
      const double step = r.s_m[i] - r.s_m[i - 1];
      CHECK(step <= F * T * (1 + 1e-9));
      if (std::abs(step - F * T) <= 1e-9 * F * T) ++cruising;
    }
    if (F < 0.01) CHECK(cruising > 0.95 * static_cast<double>(r.s_m.size()));
    // The sampled problem may be shorter than the continuous limit by about one sample.
    CHECK(r.duration_s >= r.limit_s - T);
    CHECK(r.duration_s <= r.limit_s * 1.005);
    check_constraints(l, in, r);
  }
}

TEST_CASE("regression: the sampled certificate bounds the plan where the continuous limit does not") {
  // Rest-to-rest pieces a few periods long: samples at k T need only their differences within the
  // limits, so a sampled plan can end up to a period before the continuous optimum (limit_s).
  // sampled_limit_s must stay below every plan, and on a line be the least whole number of steps.
  const double T = 0.002;
  MintimeInput in;
  in.certificate = true;
  in.sample_time_s = T;
  bool continuous_beaten = false;
  for (const double d : {1e-5, 3e-5, 7e-5, 2e-4, 1e-3}) {
    CAPTURE(d);
    const MintimeResult r = plan_mintime(make_polyline({{0.0, 0.0}, {d, 0.3 * d}}), in);
    REQUIRE(std::isfinite(r.sampled_limit_s));
    CHECK(r.duration_s >= r.sampled_limit_s - 1e-12);
    CHECK(r.sampled_limit_s <= r.limit_s);
    CHECK(r.sampled_limit_s >= r.limit_s - T * (1 + 1e-9));
    continuous_beaten = continuous_beaten || r.duration_s < r.limit_s;
    // The box along the line, 2 amax / |u_x| for two robots: the reach of n - 1 steps falls short.
    const double h = 2.0 * std::hypot(1.0, 0.3) * T * T;
    const int n = static_cast<int>(std::lround(r.sampled_limit_s / T));
    double reach = 0.0;
    for (int k = 1; k < n; ++k) reach += std::min(k, n - k) * h;
    CHECK(reach < d * std::hypot(1.0, 0.3));
  }
  CHECK(continuous_beaten);
  // Two short pieces at a corner, one of them an arc, at a feed: the sum holds the corner's period.
  const double kPi = 3.14159265358979323846;
  Locus l;
  l.line_to({2e-4, 0.0}).line_to({2e-4, 1e-4}).arc({2.5e-4, 1e-4}, -kPi / 2);
  REQUIRE(l.corners().size() == 1);
  in.segment_max_speed_m_s.assign(l.segment_count(), 0.05);
  const MintimeResult r = plan_mintime(l, in);
  CHECK(r.duration_s >= r.sampled_limit_s - 1e-12);
  CHECK(r.sampled_limit_s <= r.limit_s + T);
  check_constraints(l, in, r);
}

TEST_CASE("feed steps across blended joints keep the chord tolerance, the feed and the box") {
  // A CAM zigzag at its feed, blended: most steps cross a joint or run along a blend arc at F T
  // (taken without the window where it could only give F T); on the tighter blends the chord
  // tolerance and the curvature speed limit cut the step below F T instead.
  std::mt19937 rng(1216);
  std::uniform_real_distribution<double> len(3e-4, 2e-3), turn(-0.6, 0.6);
  for (const double F : {0.01, 0.05}) {
    CAPTURE(F);
    Eigen::Vector2d p(0.0, 0.0);
    double heading = 0.3;
    Locus l(p);
    for (int k = 0; k < 120; ++k) {
      heading += turn(rng);
      p += len(rng) * Eigen::Vector2d(std::cos(heading), std::sin(heading));
      l.line_to(p, k);
    }
    const Locus b = blend_corners(l, 1e-5);
    MintimeInput in;
    in.chord_tolerance_m = 2e-7;
    in.segment_max_speed_m_s.assign(b.segment_count(), F);
    const MintimeResult r = plan_mintime(b, in);
    check_constraints(b, in, r);
    double worst_chord = 0.0, worst_step = 0.0;
    int at_feed = 0;
    for (Eigen::Index i = 0; i + 1 < r.relative_m.rows(); ++i) {
      const Eigen::Vector2d a = r.relative_m.row(i).transpose(), c = r.relative_m.row(i + 1).transpose();
      for (int k = 1; k <= 9; ++k) worst_chord = std::max(worst_chord, b.distance_to(a + 0.1 * k * (c - a)));
      worst_step = std::max(worst_step, (c - a).norm());
      at_feed += std::abs((c - a).norm() - F * in.sample_time_s) < 1e-3 * F * in.sample_time_s;
    }
    CHECK(worst_chord <= in.chord_tolerance_m * (1 + 1e-9));
    CHECK(worst_step <= F * in.sample_time_s * (1 + 1e-12));
    CHECK(at_feed > r.relative_m.rows() / (F < 0.02 ? 2 : 20));  // the slow feed binds nearly throughout
  }
}

TEST_CASE("sampled_reach: the steps min(k h, (n + 1 - k) h, v) summed") {
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(servotraj::sampled_reach(0, 1.0, inf) == 0.0);
  CHECK(servotraj::sampled_reach(3, 1.0, inf) == doctest::Approx(4.0));  // 1 + 2 + 1
  CHECK(servotraj::sampled_reach(4, 1.0, inf) == doctest::Approx(6.0));  // 1 + 2 + 2 + 1
  CHECK(servotraj::sampled_reach(5, 1.0, 1.5) == doctest::Approx(6.5));  // 1 + 1.5 + 1.5 + 1.5 + 1
}
