#pragma once
//! \file phase_plane.hpp
//! One phase-plane solver for time-optimal motion along a path, with pluggable bounds (as TOPP-RA's
//! constraint abstraction). The state is the squared path speed x = s'^2, the control the path
//! acceleration u = s'' = (1/2) dx/ds, held constant on each grid interval. A bound gives, at a
//! point of the path, linear rows lo <= a u + b x <= hi (acceleration-type: an axis or a joint
//! acceleration is a u + b x along a path) and a cap x <= x_max (velocity-type: an axis speed, a
//! feed). The passes bound x by what can still stop (backward) and accelerate as hard as the rows
//! allow (forward). Users: time_optimal (Cartesian axis bounds) and mono_baseline (joint bounds).

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <limits>
#include <vector>

#include "servotraj/locus.hpp"

namespace servotraj {

//! One linear bound on (u, x) at a grid point: lo <= a u + b x <= hi (TOPP-RA's canonical form).
struct PhaseRow {
  double a = 0.0;   //!< coefficient of the path acceleration u = s''
  double b = 0.0;   //!< coefficient of the squared path speed x = s'^2
  double lo = 0.0;  //!< lower bound
  double hi = 0.0;  //!< upper bound
};

//! Everything that bounds (u, x) at one grid point: up to kMaxRows rows and a cap on x.
struct PhaseBounds {
  static constexpr int kMaxRows = 6;                       //!< room for two axes' or joints' accelerations, and more
  PhaseRow rows[kMaxRows];                                 //!< the acceleration-type rows
  int n = 0;                                               //!< rows in use
  double x_max = std::numeric_limits<double>::infinity();  //!< velocity-type bound x <= x_max

  //! Adds a row; throws InvalidInput when kMaxRows are already in use.
  void add(const PhaseRow& row);
  //! Lowers the velocity-type cap to x_cap.
  void cap(double x_cap) { x_max = x_cap < x_max ? x_cap : x_max; }
  //! The admissible range [lo, hi] of u at squared speed x from the rows with |a| >= 1e-14; false
  //! when it is empty or a row with a ~ 0 (it bounds x only) is violated at x.
  bool accel_range(double x, double& lo, double& hi) const;
  //! Largest x <= x_max at which some u meets every row: the 2-variable LP max x solved by its
  //! vertices (pairs of rows at their bounds), inf when the rows do not bound x.
  double max_squared_speed() const;
  //! Largest x_i <= cap from which the strongest deceleration over an interval of length h reaches
  //! at most x_next: x + 2 h u_min(x) <= x_next, u_min(x) the largest of the rows' lower bounds
  //! on u (linear in x), so the condition is one linear inequality per row.
  double backward_bound(double h, double x_next, double cap) const;
};

//! A pluggable bound on motion along a locus: adds its rows and cap at one point.
class PathBound {
 public:
  virtual ~PathBound() = default;
  //! Adds this bound at arc length u within segment k (that segment's geometry, so a joint is seen
  //! from the side of the segment given).
  virtual void add(const Locus& locus, std::size_t k, double u, PhaseBounds& out) const = 0;
  //! True when add() gives the same rows and cap at every point of a line segment (they depend on
  //! the segment, not on u): make_path_grid then evaluates a line once, not at every node.
  virtual bool same_along_lines() const { return false; }
};

//! Per-axis acceleration box |x''| <= amax.x(), |y''| <= amax.y() of the point moving along the
//! path: the path acceleration is t u + kappa n x (unit tangent t, left normal n).
class AxisAccelBound : public PathBound {
 public:
  //! The box half-widths per axis (m/s^2), each > 0.
  explicit AxisAccelBound(const Eigen::Vector2d& amax_m_s2);
  //! Adds one row per axis.
  void add(const Locus& locus, std::size_t k, double u, PhaseBounds& out) const override;
  //! A line's tangent is constant and its curvature 0: true.
  bool same_along_lines() const override { return true; }

 private:
  Eigen::Vector2d amax_;
};

//! Per-axis velocity box |x'| <= vmax.x(), |y'| <= vmax.y(): x <= (v_j / t_j)^2 (inf: none).
class AxisSpeedBound : public PathBound {
 public:
  //! The speed limits per axis (m/s), > 0, inf for none.
  explicit AxisSpeedBound(const Eigen::Vector2d& vmax_m_s);
  //! Caps x by the tighter axis.
  void add(const Locus& locus, std::size_t k, double u, PhaseBounds& out) const override;
  //! A line's tangent is constant and its curvature 0: true.
  bool same_along_lines() const override { return true; }

 private:
  Eigen::Vector2d vmax_;
};

//! A path speed cap per segment, s' <= v_k (a feed F, a planner's chord-tolerance speed; inf: none).
class SegmentSpeedBound : public PathBound {
 public:
  //! One cap per segment (m/s), >= 0; throws InvalidInput for the wrong count or a negative or NaN cap.
  SegmentSpeedBound(const Locus& locus, std::vector<double> v_max_m_s);
  //! Caps x by segment k's cap squared.
  void add(const Locus& locus, std::size_t k, double u, PhaseBounds& out) const override;
  //! A line's tangent is constant and its curvature 0: true.
  bool same_along_lines() const override { return true; }

 private:
  std::vector<double> x_max_;
};

//! The bounds of grid interval i, added to the PhaseBounds given.
using BoundsAt = std::function<void(std::size_t, PhaseBounds&)>;

//! An arc-length grid as the passes read it.
struct PhaseGrid {
  std::vector<double> s;      //!< nodes (m), one more than intervals
  std::vector<double> h;      //!< length of each interval (m); empty: s[i + 1] - s[i]
  std::vector<double> x_cap;  //!< cap on x at each node (0 at corners and at both ends)
  //! Length of interval i (m).
  double step(std::size_t i) const { return h.empty() ? s[i + 1] - s[i] : h[i]; }
};

//! How the passes read the grid.
enum class PassRule {
  //! Backward pass first, solving each interval's strongest deceleration exactly for the squared
  //! speed at its start (bounds at the start), then the forward pass clipped by it.
  Exact,
  //! Forward pass first (bounds at each interval's start, u = 0 where no u is admissible), then a
  //! backward pass from the end with the bounds at each interval's end; the form of thesis App. E.
  Explicit
};

//! The squared speed at each node and the time to traverse the grid.
struct PhaseProfile {
  std::vector<double> x;    //!< squared path speed at each node (m^2/s^2)
  double duration_s = 0.0;  //!< time along the grid, x linear in s on each interval (s); Explicit: not computed (0)
};

//! Runs the passes on `grid`: `start` gives interval i's bounds seen from its start (forward
//! pass; the backward pass too with PassRule::Exact), `end` from its end (backward pass with
//! PassRule::Explicit; unused otherwise). Throws NoSolution (PassRule::Exact) when the profile stops
//! inside the grid (two successive nodes at rest), naming the arc length.
PhaseProfile solve_phase_plane(const PhaseGrid& grid, const BoundsAt& start, const BoundsAt& end, PassRule rule);

//! A grid along a locus for PathBounds: each segment split evenly into intervals no longer than
//! the grid step and at least min_intervals_per_segment of them, so that every joint is a node
//! and a short segment between two stops has a node to speed up and slow down on.
struct PathGrid {
  PhaseGrid grid;                    //!< nodes, steps and caps: the bounds' speed limit at every
                                     //!< node (both segments' at a joint), 0 at corners and both ends
  std::vector<std::size_t> segment;  //!< segment of interval i
  std::vector<double> u;             //!< start of interval i within its segment (m)
  double max_step_m = 0.0;           //!< largest interval (m)
  //! The bounds' rows at each interval's start, rows_per_interval per interval, evaluated once
  //! while the grid is built (the passes read them twice more); empty: bounds_at evaluates them.
  std::vector<PhaseRow> rows;
  int rows_per_interval = 0;  //!< rows of each interval in `rows`
  //! Adds the bounds at interval i's start.
  void bounds_at(const Locus& locus, const std::vector<const PathBound*>& bounds, std::size_t i,
                 PhaseBounds& out) const;
};

//! Largest turn of one interval of make_path_grid on an arc (rad).
constexpr double kMaxIntervalTurn_rad = 0.1;

//! Largest grid whose rows make_path_grid keeps: 64 bytes an interval for two rows, 64 MB at most.
constexpr std::size_t kMaxCachedIntervals = 1000000;

//! Builds the PathGrid for `bounds`; corners are the tangent jumps above corner_tol_rad. Keeps the
//! rows of every interval (PathGrid::rows) when each has the same number of them and the grid has
//! at most kMaxCachedIntervals intervals. `coarser`, when given, is a grid of the same locus and the
//! same bounds (a grid step twice this one, say): where a segment has twice its intervals, the
//! nodes the two share take its rows and caps instead of evaluating the bounds again (the same
//! doubles). Throws InvalidInput for a non-positive step or more than 5e7 intervals.
PathGrid make_path_grid(const Locus& locus, double grid_step_m, const std::vector<const PathBound*>& bounds,
                        int min_intervals_per_segment = 2, double corner_tol_rad = 1e-9,
                        const PathGrid* coarser = nullptr);

//! The number of intervals make_path_grid splits `seg` into for grid_step_m (at least
//! min_intervals_per_segment, arcs at most kMaxIntervalTurn_rad an interval); each is length_m / m.
std::size_t path_grid_intervals(const Segment& seg, double grid_step_m, int min_intervals_per_segment = 2);

//! The max_step_m of make_path_grid(locus, grid_step_m, any bounds, min_intervals_per_segment),
//! the same double, without building the grid.
double path_grid_max_step(const Locus& locus, double grid_step_m, int min_intervals_per_segment = 2);

//! The PassRule::Exact profile along a PathGrid made for the same bounds.
PhaseProfile solve_on_path(const Locus& locus, const PathGrid& grid, const std::vector<const PathBound*>& bounds);

}  // namespace servotraj
