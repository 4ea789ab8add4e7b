#include "servotraj/mintime_thesis.hpp"

#include <algorithm>
#include <cmath>

#include "servotraj/errors.hpp"

namespace servotraj::detail {

namespace {

using Sample = ThesisSample;

class ThesisPiece {
 public:
  ThesisPiece(LocusWindow& path, MintimeStats& stats, const MintimeInput& in, double h, double p0, double p1,
              const Vector2d& pa0, const Vector2d& pb0, double& furthest)
      : path_(path), stats_(stats), in_(in), h_(h), p0_(p0), p1_(p1), furthest_(furthest) {
    hist_.push_back({p0, path.at(p0), pa0, pb0});
  }

  std::vector<Sample> plan() {
    double ptr_a = -kInf, ptr_b = -kInf;  // (o) one fold-back pointer per robot
    std::size_t degree = 0, i_ref = 0;    // degree of fold-back; sample where the pointer was set
    double last_release = -kInf;          // where a stall near the end last restarted progressive mode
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

  LocusWindow& path_;
  MintimeStats& stats_;
  const MintimeInput& in_;
  double h_, p0_, p1_;
  double& furthest_;
  std::vector<Sample> hist_;
};

}  // namespace

std::vector<ThesisSample> plan_thesis_piece(LocusWindow& path, MintimeStats& stats, const MintimeInput& in, double h,
                                            double p0, double p1, const Vector2d& pa0, const Vector2d& pb0,
                                            double& furthest) {
  ThesisPiece piece(path, stats, in, h, p0, p1, pa0, pb0, furthest);
  return piece.plan();
}

}  // namespace servotraj::detail
