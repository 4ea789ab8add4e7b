#include "servotraj/mono_baseline.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/interrupt.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/phase_plane.hpp"

namespace servotraj {

void MonoInput::validate() const {
  arm.validate("single arm");
  require_positive("single-arm joint acceleration limit", accel_limit_rad_s2);
  require_positive("single-arm speed limit", speed_limit_m_s);
  require_positive("sample_time", sample_time_s);
  if (grid_intervals < 10) throw InvalidInput("grid_intervals must be >= 10");
}

Eigen::VectorXd sampled_accel_max(const Eigen::MatrixXd& q, double Ts) {
  const Eigen::Index n = q.rows();
  Eigen::VectorXd m = Eigen::VectorXd::Zero(q.cols());
  for (Eigen::Index k = 0; k < n; ++k) {
    for (Eigen::Index j = 0; j < q.cols(); ++j) {
      const double prev = k > 0 ? q(k - 1, j) : q(0, j);
      const double next = k + 1 < n ? q(k + 1, j) : q(n - 1, j);
      m(j) = std::max(m(j), std::abs(next - 2 * q(k, j) + prev) / (Ts * Ts));
    }
  }
  return m;
}

namespace {

// Path derivatives of the joints at one point: q_s = dq/ds and q_ss = d2q/ds2.
struct PathDeriv {
  Eigen::Vector2d qs, qss;
};

PathDeriv path_deriv(const Arm& arm, const Eigen::Vector2d& q, const Eigen::Vector2d& tangent, double curvature) {
  const ArmParams& p = arm.params();
  const double sgn = p.mirrored ? -1.0 : 1.0;
  const Eigen::Vector2d t_loc(sgn * tangent.x(), tangent.y());
  const Eigen::Vector2d n_common(-tangent.y(), tangent.x());
  const Eigen::Vector2d pss_loc(sgn * curvature * n_common.x(), curvature * n_common.y());
  const double a = q.x(), ab = q.x() + q.y();
  Eigen::Matrix2d J;  // d(x, y)/d(alpha, beta) of (3.12) in the arm's own frame
  J << p.l2_m * std::cos(a) + p.l3_m * std::cos(ab), p.l3_m * std::cos(ab),
      -p.l2_m * std::sin(a) - p.l3_m * std::sin(ab), -p.l3_m * std::sin(ab);
  const Eigen::Matrix2d Ji = J.inverse();
  PathDeriv d;
  d.qs = Ji * t_loc;
  const double wa = d.qs.x(), wab = d.qs.x() + d.qs.y();
  const Eigen::Vector2d h(-p.l2_m * std::sin(a) * wa * wa - p.l3_m * std::sin(ab) * wab * wab,
                          -p.l2_m * std::cos(a) * wa * wa - p.l3_m * std::cos(ab) * wab * wab);
  d.qss = Ji * (pss_loc - h);
  return d;
}

// The joint bound |q_s s'' + q_ss x| <= a on both joints, as phase-plane rows.
PhaseBounds joint_rows(const PathDeriv& d, double a) {
  PhaseBounds b;
  for (int j = 0; j < 2; ++j) b.add({d.qs(j), d.qss(j), -a, a});
  return b;
}

// The joint bound's speed limit: the largest x <= x_cap with an admissible s'', by bisection.
double max_x(const PathDeriv& d, double a, double x_cap) {
  const PhaseBounds b = joint_rows(d, a);
  double lo, hi;
  if (b.accel_range(x_cap, lo, hi)) return x_cap;
  double x0 = 0.0, x1 = x_cap;
  for (int it = 0; it < 60; ++it) {
    const double m = 0.5 * (x0 + x1);
    (b.accel_range(m, lo, hi) ? x0 : x1) = m;
  }
  return x0;
}

struct Grid {
  std::vector<double> s;
  std::vector<Eigen::Vector2d> q;
  std::vector<PathDeriv> left, right;  // derivatives seen from the interval before / after each node
};

Grid build_grid(const Locus& locus, const Arm& arm, const MonoInput& in) {
  Grid g;
  const int M = in.grid_intervals;
  const double L = locus.length();
  const Eigen::Vector2d shift = in.start_m - locus.start();
  // Put the segment joints on the grid so that no interval straddles a jump in curvature.
  std::vector<double> nodes;
  for (std::size_t i = 0; i < locus.segment_count(); ++i) {
    const double a = locus.segment_start(i), b = locus.segment_start(i + 1);
    // At least two intervals per segment: a short segment between two sharp corners (both passed
    // at rest) needs an interior node to speed up and slow down on, else it is never crossed.
    const int n = std::max(2, static_cast<int>(std::lround(M * (b - a) / L)));
    for (int k = 0; k < n; ++k) nodes.push_back(a + (b - a) * k / n);
  }
  nodes.push_back(L);
  const double eps = 1e-9 * L;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const double s = nodes[i];
    const Eigen::Vector2d p = locus.position(s) + shift;
    Eigen::Vector2d q = arm.ik_checked(p, "locus drawn by the single arm");
    if (arm.manipulability(p) < in.min_sin_beta)
      arm.require_regular(p, in.min_sin_beta, "locus drawn by the single arm");
    g.s.push_back(s);
    g.q.push_back(q);
    const double sl = std::max(0.0, s - eps), sr = std::min(L, s + eps);
    g.left.push_back(path_deriv(arm, q, locus.tangent(sl), locus.curvature(sl)));
    g.right.push_back(path_deriv(arm, q, locus.tangent(sr), locus.curvature(sr)));
  }
  return g;
}

MonoTrajectory sample_profile(const Locus& locus, const Arm& arm, const MonoInput& in, const Grid& g,
                              const std::vector<double>& x) {
  const std::size_t n = g.s.size();
  std::vector<double> t(n, 0.0), v(n), u(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) v[i] = std::sqrt(std::max(0.0, x[i]));
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double ds = g.s[i + 1] - g.s[i];
    u[i] = (x[i + 1] - x[i]) / (2 * ds);
    t[i + 1] = t[i] + 2 * ds / (v[i] + v[i + 1]);
  }
  const double Ts = in.sample_time_s;
  const double total = t.back();
  if (!(total / Ts < 1e8))  // never cast an infinite or huge count (a stretch at rest would be infinite)
    throw NoSolution("single-arm baseline: the path cannot be traversed in finite time at the grid's resolution");
  const long ns = static_cast<long>(std::ceil(total / Ts - 1e-9)) + 1;
  MonoTrajectory out;
  out.t_s.resize(ns);
  out.s_m.resize(ns);
  out.q.resize(ns, 2);
  out.p.resize(ns, 2);
  const Eigen::Vector2d shift = in.start_m - locus.start();
  std::size_t i = 0;
  for (long k = 0; k < ns; ++k) {
    check_interrupt();  // Ctrl-C (interrupt.hpp)
    const double tk = static_cast<double>(k) * Ts;
    while (i + 2 < n && t[i + 1] <= tk) ++i;
    const double tau = std::max(0.0, tk - t[i]);
    double s = g.s[i] + v[i] * tau + 0.5 * u[i] * tau * tau;
    if (tk >= total) s = g.s.back();
    s = std::clamp(s, g.s[i], g.s[i + 1]);
    out.t_s(k) = tk;
    out.s_m(k) = s;
    const Eigen::Vector2d p = locus.position(s) + shift;
    out.p.row(k) = p.transpose();
    out.q.row(k) = arm.ik_checked(p, "locus drawn by the single arm").transpose();
  }
  out.duration_s = out.t_s(ns - 1);
  out.max_joint_accel = sampled_accel_max(out.q, Ts);
  for (long k = 1; k < ns; ++k)
    out.max_speed_m_s = std::max(out.max_speed_m_s, (out.p.row(k) - out.p.row(k - 1)).norm() / Ts);
  return out;
}

}  // namespace

MonoTrajectory mono_min_time(const Locus& locus, const MonoInput& in) {
  in.validate();
  locus.validate();
  const Arm arm(in.arm);
  const Grid g = build_grid(locus, arm, in);
  const std::size_t n = g.s.size();
  const double a_true = in.accel_limit_rad_s2;
  const double x_cap = in.speed_limit_m_s * in.speed_limit_m_s;
  std::vector<double> corners = locus.corners();
  double scale = 1.0 - 1e-4;
  MonoTrajectory best;
  for (int attempt = 0; attempt < 6; ++attempt) {
    const double a = a_true * scale;
    PhaseGrid grid;
    grid.s = g.s;
    grid.x_cap.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      grid.x_cap[i] = std::min(max_x(g.left[i], a, x_cap), max_x(g.right[i], a, x_cap));
    for (double c : corners) {  // a sharp corner is passed at rest
      auto it = std::lower_bound(g.s.begin(), g.s.end(), c - 1e-12);
      if (it != g.s.end()) grid.x_cap[static_cast<std::size_t>(it - g.s.begin())] = 0.0;
    }
    grid.x_cap.front() = 0.0;
    grid.x_cap.back() = 0.0;
    // The joint rows where each interval starts (forward pass) and ends (backward pass); what the
    // grid misses in between is caught on the samples below and closed by a lower planning limit.
    const BoundsAt start = [&](std::size_t i, PhaseBounds& b) { b = joint_rows(g.right[i], a); };
    const BoundsAt end = [&](std::size_t i, PhaseBounds& b) { b = joint_rows(g.left[i + 1], a); };
    const std::vector<double> x = solve_phase_plane(grid, start, end, PassRule::Explicit).x;
    best = sample_profile(locus, arm, in, g, x);
    best.limit_scale = scale;
    const double worst = best.max_joint_accel.maxCoeff();
    if (worst <= a_true && best.max_speed_m_s <= in.speed_limit_m_s * (1 + 1e-9)) return best;
    scale *= std::min(a_true / std::max(worst, 1e-300), 1.0) * (1 - 1e-3);
  }
  throw NoSolution(
      "single-arm baseline: the sampled trajectory still exceeds the joint acceleration limit after "
      "lowering the planning limit to " +
      std::to_string(scale) + " of it");
}

ThesisBisection mono_thesis_bisection(const Locus& locus, const MonoInput& in, double delta, bool accelerating_side) {
  in.validate();
  locus.validate();
  const Arm arm(in.arm);
  const double Ts = in.sample_time_s, a = in.accel_limit_rad_s2, vmax = in.speed_limit_m_s;
  const Eigen::Vector2d shift = in.start_m - locus.start();
  const std::size_t half = locus.segment_count() / 2;
  const double s_mid = locus.segment_count() >= 2 ? locus.segment_start(half) : locus.length();

  // One section planned sample by sample (App. E step 3), direction +1 forward or -1 backward.
  auto section = [&](double s_from, double s_to, double dir) {
    std::vector<double> s_list{s_from};
    Eigen::Vector2d q_old = arm.ik_checked(locus.position(s_from) + shift, "locus drawn by the single arm");
    Eigen::Vector2d w_old(0, 0);
    double s_old = s_from, d_trial = 0.5 * vmax * Ts;
    auto index_of = [&](double d, Eigen::Vector2d& q_new, Eigen::Vector2d& w_new) {  // steps b-g
      const double s_new = s_old + dir * d;
      const Eigen::Vector2d p_old = locus.position(s_old) + shift, p_new = locus.position(s_new) + shift;
      q_new = arm.ik_checked(p_new, "locus drawn by the single arm");
      w_new = (q_new - q_old) / Ts;
      const Eigen::Vector2d acc = (w_new - w_old) / Ts;
      const double v = (p_new - p_old).norm() / Ts;
      return std::max({std::abs(acc.x()) / a, std::abs(acc.y()) / a, v / vmax});
    };
    while (true) {
      check_interrupt();  // Ctrl-C (interrupt.hpp)
      Eigen::Vector2d q_new, w_new;
      // Steps a, h: the trial increment, then bisection. The index is unimodal in the increment
      // (decelerating below its minimum, accelerating above), so the bisection runs on the
      // accelerating side, from the least-index increment up; without look-ahead nothing else is known.
      const double d_max = vmax * Ts * (1 + delta);
      double d = std::min(d_trial, d_max);
      double idx = index_of(d, q_new, w_new);
      if (!accelerating_side && (idx < 1 - delta || idx > 1 + delta)) {
        double lo = 0.0, hi = d_max;
        for (int it = 0; it < 60; ++it) {
          d = 0.5 * (lo + hi);
          idx = index_of(d, q_new, w_new);
          if (idx > 1 + delta)
            hi = d;
          else if (idx < 1 - delta)
            lo = d;
          else
            break;
        }
      } else if (idx < 1 - delta || idx > 1 + delta) {
        double lo = 0.0, hi = d_max;
        for (int it = 0; it < 80; ++it) {  // ternary search for the least index
          const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
          (index_of(m1, q_new, w_new) < index_of(m2, q_new, w_new) ? hi : lo) =
              (index_of(m1, q_new, w_new) < index_of(m2, q_new, w_new) ? m2 : m1);
        }
        const double d_least = 0.5 * (lo + hi);
        if (index_of(d_least, q_new, w_new) > 1 + delta) {
          d = d_least;  // no increment meets the limits: take the least violation
        } else if (index_of(d_max, q_new, w_new) <= 1 + delta) {
          d = d_max;
        } else {
          double a_lo = d_least, a_hi = d_max;
          for (int it = 0; it < 60; ++it) {
            d = 0.5 * (a_lo + a_hi);
            idx = index_of(d, q_new, w_new);
            if (idx > 1 + delta)
              a_hi = d;
            else if (idx < 1 - delta)
              a_lo = d;
            else
              break;
          }
          if (idx > 1 + delta) d = a_lo;
        }
        idx = index_of(d, q_new, w_new);
      }
      const double s_new = s_old + dir * d;
      if ((s_new - s_to) * dir >= 0) break;  // step i: stop once the section's end is passed
      s_list.push_back(s_new);
      s_old = s_new;
      q_old = q_new;
      w_old = w_new;
      d_trial = d;
    }
    s_list.push_back(s_to);
    return s_list;
  };

  std::vector<double> s_all = section(0.0, s_mid, 1.0);
  if (s_mid < locus.length()) {
    std::vector<double> back = section(locus.length(), s_mid, -1.0);
    for (std::size_t i = back.size() - 1; i-- > 0;) s_all.push_back(back[i]);  // reversed, junction once
  }
  ThesisBisection out;
  const Eigen::Index n = static_cast<Eigen::Index>(s_all.size());
  MonoTrajectory& tr = out.trajectory;
  tr.t_s.resize(n);
  tr.s_m.resize(n);
  tr.q.resize(n, 2);
  tr.p.resize(n, 2);
  for (Eigen::Index k = 0; k < n; ++k) {
    tr.t_s(k) = static_cast<double>(k) * Ts;
    tr.s_m(k) = s_all[static_cast<std::size_t>(k)];
    const Eigen::Vector2d p = locus.position(tr.s_m(k)) + shift;
    tr.p.row(k) = p.transpose();
    tr.q.row(k) = arm.ik_checked(p, "locus drawn by the single arm").transpose();
  }
  tr.duration_s = tr.t_s(n - 1);
  tr.max_joint_accel = sampled_accel_max(tr.q, Ts);
  long above = 0, total = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    for (int j = 0; j < 2; ++j) {
      const double prev = k > 0 ? tr.q(k - 1, j) : tr.q(0, j), next = k + 1 < n ? tr.q(k + 1, j) : tr.q(n - 1, j);
      const double r = std::abs(next - 2 * tr.q(k, j) + prev) / (Ts * Ts) / a;
      out.max_ratio = std::max(out.max_ratio, r);
      above += r > 1.0 ? 1 : 0;
      ++total;
    }
  }
  for (Eigen::Index k = 1; k < n; ++k)
    tr.max_speed_m_s = std::max(tr.max_speed_m_s, (tr.p.row(k) - tr.p.row(k - 1)).norm() / Ts);
  out.fraction_above = static_cast<double>(above) / static_cast<double>(std::max<long>(total, 1));
  out.steps = static_cast<long>(n);
  return out;
}

}  // namespace servotraj
