#pragma once
//! \file mintime_improved.hpp
//! The improved minimum-time planner on one rest-to-rest piece of the locus: maximum
//! acceleration (progressive mode) until no step is feasible, then a step back k samples and a
//! bisection for the largest increment from which maximum deceleration gets past the failure.

#include <vector>

#include "servotraj/locus_window.hpp"
#include "servotraj/mintime.hpp"
#include "servotraj/time_optimal.hpp"

namespace servotraj::detail {

//! Arc lengths of the samples from rest at p0 to rest at p1 (m). `h` is the per-axis bound on the
//! relative motion's second difference (m), `guide` the braking curve (nullptr: none), `T` the
//! sample time (s), `speed_cap` and `chord_tol` (m, 0: none) cap each step as MintimeInput says.
//! `furthest` is raised to the furthest arc length planned. Throws NoSolution.
std::vector<double> plan_improved_piece(LocusWindow& path, MintimeStats& stats, double h, double p0, double p1,
                                        double& furthest, const TimeOptimalProfile* guide, double T, bool speed_cap,
                                        double chord_tol);

}  // namespace servotraj::detail
