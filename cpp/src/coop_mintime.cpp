#include "servotraj/coop_mintime.hpp"

#include <Eigen/LU>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/interrupt.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/phase_plane.hpp"

namespace servotraj {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Warp of the basis coordinate theta onto sigma = s / L, sigma = (1 - w) theta + w (3 theta^2 -
// 2 theta^3): uniform in theta is denser near both ends, where the motion is slow in s.
double theta_of(double sg, double w, double& th_s, double& th_ss) {
  double th = sg;
  for (int it = 0; it < 30; ++it) {  // Newton; sigma(theta) is monotone for w < 1
    const double f = (1 - w) * th + w * (3 * th * th - 2 * th * th * th) - sg;
    th -= f / ((1 - w) + w * 6 * th * (1 - th));
  }
  const double d1 = (1 - w) + w * 6 * th * (1 - th), d2 = w * (6 - 12 * th);
  th_s = 1 / d1;
  th_ss = -d2 / (d1 * d1 * d1);
  return th;
}

// The split's basis at sigma = s / L and its derivatives in s: phi_0 = sigma carries the end
// point, phi_k = sin(k pi theta(sigma)) (zero at both ends) shape the way there. Nested: the
// first k functions of a larger basis are the basis of size k, so a search can grow it.
//
// After the K sines come M local functions: uniform quadratic B-splines in theta on M + 2 intervals,
// each zero with its slope at both ends. Their second derivative is piecewise constant, as the
// minimum-time split's is where the joints' accelerations switch between their bounds; the sines
// alone reach it only with Gibbs ripples (about 2 % of the default pair's time).
void basis_at(double s, double L, int K, int M, double* phi, double* phi_s, double* phi_ss) {
  const double sg = std::clamp(s / L, 0.0, 1.0);
  constexpr double warp = 0.5;
  phi[0] = sg;
  phi_s[0] = 1 / L;
  phi_ss[0] = 0.0;
  double th_s = 1, th_ss = 0;
  const double th = theta_of(sg, warp, th_s, th_ss);
  for (int k = 1; k < K; ++k) {
    const double w = k * 3.14159265358979323846;
    phi[k] = std::sin(w * th);
    phi_s[k] = w * std::cos(w * th) * th_s / L;
    phi_ss[k] = (-w * w * std::sin(w * th) * th_s * th_s + w * std::cos(w * th) * th_ss) / (L * L);
  }
  const double dl = 1.0 / (M + 2);
  for (int j = 0; j < M; ++j) {
    const double t = th / dl - j;  // the B-spline's own coordinate, support [0, 3)
    double b = 0, b1 = 0, b2 = 0;
    if (t >= 0 && t < 1) {
      b = 0.5 * t * t, b1 = t, b2 = 1;
    } else if (t >= 1 && t < 2) {
      b = 0.5 * (-2 * t * t + 6 * t - 3), b1 = -2 * t + 3, b2 = -2;
    } else if (t >= 2 && t < 3) {
      b = 0.5 * (3 - t) * (3 - t), b1 = t - 3, b2 = 1;
    }
    phi[K + j] = b;
    phi_s[K + j] = b1 / dl * th_s / L;
    phi_ss[K + j] = (b2 / (dl * dl) * th_s * th_s + b1 / dl * th_ss) / (L * L);
  }
}

// The locus displacement d(s) = locus(s) - locus(0) and its path derivatives, seen from one side.
struct Side {
  Eigen::Vector2d d_s{0, 0}, d_ss{0, 0};
};

// What does not depend on the split: the grid, the locus at each node, the basis functions.
struct Geometry {
  std::vector<double> s;               // nodes (m)
  std::vector<Eigen::Vector2d> d;      // d(s) at each node (m)
  std::vector<Side> left, right;       // derivatives of d from the interval before / after the node
  Eigen::MatrixXd phi, phi_s, phi_ss;  // basis and its s-derivatives, node x basis
  std::vector<char> corner;            // passed at rest
  std::vector<Eigen::Vector2d> d_mid;  // d at each interval's midpoint (the polish's rows there)
  std::vector<Side> mid;               // derivatives of d at each interval's midpoint
};

Geometry make_geometry(const Locus& locus, int intervals, int sines, int local) {
  const int basis = sines + local;
  Geometry g;
  const double L = locus.length();
  for (std::size_t i = 0; i < locus.segment_count(); ++i) {
    const double a = locus.segment_start(i), b = locus.segment_start(i + 1);
    // At least two intervals per segment: a segment between two stops needs a node to speed up on.
    const int n = std::max(2, static_cast<int>(std::lround(intervals * (b - a) / L)));
    for (int k = 0; k < n; ++k) g.s.push_back(a + (b - a) * k / n);
  }
  g.s.push_back(L);
  const std::size_t n = g.s.size();
  const double eps = 1e-9 * L;
  const Eigen::Vector2d x0 = locus.start();
  auto side = [&](double s) {
    Side r;
    const Eigen::Vector2d t = locus.tangent(s);
    r.d_s = t;
    r.d_ss = locus.curvature(s) * Eigen::Vector2d(-t.y(), t.x());  // kappa times the left normal
    return r;
  };
  g.phi.resize(n, basis);
  g.phi_s.resize(n, basis);
  g.phi_ss.resize(n, basis);
  g.corner.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = g.s[i];
    g.d.push_back(locus.position(s) - x0);
    g.left.push_back(side(std::max(0.0, s - eps)));
    g.right.push_back(side(std::min(L, s + eps)));
    std::vector<double> f(basis), fs(basis), fss(basis);
    basis_at(s, L, sines, local, f.data(), fs.data(), fss.data());
    for (int k = 0; k < basis; ++k) {
      const Eigen::Index r = static_cast<Eigen::Index>(i);
      g.phi(r, k) = f[k];
      g.phi_s(r, k) = fs[k];
      g.phi_ss(r, k) = fss[k];
    }
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double sm = 0.5 * (g.s[i] + g.s[i + 1]);
    g.d_mid.push_back(locus.position(sm) - x0);
    g.mid.push_back(side(sm));
  }
  for (double c : locus.corners()) {
    const auto it = std::lower_bound(g.s.begin(), g.s.end(), c - 1e-12 * L);
    if (it != g.s.end()) g.corner[static_cast<std::size_t>(it - g.s.begin())] = 1;
  }
  return g;
}

// The split: D(s) = -lambda d(s) + sum_k c_k phi_k(s).
struct Split {
  double lambda = 0.0;
  Eigen::MatrixXd c;  // basis x 2
};

Split split_from(const Eigen::VectorXd& p, int basis) {
  Split sp;
  sp.lambda = p(0);
  sp.c.resize(basis, 2);
  for (int k = 0; k < basis; ++k) sp.c.row(k) << p(1 + 2 * k), p(2 + 2 * k);
  return sp;
}

// Scaled bounds the phase plane plans with.
struct Bounds {
  Eigen::Vector4d accel, vel;  // alpha_a, beta_a, alpha_b, beta_b
  double x_rel = kInf;         // relative speed cap squared
};

// Path derivatives of one arm's joints at the common-frame point pc, for an end-effector path with
// derivatives p_s, p_ss: joint_path_derivatives with sin and cos of alpha and alpha + beta taken
// from the IK triangle (3.14) algebraically instead of through atan2 and back, since the search
// needs the rows only, not the angles. False when pc is out of reach; sin_beta is returned for
// the singularity margin.
bool node_kinematics(const ArmParams& p, const Eigen::Vector2d& pc, const Eigen::Vector2d& p_s,
                     const Eigen::Vector2d& p_ss, Eigen::Vector2d& q_s, Eigen::Vector2d& q_ss, double& sin_beta) {
  const double sgn = p.mirrored ? -1.0 : 1.0;  // the mirrored arm's x axis is the common -X (3.1)
  const double x = sgn * (pc.x() - p.base_m.x()), y = pc.y() - p.base_m.y();
  const double l2 = p.l2_m, l3 = p.l3_m, r2 = x * x + y * y;
  const double c = (r2 - l2 * l2 - l3 * l3) / (2 * l2 * l3);  // (3.14), cos(beta)
  if (!(c >= -1.0 && c <= 1.0) || !(r2 > 0)) return false;
  const double s = (p.elbow == Elbow::Positive ? 1.0 : -1.0) * std::sqrt(1.0 - c * c);
  sin_beta = s;
  // alpha = phi - psi, phi = atan2(x, y), psi = atan2(l3 s, l2 + l3 c), both on the circle of radius r.
  const double r = std::sqrt(r2), sphi = x / r, cphi = y / r, spsi = l3 * s / r, cpsi = (l2 + l3 * c) / r;
  const double sa = sphi * cpsi - cphi * spsi, ca = cphi * cpsi + sphi * spsi;
  const double sab = sa * c + ca * s, cab = ca * c - sa * s;
  const Eigen::Vector2d ps_loc(sgn * p_s.x(), p_s.y()), pss_loc(sgn * p_ss.x(), p_ss.y());
  // d(x, y)/d(alpha, beta) of (3.12) in the arm's own frame, inverted in closed form.
  const double j11 = l2 * ca + l3 * cab, j12 = l3 * cab, j21 = -l2 * sa - l3 * sab, j22 = -l3 * sab;
  const double det = j11 * j22 - j12 * j21;
  if (!(std::abs(det) > 0)) return false;
  auto solve = [&](const Eigen::Vector2d& b) {
    return Eigen::Vector2d((j22 * b.x() - j12 * b.y()) / det, (-j21 * b.x() + j11 * b.y()) / det);
  };
  q_s = solve(ps_loc);
  // p_ss = J q_ss + h(q, q_s): h is (3.12)'s second derivative at q_ss = 0.
  const double wa = q_s.x(), wab = q_s.x() + q_s.y();
  const Eigen::Vector2d h(-l2 * sa * wa * wa - l3 * sab * wab * wab, -l2 * ca * wa * wa - l3 * cab * wab * wab);
  q_ss = solve(pss_loc - h);
  return true;
}

// Largest x = s'^2 at which some u = s'' meets every row with its bounds scaled by `scale`, for
// rows |a u + b x| <= c (c > 0, as node_bounds makes them): each row leaves u in [m x - r, m x + r]
// (m = -b / a, r = c / |a|), intervals on a line meet when every pair does, and a pair stops
// meeting at x = (r_j + r_k) / |m_j - m_k|. PhaseBounds::max_squared_speed's vertex enumeration
// in closed form, for these rows.
double symmetric_max_squared_speed(const PhaseBounds& b, double scale) {
  double v[1 + PhaseBounds::kMaxRows * (PhaseBounds::kMaxRows + 1) / 2];
  int nv = 0;
  v[nv++] = b.x_max;
  double m[PhaseBounds::kMaxRows], r[PhaseBounds::kMaxRows];
  int n = 0;
  for (int j = 0; j < b.n; ++j) {
    const PhaseRow& w = b.rows[j];
    const double c = w.hi * scale;
    if (std::abs(w.a) < 1e-14) {  // a row on x alone
      if (std::abs(w.b) > 0) v[nv++] = c / std::abs(w.b);
      continue;
    }
    m[n] = -w.b / w.a;
    r[n] = c / std::abs(w.a);
    ++n;
  }
  for (int j = 0; j < n; ++j)
    for (int k = j + 1; k < n; ++k) {
      const double dm = std::abs(m[j] - m[k]);
      if (dm > 0) v[nv++] = (r[j] + r[k]) / dm;
    }
  double best = v[0];
  for (int i = 1; i < nv; ++i) best = std::min(best, v[i]);
  return best;
}

// Joint rows and caps of both arms at one node and side; false when an arm cannot reach or is
// too close to a singularity (`why` says which).
bool node_bounds(const Arm& arm_a, const Arm& arm_b, const CoopMinTimeInput& in, const Bounds& bd,
                 const Eigen::Vector2d& pa, const Eigen::Vector2d& pb, const Eigen::Vector2d& pa_s,
                 const Eigen::Vector2d& pa_ss, const Eigen::Vector2d& pb_s, const Eigen::Vector2d& pb_ss,
                 PhaseBounds& out, std::string* why) {
  out = PhaseBounds{};
  out.cap(bd.x_rel);
  const Arm* arms[2] = {&arm_a, &arm_b};
  const Eigen::Vector2d* p[2] = {&pa, &pb};
  const Eigen::Vector2d* ps[2] = {&pa_s, &pb_s};
  const Eigen::Vector2d* pss[2] = {&pa_ss, &pb_ss};
  for (int r = 0; r < 2; ++r) {
    Eigen::Vector2d qs, qss;
    double sin_beta = 0.0;
    if (!node_kinematics(arms[r]->params(), *p[r], *ps[r], *pss[r], qs, qss, sin_beta)) {
      if (why) *why = std::string(r == 0 ? "robot A" : "robot B") + " cannot reach it";
      return false;
    }
    if (std::abs(sin_beta) < in.min_sin_beta) {
      if (why) *why = std::string(r == 0 ? "robot A" : "robot B") + " is within min_sin_beta of a singularity";
      return false;
    }
    for (int j = 0; j < 2; ++j) {
      const double a = bd.accel(2 * r + j), v = bd.vel(2 * r + j);
      out.add({qs(j), qss(j), -a, a});  // |q_s s'' + q_ss s'^2| <= a: joint acceleration along the path
      if (std::abs(qs(j)) > 0 && std::isfinite(v)) out.cap((v / qs(j)) * (v / qs(j)));  // |q_s| s' <= v
    }
  }
  return true;
}

// The speed limit is taken with the accelerations at this fraction of their bounds, so that where
// the profile runs along it some s'' remains admissible (on the exact limit only one is, and the
// grid misses it). 0.999: a wider margin costs time wherever the profile rides the limit (0.97
// cost 1 % of the default pair's time); none at all stalls the passes on coarse grids.
constexpr double kCapMargin = 0.999;

// The split's own part at node i: Dc = sum_k c_k phi_k and its s-derivatives (the -lambda d term
// is added by node_rows, from the side of the node it looks at).
struct NodeSplit {
  Eigen::Vector2d D{0, 0}, Ds{0, 0}, Dss{0, 0};
  double lambda = 0.0;
};

NodeSplit node_split(const Geometry& g, std::size_t i, const Split& sp) {
  NodeSplit z;
  z.lambda = sp.lambda;
  const Eigen::Index r = static_cast<Eigen::Index>(i);
  for (Eigen::Index k = 0; k < sp.c.rows(); ++k) {
    const Eigen::Vector2d ck(sp.c(k, 0), sp.c(k, 1));
    z.D += g.phi(r, k) * ck;
    z.Ds += g.phi_s(r, k) * ck;
    z.Dss += g.phi_ss(r, k) * ck;
  }
  return z;
}

// Rows (seen from the interval after node i) and speed cap of node i for the split part z; false
// (with `why`) when an arm cannot reach it or is too close to a singularity.
bool node_rows(const Geometry& g, std::size_t i, const Arm& arm_a, const Arm& arm_b, const CoopMinTimeInput& in,
               const Bounds& bd, const NodeSplit& z, PhaseBounds& rows, double& cap, std::string* why) {
  const Eigen::Vector2d D = z.D - z.lambda * g.d[i];
  const Eigen::Vector2d pb = in.start_m + D, pa = pb + g.d[i];
  const Side& R = g.right[i];
  const Side& Lf = g.left[i];
  const Eigen::Vector2d pb_s = z.Ds - z.lambda * R.d_s, pb_ss = z.Dss - z.lambda * R.d_ss;
  if (!node_bounds(arm_a, arm_b, in, bd, pa, pb, pb_s + R.d_s, pb_ss + R.d_ss, pb_s, pb_ss, rows, why)) {
    if (why) *why += " at s = " + std::to_string(g.s[i]) + " m";
    return false;
  }
  // The speed limit is taken with a margin on the accelerations, so that where the profile runs
  // along it some s'' remains admissible (on the exact limit only one is, and the grid misses it).
  cap = symmetric_max_squared_speed(rows, kCapMargin);
  const bool joint = (Lf.d_s - R.d_s).squaredNorm() + (Lf.d_ss - R.d_ss).squaredNorm() > 0;
  if (joint) {  // a segment joint: the interval before sees the other segment's geometry
    PhaseBounds left;
    const Eigen::Vector2d lb_s = z.Ds - z.lambda * Lf.d_s, lb_ss = z.Dss - z.lambda * Lf.d_ss;
    if (node_bounds(arm_a, arm_b, in, bd, pa, pb, lb_s + Lf.d_s, lb_ss + Lf.d_ss, lb_s, lb_ss, left, nullptr))
      cap = std::min(cap, symmetric_max_squared_speed(left, kCapMargin));
  }
  if (g.corner[i] || i == 0 || i + 1 == g.s.size()) cap = 0.0;
  return true;
}

// The phase-plane grid and bounds of one split; false (with `why`) when it leaves a workspace.
bool build_phase(const Geometry& g, const Arm& arm_a, const Arm& arm_b, const CoopMinTimeInput& in, const Bounds& bd,
                 const Split& sp, PhaseGrid& grid, std::vector<PhaseBounds>& rows, std::string* why,
                 const std::vector<NodeSplit>* given = nullptr) {
  const std::size_t n = g.s.size();
  grid.s = g.s;
  grid.h.clear();
  grid.x_cap.assign(n, 0.0);
  rows.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    if (!node_rows(g, i, arm_a, arm_b, in, bd, given ? (*given)[i] : node_split(g, i, sp), rows[i], grid.x_cap[i], why))
      return false;
  return true;
}

// PhaseBounds::accel_range's upper end at x, and its slope in x (the row that sets it).
double accel_hi(const PhaseBounds& b, double x, double& slope) {
  double hi = kInf;
  slope = 0.0;
  for (int j = 0; j < b.n; ++j) {
    const PhaseRow& r = b.rows[j];
    if (std::abs(r.a) < 1e-14) continue;
    const double v = ((r.a > 0 ? r.hi : r.lo) - r.b * x) / r.a;
    if (v < hi) {
      hi = v;
      slope = -r.b / r.a;
    }
  }
  return hi;
}

// PhaseBounds::backward_bound clipped by the cap, as the Exact backward pass takes it, and its
// slope in x_next.
double backward_step(const PhaseBounds& b, double h, double x_next, double cap, double& slope_next) {
  double best = cap;
  slope_next = 0.0;
  for (int j = 0; j < b.n; ++j) {
    const PhaseRow& r = b.rows[j];
    if (std::abs(r.a) < 1e-14) continue;
    const double m = -r.b / r.a, c = (r.a > 0 ? r.lo : r.hi) / r.a;
    const double slope = 1.0 + 2.0 * h * m;
    if (slope > 0) {
      const double v = (x_next - 2.0 * h * c) / slope;
      if (v < best) {
        best = v;
        slope_next = 1.0 / slope;
      }
    }
  }
  if (best <= 0.0) {
    slope_next = 0.0;
    return 0.0;
  }
  return best;
}

// The final plan's passes also hold the rows at each interval's end (node i + 1), with x linear in s
// on the interval: where a joint turns (q_s = 0) the rows at the start barely bound s'', and an
// interval's s'' taken from them alone can exceed the bound a node later, which the samples show.
// Largest u on interval i from the rows at its end: lo <= a u + b (x_i + 2 h u) <= hi.
double end_accel_hi(const PhaseBounds& b, double h, double x_i) {
  double hi = kInf;
  for (int j = 0; j < b.n; ++j) {
    const PhaseRow& r = b.rows[j];
    const double a = r.a + 2.0 * h * r.b;
    if (std::abs(a) < 1e-14) continue;
    hi = std::min(hi, ((a > 0 ? r.hi : r.lo) - r.b * x_i) / a);
  }
  return hi;
}

// Largest x_i from which the interval can reach x_next with an s'' the rows at its end admit at x_next.
double end_backward(const PhaseBounds& b, double h, double x_next) {
  double lo = -kInf;
  for (int j = 0; j < b.n; ++j) {
    const PhaseRow& r = b.rows[j];
    if (std::abs(r.a) < 1e-14) continue;
    lo = std::max(lo, std::min((r.lo - r.b * x_next) / r.a, (r.hi - r.b * x_next) / r.a));
  }
  return std::isfinite(lo) ? x_next - 2.0 * h * lo : kInf;
}

// Minimum time of one split on `g` and its gradient in (lambda, c): solve_phase_plane's Exact
// passes written out, then reverse mode through them. The rows' dependence on the split is local
// (node i's rows see D, D_s, D_ss at node i only), so it is differentiated node by node with
// forward differences of node_rows; a gradient costs about 8 solves instead of 1 + 2 K. inf
// (gradient untouched) when the split is not reachable or the passes stall.
double split_time_gradient(const Geometry& g, const Arm& arm_a, const Arm& arm_b, const CoopMinTimeInput& in,
                           const Bounds& bd, const Split& sp, Eigen::VectorXd* grad,
                           std::vector<double>* profile = nullptr, bool both_ends = false,
                           const std::vector<NodeSplit>* given = nullptr) {
  check_interrupt();                     // Ctrl-C (interrupt.hpp)
  const std::size_t n = g.s.size() - 1;  // intervals
  std::vector<PhaseBounds> rows(n + 1);
  std::vector<double> cap(n + 1), beta(n + 1, 0.0), x(n + 1, 0.0), dbeta(n + 1, 0.0), dx_prev(n + 1, 0.0);
  std::vector<char> clamped_beta(n + 1, 0);
  std::vector<NodeSplit> z(n + 1);
  for (std::size_t i = 0; i <= n; ++i) {
    z[i] = given ? (*given)[i] : node_split(g, i, sp);
    if (!node_rows(g, i, arm_a, arm_b, in, bd, z[i], rows[i], cap[i], nullptr)) return kInf;
  }
  for (std::size_t i = n; i-- > 0;) {
    beta[i] = std::min(cap[i], backward_step(rows[i], g.s[i + 1] - g.s[i], beta[i + 1], cap[i], dbeta[i]));
    if (both_ends)
      beta[i] = std::min(beta[i], std::max(0.0, end_backward(rows[i + 1], g.s[i + 1] - g.s[i], beta[i + 1])));
  }
  double T = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double h = g.s[i + 1] - g.s[i];
    double slope = 0.0;
    double hi = accel_hi(rows[i], x[i], slope);
    if (both_ends) hi = std::min(hi, end_accel_hi(rows[i + 1], h, x[i]));
    const double up = x[i] + 2.0 * h * hi;
    if (up >= beta[i + 1]) {
      x[i + 1] = beta[i + 1];
      clamped_beta[i + 1] = 1;
    } else if (up <= 0.0) {
      x[i + 1] = 0.0;
    } else {
      x[i + 1] = up;
      dx_prev[i + 1] = 1.0 + 2.0 * h * slope;
    }
    const double vsum = std::sqrt(x[i]) + std::sqrt(x[i + 1]);
    if (!(vsum > 0)) return kInf;
    T += 2.0 * h / vsum;
  }
  if (profile) *profile = x;
  if (!grad) return T;
  // Reverse mode: adjoints of x (forward pass, reversed) and beta (backward pass, reversed).
  std::vector<double> ax(n + 1, 0.0), ab(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double h = g.s[i + 1] - g.s[i], vi = std::sqrt(x[i]), vj = std::sqrt(x[i + 1]);
    const double w = -2.0 * h / ((vi + vj) * (vi + vj));  // dT/d(v_i + v_j); dv/dx = 1 / (2 v)
    if (vi > 0) ax[i] += w / (2 * vi);
    if (vj > 0) ax[i + 1] += w / (2 * vj);
  }
  for (std::size_t i = n; i-- > 0;) {
    if (clamped_beta[i + 1]) {
      ab[i + 1] += ax[i + 1];
    } else {
      ax[i] += ax[i + 1] * dx_prev[i + 1];
    }
  }
  for (std::size_t i = 0; i < n; ++i) ab[i + 1] += ab[i] * dbeta[i];
  // Node by node: node i's rows set beta[i] (from beta[i + 1]) and x[i + 1] (from x[i]).
  const int K = static_cast<int>(sp.c.rows());
  grad->setZero(1 + 2 * K);
  PhaseBounds rp;
  for (std::size_t i = 0; i < n; ++i) {
    const bool unclamped = !clamped_beta[i + 1] && x[i + 1] > 0;
    if (ab[i] == 0.0 && !(unclamped && ax[i + 1] != 0.0)) continue;
    const double h = g.s[i + 1] - g.s[i];
    auto local = [&](const NodeSplit& zz) {  // d(T) to first order for node i's rows at zz
      double c = 0.0, dummy = 0.0;
      if (!node_rows(g, i, arm_a, arm_b, in, bd, zz, rp, c, nullptr)) return 0.0;
      double out = 0.0;
      if (ab[i] != 0.0) out += ab[i] * (std::min(c, backward_step(rp, h, beta[i + 1], c, dummy)) - beta[i]);
      if (unclamped && ax[i + 1] != 0.0) {
        const double up = std::clamp(x[i] + 2.0 * h * accel_hi(rp, x[i], dummy), 0.0, beta[i + 1]);
        out += ax[i + 1] * (up - x[i + 1]);
      }
      return out;
    };
    double gz[7];
    const double eD = 1e-8, eDs = 1e-7, eDss = 1e-7 / (g.s.back() > 0 ? g.s.back() : 1.0), eL = 1e-7;
    for (int m = 0; m < 7; ++m) {
      NodeSplit zz = z[i];
      double e = 0.0;
      if (m < 2)
        zz.D(m) += (e = eD);
      else if (m < 4)
        zz.Ds(m - 2) += (e = eDs);
      else if (m < 6)
        zz.Dss(m - 4) += (e = eDss);
      else
        zz.lambda += (e = eL);
      gz[m] = local(zz) / e;
    }
    const Eigen::Index r = static_cast<Eigen::Index>(i);
    (*grad)(0) += gz[6];
    for (int k = 0; k < K; ++k)
      for (int c = 0; c < 2; ++c)
        (*grad)(1 + 2 * k + c) += gz[c] * g.phi(r, k) + gz[2 + c] * g.phi_s(r, k) + gz[4 + c] * g.phi_ss(r, k);
  }
  return T;
}

// Minimum time of one split on `g`, inf when it is not reachable or the passes stall.
double split_time(const Geometry& g, const Arm& arm_a, const Arm& arm_b, const CoopMinTimeInput& in, const Bounds& bd,
                  const Split& sp, std::string* why = nullptr, PhaseProfile* profile = nullptr,
                  const std::vector<NodeSplit>* given = nullptr) {
  check_interrupt();  // Ctrl-C (interrupt.hpp)
  PhaseGrid grid;
  std::vector<PhaseBounds> rows;
  if (!build_phase(g, arm_a, arm_b, in, bd, sp, grid, rows, why, given)) return kInf;
  const BoundsAt at = [&](std::size_t i, PhaseBounds& b) { b = rows[i]; };
  try {
    PhaseProfile p = solve_phase_plane(grid, at, at, PassRule::Exact);
    const double t = p.duration_s;
    if (profile) *profile = std::move(p);
    return std::isfinite(t) ? t : kInf;
  } catch (const NoSolution& e) {
    if (why) *why = e.what();
    return kInf;
  }
}

// The search's objective: the time of a parameter vector and, when `grad` is given, its gradient.
using Objective = std::function<double(const Eigen::VectorXd&, Eigen::VectorXd*)>;

// Quasi-Newton (BFGS) with a backtracking line search on the adjoint gradients of
// split_time_gradient: the time is smooth between the kinks where the active joint changes, and
// BFGS crosses most of them. A value costs one evaluation of the budget, a value with its gradient two.
Eigen::VectorXd bfgs_search(const Objective& f, Eigen::VectorXd x, double& fx, const Eigen::VectorXd& scale,
                            long budget, long& used) {
  const Eigen::Index n = x.size();
  // Work in scaled coordinates y = x / scale so that one unit is a comparable change everywhere.
  auto grad = [&](const Eigen::VectorXd& xx, double& fxx) {
    Eigen::VectorXd g;
    fxx = f(xx, &g);
    used += 2;
    if (!std::isfinite(fxx) || g.size() != n) return Eigen::VectorXd::Zero(n).eval();
    return g.cwiseProduct(scale).eval();  // per scaled unit
  };
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd g = grad(x, fx);
  double t0 = 0.1;
  while (used + 24 < budget) {
    Eigen::VectorXd d = -H * g;
    if (g.dot(d) >= 0) {
      H.setIdentity();
      d = -g;
    }
    const double dn = d.norm();
    if (dn == 0) break;
    double t = std::min(1.0, t0 / dn * 10);
    bool ok = false;
    Eigen::VectorXd xn;
    double fn = fx;
    for (int k = 0; k < 20 && used < budget; ++k) {
      xn = x + (t * d).cwiseProduct(scale);
      fn = f(xn, nullptr);
      ++used;
      if (fn < fx + 1e-4 * t * g.dot(d)) {
        ok = true;
        break;
      }
      t *= 0.3;
    }
    if (!ok) {
      if (H.isIdentity()) break;
      H.setIdentity();
      continue;
    }
    double fg = fn;
    const Eigen::VectorXd gn = grad(xn, fg);
    const Eigen::VectorXd sv = t * d, yv = gn - g;
    const double sy = sv.dot(yv);
    if (sy > 1e-12 * sv.norm() * yv.norm()) {
      const Eigen::VectorXd Hy = H * yv;
      H += ((sy + yv.dot(Hy)) / (sy * sy)) * (sv * sv.transpose()) - (Hy * sv.transpose() + sv * Hy.transpose()) / sy;
    }
    t0 = (t * d).norm();
    x = xn;
    fx = fn;
    g = gn;
  }
  return x;
}

// ---- Polish: the split and the time law solved together by direct transcription (issue 14) ----
//
// The minimum-time pair has three of its four joints on their acceleration bounds nearly everywhere
// (the pair has three degrees of freedom: s and the split), switching about 25 times along the S
// (bench/nlp_coop.py's solution). For a split given by a smooth basis the phase plane rides a vertex
// where two rows meet; a third row meeting them needs D_ss tuned pointwise, and the time is
// nonsmooth there, so BFGS on the basis stalls 2 % above the optimum. The polish takes the split's
// smooth part E(s) (D = -lambda d + E) as a quadratic spline on the polish grid (E, E_s at each
// node, E_ss constant on each interval: its switches are free) and the squared speeds x at the
// nodes as unknowns, with every joint row at both ends of each interval as an inequality, and
// minimises the phase-plane time sum 2 h / (sqrt(x_i) + sqrt(x_i+1)) by a feasible primal barrier
// method: Newton steps on the barrier function (the rows' second derivatives left out), the
// integration of the spline as linear equalities, a sparse KKT solve, and a backtracking line
// search that keeps every row strictly inside its bounds and both arms regular.

// A quadratic spline of the split's smooth part: E, E_s at the knots, E_ss on each interval.
struct SplineSplit {
  double lambda = 0.0;
  std::vector<double> s;              // knots (m)
  std::vector<Eigen::Vector2d> E, S;  // E, E_s at each knot
  std::vector<Eigen::Vector2d> G;     // E_ss on interval i (knots i, i + 1)
  NodeSplit at(double sq) const {     // E and its derivatives at sq, the interval to the right at a knot
    const std::size_t n = s.size() - 1;
    std::size_t i = static_cast<std::size_t>(std::upper_bound(s.begin(), s.end(), sq) - s.begin());
    i = std::min(n - 1, i == 0 ? 0 : i - 1);
    const double t = sq - s[i];
    NodeSplit z;
    z.lambda = lambda;
    z.D = E[i] + S[i] * t + 0.5 * G[i] * t * t;
    z.Ds = S[i] + G[i] * t;
    z.Dss = G[i];
    return z;
  }
};

// Joint path derivatives of both arms at node i, from the interval after it (right) or before it
// (left), and their derivatives in (E, E_s, E_ss) by forward differences.
struct NodeKin {
  double qs[4], qss[4];
  double dqs[4][6], dqss[4][6];
};

bool arm_rows_at(const Eigen::Vector2d& d, const Side& sd, const Arm& arm_a, const Arm& arm_b,
                 const CoopMinTimeInput& in, const NodeSplit& z, double* qs, double* qss) {
  const Eigen::Vector2d pb = in.start_m + z.D - z.lambda * d, pa = pb + d;
  const Eigen::Vector2d pb_s = z.Ds - z.lambda * sd.d_s, pb_ss = z.Dss - z.lambda * sd.d_ss;
  const Eigen::Vector2d pa_s = pb_s + sd.d_s, pa_ss = pb_ss + sd.d_ss;
  Eigen::Vector2d a_s, a_ss, b_s, b_ss;
  double sa = 0, sb = 0;
  if (!node_kinematics(arm_a.params(), pa, pa_s, pa_ss, a_s, a_ss, sa)) return false;
  if (!node_kinematics(arm_b.params(), pb, pb_s, pb_ss, b_s, b_ss, sb)) return false;
  if (std::abs(sa) < in.min_sin_beta || std::abs(sb) < in.min_sin_beta) return false;
  qs[0] = a_s.x(), qs[1] = a_s.y(), qs[2] = b_s.x(), qs[3] = b_s.y();
  qss[0] = a_ss.x(), qss[1] = a_ss.y(), qss[2] = b_ss.x(), qss[3] = b_ss.y();
  return true;
}

bool node_kin(const Eigen::Vector2d& d, const Side& sd, double L, const Arm& arm_a, const Arm& arm_b,
              const CoopMinTimeInput& in, const NodeSplit& z, NodeKin& k, bool derivatives) {
  if (!arm_rows_at(d, sd, arm_a, arm_b, in, z, k.qs, k.qss)) return false;
  if (!derivatives) return true;
  for (int m = 0; m < 6; ++m) {
    NodeSplit zz = z;
    const double e = m < 2 ? 1e-8 : (m < 4 ? 1e-7 : 1e-7 / L);
    if (m < 2)
      zz.D(m) += e;
    else if (m < 4)
      zz.Ds(m - 2) += e;
    else
      zz.Dss(m - 4) += e;
    double qs[4], qss[4];
    if (!arm_rows_at(d, sd, arm_a, arm_b, in, zz, qs, qss)) return false;
    for (int j = 0; j < 4; ++j) {
      k.dqs[j][m] = (qs[j] - k.qs[j]) / e;
      k.dqss[j][m] = (qss[j] - k.qss[j]) / e;
    }
  }
  return true;
}

struct PolishResult {
  SplineSplit split;
  std::vector<double> x;  // squared speeds at the polish grid's nodes
  double time_s = kInf;   // the polish grid's time of the result
  int iterations = 0;     // Newton steps taken
};

// Unknowns per node i, at 7 i: x, E (2), E_s (2), E_ss of the interval after it (2).
constexpr int kNodeVars = 7;

// Barrier value of the state w (inf when a row is not strictly inside its bounds or an arm leaves
// its workspace); with `grad`/`hess`, the gradient and the Gauss-Newton Hessian (triplets).
double polish_barrier(const Geometry& g, const Arm& arm_a, const Arm& arm_b, const CoopMinTimeInput& in,
                      const Bounds& bd, double lambda, const std::vector<char>& fixed_x, const Eigen::VectorXd& w,
                      double mu, Eigen::VectorXd* grad, std::vector<Eigen::Triplet<double>>* hess, double* time_out) {
  const std::size_t n = g.s.size() - 1;
  const bool deriv = grad != nullptr;
  if (deriv) grad->setZero(w.size());
  auto X = [&](std::size_t i) { return w(static_cast<Eigen::Index>(kNodeVars * i)); };
  auto zat = [&](std::size_t node, std::size_t interval) {
    NodeSplit z;
    z.lambda = lambda;
    const Eigen::Index b = static_cast<Eigen::Index>(kNodeVars * node),
                       c = static_cast<Eigen::Index>(kNodeVars * interval);
    z.D << w(b + 1), w(b + 2);
    z.Ds << w(b + 3), w(b + 4);
    z.Dss << w(c + 5), w(c + 6);
    return z;
  };
  // Accumulates -mu log(sigma) for one inequality sigma > 0 with its sparse gradient (idx, val).
  double phi = 0.0;
  int idx[16];
  double val[16];
  // The Hessian of interval i's terms involves nodes i and i + 1 only: summed in a dense block and
  // written once per interval.
  Eigen::Matrix<double, 2 * kNodeVars, 2 * kNodeVars> block;
  int base = 0;
  auto add_log = [&](double sigma, int nz) {
    if (!(sigma > 0)) return false;
    phi -= mu * std::log(sigma);
    if (deriv) {
      for (int a = 0; a < nz; ++a) (*grad)(idx[a]) -= mu * val[a] / sigma;
      const double wgt = mu / (sigma * sigma);
      for (int a = 0; a < nz; ++a)
        for (int b = 0; b < nz; ++b) block(idx[a] - base, idx[b] - base) += wgt * val[a] * val[b];
    }
    return true;
  };
  double T = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double h = g.s[i + 1] - g.s[i], xa = X(i), xb = X(i + 1);
    if (xa < 0 || xb < 0 || !(xa + xb > 0)) return kInf;
    block.setZero();
    base = static_cast<int>(kNodeVars * i);
    const double p = std::sqrt(xa), q = std::sqrt(xb), ps = p + q;
    T += 2 * h / ps;
    if (deriv) {  // d and d2 of 2 h / (sqrt(xa) + sqrt(xb)) in the free x's
      const Eigen::Index ia = static_cast<Eigen::Index>(kNodeVars * i), ib = ia + kNodeVars;
      const bool fa = !fixed_x[i], fb = !fixed_x[i + 1];
      if (fa) {
        (*grad)(ia) += -h / (ps * ps * p);
        block(0, 0) += h * (1 / (ps * ps * ps * p * p) + 0.5 / (ps * ps * p * p * p));
      }
      if (fb) {
        (*grad)(ib) += -h / (ps * ps * q);
        block(kNodeVars, kNodeVars) += h * (1 / (ps * ps * ps * q * q) + 0.5 / (ps * ps * q * q * q));
      }
      if (fa && fb) {
        const double c = h / (ps * ps * ps * p * q);
        block(0, kNodeVars) += c;
        block(kNodeVars, 0) += c;
      }
    }
    const double u = (xb - xa) / (2 * h);
    const double L = g.s.back() > 0 ? g.s.back() : 1.0, hm = 0.5 * h;
    // The rows at the interval's start (right of node i), end (left of node i + 1) and midpoint (the
    // spline and x between them, so the plan between the nodes does not leave its bounds).
    for (int side = 0; side < 3; ++side) {
      const std::size_t node = i + (side == 1 ? 1 : 0);
      NodeKin k;
      NodeSplit z = zat(node, i);
      if (side == 2) {
        z.D += z.Ds * hm + 0.5 * z.Dss * hm * hm;
        z.Ds += z.Dss * hm;
      }
      const Eigen::Vector2d& dd = side == 2 ? g.d_mid[i] : g.d[node];
      const Side& sd = side == 0 ? g.right[node] : (side == 1 ? g.left[node] : g.mid[i]);
      if (!node_kin(dd, sd, L, arm_a, arm_b, in, z, k, deriv)) return kInf;
      const double xs = side == 0 ? xa : (side == 1 ? xb : 0.5 * (xa + xb));
      const double wa = side == 0 ? 1.0 : (side == 1 ? 0.0 : 0.5);  // d xs / d xa
      const int ia = static_cast<int>(kNodeVars * i), ib = ia + kNodeVars, in0 = static_cast<int>(kNodeVars * node);
      for (int j = 0; j < 4; ++j) {
        const double r = k.qs[j] * u + k.qss[j] * xs, a = bd.accel(j);
        int nz = 0;
        if (deriv) {
          double dy[6];
          for (int m = 0; m < 6; ++m) dy[m] = k.dqs[j][m] * u + k.dqss[j][m] * xs;
          if (side == 2) {  // chain through E(mid) = E + S hm + G hm^2 / 2, S(mid) = S + G hm
            for (int m = 0; m < 2; ++m) {
              dy[4 + m] += dy[2 + m] * hm + dy[m] * 0.5 * hm * hm;
              dy[2 + m] += dy[m] * hm;
            }
          }
          idx[nz] = ia, val[nz++] = -k.qs[j] / (2 * h) + wa * k.qss[j];
          idx[nz] = ib, val[nz++] = k.qs[j] / (2 * h) + (1.0 - wa) * k.qss[j];
          for (int m = 0; m < 4; ++m) idx[nz] = in0 + 1 + m, val[nz++] = dy[m];
          for (int m = 4; m < 6; ++m) idx[nz] = ia + 1 + m, val[nz++] = dy[m];  // E_ss of interval i
        }
        const double sp = a - r, sm = a + r;  // both sides of the row: gradients -dr and +dr
        if (!(sp > 0 && sm > 0)) return kInf;
        phi -= mu * (std::log(sp) + std::log(sm));
        if (deriv) {
          for (int c = 0; c < nz; ++c) (*grad)(idx[c]) += mu * val[c] * (1 / sp - 1 / sm);
          const double wgt = mu * (1 / (sp * sp) + 1 / (sm * sm));
          for (int c = 0; c < nz; ++c)
            for (int e = 0; e < nz; ++e) block(idx[c] - base, idx[e] - base) += wgt * val[c] * val[e];
        }
        if (side == 0 && std::isfinite(bd.vel(j)) && !fixed_x[i]) {  // q_s^2 x <= v^2 at node i
          const double v = bd.vel(j);
          nz = 0;
          if (deriv) {
            idx[nz] = ia, val[nz++] = -k.qs[j] * k.qs[j];
            for (int m = 0; m < 4; ++m) idx[nz] = in0 + 1 + m, val[nz++] = -2 * k.qs[j] * k.dqs[j][m] * xa;
          }
          if (!add_log(v * v - k.qs[j] * k.qs[j] * xa, nz)) return kInf;
        }
      }
    }
    if (!fixed_x[i]) {
      idx[0] = static_cast<int>(kNodeVars * i);
      val[0] = 1.0;
      if (!add_log(xa, 1)) return kInf;
      if (std::isfinite(bd.x_rel)) {
        val[0] = -1.0;
        if (!add_log(bd.x_rel - xa, 1)) return kInf;
      }
    }
    if (deriv)
      for (int a = 0; a < 2 * kNodeVars; ++a)
        for (int b = 0; b < 2 * kNodeVars; ++b)
          if (block(a, b) != 0.0) hess->emplace_back(base + a, base + b, block(a, b));
  }
  if (time_out) *time_out = T;
  return T + phi;
}

// The polish from the split sp (basis form) on the grid g; kInf time when it cannot start (the
// split's own profile is not strictly inside the rows) or fails to improve.
PolishResult polish_split(const Geometry& g, const Arm& arm_a, const Arm& arm_b, const CoopMinTimeInput& in,
                          const Bounds& bd, const Split& sp, int max_iterations) {
  PolishResult res;
  const std::size_t n = g.s.size() - 1;
  const Eigen::Index nv = static_cast<Eigen::Index>(kNodeVars * (n + 1));
  // The start: E, E_s of the basis split at the nodes, E_ss the slope of E_s over each interval, E
  // integrated from it (so the equalities hold), x the exact passes' profile of that spline, scaled
  // into the rows' interior.
  SplineSplit sps;
  sps.lambda = sp.lambda;
  sps.s = g.s;
  sps.E.resize(n + 1);
  sps.S.resize(n + 1);
  sps.G.assign(n, Eigen::Vector2d::Zero());
  for (std::size_t i = 0; i <= n; ++i) {
    const NodeSplit z = node_split(g, i, sp);
    sps.S[i] = z.Ds;
  }
  sps.E[0] = node_split(g, 0, sp).D;
  for (std::size_t i = 0; i < n; ++i) {
    const double h = g.s[i + 1] - g.s[i];
    sps.G[i] = (sps.S[i + 1] - sps.S[i]) / h;
    sps.E[i + 1] = sps.E[i] + h * sps.S[i] + 0.5 * h * h * sps.G[i];
  }
  std::vector<NodeSplit> zs(n + 1);
  for (std::size_t i = 0; i <= n; ++i) zs[i] = sps.at(g.s[i]);
  std::vector<double> x0;
  const double T0 = split_time_gradient(g, arm_a, arm_b, in, bd, sp, nullptr, &x0, true, &zs);
  if (!std::isfinite(T0)) return res;
  std::vector<char> fixed_x(n + 1, 0);
  fixed_x[0] = fixed_x[n] = 1;
  for (std::size_t i = 0; i <= n; ++i)
    if (g.corner[i] || !(x0[i] > 0)) fixed_x[i] = 1;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(nv);
  auto start_at = [&](double interior) {  // x scaled by `interior`: every row's value scales with it
    for (std::size_t i = 0; i <= n; ++i) {
      const Eigen::Index b = static_cast<Eigen::Index>(kNodeVars * i);
      w(b) = fixed_x[i] ? 0.0 : interior * x0[i];
      w.segment<2>(b + 1) = sps.E[i];
      w.segment<2>(b + 3) = sps.S[i];
      if (i < n) w.segment<2>(b + 5) = sps.G[i];
    }
  };
  // The passes' rows at an interval's end are those of the next node (the next interval's E_ss, the
  // other segment at a joint), the polish's those of the interval itself: shrink until inside both.
  // The midpoints' rows are not the passes': the largest scale inside them all, then one step further
  // in, so that no row starts on its bound.
  bool inside = false;
  double interior = 0.97;
  for (int k = 0; k < 40 && !inside; ++k, interior *= 0.97) {
    start_at(interior);
    double ft = 0.0;
    inside = std::isfinite(polish_barrier(g, arm_a, arm_b, in, bd, sp.lambda, fixed_x, w, 1.0, nullptr, nullptr, &ft));
  }
  if (inside) start_at(interior);  // interior is one step past the first scale inside
  if (!inside) return res;
  // Linear equalities A w = A w_start: the spline's integration, the fixed x's, E(0), E_ss past the end.
  std::vector<Eigen::Triplet<double>> at;
  int rows = 0;
  auto fix = [&](Eigen::Index v) { at.emplace_back(rows++, v, 1.0); };
  for (std::size_t i = 0; i < n; ++i) {
    const double h = g.s[i + 1] - g.s[i];
    const int b = static_cast<int>(kNodeVars * i), c = b + kNodeVars;
    for (int d = 0; d < 2; ++d) {  // S(i+1) - S(i) - h G(i) = 0; E(i+1) - E(i) - h S(i) - h^2/2 G(i) = 0
      at.emplace_back(rows, c + 3 + d, 1.0), at.emplace_back(rows, b + 3 + d, -1.0),
          at.emplace_back(rows, b + 5 + d, -h);
      ++rows;
      at.emplace_back(rows, c + 1 + d, 1.0), at.emplace_back(rows, b + 1 + d, -1.0);
      at.emplace_back(rows, b + 3 + d, -h), at.emplace_back(rows, b + 5 + d, -0.5 * h * h);
      ++rows;
    }
  }
  for (std::size_t i = 0; i <= n; ++i)
    if (fixed_x[i]) fix(static_cast<Eigen::Index>(kNodeVars * i));
  fix(1), fix(2);
  fix(nv - 2), fix(nv - 1);
  // Scales of the unknowns for the proximal term that keeps the Newton matrix regular in the split's
  // directions that no row sees.
  double xs_max = 0.0, e_max = 1e-6;
  for (std::size_t i = 0; i <= n; ++i) xs_max = std::max(xs_max, w(static_cast<Eigen::Index>(kNodeVars * i)));
  for (std::size_t i = 0; i <= n; ++i) e_max = std::max(e_max, g.d[i].norm());
  const double L = g.s.back();
  const double scale[kNodeVars] = {xs_max, e_max, e_max, e_max / L, e_max / L, e_max / (L * L), e_max / (L * L)};
  const int m_rows = static_cast<int>(24 * n);
  double f_time = 0.0;
  double mu = 1e-2 * T0 / m_rows;
  const double mu_end = 1e-4 * T0 / m_rows;  // the barrier's gap, about m_rows mu, at 1e-4 of the time
  double phi = polish_barrier(g, arm_a, arm_b, in, bd, sp.lambda, fixed_x, w, mu, nullptr, nullptr, &f_time);
  if (!std::isfinite(phi)) return res;
  double reg = 1e-6;
  int it = 0;
  Eigen::VectorXd grad(nv);
  std::vector<Eigen::Triplet<double>> trip;
  while (it < max_iterations) {
    check_interrupt();
    trip.clear();
    phi = polish_barrier(g, arm_a, arm_b, in, bd, sp.lambda, fixed_x, w, mu, &grad, &trip, &f_time);
    for (Eigen::Index v = 0; v < nv; ++v) {
      const double sc = scale[v % kNodeVars];
      trip.emplace_back(v, v, reg * T0 / (sc * sc));
    }
    for (const auto& t : at) {
      trip.emplace_back(nv + t.row(), t.col(), t.value());
      trip.emplace_back(t.col(), nv + t.row(), t.value());
    }
    for (int r = 0; r < rows; ++r) trip.emplace_back(nv + r, nv + r, -1e-14);
    Eigen::SparseMatrix<double> K(nv + rows, nv + rows);
    K.setFromTriplets(trip.begin(), trip.end());
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nv + rows);
    rhs.head(nv) = -grad;
    // Quasi-definite: the Hessian block is positive definite (the proximal term), the equalities'
    // block -1e-14 I, so LDL^T exists for any ordering (and the equalities hold to 1e-14).
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> lu;
    lu.compute(K);
    ++it;
    if (lu.info() != Eigen::Success) break;
    const Eigen::VectorXd sol = lu.solve(rhs);
    Eigen::VectorXd dw = sol.head(nv);
    // The fixed unknowns stay exactly where they are (the solve leaves them at rounding level, and a
    // fixed x = 0 a rounding below zero is outside).
    for (std::size_t i = 0; i <= n; ++i)
      if (fixed_x[i]) dw(static_cast<Eigen::Index>(kNodeVars * i)) = 0.0;
    dw(1) = dw(2) = dw(nv - 2) = dw(nv - 1) = 0.0;
    const double slope = grad.dot(dw);
    if (!(slope < 0)) {
      reg *= 10;
      if (reg > 1e2) break;
      continue;
    }
    if (-slope < 1e-2 * mu * m_rows) {  // centred for this mu: the Newton decrement is small against the gap
      if (mu <= mu_end) break;
      mu *= 0.1;
      continue;
    }
    // Fraction to the boundary on x, then backtracking on the barrier value.
    double alpha = 1.0;
    for (Eigen::Index v = 0; v < nv; v += kNodeVars)
      if (dw(v) < 0 && w(v) > 0) alpha = std::min(alpha, -0.99 * w(v) / dw(v));
    bool ok = false;
    for (int k = 0; k < 30; ++k) {
      const Eigen::VectorXd wn = w + alpha * dw;
      const double pn = polish_barrier(g, arm_a, arm_b, in, bd, sp.lambda, fixed_x, wn, mu, nullptr, nullptr, nullptr);
      if (pn <= phi + 1e-4 * alpha * slope) {
        w = wn;
        ok = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!ok) {
      reg *= 10;
      if (reg > 1e2) break;
    } else {
      reg = std::max(1e-9, reg * 0.3);
    }
  }
  res.iterations = it;
  polish_barrier(g, arm_a, arm_b, in, bd, sp.lambda, fixed_x, w, mu, nullptr, nullptr, &f_time);
  for (std::size_t i = 0; i <= n; ++i) {
    const Eigen::Index b = static_cast<Eigen::Index>(kNodeVars * i);
    sps.E[i] = w.segment<2>(b + 1);
    sps.S[i] = w.segment<2>(b + 3);
    if (i < n) sps.G[i] = w.segment<2>(b + 5);
  }
  res.split = sps;
  res.time_s = f_time;
  res.x.resize(n + 1);
  for (std::size_t i = 0; i <= n; ++i) res.x[i] = w(static_cast<Eigen::Index>(kNodeVars * i));
  return res;
}

Eigen::Vector4d limits4(const JointLimits& a, const JointLimits& b, bool accel) {
  Eigen::Vector4d v;
  v << (accel ? a.accel_max_rad_s2 : a.vel_max_rad_s), (accel ? b.accel_max_rad_s2 : b.vel_max_rad_s);
  return v;
}

// Plans the split given by `split_at` (its smooth part and lambda at any s) on the final grid and
// samples it, lowering the bounds until the samples meet the true ones (fills `plan`'s samples).
void sample_plan(const Locus& locus, const CoopMinTimeInput& in, const Arm& arm_a, const Arm& arm_b, const Bounds& full,
                 CoopMovers movers, const char* who, const std::function<NodeSplit(double)>& split_at,
                 CoopMinTimePlan& plan, const Geometry* given_grid = nullptr,
                 const std::vector<double>* given_x = nullptr) {
  const Split sp;  // unused by the passes when the nodes' splits are given
  // The final grid; then the samples, with the bounds lowered until the samples meet the true ones.
  // A given profile (the polish's, on its grid) is sampled as it is, and slowed down uniformly
  // (x / f lowers every joint acceleration by f) until the samples meet the bounds.
  const Geometry g = given_grid ? *given_grid : make_geometry(locus, in.final_intervals, 1, 0);
  std::vector<NodeSplit> zf(g.s.size());
  for (std::size_t i = 0; i < g.s.size(); ++i) zf[i] = split_at(g.s[i]);
  const double Ts = in.sample_time_s, L = locus.length();
  const Eigen::Vector2d x0 = locus.start();
  double scale_a = 1.0 - 5e-4, scale_v = 1.0 - 5e-4;
  for (int attempt = 0; attempt < 8; ++attempt) {
    Bounds bd = full;
    bd.accel *= scale_a;
    bd.vel *= scale_v;
    bd.x_rel = full.x_rel * scale_v * scale_v;
    std::string why;
    PhaseProfile prof;
    double T = kInf;
    if (given_x) {
      prof.x = *given_x;
      T = 0.0;
      for (std::size_t i = 0; i + 1 < g.s.size(); ++i) {
        prof.x[i] *= std::min(scale_a, scale_v * scale_v);
        T += 2 * (g.s[i + 1] - g.s[i]) / (std::sqrt(prof.x[i]) + std::sqrt(prof.x[i + 1]));
      }
      prof.x.back() = 0.0;
    } else {
      T = split_time_gradient(g, arm_a, arm_b, in, bd, sp, nullptr, &prof.x, true, &zf);
    }
    if (!std::isfinite(T)) {
      split_time(g, arm_a, arm_b, in, bd, sp, &why, nullptr, &zf);  // for the reason
      if (why.empty()) why = "the phase-plane passes stall on the final grid";
    }
    if (!std::isfinite(T)) {
      if (movers == CoopMovers::Both) throw NoSolution(std::string("min-time cooperation: ") + why);
      throw InvalidInput(std::string("locus drawn by ") + who + ": " + why);
    }
    if (!(T / Ts < 1e7)) throw NoSolution(std::string("min-time plan of ") + who + " needs more than 1e7 samples");
    const std::size_t n = g.s.size();
    std::vector<double> t(n, 0.0), v(n), u(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) v[i] = std::sqrt(std::max(0.0, prof.x[i]));
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double h = g.s[i + 1] - g.s[i];
      u[i] = (prof.x[i + 1] - prof.x[i]) / (2 * h);
      t[i + 1] = t[i] + 2 * h / (v[i] + v[i + 1]);
    }
    // Stretch time so that the motion ends on a sample: slower by f >= 1 lowers every joint
    // acceleration by f^2 and velocity by f, and the last sample is at rest at the locus end.
    const long ns = static_cast<long>(std::ceil(t.back() / Ts - 1e-9));
    const double stretch = static_cast<double>(ns) * Ts / t.back();
    plan.inner_time_s = T;
    plan.t_s.resize(ns + 1);
    plan.s_m.resize(ns + 1);
    plan.q.resize(ns + 1, 4);
    plan.pa.resize(ns + 1, 2);
    plan.pb.resize(ns + 1, 2);
    plan.pc.resize(ns + 1, 2);
    std::size_t i = 0;
    for (long k = 0; k <= ns; ++k) {
      const double tk = static_cast<double>(k) * Ts / stretch;
      while (i + 2 < n && t[i + 1] <= tk) ++i;
      const double tau = std::max(0.0, tk - t[i]);
      double s = std::clamp(g.s[i] + v[i] * tau + 0.5 * u[i] * tau * tau, g.s[i], g.s[i + 1]);
      if (k == ns) s = L;
      plan.t_s(k) = static_cast<double>(k) * Ts;
      plan.s_m(k) = s;
      const NodeSplit zs = split_at(s);
      const Eigen::Vector2d D = zs.D - zs.lambda * (locus.position(s) - x0);
      const Eigen::Vector2d pb = in.start_m + D, pa = pb + (locus.position(s) - x0);
      Eigen::Vector2d qa, qb;
      if (!arm_a.ik(pa, qa) || !arm_b.ik(pb, qb))
        throw NoSolution(std::string("min-time plan of ") + who +
                         ": a sample leaves a workspace at s = " + std::to_string(s));
      plan.q.row(k) << qa.x(), qa.y(), qb.x(), qb.y();
      plan.pa.row(k) = arm_a.fk(qa).transpose();
      plan.pb.row(k) = arm_b.fk(qb).transpose();
    }
    plan.max_joint_accel.setZero();
    plan.max_joint_vel.setZero();
    plan.max_relative_speed_m_s = 0.0;
    plan.max_locus_distance_m = 0.0;
    for (long k = 0; k <= ns; ++k) {
      plan.pc.row(k) = x0.transpose() + (plan.pa.row(k) - plan.pa.row(0)) - (plan.pb.row(k) - plan.pb.row(0));
      plan.max_locus_distance_m =
          std::max(plan.max_locus_distance_m, (plan.pc.row(k).transpose() - locus.position(plan.s_m(k))).norm());
      for (int j = 0; j < 4; ++j) {
        const double prev = k > 0 ? plan.q(k - 1, j) : plan.q(0, j), next = k < ns ? plan.q(k + 1, j) : plan.q(ns, j);
        plan.max_joint_accel(j) =
            std::max(plan.max_joint_accel(j), std::abs(next - 2 * plan.q(k, j) + prev) / (Ts * Ts));
        if (k > 0)
          plan.max_joint_vel(j) = std::max(plan.max_joint_vel(j), std::abs(plan.q(k, j) - plan.q(k - 1, j)) / Ts);
      }
      if (k > 0)
        plan.max_relative_speed_m_s =
            std::max(plan.max_relative_speed_m_s, (plan.pc.row(k) - plan.pc.row(k - 1)).norm() / Ts);
    }
    plan.duration_s = plan.t_s(ns);
    plan.limit_scale = scale_a;
    double ra = 0.0, rv = 0.0;
    for (int j = 0; j < 4; ++j) {
      ra = std::max(ra, plan.max_joint_accel(j) / full.accel(j));
      rv = std::max(rv, plan.max_joint_vel(j) / full.vel(j));
    }
    if (in.vmax_m_s > 0) rv = std::max(rv, plan.max_relative_speed_m_s / in.vmax_m_s);
    if (plan.max_locus_distance_m > in.tolerance_m)
      throw NoSolution(std::string("min-time plan of ") + who + ": relative motion " +
                       std::to_string(plan.max_locus_distance_m) + " m from the locus, tolerance " +
                       std::to_string(in.tolerance_m) + " m");
    if (ra <= 1.0 && rv <= 1.0) {
      return;
    }
    if (ra > 1.0) scale_a *= (1.0 / ra) * (1 - 1e-3);
    if (rv > 1.0) scale_v *= (1.0 / rv) * (1 - 1e-3);
  }
  throw NoSolution(std::string("min-time plan of ") + who +
                   ": the samples still exceed the joint bounds after lowering the planning bounds to " +
                   std::to_string(scale_a) + " of them");
}

}  // namespace

void JointLimits::validate(const std::string& name) const {
  for (int j = 0; j < 2; ++j) {
    if (!(accel_max_rad_s2(j) > 0) || !std::isfinite(accel_max_rad_s2(j)))
      throw InvalidInput(name + " joint_accel_max must be finite and > 0, got " + std::to_string(accel_max_rad_s2(j)));
    if (!(vel_max_rad_s(j) > 0))
      throw InvalidInput(name + " joint_vel_max must be > 0 (inf: none), got " + std::to_string(vel_max_rad_s(j)));
  }
}

void CoopMinTimeInput::validate() const {
  robot_a.validate("robot A");
  robot_b.validate("robot B");
  limits_a.validate("robot A");
  limits_b.validate("robot B");
  require_finite("start", start_m.x());
  require_finite("start", start_m.y());
  require_finite("cooperative vmax", vmax_m_s);
  if (vmax_m_s < 0) throw InvalidInput("cooperative vmax must be >= 0 (0: no cap), got " + std::to_string(vmax_m_s));
  require_positive("sample_time", sample_time_s);
  require_positive("tolerance", tolerance_m);
  if (!(min_sin_beta >= 0 && min_sin_beta < 1)) throw InvalidInput("min_sin_beta must be in [0, 1)");
  if (basis < 1 || basis > 40) throw InvalidInput("basis must be in [1, 40], got " + std::to_string(basis));
  if (local_basis < 0 || local_basis > 200)
    throw InvalidInput("local_basis must be in [0, 200], got " + std::to_string(local_basis));
  if (search_intervals < 10 || search_intervals > 100000)
    throw InvalidInput("search_intervals must be in [10, 100000]");
  if (final_intervals < 10 || final_intervals > 2000000) throw InvalidInput("final_intervals must be in [10, 2000000]");
  if (evaluation_budget < 1) throw InvalidInput("evaluation_budget must be >= 1");
  if (polish_intervals != 0 && (polish_intervals < 10 || polish_intervals > 5000))
    throw InvalidInput("polish_intervals must be 0 (no polish) or in [10, 5000], got " +
                       std::to_string(polish_intervals));
  if (polish_iterations < 0) throw InvalidInput("polish_iterations must be >= 0");
}

void joint_path_derivatives(const ArmParams& p, const Eigen::Vector2d& q, const Eigen::Vector2d& p_s,
                            const Eigen::Vector2d& p_ss, Eigen::Vector2d& q_s, Eigen::Vector2d& q_ss) {
  const double sgn = p.mirrored ? -1.0 : 1.0;  // the mirrored arm's x axis is the common -X (3.1)
  const Eigen::Vector2d ps_loc(sgn * p_s.x(), p_s.y()), pss_loc(sgn * p_ss.x(), p_ss.y());
  const double a = q.x(), ab = q.x() + q.y();
  Eigen::Matrix2d J;  // d(x, y)/d(alpha, beta) of (3.12) in the arm's own frame
  J << p.l2_m * std::cos(a) + p.l3_m * std::cos(ab), p.l3_m * std::cos(ab),
      -p.l2_m * std::sin(a) - p.l3_m * std::sin(ab), -p.l3_m * std::sin(ab);
  const Eigen::Matrix2d Ji = J.inverse();
  q_s = Ji * ps_loc;
  // p_ss = J q_ss + h(q, q_s): h is (3.12)'s second derivative at q_ss = 0.
  const double wa = q_s.x(), wab = q_s.x() + q_s.y();
  const Eigen::Vector2d h(-p.l2_m * std::sin(a) * wa * wa - p.l3_m * std::sin(ab) * wab * wab,
                          -p.l2_m * std::cos(a) * wa * wa - p.l3_m * std::cos(ab) * wab * wab);
  q_ss = Ji * (pss_loc - h);
}

double coop_split_time(const Locus& locus, const CoopMinTimeInput& in, double lambda,
                       const Eigen::MatrixXd& coefficients, int intervals, Eigen::VectorXd* gradient) {
  in.validate();
  locus.validate();
  const int K = static_cast<int>(coefficients.rows());
  if (K < 1 || K > in.basis + in.local_basis || coefficients.cols() != 2)
    throw InvalidInput("coop_split_time: coefficients must be 1 to basis + local_basis rows of (x, y), got " +
                       std::to_string(coefficients.rows()) + " x " + std::to_string(coefficients.cols()));
  if (intervals < 10 || intervals > 2000000) throw InvalidInput("coop_split_time: intervals must be in [10, 2000000]");
  const Arm arm_a(in.robot_a), arm_b(in.robot_b);
  Bounds full;
  full.accel = limits4(in.limits_a, in.limits_b, true);
  full.vel = limits4(in.limits_a, in.limits_b, false);
  full.x_rel = in.vmax_m_s > 0 ? in.vmax_m_s * in.vmax_m_s : kInf;
  const Geometry g = make_geometry(locus, intervals, std::min(K, in.basis), std::max(0, K - in.basis));
  Split sp;
  sp.lambda = lambda;
  sp.c = coefficients;
  return split_time_gradient(g, arm_a, arm_b, in, full, sp, gradient);
}

CoopMinTimePlan plan_coop_min_time(const Locus& locus, const CoopMinTimeInput& in, CoopMovers movers) {
  const auto t0 = std::chrono::steady_clock::now();
  in.validate();
  locus.validate();
  const Arm arm_a(in.robot_a), arm_b(in.robot_b);
  const int KS = in.basis, KM = in.local_basis, K = KS + KM;  // sines, local functions, all
  Bounds full;
  full.accel = limits4(in.limits_a, in.limits_b, true);
  full.vel = limits4(in.limits_a, in.limits_b, false);
  full.x_rel = in.vmax_m_s > 0 ? in.vmax_m_s * in.vmax_m_s : kInf;

  const char* who = movers == CoopMovers::OnlyA   ? "robot A alone"
                    : movers == CoopMovers::OnlyB ? "robot B alone"
                                                  : "the pair";
  CoopMinTimePlan plan;
  plan.movers = movers;
  Eigen::VectorXd best = Eigen::VectorXd::Zero(1 + 2 * K);
  if (movers == CoopMovers::OnlyB) best(0) = 1.0;  // D = -d: the tool is still, B moves the workpiece
  if (movers == CoopMovers::Both) {
    const Geometry g = make_geometry(locus, in.search_intervals, KS, KM);
    double extent = 0.0;
    for (const Eigen::Vector2d& d : g.d) extent = std::max(extent, d.norm());
    // Starts: shares of the relative motion taken by B, no correction; the best one is refined.
    double f_best = kInf;
    std::string why;
    for (double lam : {0.5, 0.25, 0.75, 0.0, 1.0}) {
      Eigen::VectorXd p = Eigen::VectorXd::Zero(1 + 2 * K);
      p(0) = lam;
      std::string w;
      const double t = split_time(g, arm_a, arm_b, in, full, split_from(p, K), &w);
      ++plan.evaluations;
      if (t < f_best) {
        f_best = t;
        best = p;
      } else if (why.empty() && !std::isfinite(t)) {
        why = w;
      }
    }
    if (!std::isfinite(f_best)) throw NoSolution("min-time cooperation: no split tried is feasible (" + why + ")");
    // Coarse to fine: BFGS on the first few basis functions of a coarser grid, then more of both,
    // each stage warm-started from the one before (the sine basis is nested: new coefficients
    // start at zero). The early stages are cheap and settle the split's large shape; the last
    // works on the details that the earlier ones could not express.
    const auto step_of = [&](int k_used) {
      Eigen::VectorXd step = Eigen::VectorXd::Constant(1 + 2 * k_used, 0.25 * std::max(extent, 1e-6));
      step(0) = 0.25;
      // phi_k's second derivative grows as k^2: equal steps in its effect on the accelerations.
      for (int k = 1; k < std::min(k_used, KS); ++k) step.segment<2>(1 + 2 * k) /= static_cast<double>(k * k);
      // a local function's second derivative is 1 / dl^2 against the sines' (k pi)^2
      const double dl = 1.0 / (KM + 2);
      for (int k = KS; k < k_used; ++k) step.segment<2>(1 + 2 * k) *= 9.8696044 * dl * dl;
      return step;
    };
    struct Stage {
      int basis, intervals;
      double budget_share;
    };
    // Budget shares of the stages; the last, with the local functions, gets the rest (70 %).
    constexpr double f1 = 0.1, f2 = 0.1, f3 = 0.1;
    const Stage stages[] = {{std::min(KS, 6), std::max(10, in.search_intervals / 2), f1},
                            {std::min(KS, 12), std::max(10, in.search_intervals * 3 / 4), f2},
                            {KS, in.search_intervals, f3},
                            {K, 2 * in.search_intervals, 1.0 - f1 - f2 - f3}};
    long stage_end = plan.evaluations;
    for (const Stage& st : stages) {
      stage_end += static_cast<long>(st.budget_share * in.evaluation_budget);
      const Geometry gs = make_geometry(locus, st.intervals, KS, KM);
      const int ks = st.basis;
      const Objective fs = [&](const Eigen::VectorXd& p, Eigen::VectorXd* grad) {
        return split_time_gradient(gs, arm_a, arm_b, in, full, split_from(p, ks), grad);
      };
      Eigen::VectorXd x = best.head(1 + 2 * ks);
      double fx = fs(x, nullptr);
      ++plan.evaluations;
      x = bfgs_search(fs, x, fx, step_of(ks), stage_end, plan.evaluations);
      best.head(1 + 2 * ks) = x;
    }
  }
  const Split sp = split_from(best, K);
  plan.lambda = sp.lambda;
  plan.coefficients = sp.c;
  const auto basis_split = [&](double s) {
    std::vector<double> f(K), fs(K), fss(K);
    basis_at(s, locus.length(), KS, KM, f.data(), fs.data(), fss.data());
    NodeSplit z;
    z.lambda = sp.lambda;
    for (int b = 0; b < K; ++b) {
      const Eigen::Vector2d cb = sp.c.row(b).transpose();
      z.D += cb * f[b];
      z.Ds += cb * fs[b];
      z.Dss += cb * fss[b];
    }
    return z;
  };
  if (movers == CoopMovers::Both && in.polish_intervals > 0 && in.polish_iterations > 0) {
    // The polish: the split and the time law together on the polish grid, from the searched split.
    const Geometry gp = make_geometry(locus, in.polish_intervals, KS, KM);
    Bounds bp = full;
    bp.accel *= 1.0 - 5e-4;
    bp.vel *= 1.0 - 5e-4;
    bp.x_rel = full.x_rel * (1.0 - 5e-4) * (1.0 - 5e-4);
    plan.basis_time_s = split_time_gradient(gp, arm_a, arm_b, in, bp, sp, nullptr, nullptr, true);
    const PolishResult pr = polish_split(gp, arm_a, arm_b, in, bp, sp, in.polish_iterations);
    plan.polish_iterations = pr.iterations;
    plan.polish_time_s = pr.time_s;
    if (std::isfinite(pr.time_s) && pr.time_s < plan.basis_time_s) {
      const SplineSplit spline = pr.split;
      try {
        sample_plan(
            locus, in, arm_a, arm_b, full, movers, who, [&](double s) { return spline.at(s); }, plan, &gp, &pr.x);
        plan.polished = true;
      } catch (const NoSolution&) {
        plan.polished = false;  // the basis split's plan below
      }
    }
  }
  // The searched split's plan as well: the polished one is kept only where it is the shorter.
  if (plan.polished) {
    CoopMinTimePlan searched = plan;
    try {
      sample_plan(locus, in, arm_a, arm_b, full, movers, who, basis_split, searched);
      if (searched.duration_s <= plan.duration_s) {
        plan = std::move(searched);
        plan.polished = false;
      }
    } catch (const NoSolution&) {  // the polished plan stands
    }
  } else {
    sample_plan(locus, in, arm_a, arm_b, full, movers, who, basis_split, plan);
  }
  plan.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return plan;
}

}  // namespace servotraj
