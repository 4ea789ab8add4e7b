#include "servotraj/mintime.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <future>
#include <limits>
#include <optional>
#include <thread>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/g2_blend.hpp"
#include "servotraj/interrupt.hpp"
#include "servotraj/locus_window.hpp"
#include "servotraj/mintime_improved.hpp"
#include "servotraj/mintime_jerk.hpp"
#include "servotraj/mintime_samples.hpp"
#include "servotraj/mintime_thesis.hpp"
#include "servotraj/time_optimal.hpp"
#include "servotraj/time_optimal_bound.hpp"

// The driver: validates the input, cuts the locus at its corners into rest-to-rest pieces,
// solves the braking guide once, runs the chosen variant on each piece and assembles the samples.
// The path window is in locus_window.cpp, the variants in mintime_improved.cpp and mintime_thesis.cpp.

namespace servotraj {

using detail::kInf;
using detail::metres;
using Eigen::Vector2d;

namespace {

void validate(const MintimeInput& in) {
  require_positive("amax", in.amax_m_s2);
  require_positive("sample_time", in.sample_time_s);
  if (in.robots != 1 && in.robots != 2) throw InvalidInput("robots must be 1 or 2, got " + std::to_string(in.robots));
  require_finite("contribution_min", in.contribution_min);
  require_finite("contribution_max", in.contribution_max);
  if (!(in.contribution_min >= 0.0 && in.contribution_min <= 0.5))
    throw InvalidInput("contribution_min must be in [0, 0.5], got " + metres(in.contribution_min));
  if (!(in.contribution_max >= 0.5 && in.contribution_max <= 1.0))
    throw InvalidInput("contribution_max must be in [0.5, 1], got " + metres(in.contribution_max));
  require_finite("plan_margin", in.plan_margin);
  if (!(in.plan_margin >= 0.0 && in.plan_margin < 1e-3))
    throw InvalidInput("plan_margin must be in [0, 1e-3), got " + metres(in.plan_margin));
  for (int j = 0; j < 2; ++j) {
    require_finite("start_a", in.start_a_m[j]);
    require_finite("start_b", in.start_b_m[j]);
  }
  require_finite("chord_tolerance", in.chord_tolerance_m);
  if (in.chord_tolerance_m < 0.0)
    throw InvalidInput("chord_tolerance must be >= 0, got " + metres(in.chord_tolerance_m));
  if (in.step_budget == 0) throw InvalidInput("step_budget must be > 0");
  if (!(in.time_budget_s > 0.0) || !std::isfinite(in.time_budget_s))
    throw InvalidInput("time_budget must be finite and > 0, got " + metres(in.time_budget_s));
  const bool improved = in.variant == MintimeVariant::Improved;
  if (!(in.jerk_curvature_tolerance_m >= 0.0) || !std::isfinite(in.jerk_curvature_tolerance_m))
    throw InvalidInput("curvature tolerance must be finite and >= 0, got " + metres(in.jerk_curvature_tolerance_m));
  if (!(in.jerk_m_s3 >= 0.0) || !std::isfinite(in.jerk_m_s3))
    throw InvalidInput("jerk must be finite and >= 0 (0 for none), got " + metres(in.jerk_m_s3));
  if (in.per_robot_limits) {
    if (!improved) throw InvalidInput("per-robot limits: the thesis variant takes the scalar amax only");
    for (const auto* r : {&in.robot_a, &in.robot_b}) {
      const std::string who = r == &in.robot_a ? "robot_a" : "robot_b";
      for (int j = 0; j < 2; ++j) {
        const std::string axis = j == 0 ? " x" : " y";
        require_positive((who + " amax" + axis).c_str(), r->amax_m_s2[j]);
        if (!(r->jerk_m_s3[j] > 0.0))
          throw InvalidInput(who + " jerk" + axis + " must be > 0 (inf for none), got " + metres(r->jerk_m_s3[j]));
        if (!(r->vmax_m_s[j] > 0.0))
          throw InvalidInput(who + " vmax" + axis + " must be > 0 (inf for none), got " + metres(r->vmax_m_s[j]));
        if (!(r->travel_m(j, 0) <= r->travel_m(j, 1)))
          throw InvalidInput(who + " travel" + axis + ": min must be <= max, got [" + metres(r->travel_m(j, 0)) + ", " +
                             metres(r->travel_m(j, 1)) + "]");
      }
    }
  }
  for (int j = 0; j < 2; ++j) {
    const double r = in.split_a[j];
    if (std::isnan(r)) continue;
    if (!improved) throw InvalidInput("split_a: the thesis variant splits by its own rules");
    if (!(r >= 0.0 && r <= 1.0)) throw InvalidInput("split_a must be in [0, 1] per axis, got " + metres(r));
  }
  if (!in.segment_max_speed_m_s.empty()) {
    if (!improved) throw InvalidInput("segment_max_speed: the thesis variant has no feed caps");
    for (double v : in.segment_max_speed_m_s)
      if (!(v > 0.0)) throw InvalidInput("segment_max_speed: caps must be > 0 (inf for none), got " + metres(v));
  }
}

// Robot A's share of each axis and the relative motion's limits it gives. With shares r and
// 1 - r of a relative second difference d'', robot A moves r d'' and robot B (1 - r) d'', so the
// relative limit per axis is min(a_A / r, a_B / (1 - r)) (the sum a_A + a_B at r = a_A / (a_A + a_B)),
// and the same for speeds. One robot: r = 1.
struct Split {
  Vector2d r_a, amax_rel, vmax_rel;
};

// Any jerk limit given: the jerk-limited planner (mintime_jerk.hpp) plans.
bool jerk_limited(const MintimeInput& in) {
  if (!in.per_robot_limits) return in.jerk_m_s3 > 0.0;
  return in.robot_a.jerk_m_s3.array().isFinite().any() ||
         (in.robots == 2 && in.robot_b.jerk_m_s3.array().isFinite().any());
}

// Robot r's jerk limit per axis (inf: none).
Vector2d robot_jerk(const MintimeInput& in, const RobotAxisLimits& r) {
  if (in.per_robot_limits) return r.jerk_m_s3;
  return Vector2d::Constant(in.jerk_m_s3 > 0.0 ? in.jerk_m_s3 : kInf);
}

Split choose_split(const MintimeInput& in) {
  RobotAxisLimits a, b;
  if (in.per_robot_limits) {
    a = in.robot_a;
    b = in.robot_b;
  } else {
    a.amax_m_s2 = b.amax_m_s2 = Vector2d::Constant(in.amax_m_s2);
  }
  Split s;
  for (int j = 0; j < 2; ++j) {
    double r = 1.0;
    if (in.robots == 2) {
      r = std::isnan(in.split_a[j]) ? a.amax_m_s2[j] / (a.amax_m_s2[j] + b.amax_m_s2[j]) : in.split_a[j];
      if (in.contribution_bounds && std::isnan(in.split_a[j]))
        r = std::clamp(r, in.contribution_min, in.contribution_max);
    }
    s.r_a[j] = r;
    const double rb = in.robots == 2 ? 1.0 - r : 0.0;
    // x / 0 is inf here: a robot that takes no share of an axis does not bound it.
    s.amax_rel[j] = std::min(r > 0 ? a.amax_m_s2[j] / r : kInf, rb > 0 ? b.amax_m_s2[j] / rb : kInf);
    s.vmax_rel[j] = std::min(r > 0 ? a.vmax_m_s[j] / r : kInf, rb > 0 ? b.vmax_m_s[j] / rb : kInf);
  }
  return s;
}

// The pair's relative limit on one axis with robot A's share within [lo, hi] (split.pair_limit):
// min(x_a / r, x_b / (1 - r)) rises up to r0 = x_a / (x_a + x_b), where it is the sum, and falls
// beyond, so the sum when r0 lies within the bounds (returned as before, to the bit).
double pair_limit(double x_a, double x_b, double lo, double hi) {
  const double sum = x_a + x_b;
  if (std::isinf(x_a) && std::isinf(x_b)) return sum;
  const double r0 = std::isinf(x_a) ? 1.0 : std::isinf(x_b) ? 0.0 : x_a / sum;
  if (r0 > hi) return x_b / (1.0 - hi);
  if (r0 < lo) return x_a / lo;
  return sum;
}

// Rest-to-rest time of distance d at top speed v and acceleration a (the trapezoid, or the
// triangle where v is never reached).
double rest_to_rest(double d, double v, double a) { return v * v >= a * d ? 2.0 * std::sqrt(d / a) : d / v + v / a; }

}  // namespace

// The sampled certificate (docs/verify.md, "The certificate of a sampled plan"). A sampled
// rest-to-rest move has samples at t = kT, rest as verify pads it (a zero step before the first
// and after the last), second differences within h and steps within v. Along one direction its
// n steps d_k obey d_k <= min(k h, (n + 1 - k) h, v), so they cover at most
//   R(n) = sum_k min(k, n + 1 - k, v / h) h,
// which exceeds the continuous trapezoid's distance in the same time n T (a sampled move can end
// up to one period before the continuous optimum). The least n with R(n) >= d is a lower bound.
double sampled_reach(double n, double h, double v) {
  if (!(n > 0.0)) return 0.0;
  const double m = std::floor(n / 2.0), p = std::isfinite(v) ? std::floor(v / h) : kInf;
  // sum_{j=1..k} min(j h, v)
  const auto ramp = [&](double k) { return k <= p ? h * k * (k + 1.0) / 2.0 : h * p * (p + 1.0) / 2.0 + (k - p) * v; };
  double r = 2.0 * ramp(m);
  if (n - 2.0 * m > 0.5) r += std::min((m + 1.0) * h, v);
  return r;
}

namespace {

// The least number of steps n whose R(n) covers d (1e-9 below d: verify's rounding allowance).
double sampled_steps(double d, double h, double v) {
  const double target = d * (1.0 - 1e-9);
  if (!(target > 0.0)) return 0.0;
  double lo = 0.0, hi = 1.0;  // R(lo) < target <= R(hi)
  while (sampled_reach(hi, h, v) < target) {
    lo = hi;
    hi *= 2.0;
  }
  while (hi - lo > 1.0) {
    const double mid = std::floor((lo + hi) / 2.0);
    (sampled_reach(mid, h, v) < target ? lo : hi) = mid;
  }
  return hi;
}

// How long a move verify may leave out between a step's two samples (verify/program.py: a Locus
// merges moves below MERGED_MOVE_M = 10 um when it blends, absorbs those below 2 um otherwise), with
// its 1 ppm.
constexpr double kVerifyUnresolved_m = 10e-6 * (1.0 + 1e-6);

// The sampled certificate of one line from rest to rest: along its direction u the box allows
// h = min_j amax_j T^2 / |u_j| and steps up to min(min_j vmax_j / |u_j|, F) T, exactly (the
// samples stay on the line). Verify holds a step to the least cap of its two samples' lines (a
// sample at a joint may carry either move's) and of the moves between them, so every step with a
// sample inside the line is within F T, the first and last too, whatever the neighbours' F. Only a
// single step across the whole line has both samples at its ends, which may carry the neighbours'
// lines: where the line is shorter than what verify resolves between two samples, that step is held
// to max(F, min(before, after)) instead. `before_cap` / `after_cap` are the neighbours' caps (m/s),
// inf where unknown (outside the locus, a rapid or a stop, or a cap that may be clamped: verify
// reads the programmed F).
double sampled_line_time(const Segment& line, const PathLimits& limits, double max_speed_m_s, double T,
                         double before_cap_m_s, double after_cap_m_s) {
  const Eigen::Vector2d t = line.tangent(0.0);
  double a = kInf, v_axes = kInf;
  for (int j = 0; j < 2; ++j) {
    if (std::abs(t[j]) < 1e-14) continue;
    a = std::min(a, limits.amax_m_s2[j] / std::abs(t[j]));
    v_axes = std::min(v_axes, limits.vmax_m_s[j] / std::abs(t[j]));
  }
  const double h = a * T * T, v = std::min(v_axes, max_speed_m_s) * T;
  const double d = line.length_m;
  const double across = std::max(max_speed_m_s, std::min(before_cap_m_s, after_cap_m_s));
  if (d < kVerifyUnresolved_m && d * (1.0 - 1e-9) <= std::min({h, v_axes * T, across * T})) return T;
  return sampled_steps(d, h, v) * T;
}

// The cap a step next to segment k may be held to from that segment's side (verify: F, and Z's
// vmax where Z moves), inf where the given cap may be the machine's speed instead (a clamped F,
// which verify does not see): at or above the segment's own axes' cap.
double neighbour_cap(const Segment& seg, const PathLimits& limits, double cap_m_s) {
  if (!std::isfinite(cap_m_s)) return kInf;
  double v_axes = kInf;
  if (seg.kind == SegmentKind::Line) {
    const Eigen::Vector2d t = seg.tangent(0.0);
    for (int j = 0; j < 2; ++j)
      if (std::abs(t[j]) >= 1e-14) v_axes = std::min(v_axes, limits.vmax_m_s[j] / std::abs(t[j]));
  } else {
    v_axes = limits.vmax_m_s.minCoeff();
  }
  return cap_m_s >= v_axes * (1.0 - 1e-9) ? kInf : cap_m_s;
}

// The sampled certificate of a piece the phase plane solves, from its continuous profile v(s):
// the least number of steps when every step from s to s + l is held to
//   l <= T v(s + l / 2)                    (a step within a line), or
//   l <= T max(v(s), v(s + l / 2))          (a step across a joint next to an arc),
// taken greedily (each as long as allowed), times T, scaled down where the refined limit is below the
// profile's own time (the grid's error). On a line this is proven: the steps' speeds l_k / T at
// the step midpoints m_k obey l_k^2 - l_j^2 <= 2 h (m_k - m_j) (each step grows by at most h and
// the midpoints advance by (l_{k-1} + l_k) / 2), the continuous braking and acceleration curves,
// with rest (a zero step) at both ends' samples. On arcs it is a model, not a derivation: sampled
// plans brake up to half a step later than the continuous profile there (grbl_braid_cut2d.nc's
// contour: by 3.5% of the speed on chains of 0.2 mm arcs), which the second rule allows. On the
// lines next to an arc the lead of half a step lasts along the whole curve from the joint, which
// speed_near reads (docs/verify.md, "Leaving or entering an arc").
double sampled_piece_time(const Locus& piece, const TimeOptimalProfile& prof, const Eigen::Vector2d& amax_m_s2,
                          double continuous_s, double T) {
  const double h_path_m_s2 = amax_m_s2.norm();
  const Eigen::VectorXd& g = prof.s_m;
  const Eigen::VectorXd& v = prof.speed_m_s;
  const Eigen::Index n = g.size();
  const double L = g[n - 1];
  if (n < 2 || !(L > 0.0) || !(prof.duration_s > 0.0)) return continuous_s;
  // upper_bound(b, b + n, x) - b, looked for first next to the last answer of the same read site
  // (`hint`): the searches below ask each site for points within a step or so of each other,
  // millions of times on a long program, and the sites lie up to a step apart.
  const double* b = g.data();
  const auto upper = [&](double x, Eigen::Index& hint) {
    const auto is_answer = [&](Eigen::Index i) { return (i == n || x < b[i]) && (i == 0 || !(x < b[i - 1])); };
    for (const Eigen::Index d : {0, 1, -1, 2, -2, 3, 4}) {
      const Eigen::Index i = hint + d;
      if (i >= 0 && i <= n && is_answer(i)) return hint = i;
    }
    return hint = static_cast<Eigen::Index>(std::upper_bound(b, b + n, x) - b);
  };
  // v^2 is linear in s between grid points, except in a cell next to a node at rest (a piece's
  // ends): the grid is set by the piece's top speed (T v_max / 4, or L / 2000), far coarser there than
  // the steps, and v^2 linear from rest to a node at a slow cap F is an acceleration of F^2 / (2 ds),
  // not the box's (grbl_HSM_test.nc's contour ends on a 8.4 mm line at F500 to rest: 6 ms too many
  // in its last 65 um cell). There every step's chord obeys c^2 <= 2 a T^2 d, d the distance of its
  // midpoint from the rest and a the box along the cell's directions, min_j amax_j / |u_j| over the
  // tangents at its two nodes (docs/verify.md, "Next to rest"), so v^2 is read as at least
  // min(2 a d, the other node's v^2).
  const auto rest_accel = [&](Eigen::Index k) {  // a over the cell from node k - 1 to node k
    double a = h_path_m_s2;
    for (int j = 0; j < 2; ++j) {
      const double t = std::max(std::abs(piece.tangent(g[k - 1])[j]), std::abs(piece.tangent(g[k])[j]));
      if (t > 1e-14) a = std::min(a, amax_m_s2[j] / t);
    }
    return a;
  };
  const double two_a_first = 2.0 * rest_accel(1), two_a_last = 2.0 * rest_accel(n - 1);
  const auto speed = [&](double x, Eigen::Index& hint) {
    const Eigen::Index k = std::clamp<Eigen::Index>(upper(x, hint), 1, n - 1);
    const double cell = g[k] - g[k - 1];
    const double u = std::clamp((x - g[k - 1]) / std::max(cell, 1e-300), 0.0, 1.0);
    const double x0 = v[k - 1] * v[k - 1], x1 = v[k] * v[k];
    double x2 = x0 + u * (x1 - x0);
    const double two_a = k == 1 ? two_a_first : k == n - 1 ? two_a_last : 2.0 * h_path_m_s2;
    if (x0 == 0.0 && x1 > 0.0) x2 = std::max(x2, std::min(x1, two_a * u * cell));
    if (x1 == 0.0 && x0 > 0.0) x2 = std::max(x2, std::min(x0, two_a * (1.0 - u) * cell));
    return std::sqrt(std::max(0.0, x2));
  };
  Eigen::Index at_x = 0, at_m = 0, at_after = 0, at_before = 0, at_joint = 0;
  // A step across a joint next to an arc sees only part of the curvature change (first order);
  // within one arc the sampled problem differs from the continuous one to second order only.
  // A step from segment k0 to `end` touches an arc when it reaches past k0 and k0 or a segment up
  // to segment_at(end) is not a line: when end >= arc_from(k0), the start of the first such segment
  // after k0 (segment_at(end) >= j exactly when end >= segment_start(j)).
  const std::size_t segs = piece.segment_count();
  // piece.segment_at(s), looked for first at the last answer and the next segment.
  std::size_t seg_hint = 0;
  const auto segment_at = [&](double s) {
    for (const std::size_t k : {seg_hint, seg_hint + 1}) {
      if (k >= segs || (k > 0 && s < piece.segment_start(k))) continue;
      if (k + 1 == segs || s < piece.segment_start(k + 1)) return seg_hint = k;
    }
    return seg_hint = piece.segment_at(s);
  };
  std::size_t arc_k = segs;  // the first non-line segment after the last k0 asked for
  std::size_t arc_for = segs;
  const auto arc_from = [&](std::size_t k0) {
    if (k0 + 1 >= segs) return kInf;
    if (piece.segment(k0).kind != SegmentKind::Line) return piece.segment_start(k0 + 1);
    if (arc_for != k0 || arc_k <= k0) {
      arc_k = k0 + 1;
      while (arc_k < segs && piece.segment(arc_k).kind == SegmentKind::Line) ++arc_k;
      arc_for = k0;
    }
    return arc_k < segs ? piece.segment_start(arc_k) : kInf;
  };
  // On a line next to an arc a step's midpoint speed is read as the larger of the profile at m and
  // at m + d (after an arc) or m - d (before one), d = (T v(joint) + h) / 2, h = |amax| T^2 the most
  // a step grows: the step that crosses the joint sees only part of the curvature change, and every step
  // after it keeps that lead of about half a step along the whole acceleration (or braking) curve
  // that starts at the joint (without it a blended contour at F 7000 planned 0.429 s against a
  // count of 0.430 s).
  const double h_step = h_path_m_s2 * T * T;
  const auto curved = [&](std::size_t k) { return k < segs && piece.segment(k).kind != SegmentKind::Line; };
  // The leads of the last line asked for (a line's two joints: after its start, before its end).
  std::size_t lead_for = segs;
  double lead_after = 0.0, lead_before = 0.0;
  const auto speed_near = [&](double m) {
    const std::size_t k = segment_at(std::clamp(m, 0.0, L));
    double w = speed(m, at_m);
    if (piece.segment(k).kind != SegmentKind::Line) return w;
    // The lead: half the arc's step next to the joint (within T v there) and the h it may grow.
    const auto lead = [&](double joint) { return 0.5 * (T * speed(joint, at_joint) + h_step); };
    if (lead_for != k) {
      lead_for = k;
      lead_after = k > 0 && curved(k - 1) ? lead(piece.segment_start(k)) : kInf;
      lead_before = curved(k + 1) ? lead(piece.segment_start(k + 1)) : kInf;
    }
    if (lead_after < kInf) w = std::max(w, speed(m + lead_after, at_after));
    if (lead_before < kInf) w = std::max(w, speed(m - lead_before, at_before));
    return w;
  };
  const double l_max = T * v.maxCoeff();
  const double tol = 1e-12 * l_max;
  double x = 0.0, steps = 0.0;
  while (steps < 1e8) {
    check_interrupt();
    const std::size_t k0 = piece.segment_at(x);
    const double vx = speed(x, at_x), arc_at = arc_from(k0);
    // Room left under the step's speed rule: the step l fits when room(l) >= 0.
    const auto room = [&](double l) {
      const double vm = speed_near(x + 0.5 * l);
      return T * (std::min(L, x + l) >= arc_at ? std::max(vx, vm) : vm) - l;
    };
    // The longest step that fits, to 1e-12 of l_max: false position with the Illinois weights (the
    // value kept at an end that stays twice is halved: superlinear where room is smooth, a few
    // evaluations a step), bisection where the bracket has not halved in four rounds (a joint or a
    // jump of the rule). Plain false position converges from one side only, and alternating it
    // with bisection halves the bracket per two evaluations: 80 a step.
    double lo = 0.0, hi = l_max, g_lo = room(0.0), g_hi = room(l_max);
    if (g_hi >= 0.0) lo = hi;
    int side = 0, slow = 0;  // side: +1 when lo moved last, -1 when hi did
    double w_ref = hi - lo;
    for (int it = 0; it < 200 && hi - lo > tol; ++it) {
      const bool bisect = slow >= 4;
      double l = bisect || !(g_lo - g_hi > 0.0) ? 0.5 * (lo + hi) : lo + (hi - lo) * (g_lo / (g_lo - g_hi));
      l = std::clamp(l, lo + 0.25 * tol, hi - 0.25 * tol);
      const double gl = room(l);
      if (gl >= 0.0) {
        lo = l, g_lo = gl;
        if (side > 0) g_hi *= 0.5;
        side = bisect ? 0 : 1;
      } else {
        hi = l, g_hi = gl;
        if (side < 0) g_lo *= 0.5;
        side = bisect ? 0 : -1;
      }
      if (hi - lo <= 0.5 * w_ref || bisect) {
        w_ref = hi - lo;
        slow = 0;
      } else {
        ++slow;
      }
    }
    steps += 1.0;
    if (lo >= (L - x) * (1.0 - 1e-9) || !(lo > 0.0)) break;
    x += lo;
  }
  // The grid's error corrects the count downwards only: a coarse profile may be the faster.
  return steps * T * std::min(1.0, continuous_s / prof.duration_s);
}

// The feed caps as verify holds the steps (docs/verify.md, "A change of F"): a step is held to the
// least cap of the moves its two samples lie on (a sample at a joint may carry either move's line)
// and of the moves between them, so a step that touches a segment is within its F T and a change of
// F needs no widening. Only a segment shorter than kVerifyUnresolved_m that one step crosses whole
// is held to the caps at the step's two ends alone: it takes the larger of its own cap and the least
// of the largest caps within a step's reach (c T, c the piece's largest cap or |vmax|) on either
// side, inf where that reach leaves the piece (the neighbour may be a rapid). A relaxation: its
// profile is the faster. False when no cap rises so.
bool relax_unresolved_caps(const Locus& piece, const PathLimits& limits, double T, PathLimits& out_limits) {
  const std::vector<double>& caps = limits.segment_max_speed_m_s;
  const std::size_t segs = piece.segment_count();
  if (caps.size() != segs) return false;
  double c = 0.0;
  for (double cap : caps) c = std::max(c, cap);
  const double reach = std::min(c, limits.vmax_m_s.norm()) * T;
  bool raised = false;
  for (std::size_t j = 0; j < segs; ++j) {
    if (!(piece.segment(j).length_m < kVerifyUnresolved_m)) continue;
    const double a = piece.segment_start(j), e = a + piece.segment(j).length_m;
    // The largest caps a step's start and end may be held to; inf where the reach leaves the piece.
    double before = 0.0, after = 0.0;
    bool out_before = true, out_after = true;
    for (std::size_t i = j; i-- > 0;) {
      before = std::max(before, caps[i]);
      if (a - piece.segment_start(i) > reach) {
        out_before = false;
        break;
      }
    }
    for (std::size_t i = j + 1; i < segs; ++i) {
      after = std::max(after, caps[i]);
      if (piece.segment_start(i) + piece.segment(i).length_m - e > reach) {
        out_after = false;
        break;
      }
    }
    if (out_before) before = kInf;
    if (out_after) after = kInf;
    const double cap = std::max(caps[j], std::min(before, after));
    if (cap > caps[j]) {
      if (!raised) out_limits = limits;
      raised = true;
      out_limits.segment_max_speed_m_s[j] = cap;
    }
  }
  return raised;
}

// The same from a solve of its own, on a grid of about four points per step T v, with the caps of
// segments a step may cross unseen raised (relax_unresolved_caps).
double sampled_piece_time(const Locus& piece, const PathLimits& given_limits, double continuous_s, double T) {
  PathLimits relaxed;
  const bool relax = relax_unresolved_caps(piece, given_limits, T, relaxed);
  const PathLimits& limits = relax ? relaxed : given_limits;
  const double L = piece.length();
  TimeOptimalProfile prof = solve_time_optimal(piece, limits, L / 2000.0);
  const double need = T * prof.speed_m_s.maxCoeff() / 4.0;
  if (need < prof.grid_step_m) prof = solve_time_optimal(piece, limits, std::max(need, L / 50000.0));
  return sampled_piece_time(piece, prof, limits.amax_m_s2, continuous_s, T);
}

// The limit of a rest-to-rest piece (segments first..last, length d) that its feed caps bind
// nearly everywhere, bracketed without a phase-plane solve, as the lower end of the bracket when
// it is within 1e-4 of the upper: false otherwise (the caller solves the piece). Where the whole
// piece is at one cap F, no plan is faster than the rest-to-rest trapezoid at F with the largest
// path acceleration the box allows in any direction, |amax| (the lower bound). If F is within every
// axis's speed limit and, on every arc of radius r, F^2 <= r m / sqrt(2) (m the smaller axis of the
// box), then the centripetal acceleration never exceeds m / sqrt(2), so a tangential m / sqrt(2)
// fits in the box's inscribed circle at every speed up to F: the trapezoid at F with that
// acceleration is a feasible plan (the upper bound; tighter arcs slow it, below). A CAM pocket at its feed: the two
// differ by F (sqrt(2) / m - 1 / |amax|), some 1e-4 s, against pieces of seconds, where a solve fine enough to resolve
// its thousands of pieces costs seconds per piece.
// `sampled` is the same lower bound for the sampled plan: its chords c_k are within F T and change
// by at most |amax| T^2 a step (the box's diagonal), so they cover at most R(n) with h = |amax| T^2,
// v = F T; they cover the piece less what chords cut off arcs. A step of arc l <= lam = 1.05 F T
// on curvature <= k cuts at most l min(1, (k l)^2 / 24) (Schur: its chord is at least the
// circle's), so over the piece at most sum over arcs (len + 2 lam) min(1, (k lam)^2 / 24).
bool feed_bracket(const Locus& locus, std::size_t first, std::size_t last, double d, const std::vector<double>& feed,
                  const PathLimits& cert, double T, double& bound, double& sampled) {
  const double f = feed[first];
  const double m = cert.amax_m_s2.minCoeff(), a_hi = cert.amax_m_s2.norm(), a_lo = m / std::sqrt(2.0);
  if (!std::isfinite(f) || !(f <= cert.vmax_m_s.minCoeff()) || !(d > 0.0)) return false;
  // An arc too tight for F (CAM's blend of a near reversal) is passed at v_r = sqrt(r m / sqrt(2))
  // in the feasible plan: braking to v_r and back at m / sqrt(2) costs (F - v_r)^2 / (a F) more
  // than cruising, and the arc len / v_r - len / F. The plan slowest at each point of all these
  // is feasible too (each obeys |d(v^2)/ds| <= 2 a), and costs at most the sum of the extras.
  double extra = 0.0, cut = 0.0;
  const double lam = 1.05 * f * T;
  for (std::size_t j = first; j <= last; ++j) {
    if (feed[j] != f) return false;
    const Segment& seg = locus.segment(j);
    if (seg.kind == SegmentKind::Clothoid) return false;  // its curvature varies: solve the piece
    if (seg.kind != SegmentKind::Arc) continue;
    const double kl = lam / seg.radius_m;
    cut += (seg.length_m + 2.0 * lam) * std::min(1.0, kl * kl / 24.0);
    if (f * f <= seg.radius_m * a_lo) continue;
    const double v = std::sqrt(seg.radius_m * a_lo);
    extra += seg.length_m / v - seg.length_m / f + (f - v) * (f - v) / (a_lo * f);
  }
  const double lower = rest_to_rest(d, f, a_hi), upper = rest_to_rest(d, f, a_lo) + extra;
  if (!(upper - lower <= 1e-4 * lower)) return false;
  bound = lower;
  // Every step that touches the piece is within F T, its first and last too: verify holds a step
  // to the least cap of the moves it touches (the tool runs at the step's speed along all of it),
  // so a neighbour's larger F allows nothing more at the piece's ends. Only one step across a piece
  // shorter than what verify resolves has no sample inside it (sampled_line_time).
  const double h = a_hi * T * T, v = f * T;
  const bool one_step = d < kVerifyUnresolved_m && d * (1.0 - 1e-9) <= std::min(h, cert.vmax_m_s.norm() * T);
  sampled = one_step ? T : sampled_steps(std::max(0.0, d - cut), h, v) * T;
  return true;
}

bool improved_variant(const MintimeInput& in) { return in.variant == MintimeVariant::Improved; }

// The certificate of a locus without corners, from the braking guide's solve.
// How far below the guide's time the locus certificate's proven bound may lie (relative), and the
// angle its intervals on a curve turn by at first: about 0.15 of it is the bound's relative error.
constexpr double kCertTol = 5e-4;
constexpr double kCertTurnRad = 2e-3;

struct LocusCertificate {
  double limit_s = std::numeric_limits<double>::quiet_NaN();
  double grid_step_m = 0.0;
  double sampled_limit_s = std::numeric_limits<double>::quiet_NaN();
  bool has_sampled = false;  // a single line's sampled certificate comes from sampled_line_time instead
  bool from_guide = false;   // the sampled certificate's first solve was the guide's (MintimeStats)
};

// The certificate of one rest-to-rest piece that feed_bracket leaves (docs/verify.md, "A lower bound
// on the limit from one grid"): the piece has rest at both ends and no corner inside (its ends are
// the locus's cuts, corners above the same 1e-9 rad), its caps and box are the certificate's, so the
// one-grid bound is a lower bound on every plan of it. The exact solve on the guide's grid (L / 2000,
// finer where a step needs it, as sampled_piece_time's) lies above the limit; step and angle are
// halved (at most twice) until the bound is within kCertTol of it, as for the locus certificate.
// That profile then counts the sampled steps unless a segment a step may cross unseen raises its
// cap (relax_unresolved_caps).
struct PieceCertificate {
  double limit_s = 0.0;
  double sampled_limit_s = 0.0;
  double grid_step_m = 0.0;
};

// Whether the guide's solve is, to the bit, the solve of `limits` on the grid L / 2000 that
// sampled_piece_time(locus, limits, ...) starts from when no feed changes (then only its finer
// solve is left to make). The grid is the same when the step is; the rows are when amax and vmax are
// (a segment cap adds none); and each node's cap is when every segment whose cap differs between the
// two keeps its nodes' caps below both (the least of the bounds at a node is then the same).
bool guide_is_sampled_start(const Locus& locus, const TimeOptimalSolve& guide, const PathLimits& limits) {
  const PathLimits& g = guide.limits;
  if (!(guide.grid_step_m == locus.length() / 2000.0) || g.amax_m_s2 != limits.amax_m_s2 ||
      g.vmax_m_s != limits.vmax_m_s)
    return false;
  const std::size_t segs = locus.segment_count();
  const auto cap_of = [segs](const std::vector<double>& caps, std::size_t k) {
    return caps.size() == segs ? caps[k] : kInf;
  };
  const std::vector<double>& x = guide.grid.grid.x_cap;
  const std::vector<std::size_t>& seg_of = guide.grid.segment;
  if (seg_of.size() + 1 != x.size()) return false;
  for (std::size_t i = 0; i < seg_of.size(); ++i) {
    const std::size_t k = seg_of[i];
    const double vg = cap_of(g.segment_max_speed_m_s, k), vc = cap_of(limits.segment_max_speed_m_s, k);
    if (vg == vc) continue;
    const double below = std::min(vg * vg, vc * vc);
    if (!(x[i] < below && x[i + 1] < below)) return false;
  }
  return true;
}

// The one-grid lower bound (time_optimal_bound.hpp), first order in the angle its intervals turn:
// from `step` and kCertTurnRad, both halved (at most twice) until it is within kCertTol of
// `reference_s`, an exact solve's time, which lies above the limit.
// `first`, when given, is time_optimal_lower_bound(path, limits, step, kCertTurnRad), computed already.
TimeOptimalLowerBound bound_within_tolerance(const Locus& path, const PathLimits& limits, double step,
                                             double reference_s, const TimeOptimalLowerBound* first = nullptr) {
  double turn = kCertTurnRad;
  TimeOptimalLowerBound l = first != nullptr ? *first : time_optimal_lower_bound(path, limits, step, turn);
  for (int k = 0; k < 2 && l.lower_s < reference_s * (1.0 - kCertTol); ++k) {
    step /= 2.0;
    turn /= 2.0;
    l = time_optimal_lower_bound(path, limits, step, turn);
  }
  return l;
}

PieceCertificate piece_certificate(const Locus& piece, const PathLimits& limits, double T) {
  const double L = piece.length();
  TimeOptimalProfile prof = solve_time_optimal(piece, limits, L / 2000.0);
  const double need = T * prof.speed_m_s.maxCoeff() / 4.0;
  if (need < prof.grid_step_m) prof = solve_time_optimal(piece, limits, std::max(need, L / 50000.0));
  const TimeOptimalLowerBound l = bound_within_tolerance(piece, limits, prof.grid_step_m, prof.duration_s);
  PieceCertificate c;
  c.limit_s = l.lower_s;
  c.grid_step_m = l.grid_step_m;
  PathLimits relaxed;
  c.sampled_limit_s = relax_unresolved_caps(piece, limits, T, relaxed)
                          ? sampled_piece_time(piece, limits, l.lower_s, T)
                          : sampled_piece_time(piece, prof, limits.amax_m_s2, l.lower_s, T);
  return c;
}

// The certificate of a program with corners: the sums over its rest-to-rest pieces.
struct ProgramCertificate {
  double limit_s = 0.0;
  double sampled_limit_s = 0.0;
  double grid_step_m = 0.0;  // the finest refined piece's grid step
};

void take_program_certificate(const ProgramCertificate& c, MintimeResult& out) {
  out.limit_s = c.limit_s;
  out.sampled_limit_s = c.sampled_limit_s;
  out.limit_grid_step_m = c.grid_step_m;
}

// The jerk-limited plan's arc lengths into s_all, its limits and certificate into out. The relative
// motion's jerk limit per axis is split as the acceleration is: min(j_A / r, j_B / (1 - r)).
void plan_jerk_limited(const Locus& locus, const MintimeInput& in, const Split& split, const PathLimits& cert,
                       double chord_tol, MintimeResult& out, std::vector<double>& s_all, std::vector<Vector2d>& q) {
  // A curvature tolerance replaces every curvature jump by clothoids within it (g2_blend.hpp), and
  // the plan follows that path, stopping only where jumps remain (sharp corners); none: exact stops.
  G2Smoothed smoothed;
  const bool smooth = in.jerk_curvature_tolerance_m > 0.0;
  if (smooth) smoothed = smooth_curvature_detailed(locus, in.jerk_curvature_tolerance_m);
  const Locus& path = smooth ? smoothed.path : locus;
  const Vector2d ja = robot_jerk(in, in.robot_a), jb = robot_jerk(in, in.robot_b);
  JerkPlanInput jp;
  jp.sample_time_s = in.sample_time_s;
  jp.time_budget_s = in.time_budget_s;
  jp.limits.amax_m_s2 = split.amax_rel;
  jp.limits.vmax_m_s = split.vmax_rel;
  for (int j = 0; j < 2; ++j) {
    const double ra = split.r_a[j], rb = in.robots == 2 ? 1.0 - ra : 0.0;
    jp.limits.jerk_m_s3[j] = std::min(ra > 0 ? ja[j] / ra : kInf, rb > 0 ? jb[j] / rb : kInf);
  }
  out.relative_jerk_m_s3 = jp.limits.jerk_m_s3;
  if (!jp.limits.jerk_m_s3.allFinite())
    throw InvalidInput("jerk: every axis of the relative motion needs a jerk limit once one is given");
  // The chord tolerance and the feeds as path speed caps per segment (the jerk plan's speed on an
  // arc is smooth, so the step within the arc's cap is the whole condition).
  const bool feeds = !in.segment_max_speed_m_s.empty();
  if (feeds && in.segment_max_speed_m_s.size() != locus.segment_count())
    throw InvalidInput("segment_max_speed: one cap per locus segment needed, got " +
                       std::to_string(in.segment_max_speed_m_s.size()) + " for " +
                       std::to_string(locus.segment_count()));
  if (feeds && smooth) throw InvalidInput("segment_max_speed: not with a curvature tolerance (the segments change)");
  if (chord_tol > 0.0 || feeds) {
    for (std::size_t k = 0; k < path.segment_count(); ++k) {
      const Segment& seg = path.segment(k);
      // A clothoid's chord cap is its sharpest end's arc's.
      const double kmax = seg.max_abs_curvature();
      double v =
          kmax > 0.0 && chord_tol > 0.0 ? detail::arc_step_for_chord(1.0 / kmax, chord_tol) / in.sample_time_s : kInf;
      if (feeds) v = std::min(v, in.segment_max_speed_m_s[k]);
      jp.segment_max_speed_m_s.push_back(v);
    }
  }
  jp.stops = smooth ? smoothed.stops_s : jerk_stop_points(path);
  const JerkProfile prof = plan_jerk_profile(path, jp);
  s_all = prof.s_m;
  q.clear();
  for (double s : s_all) q.push_back(path.position(s));
  out.stats.corner_stops = prof.stats.stops;
  out.stats.rollout_steps = prof.stats.rollout_steps;
  out.stats.steps = prof.stats.rollouts;
  out.stats.fold_backs = prof.stats.bisections;
  if (in.certificate) {
    // What the robots together allow whatever their split: the sums, as for limit_s.
    JerkAxisLimits both;
    both.amax_m_s2 = cert.amax_m_s2;
    both.vmax_m_s = cert.vmax_m_s;
    both.jerk_m_s3 = in.robots == 2 ? Vector2d(ja + jb) : ja;
    if (both.jerk_m_s3.allFinite()) {
      const double bound = jerk_limit(path, both, jp.stops);
      // Along the programmed path limit_s bounds it too; a smoothed path is another path.
      out.jerk_limit_s = smooth ? bound : std::max(bound, out.limit_s);
    }
  }
}

}  // namespace

std::string to_string(MintimeVariant variant) { return variant == MintimeVariant::Thesis ? "thesis" : "improved"; }

MintimeVariant parse_mintime_variant(const std::string& name) {
  if (name == "improved") return MintimeVariant::Improved;
  if (name == "thesis") return MintimeVariant::Thesis;
  throw InvalidInput("variant must be improved or thesis, got '" + name + "'");
}

MintimeResult plan_mintime(const Locus& locus, const MintimeInput& in) {
  validate(in);
  locus.validate();
  MintimeResult out;
  const double L = locus.length();
  const double T = in.sample_time_s;
  // Per-robot, per-axis bound on the second difference: the sampled (4.13).
  const double h = in.amax_m_s2 * T * T * (1.0 - in.plan_margin);
  const Split split = choose_split(in);
  out.split_a = split.r_a;
  out.relative_amax_m_s2 = split.amax_rel;
  out.relative_vmax_m_s = split.vmax_rel;
  const double a_min = in.per_robot_limits ? split.amax_rel.minCoeff() : in.amax_m_s2;
  const double max_samples = 4.0 * std::sqrt(2.0 * L / (a_min * T * T)) + 100.0;
  if (max_samples > 2e7)
    throw InvalidInput("sample_time too small for this locus and amax: about " + metres(max_samples) +
                       " samples would be needed");

  // Unfilleted corners split the path into rest-to-rest pieces (zero speed at each corner).
  std::vector<double> cuts{0.0};
  for (double c : locus.corners())
    if (c > cuts.back() && c < L) cuts.push_back(c);
  cuts.push_back(L);
  out.stats.corner_stops = cuts.size() - 2;

  detail::LocusWindow path(locus, out.stats, in.step_budget, in.time_budget_s);
  double furthest = 0.0;
  std::vector<double> s_all;
  std::vector<Vector2d> pa_all, pb_all;
  const Vector2d q0 = locus.start();
  // The braking-curve guide: the time-optimal profile for the relative motion's box, a backward
  // pass computed once, so that the step-back does not have to rediscover it sample by sample.
  // Kept with its grid: the certificate's refinement reuses the bounds at the nodes they share.
  TimeOptimalSolve guide_solve;
  const TimeOptimalProfile& guide = guide_solve.profile;
  const bool use_guide = in.variant == MintimeVariant::Improved && in.braking_guide;
  // The chord tolerance is a speed limit on every arc, which the guide must know too.
  const double chord_tol = use_guide ? in.chord_tolerance_m : 0.0;
  const bool feeds = !in.segment_max_speed_m_s.empty();
  if (feeds && in.segment_max_speed_m_s.size() != locus.segment_count())
    throw InvalidInput("segment_max_speed: one cap per locus segment needed, got " +
                       std::to_string(in.segment_max_speed_m_s.size()) + " for " +
                       std::to_string(locus.segment_count()));
  std::vector<double> feed_step;  // F T per segment, less the margin: the sampled feed cap
  for (double v : in.segment_max_speed_m_s) feed_step.push_back(v * T * (1.0 - in.plan_margin));
  // The certificate's bounds: what the two robots together allow whatever their split.
  PathLimits cert;
  {
    RobotAxisLimits a, b;
    if (in.per_robot_limits) {
      a = in.robot_a;
      b = in.robot_b;
    } else {
      a.amax_m_s2 = b.amax_m_s2 = Vector2d::Constant(in.amax_m_s2);
    }
    cert.amax_m_s2 = in.robots == 2 ? Vector2d(a.amax_m_s2 + b.amax_m_s2) : a.amax_m_s2;
    cert.vmax_m_s = in.robots == 2 ? Vector2d(a.vmax_m_s + b.vmax_m_s) : a.vmax_m_s;
    if (in.robots == 2 && in.contribution_bounds) {
      // A's share r of every step held within (4.15): the relative limit is at most
      // max_r min(x_a / r, x_b / (1 - r)) over [lo, hi], the sum unless x_a / (x_a + x_b) lies
      // outside the bounds (then the nearer bound's value), whatever share each step takes.
      for (int j = 0; j < 2; ++j) {
        cert.amax_m_s2[j] = pair_limit(a.amax_m_s2[j], b.amax_m_s2[j], in.contribution_min, in.contribution_max);
        cert.vmax_m_s[j] = pair_limit(a.vmax_m_s[j], b.vmax_m_s[j], in.contribution_min, in.contribution_max);
      }
    }
    cert.segment_max_speed_m_s = in.segment_max_speed_m_s;
  }
  bool guide_is_cert = false;
  // The locus certificate when the guide solved its problem: computed beside the planner's steps
  // (the future) or before them, and taken once the steps are done.
  std::future<LocusCertificate> locus_certificate;
  std::optional<LocusCertificate> locus_certificate_now;
  std::function<LocusCertificate()> certify_now;
  // The guide's solve, for a certificate started before it (below). Declared after the future, so
  // destroyed before it (whose destructor joins the thread): should the call fail before the guide
  // is solved, the promise is broken first and the waiting thread gets broken_promise, not a hang.
  std::promise<void> guide_done;
  const bool jerk = jerk_limited(in);
  if (jerk && !improved_variant(in)) throw InvalidInput("jerk: the thesis variant has no jerk limit");
  if (use_guide && !jerk) {
    // The relative motion's box: 2 amax per axis for two equal robots, the split's limits otherwise.
    PathLimits box;
    box.amax_m_s2 = split.amax_rel;
    box.vmax_m_s = split.vmax_rel;
    if (chord_tol > 0.0 || feeds) {
      for (std::size_t k = 0; k < locus.segment_count(); ++k) {
        const Segment& seg = locus.segment(k);
        // A clothoid is capped as the circle of its tightest curvature.
        const double r = seg.kind == SegmentKind::Arc ? seg.radius_m
                         : seg.kind == SegmentKind::Clothoid && seg.max_abs_curvature() > 0.0
                             ? 1.0 / seg.max_abs_curvature()
                             : 0.0;
        double v = r > 0.0 && chord_tol > 0.0 ? detail::arc_step_for_chord(r, chord_tol) / T : kInf;
        if (feeds) v = std::min(v, in.segment_max_speed_m_s[k]);
        box.segment_max_speed_m_s.push_back(v);
      }
    }
    // The guide solved the certificate's problem when the split's limits are the sums and no
    // chord-tolerance cap can bind: on an arc the box allows at most v^2 = r (ax + ay).
    // (The split's a_A / r is the sum a_A + a_B up to rounding.)
    auto same = [](const Vector2d& x, const Vector2d& y) {
      for (int j = 0; j < 2; ++j)
        if (!(x[j] == y[j] || std::abs(x[j] - y[j]) <= 1e-12 * std::abs(y[j]))) return false;
      return true;
    };
    guide_is_cert = same(box.amax_m_s2, cert.amax_m_s2) && same(box.vmax_m_s, cert.vmax_m_s);
    for (std::size_t k = 0; guide_is_cert && k < box.segment_max_speed_m_s.size(); ++k) {
      const double feed = feeds ? in.segment_max_speed_m_s[k] : kInf;
      const double v = box.segment_max_speed_m_s[k];  // min(chord cap, feed)
      const Segment& seg = locus.segment(k);
      guide_is_cert = v == feed || (seg.kind == SegmentKind::Arc && v * v >= seg.radius_m * cert.amax_m_s2.sum());
    }
    const bool locus_cert = in.certificate && guide_is_cert && cuts.size() == 2;
    const bool beside = in.certificate_beside_plan && std::thread::hardware_concurrency() > 1;
    // The guide must resolve the samples, not only the path: a plan of more samples than grid
    // points (the S chained 16 times: 4400 samples, 125 grid points per S, 1.7x the fold-backs)
    // gets one grid point per sample, up to L / 50000. The feed caps alone bound the samples from
    // below (each segment takes at least its length over its cap); at 50000 or more the fine grid
    // is known without the coarse solve (a long program at its feed: half the guide's cost).
    double at_feed_s = feeds ? 0.0 : kInf;
    for (std::size_t k = 0; feeds && k < locus.segment_count(); ++k)
      at_feed_s += locus.segment(k).length_m / in.segment_max_speed_m_s[k];
    const bool fine_known = feeds && at_feed_s / T >= 50000.0;
    // The certificate reads the guide (its grid step, time and profile), but its first one-grid
    // bound needs only the step of the guide's grid: beside the plan it starts before the guide's
    // solve, with the step the coarse grid L / 2000 will have (path_grid_max_step, the same double),
    // and waits for the guide only after that bound. Where the guide is solved on another grid
    // (refined for the samples), that bound is not used: it is computed again from the guide's step.
    const double early_step = path_grid_max_step(locus, L / 2000.0);
    // The guide's time is at least at_feed_s (each segment's length over its cap, the guide's caps
    // no higher): above 2000 samples the guide is surely refined, and that first bound not made.
    const bool early = beside && !(feeds && at_feed_s / T > 2000.0);
    if (locus_cert) {
      // limit_s is a lower bound by proof on one grid (docs/verify.md, "A lower bound on the limit
      // from one grid"), within kCertTol of the guide's exact solve, which lies above the limit (it
      // converges from above), so within kCertTol of the limit: 10x within the 0.5% goal.
      // It reads only the locus, the limits and the guide, as the planner's steps do: on a machine
      // of two or more threads it runs beside them (the numbers are the same; the call ends sooner).
      const auto certify = [&locus, &cert, &guide_solve, T, early_step](const std::shared_future<void>& solved) {
        std::optional<TimeOptimalLowerBound> first;
        if (solved.valid()) {
          first = time_optimal_lower_bound(locus, cert, early_step, kCertTurnRad);
          solved.get();  // the guide's solve (its exception, or broken_promise if the call failed first)
        }
        const TimeOptimalProfile& g = guide_solve.profile;
        if (first && !(g.grid_step_m == early_step)) first.reset();
        LocusCertificate c;
        c.has_sampled = locus.segment_count() > 1 || locus.segment(0).kind != SegmentKind::Line;
        // A lower bound by proof within kCertTol of the guide's time, which lies above the limit.
        const TimeOptimalLowerBound l =
            bound_within_tolerance(locus, cert, g.grid_step_m, g.duration_s, first ? &*first : nullptr);
        c.limit_s = l.lower_s;
        c.grid_step_m = l.grid_step_m;
        // The guide resolves a step where its grid has about four points per T v; a segment a step
        // may cross unseen raises its cap (relax_unresolved_caps), which needs a solve of its own.
        if (!c.has_sampled) return c;
        PathLimits relaxed;
        const bool relaxes = relax_unresolved_caps(locus, cert, T, relaxed);
        const double need = T * g.speed_m_s.maxCoeff() / 4.0;
        if (!relaxes && g.grid_step_m <= need) {
          c.sampled_limit_s = sampled_piece_time(locus, g, cert.amax_m_s2, l.lower_s, T);
        } else if (!relaxes && guide_is_sampled_start(locus, guide_solve, cert)) {
          // The guide is the first of sampled_piece_time's two solves (below): only the finer one is made.
          c.from_guide = true;
          const TimeOptimalProfile fine = solve_time_optimal(locus, cert, std::max(need, locus.length() / 50000.0));
          c.sampled_limit_s = sampled_piece_time(locus, fine, cert.amax_m_s2, l.lower_s, T);
        } else {
          c.sampled_limit_s = sampled_piece_time(locus, cert, l.lower_s, T);
        }
        return c;
      };
      if (early) {
        // The thread holds its own copy of the shared future: this frame's may be gone by the
        // time it reads it (an exception unwinding to the future's join).
        locus_certificate = std::async(std::launch::async, certify, guide_done.get_future().share());
      }
      // One thread: after the guide's solve, below.
      certify_now = [certify] { return certify(std::shared_future<void>()); };
    }
    if (!fine_known) guide_solve = solve_time_optimal_kept(locus, box, L / 2000.0);
    const double samples = fine_known ? at_feed_s / T : guide.duration_s / T;
    double step = L / 2000.0;
    if (samples > 2000.0) {
      step = L / std::min(samples, 50000.0);
      guide_solve = solve_time_optimal_kept(locus, box, step);
    }
    if (locus_certificate.valid())
      guide_done.set_value();
    else if (certify_now && beside)  // beside the plan, from the guide's solve (as before this stop)
      locus_certificate = std::async(std::launch::async, certify_now);
    else if (certify_now)
      locus_certificate_now = certify_now();
  }
  // The program certificate (corners): computed beside the planner's steps (the future) or before them.
  std::future<ProgramCertificate> program_certificate;
  if (in.certificate && cuts.size() > 2) {
    // Corners stop the motion, so the limit is the sum over the rest-to-rest pieces. A piece that
    // is one line (CAM polylines: nearly all) has the exact trapezoid time; a piece at one feed cap
    // that binds it nearly everywhere is bracketed within 1e-4 (feed_bracket); the others get the
    // one-grid lower bound on their own (piece_certificate). So every term is a lower bound by proof.
    // A grid for the whole path would have to resolve every piece of 50 um, which
    // it does only some ten halvings below the guide's step. The sampled certificate is the sum
    // of the pieces' sampled ones and of the period each corner's sample is held (rest: a zero step).
    // Like the locus certificate it reads only the locus, the limits and the cuts: on a machine of
    // two or more threads it runs beside the steps (the same numbers; the call ends sooner).
    const auto certify = [&locus, &cert, &cuts, &in, feeds, T]() {
      double total = 0.0, finest = 0.0, sampled = static_cast<double>(cuts.size() - 2) * T;
      for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
        std::size_t first = locus.segment_at(cuts[k]), last = first;
        while (last + 1 < locus.segment_count() && locus.segment_start(last + 1) < cuts[k + 1]) ++last;
        const double feed = feeds ? in.segment_max_speed_m_s[first] : kInf;
        if (first == last && locus.segment(first).kind == SegmentKind::Line) {
          total += rest_to_rest_line_time(locus.segment(first), cert, feed);
          const std::vector<double>& caps = in.segment_max_speed_m_s;
          const double before =
              feeds && first > 0 ? neighbour_cap(locus.segment(first - 1), cert, caps[first - 1]) : kInf;
          const double after = feeds && first + 1 < locus.segment_count()
                                   ? neighbour_cap(locus.segment(first + 1), cert, caps[first + 1])
                                   : kInf;
          sampled += sampled_line_time(locus.segment(first), cert, feed, T, before, after);
          continue;
        }
        double bound = 0.0, bound_sampled = 0.0;
        if (feeds && feed_bracket(locus, first, last, cuts[k + 1] - cuts[k], in.segment_max_speed_m_s, cert, T, bound,
                                  bound_sampled)) {
          total += bound;
          sampled += bound_sampled;
          continue;
        }
        // Each segment copied as it is. Rebuilt from its end or centre (line_to, arc), a joint's two
        // tangents differed by the rounding of the rebuilt end over the next segment's length (5e-8 rad
        // after a 2 um blend line), above a corner's 1e-9 rad: the solve stopped at every such joint,
        // a "lower bound" three times the verified plan on a blended polyline of arcs (coop-cert).
        Locus piece(locus.segment(first).start);
        for (std::size_t j = first; j <= last; ++j) piece.append_segment(locus.segment(j));
        PathLimits sub = cert;
        if (feeds)
          sub.segment_max_speed_m_s.assign(in.segment_max_speed_m_s.begin() + static_cast<std::ptrdiff_t>(first),
                                           in.segment_max_speed_m_s.begin() + static_cast<std::ptrdiff_t>(last + 1));
        const PieceCertificate c = piece_certificate(piece, sub, T);
        total += c.limit_s;
        sampled += c.sampled_limit_s;
        finest = std::max(finest, c.grid_step_m);
      }
      return ProgramCertificate{total, sampled, finest};
    };
    // A jerk-limited plan reads the limit (the floor of its own bound): it is computed first there.
    if (!jerk && in.certificate_beside_plan && std::thread::hardware_concurrency() > 1)
      program_certificate = std::async(std::launch::async, certify);
    else
      take_program_certificate(certify(), out);
  } else if (in.certificate && !guide_is_cert) {
    // Jerk-limited plans (no guide): to 1e-4, as the guide's refinement (2e-6 costs 20 ms on the S).
    const TimeOptimalLimit l = time_optimal_limit(locus, cert, jerk ? 1e-4 : 2e-6);
    out.limit_s = l.limit_s;
    out.limit_grid_step_m = l.grid_step_m;
    if (locus.segment_count() > 1 || locus.segment(0).kind != SegmentKind::Line)
      out.sampled_limit_s = sampled_piece_time(locus, cert, l.limit_s, T);
  }
  if (in.certificate && cuts.size() == 2 && locus.segment_count() == 1 && locus.segment(0).kind == SegmentKind::Line)
    out.sampled_limit_s =
        sampled_line_time(locus.segment(0), cert, feeds ? in.segment_max_speed_m_s[0] : kInf, T, kInf, kInf);
  // The sampled bounds of the relative motion per axis: (4.13) and the speed limit. h / r is
  // exact for the equal robots' r = 1/2, so their box is 2 h as before to the last bit.
  detail::StepLimits lim;
  for (int j = 0; j < 2; ++j) {
    const double ra = split.r_a[j], rb = in.robots == 2 ? 1.0 - ra : 0.0;
    const double ha = (in.per_robot_limits ? in.robot_a.amax_m_s2[j] : in.amax_m_s2) * T * T * (1.0 - in.plan_margin);
    const double hb = (in.per_robot_limits ? in.robot_b.amax_m_s2[j] : in.amax_m_s2) * T * T * (1.0 - in.plan_margin);
    lim.h[j] = std::min(ra > 0 ? ha / ra : kInf, rb > 0 ? hb / rb : kInf);
    lim.v[j] = split.vmax_rel[j] * T * (1.0 - in.plan_margin);
  }
  lim.feed_step = feeds ? &feed_step : nullptr;
  if (jerk) {
    std::vector<Vector2d> q;
    plan_jerk_limited(locus, in, split, cert, chord_tol, out, s_all, q);
    // Its stops are at curvature jumps, not only at the corners the sum above holds a period at.
    out.sampled_limit_s = std::numeric_limits<double>::quiet_NaN();
    for (const Vector2d& qi : q) {
      const Vector2d dq = qi - q0;
      pa_all.push_back(in.robots == 2 ? Vector2d(split.r_a.cwiseProduct(dq)) : dq);
      pb_all.push_back(in.robots == 2 ? Vector2d(-(Vector2d::Ones() - split.r_a).cwiseProduct(dq)) : Vector2d::Zero());
    }
  } else
    try {
      try {
        Vector2d pa = Vector2d::Zero(), pb = Vector2d::Zero();
        for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
          if (in.variant == MintimeVariant::Improved) {
            auto piece =
                detail::plan_improved_piece(path, out.stats, lim, cuts[k], cuts[k + 1], furthest,
                                            use_guide ? &guide : nullptr, T, use_guide && in.speed_cap, chord_tol);
            // The robots' positions follow from the arc lengths (robot_offsets below): a long
            // program's millions of samples are not held twice.
            if (s_all.empty())
              s_all = std::move(piece);  // one piece (a blended contour): no second copy
            else
              s_all.insert(s_all.end(), piece.begin(), piece.end());
          } else {
            const auto piece =
                detail::plan_thesis_piece(path, out.stats, in, h, cuts[k], cuts[k + 1], pa, pb, furthest);
            for (const detail::ThesisSample& smp : piece) {
              s_all.push_back(smp.s);
              pa_all.push_back(smp.pa);
              pb_all.push_back(smp.pb);
            }
            pa = pa_all.back();
            pb = pb_all.back();
          }
        }
      } catch (...) {
        // The certificate ran first before it ran beside: its error (Ctrl-C, bad input) comes first.
        if (program_certificate.valid()) program_certificate.get();
        throw;
      }
    } catch (const detail::BudgetExhausted&) {
      throw NoSolution("step budget of " + std::to_string(in.step_budget) + " path evaluations exhausted after " +
                       std::to_string(out.stats.fold_backs) + " fold-backs; got to s = " + metres(furthest) + " m of " +
                       metres(L) + " m (" + metres(100.0 * furthest / L) + "%)");
    } catch (const detail::TimeBudgetExhausted&) {
      throw NoSolution("time budget of " + metres(in.time_budget_s) + " s ran out after " +
                       std::to_string(out.stats.steps) + " path evaluations and " +
                       std::to_string(out.stats.fold_backs) + " fold-backs; got to s = " + metres(furthest) + " m of " +
                       metres(L) + " m (" + metres(100.0 * furthest / L) + "%)");
    }

  if (program_certificate.valid()) take_program_certificate(program_certificate.get(), out);
  if (locus_certificate.valid()) locus_certificate_now = locus_certificate.get();
  if (locus_certificate_now) {
    out.limit_s = locus_certificate_now->limit_s;
    out.limit_grid_step_m = locus_certificate_now->grid_step_m;
    if (locus_certificate_now->has_sampled) out.sampled_limit_s = locus_certificate_now->sampled_limit_s;
    out.stats.certificate_from_guide = locus_certificate_now->from_guide ? 1 : 0;
  }

  // Improved variant: each axis split in the fixed shares r and 1 - r (1/2 each for equal
  // robots), so each robot's differences are those shares of the relative ones. A jerk-limited
  // plan's arc lengths may be along the smoothed path, not this one: its positions are kept.
  const bool from_s = in.variant == MintimeVariant::Improved && !jerk;
  const auto robot_offsets = [&](std::size_t k, Vector2d& pa, Vector2d& pb) {
    if (!from_s) {
      pa = pa_all[k];
      pb = pb_all[k];
      return;
    }
    detail::split_offset(path.at(s_all[k]) - q0, split.r_a, in.robots, pa, pb);
  };
  const auto n = static_cast<Eigen::Index>(s_all.size());
  out.path_length_m = L;
  out.duration_s = static_cast<double>(n - 1) * T;
  if (from_s && !in.sample_columns) {
    // The caller writes the samples from s_m (write_mintime_samples, which checks the travel too).
    out.s_m = Eigen::Map<const Eigen::VectorXd>(s_all.data(), n);
    return out;
  }
  out.t_s.resize(n);
  out.s_m.resize(n);
  out.robot_a_m.resize(n, 2);
  out.robot_b_m.resize(n, 2);
  out.relative_m.resize(n, 2);
  out.contribution_a.resize(std::max<Eigen::Index>(n - 1, 0), 2);
  Vector2d pa_prev = Vector2d::Zero(), pb_prev = Vector2d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    Vector2d pa, pb;
    robot_offsets(k, pa, pb);
    out.t_s[i] = static_cast<double>(i) * T;
    out.s_m[i] = s_all[k];
    out.robot_a_m.row(i) = (in.start_a_m + pa).transpose();
    out.robot_b_m.row(i) = (in.start_b_m + pb).transpose();
    out.relative_m.row(i) = (q0 + pa - pb).transpose();
    if (i > 0) {
      // (4.15) per axis and signed, dA_j / dC_j, as verify checks it: |dA| / |dC| lies between the
      // two axes' shares whatever they are, and is positive for a robot running against C. An axis
      // whose step is within rounding of zero (a hold whose arc length moved by an ulp) has no share
      // to speak of: below 1e-9 of the positions' size its rounding exceeds 1e-6, so it is NaN.
      const Vector2d da = pa - pa_prev, d = (pa - pb) - (pa_prev - pb_prev);
      const double scale = pa.norm() + pb.norm() + pa_prev.norm() + pb_prev.norm();
      for (int j = 0; j < 2; ++j)
        out.contribution_a(i - 1, j) =
            std::abs(d[j]) > 1e-9 * scale ? da[j] / d[j] : std::numeric_limits<double>::quiet_NaN();
    }
    pa_prev = pa;
    pb_prev = pb;
  }
  check_mintime_travel(in, out.robot_a_m, out.robot_b_m);
  return out;
}

}  // namespace servotraj
