#pragma once
//! \file g2_blend.hpp
//! Curvature-continuous (G2) smoothing of a locus within a tolerance (issue 13, item 2).
//!
//! Under a jerk limit the normal acceleration v^2 kappa may not jump, so wherever the curvature of
//! the path jumps (line-arc joints, arcs of different curvature, the S's inflection) the planner has
//! to stop. smooth_curvature replaces each such joint by a pair of clothoids that leaves piece A at
//! A's curvature and lands on piece B at B's curvature with B's position and tangent: the path
//! outside the transitions stays the programmed one, exactly.
//!
//! Why a pair and not one clothoid: to first order in the turning angle, a transition whose
//! curvature differs from the programmed step by e(u) returns to the programmed path only if
//! integral(e) = 0 (heading) and integral(u e) = 0 (lateral offset). A monotone curvature profile
//! makes e change sign once, at the joint, so its first moment cannot vanish: the transition must
//! overshoot B's curvature (or undershoot A's) somewhere. The pair "ramp, then a long gentle tail"
//! puts that overshoot in the tail, where it is small (about 1% on the S when the tail spans half an
//! arc) while the ramp is as long as the tolerance allows. The shape with the tail on B and the one
//! with the tail on A are both fitted; the one with the smaller largest dkappa/ds is kept.
//!
//! Tangent corners are first rounded by blend_corners with kCornerShare of the tolerance; the arcs
//! it inserts are then smoothed like any other joint with what is left. Deviation is a hard bound:
//! each transition is sampled at most h apart and its distance to the two pieces it replaces (a
//! 1-Lipschitz function of arc length) is bounded by the largest sample plus h/2, to which the
//! pieces' own bound from blend_corners is added. A joint whose transition cannot fit (neighbours
//! too short, no budget left, a clothoid neighbour) stays a curvature jump and is reported in
//! stops_s: the planner stops there.

#include <cstddef>
#include <vector>

#include "servotraj/locus.hpp"

namespace servotraj {

//! Share of the tolerance given to blend_corners for tangent corners; the rest is the transitions'.
constexpr double kCornerShare = 0.5;

//! Curvature differences (1/m) at or below this are no jump (lines/arcs from rounded G-code radii).
constexpr double kCurvatureJump_per_m = 1e-9;

//! A curvature-smoothed locus and what was done.
struct G2Smoothed {
  Locus path;                    //!< the smoothed path (transition clothoids and blend arcs have blend = true)
  std::vector<double> stops_s;   //!< arc lengths on path of the joints where the curvature still jumps
  std::size_t smoothed = 0;      //!< joints replaced by a curvature-continuous transition
  std::vector<double> segment_deviation_m;  //!< per output segment: bound on its distance from the input (m)
  //! per output segment: arc length on the input locus near its start (m), a hint for Locus::distances_to
  std::vector<double> source_s_m;
};

//! Replaces every curvature jump of `locus` by a clothoid transition within tolerance_m (m) of it
//! (a guaranteed bound); tolerance 0 returns the locus unchanged with its curvature jumps as stops.
//! Throws InvalidInput for a negative or non-finite tolerance.
G2Smoothed smooth_curvature_detailed(const Locus& locus, double tolerance_m);

//! smooth_curvature_detailed(...).path.
Locus smooth_curvature(const Locus& locus, double tolerance_m);

}  // namespace servotraj
