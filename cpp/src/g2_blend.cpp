#include "servotraj/g2_blend.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "servotraj/blend.hpp"
#include "servotraj/errors.hpp"

namespace servotraj {

namespace {

using Eigen::Vector2d;

// Transition samples per deviation budget: the bound is the largest sample plus h / 2.
constexpr int kSamplesPerBudget = 16;
// A transition may curve at most this much tighter than the tighter of its two pieces.
constexpr double kMaxOvershoot = 1.5;

// A fitted transition at one joint: it leaves A at arc length a before the joint and lands on B
// at b after it; clothoid 1 runs from A's curvature to km over L1, clothoid 2 from km to B's over L2.
struct Transition {
  double a = 0, b = 0, L1 = 0, L2 = 0, km = 0, deviation = 0;
  Vector2d p0{0, 0};
  double theta0 = 0;
};

struct Joint {
  const Segment* A;
  const Segment* B;
  double ka, kb;  // curvature at the end of A, at the start of B
};

// The end point and heading of the clothoid pair from (p0, theta0) for x = (L1, L2, km).
void pair_end(const Joint& j, const Vector2d& p0, double theta0, double L1, double L2, double km, Vector2d& end,
              double& theta) {
  const Segment c1 = make_clothoid(p0, theta0, j.ka, (km - j.ka) / L1, L1);
  const double th1 = theta0 + 0.5 * (j.ka + km) * L1;
  const Segment c2 = make_clothoid(c1.end, th1, km, (j.kb - km) / L2, L2);
  end = c2.end;
  theta = th1 + 0.5 * (km + j.kb) * L2;
}

// First-order guesses for (L1, km): the curvature profile 0 -> m -> 1 (in units of the jump, from
// A's curvature) over nodes -a, -a + L1, b must have the programmed step's integral (heading) and
// first moment (lateral offset) there. The integral fixes m for each L1; the moment's roots in L1
// are bracketed on a grid.
std::vector<std::pair<double, double>> linear_guesses(double a, double b) {
  const double span = a + b;
  const auto moment = [&](double L1, double& m) {
    const double L2 = span - L1;
    m = (2 * b - L2) / span;
    const double x0 = -a, x1 = -a + L1, x2 = b;
    return L1 / 6 * (m * (x0 + 2 * x1)) + L2 / 6 * (m * (2 * x1 + x2) + (x1 + 2 * x2)) - 0.5 * b * b;
  };
  std::vector<std::pair<double, double>> out;
  constexpr int n = 64;
  double m = 0, prev_l = 0, prev = moment(0.0, m);
  for (int i = 1; i <= n; ++i) {
    const double l = span * i / n;
    const double cur = moment(l, m);
    if ((prev < 0) != (cur < 0)) {
      double lo = prev_l, hi = l, flo = prev;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double fm = moment(mid, m);
        if ((fm < 0) == (flo < 0)) {
          lo = mid;
          flo = fm;
        } else {
          hi = mid;
        }
      }
      const double L1 = 0.5 * (lo + hi);
      moment(L1, m);
      out.emplace_back(L1, m);
    }
    prev = cur;
    prev_l = l;
  }
  return out;
}

// The clothoid pair for spans (a, b): Newton on (L1, L2, km) against B's point and heading at b,
// from each first-order guess; the converged one with the smallest largest dkappa/ds.
std::optional<Transition> solve_pair(const Joint& j, double a, double b) {
  const Segment& A = *j.A;
  const Segment& B = *j.B;
  Transition t;
  t.a = a;
  t.b = b;
  t.p0 = A.position(A.length_m - a);
  t.theta0 = A.heading_at(A.length_m - a);
  const Vector2d p1 = B.position(b);
  const double theta1 = t.theta0 + j.ka * a + j.kb * b;  // lines and arcs: exact, unwrapped
  const double scale = a + b;
  const double kscale = std::max({std::abs(j.ka), std::abs(j.kb), 1.0 / scale});
  std::optional<Transition> best;
  double best_slope = std::numeric_limits<double>::infinity();
  for (const auto& [g1, m] : linear_guesses(a, b)) {
    double x[3] = {g1, scale - g1, j.ka + m * (j.kb - j.ka)};
    if (!(x[0] > 0 && x[1] > 0)) continue;
    const auto residual = [&](const double* y, double* r) {
      Vector2d e;
      double th;
      pair_end(j, t.p0, t.theta0, y[0], y[1], y[2], e, th);
      r[0] = (e.x() - p1.x()) / scale;
      r[1] = (e.y() - p1.y()) / scale;
      r[2] = th - theta1;
    };
    bool ok = false;
    for (int it = 0; it < 40; ++it) {
      double r[3];
      residual(x, r);
      const double err = std::max({std::abs(r[0]), std::abs(r[1]), std::abs(r[2])});
      if (err * scale < 1e-14 && std::abs(r[2]) < 1e-13) {
        ok = true;
        break;
      }
      Eigen::Matrix3d J;
      const double step[3] = {1e-7 * scale, 1e-7 * scale, 1e-7 * kscale};
      for (int c = 0; c < 3; ++c) {
        double y[3] = {x[0], x[1], x[2]}, rc[3];
        y[c] += step[c];
        residual(y, rc);
        for (int k = 0; k < 3; ++k) J(k, c) = (rc[k] - r[k]) / step[c];
      }
      const Eigen::Vector3d dx = J.fullPivLu().solve(-Eigen::Vector3d(r[0], r[1], r[2]));
      if (!dx.allFinite()) break;
      // Damped so that both lengths stay positive.
      double lambda = 1.0;
      while (lambda > 1e-6 && !(x[0] + lambda * dx[0] > 0 && x[1] + lambda * dx[1] > 0)) lambda *= 0.5;
      for (int c = 0; c < 3; ++c) x[c] += lambda * dx[c];
    }
    if (!ok || !(x[0] >= kMinPiece_m && x[1] >= kMinPiece_m)) continue;
    const double tight = std::max(std::abs(j.ka), std::abs(j.kb));
    if (std::abs(x[2]) > kMaxOvershoot * tight + 1e-12) continue;
    const double slope = std::max(std::abs(x[2] - j.ka) / x[0], std::abs(j.kb - x[2]) / x[1]);
    if (slope < best_slope) {
      best_slope = slope;
      t.L1 = x[0];
      t.L2 = x[1];
      t.km = x[2];
      best = t;
    }
  }
  return best;
}

double transition_slope(const Joint& j, const Transition& t) {
  return std::max(std::abs(t.km - j.ka) / t.L1, std::abs(j.kb - t.km) / t.L2);
}

// Bound on the transition's distance from A and B, or a value above `budget` as soon as it is exceeded.
double transition_deviation(const Joint& j, const Transition& t, double budget) {
  const double h = budget / kSamplesPerBudget;
  const Segment c1 = make_clothoid(t.p0, t.theta0, j.ka, (t.km - j.ka) / t.L1, t.L1);
  const Segment c2 = make_clothoid(c1.end, c1.heading_at(t.L1), t.km, (j.kb - t.km) / t.L2, t.L2);
  double worst = 0.0;
  for (const Segment* c : {&c1, &c2}) {
    const int n = std::max(1, static_cast<int>(std::ceil(c->length_m / h)));
    Vector2d q = c->start;
    for (int i = 0; i <= n; ++i) {
      if (i > 0) q += c->displacement(c->length_m * (i - 1) / n, c->length_m * i / n);
      const double d = std::min(segment_distance(*j.A, q), segment_distance(*j.B, q));
      worst = std::max(worst, d);
      if (worst + 0.5 * h > budget) return worst + 0.5 * h;
    }
  }
  return worst + 0.5 * h;
}

// The gentlest transition at joint j within `budget` using at most room_a of A and room_b of B:
// for each shape (tail on B: b = room_b; tail on A: a = room_a) the longest other span that fits,
// found by bisection; the shape with the smaller largest dkappa/ds wins.
std::optional<Transition> fit_transition(const Joint& j, double room_a, double room_b, double budget) {
  std::optional<Transition> best;
  if (!(room_a >= kMinPiece_m && room_b >= kMinPiece_m && budget > 0)) return best;
  const auto feasible = [&](double a, double b) -> std::optional<Transition> {
    std::optional<Transition> t = solve_pair(j, a, b);
    if (!t) return t;
    t->deviation = transition_deviation(j, *t, budget);
    if (t->deviation > budget) return std::nullopt;
    return t;
  };
  for (int shape = 0; shape < 2; ++shape) {
    const double room = shape == 0 ? room_a : room_b;
    const auto at = [&](double x) { return shape == 0 ? feasible(x, room_b) : feasible(room_a, x); };
    std::optional<Transition> found = at(room);
    if (!found) {
      // Bisect on the span between a feasible small one and the infeasible full one.
      double lo = std::max(kMinPiece_m, 1e-4 * room), hi = room;
      std::optional<Transition> good = at(lo);
      for (int k = 0; !good && k < 3; ++k) {
        lo = std::max(kMinPiece_m, lo * 0.1);
        good = at(lo);
        if (lo == kMinPiece_m) break;
      }
      if (!good) continue;
      for (int it = 0; it < 24 && hi - lo > 1e-3 * lo; ++it) {
        const double mid = std::sqrt(lo * hi);
        std::optional<Transition> t = at(mid);
        if (t) {
          lo = mid;
          good = t;
        } else {
          hi = mid;
        }
      }
      found = good;
    }
    if (found && (!best || transition_slope(j, *found) < transition_slope(j, *best))) best = found;
  }
  return best;
}

}  // namespace

G2Smoothed smooth_curvature_detailed(const Locus& locus, double tolerance_m) {
  require_finite("curvature smoothing tolerance", tolerance_m);
  if (tolerance_m < 0)
    throw InvalidInput("curvature smoothing tolerance must be >= 0, got " + std::to_string(tolerance_m));
  G2Smoothed out{locus, {}, 0, {}, {}};
  if (tolerance_m == 0.0 || locus.segment_count() == 0) {
    out.stops_s = locus.curvature_jumps(kCurvatureJump_per_m);
    out.segment_deviation_m.assign(locus.segment_count(), 0.0);
    for (std::size_t i = 0; i < locus.segment_count(); ++i) out.source_s_m.push_back(locus.segment_start(i));
    return out;
  }
  const BlendedLocus bl = blend_corners_detailed(locus, std::vector<double>{kCornerShare * tolerance_m});
  const Locus& work = bl.locus;
  const std::size_t n = work.segment_count();
  std::vector<std::optional<Transition>> fits(n > 0 ? n - 1 : 0);
  std::vector<bool> jump(fits.size(), false);
  const std::vector<double> corners = work.corners(kTangentJoint_rad);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Segment& A = work.segment(i);
    const Segment& B = work.segment(i + 1);
    const Joint j{&A, &B, A.curvature_at(A.length_m), B.curvature_at(0.0)};
    const bool corner = std::binary_search(corners.begin(), corners.end(), work.segment_start(i + 1));
    if (!corner && std::abs(j.kb - j.ka) <= kCurvatureJump_per_m) continue;
    jump[i] = true;
    if (corner || A.kind == SegmentKind::Clothoid || B.kind == SegmentKind::Clothoid) continue;
    const double budget = tolerance_m - std::max(bl.segment_deviation_m[i], bl.segment_deviation_m[i + 1]);
    // Half of each piece less the shortest piece: transitions from both ends never overlap.
    const double room_a = 0.5 * A.length_m - kMinPiece_m, room_b = 0.5 * B.length_m - kMinPiece_m;
    fits[i] = fit_transition(j, room_a, room_b, budget);
  }
  out.path = Locus(work.start());
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& seg = work.segment(i);
    const double u0 = i > 0 && fits[i - 1] ? fits[i - 1]->b : 0.0;
    const double u1 = i + 1 < n && fits[i] ? seg.length_m - fits[i]->a : seg.length_m;
    out.path.append_segment(u0 == 0.0 && u1 == seg.length_m ? seg : segment_piece(seg, u0, u1));
    out.segment_deviation_m.push_back(bl.segment_deviation_m[i]);
    out.source_s_m.push_back(bl.source_s_m[i] + u0);
    if (i + 1 >= n || !jump[i]) continue;
    if (!fits[i]) {
      out.stops_s.push_back(out.path.length());
      continue;
    }
    const Transition& t = *fits[i];
    const Segment& B = work.segment(i + 1);
    const double ka = seg.curvature_at(seg.length_m), kb = B.curvature_at(0.0);
    Segment c1 = make_clothoid(out.path.end(), t.theta0, ka, (t.km - ka) / t.L1, t.L1, seg.tag);
    c1.blend = true;
    Segment c2 = make_clothoid(c1.end, c1.heading_at(t.L1), t.km, (kb - t.km) / t.L2, t.L2, B.tag);
    c2.blend = true;
    const double dev = t.deviation + std::max(bl.segment_deviation_m[i], bl.segment_deviation_m[i + 1]);
    out.path.append_segment(c1);
    out.segment_deviation_m.push_back(dev);
    out.source_s_m.push_back(bl.source_s_m[i] + u1);
    out.path.append_segment(c2);
    out.segment_deviation_m.push_back(dev);
    out.source_s_m.push_back(bl.source_s_m[i] + u1 + t.L1);
    ++out.smoothed;
  }
  return out;
}

Locus smooth_curvature(const Locus& locus, double tolerance_m) {
  return smooth_curvature_detailed(locus, tolerance_m).path;
}

}  // namespace servotraj
