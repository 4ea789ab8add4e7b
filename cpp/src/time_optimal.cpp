#include "servotraj/time_optimal.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/interrupt.hpp"
#include "servotraj/phase_plane.hpp"

namespace servotraj {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The Cartesian bounds of `limits`, owned, and the pointer list the phase-plane core reads.
struct CartesianBounds {
  AxisAccelBound accel;
  std::unique_ptr<AxisSpeedBound> speed;
  std::unique_ptr<SegmentSpeedBound> segment;
  std::vector<const PathBound*> list;

  CartesianBounds(const Locus& locus, const PathLimits& limits) : accel(limits.amax_m_s2) {
    for (int j = 0; j < 2; ++j)
      if (!(limits.vmax_m_s[j] > 0.0))
        throw InvalidInput("vmax: must be > 0 (inf for none), got " + std::to_string(limits.vmax_m_s[j]));
    list.push_back(&accel);
    if (std::isfinite(limits.vmax_m_s.x()) || std::isfinite(limits.vmax_m_s.y())) {
      speed = std::make_unique<AxisSpeedBound>(limits.vmax_m_s);
      list.push_back(speed.get());
    }
    if (!limits.segment_max_speed_m_s.empty()) {
      segment = std::make_unique<SegmentSpeedBound>(locus, limits.segment_max_speed_m_s);
      list.push_back(segment.get());
    }
  }
};

PathLimits scalar_limits(double amax_m_s2, const std::vector<double>& segment_max_speed_m_s) {
  require_positive("amax", amax_m_s2);
  PathLimits l;
  l.amax_m_s2 = Eigen::Vector2d::Constant(amax_m_s2);
  l.segment_max_speed_m_s = segment_max_speed_m_s;
  return l;
}

// The time on a grid of `step`; `grid` holds the previous (coarser) grid of the same bounds, if
// any, whose shared nodes the new one reuses, and is replaced by the new one.
double solve_duration(const Locus& locus, const CartesianBounds& b, double step, PathGrid& grid,
                      const PathGrid* coarser = nullptr) {
  // Without kept rows (a grid too large for them) there is nothing to reuse: freed first, so that a
  // refinement of a long program holds one grid at a time.
  if (grid.rows.empty()) grid = PathGrid{};
  // `coarser` (someone else's grid, read in place rather than copied) stands in for `grid`.
  const PathGrid* from = coarser != nullptr ? coarser : &grid;
  PathGrid next = make_path_grid(locus, step, b.list, 2, 1e-9, from->segment.empty() ? nullptr : from);
  grid = std::move(next);
  return solve_on_path(locus, grid, b.list).duration_s;
}

bool same_limits(const PathLimits& x, const PathLimits& y) {
  return x.amax_m_s2 == y.amax_m_s2 && x.vmax_m_s == y.vmax_m_s && x.segment_max_speed_m_s == y.segment_max_speed_m_s;
}

TimeOptimalProfile profile_of(const PathGrid& grid, const PhaseProfile& prof) {
  TimeOptimalProfile out;
  out.duration_s = prof.duration_s;
  out.grid_step_m = grid.max_step_m;
  const auto n = static_cast<Eigen::Index>(grid.grid.s.size());
  out.s_m = Eigen::Map<const Eigen::VectorXd>(grid.grid.s.data(), n);
  out.speed_m_s.resize(n);
  out.max_speed_m_s.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    out.speed_m_s[i] = std::sqrt(prof.x[static_cast<std::size_t>(i)]);
    out.max_speed_m_s[i] = std::sqrt(grid.grid.x_cap[static_cast<std::size_t>(i)]);
  }
  return out;
}

TimeOptimalLimit refine_from(const Locus& locus, const PathLimits& limits, double coarse_s, double coarse_step_m,
                             double rel_tol, double min_step_m, const PathGrid* coarse_grid) {
  require_positive("rel_tol", rel_tol);
  require_positive("min_step_m", min_step_m);
  require_positive("coarse_step_m", coarse_step_m);
  require_positive("coarse_s", coarse_s);
  locus.validate();
  const CartesianBounds b(locus, limits);
  TimeOptimalLimit out;
  PathGrid grid;
  double step = coarse_step_m, prev = coarse_s, prev_r = std::numeric_limits<double>::quiet_NaN();
  while (true) {
    check_interrupt();  // Ctrl-C (interrupt.hpp)
    step /= 2.0;
    const double cur = solve_duration(locus, b, step, grid, out.refinements == 0 ? coarse_grid : nullptr);
    ++out.refinements;
    out.finest_s = cur;
    out.grid_step_m = step;
    out.limit_s = 2.0 * cur - prev;  // first-order error: Richardson from the two finest grids
    out.change_rel = std::abs(out.limit_s - prev_r) / out.limit_s;
    const bool too_fine = step / 2.0 < min_step_m || 2.0 * locus.length() / step > 2e7;
    if (out.change_rel < rel_tol || too_fine) break;
    prev = cur;
    prev_r = out.limit_s;
  }
  return out;
}

}  // namespace

double rest_to_rest_line_time(const Segment& line, const PathLimits& limits, double max_speed_m_s) {
  if (line.kind != SegmentKind::Line) throw InvalidInput("rest_to_rest_line_time: not a line segment");
  const Eigen::Vector2d t = line.tangent(0.0);
  double a = kInf, v = max_speed_m_s;
  for (int j = 0; j < 2; ++j) {
    if (std::abs(t[j]) < 1e-14) continue;  // the axis does not move
    a = std::min(a, limits.amax_m_s2[j] / std::abs(t[j]));
    v = std::min(v, limits.vmax_m_s[j] / std::abs(t[j]));
  }
  const double d = line.length_m;
  if (v * v >= a * d) return 2.0 * std::sqrt(d / a);  // triangle: top speed never reached
  return d / v + v / a;                               // trapezoid: cruise at v
}

double feasible_time_s(const Locus& locus, double box_m_s2) {
  require_positive("box", box_m_s2);
  const double a = box_m_s2 / std::sqrt(2.0);
  double total = 0.0;
  for (std::size_t k = 0; k < locus.segment_count(); ++k) {
    const Segment& seg = locus.segment(k);
    const double d = seg.length_m;
    double v = kInf;
    if (seg.kind == SegmentKind::Arc) {
      v = std::sqrt(seg.radius_m * a);
    } else if (seg.kind == SegmentKind::Clothoid) {
      const double k0 = seg.curvature_start_per_m;
      const double kmax = std::max(std::abs(k0), std::abs(k0 + seg.curvature_rate_per_m2 * d));
      if (kmax > 0.0) v = std::sqrt(a / kmax);
    }
    total += v * v >= a * d ? 2.0 * std::sqrt(d / a) : d / v + v / a;
  }
  return total;
}

double chord_samples(const Locus& locus, double chord_tolerance_m) {
  double n = 0.0;
  if (!(chord_tolerance_m > 0.0)) return n;
  for (const Segment& seg : locus.segments())
    if (seg.radius_m > 0.0)
      n += std::abs(seg.sweep_rad) * seg.radius_m / std::sqrt(8.0 * seg.radius_m * chord_tolerance_m);
  return n;
}

TimeOptimalProfile solve_time_optimal(const Locus& locus, const PathLimits& limits, double grid_step_m) {
  require_positive("grid step", grid_step_m);
  locus.validate();
  const CartesianBounds b(locus, limits);
  const PathGrid grid = make_path_grid(locus, grid_step_m, b.list);
  return profile_of(grid, solve_on_path(locus, grid, b.list));
}

TimeOptimalSolve solve_time_optimal_kept(const Locus& locus, const PathLimits& limits, double grid_step_m) {
  require_positive("grid step", grid_step_m);
  locus.validate();
  const CartesianBounds b(locus, limits);
  TimeOptimalSolve out;
  out.limits = limits;
  out.grid_step_m = grid_step_m;
  out.grid = make_path_grid(locus, grid_step_m, b.list);
  out.profile = profile_of(out.grid, solve_on_path(locus, out.grid, b.list));
  return out;
}

TimeOptimalProfile solve_time_optimal(const Locus& locus, double amax_m_s2, double grid_step_m,
                                      const std::vector<double>& segment_max_speed_m_s) {
  return solve_time_optimal(locus, scalar_limits(amax_m_s2, segment_max_speed_m_s), grid_step_m);
}

TimeOptimalLimit time_optimal_limit(const Locus& locus, const PathLimits& limits, double rel_tol, double min_step_m) {
  require_positive("rel_tol", rel_tol);
  require_positive("min_step_m", min_step_m);
  locus.validate();
  const CartesianBounds b(locus, limits);
  TimeOptimalLimit out;
  double step = locus.length() / 4000.0;
  PathGrid grid;  // the last grid solved: the next one reuses the bounds at the nodes they share
  double prev = solve_duration(locus, b, step, grid);
  out.refinements = 1;
  while (true) {
    check_interrupt();  // Ctrl-C (interrupt.hpp)
    step /= 2.0;
    const double cur = solve_duration(locus, b, step, grid);
    ++out.refinements;
    out.finest_s = cur;
    out.grid_step_m = step;
    out.change_rel = std::abs(prev - cur) / cur;
    out.limit_s = 2.0 * cur - prev;  // first-order error: Richardson from the two finest grids
    // A grid of more than 2e7 intervals (a long program) costs more than its digits are worth.
    if (out.change_rel < rel_tol || step / 2.0 < min_step_m || 2.0 * locus.length() / step > 2e7) break;
    prev = cur;
  }
  return out;
}

TimeOptimalLimit refine_time_optimal_limit(const Locus& locus, const PathLimits& limits, double coarse_s,
                                           double coarse_step_m, double rel_tol, double min_step_m) {
  return refine_from(locus, limits, coarse_s, coarse_step_m, rel_tol, min_step_m, nullptr);
}

TimeOptimalLimit refine_time_optimal_limit(const Locus& locus, const PathLimits& limits, const TimeOptimalSolve& coarse,
                                           double rel_tol, double min_step_m) {
  // Another problem's grid (other limits) would put its bounds in this one's: evaluated afresh then.
  return refine_from(locus, limits, coarse.profile.duration_s, coarse.grid_step_m, rel_tol, min_step_m,
                     same_limits(limits, coarse.limits) ? &coarse.grid : nullptr);
}

TimeOptimalLimit time_optimal_limit(const Locus& locus, double amax_m_s2, double rel_tol, double min_step_m) {
  return time_optimal_limit(locus, scalar_limits(amax_m_s2, {}), rel_tol, min_step_m);
}

}  // namespace servotraj
