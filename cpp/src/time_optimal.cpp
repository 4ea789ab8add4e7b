#include "servotraj/time_optimal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "servotraj/errors.hpp"

namespace servotraj {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Tangent components below this are treated as zero: the axis then bounds the speed only.
constexpr double kTinyTangent = 1e-14;

//! Path geometry at one point: unit tangent t and curvature vector c = kappa n, so that the path
//! acceleration is t s'' + c s'^2.
struct Geometry {
  Eigen::Vector2d t;
  Eigen::Vector2d c;
};

Geometry geometry(const Segment& seg, double u) {
  const Eigen::Vector2d t = seg.tangent(u);
  const Eigen::Vector2d n(-t.y(), t.x());  // left normal
  return {t, seg.curvature() * n};
}

// Largest x = s'^2 for which some s'' keeps both axes in the box: a 2-variable LP solved by its
// vertices (t_j u + c_j x = +-a for both axes).
double max_squared_speed(const Geometry& g, double a) {
  if (g.c.cwiseAbs().maxCoeff() == 0.0) return kInf;
  const double det = g.t.x() * g.c.y() - g.t.y() * g.c.x();
  if (std::abs(det) < 1e-300) return kInf;
  double best = 0.0;
  for (double s1 : {-1.0, 1.0}) {
    for (double s2 : {-1.0, 1.0}) {
      const double u = (s1 * a * g.c.y() - s2 * a * g.c.x()) / det;
      const double x = (g.t.x() * s2 * a - g.t.y() * s1 * a) / det;
      if (x <= best) continue;
      const bool ok = std::abs(g.t.x() * u + g.c.x() * x) <= a * (1 + 1e-12) &&
                      std::abs(g.t.y() * u + g.c.y() * x) <= a * (1 + 1e-12);
      if (ok) best = x;
    }
  }
  return best;
}

// Bounds of s'' at squared speed x (lo > hi when x is above the speed limit).
void accel_bounds(const Geometry& g, double a, double x, double& lo, double& hi) {
  lo = -kInf;
  hi = kInf;
  for (int j = 0; j < 2; ++j) {
    const double t = g.t[j], c = g.c[j];
    if (std::abs(t) < kTinyTangent) continue;  // bounds x only, already in the speed limit
    const double b1 = (-a - c * x) / t, b2 = (a - c * x) / t;
    lo = std::max(lo, std::min(b1, b2));
    hi = std::min(hi, std::max(b1, b2));
  }
}

// Largest x_i <= cap from which the strongest deceleration on an interval of length h reaches
// at most x_next: x + 2 h u_min(x) <= x_next with u_min(x) = max_j (m_j x + b_j), convex in x.
double backward_bound(const Geometry& g, double a, double h, double x_next, double cap) {
  double best = cap;
  for (int j = 0; j < 2; ++j) {
    const double t = g.t[j], c = g.c[j];
    if (std::abs(t) < kTinyTangent) continue;
    const double m = -c / t, b = -a / std::abs(t);
    const double slope = 1.0 + 2.0 * h * m;
    if (slope > 0) best = std::min(best, (x_next - 2.0 * h * b) / slope);
  }
  return std::max(best, 0.0);
}

}  // namespace

TimeOptimalProfile solve_time_optimal(const Locus& locus, double amax_m_s2, double grid_step_m,
                                      const std::vector<double>& segment_max_speed_m_s) {
  require_positive("amax", amax_m_s2);
  require_positive("grid step", grid_step_m);
  locus.validate();
  const bool extra = !segment_max_speed_m_s.empty();
  if (extra && segment_max_speed_m_s.size() != locus.segment_count())
    throw InvalidInput("segment_max_speed: one limit per segment needed, got " +
                       std::to_string(segment_max_speed_m_s.size()) + " for " + std::to_string(locus.segment_count()));
  for (double v : segment_max_speed_m_s)
    if (!(v >= 0.0)) throw InvalidInput("segment_max_speed: limits must be >= 0, got " + std::to_string(v));
  const double a = amax_m_s2;

  // Grid: every segment split evenly, so joints (and corners) are grid points.
  std::vector<double> s{0.0};
  std::vector<std::size_t> seg_of;  // segment of interval i
  std::vector<double> u_of, h_of;   // start within its segment, and length, of interval i
  const double n_est = locus.length() / grid_step_m + static_cast<double>(locus.segment_count()) + 1.0;
  if (n_est <= 5e7) {  // a finer grid is refused below; no reserve of gigabytes for it
    const auto m = static_cast<std::size_t>(n_est);
    s.reserve(m + 1);
    seg_of.reserve(m);
    u_of.reserve(m);
    h_of.reserve(m);
  }
  for (std::size_t k = 0; k < locus.segment_count(); ++k) {
    const Segment& seg = locus.segment(k);
    const double n_d = std::ceil(seg.length_m / grid_step_m);
    if (n_d > 5e7) throw InvalidInput("grid step too fine for this locus: more than 5e7 intervals");
    const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(n_d));
    const double h = seg.length_m / static_cast<double>(n);
    const double s0 = locus.segment_start(k);
    for (std::size_t i = 0; i < n; ++i) {
      seg_of.push_back(k);
      u_of.push_back(static_cast<double>(i) * h);
      h_of.push_back(h);
      s.push_back(i + 1 == n ? locus.segment_start(k + 1) : s0 + static_cast<double>(i + 1) * h);
    }
  }
  const std::size_t n = seg_of.size();

  // The geometry at each interval's start is used by the limit and by both passes: evaluated once.
  std::vector<Geometry> g_of;
  g_of.reserve(n);
  for (std::size_t i = 0; i < n; ++i) g_of.push_back(geometry(locus.segment(seg_of[i]), u_of[i]));

  // Speed limit at each grid point: the tighter of the segments meeting there; corners stop.
  std::vector<double> cap(n + 1, kInf);
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& seg = locus.segment(seg_of[i]);
    cap[i] = std::min(cap[i], max_squared_speed(g_of[i], a));
    const double seg_cap = extra ? segment_max_speed_m_s[seg_of[i]] * segment_max_speed_m_s[seg_of[i]] : kInf;
    cap[i] = std::min(cap[i], seg_cap);
    cap[i + 1] = std::min(cap[i + 1], seg_cap);
    const double u_end = u_of[i] + h_of[i];
    // Inside a segment the end of interval i is the start of interval i + 1: bounded next round.
    if (i + 1 < n && seg_of[i + 1] == seg_of[i] && u_of[i + 1] == u_end) continue;
    cap[i + 1] = std::min(cap[i + 1], max_squared_speed(geometry(seg, u_end), a));
  }
  for (double sc : locus.corners()) {
    const auto it = std::lower_bound(s.begin(), s.end(), sc - 1e-12);
    if (it != s.end()) cap[static_cast<std::size_t>(it - s.begin())] = 0.0;
  }
  cap.front() = 0.0;  // (4.14): rest at both ends
  cap.back() = 0.0;

  // Backward pass: the largest squared speed from which the path can still be stopped in time.
  std::vector<double> beta(n + 1);
  beta[n] = 0.0;
  for (std::size_t i = n; i-- > 0;) {
    const Geometry& g = g_of[i];
    beta[i] = std::min(cap[i], backward_bound(g, a, h_of[i], beta[i + 1], cap[i]));
  }
  // Forward pass: maximum acceleration, clipped by what can still stop.
  std::vector<double> x(n + 1);
  x[0] = 0.0;
  double duration = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Geometry& g = g_of[i];
    double lo, hi;
    accel_bounds(g, a, x[i], lo, hi);
    double next = x[i] + 2.0 * h_of[i] * hi;
    next = std::clamp(next, 0.0, beta[i + 1]);
    x[i + 1] = next;
    const double vsum = std::sqrt(x[i]) + std::sqrt(x[i + 1]);
    if (vsum <= 0) throw NoSolution("time-optimal solver stalled at s = " + std::to_string(s[i]) + " m");
    duration += 2.0 * h_of[i] / vsum;  // constant s'' on the interval: x linear in s
  }

  TimeOptimalProfile out;
  out.duration_s = duration;
  out.grid_step_m = *std::max_element(h_of.begin(), h_of.end());
  out.s_m = Eigen::Map<const Eigen::VectorXd>(s.data(), static_cast<Eigen::Index>(s.size()));
  out.speed_m_s.resize(static_cast<Eigen::Index>(n + 1));
  out.max_speed_m_s.resize(static_cast<Eigen::Index>(n + 1));
  for (std::size_t i = 0; i <= n; ++i) {
    out.speed_m_s[static_cast<Eigen::Index>(i)] = std::sqrt(x[i]);
    out.max_speed_m_s[static_cast<Eigen::Index>(i)] = std::sqrt(cap[i]);
  }
  return out;
}

TimeOptimalLimit time_optimal_limit(const Locus& locus, double amax_m_s2, double rel_tol, double min_step_m) {
  require_positive("amax", amax_m_s2);
  require_positive("rel_tol", rel_tol);
  require_positive("min_step_m", min_step_m);
  locus.validate();
  TimeOptimalLimit out;
  double step = locus.length() / 4000.0;
  double prev = solve_time_optimal(locus, amax_m_s2, step).duration_s;
  out.refinements = 1;
  while (true) {
    step /= 2.0;
    const double cur = solve_time_optimal(locus, amax_m_s2, step).duration_s;
    ++out.refinements;
    out.finest_s = cur;
    out.grid_step_m = step;
    out.change_rel = std::abs(prev - cur) / cur;
    out.limit_s = 2.0 * cur - prev;  // first-order error: Richardson from the two finest grids
    if (out.change_rel < rel_tol || step / 2.0 < min_step_m) break;
    prev = cur;
  }
  return out;
}

}  // namespace servotraj
