#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "servotraj/blend.hpp"
#include "servotraj/errors.hpp"

using namespace servotraj;
using Eigen::Vector2d;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Rng {
  std::uint64_t state;
  double uniform() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  }
  double log_uniform(double lo, double hi) { return lo * std::pow(hi / lo, uniform()); }
};

Vector2d rotate(const Vector2d& v, double a) {
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}

// A turn at a joint: none, nearly collinear, moderate, or close to a reversal.
double random_turn(Rng& rng) {
  const double pick = rng.uniform(), side = rng.uniform() < 0.5 ? -1.0 : 1.0;
  if (pick < 0.1) return 0.0;
  if (pick < 0.25) return side * rng.log_uniform(1e-8, 1e-3);
  if (pick < 0.9) return side * rng.uniform() * 2.5;
  return side * (kPi - rng.log_uniform(1e-6, 0.5));
}

Locus random_polyline(Rng& rng, int points) {
  Vector2d at(0, 0), dir(1, 0);
  Locus l(at);
  for (int k = 1; k < points; ++k) {
    dir = rotate(dir, random_turn(rng));
    at += rng.log_uniform(3e-6, 1e-2) * dir;
    l.line_to(at, k);
  }
  return l;
}

Locus random_chain(Rng& rng, int pieces) {
  Vector2d at(0, 0), dir(1, 0);
  Locus l(at);
  for (int k = 0; k < pieces; ++k) {
    dir = rotate(dir, random_turn(rng));
    if (rng.uniform() < 0.5) {
      at += rng.log_uniform(3e-6, 1e-2) * dir;
      l.line_to(at, k);
    } else {
      const double r = rng.log_uniform(1e-5, 0.05), side = rng.uniform() < 0.5 ? -1.0 : 1.0;
      const double sweep = side * std::max(rng.log_uniform(1e-3, 4.0), 4e-6 / r);
      const Vector2d c = at + side * r * Vector2d(-dir.y(), dir.x());
      l.arc(c, sweep, k);
      at = l.end();
      dir = l.segments().back().tangent(l.segments().back().length_m);
    }
  }
  return l;
}

std::vector<double> random_tolerances(Rng& rng, std::size_t joints) {
  std::vector<double> tol(joints);
  for (double& t : tol) t = rng.uniform() < 0.1 ? 0.0 : rng.log_uniform(1e-7, 1e-3);
  return tol;
}

// The blended path: same ends, continuous, tangent at every blend, corners only where reported sharp,
// every segment within its reported bound (sampled densely), every bound within its joint's tolerance.
void check_blend(const Locus& original, const BlendedLocus& b, const std::vector<double>& tol) {
  const Locus& out = b.locus;
  CHECK((out.start() - original.start()).norm() == 0.0);
  CHECK((out.end() - original.end()).norm() == 0.0);
  REQUIRE(b.segment_deviation_m.size() == out.segment_count());
  REQUIRE(b.source_s_m.size() == out.segment_count());
  double max_tol = 0;
  for (std::size_t j = 0; j < b.deviation_m.size(); ++j) {
    const double t = tol.size() == 1 ? tol[0] : tol[j];
    max_tol = std::max(max_tol, t);
    CHECK(b.deviation_m[j] <= t);
    if (t == 0.0) CHECK(b.radius_m[j] == 0.0);
  }
  std::size_t blends = 0;
  for (std::size_t i = 0; i < out.segment_count(); ++i) {
    const Segment& s = out.segment(i);
    const double bound = b.segment_deviation_m[i];
    CHECK(s.length_m >= kMinPiece_m);
    CHECK(bound <= max_tol);
    if (i > 0) CHECK((s.start - out.segment(i - 1).end).norm() == 0.0);
    double worst = 0;
    for (int q = 0; q <= 400; ++q) worst = std::max(worst, original.distance_to(s.position(s.length_m * q / 400)));
    CHECK(worst <= bound + 1e-12);
    // The source arc length is where the programmed path passes near the segment's start.
    // (exactly, unless the piece it starts on is a merged one).
    const double on = s.blend ? b.segment_deviation_m[i - 1] : bound;
    CHECK((original.position(b.source_s_m[i]) - s.start).norm() <= (on > 0 ? 2e-5 : 1e-9));
    if (i > 0) CHECK(b.source_s_m[i] >= b.source_s_m[i - 1] - 1e-12);
    // Hinted by it, the programmed path near the segment's midpoint is within the segment's bound.
    {
      Eigen::MatrixX2d mid(1, 2);
      mid.row(0) = s.position(0.5 * s.length_m).transpose();
      Eigen::VectorXd hint(1);
      hint[0] = b.source_s_m[i] + 0.5 * s.length_m;
      CHECK(original.distances_to(mid, hint, 2 * s.length_m + 1e-2)[0] <= bound + 1e-12);
    }
    if (!s.blend) continue;
    ++blends;
    REQUIRE(i > 0);
    REQUIRE(i + 1 < out.segment_count());
    const Segment& prev = out.segment(i - 1);
    const Segment& next = out.segment(i + 1);
    CHECK((prev.tangent(prev.length_m) - s.tangent(0)).norm() < 1e-9);
    CHECK((s.tangent(s.length_m) - next.tangent(0)).norm() < 1e-9);
    CHECK(s.tag == prev.tag);
  }
  std::size_t sharp = 0, with_radius = 0;
  for (std::size_t j = 0; j < b.sharp.size(); ++j) {
    sharp += b.sharp[j];
    with_radius += b.radius_m[j] > 0;
  }
  CHECK(blends == with_radius);
  CHECK(out.corners(1e-8).size() == sharp);
}

}  // namespace

TEST_CASE(
    "two lines: the exact fillet, tangent length R tan(phi/2), the corner R (1 / cos(phi/2) - 1) = tolerance from it") {
  const Locus l = make_polyline({{0, 0}, {0.01, 0}, {0.01, 0.01}});
  const BlendedLocus b = blend_corners_detailed(l, {1e-4});
  REQUIRE(b.locus.segment_count() == 3);
  const double r = 1e-4 / (1 / std::cos(kPi / 4) - 1);
  CHECK(b.radius_m[0] == doctest::Approx(r).epsilon(2e-6));
  CHECK(b.deviation_m[0] == doctest::Approx(1e-4).epsilon(2e-6));
  CHECK(b.deviation_m[0] <= 1e-4);
  const Segment& arc = b.locus.segment(1);
  CHECK(arc.blend);
  CHECK(arc.sweep_rad == doctest::Approx(kPi / 2));
  CHECK((arc.start - Vector2d(0.01 - arc.radius_m, 0)).norm() < 1e-15);
  CHECK((arc.end - Vector2d(0.01, arc.radius_m)).norm() < 1e-15);
  // The arc's middle is R (1 - cos(phi/2)) from both lines, the corner the tolerance from the arc.
  CHECK(max_deviation(b.locus, l, 1e-7) == doctest::Approx(r * (1 - std::cos(kPi / 4))).epsilon(1e-6));
  CHECK(b.locus.distance_to(Vector2d(0.01, 0)) == doctest::Approx(1e-4).epsilon(2e-6));
  CHECK(b.locus.corners().empty());
}

TEST_CASE("a raster whose 10 um step-overs merge into its passes keeps every pass: near reversals stay sharp") {
  // Passes of 10 mm joined by step-overs of 10 um less a rounding (below kShortPiece_m, so merged):
  // each merged pass turns back by pi - 2 mrad into the next. A fillet bounded only by its distance
  // from the lines took half of both passes (5 mm) within 5 um of them.
  std::vector<Vector2d> pts{{0, 0}};
  for (int k = 0; k < 6; ++k) {
    const double x = k % 2 == 0 ? 0.01 : 0.0, y = pts.back().y();
    pts.push_back({x, y});
    pts.push_back({x, y + 9.999999999999999e-06});
  }
  const Locus l = make_polyline(pts);
  const BlendedLocus b = blend_corners_detailed(l, {1e-4});
  check_blend(l, b, {1e-4});
  CHECK(b.locus.segment_count() < l.segment_count());  // the step-overs merged
  // Every point of the programmed raster is within the tolerance of the blended path.
  CHECK(max_deviation(l, b.locus, 1e-5) <= 1e-4);
  CHECK(b.locus.length() >= l.length() - 12 * 2e-5);
}

TEST_CASE("a zigzag raster at a 0.1 mm pitch blended within 0.1 mm passes within it of every corner") {
  // Lines of 10 mm turning back by pi - 20 mrad: a fillet of 50 um radius with its tangent points
  // 5 mm back stays within 49.5 um of both lines but 5 mm from the corner.
  std::vector<Vector2d> pts{{0, 0}};
  for (int k = 1; k <= 6; ++k) pts.push_back({k % 2 == 1 ? 0.01 : 0.0, 1e-4 * k});
  const Locus l = make_polyline(pts);
  const BlendedLocus b = blend_corners_detailed(l, {1e-4});
  check_blend(l, b, {1e-4});
  for (std::size_t j = 1; j + 1 < pts.size(); ++j) CHECK(b.locus.distance_to(pts[j]) <= 1e-4);
  CHECK(max_deviation(l, b.locus, 1e-5) <= 1e-4);
}

TEST_CASE("room: a blend takes at most half of each neighbour, so consecutive blends never overlap") {
  // A 1 mm middle leg between two right angles and a generous tolerance.
  const Locus l = make_polyline({{0, 0}, {0.01, 0}, {0.01, 0.001}, {0, 0.001}});
  const BlendedLocus b = blend_corners_detailed(l, {1e-3});
  REQUIRE(b.locus.segment_count() == 5);
  CHECK(b.radius_m[0] == doctest::Approx(0.0005 - kMinPiece_m).epsilon(1e-8));
  CHECK(b.locus.segment(2).length_m == doctest::Approx(2 * kMinPiece_m).epsilon(1e-6));
  CHECK(b.deviation_m[0] < 1e-3);
  check_blend(l, b, {1e-3});
}

TEST_CASE("tolerance 0 keeps a corner sharp; tangent joints are untouched; per-joint tolerances") {
  const Locus l = make_polyline({{0, 0}, {0.01, 0}, {0.01, 0.01}, {0.02, 0.01}});
  const BlendedLocus b = blend_corners_detailed(l, {0.0, 2e-5});
  CHECK(b.sharp[0]);
  CHECK_FALSE(b.sharp[1]);
  CHECK(b.radius_m[0] == 0.0);
  CHECK(b.deviation_m[1] <= 2e-5);
  CHECK(b.locus.corners().size() == 1);
  check_blend(l, b, {0.0, 2e-5});
  const Locus s = make_s_locus(0.01);  // tangent (only the curvature jumps)
  const BlendedLocus bs = blend_corners_detailed(s, {1e-4});
  CHECK(bs.locus.segment_count() == 2);
  CHECK_FALSE(bs.sharp[0]);
  CHECK((bs.locus.segment(0).end - s.segment(0).end).norm() == 0.0);
  CHECK(blend_corners(l, 0.0).segment_count() == l.segment_count());
}

TEST_CASE("bad tolerances are refused with a reason") {
  const Locus l = make_polyline({{0, 0}, {0.01, 0}, {0.01, 0.01}, {0.02, 0.01}});
  CHECK_THROWS_AS(blend_corners(l, -1e-6), InvalidInput);
  CHECK_THROWS_AS(blend_corners(l, std::nan("")), InvalidInput);
  try {
    blend_corners(l, std::vector<double>{1e-5, 1e-5, 1e-5});
    FAIL("three tolerances for two joints should be refused");
  } catch (const InvalidInput& e) {
    CHECK(std::string(e.what()).find("2 interior joints") != std::string::npos);
  }
}

TEST_CASE("line-arc and arc-arc corners: a tangent arc trimmed exactly on both pieces") {
  Locus l(Vector2d(0, 0));
  l.line_to(Vector2d(0.01, 0), 1);
  l.arc(Vector2d(0.01, 0.005) + Vector2d(0.005, 0), kPi / 2, 2);  // leaves at 45 degrees' worth of jump
  l.arc(l.end() + Vector2d(0, -0.003), -kPi / 3, 3);
  l.line_to(l.end() + Vector2d(0.01, 0.0), 4);
  REQUIRE(l.corners().size() == 3);
  const BlendedLocus b = blend_corners_detailed(l, {5e-5});
  for (bool s : b.sharp) CHECK_FALSE(s);
  check_blend(l, b, {5e-5});
  CHECK(b.locus.corners().empty());
  // The bound holds both ways and is tight: the densest sampling gets within 1% of it.
  const double bound = *std::max_element(b.deviation_m.begin(), b.deviation_m.end());
  const double both = std::max(max_deviation(b.locus, l, 1e-7), max_deviation(l, b.locus, 1e-7));
  CHECK(both <= bound);
  CHECK(both > 0.99 * bound);
}

TEST_CASE("a CAM turn-around with a 1.3 um flat is blended as one corner, not left as two stops") {
  // cncjs_tball-pocket.gcode lines 127-129 (mm): two corners 1.28 um apart, no room for a blend at either.
  const Locus l = make_polyline(
      {{82.5470e-3, -49.9036e-3}, {82.7035e-3, -49.8571e-3}, {82.7027e-3, -49.8581e-3}, {82.6458e-3, -49.9511e-3}});
  REQUIRE(l.corners().size() == 2);
  const BlendedLocus b = blend_corners_detailed(l, {5e-5});
  CHECK(b.locus.corners().empty());
  CHECK(b.locus.segment_count() == 3);
  CHECK_FALSE(b.sharp[0]);
  CHECK_FALSE(b.sharp[1]);
  // One joint is merged away (within the flat's chord), the other carries the blend arc.
  CHECK(std::min(b.deviation_m[0], b.deviation_m[1]) <= 1.3e-6);
  CHECK((b.radius_m[0] > 0) != (b.radius_m[1] > 0));
  check_blend(l, b, {5e-5});
  // With an exact stop at either joint nothing is merged.
  const BlendedLocus exact = blend_corners_detailed(l, {0.0, 5e-5});
  CHECK(exact.sharp[0]);
  check_blend(l, exact, {0.0, 5e-5});
}

TEST_CASE("a short piece merges only with a neighbour at its own speed cap") {
  // A 5.4 um move at F6 between two at F600 (mm/min): merged into its neighbour, it would be crossed
  // at the neighbour's F.
  const Locus l = make_polyline({{0, 0}, {10e-3, 0}, {10.005e-3, 0.002e-3}, {20e-3, 0}});
  const double fast = 0.01, slow = 0.0001;
  const BlendedLocus merged = blend_corners_detailed(l, {1e-5}, {fast, fast, fast});
  CHECK(merged.locus.segment_count() < 5);
  const BlendedLocus kept = blend_corners_detailed(l, {1e-5}, {fast, slow, fast});
  check_blend(l, kept, {1e-5});
  // The slow piece is still there: a line of its own, not a blend, between the two joints.
  int slow_lines = 0;
  for (const Segment& seg : kept.locus.segments())
    if (!seg.blend && seg.length_m < 10e-6) ++slow_lines;
  CHECK(slow_lines == 1);
  CHECK_THROWS_AS(blend_corners_detailed(l, {1e-5}, {fast, fast}), InvalidInput);
}

TEST_CASE("out-and-back spikes of 3.8 um at a polyline's vertices are dropped, both ways within the tolerance") {
  // pcb2gcode's isolation paths (inch, G64 P0.0004): a 3.8 um move out and back at each vertex. Each
  // spike merged in two steps; summing their drifts (3.8 um twice against half the 10.16 um budget)
  // refused the second, and the spike stayed as 1 um blend arcs.
  const double in = 0.0254, tol = 0.0004 * in;
  std::vector<Vector2d> pts{{0, 0}};
  const double v[][2] = {{0.02907, 0.00742}, {0.05873, 0.01191}, {0.08636, 0.02359}, {0.11502, 0.03245}};
  for (const auto& p : v) {
    const Vector2d at(p[0] * in, p[1] * in);
    pts.push_back(at);
    pts.push_back(at + Vector2d(-0.00012 * in, 0.00009 * in));
    pts.push_back(at);
  }
  const Locus l = make_polyline(pts);
  const BlendedLocus b = blend_corners_detailed(l, {tol});
  check_blend(l, b, {tol});
  for (const Segment& seg : b.locus.segments()) {
    CHECK(seg.length_m >= 10e-6);
    if (seg.blend) CHECK(seg.radius_m > 100e-6);
  }
  CHECK(b.locus.segment_count() == 7);  // four lines, three fillets
  // The programmed path, its spikes' tips too, from the blended one.
  CHECK(max_deviation(l, b.locus, 1e-6) <= tol);
}

TEST_CASE("a spike taller than half the tolerance is dropped whole when its tip is within it, kept beyond") {
  // pcb2gcode (mill_masking_voronoi, lines 126-127): 72 um, 5.2 um out, 5.2 um back, 113 um. Merged
  // one piece at a time, the first half drifts 5.2 um, over half of the 10.16 um budget: the spike
  // stayed, with a stop at its tip (a reversal) and two 1.8 um blends.
  const auto spiked = [](double height) {
    const Vector2d a(72e-6, 0), tip = a + height * Vector2d(0.2, 1).normalized();
    return make_polyline({{0, 0}, a, tip, a, a + 113e-6 * Vector2d(1, -0.3).normalized()});
  };
  const double tol = 10.16e-6;
  const Locus l = spiked(5.2e-6);
  const BlendedLocus b = blend_corners_detailed(l, {tol});
  check_blend(l, b, {tol});
  CHECK(b.locus.segment_count() == 3);  // line, fillet, line
  CHECK(std::count(b.sharp.begin(), b.sharp.end(), true) == 0);
  CHECK(max_deviation(l, b.locus, 1e-7) <= tol);
  // A 9 um spike at 8 um: its tip would be beyond the tolerance, so it stays (passed at rest).
  const Locus tall = spiked(9e-6);
  const BlendedLocus kept = blend_corners_detailed(tall, {8e-6});
  check_blend(tall, kept, {8e-6});
  CHECK(kept.sharp[1]);
  CHECK(max_deviation(tall, kept.locus, 1e-7) <= 8e-6);
}

TEST_CASE("random polylines with out-and-back spikes (500, seeded): within tolerance both ways") {
  Rng rng{20261217};
  for (int trial = 0; trial < 500; ++trial) {
    Vector2d at(0, 0), dir(1, 0);
    std::vector<Vector2d> pts{at};
    const int vertices = 2 + static_cast<int>(rng.uniform() * 8);
    for (int k = 0; k < vertices; ++k) {
      dir = rotate(dir, random_turn(rng));
      at += rng.log_uniform(2e-5, 1e-2) * dir;
      pts.push_back(at);
      if (rng.uniform() < 0.6) {  // a spike of 1-9 um in any direction, some with a flat at its tip
        const Vector2d tip = at + rng.log_uniform(1e-6, 9e-6) * rotate(Vector2d(1, 0), 2 * kPi * rng.uniform());
        pts.push_back(tip);
        if (rng.uniform() < 0.3)
          pts.push_back(tip + rng.log_uniform(1e-6, 5e-6) * rotate(dir, 2 * kPi * rng.uniform()));
        pts.push_back(at);
      }
    }
    pts.push_back(at + 1e-3 * dir);
    const Locus l = make_polyline(pts);
    if (l.segment_count() < 2) continue;
    const std::vector<double> tol{rng.log_uniform(2e-6, 5e-5)};
    INFO("trial ", trial);
    const BlendedLocus b = blend_corners_detailed(l, tol);
    check_blend(l, b, tol);
    CHECK(max_deviation(l, b.locus, 1e-5) <= tol[0] + 1e-12);
  }
}

TEST_CASE("random polylines (2000, seeded): within tolerance everywhere, tangent at every blend, same ends") {
  Rng rng{20261216};
  for (int trial = 0; trial < 2000; ++trial) {
    const Locus l = random_polyline(rng, 2 + static_cast<int>(rng.uniform() * 12));
    if (l.segment_count() < 2) continue;
    const std::vector<double> tol = random_tolerances(rng, l.segment_count() - 1);
    INFO("trial ", trial);
    check_blend(l, blend_corners_detailed(l, tol), tol);
  }
}

TEST_CASE("random line/arc chains (2000, seeded): within tolerance everywhere, tangent at every blend, same ends") {
  Rng rng{77};
  std::size_t blended = 0, corners = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Locus l = random_chain(rng, 2 + static_cast<int>(rng.uniform() * 10));
    if (l.segment_count() < 2) continue;
    const std::vector<double> tol = random_tolerances(rng, l.segment_count() - 1);
    INFO("trial ", trial);
    const BlendedLocus b = blend_corners_detailed(l, tol);
    check_blend(l, b, tol);
    for (std::size_t j = 0; j < tol.size(); ++j) {
      // Corners with room for a blend of 1 um or more: neighbours of 0.1 mm, 10 um tolerance, no reversal.
      const Segment &p = l.segment(j), &q = l.segment(j + 1);
      const double turn = std::acos(std::clamp(p.tangent(p.length_m).dot(q.tangent(0)), -1.0, 1.0));
      if (tol[j] < 1e-5 || p.length_m < 1e-4 || q.length_m < 1e-4 || turn > 2.5 || turn < 1e-3) continue;
      ++corners;
      blended += b.radius_m[j] > 0;
    }
  }
  MESSAGE("blended ", blended, " of ", corners, " corners with room");
  CHECK(blended >= 0.99 * corners);
}

TEST_CASE("a short full circle merged into its neighbour is kept within the tolerance of the blended path") {
  // A 6.3 um circle (r = 1 um) between two lines at one F: its chord is 0, so merging it into the
  // line before it (dropping it) counted a drift of 0, and the 1 um tolerance let it go: the circle's
  // far side lay 2 um from the blended path. An arc's drift is its reach from the end the merged line
  // keeps (the diameter beyond a half turn).
  Locus l(Vector2d(0, 0));
  l.line_to(Vector2d(50e-6, 0), 2);
  l.arc(Vector2d(49e-6, 0), -2 * kPi, 3);
  l.line_to(Vector2d(100e-6, 10e-6), 5);
  for (const double tol : {1e-6, 1e-5}) {
    INFO("tolerance ", tol);
    const BlendedLocus b = blend_corners_detailed(l, {tol}, {0.05, 0.05, 0.05});
    check_blend(l, b, {tol});
    CHECK(max_deviation(l, b.locus, 1e-8) <= tol + 1e-12);
  }
}
