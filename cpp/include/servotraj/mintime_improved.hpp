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

//! What bounds each step of the relative motion.
struct StepLimits {
  Vector2d h;  //!< per-axis bound on the second difference (m): relative amax T^2, (4.13)
  Vector2d v;  //!< per-axis bound on the first difference (m): relative vmax T; inf for none
  //! longest step along each segment (m): its feed cap F T; nullptr for none
  const std::vector<double>* feed_step = nullptr;
};

//! Arc lengths of the samples from rest at p0 to rest at p1 (m) under `lim`, `guide` the braking curve (nullptr: none),
//! `T` the sample time (s), `speed_cap` and `chord_tol` (m, 0: none) cap each step as MintimeInput says. `furthest` is
//! raised to the furthest arc length planned. Throws NoSolution.
std::vector<double> plan_improved_piece(LocusWindow& path, MintimeStats& stats, const StepLimits& lim, double p0,
                                        double p1, double& furthest, const TimeOptimalProfile* guide, double T,
                                        bool speed_cap, double chord_tol);

//! The tests' reference: when on, the fold-backs' increment search tries the window's far end
//! before the bisection (the plain order) instead of after it, only where every midpoint passed.
//! Same samples either way where success is monotone in the increment; off by default.
void set_reference_increment_search(bool on);

//! The tests' reference: when on, a fold-back whose first guess of the step back works confirms
//! that the sample after it does not before the increment search (the plain order) instead of
//! leaving that trial to the increment search, which nearly always decides it. Off by default.
void set_reference_step_back_search(bool on);

}  // namespace servotraj::detail
