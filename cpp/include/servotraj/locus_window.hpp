#pragma once
//! \file locus_window.hpp
//! The path window of the minimum-time planners (thesis 4.3): which arc lengths ahead of a sample
//! put the relative motion inside the box that the acceleration limit allows, from the exact
//! line and arc geometry, confirmed by evaluating positions. Internal to the planners.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "servotraj/interrupt.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/mintime.hpp"
#include "servotraj/text.hpp"

namespace servotraj::detail {

using Eigen::Vector2d;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

//! A closed interval of arc length (m).
struct Interval {
  double lo, hi;
};

//! Thrown when the step budget runs out (caught by the driver, which says how far it got).
struct BudgetExhausted {};
//! Thrown when the wall-time budget runs out.
struct TimeBudgetExhausted {};

// A fixed-capacity list of intervals: the path window is evaluated millions of times, so it
// avoids the heap. A line or a short arc piece meets an axis-aligned box in at most a few pieces.
struct Intervals {
  static constexpr int kCap = 32;
  Interval v[kCap];
  int n = 0;
  void push(double lo, double hi) {
    if (n < kCap) v[n++] = {lo, hi};
  }
  bool empty() const { return n == 0; }
  const Interval* begin() const { return v; }
  const Interval* end() const { return v + n; }
  const Interval& front() const { return v[0]; }
  const Interval& back() const { return v[n - 1]; }
};

//! Largest coordinate magnitude.
inline double inf_norm(const Vector2d& v) { return v.cwiseAbs().maxCoeff(); }

// The longest step along an arc of radius r whose chord stays within tol of the arc: the sagitta
// r (1 - cos(phi / 2)) <= tol. inf when tol >= 2 r, where every chord is within tol.
inline double arc_step_for_chord(double r, double tol) {
  return tol < 2.0 * r ? 2.0 * r * std::acos(1.0 - tol / r) : kInf;
}

//! A number as the planners' messages print it (6 significant digits).
inline std::string metres(double v) { return number_text(v); }

//! The locus between arc lengths sa and sb as the planners see it: positions, the step caps of
//! arcs, and the window of arc lengths whose position lies in an axis-aligned box; it also counts
//! the work against the budgets shared by both planner variants.
class LocusWindow {
 public:
  LocusWindow(const Locus& locus, MintimeStats& stats, std::size_t budget, double time_budget_s)
      : locus_(locus),
        stats_(stats),
        budget_(budget),
        deadline_(std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                         std::chrono::duration<double>(time_budget_s))) {
    for (std::size_t k = 0; k <= locus.segment_count(); ++k) starts_.push_back(locus.segment_start(k));
    line_dir_.resize(locus.segment_count(), Vector2d::Zero());
    for (std::size_t k = 0; k < locus.segment_count(); ++k) {
      const Segment& seg = locus.segment(k);
      // single_segment_window's and axis_set's direction cosines, the same expression per axis.
      if (seg.kind == SegmentKind::Line)
        for (int axis = 0; axis < 2; ++axis) line_dir_[k][axis] = (seg.end[axis] - seg.start[axis]) / seg.length_m;
    }
    set_hint(0);
  }

  //! Same value as locus.position(s), but the planner evaluates millions of positions close to
  //! one another, so the segment of the previous evaluation is tried before a binary search.
  Vector2d at(double s) const {
    const std::size_t k = segment_at(s);
    const Segment& seg = locus_.segment(k);
    const double u = std::clamp(s - starts_[k], 0.0, seg.length_m);
    return seg.kind == SegmentKind::Line ? line_position(seg, u) : seg.position(u);
  }

  //! Segment::position on a line, here where the planners evaluate it (most of a program's steps): the
  //! same expression, so the same double, without the call.
  static Vector2d line_position(const Segment& seg, double u) {
    if (seg.length_m <= 0.0) return seg.start;
    return seg.start + (seg.end - seg.start) * (u / seg.length_m);
  }

  //! locus.position(s) for a trial rollout, whose samples are never kept: the same double on a line
  //! or a clothoid; on an arc within kTrialPositionUlps ulps of (|centre| + r) of it, from the
  //! (cos, sin) of the last anchor angle on that arc by one rotation through a Taylor series
  //! (no sincos) while the angle stays within kTrialRotationRad of the anchor, else from a new
  //! anchor (sincos, the very double at(s) gives).
  Vector2d trial_at(double s) const;
  //! The bound of trial_at's distance from at(s) per axis, in units of eps (|centre| + r).
  static constexpr double kTrialPositionUlps = 8.0;
  //! The largest rotation trial_at takes from its anchor (rad).
  static constexpr double kTrialRotationRad = 0.25;

  //! Arc length where segment k starts (k = the segment count: the locus's length) (m).
  double segment_start(std::size_t k) const { return starts_[k]; }
  //! Segment k of the locus.
  const Segment& segment(std::size_t k) const { return locus_.segment(k); }

  //! Same value as locus.segment_at(s): the first segment whose end exceeds s, the last one past
  //! the end. The last segment found is tried first, by the arc lengths it covers (kept with it: two
  //! comparisons), then its neighbours (the planner walks forward, and a step's search range
  //! reaches into the next segment), then the binary search.
  std::size_t segment_at(double s) const {
    if (s >= hint_lo_ && s < hint_hi_) return hint_;
    return seek_segment(s);
  }

  //! The longest step from sa (position qa) that ends at sb (position qb), under
  //! - the curvature speed limit (when speed_cap): on an arc v^2 <= (h / T^2) r f with
  //!   f = |cos| + |sin| of the normal's angle (the box's vertex solution, where the tangential
  //!   acceleration takes what the centripetal leaves), so the step may be sqrt(h r f) long with f
  //!   its least value over the angles the step covers. f is concave on each quarter turn: its
  //!   least value is at an end, or 1 at an axis direction inside. The ends' f comes from their
  //!   positions, so no trigonometry;
  //! - the chord tolerance (when chord_tol > 0): a step within one arc has sagitta
  //!   r (1 - cos(phi / 2)), so it may be 2 r acos(1 - tol / r) long; a step across a joint stays
  //!   within d^2 / (2 r) of the joint's tangent line, and so does its chord: sqrt(2 r tol).
  //! With per-axis bounds h = (hx, hy) the vertex solution is v^2 T^2 <= hx |px| + hy |py| (p the
  //! end's offset from the centre), concave on each quarter turn as well, hx r or hy r at an axis
  //! direction inside (the least of them taken).
  //!   A step across joints may also be as long as its turning allows: a curve of length L whose
  //!   tangent turns by theta in all stays within (L / 2) tan(theta / 2) of its chord when it turns
  //!   one way (it lies in the triangle of its chord and its end tangents), within (L / 2) sin(theta)
  //!   otherwise (theta <= pi / 2: every tangent within theta of the chord's direction); the larger
  //!   of the two caps holds. A 40 um blend arc of 0.2 rad is crossed in one step of 0.2 mm at a
  //!   chord tolerance of 10 um where sqrt(2 r tol) allowed 63 um.
  //! - the feed (when feed_step): a step covering segment k may be feed_step[k] long.
  //! Lines alone without feeds: no limit (inf).
  double step_cap(double sa, const Vector2d& qa, double sb, const Vector2d& qb, const Vector2d& hv, bool speed_cap,
                  double chord_tol, const std::vector<double>* feed_step) const {
    double cap = kInf, chord_cap = kInf;
    std::size_t k0 = segment_at(sa);
    const std::size_t k1 = segment_at(sb);
    // A step from a sample a rounding short of a segment's end (where the planner ends a step
    // just before a tight arc's neighbour) covers nothing of that segment: its caps do not apply.
    if (k0 < k1 && starts_[k0 + 1] - sa <= 8.0 * std::numeric_limits<double>::epsilon() * std::abs(starts_[k0 + 1]))
      ++k0;
    const double h = hv.x();
    for (std::size_t k = k0; k <= k1; ++k) {
      if (feed_step) cap = std::min(cap, (*feed_step)[k]);
      const Segment& seg = locus_.segment(k);
      if (seg.kind == SegmentKind::Clothoid) {
        // Bounded by the circle of its tightest curvature, with f = 1 (the least of |cos| + |sin|).
        const double kmax = seg.max_abs_curvature();
        if (!(kmax > 0.0)) continue;
        const double r = 1.0 / kmax;
        if (chord_tol > 0.0 && chord_tol < 2.0 * r)
          chord_cap = std::min(chord_cap, k0 == k1 ? chord_step(k, r, chord_tol) : std::sqrt(2.0 * r * chord_tol));
        if (speed_cap) cap = std::min(cap, std::sqrt(hv.minCoeff() * r));
        continue;
      }
      if (seg.kind != SegmentKind::Arc) continue;
      const double r = seg.radius_m;
      if (chord_tol > 0.0 && chord_tol < 2.0 * r)
        chord_cap = std::min(chord_cap, k0 == k1 ? chord_step(k, r, chord_tol) : std::sqrt(2.0 * r * chord_tol));
      if (!speed_cap) continue;
      const double ua = std::clamp(sa - starts_[k], 0.0, seg.length_m),
                   ub = std::clamp(sb - starts_[k], 0.0, seg.length_m);
      const Vector2d pa = (k == k0 ? qa : seg.start) - seg.center, pb = (k == k1 ? qb : seg.end) - seg.center;
      const double sigma = seg.sweep_rad > 0 ? 1.0 : -1.0, quarter = 0.5 * kPi;
      const double ta = seg.start_angle_rad + sigma * ua / r, tb = seg.start_angle_rad + sigma * ub / r;
      const bool crosses = std::floor(std::min(ta, tb) / quarter) != std::floor(std::max(ta, tb) / quarter);
      if (hv.x() == hv.y()) {
        const double f = crosses ? 1.0 : std::min(pa.cwiseAbs().sum(), pb.cwiseAbs().sum()) / r;
        cap = std::min(cap, std::sqrt(h * r * std::max(f, 1.0)));
      } else {
        const double h_lo = hv.minCoeff() * r;
        const double g = std::min(hv.dot(pa.cwiseAbs()), hv.dot(pb.cwiseAbs()));
        cap = std::min(cap, std::sqrt(std::max(crosses ? std::min(g, h_lo) : g, h_lo)));
      }
    }
    if (k0 != k1 && chord_tol > 0.0 && chord_cap < kInf)
      chord_cap = std::max(chord_cap, turning_chord_cap(sa, sb, chord_tol));
    return std::min(cap, chord_cap);
  }

  //! The longest step within [sa, sb] whose chord stays within chord_tol of the path by the path's
  //! turning over [sa, sb] alone (see step_cap): the larger of 2 tol / (tan(major / 2) + 4 minor)
  //! (major, minor: its turning the main way and the other way; 0 from a half turn) and
  //! 2 tol / sin(theta) (theta = major + minor; 0 beyond a quarter turn). Joints' tangent jumps count
  //! as turning.
  double turning_chord_cap(double sa, double sb, double chord_tol) const {
    const std::size_t k0 = segment_at(sa), k1 = segment_at(sb);
    double left = 0.0, right = 0.0;  // turning counter-clockwise and clockwise (rad)
    const auto add = [&](double a) { (a > 0.0 ? left : right) += std::abs(a); };
    for (std::size_t k = k0; k <= k1; ++k) {
      const Segment& seg = locus_.segment(k);
      const double ua = std::clamp(sa - starts_[k], 0.0, seg.length_m),
                   ub = std::clamp(sb - starts_[k], 0.0, seg.length_m);
      if (seg.kind == SegmentKind::Arc) {
        add((seg.sweep_rad > 0 ? 1.0 : -1.0) * (ub - ua) / seg.radius_m);
      } else if (seg.kind == SegmentKind::Clothoid) {
        // Its curvature may change sign: both ways, by the most it can turn.
        const double t = (ub - ua) * seg.max_abs_curvature();
        left += t;
        right += t;
      }
      if (k < k1) {
        const Segment& nx = locus_.segment(k + 1);
        const Vector2d t0 = seg.tangent(seg.length_m), t1 = nx.tangent(0.0);
        add(std::atan2(t0.x() * t1.y() - t0.y() * t1.x(), t0.dot(t1)));
      }
    }
    const double theta = left + right, major = std::max(left, right), minor = std::min(left, right);
    if (!(theta > 0.0)) return kInf;
    // Turns the other way (a joint's rounding, an S) by `minor` in all move the path and its chord
    // by at most L minor each from the one-way path whose tangent is the running extreme of its own.
    const double one_way = major < kPi ? 2.0 * chord_tol / (std::tan(0.5 * major) + 4.0 * minor) : 0.0;
    return std::max(one_way, theta <= 0.5 * kPi ? 2.0 * chord_tol / std::sin(theta) : 0.0);
  }

  //! A step no longer than this cannot break step_cap, so step_cap need not be evaluated for it:
  //! the least of sqrt(h r) (f >= 1, h the smaller axis), sqrt(2 r tol) over the arcs in [sa, sb]
  //! and the feed steps of the segments there. inf without arcs and feeds.
  double step_floor(double sa, double sb, const Vector2d& hv, bool speed_cap, double chord_tol,
                    const std::vector<double>* feed_step) const {
    // Every step of the planners asks, nearly always with the same limits: each segment's floor is
    // kept (the same doubles: a least value does not depend on the order it is taken in).
    const double h = hv.minCoeff();
    if (!(floor_h_ == h && floor_speed_cap_ == speed_cap && floor_chord_tol_ == chord_tol &&
          floor_feed_ == feed_step)) {
      floor_h_ = h;
      floor_speed_cap_ = speed_cap;
      floor_chord_tol_ = chord_tol;
      floor_feed_ = feed_step;
      floors_.assign(locus_.segment_count(), std::numeric_limits<double>::quiet_NaN());
    }
    double lo = kInf;
    const std::size_t k0 = segment_at(sa), k1 = segment_at(sb);
    for (std::size_t k = k0; k <= k1; ++k) {
      double& f = floors_[k];
      if (std::isnan(f)) f = segment_step_floor(k, h, speed_cap, chord_tol, feed_step);
      lo = std::min(lo, f);
    }
    return lo;
  }

  bool in_box(double s, const Vector2d& lo, const Vector2d& hi) const {
    const Vector2d q = at(s);
    return q.x() >= lo.x() && q.x() <= hi.x() && q.y() >= lo.y() && q.y() <= hi.y();
  }

  void count() {
    if (++stats_.steps > budget_) throw BudgetExhausted{};
    // The clock is read every 4096 evaluations only: it costs more than one evaluation.
    if ((stats_.steps & 4095u) == 0 && std::chrono::steady_clock::now() > deadline_) throw TimeBudgetExhausted{};
    if ((stats_.steps & 255u) == 0) check_interrupt();  // Ctrl-C (interrupt.hpp)
  }

  //! Components of {s in [sa, sb] : position(s) in [lo, hi]}, from the exact line/arc geometry,
  //! with both ends of every component confirmed by evaluating the position itself.
  Intervals window(const Vector2d& lo, const Vector2d& hi, double sa, double sb);
  //! window(lo, hi, sa, sb).front().lo, if the window is not empty, without polishing the ends
  //! nobody reads (maximum deceleration only needs the nearest feasible point): same value, same
  //! count, about half the position evaluations.
  bool window_front(const Vector2d& lo, const Vector2d& hi, double sa, double sb, double& front);
  //! The analytic front of the window, unconfirmed: off from window_front by rounding only (a few
  //! ulps of s), which cannot change whether a trial deceleration gets past a failure at the
  //! bisection's tolerance, and it costs no position evaluation. For trials whose samples are
  //! never kept.
  bool window_front_analytic(const Vector2d& lo, const Vector2d& hi, double sa, double sb, double& front);
  //! The analytic components of the window, merged across small gaps, ends not yet confirmed (not
  //! counted). Within one line, or one arc turning within one quadrant (nearly every step), from
  //! single_segment_window: the same doubles as raw_window_general.
  Intervals raw_window(const Vector2d& lo, const Vector2d& hi, double sa, double sb);
  //! raw_window from every segment's axis sets in [sa, sb], intersected, sorted and merged: the
  //! reference of the single-segment path.
  Intervals raw_window_general(const Vector2d& lo, const Vector2d& hi, double sa, double sb) const;

 private:
  //! raw_window where [sa, sb] lies in segment k and the window is at most one interval there (a line,
  //! or an arc turning within one quadrant): `out` set, true; false where it does not apply.
  bool single_segment_window(std::size_t k, const Vector2d& lo, const Vector2d& hi, double sa, double sb,
                             Intervals& out) const;
  //! window_front_analytic on an arc within one quadrant from one inverse trigonometric call where
  //! that gives single_segment_window's doubles: 1 (front set), 0 (empty), -1 (undecided: take the
  //! full expressions).
  int arc_front(std::size_t k, const Vector2d& lo, const Vector2d& hi, double sa, double sb, double& front) const;
  //! The analytic ends can be off by rounding (acos near +-1): pull each end inside by bisection
  //! against the evaluated position, so every returned end is feasible as evaluated.
  bool polish(const Interval& iv, const Vector2d& lo, const Vector2d& hi, Interval& out) const;
  //! A point of iv whose evaluated position is in the box: its low end, else its high end, else
  //! the first of 15 interior points that is; false if none is.
  bool inside_point(const Interval& iv, const Vector2d& lo, const Vector2d& hi, double& inside, bool& lo_ok) const;
  //! The boundary between a point in the box (good) and one outside it (bad), to adjacent doubles.
  //! The analytic end is off by rounding only (a few ulps; ~sqrt(eps) r where acos is flat), so a
  //! walk in from it by growing steps brackets the boundary within a few ulps of it, and the
  //! bisection then only has that bracket left: a handful of position evaluations instead of ~55
  //! for bisecting the whole interval. Where the box is crossed once between the two (what a
  //! bisection assumes anyway), the result is the same double.
  double edge(double good, double bad, const Vector2d& lo, const Vector2d& hi) const;

  //! arc_step_for_chord(r, chord_tol) of segment k (r its radius, or its tightest one), kept per
  //! segment: step_cap asks it on every capped step within one arc (an acos each, 3% of a plan),
  //! nearly always with the same tolerance. The same double (the same expression, once).
  double chord_step(std::size_t k, double r, double chord_tol) const {
    if (!(chord_steps_tol_ == chord_tol)) {
      chord_steps_tol_ = chord_tol;
      chord_steps_.assign(locus_.segment_count(), std::numeric_limits<double>::quiet_NaN());
    }
    double& c = chord_steps_[k];
    if (std::isnan(c)) c = arc_step_for_chord(r, chord_tol);
    return c;
  }

  //! step_floor over segment k alone (h the smaller axis's bound).
  double segment_step_floor(std::size_t k, double h, bool speed_cap, double chord_tol,
                            const std::vector<double>* feed_step) const {
    double lo = kInf;
    if (feed_step) lo = std::min(lo, (*feed_step)[k]);
    const Segment& seg = locus_.segment(k);
    if (seg.kind == SegmentKind::Line) return lo;
    // A clothoid counts as the circle of its tightest curvature, as in step_cap.
    const double kmax = seg.max_abs_curvature();
    if (!(kmax > 0.0)) return lo;
    const double r = seg.kind == SegmentKind::Arc ? seg.radius_m : 1.0 / kmax;
    if (speed_cap) lo = std::min(lo, std::sqrt(h * r));
    if (chord_tol > 0.0 && chord_tol < 2.0 * r) lo = std::min(lo, std::sqrt(2.0 * r * chord_tol));
    return lo;
  }

  //! Segment k covers [lo, hi) of arc length for segment_at: lo = starts_[k] (-inf for the first),
  //! hi = starts_[k + 1] (inf for the last), as Locus::segment_at's upper_bound on the ends decides.
  void set_hint(std::size_t k) const {
    const std::size_t n = starts_.size() - 1;
    hint_ = k;
    if (n == 0) {  // no segment: nothing is covered (Locus::segment_at throws)
      hint_lo_ = kInf;
      hint_hi_ = -kInf;
      return;
    }
    hint_lo_ = k == 0 ? -kInf : starts_[k];
    hint_hi_ = k + 1 >= n ? kInf : starts_[k + 1];
  }
  bool covers(std::size_t k, double s) const {
    const std::size_t n = starts_.size() - 1;
    return (k == 0 || s >= starts_[k]) && (k + 1 == n || s < starts_[k + 1]);
  }
  std::size_t seek_segment(double s) const {
    const std::size_t n = starts_.size() - 1, k = hint_;
    if (k + 1 < n && covers(k + 1, s))
      set_hint(k + 1);
    else if (k > 0 && covers(k - 1, s))
      set_hint(k - 1);
    else
      set_hint(locus_.segment_at(s));
    return hint_;
  }

  const Locus& locus_;
  MintimeStats& stats_;
  std::size_t budget_;
  std::chrono::steady_clock::time_point deadline_;
  std::vector<double> starts_;                       // segment_start(k) for k = 0..segment_count()
  std::vector<Vector2d> line_dir_;                   // a line's (end - start) / length per axis (others: 0)
  mutable std::size_t hint_ = 0;                     // segment of the last position evaluated
  mutable double hint_lo_ = -kInf, hint_hi_ = kInf;  // the arc lengths hint_ covers (set_hint)
  mutable int last_entry_axis_ = 0;                  // arc_front's axis that entered last, tried first next time
  // trial_at's anchor: its arc (none: the segment count), angle and (cos, sin) there.
  mutable std::size_t anchor_seg_ = std::numeric_limits<std::size_t>::max();
  mutable double anchor_rad_ = 0.0, anchor_cos_ = 1.0, anchor_sin_ = 0.0;
  // step_floor's kept floors per segment (NaN: not yet) and the limits they are for.
  mutable std::vector<double> floors_;
  mutable double floor_h_ = std::numeric_limits<double>::quiet_NaN();
  mutable bool floor_speed_cap_ = false;
  mutable double floor_chord_tol_ = 0.0;
  mutable const std::vector<double>* floor_feed_ = nullptr;
  // chord_step's kept steps per segment (NaN: not yet) and the tolerance they are for.
  mutable std::vector<double> chord_steps_;
  mutable double chord_steps_tol_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace servotraj::detail
