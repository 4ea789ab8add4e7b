#include <doctest/doctest.h>

#include <cmath>
#include <set>
#include <vector>

#include "servotraj/blend.hpp"
#include "servotraj/errors.hpp"
#include "servotraj/g2_blend.hpp"
#include "servotraj/locus.hpp"

using namespace servotraj;
using Eigen::Vector2d;

namespace {

constexpr double kPi = 3.14159265358979323846;

// What every smoothing must give: the programmed ends, every piece within the tolerance of the
// programmed path, curvature continuous except at the reported stops, tangents continuous
// except where the input had a corner left sharp.
void check_smoothed(const Locus& programmed, const G2Smoothed& g, double tol, double sample_m) {
  const Locus& p = g.path;
  CHECK((p.start() - programmed.start()).norm() < 1e-15);
  CHECK((p.end() - programmed.end()).norm() < 1e-12);
  CHECK(max_deviation(p, programmed, sample_m) <= tol);
  REQUIRE(g.segment_deviation_m.size() == p.segment_count());
  REQUIRE(g.source_s_m.size() == p.segment_count());
  for (double d : g.segment_deviation_m) CHECK(d <= tol);
  const std::vector<double> jumps = p.curvature_jumps(1e-6);
  REQUIRE(jumps.size() == g.stops_s.size());
  for (std::size_t i = 0; i < jumps.size(); ++i) CHECK(jumps[i] == doctest::Approx(g.stops_s[i]).epsilon(1e-12));
  for (std::size_t i = 1; i < p.segment_count(); ++i)
    CHECK((p.segment(i).start - p.segment(i - 1).end).norm() < 1e-12);
}

double steepest_rate(const Locus& p) {
  double worst = 0;
  for (const Segment& s : p.segments()) worst = std::max(worst, std::abs(s.curvature_rate()));
  return worst;
}

}  // namespace

TEST_CASE("S with 50 um: its inflection becomes one gentle clothoid pair within the tolerance") {
  const double r = 0.01, tol = 50e-6;
  const Locus s = make_s_locus(r);
  const G2Smoothed g = smooth_curvature_detailed(s, tol);
  CHECK(g.smoothed == 1);
  CHECK(g.stops_s.empty());
  REQUIRE(g.path.segment_count() == 4);
  CHECK(g.path.segment(1).kind == SegmentKind::Clothoid);
  CHECK(g.path.segment(2).kind == SegmentKind::Clothoid);
  CHECK(g.path.segment(1).blend);
  check_smoothed(s, g, tol, 1e-6);
  // As gentle as the tolerance allows: the ramp spans millimetres (an infinitely short blend would
  // be a jump), and the overshoot it needs stays small.
  CHECK(steepest_rate(g.path) < 1e5);
  double tightest = 0;
  for (const Segment& seg : g.path.segments()) tightest = std::max(tightest, seg.max_abs_curvature());
  CHECK(tightest < 1.05 / r);
  // The tolerance is used: the deviation reaches most of it.
  CHECK(max_deviation(g.path, s, 1e-6) > 0.5 * tol);
}

TEST_CASE("V, a filleted polyline and a rounded rectangle: every line-arc joint smoothed") {
  SUBCASE("V") {
    const Locus v = make_v_locus(0.05, 0.005);
    const G2Smoothed g = smooth_curvature_detailed(v, 20e-6);
    CHECK(g.smoothed == 2);
    check_smoothed(v, g, 20e-6, 2e-6);
  }
  SUBCASE("rounded rectangle") {
    const Locus rect = make_rounded_rectangle(0.04, 0.03, 0.004);
    const G2Smoothed g = smooth_curvature_detailed(rect, 30e-6);
    CHECK(g.smoothed == 8);
    check_smoothed(rect, g, 30e-6, 2e-6);
  }
  SUBCASE("arc-arc joint of different curvature turning the same way") {
    Locus l(Vector2d(0.01, 0));
    l.arc(Vector2d::Zero(), kPi / 2);        // r = 10 mm
    l.arc(Vector2d(0, 0.005), kPi / 2);     // r = 5 mm, tangent at (0, 0.01)
    REQUIRE(l.corners().empty());
    const G2Smoothed g = smooth_curvature_detailed(l, 10e-6);
    CHECK(g.smoothed == 1);
    check_smoothed(l, g, 10e-6, 1e-6);
  }
}

TEST_CASE("sharp corners: rounded within part of the tolerance, then both of their joints smoothed") {
  const double tol = 100e-6;
  const Locus poly =
      make_polyline({Vector2d(0, 0), Vector2d(0.02, 0), Vector2d(0.02, 0.015), Vector2d(0.035, 0.03)});
  const G2Smoothed g = smooth_curvature_detailed(poly, tol);
  CHECK(g.smoothed == 4);  // two corners, each a blend arc with a joint at either end
  CHECK(g.path.corners().empty());
  check_smoothed(poly, g, tol, 2e-6);
}

TEST_CASE("tags stay on the pieces: a transition carries the tags of the pieces it joins") {
  Locus l(Vector2d::Zero());
  l.line_to(Vector2d(0.02, 0), 11);
  l.arc(Vector2d(0.02, 0.01), kPi / 2, 12);
  l.line_to(Vector2d(0.03, 0.03), 13);  // tangent to the arc's end
  const G2Smoothed g = smooth_curvature_detailed(l, 20e-6);
  CHECK(g.smoothed == 2);
  std::set<int> tags;
  for (const Segment& s : g.path.segments()) tags.insert(s.tag);
  CHECK(tags == std::set<int>{11, 12, 13});
  CHECK(g.path.segment(0).tag == 11);
  CHECK(g.path.segment(1).tag == 11);  // the first clothoid leaves the line
  CHECK(g.path.segment(2).tag == 12);  // the second lands on the arc
  CHECK(g.path.segment(g.path.segment_count() - 1).tag == 13);
}

TEST_CASE("tolerance 0 is the identity, with every curvature jump a stop") {
  const Locus v = make_v_locus(0.05, 0.005);
  const G2Smoothed g = smooth_curvature_detailed(v, 0.0);
  REQUIRE(g.path.segment_count() == v.segment_count());
  for (std::size_t i = 0; i < v.segment_count(); ++i) {
    CHECK(g.path.segment(i).kind == v.segment(i).kind);
    CHECK((g.path.segment(i).end - v.segment(i).end).norm() == 0.0);
  }
  CHECK(g.smoothed == 0);
  CHECK(g.stops_s == v.curvature_jumps());
  CHECK(smooth_curvature(v, 0.0).length() == v.length());
  CHECK_THROWS_AS(smooth_curvature(v, -1e-6), InvalidInput);
  CHECK_THROWS_AS(smooth_curvature(v, NAN), InvalidInput);
}

TEST_CASE("joints whose transition cannot fit stay jumps and are reported as stops") {
  // A corner between pieces of 3 um and an arc of 3 um: no room for any transition.
  Locus l(Vector2d::Zero());
  l.line_to(Vector2d(3e-6, 0));
  l.arc(Vector2d(3e-6, 1e-3), 3e-3);
  l.line_to(l.end() + Vector2d(0.01, 0.002));
  const G2Smoothed g = smooth_curvature_detailed(l, 1e-9);
  CHECK(g.stops_s.size() >= 1);
  check_smoothed(l, g, 1e-9, 1e-7);
  // A reversal is a corner blend_corners keeps sharp: it stays a stop.
  const Locus back = make_polyline({Vector2d(0, 0), Vector2d(0.01, 0), Vector2d(0.005, 0)});
  const G2Smoothed gb = smooth_curvature_detailed(back, 50e-6);
  CHECK(gb.stops_s.size() == 1);
  CHECK(gb.smoothed == 0);
}

TEST_CASE("blend_corners keeps a smoothed path's clothoids as they are and leaves their corners sharp") {
  const Locus s = smooth_curvature(make_s_locus(0.01), 50e-6);
  const BlendedLocus b = blend_corners_detailed(s, std::vector<double>{1e-4});
  REQUIRE(b.locus.segment_count() == s.segment_count());
  for (std::size_t i = 0; i < s.segment_count(); ++i) {
    CHECK(b.locus.segment(i).kind == s.segment(i).kind);
    CHECK(b.locus.segment(i).length_m == s.segment(i).length_m);
  }
  // A corner right after a clothoid: no fillet there (the geometry knows lines and arcs only).
  Locus c(Vector2d::Zero());
  c.append_segment(make_clothoid(Vector2d::Zero(), 0.0, 0.0, 1e3, 0.01));
  c.line_to(c.end() + Vector2d(0.0, 0.01));
  const BlendedLocus bc = blend_corners_detailed(c, std::vector<double>{1e-4});
  REQUIRE(bc.sharp.size() == 1);
  CHECK(bc.sharp[0]);
  CHECK(bc.locus.segment_count() == 2);
}
