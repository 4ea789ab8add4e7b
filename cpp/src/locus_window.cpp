#include "servotraj/locus_window.hpp"

#include <algorithm>
#include <sstream>
#include <vector>

namespace servotraj::detail {

namespace {

// The arc lengths from an arc's start (angle t0, radius r, turning the way of sigma) of the angles a..b.
Interval arc_lengths(double a, double b, double t0, double r, double sigma) {
  return sigma > 0 ? Interval{(a - t0) * r, (b - t0) * r} : Interval{(t0 - b) * r, (t0 - a) * r};
}

// Intersect interval lists.
Intervals intersect(const Intervals& a, const Intervals& b) {
  Intervals out;
  for (const Interval& x : a)
    for (const Interval& y : b) {
      const double lo = std::max(x.lo, y.lo), hi = std::min(x.hi, y.hi);
      if (lo <= hi) out.push(lo, hi);
    }
  return out;
}

// A root of the monotone f on [a, b] (f(a), f(b) of opposite signs or zero), by bisection.
template <class F>
double monotone_root(F f, double a, double b, double fa) {
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (a + b);
    if (m == a || m == b) break;
    const double fm = f(m);
    if ((fm < 0) == (fa < 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

// The clothoid's axis set: the coordinate is monotone between the points where the heading
// theta(u) = h + k u + c u^2 / 2 is a multiple of pi (y) or pi/2 off one (x), and theta itself is
// monotone on each side of u = -k / c. So the breakpoints come from theta alone, and on each
// monotone piece the crossings of lo and hi are bracketed and bisected on the integrated coordinate.
// Numeric to adjacent doubles of u; LocusWindow::polish confirms the ends on evaluated positions.
void clothoid_axis_set(const Segment& seg, int axis, double lo, double hi, double ua, double ub, Intervals& out) {
  out.n = 0;
  std::vector<double> cuts{ua};
  const double c = seg.curvature_rate_per_m2, k = seg.curvature_start_per_m;
  std::vector<double> mono{ua};
  if (c != 0.0) {
    const double um = -k / c;
    if (um > ua && um < ub) mono.push_back(um);
  }
  mono.push_back(ub);
  const double offset = axis == 0 ? 0.5 * kPi : 0.0;  // x' = cos theta vanishes at pi/2 + j pi
  for (std::size_t i = 0; i + 1 < mono.size(); ++i) {
    const double a = mono[i], b = mono[i + 1];
    const double ta = seg.heading_at(a), tb = seg.heading_at(b);
    const double tlo = std::min(ta, tb), thi = std::max(ta, tb);
    const int j0 = static_cast<int>(std::ceil((tlo - offset) / kPi)),
              j1 = static_cast<int>(std::floor((thi - offset) / kPi));
    std::vector<double> here;
    for (int j = j0; j <= j1; ++j) {
      const double target = offset + j * kPi;
      const auto f = [&](double u) { return seg.heading_at(u) - target; };
      const double fa = f(a);
      if (fa == 0.0) continue;
      here.push_back(monotone_root(f, a, b, fa));
    }
    if (ta > tb) std::reverse(here.begin(), here.end());
    for (double u : here)
      if (u > cuts.back()) cuts.push_back(u);
    if (b > cuts.back()) cuts.push_back(b);
  }
  // On each monotone piece of the coordinate: the sub-interval where it lies in [lo, hi].
  Eigen::Vector2d q = seg.position(ua);
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double a = cuts[i], b = cuts[i + 1];
    const Eigen::Vector2d qa = q, qb = qa + seg.displacement(a, b);
    q = qb;
    const double xa = qa[axis], xb = qb[axis];
    const double xmin = std::min(xa, xb), xmax = std::max(xa, xb);
    if (xmax < lo || xmin > hi) continue;
    const auto coord = [&](double u) { return qa[axis] + seg.displacement(a, u)[axis]; };
    // The u where the coordinate crosses `level`, the piece being monotone from xa to xb.
    const auto cross_at = [&](double level) {
      const double fa = xa - level;
      return monotone_root([&](double u) { return coord(u) - level; }, a, b, fa);
    };
    double u1 = a, u2 = b;
    if (xa <= xb) {
      if (xa < lo) u1 = cross_at(lo);
      if (xb > hi) u2 = cross_at(hi);
    } else {
      if (xa > hi) u1 = cross_at(hi);
      if (xb < lo) u2 = cross_at(lo);
    }
    if (u1 <= u2) out.push(u1, u2);
  }
}

// Arc-length parameters u in [ua, ub] of a segment where one coordinate lies in [lo, hi], into out.
// Written in place: returned by value, the 0.5 kB list was copied on every return (several return
// paths defeat the return-value optimisation; a microcoded block copy, twice a window): the
// thesis's loci planned in 25-37% less CPU without it.
void axis_set(const Segment& seg, int axis, double lo, double hi, double ua, double ub, Intervals& out) {
  out.n = 0;
  if (seg.kind == SegmentKind::Clothoid) {
    clothoid_axis_set(seg, axis, lo, hi, ua, ub, out);
    return;
  }
  if (seg.kind == SegmentKind::Line) {
    const double p = seg.start[axis];
    const double dir = (seg.end[axis] - seg.start[axis]) / seg.length_m;
    if (std::abs(dir) < 1e-15) {
      if (p >= lo && p <= hi) out.push(ua, ub);
      return;
    }
    double u1 = (lo - p) / dir, u2 = (hi - p) / dir;
    if (u1 > u2) std::swap(u1, u2);
    u1 = std::max(u1, ua);
    u2 = std::min(u2, ub);
    if (u1 <= u2) out.push(u1, u2);
    return;
  }
  // Arc: coordinate = centre + r cos(theta) (x) or r sin(theta) (y), theta = theta0 + sigma u / r.
  const double r = seg.radius_m;
  const double clo = (lo - seg.center[axis]) / r, chi = (hi - seg.center[axis]) / r;
  if (clo > 1.0 || chi < -1.0) return;
  const double l = std::max(clo, -1.0), h = std::min(chi, 1.0);
  Interval theta[2];
  if (axis == 0) {
    const double A = std::acos(h), B = std::acos(l);  // cos in [l, h] <=> |theta| in [A, B]
    theta[0] = {A, B};
    theta[1] = {-B, -A};
  } else {
    const double A = std::asin(l), B = std::asin(h);
    theta[0] = {A, B};
    theta[1] = {kPi - B, kPi - A};
  }
  const double sigma = seg.sweep_rad > 0 ? 1.0 : -1.0;
  const double t0 = seg.start_angle_rad;
  // Only the turns that can overlap the angles swept by [ua, ub].
  const double th_a = t0 + sigma * ua / r, th_b = t0 + sigma * ub / r;
  const double th_min = std::min(th_a, th_b), th_max = std::max(th_a, th_b);
  for (const Interval& th : theta) {
    const int k0 = static_cast<int>(std::floor((th_min - th.hi) / kTwoPi));
    const int k1 = static_cast<int>(std::ceil((th_max - th.lo) / kTwoPi));
    for (int k = k0; k <= k1; ++k) {
      const double a = th.lo + kTwoPi * k, b = th.hi + kTwoPi * k;
      auto [u1, u2] = arc_lengths(a, b, t0, r, sigma);
      u1 = std::max(u1, ua);
      u2 = std::min(u2, ub);
      if (u1 <= u2) out.push(u1, u2);
    }
  }
}

}  // namespace

// Components of {s in [sa, sb] : position(s) in [lo, hi]}, from the exact line/arc geometry,
// with both ends of every component confirmed by evaluating the position itself.
Intervals LocusWindow::window(const Vector2d& lo, const Vector2d& hi, double sa, double sb) {
  count();
  const Intervals merged = raw_window(lo, hi, sa, sb);
  Intervals out;
  for (const Interval& iv : merged) {
    Interval p;
    if (polish(iv, lo, hi, p)) out.push(p.lo, p.hi);
  }
  return out;
}

// window(lo, hi, sa, sb).front().lo, if the window is not empty, without polishing the ends
// nobody reads (maximum deceleration only needs the nearest feasible point): same value, same
// count, about half the position evaluations.
bool LocusWindow::window_front(const Vector2d& lo, const Vector2d& hi, double sa, double sb, double& front) {
  count();
  const Intervals merged = raw_window(lo, hi, sa, sb);
  for (const Interval& iv : merged) {
    double inside;
    bool lo_ok;
    if (!inside_point(iv, lo, hi, inside, lo_ok)) continue;
    front = lo_ok ? iv.lo : edge(inside, iv.lo, lo, hi);
    return true;
  }
  return false;
}

// Why within kTrialPositionUlps. With the angle a (the very double at(s) computes), the anchor's
// angle a0 and d = fl(a - a0), |d| <= kTrialRotationRad = 1/4: cos a = cos a0 cos d - sin a0 sin d,
// taken as c0 + (c0 (cos d - 1) - s0 sin d) (and sin a alike), whose terms are small, so the rounding
// stays near the anchor's. Per unit coordinate: the anchor's cos, sin within an ulp (eps) each,
// through |cos d| + |sin d| <= sqrt(2): 1.42 eps; fl(a - a0) within eps |d| / 2: 0.13 eps; the series
// truncated after d^13 and d^12: below d^15 / 15! + d^14 / 14! < 1e-19; their rounding a few eps of
// |sin d| <= 1/4 and |cos d - 1| <= 1/32: 0.6 eps; the rotation's products and sums: (|sin d| +
// |cos d - 1|) 2 eps + eps / 2: 1.1 eps. So within 3.3 eps of the exact cos a, sin a, where sincos is
// within 1 eps: 4.3 eps apart; through r x (eps r) and the centre's sum (eps (|centre| + r), both
// evaluations): below 8 eps (|centre| + r) per axis. Like window_front_analytic, that moves a trial's
// steps by rounding only (a few ulps of s), which cannot change whether it gets past a failure at
// the bisection's tolerance; kept samples are evaluated by at().
Vector2d LocusWindow::trial_at(double s) const {
  const std::size_t k = segment_at(s);
  const Segment& seg = locus_.segment(k);
  const double u = std::clamp(s - starts_[k], 0.0, seg.length_m);
  if (seg.kind == SegmentKind::Line) return line_position(seg, u);
  if (seg.kind != SegmentKind::Arc) return seg.position(u);
  const double a = seg.start_angle_rad + std::copysign(u / seg.radius_m, seg.sweep_rad);  // as Segment::position
  const double d = a - anchor_rad_;
  if (k != anchor_seg_ || !(std::abs(d) <= kTrialRotationRad)) {
    anchor_seg_ = k;
    anchor_rad_ = a;
    anchor_cos_ = std::cos(a);
    anchor_sin_ = std::sin(a);
    return seg.center + seg.radius_m * Vector2d(anchor_cos_, anchor_sin_);
  }
  // sin d - d and cos d - 1, Taylor to d^13 and d^12, in d^2 by Estrin's scheme (pairs of terms,
  // then d^4 and d^8 apart): half the dependent operations of Horner's, the same error bound.
  const double d2 = d * d, d4 = d2 * d2, d8 = d4 * d4;
  const double sin_d = d + d * d2 *
                               ((-1.0 / 6 + d2 * (1.0 / 120)) + d4 * (-1.0 / 5040 + d2 * (1.0 / 362880)) +
                                d8 * (-1.0 / 39916800 + d2 * (1.0 / 6227020800.0)));
  const double cos_d_m1 = d2 * ((-1.0 / 2 + d2 * (1.0 / 24)) + d4 * (-1.0 / 720 + d2 * (1.0 / 40320)) +
                                d8 * (-1.0 / 3628800 + d2 * (1.0 / 479001600.0)));
  const double c = anchor_cos_ + (anchor_cos_ * cos_d_m1 - anchor_sin_ * sin_d);
  const double sn = anchor_sin_ + (anchor_sin_ * cos_d_m1 + anchor_cos_ * sin_d);
  return seg.center + seg.radius_m * Vector2d(c, sn);
}

// The analytic front of the window, unconfirmed: off from window_front by rounding only (a few
// ulps of s), which cannot change whether a trial deceleration gets past a failure at the
// bisection's tolerance, and it costs no position evaluation. For trials whose samples are
// never kept.
bool LocusWindow::window_front_analytic(const Vector2d& lo, const Vector2d& hi, double sa, double sb, double& front) {
  count();
  // raw_window's two paths taken here, so that no interval list is returned (copied) by value.
  const std::size_t k = segment_at(sa);
  if (k == segment_at(sb)) {
    const int decided = locus_.segment(k).kind == SegmentKind::Arc ? arc_front(k, lo, hi, sa, sb, front) : -1;
    if (decided >= 0) {
      ++stats_.arc_fronts;
      return decided == 1;
    }
    Intervals one;
    if (single_segment_window(k, lo, hi, sa, sb, one)) {
      if (one.empty()) return false;
      front = one.front().lo;
      return true;
    }
  }
  const Intervals merged = raw_window_general(lo, hi, sa, sb);
  if (merged.empty()) return false;
  front = merged.front().lo;
  return true;
}

// raw_window_general's components where [sa, sb] lies in segment k, a line or an arc turning within
// one quadrant (both coordinates monotone): each axis set is then one interval, so the window is at
// most one, their intersection, from the very expressions axis_set and raw_window_general evaluate
// (the same doubles) without their loops over turns, sort and merge. False where it does not apply.
bool LocusWindow::single_segment_window(std::size_t k, const Vector2d& lo, const Vector2d& hi, double sa, double sb,
                                        Intervals& out) const {
  out.n = 0;
  const Segment& seg = locus_.segment(k);
  const double s0 = starts_[k];
  const double ua = std::max(0.0, sa - s0), ub = std::min(seg.length_m, sb - s0);
  if (ua > ub) return false;
  double u_lo[2], u_hi[2];  // each axis's interval of u within [ua, ub]
  if (seg.kind == SegmentKind::Line) {
    for (int axis = 0; axis < 2; ++axis) {
      const double p = seg.start[axis];
      const double dir = line_dir_[k][axis];  // (end - start) / length, as axis_set
      if (std::abs(dir) < 1e-15) {
        if (!(p >= lo[axis] && p <= hi[axis])) return true;
        u_lo[axis] = ua;
        u_hi[axis] = ub;
        continue;
      }
      double u1 = (lo[axis] - p) / dir, u2 = (hi[axis] - p) / dir;
      if (u1 > u2) std::swap(u1, u2);
      u_lo[axis] = std::max(u1, ua);
      u_hi[axis] = std::min(u2, ub);
    }
  } else if (seg.kind == SegmentKind::Arc) {
    const double r = seg.radius_m, t0 = seg.start_angle_rad;
    const double sigma = seg.sweep_rad > 0 ? 1.0 : -1.0;
    const double th_a = t0 + sigma * ua / r, th_b = t0 + sigma * ub / r;
    const double quarter = 0.5 * kPi;
    const double qa = std::floor(std::min(th_a, th_b) / quarter), qb = std::floor(std::max(th_a, th_b) / quarter);
    if (qa != qb || !(std::abs(qa) < 1e9)) return false;
    const auto q = static_cast<long long>(qa);
    const long long turn = q >= 0 ? q / 4 : -((-q + 3) / 4);  // floor(q / 4)
    const int Q = static_cast<int>(q - 4 * turn);             // the quadrant: 0..3
    for (int axis = 0; axis < 2; ++axis) {
      const double clo = (lo[axis] - seg.center[axis]) / r, chi = (hi[axis] - seg.center[axis]) / r;
      if (clo > 1.0 || chi < -1.0) return true;
      const double l = std::max(clo, -1.0), h = std::min(chi, 1.0);
      // axis_set's angle interval of this half turn, shifted by the turn k that meets this quadrant.
      double a, b;
      if (axis == 0) {
        const double A = std::acos(h), B = std::acos(l);  // cos in [l, h] <=> |theta| in [A, B]
        if (Q <= 1) {
          a = A + kTwoPi * static_cast<double>(turn);
          b = B + kTwoPi * static_cast<double>(turn);
        } else {
          a = -B + kTwoPi * static_cast<double>(turn + 1);
          b = -A + kTwoPi * static_cast<double>(turn + 1);
        }
      } else {
        const double A = std::asin(l), B = std::asin(h);
        if (Q == 0 || Q == 3) {
          const long long kk = Q == 0 ? turn : turn + 1;
          a = A + kTwoPi * static_cast<double>(kk);
          b = B + kTwoPi * static_cast<double>(kk);
        } else {
          a = kPi - B + kTwoPi * static_cast<double>(turn);
          b = kPi - A + kTwoPi * static_cast<double>(turn);
        }
      }
      auto [u1, u2] = arc_lengths(a, b, t0, r, sigma);
      u_lo[axis] = std::max(u1, ua);
      u_hi[axis] = std::min(u2, ub);
    }
  } else {
    return false;
  }
  if (!(u_lo[0] <= u_hi[0]) || !(u_lo[1] <= u_hi[1])) return true;
  const double w_lo = std::max(u_lo[0], u_lo[1]), w_hi = std::min(u_hi[0], u_hi[1]);
  if (w_lo <= w_hi) out.push(std::max(sa, s0 + w_lo), std::min(sb, s0 + w_hi));
  return true;
}

// single_segment_window's front on an arc turning within one quadrant from one entry (one acos or asin)
// instead of both axes' entries and exits (two acos, two asin), where that provably gives the same
// doubles; -1 (undecided) elsewhere, where the caller takes the full expressions.
//
// Why the same doubles. single_segment_window gives the front max(sa, s0 + w) with w = max(u_lo[x],
// u_lo[y]), u_lo[i] = max(u1[i], ua), u1[i] axis i's entry, where the window is not empty, i.e. where
// w <= ub and every axis's exit u2[i] >= w. Take the entry u1[e] of one axis e (the one that was last
// last time: a hint, it decides nothing). If u1[e] > ub the window is empty whatever the rest (u_lo[e]
// > ub >= u_hi[e]). Else, with u1[e] > ua, the point at u1[e] has e's normalized coordinate c (the face
// value it came from) and the other axis o's coordinate +-sqrt(1 - c^2) (the sign from the quadrant).
// Where that o coordinate lies inside o's faces [l, h] by kMargin, and e's faces are kMargin apart and
// |c| <= 1 - kMargin: each coordinate is monotone along the quadrant and changes by at most its angle
// (|d cos|, |d sin| <= |d theta|), so o's entry angle lies before and o's exit after this point, and e's
// exit after it, each by at least kMargin minus the errors, which stay below 1e-10 (the sqrt: at most
// eps / (2 sqrt(1 - c^2)) + 2 eps <= 3e-12 with 1 - c^2 >= kMargin; the angle's rounding through
// arc_lengths: a few eps (|t0| + |a|) <= 1e-11 for |t0|, |a| <= 1e4 rad; the inverse trigonometry: an
// ulp of pi). So u1[o] < u1[e] < u2[o], u2[e]: w = u1[e], not empty, front = max(sa, s0 + u1[e]), the
// very expression single_segment_window evaluates. If instead o's coordinate there lies before o's
// entry face (by kMargin), o enters later: the same test with the roles swapped. Anything closer
// (the box's corner on the arc, an entry at or before ua, a coordinate at a quadrant's end): -1.
int LocusWindow::arc_front(std::size_t k, const Vector2d& lo, const Vector2d& hi, double sa, double sb,
                           double& front) const {
  constexpr double kMargin = 1e-9;  // normalized coordinate (of r)
  const Segment& seg = locus_.segment(k);
  if (seg.kind != SegmentKind::Arc) return -1;
  const double s0 = starts_[k];
  const double ua = std::max(0.0, sa - s0), ub = std::min(seg.length_m, sb - s0);
  if (ua > ub) return -1;
  const double r = seg.radius_m, t0 = seg.start_angle_rad;
  const bool ccw = seg.sweep_rad > 0;
  const double sigma = ccw ? 1.0 : -1.0;
  const double th_a = t0 + sigma * ua / r, th_b = t0 + sigma * ub / r;
  const double quarter = 0.5 * kPi;
  const double qa = std::floor(std::min(th_a, th_b) / quarter), qb = std::floor(std::max(th_a, th_b) / quarter);
  if (qa != qb || !(std::abs(qa) < 1e4) || !(std::abs(t0) < 1e4)) return -1;
  const auto q = static_cast<long long>(qa);
  const long long turn = q >= 0 ? q / 4 : -((-q + 3) / 4);  // floor(q / 4)
  const int Q = static_cast<int>(q - 4 * turn);             // the quadrant: 0..3
  double l[2], h[2];
  for (int axis = 0; axis < 2; ++axis) {
    const double clo = (lo[axis] - seg.center[axis]) / r, chi = (hi[axis] - seg.center[axis]) / r;
    if (clo > 1.0 || chi < -1.0) return 0;  // as single_segment_window: empty
    l[axis] = std::max(clo, -1.0);
    h[axis] = std::min(chi, 1.0);
  }
  // The sign of each coordinate in this quadrant (x = cos: Q 0, 3; y = sin: Q 0, 1).
  const double sign[2] = {Q == 0 || Q == 3 ? 1.0 : -1.0, Q <= 1 ? 1.0 : -1.0};
  int e = last_entry_axis_;
  for (int attempt = 0; attempt < 2; ++attempt, e = 1 - e) {
    // Axis e's entry: the angle a (ccw) or b (cw) of single_segment_window, and the face it meets.
    double angle, face;
    if (e == 0) {
      const bool low_end_is_h = Q <= 1;  // Q <= 1: a = acos(h), b = acos(l); else a = -acos(l), b = -acos(h)
      face = (ccw == low_end_is_h) ? h[0] : l[0];
      const double A = std::acos(face);
      angle = Q <= 1 ? A + kTwoPi * static_cast<double>(turn) : -A + kTwoPi * static_cast<double>(turn + 1);
    } else {
      const bool plain = Q == 0 || Q == 3;  // a = asin(l), b = asin(h); else a = pi - asin(h), b = pi - asin(l)
      face = (ccw == plain) ? l[1] : h[1];
      const double A = std::asin(face);
      if (plain) {
        const long long kk = Q == 0 ? turn : turn + 1;
        angle = A + kTwoPi * static_cast<double>(kk);
      } else {
        angle = kPi - A + kTwoPi * static_cast<double>(turn);
      }
    }
    const double u1 = ccw ? (angle - t0) * r : (t0 - angle) * r;  // arc_lengths' entry
    if (u1 > ub) return 0;                                        // u_lo[e] > u_hi[e]: empty
    if (!(u1 > ua) || !(std::abs(face) <= 1.0 - kMargin) || !(h[e] - l[e] >= kMargin)) return -1;
    const int o = 1 - e;
    const double other = sign[o] * std::sqrt(1.0 - face * face);
    if (other >= l[o] + kMargin && other <= h[o] - kMargin) {
      last_entry_axis_ = e;
      front = std::max(sa, s0 + u1);
      return 1;
    }
    // Not yet in o's range there (o enters later: try it), or past it or too close: undecided. o's
    // coordinate grows along the arc where its entry face is l.
    const bool o_rising = (o == 0) ? ((Q == 0 || Q == 1) != ccw) : ((Q == 0 || Q == 3) == ccw);
    const bool before = o_rising ? other <= l[o] - kMargin : other >= h[o] + kMargin;
    if (!before) return -1;
  }
  return -1;
}

// The analytic components of the window, merged across small gaps, ends not yet confirmed.
Intervals LocusWindow::raw_window(const Vector2d& lo, const Vector2d& hi, double sa, double sb) {
  const std::size_t k = segment_at(sa);
  Intervals one;
  if (k == segment_at(sb) && single_segment_window(k, lo, hi, sa, sb, one)) return one;
  return raw_window_general(lo, hi, sa, sb);
}

// raw_window over every segment in [sa, sb]: each one's axis sets intersected, sorted, merged.
Intervals LocusWindow::raw_window_general(const Vector2d& lo, const Vector2d& hi, double sa, double sb) const {
  Intervals raw, x_set, y_set;
  const std::size_t k0 = segment_at(sa), k1 = segment_at(sb);
  for (std::size_t k = k0; k <= k1; ++k) {
    const Segment& seg = locus_.segment(k);
    const double s0 = starts_[k];
    const double ua = std::max(0.0, sa - s0), ub = std::min(seg.length_m, sb - s0);
    if (ua > ub) continue;
    axis_set(seg, 0, lo.x(), hi.x(), ua, ub, x_set);
    if (x_set.empty()) continue;  // nothing to intersect (the y set is not needed)
    axis_set(seg, 1, lo.y(), hi.y(), ua, ub, y_set);
    const auto both = intersect(x_set, y_set);
    for (const Interval& iv : both) raw.push(std::max(sa, s0 + iv.lo), std::min(sb, s0 + iv.hi));
  }
  std::sort(raw.v, raw.v + raw.n, [](const Interval& a, const Interval& b) { return a.lo < b.lo; });
  Intervals merged;
  const double gap = 1e-13 + 1e-3 * (hi - lo).maxCoeff();
  for (const Interval& iv : raw) {
    if (!merged.empty() && iv.lo <= merged.back().hi + gap)
      merged.v[merged.n - 1].hi = std::max(merged.back().hi, iv.hi);
    else
      merged.push(iv.lo, iv.hi);
  }
  return merged;
}

// The analytic ends can be off by rounding (acos near +-1): pull each end inside by bisection
// against the evaluated position, so every returned end is feasible as evaluated.
bool LocusWindow::polish(const Interval& iv, const Vector2d& lo, const Vector2d& hi, Interval& out) const {
  double inside;
  bool lo_ok;
  if (!inside_point(iv, lo, hi, inside, lo_ok)) return false;
  const bool hi_ok = in_box(iv.hi, lo, hi);
  out.lo = lo_ok ? iv.lo : edge(inside, iv.lo, lo, hi);
  out.hi = hi_ok ? iv.hi : edge(inside, iv.hi, lo, hi);
  return true;
}

// A point of iv whose evaluated position is in the box: its low end, else its high end, else
// the first of 15 interior points that is; false if none is.
bool LocusWindow::inside_point(const Interval& iv, const Vector2d& lo, const Vector2d& hi, double& inside,
                               bool& lo_ok) const {
  lo_ok = in_box(iv.lo, lo, hi);
  if (lo_ok) {
    inside = iv.lo;
    return true;
  }
  if (in_box(iv.hi, lo, hi)) {
    inside = iv.hi;
    return true;
  }
  for (int k = 1; k < 16; ++k) {
    const double s = iv.lo + (iv.hi - iv.lo) * k / 16.0;
    if (in_box(s, lo, hi)) {
      inside = s;
      return true;
    }
  }
  return false;
}

// The boundary between a point in the box (good) and one outside it (bad), to adjacent doubles.
// The analytic end is off by rounding only (a few ulps; ~sqrt(eps) r where acos is flat), so a
// walk in from it by growing steps brackets the boundary within a few ulps of it, and the
// bisection then only has that bracket left: a handful of position evaluations instead of ~55
// for bisecting the whole interval. Where the box is crossed once between the two (what a
// bisection assumes anyway), the result is the same double.
double LocusWindow::edge(double good, double bad, const Vector2d& lo, const Vector2d& hi) const {
  const double dir = good > bad ? 1.0 : -1.0;
  double step = std::max(4.0 * std::numeric_limits<double>::epsilon() * std::abs(bad), 1e-300);
  for (int it = 0; it < 40; ++it) {
    const double m = bad + dir * step;
    if (dir * (m - good) >= 0.0) break;
    if (in_box(m, lo, hi)) {
      good = m;
      break;
    }
    bad = m;
    step *= 4.0;
  }
  for (int it = 0; it < 80 && good != bad; ++it) {
    const double m = 0.5 * (good + bad);
    if (m == good || m == bad) break;
    (in_box(m, lo, hi) ? good : bad) = m;
  }
  return good;
}
}  // namespace servotraj::detail
