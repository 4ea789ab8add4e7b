#pragma once
//! \file time_optimal_bound.hpp
//! A lower bound, by proof, on the continuous rest-to-rest time-optimal limit along a Locus under
//! the Cartesian bounds of time_optimal.hpp (per-axis acceleration box, per-axis speed box, a
//! path speed cap per segment), from one grid: the relaxed phase-plane solve of docs/verify.md
//! ("A lower bound on the limit from one grid"). Each interval takes the most lenient bounds over
//! the whole interval (enclosures of each row's coefficients), both passes integrate the
//! comparison ODE of each row exactly, and the time integrates 1 / sqrt of an upper bound on the
//! squared speed of every feasible motion at every point. It lies below the limit by O(h).

#include <cstddef>
#include <limits>

#include "servotraj/locus.hpp"
#include "servotraj/time_optimal.hpp"

namespace servotraj {

//! The one-grid lower bound on the limit.
struct TimeOptimalLowerBound {
  double lower_s = 0.0;            //!< a lower bound on the continuous rest-to-rest limit (s)
  double grid_step_m = 0.0;        //!< largest interval on an arc or clothoid (m); with none, on a line
  std::size_t intervals = 0;       //!< grid intervals solved
  std::size_t held_intervals = 0;  //!< intervals whose relaxed rows were held at once (the largest segment's; all of
                                   //!< them on a grid of at most detail::kLowerBoundKeepAllIntervals)
};

//! The lower bound with rest at both ends and at the tangent corners above 1e-9 rad, on a grid that
//! splits each segment evenly: a line in two intervals (the bound is exact along a line), an arc or
//! a clothoid in intervals no longer than grid_step_m and turning by at most max_turn_rad (its
//! error is first order in that angle), at least two. Throws InvalidInput for a bad limit, step or
//! angle, an empty locus, or segment caps of the wrong size or with a negative or NaN entry;
//! NoSolution when no motion is possible (a cap of 0 mid-path).
TimeOptimalLowerBound time_optimal_lower_bound(const Locus& locus, const PathLimits& limits, double grid_step_m,
                                               double max_turn_rad = std::numeric_limits<double>::infinity());

namespace detail {
//! Grids of at most this many intervals keep every interval's relaxed rows for both passes (the
//! forward pass builds none); larger ones build one segment's at a time for each pass.
constexpr std::size_t kLowerBoundKeepAllIntervals = 8192;
//! For tests: that threshold (0: every grid builds its rows per segment for each pass, as before).
void set_lower_bound_keep_all_intervals(std::size_t intervals);
}  // namespace detail

}  // namespace servotraj
