// Locus construction, corner blending and the batched path distance on CAM-sized polylines: a
// pocket-like spiral of short G1 moves (rounded to 0.1 um, with repeated points and sub-micrometre
// moves as CAM writes them) and a chain of arcs and lines. Prints figures; asserts nothing.
// Usage: locus_bench [segments] [repeats]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "servotraj/blend.hpp"
#include "servotraj/locus.hpp"
#include "timing.hpp"

using namespace servotraj;
using Eigen::Vector2d;

namespace {

using servotraj::bench::best_ms;

double round_to(double x, double q) { return std::round(x / q) * q; }

// A square-ish spiral pocket: n moves of 0.05..0.5 mm, a corner every few moves, every 50th move
// repeated and every 37th below a micrometre, coordinates rounded to 0.1 um.
std::vector<Vector2d> pocket(int n) {
  std::vector<Vector2d> pts{{0, 0}};
  double a = 0;
  for (int k = 1; k < n; ++k) {
    if (k % 50 == 0) {
      pts.push_back(pts.back());
      continue;
    }
    const double step = k % 37 == 0 ? 4e-7 : 5e-5 + 4.5e-4 * (0.5 + 0.5 * std::sin(0.37 * k));
    a += (k % 7 == 0) ? 1.2 : 0.004 * std::sin(0.01 * k);
    const Vector2d p = pts.back() + step * Vector2d(std::cos(a), std::sin(a));
    pts.emplace_back(round_to(p.x(), 1e-7), round_to(p.y(), 1e-7));
  }
  return pts;
}

Locus chain(int n) {
  Locus l(Vector2d(0, 0));
  Vector2d dir(1, 0);
  for (int k = 0; k < n; ++k) {
    const double turn = (k % 3 == 0) ? 0.6 * std::sin(0.7 * k) : 0.0;
    dir = Vector2d(std::cos(turn) * dir.x() - std::sin(turn) * dir.y(),
                   std::sin(turn) * dir.x() + std::cos(turn) * dir.y());
    if (k % 2 == 0) {
      l.line_to(l.end() + 3e-4 * dir, k);
    } else {
      const double side = (k % 4 == 1) ? 1.0 : -1.0, r = 2e-3;
      l.arc(l.end() + side * r * Vector2d(-dir.y(), dir.x()), side * 0.3, k);
      const Segment& s = l.segments().back();
      dir = s.tangent(s.length_m);
    }
  }
  return l;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 40000;
  const int reps = argc > 2 ? std::atoi(argv[2]) : 5;
  const std::vector<Vector2d> pts = pocket(n);

  Locus built;
  const double t_build = best_ms(reps, [&] {
    Locus l(pts.front());
    for (std::size_t k = 1; k < pts.size(); ++k) l.line_to(pts[k], static_cast<int>(k));
    built = l;
  });
  const double t_poly = best_ms(reps, [&] { (void)make_polyline(pts); });
  BlendedLocus blended;
  const double t_blend = best_ms(reps, [&] { blended = blend_corners_detailed(built, {5e-5}); });
  std::size_t sharp = 0, corners = 0;
  double worst = 0;
  for (std::size_t j = 0; j < blended.sharp.size(); ++j) {
    sharp += blended.sharp[j];
    corners += blended.sharp[j] || blended.radius_m[j] > 0;
    worst = std::max(worst, blended.deviation_m[j]);
  }
  std::printf("polyline of %d moves -> %zu segments (%zu corners above 1e-9 rad)\n", n, built.segment_count(),
              built.corners().size());
  std::printf("  line_to x %d          %8.2f ms\n", n, t_build);
  std::printf("  make_polyline         %8.2f ms\n", t_poly);
  std::printf("  blend_corners 50 um   %8.2f ms  (%zu of %zu corners blended, worst bound %.3g m, %zu left sharp)\n",
              t_blend, corners - sharp, corners, worst, sharp);

  // Verification of a plan's samples: one point per 10 um along the blended path, hinted by arc length.
  const Locus& path = blended.locus;
  const Eigen::Index m = static_cast<Eigen::Index>(path.length() / 1e-5);
  Eigen::VectorXd s = Eigen::VectorXd::LinSpaced(m, 0.0, path.length());
  const Eigen::MatrixX2d q = path.positions(s);
  Eigen::VectorXd d;
  const double t_batch = best_ms(reps, [&] { d = path.distances_to(q, s, 2e-4); });
  const Eigen::Index few = std::min<Eigen::Index>(m, 200);
  const double t_exact = best_ms(1, [&] {
    for (Eigen::Index k = 0; k < few; ++k) (void)path.distance_to(q.row(k).transpose());
  });
  std::printf("  distances_to %ld pts  %8.2f ms  (exact distance_to: %.3f ms per point, %.0f ms for all)\n",
              static_cast<long>(m), t_batch, t_exact / few, t_exact / few * m);

  const Locus c = chain(n);
  BlendedLocus bc;
  const double t_chain = best_ms(reps, [&] { bc = blend_corners_detailed(c, {2e-5}); });
  std::size_t csharp = 0, ccorners = 0;
  for (std::size_t j = 0; j < bc.sharp.size(); ++j) {
    csharp += bc.sharp[j];
    ccorners += bc.sharp[j] || bc.radius_m[j] > 0;
  }
  std::printf("line/arc chain of %zu segments: blend_corners 20 um %8.2f ms (%zu of %zu corners blended)\n",
              c.segment_count(), t_chain, ccorners - csharp, ccorners);
  return 0;
}
