#include "servotraj/mintime_improved.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "servotraj/errors.hpp"

namespace servotraj::detail {

namespace {

// Atomic: blocks planned ahead and the certificate's thread read it while a test may set it.
std::atomic<bool> reference_increment_search{false};  // see set_reference_increment_search
std::atomic<bool> reference_step_back_search{false};  // see set_reference_step_back_search

// The robots split every axis of the relative motion in fixed shares (1/2 each for equal robots;
// one robot: all of it), so the pair is one robot whose relative second difference may reach h
// per axis (2 amax T^2 for two equal robots) and whose first difference may reach v.
class ImprovedPiece {
 public:
  ImprovedPiece(LocusWindow& path, MintimeStats& stats, const StepLimits& lim, double p0, double p1, double& furthest,
                const TimeOptimalProfile* guide, double T, bool speed_cap, double chord_tol)
      : path_(path),
        stats_(stats),
        h_(lim.h),
        v_(lim.v),
        feed_(lim.feed_step),
        p0_(p0),
        p1_(p1),
        q_end_(path.at(p1)),
        furthest_(furthest),
        guide_(guide),
        T_(T),
        speed_cap_(speed_cap),
        chord_tol_(chord_tol) {
    s_.push_back(p0);
    q_.push_back(path.at(p0));
  }

  std::vector<double> plan() {
    while (s_.back() < p1_) {
      const std::size_t i = s_.size() - 1;
      if (cruise(i)) continue;
      const Vector2d qp = i == 0 ? q_[0] : q_[i - 1];
      bool clipped = false;
      const auto w = window(qp, q_[i], s_[i], clipped);
      if (!w.empty() && w.back().hi >= p1_ && within_h(q_end_ - q_[i])) {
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
    Vector2d lo, hi;
    box(qc, c, lo, hi);
    Intervals w = path_.window(lo, hi, sc, sb);
    if (steps_capped() && !w.empty()) {
      double n = speed_capped(sc, qc, w.back().hi);
      // The cap computed over the whole window can fall short of its nearest point, which the cap
      // over that shorter step allows (a tiny blend arc beyond the window's far end lowers the cap
      // of every range that reaches it). The rollout takes the nearest point whenever
      // step_allowed accepts it, so the window keeps that point then: else a sample a recorded
      // deceleration laid down has no next step, works(k) is not monotonic in k and the fold-back
      // search settles on a sample before it, again and again (grbl_HSM_test.nc with the merge).
      // Only that point (maximum deceleration's step): beyond it the whole-window cap stays, so
      // progressive steps that end just short of a tight arc are still held to the arc's limit.
      const double front = w.front().lo;
      if (n < front && step_allowed(sc, qc, front, path_.at(front))) n = front;
      while (!w.empty() && w.back().lo > n) --w.n;
      if (!w.empty()) w.v[w.n - 1].hi = std::min(w.back().hi, n);
    }
    return w;
  }

  bool steps_capped() const { return speed_cap_ || chord_tol_ > 0.0 || feed_ != nullptr; }

  // The one test of a step's length against the step caps (curvature speed limit, chord
  // tolerance, feed), shared by window() and the rollout so that both accept the same steps:
  // a step no longer than step_floor needs no step_cap.
  bool step_allowed(double sc, const Vector2d& qc, double next, const Vector2d& qn) const {
    if (!steps_capped()) return true;
    const double d = next - sc;
    return d <= path_.step_floor(sc, next, h_, speed_cap_, chord_tol_, feed_) ||
           d <= path_.step_cap(sc, qc, next, qn, h_, speed_cap_, chord_tol_, feed_);
  }

  // A step at the feed along a line, taken without the window where the window could only give
  // the same: the last step was the feed step F T of this line (to within the box's half-width),
  // so the linear extrapolation lies on the line and the next position at F T is within h of it;
  // the whole search range lies on this one line, so the feed is the only step cap; the guide
  // allows F (so capped() would clamp to it); the end is out of reach. A long program at F is
  // nearly all such steps (a 40 000-line pocket: 2.6 M of them), which need no rollout either.
  // Where the range covers a joint or an arc (a blended corner), cruise_across() asks the same
  // of the step F T directly.
  bool cruise(std::size_t i) {
    if (!feed_ || !guide_ || i == 0) return false;
    const double sc = s_[i], d = sc - s_[i - 1];
    const std::size_t k = path_.segment_at(s_[i - 1]);
    const Segment& seg = path_.segment(k);
    if (seg.kind != SegmentKind::Line) return cruise_across(i);
    const double f = (*feed_)[k];
    if (!(std::abs(d - f) <= 0.25 * h_.minCoeff())) return false;
    const double reach_end = sc + 1.25 * (d + 2.0 * h_.maxCoeff()) + 1e-12;
    if (!(reach_end < path_.segment_start(k + 1)) || !(reach_end < p1_)) return cruise_across(i);
    const Vector2d dir = (seg.end - seg.start).cwiseAbs() / seg.length_m;
    if (v_limited_ && !((f * dir).array() <= v_.array()).all()) return false;
    if (!(guide_speed(sc + 0.5 * f) * 1.02 * T_ + 1e-12 >= f)) return false;
    path_.count();
    push(sc + f);
    return true;
  }

  // The step n = sc + F T (F the feed where it starts) where window() and capped() could only give
  // n, whatever the segments in the search range [sc, sb]: the end is out of reach (sb < p1, so
  // no landing and a progressive step); step_floor over [sc, sb] is F T, so every feed there is at
  // least F T and every arc's curvature and chord cap too, hence speed_capped() trims any far end
  // of the window to exactly n (step_cap over a shorter range is the least of the same terms);
  // the position at n lies in the box well inside (a quarter of h from its faces), so n is inside
  // a component of the window and the trimmed window ends at n; capped() then clamps to n where
  // the guide allows it, with the very expression it evaluates.
  bool cruise_across(std::size_t i) {
    const Vector2d& qp = q_[i - 1];
    const Vector2d& qc = q_[i];
    const double sc = s_[i];
    const double sb = sc + reach(qp, qc);
    if (!(sb < p1_)) return false;
    const double f = (*feed_)[path_.segment_at(sc)];
    if (!(path_.step_floor(sc, sb, h_, speed_cap_, chord_tol_, feed_) == f)) return false;
    const double n = sc + f;
    if (!(n > sc)) return false;
    const Vector2d qn = path_.at(n);
    Vector2d lo, hi;
    box(qc, qc + (qc - qp), lo, hi);
    const Vector2d margin = 0.25 * h_;
    if (!((qn - lo).array() >= margin.array()).all() || !((hi - qn).array() >= margin.array()).all()) return false;
    const double v = guide_speed(0.5 * (sc + n)) * 1.02 + 1e-12;
    if (!(sc + v * T_ >= n)) return false;
    path_.count();
    s_.push_back(n);
    q_.push_back(qn);
    furthest_ = std::max(furthest_, n);
    return true;
  }

  // The box of next positions: within h of the linear extrapolation c (the sampled (4.13)) and
  // within v of the current position qc (the sampled speed limit per axis).
  void box(const Vector2d& qc, const Vector2d& c, Vector2d& lo, Vector2d& hi) const {
    lo = c - h_;
    hi = c + h_;
    if (v_limited_) {
      lo = lo.cwiseMax(qc - v_);
      hi = hi.cwiseMin(qc + v_);
    }
  }

  // Every axis of d within h (landing: the hold after the last step).
  bool within_h(const Vector2d& d) const { return (d.cwiseAbs().array() <= h_.array()).all(); }

  // The furthest end of a step from sc (position qc) within sb that keeps the curvature speed
  // limit and the chord tolerance over the arc lengths the step covers. Where the whole range
  // breaks its cap, the first segment that breaks it by being reached is found from sc: a step
  // ending just before that segment fits (no step short of a tight arc sees its limit), and within
  // it the range shrinks to the cap over it until that cap allows the whole range (one or two
  // rounds in practice). Holding every step that had a tight arc within reach to the arc's limit
  // made a crawl: 12 steps of sqrt(h r) = 9.8 um about each 1 um reversal arc of a zigzag
  // (27% above its certificate).
  double speed_capped(double sc, const Vector2d& qc, double sb) const {
    const auto fits = [&](double e) {
      return !(e - sc > path_.step_floor(sc, e, h_, speed_cap_, chord_tol_, feed_)) ||
             sc + path_.step_cap(sc, qc, e, path_.at(e), h_, speed_cap_, chord_tol_, feed_) >= e;
    };
    if (fits(sb)) return sb;
    // The first segment whose cap the step breaks by reaching it: steps ending before it fit.
    const std::size_t k0 = path_.segment_at(sc), k1 = path_.segment_at(sb);
    double lo = sc;  // the furthest end known to fit
    for (std::size_t j = k0; j < k1; ++j) {
      const double e = std::nextafter(path_.segment_start(j + 1), -kInf);  // just before segment j + 1
      if (!(e > sc)) continue;
      if (!fits(e)) {
        sb = e;
        break;
      }
      lo = e;
    }
    for (int it = 0; it < 8 && sb > lo; ++it) {
      const double cap = path_.step_cap(sc, qc, sb, path_.at(sb), h_, speed_cap_, chord_tol_, feed_);
      if (sc + cap >= sb) break;
      sb = sc + cap;
    }
    return std::max(lo, sb);
  }

  // Arc length searched ahead of the current sample: beyond it no point can be in the box.
  double reach(const Vector2d& qp, const Vector2d& qc) const {
    return 1.25 * ((qc - qp).norm() + 2.0 * h_.maxCoeff()) + 1e-12;
  }

  // window(qp, qc, sc, ...).front().lo when the end is out of reach; false if the window is empty.
  // Analytic (unconfirmed) when the samples are only a trial and are not kept.
  // sb = sc + reach(qp, qc), which the caller has at hand.
  bool window_front(const Vector2d& qp, const Vector2d& qc, double sc, double sb, bool kept, double& front) {
    const Vector2d c = qc + (qc - qp);
    Vector2d lo, hi;
    box(qc, c, lo, hi);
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
    const double t = std::clamp((s - g[k - 1]) / std::max(g[k] - g[k - 1], 1e-300), 0.0, 1.0);
    const double x0 = guide_->speed_m_s[k - 1] * guide_->speed_m_s[k - 1];
    const double x1 = guide_->speed_m_s[k] * guide_->speed_m_s[k];
    // v^2 linear between a node at rest and the next at F is an acceleration of F^2 / (2 ds): a slow
    // line from rest crawls (LinuxCNC's tangent_check, 16 ms). Between its nodes the profile may
    // rise at the box's |amax| = |h| / T^2 from either node, up to the larger: the larger of the two
    // reads is a guide that can only be higher between nodes (the steps still check every limit).
    const double ds = t * (g[k] - g[k - 1]), two_a = 2.0 * h_.norm() / (T_ * T_);
    const double x_rise = std::min({x0 + two_a * ds, x1 + two_a * (g[k] - g[k - 1] - ds), std::max(x0, x1)});
    return std::sqrt(std::max({0.0, x0 + t * (x1 - x0), x_rise}));
  }

  void push(double s) {
    s_.push_back(s);
    q_.push_back(path_.at(s));
    furthest_ = std::max(furthest_, s);
  }

  // Maximum deceleration from the sample at qp (a planned one, whose position is at hand) and the
  // step to sc, until past s_fail (or landed at the end when stop).
  Outcome rollout(const Vector2d& q_prev, double sc, double s_fail, bool stop, std::vector<double>* rec) {
    Vector2d qp = q_prev, qc = path_.at(sc), qn;
    double s = sc;
    while (true) {
      ++stats_.rollout_steps;
      double next;
      const double sb = s + reach(qp, qc);
      if (sb < p1_) {
        // The end is out of reach, so only the nearest feasible point matters.
        const bool kept = rec != nullptr || exact_trials_;
        if (!window_front(qp, qc, s, sb, kept, next)) return Outcome::Fail;
        qn = kept ? path_.at(next) : path_.trial_at(next);  // a trial's positions: within a few ulps
        // Maximum deceleration's step is the shortest feasible one: over the cap, none is.
        if (!step_allowed(s, qc, next, qn)) return Outcome::Fail;
      } else {
        bool clipped = false;
        const auto w = window(qp, qc, s, clipped);
        if (w.empty()) return Outcome::Fail;
        if (w.back().hi >= p1_ && within_h(q_end_ - qc)) {
          if (rec) rec->push_back(p1_);
          return Outcome::Land;
        }
        next = w.front().lo;
        qn = path_.at(next);
      }
      if (next <= s) {
        // Can stop here: everything ahead is reachable. A fold-back to the same switch as the
        // one before, approaching the end, records the hold too: without it the plan resumes at
        // speed, finds the end in reach but too close to land on, and folds back to this same
        // deceleration forever (a 30 um piece between two corners).
        if (rec && stop && record_hold_) rec->push_back(s);
        return Outcome::Stall;
      }
      if (next >= p1_) return Outcome::Fail;  // only the end is left, too fast to stop there
      if (rec) rec->push_back(next);
      if (!stop && next > s_fail) return Outcome::Pass;
      qp = qc;
      qc = qn;
      s = next;
    }
  }

  // Does maximum deceleration after choosing s_next at sample j get past the failure?
  // Trials are deterministic within one search (same failure, same trial mode), so a trial asked
  // for again is looked up: the increment search's first trial, the window's low end at the sample
  // the k search settled on, is that search's last success whenever the window is one interval.
  bool succeeds(std::size_t j, double s_next, double s_fail, bool stop) {
    if (s_next <= s_[j]) return true;  // a hold at j: at rest, everything ahead is reachable
    for (const Trial& t : trials_)
      if (t.j == j && t.s_next == s_next) return t.ok;
    const bool ok = rollout(q_[j], s_next, s_fail, stop, nullptr) != Outcome::Fail;
    ++stats_.trials;
    trials_.push_back({j, s_next, ok});
    return ok;
  }

  Intervals window_at(std::size_t j) {
    bool clipped = false;
    return window(j == 0 ? q_[0] : q_[j - 1], q_[j], s_[j], clipped);
  }

  // Does the nearest step from sample j (maximum deceleration from there) get past the failure?
  bool works_from(std::size_t j, double s_fail, bool stop) {
    const auto w = window_at(j);
    if (w.empty()) return false;
    return succeeds(j, w.front().lo, s_fail, stop);
  }

  // The largest increment at sample j whose maximum deceleration gets past s_fail, to within tol
  // of one that does not, in the window's last component. `deferred` (nullptr: none): whether
  // works_from(j + 1) is still to be decided; where the bisection's first three midpoints pass,
  // the switch may well be later, so it is decided then, and the search given up (false
  // returned, *deferred set) when it works.
  bool increment_search(std::size_t j, double s_fail, bool stop, bool* deferred, double& answer) {
    const auto w = window_at(j);
    double a = w.back().lo, b = w.back().hi;
    if (!succeeds(j, a, s_fail, stop)) b = a = w.front().lo;
    // The largest increment: b itself when it passes, else the bisection of [a, b]. Success is
    // monotone in the increment (the bisection assumes as much), so b passes only if every
    // midpoint does: b is tried only then, after the bisection, which then climbed to within tol
    // of it. The same answer as trying b first wherever success is monotone (where it is not,
    // the answer is still a passing increment), and one trial fewer on nearly every fold-back,
    // where b fails (the fastest first step: the deceleration has the most to lose).
    const double b0 = b;
    if (reference_increment_search && succeeds(j, b, s_fail, stop)) a = b;  // the plain order: b first
    if (b > a) {
      // The window near the curvature limit can be ~0.1 h wide: bisect inside it, never across.
      const double tol =
          1e-4 * h_.minCoeff();  // switch point to 1e-4 amax T^2 (1e-3 already costs a sample at T <= 1 ms)
      bool all_passed = true;
      for (int it = 0; it < 60 && b - a > tol; ++it) {
        const double m = 0.5 * (a + b);
        const bool ok = succeeds(j, m, s_fail, stop);
        (ok ? a : b) = m;
        all_passed = all_passed && ok;
        if (deferred && *deferred && it == 2 && all_passed && !decided_fail(j, s_[j + 1])) {
          if (works_from(j + 1, s_fail, stop)) return false;
          *deferred = false;
        }
      }
      // b0 at the next sample's arc length is that sample's nearest-step trial (see fold_back):
      // where that one failed, so does b0 (to the rounding of one analytic front: observed equal on
      // the 24 cases, 528 random cases and the realworld programs, not proven). The reference order
      // rolls it out.
      const bool b0_failed = !reference_step_back_search && j + 1 < s_.size() && b0 == s_[j + 1] && failed_from(j + 1);
      if (!reference_increment_search && all_passed && !b0_failed && succeeds(j, b0, s_fail, stop)) a = b0;
    }
    answer = a;
    return true;
  }

  // The trial from sample j in this search failed (works_from(j) is the only trial from j but j
  // itself: the step-back search's).
  bool failed_from(std::size_t j) const {
    for (const Trial& t : trials_)
      if (t.j == j && !t.ok) return true;
    return false;
  }

  // A trial from j whose first step ends at or before s failed: by monotone success in the
  // increment, so does the one ending at s.
  bool decided_fail(std::size_t j, double s) const {
    for (const Trial& t : trials_)
      if (t.j == j && !t.ok && t.s_next <= s) return true;
    return false;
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
    auto works = [&](std::size_t k) { return works_from(i - k, s_fail, stop); };
    if (i == 0) throw NoSolution("no feasible first step from rest at s = " + metres(s_[0]) + " m");
    // The search starts from a guess and moves by doubling steps (down while it works, up while
    // it fails), then bisects on k. With the guide, the guess is the sample after the one where
    // the continuous profile switches to braking: the sampled switch lies at one of the two nearly
    // always (the sampled problem is slightly laxer, so it switches no earlier), and from the later
    // one two trial decelerations settle k either way (from the earlier, four when the later is the
    // switch: on the thesis's loci 9% of all rollout steps, same samples). Without the guide, reuse what the previous
    // fold-back learned: a chain of failures along a falling speed limit switches near the same sample.
    // Trial decelerations use the path window's analytic fronts. Should the recorded deceleration
    // (polished fronts) then fail where its trial passed, a rounding-level disagreement at the
    // switch that would repeat the same fold-back forever, the search is redone with exact trials.
    for (int attempt = 0;; ++attempt) {
      exact_trials_ = attempt > 0;
      trials_.clear();
      const std::size_t back = guide_ ? i - sample_before(braking_start(s_[i])) : 0;
      const std::size_t k0 = guide_          ? std::clamp<std::size_t>(back > 1 ? back - 1 : 1, 1, i)
                             : (last_j_ < i) ? std::max<std::size_t>(1, i - last_j_)
                                             : 1;
      std::size_t good = 0, bad = 0;
      // Down from a k that works, doubling while it works, then the bisection on k.
      const auto down_from = [&](std::size_t k) {
        good = k;
        bad = 0;
        for (std::size_t d = 1; good > 1; d *= 2) {
          const std::size_t kk = good > d ? good - d : 1;
          if (!works(kk)) {
            bad = kk;
            break;
          }
          good = kk;
        }
      };
      const auto bisect_k = [&] {
        while (good - bad > 1) {
          const std::size_t mid = bad + (good - bad) / 2;
          (works(mid) ? good : bad) = mid;
        }
      };
      // Where the guess works, the sample after it is the switch's other candidate: its trial, the
      // window's front at j + 1, is the trial from j whose first step ends at s_[j + 1] (the same
      // states, to the rounding of one analytic front), so the increment search at j decides it
      // as soon as an increment at or below s_[j + 1] fails (success monotone in the increment,
      // as the search assumes). It is deferred until after that search and rolled out only if
      // the search did not decide it: one trial fewer on nearly every fold-back.
      bool deferred = false;
      if (works(k0)) {
        if (k0 > 1 && !reference_step_back_search) {
          good = k0;
          bad = k0 - 1;
          deferred = true;
        } else {
          down_from(k0);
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
      bisect_k();
      std::size_t j = 0;
      double a = 0.0;
      while (true) {
        j = i - good;
        if (increment_search(j, s_fail, stop, &deferred, a)) {
          if (!deferred) break;
          deferred = false;
          if (decided_fail(j, s_[j + 1]) || !works(good - 1)) break;
        }
        deferred = false;
        // The switch is later after all: the k search goes on down from good - 1.
        down_from(good - 1);
        bisect_k();
      }
      // A fold-back back to the switch sample of the one before means the last recorded
      // deceleration was cut short too early (below the guide where the guide is too optimistic,
      // as at a joint that a capped step straddles): this time it is recorded to the end.
      const bool cut_short_ok = j != last_j_;
      last_j_ = j;

      std::vector<double> rec;
      record_hold_ = !cut_short_ok;
      if (a > s_[j] && rollout(q_[j], a, s_fail, stop, &rec) == Outcome::Fail && !exact_trials_) continue;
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

  LocusWindow& path_;
  MintimeStats& stats_;
  Vector2d h_, v_;
  bool v_limited_ = std::isfinite(v_.x()) || std::isfinite(v_.y());
  const std::vector<double>* feed_;
  double p0_, p1_;
  Vector2d q_end_;
  double& furthest_;
  std::vector<double> s_;
  std::vector<Vector2d> q_;
  std::size_t last_j_ = std::numeric_limits<std::size_t>::max();  // sample the last fold-back switched at
  bool exact_trials_ = false;  // trial decelerations polish their fronts (after a disagreement)
  struct Trial {
    std::size_t j;  // sample the trial starts from
    double s_next;  // its first step's end (m)
    bool ok;        // its maximum deceleration got past the failure
  };
  std::vector<Trial> trials_;  // the trials of the current fold-back search
  bool record_hold_ = false;   // a recorded deceleration that stalls approaching the end keeps its hold
  const TimeOptimalProfile* guide_;
  double T_;
  bool speed_cap_;
  double chord_tol_;  // 0: chords unbounded
};

}  // namespace

void set_reference_increment_search(bool on) { reference_increment_search = on; }
void set_reference_step_back_search(bool on) { reference_step_back_search = on; }

std::vector<double> plan_improved_piece(LocusWindow& path, MintimeStats& stats, const StepLimits& lim, double p0,
                                        double p1, double& furthest, const TimeOptimalProfile* guide, double T,
                                        bool speed_cap, double chord_tol) {
  ImprovedPiece piece(path, stats, lim, p0, p1, furthest, guide, T, speed_cap, chord_tol);
  return piece.plan();
}

}  // namespace servotraj::detail
