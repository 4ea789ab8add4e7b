#include "servotraj/phase_plane.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "servotraj/errors.hpp"
#include "servotraj/interrupt.hpp"

namespace servotraj {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Rows whose u coefficient is below this bound x only (a tangent along the other axis, a joint
// that does not move with the path): they enter the speed limit, not the range of u.
constexpr double kTinyA = 1e-14;

// PhaseBounds::accel_range on n rows.
bool accel_range_of(const PhaseRow* rows, int n, double x, double& lo, double& hi) {
  lo = -kInf;
  hi = kInf;
  bool ok = true;
  for (int j = 0; j < n; ++j) {
    const PhaseRow& r = rows[j];
    if (std::abs(r.a) < kTinyA) {
      const double v = r.b * x;
      if (!(v >= r.lo && v <= r.hi)) ok = false;
      continue;
    }
    const double b1 = (r.lo - r.b * x) / r.a, b2 = (r.hi - r.b * x) / r.a;
    lo = std::max(lo, std::min(b1, b2));
    hi = std::min(hi, std::max(b1, b2));
  }
  return ok && lo <= hi;
}

// PhaseBounds::backward_bound on n rows.
double backward_bound_of(const PhaseRow* rows, int n, double h, double x_next, double cap) {
  double best = cap;
  for (int j = 0; j < n; ++j) {
    const PhaseRow& r = rows[j];
    if (std::abs(r.a) < kTinyA) continue;
    // u >= m x + c on this row: the bound a u + b x >= lo (a > 0) or <= hi (a < 0).
    const double m = -r.b / r.a, c = (r.a > 0 ? r.lo : r.hi) / r.a;
    const double slope = 1.0 + 2.0 * h * m;
    if (slope > 0) best = std::min(best, (x_next - 2.0 * h * c) / slope);
  }
  return std::max(best, 0.0);
}

// The PassRule::Exact passes. rows_at(i, count) points at interval i's rows (seen from its start)
// and sets their count: evaluated by a BoundsAt or read from a PathGrid's rows, the same numbers.
template <class RowsAt>
PhaseProfile exact_passes(const PhaseGrid& grid, RowsAt&& rows_at) {
  const std::size_t n = grid.s.size() - 1;  // intervals
  PhaseProfile out;
  std::vector<double>& x = out.x;
  x.assign(n + 1, 0.0);
  // Backward pass: the largest squared speed from which the path can still be stopped in time.
  std::vector<double> beta(n + 1);
  beta[n] = 0.0;
  int count = 0;
  for (std::size_t i = n; i-- > 0;) {
    if ((i & 63) == 0) check_interrupt();  // Ctrl-C (interrupt.hpp); the poll itself is rationed too
    const PhaseRow* r = rows_at(i, count);
    beta[i] = std::min(grid.x_cap[i], backward_bound_of(r, count, grid.step(i), beta[i + 1], grid.x_cap[i]));
  }
  // Forward pass: maximum acceleration, clipped by what can still stop.
  x[0] = 0.0;
  double duration = 0.0;
  double v_i = 0.0;  // sqrt(x[i]), carried over from the interval before (the same double)
  for (std::size_t i = 0; i < n; ++i) {
    if ((i & 63) == 0) check_interrupt();  // Ctrl-C (interrupt.hpp)
    const PhaseRow* r = rows_at(i, count);
    double lo, hi;
    accel_range_of(r, count, x[i], lo, hi);
    const double h = grid.step(i);
    x[i + 1] = std::clamp(x[i] + 2.0 * h * hi, 0.0, beta[i + 1]);
    const double v_next = std::sqrt(x[i + 1]);
    const double vsum = v_i + v_next;
    v_i = v_next;
    if (vsum <= 0) throw NoSolution("time-optimal solver stalled at s = " + std::to_string(grid.s[i]) + " m");
    duration += 2.0 * h / vsum;  // constant s'' on the interval: x linear in s
  }
  out.duration_s = duration;
  return out;
}

}  // namespace

void PhaseBounds::add(const PhaseRow& row) {
  if (n >= kMaxRows)
    throw InvalidInput("phase-plane bounds: more than " + std::to_string(kMaxRows) + " rows at one point");
  rows[n++] = row;
}

bool PhaseBounds::accel_range(double x, double& lo, double& hi) const { return accel_range_of(rows, n, x, lo, hi); }

double PhaseBounds::max_squared_speed() const {
  bool coupled = false;
  for (int j = 0; j < n; ++j) coupled = coupled || rows[j].b != 0.0;
  if (!coupled) return x_max;  // the rows hold for every x at u = 0 when 0 is in each [lo, hi]
  auto feasible = [&](double u, double x) {
    for (int j = 0; j < n; ++j) {
      const PhaseRow& r = rows[j];
      const double v = r.a * u + r.b * x;
      if (v > r.hi * (r.hi > 0 ? 1 + 1e-12 : 1 - 1e-12) || v < r.lo * (r.lo < 0 ? 1 + 1e-12 : 1 - 1e-12)) return false;
    }
    return true;
  };
  // The LP's optimum is a vertex: two rows at one of their bounds each. Parallel pairs have none;
  // when no pair has one the rows do not bound x.
  double best = 0.0;
  bool any_vertex = false;
  for (int j = 0; j < n; ++j) {
    for (int k = j + 1; k < n; ++k) {
      const PhaseRow &p = rows[j], &q = rows[k];
      const double det = p.a * q.b - q.a * p.b;
      if (std::abs(det) < 1e-300) continue;
      any_vertex = true;
      for (double r0 : {p.lo, p.hi}) {
        for (double r1 : {q.lo, q.hi}) {
          const double u = (r0 * q.b - r1 * p.b) / det;
          const double x = (p.a * r1 - q.a * r0) / det;
          if (x <= best) continue;
          if (feasible(u, x)) best = x;
        }
      }
    }
  }
  if (!any_vertex) return x_max;
  return std::min(best, x_max);
}

double PhaseBounds::backward_bound(double h, double x_next, double cap) const {
  return backward_bound_of(rows, n, h, x_next, cap);
}

AxisAccelBound::AxisAccelBound(const Eigen::Vector2d& amax_m_s2) : amax_(amax_m_s2) {
  require_positive("amax x", amax_m_s2.x());
  require_positive("amax y", amax_m_s2.y());
}

void AxisAccelBound::add(const Locus& locus, std::size_t k, double u, PhaseBounds& out) const {
  const Segment& seg = locus.segment(k);
  const Eigen::Vector2d t = seg.tangent(u);
  const Eigen::Vector2d c = seg.curvature_at(u) * Eigen::Vector2d(-t.y(), t.x());  // kappa n, n the left normal
  for (int j = 0; j < 2; ++j) out.add({t[j], c[j], -amax_[j], amax_[j]});          // (4.13) along the path
}

AxisSpeedBound::AxisSpeedBound(const Eigen::Vector2d& vmax_m_s) : vmax_(vmax_m_s) {
  for (int j = 0; j < 2; ++j)
    if (!(vmax_m_s[j] > 0.0))
      throw InvalidInput("vmax: must be > 0 (inf for none), got " + std::to_string(vmax_m_s[j]));
}

void AxisSpeedBound::add(const Locus& locus, std::size_t k, double u, PhaseBounds& out) const {
  const Eigen::Vector2d t = locus.segment(k).tangent(u);
  for (int j = 0; j < 2; ++j) {
    if (!std::isfinite(vmax_[j]) || std::abs(t[j]) < kTinyA) continue;
    const double v = vmax_[j] / std::abs(t[j]);
    out.cap(v * v);
  }
}

SegmentSpeedBound::SegmentSpeedBound(const Locus& locus, std::vector<double> v_max_m_s) {
  if (v_max_m_s.size() != locus.segment_count())
    throw InvalidInput("segment_max_speed: one limit per segment needed, got " + std::to_string(v_max_m_s.size()) +
                       " for " + std::to_string(locus.segment_count()));
  for (double& v : v_max_m_s) {
    if (!(v >= 0.0)) throw InvalidInput("segment_max_speed: limits must be >= 0, got " + std::to_string(v));
    v = v * v;
  }
  x_max_ = std::move(v_max_m_s);
}

void SegmentSpeedBound::add(const Locus&, std::size_t k, double, PhaseBounds& out) const { out.cap(x_max_[k]); }

PhaseProfile solve_phase_plane(const PhaseGrid& grid, const BoundsAt& start, const BoundsAt& end, PassRule rule) {
  const std::size_t n = grid.s.size() - 1;  // intervals
  PhaseBounds b;
  if (rule == PassRule::Exact) {
    return exact_passes(grid, [&](std::size_t i, int& count) {
      b = PhaseBounds{};
      start(i, b);
      count = b.n;
      return static_cast<const PhaseRow*>(b.rows);
    });
  }
  PhaseProfile out;
  std::vector<double>& x = out.x;
  x.assign(n + 1, 0.0);
  // Explicit: accelerate as hard as each interval's start allows, under the caps; then from rest
  // at the end brake as hard as each interval's end allows.
  for (std::size_t i = 0; i < n; ++i) {
    check_interrupt();  // Ctrl-C (interrupt.hpp)
    b = PhaseBounds{};
    start(i, b);
    double lo, hi;
    const double xi = std::min(x[i], grid.x_cap[i]);
    const double up = b.accel_range(xi, lo, hi) ? hi : 0.0;
    x[i + 1] = std::max(0.0, std::min(xi + 2 * up * grid.step(i), grid.x_cap[i + 1]));
  }
  x[n] = 0.0;
  for (std::size_t i = n; i > 0; --i) {
    check_interrupt();  // Ctrl-C (interrupt.hpp)
    b = PhaseBounds{};
    end(i - 1, b);
    double lo, hi;
    const double down = b.accel_range(x[i], lo, hi) ? lo : 0.0;
    x[i - 1] = std::min(x[i - 1], std::max(0.0, x[i] - 2 * down * grid.step(i - 1)));
  }
  return out;
}

void PathGrid::bounds_at(const Locus& locus, const std::vector<const PathBound*>& bounds, std::size_t i,
                         PhaseBounds& out) const {
  for (const PathBound* p : bounds) p->add(locus, segment[i], u[i], out);
}

std::size_t path_grid_intervals(const Segment& seg, double grid_step_m, int min_intervals_per_segment) {
  double n_d = std::max(std::ceil(seg.length_m / grid_step_m), static_cast<double>(min_intervals_per_segment));
  // An interval that turns far (a micrometre arc of a few radians on a grid step of micrometres)
  // reads its bounds only at its start: the forward pass can then brake below rest inside it
  // (it stalled on a 5 um arc of 3.5 rad with four intervals). So arcs turn kMaxIntervalTurn_rad at most.
  if (seg.kind == SegmentKind::Arc) n_d = std::max(n_d, std::ceil(std::abs(seg.sweep_rad) / kMaxIntervalTurn_rad));
  return std::max<std::size_t>(1, static_cast<std::size_t>(n_d));
}

double path_grid_max_step(const Locus& locus, double grid_step_m, int min_intervals_per_segment) {
  double out = 0.0;
  for (std::size_t k = 0; k < locus.segment_count(); ++k) {
    const Segment& seg = locus.segment(k);
    out = std::max(
        out, seg.length_m / static_cast<double>(path_grid_intervals(seg, grid_step_m, min_intervals_per_segment)));
  }
  return out;
}

PathGrid make_path_grid(const Locus& locus, double grid_step_m, const std::vector<const PathBound*>& bounds,
                        int min_intervals_per_segment, double corner_tol_rad, const PathGrid* coarser) {
  require_positive("grid step", grid_step_m);
  locus.validate();
  PathGrid out;
  std::vector<double>& s = out.grid.s;
  std::vector<double>& h_of = out.grid.h;
  std::vector<double>& cap = out.grid.x_cap;
  const double n_est = locus.length() / grid_step_m +
                       static_cast<double>(min_intervals_per_segment) * static_cast<double>(locus.segment_count()) +
                       1.0;
  if (!(n_est <= 5e7)) throw InvalidInput("grid step too fine for this locus: more than 5e7 intervals");
  const auto m_est = static_cast<std::size_t>(n_est);
  s.reserve(m_est + 1);
  h_of.reserve(m_est);
  cap.reserve(m_est + 1);
  out.segment.reserve(m_est);
  out.u.reserve(m_est);
  s.push_back(0.0);
  cap.push_back(kInf);
  // The rows at each interval's start are kept for the passes while every interval has as many.
  bool keep = m_est <= kMaxCachedIntervals;
  // Along a line every node has the same rows and cap when every bound says so: evaluated once per
  // line (the very doubles each node would give), then copied.
  bool uniform_lines = true;
  for (const PathBound* p : bounds) uniform_lines = uniform_lines && p->same_along_lines();
  std::size_t line_k = locus.segment_count();  // the line whose bounds line_b holds; none yet
  PhaseBounds line_b;
  double line_x = 0.0;
  auto at = [&](std::size_t k, double u, bool interval_start) {
    PhaseBounds b;
    double x_max;
    if (uniform_lines && locus.segment(k).kind == SegmentKind::Line) {
      if (line_k != k) {
        line_b = PhaseBounds{};
        for (const PathBound* p : bounds) p->add(locus, k, u, line_b);
        line_k = k;
        line_x = line_b.max_squared_speed();
      }
      b = line_b;
      x_max = line_x;
    } else {
      for (const PathBound* p : bounds) p->add(locus, k, u, b);
      x_max = b.max_squared_speed();
    }
    if (interval_start && keep) {
      if (out.rows.empty()) {
        out.rows_per_interval = b.n;
        out.rows.reserve(m_est * static_cast<std::size_t>(b.n));
      }
      keep = b.n == out.rows_per_interval && b.n > 0;
      // Row by row: the capacity is reserved, and a range insert of two rows cost 70 instructions a node.
      for (int j = 0; j < b.n; ++j) out.rows.push_back(b.rows[j]);
    }
    return x_max;
  };
  // A coarser grid of the same bounds whose segment k has half as many intervals has this grid's
  // even interior nodes of k, to the bit: len / (2 m) is (len / m) / 2 and (2 j) (h / 2) is j h. Their
  // rows and caps are copied; a segment's first node (its cap is shared with the joint) is evaluated.
  const bool reuse = keep && coarser != nullptr && !coarser->rows.empty() && !coarser->segment.empty() &&
                     coarser->segment.back() + 1 == locus.segment_count();
  std::vector<std::size_t> first_c;  // first interval of each segment in the coarser grid
  if (reuse) {
    first_c.assign(locus.segment_count() + 1, coarser->segment.size());
    for (std::size_t j = coarser->segment.size(); j-- > 0;) first_c[coarser->segment[j]] = j;
  }
  const auto per_c = reuse ? static_cast<std::size_t>(coarser->rows_per_interval) : 0;
  // Every segment split evenly, so joints (and corners) are nodes. The speed limit at a node is
  // the tighter of the segments meeting there.
  for (std::size_t k = 0; k < locus.segment_count(); ++k) {
    const Segment& seg = locus.segment(k);
    const std::size_t m = path_grid_intervals(seg, grid_step_m, min_intervals_per_segment);
    const double h = seg.length_m / static_cast<double>(m);
    const double s0 = locus.segment_start(k);
    const bool halved = reuse && first_c[k + 1] - first_c[k] == m / 2 && m % 2 == 0;
    for (std::size_t i = 0; i < m; ++i) {
      const double u = static_cast<double>(i) * h;
      out.segment.push_back(k);
      out.u.push_back(u);
      h_of.push_back(h);
      const std::size_t jc = first_c.empty() ? 0 : first_c[k] + i / 2;
      if (halved && i > 0 && i % 2 == 0 && keep && coarser->grid.x_cap[jc] > 0.0 &&
          out.rows_per_interval == coarser->rows_per_interval) {
        const PhaseRow* r = coarser->rows.data() + jc * per_c;
        for (std::size_t j = 0; j < per_c; ++j) out.rows.push_back(r[j]);
        cap.back() = std::min(cap.back(), coarser->grid.x_cap[jc]);
      } else {
        cap.back() = std::min(cap.back(), at(k, u, true));
      }
      s.push_back(i + 1 == m ? locus.segment_start(k + 1) : s0 + static_cast<double>(i + 1) * h);
      cap.push_back(i + 1 == m ? at(k, u + h, false) : kInf);
    }
    out.max_step_m = std::max(out.max_step_m, h);
  }
  if (!keep || out.rows.size() != out.u.size() * static_cast<std::size_t>(out.rows_per_interval)) {
    out.rows.clear();
    out.rows.shrink_to_fit();
    out.rows_per_interval = 0;
  }
  for (double sc : locus.corners(corner_tol_rad)) {
    const auto it = std::lower_bound(s.begin(), s.end(), sc - 1e-12);
    if (it != s.end()) cap[static_cast<std::size_t>(it - s.begin())] = 0.0;
  }
  cap.front() = 0.0;  // (4.14): rest at both ends
  cap.back() = 0.0;
  return out;
}

PhaseProfile solve_on_path(const Locus& locus, const PathGrid& grid, const std::vector<const PathBound*>& bounds) {
  if (!grid.rows.empty()) {
    const auto per = static_cast<std::size_t>(grid.rows_per_interval);
    return exact_passes(grid.grid, [&](std::size_t i, int& count) {
      count = grid.rows_per_interval;
      return grid.rows.data() + i * per;
    });
  }
  const BoundsAt start = [&](std::size_t i, PhaseBounds& b) { grid.bounds_at(locus, bounds, i, b); };
  return solve_phase_plane(grid.grid, start, start, PassRule::Exact);
}

}  // namespace servotraj
