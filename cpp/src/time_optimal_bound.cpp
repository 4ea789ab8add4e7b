#include "servotraj/time_optimal_bound.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/interrupt.hpp"
#include "servotraj/phase_plane.hpp"

// The proof is in docs/verify.md, "A lower bound on the limit from one grid"; the steps below are
// numbered as there.

namespace servotraj {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Nodes of an arc between two evaluations of its tangent (the others by rotation).
constexpr std::size_t kResync = 32;
// Grids of at most this many intervals keep every interval's relaxed rows (152 bytes each: 1.2 MB)
// for both passes; larger ones rebuild one segment's at a time for the forward pass (cert-mem).
// Atomic: the certificate's thread reads it while a test may set it.
std::atomic<std::size_t> keep_all_intervals{detail::kLowerBoundKeepAllIntervals};

// One interval's relaxed bounds (step 2): per axis row j, normalised to a tangent coefficient in
// [a_lo, a_hi] with a_lo > 0 over the interval (a_lo = 0: the row bounds no u), every point of the
// interval and every x >= 0 has u <= M(x) / a, M = amax - b_lo x, and -u <= K(x) / a, K = amax + b_hi x,
// with a = a_lo where the numerator is >= 0 and a = a_hi where it is < 0; and a cap on x (step 3).
struct Relaxed {
  double a_lo[2], a_hi[2], b_lo[2], b_hi[2], amax[2];
  double cap;
  double h;
  // am / a_lo, b_lo / a_lo and -b_hi / a_lo (where a_lo > 0): the quotients both passes take where
  // the numerator is >= 0 (nearly everywhere), divided here, off the passes' chain from node to node.
  double alpha_lo[2], beta_f[2], beta_b[2];
};

// One half-plane of u's polygon (step 3): its rows cu u + cx x <= d, the upper bounds on u (cu > 0)
// and the lower ones (cu < 0) apart, and the least x bound of the rows with cu = 0 and cx > 0.
struct HalfPlane {
  double up[5][3], dn[5][3];  // [row][cu, cx, d]: five rows at most
  int n_up = 0, n_dn = 0;
  double x_cap_m2_s2 = kInf;  // the least bound on x = (ds/dt)^2 of the rows without u

  void add(double cu, double cx, double d) {
    if (cu > 0.0) {
      up[n_up][0] = cu, up[n_up][1] = cx, up[n_up][2] = d, ++n_up;
    } else if (cu < 0.0) {
      dn[n_dn][0] = cu, dn[n_dn][1] = cx, dn[n_dn][2] = d, ++n_dn;
    } else if (cx > 0.0) {
      x_cap_m2_s2 = std::min(x_cap_m2_s2, d / cx);
    }
  }

  // The largest x of the polygon, u eliminated (Fourier-Motzkin): each pair of an upper bound P and
  // a lower one Q on u gives kx x <= c d_P + a d_Q (a = cu_P, c = -cu_Q), a bound where kx > 0.
  double largest_x() const {
    double best = x_cap_m2_s2;
    for (int p = 0; p < n_up; ++p)
      for (int q = 0; q < n_dn; ++q) {
        const double* P = up[p];
        const double* Q = dn[q];
        const double a = P[0], c = -Q[0], kx = a * Q[1] + c * P[1];
        if (kx > 0.0) best = std::min(best, (c * P[2] + a * Q[2]) / kx);
      }
    return best;
  }
};

// The end of a line over [0, h] that lies above the solution w of w' = 2 (alpha - beta w),
// w(0) = x0 (step 4): w's tangent at 0 where w is concave (beta u0 >= 0, u0 = alpha - beta x0), the
// chord where it is convex, with phi(q) = (1 - exp(-q)) / q, w(h) = x0 + 2 h u0 phi(2 beta h), bounded
// on the safe side without an exp: phi(q) >= 1 - q / 2 for q >= 0; phi(-p) <= 1 + p / 2 + p^2 / 4
// for 0 <= p <= 1.
inline double step_end(double x0, double alpha, double beta, double h) {
  if (!(alpha < kInf)) return kInf;
  const double u0 = alpha - beta * x0;
  const double q = 2.0 * beta * h;
  double rate = u0;
  if (u0 * q < 0.0) {
    if (q > 0.0) {
      rate = u0 * std::max(0.0, 1.0 - 0.5 * q);
    } else {
      const double p = -q;
      rate = u0 * (p <= 1.0 ? 1.0 + 0.5 * p + 0.25 * p * p : std::expm1(p) / p * (1.0 + 1e-12));
    }
  }
  return x0 + 2.0 * h * rate;
}

// step_end for one row's bound n(x) / a, n(x) = am - b x: the numerator's sign at x0 picks a (a_lo
// where n >= 0, a_hi where n < 0), and the solution never crosses n's zero, where both pieces vanish.
// Row ax of interval r, forward (b = b_lo) or backward (b = -b_hi, in sigma = s_{i+1} - s); the
// quotients by a_lo come divided (Relaxed), so a step waits on no division where n >= 0.
inline double row_step(double x0, const Relaxed& r, int ax, bool forward) {
  const double a_lo = r.a_lo[ax];
  if (!(a_lo > 0.0)) return kInf;
  const double am = r.amax[ax], b = forward ? r.b_lo[ax] : -r.b_hi[ax];
  if (am - b * x0 >= 0.0) return step_end(x0, r.alpha_lo[ax], forward ? r.beta_f[ax] : r.beta_b[ax], r.h);
  return step_end(x0, am / r.a_hi[ax], b / r.a_hi[ax], r.h);
}

// The integral over [0, h] of 1 / sqrt(min(f, g, c)), f and g lines (f0 to f1, g0 to g1; an inf
// end: that function bounds nothing), c a constant (step 5). The minimum of lines is linear between
// their crossings, where each piece integrates exactly to 2 d / (sqrt(m_p) + sqrt(m_q)).
double interval_time(double h, double f0, double f1, double g0, double g1, double c) {
  const bool has_f = f0 < kInf && f1 < kInf, has_g = g0 < kInf && g1 < kInf;
  const auto m = [&](double t) {  // at s = t h
    double v = c;
    if (has_f) v = std::min(v, f0 + t * (f1 - f0));
    if (has_g) v = std::min(v, g0 + t * (g1 - g0));
    return std::max(v, 0.0);
  };
  double br[5];
  int nb = 0;
  br[nb++] = 0.0;
  const auto cross = [&](double p0, double slope_p, double q0, double slope_q) {
    const double d = slope_p - slope_q;
    if (d == 0.0) return;
    const double s = h * (q0 - p0) / d;
    if (s > 0.0 && s < h) br[nb++] = s;
  };
  const bool has_c = c < kInf;
  if (has_f && has_g) cross(f0, f1 - f0, g0, g1 - g0);
  if (has_f && has_c) cross(f0, f1 - f0, c, 0.0);
  if (has_g && has_c) cross(g0, g1 - g0, c, 0.0);
  for (int a = 2; a < nb; ++a)  // at most three crossings: insertion sort
    for (int b = a; b > 1 && br[b] < br[b - 1]; --b) std::swap(br[b], br[b - 1]);
  br[nb++] = h;
  // 0 / h and h / h are 0 and 1 exactly: the ends need no division.
  double t = 0.0, v_prev = std::sqrt(m(0.0));
  for (int k = 1; k < nb; ++k) {
    const double v = std::sqrt(m(k + 1 == nb ? 1.0 : br[k] / h));
    const double d = br[k] - br[k - 1];
    if (d > 0.0) {
      if (!(v_prev + v > 0.0)) return kInf;
      if (v_prev + v < kInf) t += 2.0 * d / (v_prev + v);
    }
    v_prev = v;
  }
  return t;
}

// Bounds on |f''| along a segment for f a component of its tangent t and of kappa n (step 1):
// t'' = kappa' n - kappa^2 t and (kappa n)'' = (kappa'' - kappa^3) n - 3 kappa kappa' t, kappa'' = 0.
void second_derivative_bounds(const Segment& seg, double& m2_t, double& m2_kn) {
  const double k = seg.max_abs_curvature();
  const double dk = seg.kind == SegmentKind::Clothoid ? std::abs(seg.curvature_rate()) : 0.0;
  m2_t = dk + k * k;
  m2_kn = 3.0 * k * dk + k * k * k;
}

}  // namespace

TimeOptimalLowerBound time_optimal_lower_bound(const Locus& locus, const PathLimits& limits, double grid_step_m,
                                               double max_turn_rad) {
  require_positive("grid step", grid_step_m);
  if (!(max_turn_rad > 0.0))
    throw InvalidInput("max turn must be > 0 (inf for none), got " + std::to_string(max_turn_rad));
  locus.validate();
  // The bounds' own checks of the limits (the rows are built here, below).
  const AxisAccelBound accel_check(limits.amax_m_s2);
  const AxisSpeedBound speed_check(limits.vmax_m_s);
  std::vector<double> feed_x;
  if (!limits.segment_max_speed_m_s.empty()) {
    const SegmentSpeedBound feed_check(locus, limits.segment_max_speed_m_s);
    for (double v : limits.segment_max_speed_m_s) feed_x.push_back(v * v);
  }
  const std::size_t segs = locus.segment_count();
  // Intervals per segment: the bound is exact along a line at any step (constant rows, constant
  // acceleration), so a line gets two; a curve's error is first order in the angle an interval turns.
  const auto intervals_of = [&](const Segment& seg) {
    if (seg.kind == SegmentKind::Line) return 2.0;
    const double turn = seg.kind == SegmentKind::Arc ? std::abs(seg.sweep_rad) : seg.max_abs_curvature() * seg.length_m;
    return std::max({std::ceil(seg.length_m / grid_step_m), std::ceil(turn / max_turn_rad), 2.0});
  };
  double n_est = 1.0;
  for (std::size_t k = 0; k < segs; ++k) n_est += intervals_of(locus.segment(k));
  if (!(n_est <= 5e7)) throw InvalidInput("grid step too fine for this locus: more than 5e7 intervals");
  const std::size_t n = static_cast<std::size_t>(n_est) - 1;  // intervals
  // Memory (cert-mem): only the nodes' bounds are kept for the whole grid, 9 bytes a node; the
  // intervals' relaxed rows (152 bytes each) are built one segment at a time, once for the backward
  // pass and again for the forward one (the same doubles), so a program of many sharp blend arcs
  // (1 500 to 6 000 intervals each, set by max_turn_rad) holds one arc's rows, not every arc's.
  std::vector<double> node(n + 1, kInf);  // cap at each node; later the backward bound
  std::vector<char> rest(n + 1, 0);
  rest[0] = rest[n] = 1;  // (4.14)
  const std::vector<double> corners = locus.corners(1e-9);
  TimeOptimalLowerBound out;
  out.intervals = n;
  double line_step = 0.0;                       // lines are exact at any step: reported only when there is no curve
  std::vector<std::size_t> first(segs + 1, 0);  // each segment's first interval
  for (std::size_t k = 0; k < segs; ++k) {
    const Segment& seg = locus.segment(k);
    const auto m = static_cast<std::size_t>(intervals_of(seg));
    first[k + 1] = first[k] + m;
    double& widest = seg.kind == SegmentKind::Line ? line_step : out.grid_step_m;
    widest = std::max(widest, seg.length_m / static_cast<double>(m));
    out.held_intervals = std::max(out.held_intervals, m);
    if (k > 0) {
      const double sj = locus.segment_start(k);
      for (double sc : corners)
        if (std::abs(sc - sj) <= 1e-12 * std::max(1.0, locus.length())) rest[first[k]] = 1;
    }
  }
  if (out.grid_step_m == 0.0) out.grid_step_m = line_step;
  // A grid of at most kLowerBoundKeepAllIntervals intervals (every thesis locus at the guide's L / 2000: some
  // 0.3 MB) keeps every interval's rows from the backward pass for the forward one, which then builds
  // none (the same doubles as building them again: build is deterministic); a larger one holds one
  // segment's at a time, as above.
  const bool keep_all = n <= keep_all_intervals.load();
  if (keep_all) out.held_intervals = n;
  std::vector<Relaxed> iv(out.held_intervals);  // the rows of one segment's intervals, or of all
  // Segment k's relaxed rows into iv[0, m); with `caps`, each interval's cap into the caps of its two
  // nodes, the segment's first node's into first_cap instead (its other side is segment k - 1's).
  const auto build = [&](std::size_t k, bool caps, double& first_cap) {
    const Segment& seg = locus.segment(k);
    const std::size_t m = first[k + 1] - first[k];
    Relaxed* rows = keep_all ? iv.data() + first[k] : iv.data();
    const double h = seg.length_m / static_cast<double>(m);
    double m2_t = 0.0, m2_kn = 0.0;
    second_derivative_bounds(seg, m2_t, m2_kn);
    // Step 1: the enclosure of a C^2 function on [0, h] from its ends: within h^2 / 8 max|f''| of the
    // chord; the rounding of the ends' evaluation is covered by 1e-15 (they are of order 1 and kappa).
    const double kmax = seg.max_abs_curvature();
    // On an arc the tangent turns by the same rotation every interval: applied to the last node's
    // (kResync - 1 times at most, some 1e-16 each), then evaluated afresh; 1e-13 covers that rounding.
    const bool line = seg.kind == SegmentKind::Line, arc = seg.kind == SegmentKind::Arc;
    const double round = arc ? 1e-13 : 1e-15;
    const double e_t = m2_t * h * h / 8.0 + round, e_kn = m2_kn * h * h / 8.0 + round * (1.0 + kmax);
    const double kappa = seg.curvature_at(0.0), turn_h = kappa * h;
    const double rot_c = arc ? std::cos(turn_h) : 1.0, rot_s = arc ? std::sin(turn_h) : 0.0;
    Eigen::Vector2d t0 = seg.tangent(0.0), kn0 = seg.curvature_at(0.0) * Eigen::Vector2d(-t0.y(), t0.x());
    for (std::size_t j = 0, i = first[k]; j < m; ++j, ++i) {
      if ((i & 255) == 0) check_interrupt();  // Ctrl-C (interrupt.hpp)
      Eigen::Vector2d t1 = t0, kn1 = kn0;
      if (arc && (j + 1) % kResync != 0 && j + 1 != m) {
        t1 = Eigen::Vector2d(rot_c * t0.x() - rot_s * t0.y(), rot_s * t0.x() + rot_c * t0.y());
        kn1 = kappa * Eigen::Vector2d(-t1.y(), t1.x());
      } else if (!line) {
        const double u1 = j + 1 == m ? seg.length_m : static_cast<double>(j + 1) * h;
        t1 = seg.tangent(u1);
        kn1 = seg.curvature_at(u1) * Eigen::Vector2d(-t1.y(), t1.x());
      }
      Relaxed& r = rows[j];
      r.h = h;
      r.cap = feed_x.empty() ? kInf : feed_x[k];
      // Rows of either half-plane of u, as cu u + cx x <= d, split by the sign of cu: a pair of an
      // upper bound on u (cu > 0) and a lower one (cu < 0) eliminates u (step 3, below); a row with
      // cu = 0 bounds x alone. Each half: both axes' two rows and the half's own bound on u.
      HalfPlane half[2];  // [u >= 0, u <= 0]
      for (int ax = 0; ax < 2; ++ax) {
        double a_lo = std::min(t0[ax], t1[ax]) - e_t, a_hi = std::max(t0[ax], t1[ax]) + e_t;
        double b_lo = std::min(kn0[ax], kn1[ax]) - e_kn, b_hi = std::max(kn0[ax], kn1[ax]) + e_kn;
        if (line) a_lo = a_hi = t0[ax], b_lo = b_hi = 0.0;  // exact: constant along a line
        const double am = limits.amax_m_s2[ax];
        // Step 3, the axis speed: |t_j| >= min |a| over the interval, so x <= (v_j / min |a|)^2.
        const double a_min = a_lo > 0.0 ? a_lo : a_hi < 0.0 ? -a_hi : 0.0;
        if (a_min > 0.0 && std::isfinite(limits.vmax_m_s[ax])) {
          const double v = limits.vmax_m_s[ax] / a_min;
          r.cap = std::min(r.cap, v * v);
        }
        // Step 2: over the interval a in [a_lo, a_hi], b in [b_lo, b_hi]; at x >= 0 and u >= 0 the row's
        // a u + b x lies in [a_lo u + b_lo x, a_hi u + b_hi x], at u <= 0 in [a_hi u + b_lo x, a_lo u + b_hi x]:
        // each half-plane of u a polygon that holds every point's rows.
        half[0].add(a_lo, b_lo, am);
        half[0].add(-a_hi, -b_hi, am);
        half[1].add(a_hi, b_lo, am);
        half[1].add(-a_lo, -b_hi, am);
        // Forward: u <= (amax - b_lo x) / a; backward: -u <= (amax + b_hi x) / a (a as in Relaxed).
        if (a_hi < 0.0) {  // -amax <= a u + b x <= amax is -amax <= (-a) u + (-b) x <= amax
          const double lo = a_lo, blo = b_lo;
          a_lo = -a_hi, a_hi = -lo, b_lo = -b_hi, b_hi = -blo;
        }
        r.a_lo[ax] = a_lo > 0.0 ? a_lo : 0.0;  // the tangent's component may vanish: no bound on u
        r.a_hi[ax] = a_hi, r.b_lo[ax] = b_lo, r.b_hi[ax] = b_hi, r.amax[ax] = am;
        if (r.a_lo[ax] > 0.0) {
          r.alpha_lo[ax] = am / a_lo;
          r.beta_f[ax] = b_lo / a_lo;
          r.beta_b[ax] = -b_hi / a_lo;
        }
      }
      half[0].add(-1.0, 0.0, 0.0);  // u >= 0
      half[1].add(1.0, 0.0, 0.0);   // u <= 0
      // Step 3, the curvature: the largest x of either polygon, by eliminating u (Fourier-Motzkin).
      const double cap_any = std::max(half[0].largest_x(), half[1].largest_x());
      r.cap = std::min(r.cap, cap_any);
      if (caps) {
        // A node's cap is min(min(inf, left interval's), right interval's), in that order, as before.
        if (j == 0)
          first_cap = r.cap;
        else
          node[i] = std::min(node[i], r.cap);
        node[i + 1] = std::min(node[i + 1], r.cap);
      }
      t0 = t1;
      kn0 = kn1;
    }
  };
  // In sigma = s_{i+1} - s: dx/dsigma = -2 u <= 2 (amax + b_hi x) / a, the forward form with b = -b_hi.
  const auto backward_end = [](const Relaxed& r, double x_end) {
    return std::min(row_step(x_end, r, 0, false), row_step(x_end, r, 1, false));
  };
  // Step 4, backward: x(s_{i+1}) <= B_{i+1} and -u <= K(x) / a bound x on the interval. A segment's
  // first node waits for the cap of segment k - 1's last interval (next_cap) and its own bound (next_eb).
  double next_cap = kInf, next_eb = kInf;
  for (std::size_t k = segs; k-- > 0;) {
    double first_cap = kInf;
    build(k, true, first_cap);
    const std::size_t i0 = first[k], m = first[k + 1] - i0;
    const std::size_t end = i0 + m;
    const Relaxed* rows = keep_all ? iv.data() + i0 : iv.data();
    if (k + 1 < segs) node[end] = std::min(node[end], next_cap);
    if (rest[end]) node[end] = 0.0;
    if (k + 1 < segs) node[end] = std::max(0.0, std::min(node[end], next_eb));
    for (std::size_t j = m; j-- > 0;) {
      const std::size_t i = i0 + j;
      if ((i & 255) == 0) check_interrupt();
      const double eb = backward_end(rows[j], node[i + 1]);
      if (j == 0) {
        next_cap = first_cap, next_eb = eb;
        break;
      }
      if (rest[i]) node[i] = 0.0;
      node[i] = std::max(0.0, std::min(node[i], eb));
    }
  }
  node[0] = std::min(node[0], next_cap);
  if (rest[0]) node[0] = 0.0;
  node[0] = std::max(0.0, std::min(node[0], next_eb));
  // Step 4, forward, and step 5: the time under the least of the three bounds on each interval; the
  // backward bound's line at each interval's start is computed again (the same doubles).
  double f = 0.0, total = 0.0;
  for (std::size_t k = 0; k < segs; ++k) {
    double unused = kInf;
    if (!keep_all) build(k, false, unused);
    const Relaxed* rows = keep_all ? iv.data() + first[k] : iv.data();
    for (std::size_t i = first[k]; i < first[k + 1]; ++i) {
      if ((i & 255) == 0) check_interrupt();
      const Relaxed& r = rows[i - first[k]];
      const double ef = std::min(row_step(f, r, 0, true), row_step(f, r, 1, true));
      total += interval_time(r.h, f, ef, backward_end(r, node[i + 1]), node[i + 1], r.cap);
      if (!(total < kInf))
        throw NoSolution("time-optimal bound: no motion possible near s = " +
                         std::to_string(locus.length() * static_cast<double>(i) / static_cast<double>(n)) + " m");
      f = std::max(0.0, std::min(ef, node[i + 1]));
    }
  }
  // Rounding: some 1e-16 per operation on a sum of positive terms, far below this allowance.
  out.lower_s = total * (1.0 - 1e-11);
  return out;
}

namespace detail {
void set_lower_bound_keep_all_intervals(std::size_t intervals) { keep_all_intervals = intervals; }
}  // namespace detail

}  // namespace servotraj
