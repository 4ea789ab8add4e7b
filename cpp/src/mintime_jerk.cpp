#include "servotraj/mintime_jerk.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>

#include "servotraj/errors.hpp"
#include "servotraj/time_optimal.hpp"

// Greedy in time, in the spirit of the thesis's progressive mode (4.3.2): each period takes the
// largest path jerk from which the braking law below still reaches rest by the next stop. The
// braking law is Markov in the state (s, s', s''), so the first period of a successful rollout is
// itself admissible: the plan never has to step back. The law's release instant is solved inside
// a period, which makes the rollout's stopping point continuous in the state, so the bisection on
// the path jerk lands the plan on the stop point exactly.

namespace servotraj {

namespace {

using Eigen::Vector2d;
constexpr double kInf = std::numeric_limits<double>::infinity();
// The certificate's acceleration-only solves: relative tolerance of their grid refinement.
constexpr double kLimitRelTol = 1e-4;
constexpr double kPi = 3.14159265358979323846;

struct State {
  double s = 0.0;  // arc length (m)
  double v = 0.0;  // path speed s' (m/s)
  double a = 0.0;  // path acceleration s'' (m/s^2)
};

// Constant path jerk z over time dt: s(t) is a cubic.
State advance(const State& x, double z, double dt) {
  return {x.s + dt * (x.v + dt * (0.5 * x.a + dt * z / 6.0)), x.v + dt * (x.a + 0.5 * dt * z), x.a + dt * z};
}

struct Geometry {
  Vector2d t, n;                                         // unit tangent, left normal
  double k = 0.0;                                        // curvature (1/m)
  double dk = 0.0;                                       // curvature rate dkappa/ds (1/m^2): clothoids
  double cap = std::numeric_limits<double>::infinity();  // the segment's path speed cap (m/s)
};

class JerkPiece {
 public:
  JerkPiece(const Locus& locus, const JerkAxisLimits& lim, const std::vector<double>* caps, double T, double p0,
            double p1, double release, JerkPlanStats& stats, std::chrono::steady_clock::time_point deadline,
            double budget_s)
      : release_(release),
        locus_(locus),
        caps_(caps),
        V_(lim.vmax_m_s),
        A_(lim.amax_m_s2),
        J_(lim.jerk_m_s3),
        T_(T),
        p0_(p0),
        p1_(p1),
        stats_(stats),
        deadline_(deadline),
        budget_s_(budget_s) {
    // Landing: a stop within this of p1 is snapped onto it (far below j T^3, the room of one period).
    land_tol_ = 1e-4 * J_.minCoeff() * T * T * T;
  }

  std::vector<double> plan() {
    std::vector<double> out{p0_};
    State x{p0_, 0.0, 0.0};
    std::vector<State> rec, run;
    double stop = p0_;  // where the braking law from x comes to rest (the step's own rollout)
    for (std::size_t guard = 0;; ++guard) {
      if (guard > 50000000) throw NoSolution("jerk planner: no progress at s = " + std::to_string(x.s) + " m");
      if (p1_ - x.s <= land_tol_ && x.v == 0.0) break;
      rec.clear();
      Roll here{true, stop};
      // The recorded rollout only where it is followed: landing, or no step beats the law.
      if (p1_ - stop <= land_tol_) here = rollout(x, &rec);
      if (here.ok && p1_ - here.stop <= land_tol_ && (x.v > 0.0 || here.stop > x.s)) {
        for (const State& r : rec) out.push_back(std::min(r.s, p1_));
        out.back() = p1_;
        return out;
      }
      if (pushes_ >= 2) {
        // Pushing freely (accelerating, far from any brake point): take a run of pushes as long as
        // the pushes so far and check only its last state's rollout. A plan is admissible wherever
        // each period is and its last state can still brake, so the run's inner states need none.
        const std::size_t n = push_run(x, std::min<std::size_t>(pushes_, kMaxRun), run, stop);
        for (std::size_t i = 0; i < n; ++i) out.push_back(run[i].s);
        if (n > 0) x = run[n - 1];
        if (n == std::min<std::size_t>(pushes_, kMaxRun)) {
          pushes_ += n;
          continue;
        }
        pushes_ = 0;  // the push from x fails: best_step bisects
        push_fails_ = true;
        continue;
      }
      State next;
      if (!best_step(x, next, stop)) {
        warm_ = false;
        pushes_ = 0;
        // Nothing beats the braking law: follow its first period (admissible by construction,
        // unless the bounds moved under the law's release: then any jerk whose rollout succeeds).
        rec.clear();
        here = rollout(x, &rec);
        if (here.ok && !rec.empty()) {
          stop = here.stop;
          next = rec.front();
          if (rec.size() == 1) next = {rec.front().s, 0.0, 0.0};  // that period ends at rest
        } else if (!rescue(x, next, stop)) {
          throw NoSolution("jerk planner: no admissible step at s = " + std::to_string(x.s) + " m");
        }
      }
      out.push_back(next.s);
      x = next;
    }
    out.back() = p1_;
    return out;
  }

 private:
  struct Roll {
    bool ok = false;
    double stop = 0.0;  // where the motion comes to rest (m)
  };

  // The rollouts ask for the same few arc lengths again and again (a period's end is the next
  // period's start, the braking jerk's corrections settle): a small cache saves their sin/cos.
  Geometry geo(double s) const {
    for (const CachedGeometry& c : cache_)
      if (c.s == s) return c.g;
    CachedGeometry& c = cache_[cache_next_++ % cache_.size()];
    c.s = s;
    c.g = geo_uncached(s);
    return c.g;
  }

  Geometry geo_uncached(double s) const {
    const std::size_t k = locus_.segment_at(s);
    const Segment& seg = locus_.segment(k);
    Geometry g;
    g.t = seg.tangent(std::clamp(s - locus_.segment_start(k), 0.0, seg.length_m));
    g.n = Vector2d(-g.t.y(), g.t.x());
    g.k = seg.curvature_at(std::clamp(s - locus_.segment_start(k), 0.0, seg.length_m));
    g.dk = seg.curvature_rate();
    if (caps_ && !caps_->empty()) g.cap = (*caps_)[k];
    return g;
  }

  // Path jerk range at state x: per axis |t z + 3 kappa n s' s'' + (kappa' n - kappa^2 t) s'^3| <= J,
  // the third derivative of q(s(t)) (t' = kappa n, n' = -kappa t along s).
  bool jerk_range(const State& x, const Geometry& g, double& lo, double& hi) const {
    lo = -kInf;
    hi = kInf;
    for (int j = 0; j < 2; ++j) {
      const double b = 3.0 * g.k * g.n[j] * x.v * x.a + (g.dk * g.n[j] - g.k * g.k * g.t[j]) * x.v * x.v * x.v;
      const double tj = g.t[j];
      if (std::abs(tj) < 1e-12) {
        if (std::abs(b) > J_[j]) return false;
        continue;
      }
      const double e1 = (-J_[j] - b) / tj, e2 = (J_[j] - b) / tj;
      lo = std::max(lo, std::min(e1, e2));
      hi = std::min(hi, std::max(e1, e2));
    }
    return lo <= hi;
  }

  // Path acceleration range at (s, s'): per axis |t s'' + kappa n s'^2| <= A.
  bool accel_range(const State& x, const Geometry& g, double& lo, double& hi) const {
    lo = -kInf;
    hi = kInf;
    for (int j = 0; j < 2; ++j) {
      const double b = g.k * g.n[j] * x.v * x.v;
      const double tj = g.t[j];
      if (std::abs(tj) < 1e-12) {
        if (std::abs(b) > A_[j]) return false;
        continue;
      }
      const double e1 = (-A_[j] - b) / tj, e2 = (A_[j] - b) / tj;
      lo = std::max(lo, std::min(e1, e2));
      hi = std::min(hi, std::max(e1, e2));
    }
    return lo <= hi;
  }

  bool speed_ok(const State& x, const Geometry& g) const {
    if (x.v > g.cap) return false;
    for (int j = 0; j < 2; ++j)
      if (std::abs(g.t[j] * x.v) > V_[j]) return false;
    return arc_speed_ok(x, g);
  }

  // On an arc the acceleration box admits a path acceleration only while kappa s'^2 <= |kappa| r
  // (Ax |cos| + Ay |sin|) of the normal's angle, which dips to min(Ax, Ay) at an axis direction. The
  // sample states alone miss a dip between two of them, where coarse periods turn far (regression:
  // a 1 mm circle at T = 5 ms, 0.4 rad a period, whose chords ran 0.27% over). So the speed at a
  // sample holds that limit over the angle one period at this speed turns, either way: whichever
  // end of a period is the faster covers the whole period.
  bool arc_speed_ok(const State& x, const Geometry& g) const {
    if (g.k == 0.0 || g.dk != 0.0 || x.v == 0.0) return true;
    // f below is at least min(Ax, Ay) (|cos| + |sin| >= 1): below that no turn can matter.
    if (x.v * x.v * std::abs(g.k) <= std::min(A_.x(), A_.y()) * (1.0 + 1e-9)) return true;
    const double h = x.v * T_ * std::abs(g.k);
    double f = std::min(A_.x(), A_.y());  // turning a quarter or more: some axis direction inside
    if (h < 0.25 * kPi) {
      const double c = g.n.x(), sn = g.n.y(), ch = std::cos(h), sh = std::sin(h);
      const double c1 = c * ch - sn * sh, s1 = sn * ch + c * sh, c2 = c * ch + sn * sh, s2 = sn * ch - c * sh;
      f = std::min(A_.x() * std::abs(c1) + A_.y() * std::abs(s1), A_.x() * std::abs(c2) + A_.y() * std::abs(s2));
      if (c1 * c2 <= 0.0) f = std::min(f, A_.y());  // the normal passes the y axis
      if (s1 * s2 <= 0.0) f = std::min(f, A_.x());  // the normal passes the x axis
    }
    return x.v * x.v * std::abs(g.k) <= f * (1.0 + 1e-9);
  }

  // Every bound at x, with path jerk z applied over the period that ends (or starts) there.
  bool admissible(const State& x, double z) const {
    if (x.v < 0.0 || x.s > p1_ + land_tol_) return false;
    const Geometry g = geo(x.s);
    double lo, hi;
    if (!speed_ok(x, g) || !peak_ok(x, z, g)) return false;
    // Rounding room far below the margin the bounds were planned with.
    const double ta = 1e-7 * A_.maxCoeff(), tj = 1e-7 * J_.maxCoeff();
    if (!accel_range(x, g, lo, hi) || x.a < lo - ta || x.a > hi + ta) return false;
    if (!jerk_range(x, g, lo, hi)) return false;
    if (z < lo - tj) return false;
    if (z > hi + tj) return false;
    return true;
  }

  // Where s'' changes sign inside a period (z < 0), s' peaks between the period's ends; the step,
  // so its chord and its sampled speed, follows that peak, not the ends. Checked on either side of x.
  bool peak_ok(const State& x, double z, const Geometry& g) const {
    if (!(z < 0.0) || x.a == 0.0 || std::abs(x.a / z) > T_) return true;
    State peak = x;
    peak.v = x.v - x.a * x.a / (2.0 * z);
    return speed_ok(peak, g);
  }

  void tick() {
    ++stats_.rollouts;
    if ((stats_.rollouts & 63u) == 0 && std::chrono::steady_clock::now() > deadline_)
      throw NoSolution("jerk planner: time budget of " + std::to_string(budget_s_) + " s ran out at s = " +
                       std::to_string(furthest_) + " m of " + std::to_string(locus_.length()) + " m");
  }

  // The braking law from x: the strongest deceleration the bounds allow, released (jerk up to
  // the bound, scaled by release_ for the bound's change along the release) at the instant from
  // which a constant jerk brings s' and s'' to zero together (s' = s''^2 / (2 z)). Records the
  // state at the end of every period when rec is given; the last record is where it rests.
  Roll rollout(const State& x, std::vector<State>* rec) {
    if (!rec)
      for (const Memo& m : memo_)
        if (m.from.s == x.s && m.from.v == x.v && m.from.a == x.a) return m.roll;
    State first;
    bool has_first = false;
    const Roll r = rollout_law(x, rec, first, has_first);
    if (!rec && has_first) memo_[memo_next_++ % memo_.size()] = {first, r};
    return r;
  }

  // A rollout whose first period is the plain hardest deceleration (no release in it) is, from
  // that period's end on, the rollout from there: the law is Markov in (s, s', s'') once the
  // release has not begun. So its outcome is kept for that state (has_first, first): the next
  // step's braking-law candidate is just that state, and its rollout is this one's tail.
  struct Memo {
    State from{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
    Roll roll;
  };

  Roll rollout_law(State x, std::vector<State>* rec, State& first, bool& has_first) {
    tick();
    bool release = false;
    for (int it = 0; it < 1000000; ++it) {
      ++stats_.rollout_steps;
      if (x.v <= 0.0) {
        if (x.v == 0.0 && x.a == 0.0) return {true, x.s};
        return {};
      }
      const Geometry g = geo(x.s);
      double zl, zh;
      if (!jerk_range(x, g, zl, zh) || zh <= 0.0) return {};
      const double zr = release_jerk(x, zh);
      State y;
      double z;
      bool plain = false;
      if (x.a < 0.0 && (release || x.a * x.a >= 2.0 * zr * x.v)) {
        release = true;
        z = x.a * x.a / (2.0 * x.v);
        if (z > zh) return {};
        const double tau = -x.a / z;
        if (tau <= T_) return land(advance(x, z, tau), rec);
        if (!rec && tau > kLongRelease * T_) {
          // A long, gentle release (near rest): checked at kLongRelease points, not every period.
          for (int k = 1; k < kLongRelease; ++k)
            if (!admissible(advance(x, z, tau * k / kLongRelease), z)) return {};
          return land(advance(x, z, tau), rec);
        }
        y = advance(x, z, T_);
      } else {
        // The hardest deceleration, held on the acceleration bound once it reaches it.
        if (!brake_jerk(x, g, zl, zh, z)) return {};
        y = advance(x, z, T_);
        plain = true;
        if (y.a < 0.0 && (y.v <= 0.0 || y.a * y.a >= 2.0 * zr * y.v)) {
          plain = false;
          // The release begins inside this period: at the root of s''^2 - 2 zr s' (bisection).
          double lo = x.a < 0.0 ? 0.0 : -x.a / z, hi = T_;
          for (int b = 0; b < 60; ++b) {
            const double m = 0.5 * (lo + hi);
            const State w = advance(x, z, m);
            (w.a * w.a - 2.0 * zr * w.v < 0.0 && w.v > 0.0 ? lo : hi) = m;
          }
          const State w = advance(x, z, lo);
          if (!(w.v > 0.0) || !(w.a < 0.0)) return {};
          if (!peak_ok(w, z, geo(w.s))) return {};  // the speed may peak before the switch
          const double z2 = w.a * w.a / (2.0 * w.v);
          if (z2 > zh) return {};  // s' reaches zero first: too fast to release in time
          const double tau = -w.a / z2;
          release = true;
          if (tau <= T_ - lo) return land(advance(w, z2, tau), rec);
          y = advance(w, z2, T_ - lo);
          z = z2;
        }
      }
      if (!admissible(y, z)) return {};
      if (y.s > p1_) return {};
      if (rec) rec->push_back(y);
      if (it == 0 && plain) {
        first = y;
        has_first = true;
      }
      x = y;
    }
    return {};
  }

  // The hardest path jerk over the next period whose end keeps the jerk and acceleration bounds
  // there too (the bounds move with s and s'; two corrections settle it).
  bool brake_jerk(const State& x, const Geometry& g, double zl, double zh, double& z) const {
    double al, ah;
    if (!accel_range(x, g, al, ah)) return false;
    z = std::min(std::max(zl, (al - x.a) / T_), zh);
    double ahead = -kInf;
    for (int it = 0; it < 3; ++it) {
      const State y = advance(x, z, T_);
      const Geometry gy = geo(y.s);
      double lo, hi;
      if (it == 0) ahead = floor_ahead(y);
      if (jerk_range(y, gy, lo, hi)) z = std::max(z, lo + 1e-9 * J_.maxCoeff());
      if (accel_range(y, gy, lo, hi)) z = std::max(z, (std::max(lo * (1.0 - 1e-12), ahead) - x.a) / T_);
      z = std::min(z, zh);
    }
    return true;
  }

  // The least path acceleration from which the bounds ahead stay reachable: s'' may rise at most
  // at the path jerk min_j J_j, so at y it must be at least max over tau of al(s + s' tau) - J tau
  // (s' frozen: braking only lowers the normal acceleration). Where the bound closes in on the
  // path (an arc's axis direction at its curvature speed) this lifts the braking in time.
  double floor_ahead(const State& y) const {
    const double jp = J_.minCoeff();
    const double horizon = 2.0 * A_.maxCoeff() / jp;
    double f = -kInf;
    const std::size_t seg_k = locus_.segment_at(y.s);
    const Segment& seg = locus_.segment(seg_k);
    const double s_end = y.s + y.v * horizon;
    if (seg.kind == SegmentKind::Arc && s_end < p1_ && s_end < locus_.segment_start(seg_k + 1)) {
      // All on one arc: the tangent turns by the same angle from one point to the next, so one
      // sincos and rotations (the sin/cos of these points were a fifth of the planning time).
      Geometry g = geo_uncached(y.s + y.v * horizon / kAhead);
      const double d = std::copysign(y.v * horizon / kAhead / seg.radius_m, seg.sweep_rad);
      const double c = std::cos(d), sn = std::sin(d);
      for (int k = 1; k <= kAhead; ++k) {
        const double tau = horizon * k / kAhead;
        double lo, hi;
        if (accel_range(State{y.s + y.v * tau, y.v, 0.0}, g, lo, hi)) f = std::max(f, lo - jp * tau);
        g.t = Vector2d(c * g.t.x() - sn * g.t.y(), sn * g.t.x() + c * g.t.y());
        g.n = Vector2d(-g.t.y(), g.t.x());
      }
      return f;
    }
    for (int k = 1; k <= kAhead; ++k) {
      const double tau = horizon * k / kAhead;
      const double s = y.s + y.v * tau;
      if (s >= p1_) break;
      const State w{s, y.v, 0.0};
      double lo, hi;
      if (!accel_range(w, geo_uncached(s), lo, hi)) continue;  // not kept: never asked again
      f = std::max(f, lo - jp * tau);
    }
    return f;
  }
  static constexpr int kAhead = 8;
  static constexpr int kLongRelease = 16;

  // The largest path jerk over the next period within the bounds at both of its ends.
  double push_jerk(const State& x, const Geometry& g, double zl, double zh) const {
    double z = zh, al, ah;
    if (accel_range(x, g, al, ah)) z = std::min(z, std::max(zl, (ah - x.a) / T_));
    for (int it = 0; it < 3; ++it) {
      const State y = advance(x, z, T_);
      const Geometry gy = geo(y.s);
      double lo, hi;
      if (jerk_range(y, gy, lo, hi)) z = std::min(z, hi - 1e-9 * J_.maxCoeff());
      if (accel_range(y, gy, lo, hi)) z = std::min(z, (hi * (1.0 - 1e-12) - x.a) / T_);
      z = std::max(z, zl);
    }
    return z;
  }

  // The jerk the release may count on: a share of the least upper bound over the distance it
  // takes (the bound there at rest, min_j J_j / |t_j|, as the tangent turns), and of the bound now.
  double release_jerk(const State& x, double zh) const {
    double z = zh;
    if (x.a < 0.0) {
      const double tau = -x.a / zh;
      const double d = std::max(0.0, tau * (x.v + tau * (0.5 * x.a + tau * zh / 6.0)));
      const std::size_t seg_k = locus_.segment_at(x.s);
      const Segment& seg = locus_.segment(seg_k);
      if (seg.kind == SegmentKind::Arc && x.s + d < p1_ && x.s + d < locus_.segment_start(seg_k + 1)) {
        // All on one arc: one sincos and rotations, as in floor_ahead.
        Vector2d t = geo_uncached(x.s + 0.25 * d).t;
        const double a = std::copysign(0.25 * d / seg.radius_m, seg.sweep_rad);
        const double c = std::cos(a), sn = std::sin(a);
        for (int i = 1; i <= 4; ++i) {
          for (int j = 0; j < 2; ++j)
            if (std::abs(t[j]) > 1e-12) z = std::min(z, J_[j] / std::abs(t[j]));
          t = Vector2d(c * t.x() - sn * t.y(), sn * t.x() + c * t.y());
        }
        return release_ * z;
      }
      for (int i = 1; i <= 4; ++i) {
        const Geometry g = geo_uncached(std::min(x.s + 0.25 * i * d, p1_));  // not kept: never asked again
        for (int j = 0; j < 2; ++j)
          if (std::abs(g.t[j]) > 1e-12) z = std::min(z, J_[j] / std::abs(g.t[j]));
      }
    }
    return release_ * z;
  }

  // Any path jerk over the next period (a scan of the admissible range) whose rollout succeeds.
  bool rescue(const State& x, State& next, double& stop) {
    double zl, zh;
    if (!jerk_range(x, geo(x.s), zl, zh)) return false;
    for (int i = 0; i <= 32; ++i) {
      const double z = zl + (zh - zl) * i / 32.0;
      if (x.v == 0.0 && x.a == 0.0 && z < 0.0) continue;
      if (candidate(x, z, next, stop)) return true;
    }
    return false;
  }

  Roll land(const State& end, std::vector<State>* rec) {
    if (end.s > p1_ + land_tol_) return {};
    if (rec) rec->push_back({end.s, 0.0, 0.0});
    return {true, end.s};
  }

  // Up to m periods of push_jerk from x into run, each admissible, as best_step would take them
  // while their rollouts succeed: checks the rollout of the last one and, should it fail, bisects
  // for the last one whose rollout succeeds. Returns how many to take (stop: where the last one's
  // rollout rests); fewer than m: the push from the last one taken fails.
  std::size_t push_run(const State& x0, std::size_t m, std::vector<State>& run, double& stop) {
    run.clear();
    State x = x0;
    while (run.size() < m) {
      const Geometry g = geo(x.s);
      double zl, zh;
      if (!jerk_range(x, g, zl, zh)) break;
      const double zu = push_jerk(x, g, zl, zh);
      const State y = advance(x, zu, T_);
      if (!admissible(y, zu)) break;
      run.push_back(y);
      x = y;
    }
    if (run.empty()) return 0;
    Roll r = rollout(run.back(), nullptr);
    std::size_t good = 0, bad = run.size();
    if (r.ok) {
      good = bad;
      stop = r.stop;
    }
    while (bad - good > 1) {
      const std::size_t mid = (good + bad) / 2;
      r = rollout(run[mid - 1], nullptr);
      if (r.ok) {
        good = mid;
        stop = r.stop;
      } else {
        bad = mid;
      }
    }
    if (good > 0) furthest_ = std::max(furthest_, run[good - 1].s);
    return good;
  }
  static constexpr std::size_t kMaxRun = 64;

  bool candidate(const State& x, double z, State& y, double& stop) {
    y = advance(x, z, T_);
    if (!admissible(y, z)) return false;
    const Roll r = rollout(y, nullptr);
    stop = r.stop;
    return r.ok;
  }

  // The largest path jerk for the next period whose end state the braking law still brings to
  // rest by p1; false when none above the law's own does.
  bool best_step(const State& x, State& next, double& stop) {
    const Geometry g = geo(x.s);
    double zl, zh;
    if (!jerk_range(x, g, zl, zh)) return false;
    // Hold the acceleration on its upper bound once it gets there.
    const double zu = push_jerk(x, g, zl, zh);
    State y;
    const bool known_bad = push_fails_;
    push_fails_ = false;
    if (!known_bad && candidate(x, zu, y, stop)) {
      next = y;
      furthest_ = std::max(furthest_, y.s);
      ++pushes_;
      return true;
    }
    ++stats_.bisections;
    pushes_ = 0;
    // The lower end: the braking law's own jerk over the period (from rest: staying at rest).
    double lo = 0.0;
    if (x.v > 0.0) {
      if (x.a < 0.0 && x.a * x.a >= 2.0 * release_jerk(x, zh) * x.v) {
        lo = x.a * x.a / (2.0 * x.v);
      } else if (!brake_jerk(x, g, zl, zh, lo)) {
        return false;
      }
    }
    double hi = zu;
    if (hi <= lo) return false;
    State best;
    double best_stop;
    const double lo0 = lo;
    if (!candidate(x, lo, best, best_stop)) {
      warm_ = false;
      return false;
    }
    // Coarse where the boundary is a bound ahead, fine where it is the landing on p1. Against a
    // bound ahead 1e-3 J (some 1e-3 J T^3 of distance a period) leaves the durations of the bench
    // cases as 1e-6 J did, with half the rollouts.
    const bool landing = p1_ - best_stop < 1e-6;
    const double tol = (landing ? 1e-12 : 1e-3) * J_.maxCoeff();
    auto accept = [&](double m) {
      double st;
      if (!candidate(x, m, y, st)) return false;
      lo = m;
      best = y;
      best_stop = st;
      return true;
    };
    if (warm_ && !landing && warm_at_law_) {
      // The last bisection ended on its braking law (on the circle: 4 in 5 of them, where the
      // acceleration bound closes in ahead): the boundary is most likely the law again, so
      // gallop up from it, one tolerance first.
      for (double d = tol, m = lo + d; m < hi; d *= 4.0, m = lo + d)
        if (!accept(m)) {
          hi = m;
          break;
        }
    } else if (warm_ && !landing && warm_z_ > lo && warm_z_ < hi) {
      // Riding a bound ahead, the boundary jerk moves little from one period to the next: gallop
      // out from the last step's to bracket it, instead of halving the whole range.
      double d = std::max(warm_dz_, 4.0 * tol);
      if (accept(warm_z_)) {
        for (double m = lo + d; m < hi; m = lo + d, d *= 2.0)
          if (!accept(m)) {
            hi = m;
            break;
          }
      } else {
        hi = warm_z_;
        for (double m = hi - d; m > lo; m = hi - d, d *= 2.0) {
          if (accept(m)) break;
          hi = m;
        }
      }
    }
    for (int b = 0; b < 80 && hi - lo > tol; ++b) {
      const double m = 0.5 * (lo + hi);
      if (!accept(m)) hi = m;
    }
    warm_dz_ = warm_ ? std::abs(lo - warm_z_) : 0.0;
    warm_at_law_ = lo == lo0;
    warm_ = !landing;
    warm_z_ = lo;
    next = best;
    stop = best_stop;
    furthest_ = std::max(furthest_, best.s);
    return true;
  }

  // The release begins where a constant jerk of this share of the bound brings s' and s'' to zero
  // together: the room for the bound to shrink along the release.
  double release_ = 0.98;
  // The last step's bisected jerk (warm_: that step bisected against a bound ahead) and its change.
  bool warm_ = false, warm_at_law_ = false;
  std::size_t pushes_ = 0;   // periods of push_jerk in a row so far
  bool push_fails_ = false;  // the push from the current state is known to fail (push_run said)
  double warm_z_ = 0.0, warm_dz_ = 0.0;
  struct CachedGeometry {
    double s = std::numeric_limits<double>::quiet_NaN();  // NaN: empty (never equal)
    Geometry g;
  };
  mutable std::array<CachedGeometry, 4> cache_{};
  std::array<Memo, 8> memo_{};  // the last rollouts' outcomes by the end of their first period
  std::size_t memo_next_ = 0;
  mutable std::size_t cache_next_ = 0;
  const Locus& locus_;
  const std::vector<double>* caps_;
  Vector2d V_, A_, J_;
  double T_, p0_, p1_;
  double land_tol_ = 0.0;
  double furthest_ = 0.0;
  JerkPlanStats& stats_;
  std::chrono::steady_clock::time_point deadline_;
  double budget_s_;
};

void validate(const JerkPlanInput& in) {
  require_positive("sample_time", in.sample_time_s);
  for (int j = 0; j < 2; ++j) {
    const char* axis = j == 0 ? " x" : " y";
    require_positive((std::string("jerk") + axis).c_str(), in.limits.jerk_m_s3[j]);
    require_positive((std::string("amax") + axis).c_str(), in.limits.amax_m_s2[j]);
    if (!(in.limits.vmax_m_s[j] > 0.0)) throw InvalidInput(std::string("vmax") + axis + " must be > 0 (inf for none)");
  }
  if (!(in.margin >= 0.0 && in.margin < 0.1)) throw InvalidInput("jerk planner margin must be in [0, 0.1)");
  if (!(in.time_budget_s > 0.0)) throw InvalidInput("time_budget must be > 0");
}

}  // namespace

static JerkProfile plan_jerk_attempt(const Locus& locus, const JerkPlanInput& in, double margin, double release,
                                     std::chrono::steady_clock::time_point deadline);

std::vector<double> jerk_stop_points(const Locus& locus, double curvature_tol_1_m) {
  return locus.curvature_jumps(curvature_tol_1_m);  // corners included
}

namespace {

// Largest k-th difference of the samples' positions per axis over its bound b T^k, the samples
// padded with two rest samples at both ends: the planner's own check of what verify checks.
double worst_ratio(const Locus& locus, const std::vector<double>& s, const JerkAxisLimits& lim, double T) {
  std::vector<Vector2d> q(s.size() + 4);
  for (std::size_t i = 0; i < s.size(); ++i) q[i + 2] = locus.position(s[i]);
  q[0] = q[1] = q[2];
  q[q.size() - 1] = q[q.size() - 2] = q[q.size() - 3];
  double worst = 0.0;
  for (std::size_t i = 3; i < q.size(); ++i) {
    const Vector2d d1 = q[i] - q[i - 1], d2 = d1 - (q[i - 1] - q[i - 2]);
    const Vector2d d3 = d2 - (q[i - 1] - 2.0 * q[i - 2] + q[i - 3]);
    for (int j = 0; j < 2; ++j) {
      worst = std::max(worst, std::abs(d3[j]) / (lim.jerk_m_s3[j] * T * T * T));
      worst = std::max(worst, std::abs(d2[j]) / (lim.amax_m_s2[j] * T * T));
      if (std::isfinite(lim.vmax_m_s[j])) worst = std::max(worst, std::abs(d1[j]) / (lim.vmax_m_s[j] * T));
    }
  }
  return worst;
}

}  // namespace

JerkProfile plan_jerk_profile(const Locus& locus, const JerkPlanInput& in) {
  validate(in);
  locus.validate();
  // The samples are checked here as verify checks them; should the continuous checks between
  // samples have let one through, plan again with four times the margin and an earlier release.
  double margin = in.margin, release = 0.98;
  const auto deadline =
      std::chrono::steady_clock::now() +
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(in.time_budget_s));
  for (int attempt = 0;; ++attempt) {
    JerkProfile p = plan_jerk_attempt(locus, in, margin, release, deadline);
    const double worst = worst_ratio(locus, p.s_m, in.limits, in.sample_time_s);
    if (worst <= 1.0 + 1e-9) return p;
    if (attempt == 3)
      throw NoSolution("jerk planner: the samples exceed a limit by " + std::to_string(100.0 * (worst - 1.0)) +
                       "% even with a margin of " + std::to_string(margin));
    margin = std::min(4.0 * margin, 0.05);
    release *= 0.95;
  }
}

namespace {

// The piece [p0, p1] of locus as its own locus forwards (fwd) and backwards (rev), with its
// segments' speed caps (empty when caps is); false unless it is whole lines and arcs between joints.
bool piece_loci(const Locus& locus, const std::vector<double>& caps, double p0, double p1, Locus& fwd,
                std::vector<double>& fwd_caps, Locus& rev, std::vector<double>& rev_caps) {
  const double eps = 1e-12 * std::max(1.0, locus.length());
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < locus.segment_count(); ++i)
    if (locus.segment_start(i) >= p0 - eps && locus.segment_start(i + 1) <= p1 + eps) idx.push_back(i);
  if (idx.empty() || std::abs(locus.segment_start(idx.front()) - p0) > eps ||
      std::abs(locus.segment_start(idx.back() + 1) - p1) > eps)
    return false;
  fwd = Locus(locus.segment(idx.front()).start);
  rev = Locus(locus.segment(idx.back()).end);
  fwd_caps.clear();
  rev_caps.clear();
  for (std::size_t i : idx) {
    const Segment& seg = locus.segment(i);
    if (seg.kind != SegmentKind::Line && seg.kind != SegmentKind::Arc) return false;
    fwd.append_segment(seg);
    if (!caps.empty()) fwd_caps.push_back(caps[i]);
  }
  for (auto it = idx.rbegin(); it != idx.rend(); ++it) {
    const Segment& seg = locus.segment(*it);
    Segment r = seg;
    r.start = seg.end;
    r.end = seg.start;
    if (seg.kind == SegmentKind::Arc) {
      r.start_angle_rad = seg.start_angle_rad + seg.sweep_rad;
      r.sweep_rad = -seg.sweep_rad;
    }
    rev.append_segment(r);
    if (!caps.empty()) rev_caps.push_back(caps[*it]);
  }
  return true;
}

// True when b is a (lines and arcs, from its own start) under a flip of the x and/or y axis, with the
// same caps: the box limits are symmetric, so the planner gives both the same samples.
bool congruent(const Locus& a, const std::vector<double>& a_caps, const Locus& b, const std::vector<double>& b_caps) {
  if (a.segment_count() != b.segment_count() || a_caps.size() != b_caps.size()) return false;
  const double tol = 1e-12;
  for (std::size_t i = 0; i < a_caps.size(); ++i)  // chord caps of equal radii differ in rounding
    if (a_caps[i] != b_caps[i] && !(std::abs(a_caps[i] - b_caps[i]) <= tol * std::abs(a_caps[i]))) return false;
  for (double sx : {1.0, -1.0})
    for (double sy : {1.0, -1.0}) {
      bool same = true;
      for (std::size_t i = 0; same && i < a.segment_count(); ++i) {
        const Segment &u = a.segment(i), &v = b.segment(i);
        const Vector2d tu = u.tangent(0.0), tv = v.tangent(0.0);
        same = u.kind == v.kind && std::abs(u.length_m - v.length_m) <= tol * std::max(1.0, u.length_m) &&
               std::abs(sx * tu.x() - tv.x()) <= tol && std::abs(sy * tu.y() - tv.y()) <= tol &&
               std::abs(sx * sy * u.curvature() - v.curvature()) <= tol * std::max(1.0, std::abs(u.curvature()));
      }
      if (same) return true;
    }
  return false;
}

struct PlannedPiece {
  Locus piece;               // the piece as its own locus
  std::vector<double> caps;  // its segments' speed caps
  std::vector<double> s;     // its samples, from its start (m)
};

}  // namespace

static JerkProfile plan_jerk_attempt(const Locus& locus, const JerkPlanInput& in, double margin, double release,
                                     std::chrono::steady_clock::time_point deadline) {
  JerkAxisLimits lim = in.limits;
  lim.jerk_m_s3 *= 1.0 - margin;
  lim.amax_m_s2 *= 1.0 - margin;
  lim.vmax_m_s *= 1.0 - 1e-3 * margin;
  const double L = locus.length();
  std::vector<double> cuts{0.0};
  for (double s : in.stops)
    if (s > cuts.back() && s < L) cuts.push_back(s);
  cuts.push_back(L);
  if (!in.segment_max_speed_m_s.empty() && in.segment_max_speed_m_s.size() != locus.segment_count())
    throw InvalidInput("segment_max_speed: one cap per locus segment needed, got " +
                       std::to_string(in.segment_max_speed_m_s.size()) + " for " +
                       std::to_string(locus.segment_count()));
  std::vector<double> caps;
  for (double v : in.segment_max_speed_m_s) {
    if (!(v > 0.0)) throw InvalidInput("segment_max_speed: caps must be > 0 (inf for none)");
    caps.push_back(v * (1.0 - 1e-3 * margin));
  }
  JerkProfile out;
  out.stats.stops = cuts.size() - 2;
  out.s_m.push_back(0.0);
  // Pieces planned so far (as their own loci, samples from the piece's start): a piece congruent to
  // one of them under an axis flip (the limits are symmetric boxes) has the same plan.
  std::vector<PlannedPiece> done;
  const auto known = [&](const Locus& piece, const std::vector<double>& pcaps) -> const std::vector<double>* {
    for (const PlannedPiece& d : done)
      if (congruent(d.piece, d.caps, piece, pcaps)) return &d.s;
    return nullptr;
  };
  const auto keep = [&](const Locus& piece, const std::vector<double>& pcaps, std::vector<double> s) {
    if (done.size() >= 16) done.erase(done.begin());
    done.push_back({piece, pcaps, std::move(s)});
  };
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double p0 = cuts[k], p1 = cuts[k + 1];
    // The greedy law is not symmetric in time: a piece that leaves rest where the tangent lies on
    // an axis and comes to rest on a diagonal (the S's second half) plans slower forwards than its
    // mirror image does. The time-reversed plan of the reversed piece is as admissible (box limits
    // are symmetric, |k-th differences| do not change when the samples are reversed): keep the
    // shorter. On the two-robot S: 180 + 182 periods forwards, 180 + 180 with this.
    Locus fwd, rev;
    std::vector<double> fwd_caps, rev_caps;
    const bool whole = piece_loci(locus, caps, p0, p1, fwd, fwd_caps, rev, rev_caps);
    std::vector<double> s;  // from p0
    if (const std::vector<double>* hit = whole ? known(fwd, fwd_caps) : nullptr) {
      s = *hit;
    } else {
      JerkPiece piece(locus, lim, &caps, in.sample_time_s, p0, p1, release, out.stats, deadline, in.time_budget_s);
      s = piece.plan();
      for (double& v : s) v -= p0;
      if (whole) keep(fwd, fwd_caps, s);
    }
    if (whole) {
      std::vector<double> r;
      if (const std::vector<double>* hit = known(rev, rev_caps)) {
        r = *hit;
      } else {
        JerkPiece back(rev, lim, &rev_caps, in.sample_time_s, 0.0, rev.length(), release, out.stats, deadline,
                       in.time_budget_s);
        r = back.plan();
        keep(rev, rev_caps, r);
      }
      if (r.size() < s.size()) {
        s.assign(r.size(), 0.0);
        for (std::size_t i = 0; i < r.size(); ++i) s[r.size() - 1 - i] = r.back() - r[i];
      }
    }
    for (std::size_t i = 1; i < s.size(); ++i) out.s_m.push_back(std::min(p1, std::max(p0, p0 + s[i])));
    out.s_m.back() = p1;
  }
  return out;
}

double rest_to_rest_jerk_time(double d, double v, double a, double j) {
  if (!(d > 0.0)) return 0.0;
  if (!(a > 0.0) || !(j > 0.0) || !(v > 0.0) || std::isnan(a + j + v)) return 0.0;  // no bound to speak of
  // From rest to speed w at zero acceleration: time and distance (the profile is symmetric in time).
  auto ramp = [&](double w, double& t, double& dist) {
    t = w >= a * a / j ? w / a + a / j : 2.0 * std::sqrt(w / j);
    dist = 0.5 * w * t;
  };
  double t, dist;
  if (std::isfinite(v)) {
    ramp(v, t, dist);
    if (2.0 * dist <= d) return 2.0 * t + (d - 2.0 * dist) / v;
  }
  // The peak speed w with 2 dist(w) = d: dist grows with w, so bisect.
  double lo = 0.0, hi = std::isfinite(v) ? v : 1.0;
  for (int grow = 0; !std::isfinite(v) && grow < 2000; ++grow) {
    ramp(hi, t, dist);
    if (2.0 * dist >= d) break;
    hi *= 2.0;
  }
  for (int b = 0; b < 200; ++b) {
    const double m = 0.5 * (lo + hi);
    ramp(m, t, dist);
    (2.0 * dist < d ? lo : hi) = m;
  }
  ramp(lo, t, dist);
  return 2.0 * t;
}

double jerk_limit(const Locus& locus, const JerkAxisLimits& limits, const std::vector<double>& stops) {
  const double L = locus.length();
  std::vector<double> cuts{0.0};
  for (double s : stops)
    if (s > cuts.back() && s < L) cuts.push_back(s);
  cuts.push_back(L);
  PathLimits acc;
  acc.amax_m_s2 = limits.amax_m_s2;
  acc.vmax_m_s = limits.vmax_m_s;
  const double vn = limits.vmax_m_s.norm(), an = limits.amax_m_s2.norm(), jn = limits.jerk_m_s3.norm();
  double total = 0.0;
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    // The piece as its own locus (segments cut at the stops, which are joints).
    std::size_t first = locus.segment_at(cuts[c]);
    while (first + 1 < locus.segment_count() && locus.segment_start(first + 1) <= cuts[c] + 1e-12) ++first;
    Locus piece(locus.segment(first).start);
    double kmax = 0.0;
    for (std::size_t k = first; k < locus.segment_count(); ++k) {
      const Segment& seg = locus.segment(k);
      if (locus.segment_start(k) >= cuts[c + 1] - 1e-12) break;
      piece.append_segment(seg);
      kmax = std::max(kmax, seg.max_abs_curvature());
    }
    const double d = cuts[c + 1] - cuts[c];
    // s'^2 kappa = n . x'' <= |x''|: the speed bound on the piece's sharpest arc.
    double vcap = vn;
    if (kmax > 0.0) vcap = std::min(vcap, std::sqrt(an / kmax));
    // s''' = t . x''' + kappa^2 s'^3 (a line: kappa = 0, whatever the speed bound)
    const double js = kmax > 0.0 ? jn + kmax * kmax * vcap * vcap * vcap : jn;
    const double t_jerk = rest_to_rest_jerk_time(d, vcap, an, js);
    // To 1e-4, as plan_mintime refines limit_s (tighter costs some 0.2 s per piece of the S).
    const double t_acc = time_optimal_limit(piece, acc, kLimitRelTol).limit_s;
    total += std::max(t_jerk, t_acc);
  }
  return total;
}

}  // namespace servotraj
