#include "servotraj/mintime.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/time_optimal.hpp"

namespace servotraj {

namespace {

using Eigen::Vector2d;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

struct Interval {
  double lo, hi;
};

struct BudgetExhausted {};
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

double inf_norm(const Vector2d& v) { return v.cwiseAbs().maxCoeff(); }

// The longest step along an arc of radius r whose chord stays within tol of the arc: the sagitta
// r (1 - cos(phi / 2)) <= tol. inf when tol >= 2 r, where every chord is within tol.
double arc_step_for_chord(double r, double tol) { return tol < 2.0 * r ? 2.0 * r * std::acos(1.0 - tol / r) : kInf; }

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

// Arc-length parameters u in [ua, ub] of a segment where one coordinate lies in [lo, hi].
Intervals axis_set(const Segment& seg, int axis, double lo, double hi, double ua, double ub) {
  Intervals out;
  if (seg.kind == SegmentKind::Line) {
    const double p = seg.start[axis];
    const double dir = (seg.end[axis] - seg.start[axis]) / seg.length_m;
    if (std::abs(dir) < 1e-15) {
      if (p >= lo && p <= hi) out.push(ua, ub);
      return out;
    }
    double u1 = (lo - p) / dir, u2 = (hi - p) / dir;
    if (u1 > u2) std::swap(u1, u2);
    u1 = std::max(u1, ua);
    u2 = std::min(u2, ub);
    if (u1 <= u2) out.push(u1, u2);
    return out;
  }
  // Arc: coordinate = centre + r cos(theta) (x) or r sin(theta) (y), theta = theta0 + sigma u / r.
  const double r = seg.radius_m;
  const double clo = (lo - seg.center[axis]) / r, chi = (hi - seg.center[axis]) / r;
  if (clo > 1.0 || chi < -1.0) return out;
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
      double u1, u2;
      if (sigma > 0) {
        u1 = (a - t0) * r;
        u2 = (b - t0) * r;
      } else {
        u1 = (t0 - b) * r;
        u2 = (t0 - a) * r;
      }
      u1 = std::max(u1, ua);
      u2 = std::min(u2, ub);
      if (u1 <= u2) out.push(u1, u2);
    }
  }
  return out;
}

// The path between arc lengths sa and sb, and the work counters shared by both variants.
class Path {
 public:
  Path(const Locus& locus, MintimeStats& stats, std::size_t budget, double time_budget_s)
      : locus_(locus), stats_(stats), budget_(budget),
        deadline_(std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                          std::chrono::duration<double>(time_budget_s))) {
    for (std::size_t k = 0; k <= locus.segment_count(); ++k) starts_.push_back(locus.segment_start(k));
  }

  // Same value as locus.position(s), but the planner evaluates millions of positions close to
  // one another, so the segment of the previous evaluation is tried before a binary search.
  Vector2d at(double s) const {
    const std::size_t k = segment_at(s);
    const Segment& seg = locus_.segment(k);
    return seg.position(std::clamp(s - starts_[k], 0.0, seg.length_m));
  }

  // Same value as locus.segment_at(s): the first segment whose end exceeds s, the last one past
  // the end; the last segment found is tried first.
  std::size_t segment_at(double s) const {
    const std::size_t n = starts_.size() - 1, k = hint_;
    const bool in_k = (k == 0 || s >= starts_[k]) && (k + 1 == n || s < starts_[k + 1]);
    if (!in_k) hint_ = locus_.segment_at(s);
    return hint_;
  }

  // The longest step from sa (position qa) that ends at sb (position qb), under
  // - the curvature speed limit (when speed_cap): on an arc v^2 <= (h / T^2) r f with
  //   f = |cos| + |sin| of the normal's angle (the box's vertex solution, where the tangential
  //   acceleration takes what the centripetal leaves), so the step may be sqrt(h r f) long with f
  //   its least value over the angles the step covers. f is concave on each quarter turn: its
  //   least value is at an end, or 1 at an axis direction inside. The ends' f comes from their
  //   positions, so no trigonometry;
  // - the chord tolerance (when chord_tol > 0): a step within one arc has sagitta
  //   r (1 - cos(phi / 2)), so it may be 2 r acos(1 - tol / r) long; a step across a joint stays
  //   within d^2 / (2 r) of the joint's tangent line, and so does its chord: sqrt(2 r tol).
  // Lines alone: no limit (inf).
  double step_cap(double sa, const Vector2d& qa, double sb, const Vector2d& qb, double h, bool speed_cap,
                  double chord_tol) const {
    double cap = kInf;
    const std::size_t k0 = segment_at(sa), k1 = segment_at(sb);
    for (std::size_t k = k0; k <= k1; ++k) {
      const Segment& seg = locus_.segment(k);
      if (seg.kind != SegmentKind::Arc) continue;
      const double r = seg.radius_m;
      if (chord_tol > 0.0 && chord_tol < 2.0 * r)
        cap = std::min(cap, k0 == k1 ? arc_step_for_chord(r, chord_tol) : std::sqrt(2.0 * r * chord_tol));
      if (!speed_cap) continue;
      const double ua = std::clamp(sa - starts_[k], 0.0, seg.length_m), ub = std::clamp(sb - starts_[k], 0.0, seg.length_m);
      const Vector2d pa = (k == k0 ? qa : seg.start) - seg.center, pb = (k == k1 ? qb : seg.end) - seg.center;
      const double sigma = seg.sweep_rad > 0 ? 1.0 : -1.0, quarter = 0.5 * kPi;
      const double ta = seg.start_angle_rad + sigma * ua / r, tb = seg.start_angle_rad + sigma * ub / r;
      const double f = std::floor(std::min(ta, tb) / quarter) != std::floor(std::max(ta, tb) / quarter)
                           ? 1.0
                           : std::min(pa.cwiseAbs().sum(), pb.cwiseAbs().sum()) / r;
      cap = std::min(cap, std::sqrt(h * r * std::max(f, 1.0)));
    }
    return cap;
  }

  // A step no longer than this cannot break step_cap, so step_cap need not be evaluated for it:
  // the least of sqrt(h r) (f >= 1) and sqrt(2 r tol) over the arcs in [sa, sb]. inf without arcs.
  double step_floor(double sa, double sb, double h, bool speed_cap, double chord_tol) const {
    double lo = kInf;
    const std::size_t k0 = segment_at(sa), k1 = segment_at(sb);
    for (std::size_t k = k0; k <= k1; ++k) {
      const Segment& seg = locus_.segment(k);
      if (seg.kind != SegmentKind::Arc) continue;
      if (speed_cap) lo = std::min(lo, std::sqrt(h * seg.radius_m));
      if (chord_tol > 0.0 && chord_tol < 2.0 * seg.radius_m) lo = std::min(lo, std::sqrt(2.0 * seg.radius_m * chord_tol));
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
  }

  // Components of {s in [sa, sb] : position(s) in [lo, hi]}, from the exact line/arc geometry,
  // with both ends of every component confirmed by evaluating the position itself.
  Intervals window(const Vector2d& lo, const Vector2d& hi, double sa, double sb) {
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
  bool window_front(const Vector2d& lo, const Vector2d& hi, double sa, double sb, double& front) {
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

  // The analytic front of the window, unconfirmed: off from window_front by rounding only (a few
  // ulps of s), which cannot change whether a trial deceleration gets past a failure at the
  // bisection's tolerance, and it costs no position evaluation. For trials whose samples are
  // never kept.
  bool window_front_analytic(const Vector2d& lo, const Vector2d& hi, double sa, double sb, double& front) {
    const Intervals merged = raw_window(lo, hi, sa, sb);
    if (merged.empty()) return false;
    front = merged.front().lo;
    return true;
  }

 private:
  // The analytic components of the window, merged across small gaps, ends not yet confirmed.
  Intervals raw_window(const Vector2d& lo, const Vector2d& hi, double sa, double sb) {
    count();
    Intervals raw;
    const std::size_t k0 = segment_at(sa), k1 = segment_at(sb);
    for (std::size_t k = k0; k <= k1; ++k) {
      const Segment& seg = locus_.segment(k);
      const double s0 = starts_[k];
      const double ua = std::max(0.0, sa - s0), ub = std::min(seg.length_m, sb - s0);
      if (ua > ub) continue;
      const auto both = intersect(axis_set(seg, 0, lo.x(), hi.x(), ua, ub), axis_set(seg, 1, lo.y(), hi.y(), ua, ub));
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
  bool polish(const Interval& iv, const Vector2d& lo, const Vector2d& hi, Interval& out) const {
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
  bool inside_point(const Interval& iv, const Vector2d& lo, const Vector2d& hi, double& inside, bool& lo_ok) const {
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
  double edge(double good, double bad, const Vector2d& lo, const Vector2d& hi) const {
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

  const Locus& locus_;
  MintimeStats& stats_;
  std::size_t budget_;
  std::chrono::steady_clock::time_point deadline_;
  std::vector<double> starts_;    // segment_start(k) for k = 0..segment_count()
  mutable std::size_t hint_ = 0;  // segment of the last position evaluated
};

std::string metres(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// ---------------------------------------------------------------------------------------------
// Improved variant. Both robots move +-d/2 along every chord (one robot: d), so the pair is one
// robot whose relative second difference may reach h = c amax T^2 per axis (c = 2 with two robots).
class ImprovedPiece {
 public:
  ImprovedPiece(Path& path, MintimeStats& stats, double h, double p0, double p1, double& furthest,
                const TimeOptimalProfile* guide, double T, bool speed_cap, double chord_tol)
      : path_(path), stats_(stats), h_(h), p0_(p0), p1_(p1), q_end_(path.at(p1)), furthest_(furthest),
        guide_(guide), T_(T), speed_cap_(speed_cap), chord_tol_(chord_tol) {
    s_.push_back(p0);
    q_.push_back(path.at(p0));
  }

  std::vector<double> plan() {
    while (s_.back() < p1_) {
      const std::size_t i = s_.size() - 1;
      const Vector2d qp = i == 0 ? q_[0] : q_[i - 1];
      bool clipped = false;
      const auto w = window(qp, q_[i], s_[i], clipped);
      if (!w.empty() && w.back().hi >= p1_ && inf_norm(q_end_ - q_[i]) <= h_) {
        push(p1_);  // lands at rest: the hold sample after it is within h
        break;
      }
      if (!w.empty() && w.back().hi < p1_) {
        push(capped(w, s_[i]));  // progressive: maximum acceleration
        continue;
      }
      fold_back(i, clipped);
    }
    return s_;
  }

 private:
  enum class Outcome { Fail, Stall, Pass, Land };

  // Feasible next arc lengths from state (q_prev, q_cur at s_cur): position in the box of
  // half-width h about the linear extrapolation (the sampled (4.13)).
  Intervals window(const Vector2d& qp, const Vector2d& qc, double sc, bool& clipped) {
    const Vector2d c = qc + (qc - qp);
    const double sb = std::min(p1_, sc + reach(qp, qc));
    clipped = sb >= p1_;
    Intervals w = path_.window(c - Vector2d::Constant(h_), c + Vector2d::Constant(h_), sc, sb);
    if (steps_capped() && !w.empty()) {
      const double n = speed_capped(sc, qc, w.back().hi);
      while (!w.empty() && w.back().lo > n) --w.n;
      if (!w.empty()) w.v[w.n - 1].hi = std::min(w.back().hi, n);
    }
    return w;
  }

  bool steps_capped() const { return speed_cap_ || chord_tol_ > 0.0; }

  // The furthest end of a step from sc (position qc) within sb that keeps the curvature speed
  // limit and the chord tolerance over the arc lengths the step covers: the range shrinks to the
  // cap over it until that cap allows the whole range (each round only shrinks it; one or two
  // rounds in practice). A step that would end just short of an arc is held to that arc's limit
  // too: at most one step at the arc's speed where a slightly faster one would do.
  double speed_capped(double sc, const Vector2d& qc, double sb) const {
    for (int it = 0; it < 8 && sb - sc > path_.step_floor(sc, sb, h_, speed_cap_, chord_tol_); ++it) {
      const double cap = path_.step_cap(sc, qc, sb, path_.at(sb), h_, speed_cap_, chord_tol_);
      if (sc + cap >= sb) break;
      sb = sc + cap;
    }
    return sb;
  }

  // Arc length searched ahead of the current sample: beyond it no point can be in the box.
  double reach(const Vector2d& qp, const Vector2d& qc) const { return 1.25 * ((qc - qp).norm() + 2.0 * h_) + 1e-12; }

  // window(qp, qc, sc, ...).front().lo when the end is out of reach; false if the window is empty.
  // Analytic (unconfirmed) when the samples are only a trial and are not kept.
  bool window_front(const Vector2d& qp, const Vector2d& qc, double sc, bool kept, double& front) {
    const Vector2d c = qc + (qc - qp);
    const Vector2d lo = c - Vector2d::Constant(h_), hi = c + Vector2d::Constant(h_);
    const double sb = sc + reach(qp, qc);
    return kept ? path_.window_front(lo, hi, sc, sb, front) : path_.window_front_analytic(lo, hi, sc, sb, front);
  }

  // The continuous braking curve, when given, caps progressive steps 2% above it (the sampled
  // problem is slightly laxer than the continuous one at line-arc joints), so that
  // fold-backs start close to where the sampled braking begins and step back only a little.
  double capped(const Intervals& w, double s) const {
    const double hi = w.back().hi;
    if (!guide_) return hi;
    const double v = guide_speed(0.5 * (s + hi)) * 1.02 + 1e-12;
    return std::clamp(s + v * T_, w.back().lo, hi);
  }

  double next_dip(double s) const {
    const Eigen::VectorXd& g = guide_->s_m;
    const Eigen::VectorXd& v = guide_->speed_m_s;
    const double* b = g.data();
    Eigen::Index k = static_cast<Eigen::Index>(std::upper_bound(b, b + g.size(), s) - b);
    while (k + 1 < g.size() && g[k] < p1_ && v[k + 1] <= v[k]) ++k;
    return std::clamp(k < g.size() ? g[k] : p1_, s, p1_);
  }

  // Arc length where the guide's braking towards s begins: its last speed maximum before s
  // (plateaus of equal speed, as on an arc at its curvature limit, belong to the braking run).
  double braking_start(double s) const {
    const Eigen::VectorXd& g = guide_->s_m;
    const Eigen::VectorXd& v = guide_->speed_m_s;
    const double* b = g.data();
    Eigen::Index k = static_cast<Eigen::Index>(std::upper_bound(b, b + g.size(), s) - b) - 1;
    k = std::clamp<Eigen::Index>(k, 0, g.size() - 1);
    while (k > 0 && v[k - 1] >= v[k]) --k;
    return g[k];
  }

  // Index of the last planned sample at or before arc length s (0 if none).
  std::size_t sample_before(double s) const {
    const auto it = std::upper_bound(s_.begin(), s_.end(), s);
    return it == s_.begin() ? 0 : static_cast<std::size_t>(it - s_.begin()) - 1;
  }

  double guide_speed(double s) const {
    const Eigen::VectorXd& g = guide_->s_m;
    const Eigen::Index n = g.size();
    const double* b = g.data();
    const double* it = std::upper_bound(b, b + n, s);
    Eigen::Index k = std::clamp<Eigen::Index>(static_cast<Eigen::Index>(it - b), 1, n - 1);
    const double t = (s - g[k - 1]) / std::max(g[k] - g[k - 1], 1e-300);
    const double x0 = guide_->speed_m_s[k - 1] * guide_->speed_m_s[k - 1];
    const double x1 = guide_->speed_m_s[k] * guide_->speed_m_s[k];
    return std::sqrt(std::max(0.0, x0 + std::clamp(t, 0.0, 1.0) * (x1 - x0)));
  }

  void push(double s) {
    s_.push_back(s);
    q_.push_back(path_.at(s));
    furthest_ = std::max(furthest_, s);
  }

  // Maximum deceleration from (sp, sc) until past s_fail (or landed at the end when stop).
  Outcome rollout(double sp, double sc, double s_fail, bool stop, std::vector<double>* rec) {
    Vector2d qp = path_.at(sp), qc = path_.at(sc), qn;
    double s = sc;
    while (true) {
      ++stats_.rollout_steps;
      double next;
      if (s + reach(qp, qc) < p1_) {
        // The end is out of reach, so only the nearest feasible point matters.
        if (!window_front(qp, qc, s, rec != nullptr || exact_trials_, next)) return Outcome::Fail;
        qn = path_.at(next);
        // Maximum deceleration's step is the shortest feasible one: over the cap, none is.
        if (steps_capped() && next - s > path_.step_floor(s, next, h_, speed_cap_, chord_tol_) &&
            next - s > path_.step_cap(s, qc, next, qn, h_, speed_cap_, chord_tol_))
          return Outcome::Fail;
      } else {
        bool clipped = false;
        const auto w = window(qp, qc, s, clipped);
        if (w.empty()) return Outcome::Fail;
        if (w.back().hi >= p1_ && inf_norm(q_end_ - qc) <= h_) {
          if (rec) rec->push_back(p1_);
          return Outcome::Land;
        }
        next = w.front().lo;
        qn = path_.at(next);
      }
      if (next <= s) return Outcome::Stall;  // can stop here: everything ahead is reachable
      if (next >= p1_) return Outcome::Fail;   // only the end is left, too fast to stop there
      if (rec) rec->push_back(next);
      if (!stop && next > s_fail) return Outcome::Pass;
      qp = qc;
      qc = qn;
      s = next;
    }
  }

  // Does maximum deceleration after choosing s_next at sample j get past the failure?
  bool succeeds(std::size_t j, double s_next, double s_fail, bool stop) {
    if (s_next <= s_[j]) return true;  // a hold at j: at rest, everything ahead is reachable
    return rollout(s_[j], s_next, s_fail, stop, nullptr) != Outcome::Fail;
  }

  Intervals window_at(std::size_t j) {
    bool clipped = false;
    return window(j == 0 ? q_[0] : q_[j - 1], q_[j], s_[j], clipped);
  }

  // Step back k samples (doubling, then bisection on k for the latest sample that works) and
  // bisect there for the largest increment whose maximum deceleration gets past the failure.
  void fold_back(std::size_t i, bool clipped) {
    ++stats_.fold_backs;
    // With the guide, the deceleration must get past the dip of the speed limit ahead (where the
    // continuous braking curve turns up again), not just past the failing sample: along a falling
    // limit every later sample would fail again and fold back to the same switch sample.
    const double s_fail = guide_ ? next_dip(s_[i]) : s_[i];
    const bool stop = clipped;  // the end is in reach: the goal is to land on it at rest
    auto works = [&](std::size_t k) {
      const std::size_t j = i - k;
      const auto w = window_at(j);
      if (w.empty()) return false;
      return succeeds(j, w.front().lo, s_fail, stop);
    };
    if (i == 0) throw NoSolution("no feasible first step from rest at s = " + metres(s_[0]) + " m");
    // The search starts from a guess and moves by doubling steps (down while it works, up while
    // it fails), then bisects on k. With the guide, the guess is where the continuous profile
    // switches to braking: the sampled switch lies within a sample of it nearly always, so two
    // trial decelerations settle k instead of a dozen. Without it, reuse what the previous
    // fold-back learned: a chain of failures along a falling speed limit switches near the same sample.
    // Trial decelerations use the path window's analytic fronts. Should the recorded deceleration
    // (polished fronts) then fail where its trial passed, a rounding-level disagreement at the
    // switch that would repeat the same fold-back forever, the search is redone with exact trials.
    for (int attempt = 0;; ++attempt) {
      exact_trials_ = attempt > 0;
      const std::size_t k0 = guide_ ? std::clamp<std::size_t>(i - sample_before(braking_start(s_[i])), 1, i)
                                    : (last_j_ < i) ? std::max<std::size_t>(1, i - last_j_) : 1;
      std::size_t good = 0, bad = 0;
      if (works(k0)) {
        good = k0;
        for (std::size_t d = 1; good > 1; d *= 2) {
          const std::size_t kk = good > d ? good - d : 1;
          if (!works(kk)) {
            bad = kk;
            break;
          }
          good = kk;
        }
      } else {
        bad = k0;
        for (std::size_t d = 1;; d *= 2) {
          const std::size_t kk = std::min(i, bad + d);
          if (works(kk)) {
            good = kk;
            break;
          }
          if (kk == i) throw NoSolution("no plan gets past s = " + metres(s_fail) + " m even from rest");
          bad = kk;
        }
      }
      while (good - bad > 1) {
        const std::size_t mid = bad + (good - bad) / 2;
        (works(mid) ? good : bad) = mid;
      }
      const std::size_t j = i - good;
      // A fold-back back to the switch sample of the one before means the last recorded
      // deceleration was cut short too early (below the guide where the guide is too optimistic,
      // as at a joint that a capped step straddles): this time it is recorded to the end.
      const bool cut_short_ok = j != last_j_;
      last_j_ = j;

      const auto w = window_at(j);
      double a = w.back().lo, b = w.back().hi;
      if (!succeeds(j, a, s_fail, stop)) b = a = w.front().lo;
      if (succeeds(j, b, s_fail, stop)) {
        a = b;
      } else {
        // The window near the curvature limit can be ~0.1 h wide: bisect inside it, never across.
        const double tol = 1e-4 * h_;  // switch point to 1e-4 amax T^2 (1e-3 already costs a sample at T <= 1 ms)
        for (int it = 0; it < 60 && b - a > tol; ++it) {
          const double m = 0.5 * (a + b);
          (succeeds(j, m, s_fail, stop) ? a : b) = m;
        }
      }
      std::vector<double> rec;
      if (a > s_[j] && rollout(s_[j], a, s_fail, stop, &rec) == Outcome::Fail && !exact_trials_) continue;
      exact_trials_ = false;
      stats_.max_step_back = std::max(stats_.max_step_back, good);
      stats_.total_step_back += good;
      s_.resize(j + 1);
      q_.resize(j + 1);
      push(a);
      for (double s : rec) {
        // Maximum deceleration is only needed up to where the plan is tight; once it falls well
        // below the guide's profile it would only lose time (a tight speed cap at an arc's start
        // leaves the rest of the arc to slow down for nothing): progressive mode takes over there.
        const double prev = s_.back();
        if (guide_ && cut_short_ok && !stop && s_.size() >= 2 && s - prev < 0.98 * guide_speed(0.5 * (s + prev)) * T_)
          break;
        push(s);
      }
      return;
    }
  }

  Path& path_;
  MintimeStats& stats_;
  double h_, p0_, p1_;
  Vector2d q_end_;
  double& furthest_;
  std::vector<double> s_;
  std::vector<Vector2d> q_;
  std::size_t last_j_ = std::numeric_limits<std::size_t>::max();  // sample the last fold-back switched at
  bool exact_trials_ = false;  // trial decelerations polish their fronts (after a disagreement)
  const TimeOptimalProfile* guide_;
  double T_;
  bool speed_cap_;
  double chord_tol_;  // 0: chords unbounded
};

// ---------------------------------------------------------------------------------------------
// Thesis variant, steps a-w of 4.3.2.
struct Sample {
  double s;
  Vector2d q;   // relative position on the locus
  Vector2d pa;  // robot A displacement from its start
  Vector2d pb;  // robot B displacement from its start
};

class ThesisPiece {
 public:
  ThesisPiece(Path& path, MintimeStats& stats, const MintimeInput& in, double h, double p0, double p1,
              const Vector2d& pa0, const Vector2d& pb0, double& furthest)
      : path_(path), stats_(stats), in_(in), h_(h), p0_(p0), p1_(p1), furthest_(furthest) {
    hist_.push_back({p0, path.at(p0), pa0, pb0});
  }

  std::vector<Sample> plan() {
    double ptr_a = -kInf, ptr_b = -kInf;  // (o) one fold-back pointer per robot
    std::size_t degree = 0, i_ref = 0;     // degree of fold-back; sample where the pointer was set
    double last_release = -kInf;           // where a stall near the end last restarted progressive mode
    const bool two = in_.robots == 2;
    while (hist_.back().s < p1_) {
      const std::size_t i = hist_.size() - 1;
      const Sample& e = hist_[i];
      const bool fold_a = e.s <= ptr_a, fold_b = two && e.s <= ptr_b;
      const bool fold = fold_a || fold_b;
      int fail_robot = 0;  // 1: A, 2: B
      bool stop_failure = false;
      Range r = feasible(i, fold_a, false);
      bool a_short = fold_a;
      if (r.found) {
        // (t)-(u): at the end the last step must be slow enough to stop (stoppage velocity amax T).
        if (r.max >= p1_) {
          Step land;
          if (trial(i, p1_, a_short, true, land) == 0) {
            push(i, p1_, land);
            break;
          }
        }
        // (l) and (q): furthest increment in progressive mode, shortest when B folds back.
        bool take_min = two ? fold_b : fold_a;
        bool creep = false;
        if (fold && r.min <= e.s) {
          if (std::max(ptr_a, ptr_b) < p1_ || e.s > last_release + h_) {
            // Fold-back has slowed the pair to where it can stop within one step; from rest every
            // point ahead is reachable, so the no-solution is resolved: (s) back to progressive.
            // Near the end this starts a fresh approach; it is allowed once per place, so that
            // the same approach cannot repeat (then the pair advances at the stoppage velocity).
            if (std::max(ptr_a, ptr_b) >= p1_) last_release = e.s;
            ptr_a = ptr_b = -kInf;
            a_short = take_min = false;
            r = feasible(i, false, false);
          } else {
            // (w) near the end, maximum deceleration would stop short: advance no faster than
            // the stoppage velocity amax T until the end is reached.
            const Range c = feasible(i, a_short, true);
            if (c.found && c.max > e.s) {
              r = c;
              take_min = false;
              creep = true;
            }
          }
        }
        const double s_next = take_min ? r.min : r.max;
        Step st;
        if (s_next >= p1_) {
          stop_failure = true;  // (u) reaching the end too fast to stop
        } else if (trial(i, s_next, a_short, creep, st) == 0) {
          push(i, s_next, st);
          continue;
        } else {
          fail_robot = 2;
        }
      } else {
        fail_robot = r.any_a_ok ? 2 : 1;
      }
      // (o)-(p) and (v): no solution; set the pointer, step back by the degree of fold-back.
      // (u) "near vicinity of the final position":
      // within three steps (and 4 h) of the end every no-solution is a stoppage failure.
      {
        const Sample& pe = hist_[i == 0 ? 0 : i - 1];
        const double n = (e.q - pe.q).norm(), box = two ? 2.0 * h_ : h_;
        if (p1_ - e.s <= 3.0 * n + 4.0 * box) stop_failure = true;
      }
      // (v) a stoppage failure keeps its robot folding back until the end; others until past s_i.
      const double ptr_value = stop_failure ? p1_ : e.s;
      if (stop_failure) {
        const Vector2d va = e.pa - hist_[i == 0 ? 0 : i - 1].pa, vb = e.pb - hist_[i == 0 ? 0 : i - 1].pb;
        fail_robot = (two && inf_norm(vb) > inf_norm(va)) ? 2 : 1;  // the robot with the larger velocity
      }
      if (!two) fail_robot = 1;
      double& ptr = fail_robot == 1 ? ptr_a : ptr_b;
      ++stats_.fold_backs;
      if (ptr < ptr_value) {
        ptr = ptr_value;
        degree = 1;
        i_ref = i;
      } else {
        ++degree;  // (r) fold-back did not get past the pointer: step back further
      }
      if (degree > i_ref)
        throw NoSolution("fold-back stepped back to the start of the piece at s = " + metres(p0_) +
                         " m without getting past s = " + metres(ptr_value) + " m");
      const std::size_t j = i_ref - degree;
      stats_.max_step_back = std::max(stats_.max_step_back, i - j);
      stats_.total_step_back += i - j;
      hist_.resize(j + 1);
    }
    return hist_;
  }

 private:
  struct Step {
    Vector2d da, db;
  };
  struct Range {
    bool found = false;
    double min = 0, max = 0;
    bool any_a_ok = false;
  };

  void push(std::size_t i, double s, const Step& st) {
    hist_.push_back({s, path_.at(s), hist_[i].pa + st.da, hist_[i].pb + st.db});
    furthest_ = std::max(furthest_, s);
  }

  // (c)-(j) for one trial arc length: 0 ok, 1 robot A has no feasible point, 2 robot B violates.
  int trial(std::size_t i, double s_next, bool a_shortest, bool stoppage, Step& out) {
    const Sample& e = hist_[i];
    const Sample& p = hist_[i == 0 ? 0 : i - 1];
    const Vector2d va = e.pa - p.pa, vb = e.pb - p.pb;
    const Vector2d d = path_.at(s_next) - e.q;  // (4.8) direction vector
    const double n = d.norm();
    if (in_.robots == 1) {
      // Same box form as the path window, so that a window end always passes its own trial.
      out = {d, Vector2d::Zero()};
      const Vector2d c = e.q + va, hv = Vector2d::Constant(h_);
      const bool ok = path_.in_box(s_next, c - hv, c + hv) && (!stoppage || path_.in_box(s_next, e.q - hv, e.q + hv));
      return ok ? 0 : 1;
    }
    if (n == 0.0) {
      out = {Vector2d::Zero(), Vector2d::Zero()};
      if (inf_norm(va) > h_) return 1;
      return inf_norm(vb) <= h_ ? 0 : 2;
    }
    const Vector2d u = d / n;
    // (e) robot A's feasible displacements alpha u along the chord, within (4.15); the test is
    // whether the per-axis ranges overlap (4.21-4.24 corrected).
    double lo = in_.contribution_min * n, hi = in_.contribution_max * n;
    for (int j = 0; j < 2; ++j) {
      if (std::abs(u[j]) < 1e-15) {
        if (std::abs(va[j]) > h_) return 1;
        continue;
      }
      double b1 = (va[j] - h_) / u[j], b2 = (va[j] + h_) / u[j];
      if (b1 > b2) std::swap(b1, b2);
      lo = std::max(lo, b1);
      hi = std::min(hi, b2);
      if (stoppage) hi = std::min(hi, h_ / std::abs(u[j]));
    }
    if (lo > hi) return 1;
    // (f) furthest point, or (q) shortest when robot A folds back.
    const double alpha = a_shortest ? lo : hi;
    out.da = alpha * u;
    out.db = out.da - d;  // (h) the complement, so that dA - dB = d (4.11)
    if (inf_norm(out.da - va) > h_) return 1;
    // (i)-(j) robot B's acceleration and stoppage.
    if (inf_norm(out.db - vb) > h_) return 2;
    if (stoppage && (inf_norm(out.db) > h_ || inf_norm(out.da) > h_)) return 2;
    return 0;
  }

  // (k) the range of increments that pass (c)-(j).
  Range feasible(std::size_t i, bool a_shortest, bool stoppage) {
    const Sample& e = hist_[i];
    const Sample& p = hist_[i == 0 ? 0 : i - 1];
    const Vector2d va = e.pa - p.pa, vb = e.pb - p.pb;
    const Vector2d vrel = va - vb;
    const double box = in_.robots == 2 ? 2.0 * h_ : h_;
    const Vector2d c = e.q + vrel;
    Vector2d lo = c - Vector2d::Constant(box), hi = c + Vector2d::Constant(box);
    if (stoppage) {
      lo = lo.cwiseMax(e.q - Vector2d::Constant(box));
      hi = hi.cwiseMin(e.q + Vector2d::Constant(box));
    }
    Range r;
    if ((lo.array() > hi.array()).any()) return r;
    const double reach = 1.25 * (vrel.norm() + 2.0 * box) + 1e-12;
    const auto w = path_.window(lo, hi, e.s, std::min(p1_, e.s + reach));
    if (in_.robots == 1) {
      // One robot: the relative box is exactly robot A's constraint.
      if (w.empty()) return r;
      r.found = true;
      r.any_a_ok = true;
      r.min = w.front().lo;
      r.max = w.back().hi;
      return r;
    }
    // Two robots: the relative box is only necessary; scan it and refine the extreme passes.
    constexpr int kScan = 48;
    Step st;
    auto ok = [&](double s) {
      const int res = trial(i, s, a_shortest, stoppage, st);
      if (res != 1) r.any_a_ok = true;
      return res == 0;
    };
    for (const Interval& iv : w) {
      double prev_s = iv.lo;
      bool prev_ok = ok(iv.lo);
      if (prev_ok && (!r.found || iv.lo < r.min)) r.min = iv.lo;
      if (prev_ok) {
        r.max = std::max(r.found ? r.max : iv.lo, iv.lo);
        r.found = true;
      }
      for (int k = 1; k <= kScan; ++k) {
        const double s = k == kScan ? iv.hi : iv.lo + (iv.hi - iv.lo) * k / kScan;
        const bool now = ok(s);
        if (now && !prev_ok) {
          const double edge = refine(i, prev_s, s, a_shortest, stoppage);  // first passing point
          if (!r.found || edge < r.min) r.min = edge;
          r.max = std::max(r.found ? r.max : edge, edge);
          r.found = true;
        }
        if (!now && prev_ok) r.max = std::max(r.max, refine(i, s, prev_s, a_shortest, stoppage));
        if (now) {
          if (!r.found || s < r.min) r.min = s;
          r.max = std::max(r.found ? r.max : s, s);
          r.found = true;
        }
        prev_s = s;
        prev_ok = now;
      }
    }
    return r;
  }

  // Bisection between a failing and a passing trial arc length; returns the passing side.
  double refine(std::size_t i, double bad, double good, bool a_shortest, bool stoppage) {
    Step st;
    for (int it = 0; it < 40; ++it) {
      const double m = 0.5 * (bad + good);
      if (m == bad || m == good) break;
      (trial(i, m, a_shortest, stoppage, st) == 0 ? good : bad) = m;
    }
    return good;
  }

  Path& path_;
  MintimeStats& stats_;
  const MintimeInput& in_;
  double h_, p0_, p1_;
  double& furthest_;
  std::vector<Sample> hist_;
};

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
  if (in.chord_tolerance_m < 0.0) throw InvalidInput("chord_tolerance must be >= 0, got " + metres(in.chord_tolerance_m));
  if (in.step_budget == 0) throw InvalidInput("step_budget must be > 0");
  if (!(in.time_budget_s > 0.0) || !std::isfinite(in.time_budget_s))
    throw InvalidInput("time_budget must be finite and > 0, got " + metres(in.time_budget_s));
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
  const double max_samples = 4.0 * std::sqrt(2.0 * L / (in.amax_m_s2 * T * T)) + 100.0;
  if (max_samples > 2e7)
    throw InvalidInput("sample_time too small for this locus and amax: about " + metres(max_samples) +
                       " samples would be needed");

  // Unfilleted corners split the path into rest-to-rest pieces (zero speed at each corner).
  std::vector<double> cuts{0.0};
  for (double c : locus.corners())
    if (c > cuts.back() && c < L) cuts.push_back(c);
  cuts.push_back(L);
  out.stats.corner_stops = cuts.size() - 2;

  Path path(locus, out.stats, in.step_budget, in.time_budget_s);
  double furthest = 0.0;
  std::vector<double> s_all;
  std::vector<Vector2d> pa_all, pb_all;
  const Vector2d q0 = locus.start();
  // The braking-curve guide: the time-optimal profile for the relative motion's box, a backward
  // pass computed once, so that the step-back does not have to rediscover it sample by sample.
  TimeOptimalProfile guide;
  const bool use_guide = in.variant == MintimeVariant::Improved && in.braking_guide;
  // The chord tolerance is a speed limit on every arc, which the guide must know too.
  const double chord_tol = use_guide ? in.chord_tolerance_m : 0.0;
  if (use_guide) {
    const double box_acc = (in.robots == 2 ? 2.0 : 1.0) * in.amax_m_s2;
    std::vector<double> chord_speed;
    if (chord_tol > 0.0) {
      for (std::size_t k = 0; k < locus.segment_count(); ++k) {
        const Segment& seg = locus.segment(k);
        chord_speed.push_back(seg.kind == SegmentKind::Arc ? arc_step_for_chord(seg.radius_m, chord_tol) / T : kInf);
      }
    }
    guide = solve_time_optimal(locus, box_acc, L / 2000.0, chord_speed);
    // The guide must resolve the samples, not only the path: a plan of more samples than grid
    // points (the S chained 16 times: 4400 samples, 125 grid points per S, 1.7x the fold-backs)
    // gets one grid point per sample, up to L / 50000.
    const double samples = guide.duration_s / T;
    if (samples > 2000.0) guide = solve_time_optimal(locus, box_acc, L / std::min(samples, 50000.0), chord_speed);
  }
  try {
    Vector2d pa = Vector2d::Zero(), pb = Vector2d::Zero();
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      if (in.variant == MintimeVariant::Improved) {
        const double box = in.robots == 2 ? 2.0 * h : h;
        ImprovedPiece piece(path, out.stats, box, cuts[k], cuts[k + 1], furthest, use_guide ? &guide : nullptr, T,
                            use_guide && in.speed_cap, chord_tol);
        for (double s : piece.plan()) {
          // Split 50/50 along the chord: each robot's second difference is half the relative one.
          const Vector2d dq = path.at(s) - q0;
          s_all.push_back(s);
          pa_all.push_back(in.robots == 2 ? Vector2d(0.5 * dq) : dq);
          pb_all.push_back(in.robots == 2 ? Vector2d(-0.5 * dq) : Vector2d::Zero());
        }
      } else {
        ThesisPiece piece(path, out.stats, in, h, cuts[k], cuts[k + 1], pa, pb, furthest);
        for (const Sample& smp : piece.plan()) {
          s_all.push_back(smp.s);
          pa_all.push_back(smp.pa);
          pb_all.push_back(smp.pb);
        }
        pa = pa_all.back();
        pb = pb_all.back();
      }
    }
  } catch (const BudgetExhausted&) {
    throw NoSolution("step budget of " + std::to_string(in.step_budget) + " path evaluations exhausted after " +
                     std::to_string(out.stats.fold_backs) + " fold-backs; got to s = " + metres(furthest) +
                     " m of " + metres(L) + " m (" + metres(100.0 * furthest / L) + "%)");
  } catch (const TimeBudgetExhausted&) {
    throw NoSolution("time budget of " + metres(in.time_budget_s) + " s ran out after " +
                     std::to_string(out.stats.steps) + " path evaluations and " + std::to_string(out.stats.fold_backs) +
                     " fold-backs; got to s = " + metres(furthest) + " m of " + metres(L) + " m (" +
                     metres(100.0 * furthest / L) + "%)");
  }

  const auto n = static_cast<Eigen::Index>(s_all.size());
  out.path_length_m = L;
  out.duration_s = static_cast<double>(n - 1) * T;
  out.t_s.resize(n);
  out.s_m.resize(n);
  out.robot_a_m.resize(n, 2);
  out.robot_b_m.resize(n, 2);
  out.relative_m.resize(n, 2);
  out.contribution_a.resize(std::max<Eigen::Index>(n - 1, 0));
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.t_s[i] = static_cast<double>(i) * T;
    out.s_m[i] = s_all[k];
    out.robot_a_m.row(i) = (in.start_a_m + pa_all[k]).transpose();
    out.robot_b_m.row(i) = (in.start_b_m + pb_all[k]).transpose();
    out.relative_m.row(i) = (q0 + pa_all[k] - pb_all[k]).transpose();
    if (i > 0) {
      const double da = (pa_all[k] - pa_all[k - 1]).norm();
      const double d = ((pa_all[k] - pb_all[k]) - (pa_all[k - 1] - pb_all[k - 1])).norm();
      // A step within rounding of zero (a hold whose arc length moved by an ulp) has no share to
      // speak of: da / d would be the ratio of two rounding errors. Below 1e-9 of the positions'
      // size the share's rounding exceeds 1e-6, so such steps are held (NaN) like exact holds.
      const double scale = pa_all[k].norm() + pb_all[k].norm() + pa_all[k - 1].norm() + pb_all[k - 1].norm();
      out.contribution_a[i - 1] = d > 1e-9 * scale ? da / d : std::numeric_limits<double>::quiet_NaN();  // (4.15)
    }
  }
  return out;
}

}  // namespace servotraj
