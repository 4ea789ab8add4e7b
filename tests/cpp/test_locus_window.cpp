#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "servotraj/locus_window.hpp"

using namespace servotraj;
using Eigen::Vector2d;

TEST_CASE("locus window on a clothoid: every sampled point in the box is covered, every end is in the box") {
  // Line, a clothoid turning through more than a half turn (x and y each change direction), an arc.
  Locus locus(Vector2d::Zero());
  locus.line_to(Vector2d(0.01, 0));
  locus.append_segment(make_clothoid(locus.end(), 0.0, 0.0, 2e4, 0.02));  // kappa 0 .. 400 /m, turns 4 rad
  const Segment& c = locus.segment(1);
  const Vector2d centre = c.end + Vector2d(-c.tangent(c.length_m).y(), c.tangent(c.length_m).x()) / 400.0;
  locus.arc(centre, 1.0);
  MintimeStats stats;
  detail::LocusWindow win(locus, stats, 100000000, 60.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-0.005, 0.03), uy(-0.005, 0.02), half(1e-4, 4e-3);
  const double L = locus.length();
  int covered_checks = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector2d mid(ux(rng), uy(rng)), h(half(rng), half(rng));
    const Vector2d lo = mid - h, hi = mid + h;
    const detail::Intervals iv = win.window(lo, hi, 0.0, L);
    for (const detail::Interval& i : iv) {
      for (double s : {i.lo, i.hi}) {
        const Vector2d q = locus.position(s);
        CHECK((q.x() >= lo.x() && q.x() <= hi.x() && q.y() >= lo.y() && q.y() <= hi.y()));
      }
    }
    for (int k = 0; k <= 2000; ++k) {
      const double s = L * k / 2000;
      const Vector2d q = locus.position(s);
      if (!(q.x() > lo.x() && q.x() < hi.x() && q.y() > lo.y() && q.y() < hi.y())) continue;
      bool in = false;
      for (const detail::Interval& i : iv) in = in || (s >= i.lo - 1e-12 && s <= i.hi + 1e-12);
      CHECK(in);
      ++covered_checks;
    }
  }
  CHECK(covered_checks > 1000);
}

TEST_CASE("locus window step caps: a clothoid counts as the circle of its tightest curvature") {
  Locus locus(Vector2d::Zero());
  locus.append_segment(make_clothoid(Vector2d::Zero(), 0.0, 0.0, 1e4, 0.01));  // kappa up to 100 /m
  MintimeStats stats;
  detail::LocusWindow win(locus, stats, 1000, 60.0);
  const Vector2d hv(1e-6, 1e-6);
  const double cap = win.step_cap(0.0, locus.position(0.0), 0.002, locus.position(0.002), hv, true, 0.0, nullptr);
  CHECK(cap == doctest::Approx(std::sqrt(1e-6 * 0.01)));
  const double chord = win.step_cap(0.0, locus.position(0.0), 0.002, locus.position(0.002), hv, false, 1e-7, nullptr);
  CHECK(chord == doctest::Approx(detail::arc_step_for_chord(0.01, 1e-7)));
  CHECK(win.step_floor(0.0, 0.002, hv, true, 1e-7, nullptr) <= cap);
}

TEST_CASE("locus window step floor: the kept per-segment floors follow the limits they are asked with") {
  // Line, arc r = 1 cm, line, arc r = 4 cm: the floor over a range is the least of its segments'.
  Locus locus(Vector2d::Zero());
  locus.line_to(Vector2d(0.01, 0));
  locus.arc(Vector2d(0.01, 0.01), 0.5 * detail::kPi);
  locus.line_to(Vector2d(0.02, 0.05));
  locus.arc(Vector2d(-0.02, 0.05), 0.5 * detail::kPi);
  MintimeStats stats;
  detail::LocusWindow win(locus, stats, 1000, 60.0);
  const double L = locus.length(), s_arc = locus.segment_start(1), s_big = locus.segment_start(3);
  const std::vector<double> feed{1e-3, 2e-4, 1e-3, 1e-3};
  for (int round = 0; round < 2; ++round) {  // the second round reads the kept floors
    for (const Vector2d hv : {Vector2d(1e-6, 2e-6), Vector2d(4e-6, 4e-6)}) {
      const double h = hv.minCoeff();
      CHECK(win.step_floor(0.0, 0.5 * s_arc, hv, true, 0.0, nullptr) == detail::kInf);
      CHECK(win.step_floor(0.0, L, hv, true, 0.0, nullptr) == std::sqrt(h * 0.01));
      CHECK(win.step_floor(s_big + 1e-4, L, hv, true, 0.0, nullptr) == std::sqrt(h * 0.04));
      CHECK(win.step_floor(s_big + 1e-4, L, hv, false, 1e-7, nullptr) == std::sqrt(2.0 * 0.04 * 1e-7));
      CHECK(win.step_floor(0.0, L, hv, false, 0.0, nullptr) == detail::kInf);
      CHECK(win.step_floor(0.0, 0.5 * s_arc, hv, true, 0.0, &feed) == 1e-3);
      CHECK(win.step_floor(0.0, L, hv, true, 0.0, &feed) == std::min(2e-4, std::sqrt(h * 0.01)));
    }
  }
}

// A range [sa, sb] of the path and a box about a point near it, so that the box meets the path in
// every arrangement (entries by either axis, corners, faces beyond a circle, empty windows).
struct TrialBox {
  double sa, sb;
  Vector2d lo, hi;
};

static TrialBox random_trial_box(const Locus& locus, double r, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double L = locus.length();
  TrialBox t{};
  t.sa = L * unit(rng);
  t.sb = std::min(L, t.sa + (unit(rng) < 0.5 ? 0.02 : 0.2) * r * unit(rng));
  const Vector2d mid = locus.position(t.sa + (t.sb - t.sa) * (1.5 * unit(rng) - 0.25)) +
                       Vector2d(unit(rng) - 0.5, unit(rng) - 0.5) * 0.02 * r;
  const Vector2d h = Vector2d(unit(rng), unit(rng)) * 0.01 * r + Vector2d::Constant(1e-9);
  t.lo = mid - h;
  t.hi = mid + h;
  return t;
}

TEST_CASE("locus window single-segment window: the same doubles as the general merge of axis sets") {
  // Random arcs (any start angle, either direction) and lines, boxes about points near them, ranges
  // within one segment: raw_window takes its single-segment path wherever the range turns within one
  // quadrant, and must agree with raw_window_general to the bit.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int compared = 0, found = 0;
  for (int shape = 0; shape < 300; ++shape) {
    Locus locus(Vector2d(unit(rng) - 0.5, unit(rng) - 0.5) * 0.1);
    const double r = 1e-3 + 0.05 * unit(rng);
    const double sweep = (unit(rng) < 0.5 ? -1.0 : 1.0) * (0.2 + 6.0 * unit(rng));
    if (shape % 5 == 0) {
      locus.line_to(locus.start() + Vector2d(unit(rng) - 0.5, unit(rng) - 0.5) * 0.1);
    } else {
      const double a0 = detail::kTwoPi * (unit(rng) - 0.5) * 3.0;
      locus.arc(locus.start() - r * Vector2d(std::cos(a0), std::sin(a0)), sweep);
    }
    MintimeStats stats;
    detail::LocusWindow win(locus, stats, 100000000, 60.0);
    for (int trial = 0; trial < 200; ++trial) {
      const TrialBox b = random_trial_box(locus, r, rng);
      const detail::Intervals fast = win.raw_window(b.lo, b.hi, b.sa, b.sb);
      const detail::Intervals general = win.raw_window_general(b.lo, b.hi, b.sa, b.sb);
      REQUIRE(fast.n == general.n);
      for (int i = 0; i < fast.n; ++i) {
        CHECK(fast.v[i].lo == general.v[i].lo);
        CHECK(fast.v[i].hi == general.v[i].hi);
      }
      ++compared;
      found += fast.empty() ? 0 : 1;
    }
  }
  CHECK(found > 10000);
  CHECK(found < compared - 10000);
}

TEST_CASE("locus window analytic front: one entry on an arc gives the full expressions' double") {
  // Random arcs (start angles over three turns, either direction, radii 1 mm to 50 cm), boxes about
  // points near them (so that the box meets the arc in every arrangement: entries by either axis,
  // corners, faces beyond the circle, empty windows), ranges within one arc: window_front_analytic
  // (which decides most of them from one inverse trigonometric call) must agree with the front of
  // raw_window (both axes' entries and exits) to the bit, and so must its emptiness.
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int compared = 0, found = 0;
  std::size_t arc_fronts = 0;
  for (int shape = 0; shape < 400; ++shape) {
    const double r = 1e-3 * std::pow(500.0, unit(rng));
    Locus locus(Vector2d(unit(rng) - 0.5, unit(rng) - 0.5) * 0.1);
    const double sweep = (unit(rng) < 0.5 ? -1.0 : 1.0) * (0.2 + 6.0 * unit(rng));
    const double a0 = detail::kTwoPi * (unit(rng) - 0.5) * 3.0;
    locus.arc(locus.start() - r * Vector2d(std::cos(a0), std::sin(a0)), sweep);
    MintimeStats stats;
    detail::LocusWindow win(locus, stats, 100000000, 60.0);
    const std::size_t before = stats.arc_fronts;
    for (int trial = 0; trial < 300; ++trial) {
      const TrialBox b = random_trial_box(locus, r, rng);
      double front = -1.0;
      const bool any = win.window_front_analytic(b.lo, b.hi, b.sa, b.sb, front);
      const detail::Intervals full = win.raw_window(b.lo, b.hi, b.sa, b.sb);
      REQUIRE(any == !full.empty());
      if (any) CHECK(front == full.front().lo);
      ++compared;
      found += any ? 1 : 0;
    }
    arc_fronts += stats.arc_fronts - before;
  }
  CHECK(found > 20000);
  CHECK(found < compared - 20000);
  // The fast path itself decided many of them (51 277 of 120 000 here), not only the full expressions.
  CHECK(arc_fronts > compared / 3);
}

// Largest distance from the path of points along the chord from s0 to s1.
static double chord_deviation(const Locus& locus, double s0, double s1) {
  const Vector2d a = locus.position(s0), b = locus.position(s1);
  double worst = 0.0;
  for (int k = 0; k <= 400; ++k) worst = std::max(worst, locus.distance_to(a + (b - a) * (k / 400.0)));
  return worst;
}

TEST_CASE("locus window chord cap: a step across a short blend arc may be as long as the arc's turning allows") {
  // Two lines meeting at 0.2 rad, blended by an arc of r = 0.2 mm (40 um long), chord tolerance
  // 10 um: sqrt(2 r tol) = 63 um was the cap of every step across the arc; the turning bound
  // 2 tol / tan(0.1) = 0.2 mm is the longest chord within 10 um of the path, and it holds.
  const double r = 2e-4, phi = 0.2, tol = 1e-5;
  Locus locus(Vector2d::Zero());
  locus.line_to(Vector2d(0.003, 0));
  locus.arc(Vector2d(0.003, r), phi);
  const Vector2d t(std::cos(phi), std::sin(phi));
  locus.line_to(locus.end() + 0.003 * t);
  MintimeStats stats;
  detail::LocusWindow win(locus, stats, 1000, 60.0);
  const Vector2d hv(1.0, 1.0);  // the speed cap off: only the chord's
  const double a0 = locus.segment_start(1), a1 = locus.segment_start(2);
  const double turning = 2.0 * tol / std::tan(0.5 * phi);
  for (double sa : {a0 - 1.5e-4, a0 - 1e-4, a0 - 5e-5, a0 - 1e-5}) {
    const double sb = std::max(sa + 1e-4, a1 + 1e-6);
    const double cap = win.step_cap(sa, locus.position(sa), sb, locus.position(sb), hv, false, tol, nullptr);
    CHECK(cap >= turning * (1 - 1e-12));
    CHECK(cap > std::sqrt(2.0 * r * tol));
    // Every step of the cap's length that covers the arc keeps its chord within the tolerance.
    CHECK(chord_deviation(locus, sa, sa + std::min(cap, sb - sa)) <= tol);
    CHECK(chord_deviation(locus, sa, sa + turning) <= tol);
  }
  // A step across the joint that stays inside the arc's first part turns less and may be longer still.
  const double part =
      win.step_cap(a0 - 1e-4, locus.position(a0 - 1e-4), a0 + 1e-5, locus.position(a0 + 1e-5), hv, false, tol, nullptr);
  CHECK(part > turning);
  CHECK(chord_deviation(locus, a0 - 1e-4, a0 - 1e-4 + std::min(part, 1.1e-4)) <= tol);
}

TEST_CASE("locus window chord cap: turns both ways count as the sine bound; one way beyond a half turn, none") {
  // An S of two arcs of r = 0.2 mm, 0.1 rad each way: 2 tol / sin(0.2) across both (more than
  // 2 tol / (tan(0.05) + 0.4)).
  const double r = 2e-4, tol = 1e-5;
  Locus locus(Vector2d::Zero());
  locus.line_to(Vector2d(0.001, 0));
  locus.arc(Vector2d(0.001, r), 0.1);
  const Segment& a = locus.segment(1);
  const Vector2d u = (a.end - a.center).normalized();
  locus.arc(a.end + r * u, -0.1);
  locus.line_to(locus.end() + 0.001 * Vector2d(1, 0));
  MintimeStats stats;
  detail::LocusWindow win(locus, stats, 1000, 60.0);
  const Vector2d hv(1.0, 1.0);
  const double sa = locus.segment_start(1) - 5e-5, sb = locus.segment_start(3) + 5e-5;
  CHECK(win.turning_chord_cap(sa, sb, tol) == doctest::Approx(2.0 * tol / std::sin(0.2)));
  const double cap = win.step_cap(sa, locus.position(sa), sb, locus.position(sb), hv, false, tol, nullptr);
  CHECK(chord_deviation(locus, sa, sa + std::min(cap, sb - sa)) <= tol);
  // Three quarters of a turn: the turning allows nothing beyond the radius's own caps.
  Locus hook(Vector2d::Zero());
  hook.line_to(Vector2d(0.001, 0));
  hook.arc(Vector2d(0.001, r), 1.5 * detail::kPi);
  detail::LocusWindow hw(hook, stats, 1000, 60.0);
  CHECK(hw.turning_chord_cap(0.0, hook.length(), tol) == 0.0);
}

TEST_CASE("locus window trial positions: within kTrialPositionUlps of the evaluated position on arcs, equal on lines") {
  // Random arcs (radii 1 mm to 50 cm, centres within 5 cm of the origin, start angles over three
  // turns, either direction) after a line, walked as trial rollouts walk them: forward by steps of
  // up to a tenth of a radian (re-anchored past kTrialRotationRad), now and then back to an earlier
  // point (the next trial). trial_at must stay within kTrialPositionUlps eps (|centre| + r) of at()
  // per axis, equal it on the line, and must have taken the rotation (not only new anchors: some
  // positions differ from at()).
  std::mt19937 rng(59);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double eps = std::numeric_limits<double>::epsilon();
  double worst = 0.0;
  int rotated = 0, compared = 0;
  for (int shape = 0; shape < 400; ++shape) {
    const double r = 1e-3 * std::pow(500.0, unit(rng));
    Locus locus(Vector2d(unit(rng) - 0.5, unit(rng) - 0.5) * 0.1);
    locus.line_to(locus.start() + Vector2d(unit(rng) - 0.5, unit(rng) - 0.5) * 0.01);
    const double sweep = (unit(rng) < 0.5 ? -1.0 : 1.0) * (0.2 + 6.0 * unit(rng));
    const double a0 = detail::kTwoPi * (unit(rng) - 0.5) * 3.0;
    const Vector2d centre = locus.end() - r * Vector2d(std::cos(a0), std::sin(a0));
    locus.arc(centre, sweep);
    MintimeStats stats;
    detail::LocusWindow win(locus, stats, 100000000, 60.0);
    const double line = locus.segment(0).length_m, scale = centre.cwiseAbs().maxCoeff() + r;
    double s = 0.0;
    for (int step = 0; step < 400; ++step) {
      s = unit(rng) < 0.05 ? locus.length() * unit(rng) : std::min(locus.length(), s + 0.1 * r * unit(rng));
      const Vector2d fast = win.trial_at(s), exact = win.at(s);
      if (s < line) {
        REQUIRE(fast == exact);
        continue;
      }
      worst = std::max(worst, (fast - exact).cwiseAbs().maxCoeff() / (eps * scale));
      rotated += fast != exact ? 1 : 0;
      ++compared;
    }
  }
  CHECK(worst <= detail::LocusWindow::kTrialPositionUlps);
  CHECK(rotated > compared / 10);  // 17% here: the others rotate to the very double
  MESSAGE("trial_at: worst " << worst << " eps (|centre| + r), " << rotated << " of " << compared
                             << " differ from at()");
}

TEST_CASE("locus window chord cap within one arc: kept per segment, the same double, anew for another tolerance") {
  // perf-call: step_cap keeps each segment's arc_step_for_chord (an acos per capped step before).
  // A window asked with alternating tolerances, on two arcs, must give each
  // tolerance's own step every time.
  Locus locus(Vector2d::Zero());
  locus.line_to(Vector2d(0.01, 0.0));
  locus.arc(Vector2d(0.01, 0.003), 1.0);
  locus.arc(locus.end() + 0.001 * Vector2d(-std::sin(1.0), std::cos(1.0)), 0.8);
  MintimeStats stats;
  detail::LocusWindow win(locus, stats, 1000, 60.0);
  const Vector2d hv(1.0, 1.0);
  int checked = 0;
  for (int rep = 0; rep < 3; ++rep)
    for (double tol : {1e-5, 2e-7, 1e-5, 3e-6})
      for (std::size_t k = 1; k < locus.segment_count(); ++k) {
        const Segment& seg = locus.segment(k);
        const double sa = locus.segment_start(k) + 0.1 * seg.length_m, sb = sa + 0.3 * seg.length_m;
        const double cap = win.step_cap(sa, locus.position(sa), sb, locus.position(sb), hv, false, tol, nullptr);
        CHECK(cap == detail::arc_step_for_chord(seg.radius_m, tol));
        ++checked;
      }
  CHECK(checked == 24);
}

TEST_CASE("locus window segment cursor: the same segment and position as the Locus, walking either way or jumping") {
  // A rounded rectangle (8 segments), an S and a single line: every joint, the doubles either side
  // of it, before the start, past the end, and random arc lengths in walks forward, back and jumps.
  std::vector<Locus> loci{make_rounded_rectangle(0.10, 0.05, 0.01), make_s_locus(0.01)};
  Locus line(Vector2d::Zero());
  line.line_to(Vector2d(0.02, 0.01));
  loci.push_back(line);
  std::mt19937 rng(12);
  int checked = 0, moved = 0;
  for (const Locus& locus : loci) {
    MintimeStats stats;
    detail::LocusWindow win(locus, stats, 100000000, 60.0);
    const double L = locus.length();
    std::vector<double> probes{-1.0,
                               -0.0,
                               0.0,
                               L,
                               std::nextafter(L, -1.0),
                               std::nextafter(L, 2.0 * L),
                               2.0 * L,
                               std::numeric_limits<double>::quiet_NaN()};
    for (std::size_t k = 0; k <= locus.segment_count(); ++k) {
      const double j = locus.segment_start(k);
      probes.insert(probes.end(), {j, std::nextafter(j, -1.0), std::nextafter(j, 2.0 * L)});
    }
    std::uniform_real_distribution<double> us(-0.01 * L, 1.01 * L), step(-0.002 * L, 0.01 * L);
    double s = 0.0;
    for (int i = 0; i < 20000; ++i) {
      s = i % 50 == 0 ? us(rng) : s + step(rng);  // mostly forward, some steps back, a jump every 50
      probes.push_back(s);
    }
    std::size_t last = 0;
    for (int pass = 0; pass < 2; ++pass) {
      for (double p : probes) {
        const std::size_t k = win.segment_at(p);
        CHECK(k == locus.segment_at(p));
        if (!std::isnan(p)) {  // the position too, to the bit (lines evaluated in the window's own copy)
          const Vector2d q = win.at(p), want = locus.position(p);
          CHECK((q.x() == want.x() && q.y() == want.y()));
        }
        moved += k != last ? 1 : 0;
        last = k;
        ++checked;
      }
      std::reverse(probes.begin(), probes.end());
    }
  }
  CHECK(checked > 100000);
  CHECK(moved > 1000);  // the walks cross joints often, so the cursor's neighbour steps are exercised
}
