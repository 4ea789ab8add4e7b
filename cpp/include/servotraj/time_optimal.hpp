#pragma once
//! \file time_optimal.hpp
//! Exact time-optimal reference for rest-to-rest motion along a Locus under a per-axis
//! acceleration box |x''| <= ax, |y''| <= ay, optionally a per-axis velocity box and a path speed
//! cap per segment: the physical limit behind every mintime plan's certificate.
//!
//! The phase-plane core (phase_plane.hpp) with Cartesian bounds: the path acceleration
//! t u + kappa n x must stay in the box at each interval's start, the passes bound x by what can
//! still stop, and tangent corners force x = 0. The time converges to the continuous optimum as
//! the grid is refined (first order in the grid step).

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <vector>

#include "servotraj/locus.hpp"
#include "servotraj/phase_plane.hpp"

namespace servotraj {

//! A time-optimal speed profile on one grid.
struct TimeOptimalProfile {
  double duration_s = 0.0;        //!< rest-to-rest time along the whole path (s)
  double grid_step_m = 0.0;       //!< largest grid interval used (m)
  Eigen::VectorXd s_m;            //!< grid arc lengths, every segment joint included (m)
  Eigen::VectorXd speed_m_s;      //!< optimal path speed at each grid point (m/s)
  Eigen::VectorXd max_speed_m_s;  //!< curvature speed limit at each grid point (m/s); 0 at corners and ends
};

//! The bounds on a point moving along the path.
struct PathLimits {
  Eigen::Vector2d amax_m_s2{1.0, 1.0};  //!< per-axis acceleration limit (m/s^2), each > 0
  //! per-axis speed limit (m/s), > 0, inf for none
  Eigen::Vector2d vmax_m_s{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  std::vector<double> segment_max_speed_m_s;  //!< path speed cap per segment (m/s, inf: none); empty: none
};

//! Solves the phase-plane problem under `limits` on a grid no coarser than grid_step_m, at least
//! two intervals per segment. Throws InvalidInput for a bad limit or step, an empty locus, or a
//! list of segment caps of the wrong size or with a negative or NaN entry.
TimeOptimalProfile solve_time_optimal(const Locus& locus, const PathLimits& limits, double grid_step_m);

//! Solves the phase-plane problem on a grid no coarser than grid_step_m. segment_max_speed_m_s,
//! when not empty, holds one more speed limit per segment (m/s; inf for none), such as a planner's
//! chord-tolerance limit. Throws InvalidInput for non-finite or non-positive amax or grid step, an
//! empty locus, or a list of limits of the wrong size or with a negative or NaN entry.
TimeOptimalProfile solve_time_optimal(const Locus& locus, double amax_m_s2, double grid_step_m,
                                      const std::vector<double>& segment_max_speed_m_s = {});

//! The exact rest-to-rest time along one line segment under `limits` (its segment caps unused) and
//! a path speed cap `max_speed_m_s` (inf: none): the trapezoid of the tightest axis.
double rest_to_rest_line_time(const Segment& line, const PathLimits& limits, double max_speed_m_s);

//! An upper bound on the time-optimal limit (s) in the per-axis box box_m_s2, in closed form: the
//! time of a plan feasible by construction, which stops at every joint and runs each segment as a
//! rest-to-rest trapezoid at path acceleration a = box / sqrt(2), capped on an arc of radius r (a
//! clothoid: its tightest) at v = sqrt(r a), so that its tangential and centripetal accelerations
//! are each within a and every axis within the box. No grid: a few operations per segment (the
//! Python wrapper's sample-count guard and its choice of thread read it on every call).
double feasible_time_s(const Locus& locus, double box_m_s2);

//! The samples a chord tolerance alone implies (the Python sample-count guard's): every arc's
//! length |sweep| r over the longest chord within chord_tolerance_m of it, sqrt(8 r tol), summed
//! in segment order; 0 for tol <= 0. The same doubles as that sum in Python, without a Python
//! loop over the segments (3-15 us a call on the thesis's loci, twice per mintime.plan).
double chord_samples(const Locus& locus, double chord_tolerance_m);

//! A refined limit: the grid is halved until two successive times agree within rel_tol.
struct TimeOptimalLimit {
  double limit_s = 0.0;      //!< Richardson-extrapolated time from the two finest grids (s)
  double finest_s = 0.0;     //!< time on the finest grid (s); approaches limit_s from above
  double grid_step_m = 0.0;  //!< finest grid step (m)
  double change_rel = 0.0;   //!< relative change between the two finest grids
  int refinements = 0;       //!< number of grids solved
};

//! The limit under `limits`: grids from length/4000 (at least two intervals per segment) halved
//! until two successive Richardson-extrapolated times agree within rel_tol, or the step reaches
//! min_step_m, or the grid would exceed 2e7 intervals. Throws InvalidInput for bad arguments.
TimeOptimalLimit time_optimal_limit(const Locus& locus, const PathLimits& limits, double rel_tol = 2e-6,
                                    double min_step_m = 2e-8);

//! The limit under `limits` continued from a solve already made (coarse_s on a grid of step
//! coarse_step_m, e.g. a planner's braking guide): the grid is halved until two successive
//! Richardson-extrapolated times agree within rel_tol (their second-order error then is well
//! below it), or the step reaches min_step_m, or the grid would exceed 2e7 intervals.
TimeOptimalLimit refine_time_optimal_limit(const Locus& locus, const PathLimits& limits, double coarse_s,
                                           double coarse_step_m, double rel_tol = 2e-6, double min_step_m = 2e-8);

//! A solve on one grid that keeps its grid, the bounds' rows included, for a refinement to reuse.
struct TimeOptimalSolve {
  TimeOptimalProfile profile;  //!< the profile, as solve_time_optimal gives it
  PathLimits limits;           //!< the limits it was solved under
  double grid_step_m = 0.0;    //!< the grid step asked for (m)
  PathGrid grid;               //!< its grid (phase_plane.hpp)
};

//! solve_time_optimal(locus, limits, grid_step_m), keeping the grid.
TimeOptimalSolve solve_time_optimal_kept(const Locus& locus, const PathLimits& limits, double grid_step_m);

//! refine_time_optimal_limit from `coarse` (coarse_s its duration, coarse_step_m its step asked
//! for): the same numbers, but where `limits` are coarse's to the bit, the first finer grid takes
//! the bounds at the nodes it shares with coarse's grid from it instead of evaluating them again.
TimeOptimalLimit refine_time_optimal_limit(const Locus& locus, const PathLimits& limits, const TimeOptimalSolve& coarse,
                                           double rel_tol = 2e-6, double min_step_m = 2e-8);

//! Refines the grid from length/4000 by halving until the time changes by less than rel_tol
//! (relative), or the step reaches min_step_m. Throws InvalidInput for bad arguments.
TimeOptimalLimit time_optimal_limit(const Locus& locus, double amax_m_s2, double rel_tol = 2e-6,
                                    double min_step_m = 2e-8);

}  // namespace servotraj
