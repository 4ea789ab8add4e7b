#pragma once
//! \file mintime_jerk.hpp
//! Jerk-limited near-minimum-time motion along a locus (thesis 5.3.3 (1), the thesis's own future
//! work): per-axis speed, acceleration and jerk of the moving point held together, rest at both
//! ends with zero acceleration, and an exact stop wherever the curvature jumps (there the normal
//! acceleration kappa n s'^2 would jump unless s' = 0, and a finite jerk keeps x'' continuous).
//!
//! The planner works in continuous time on the path coordinate s(t): the path jerk s''' is held
//! constant over each sample period (switching inside a period only where the braking law says),
//! so s(t) is a piecewise cubic and every axis x(t) = q(s(t)) is C2 between stops. The k-th
//! difference of the samples of x is T^k times a B-spline average of x^(k) over k periods, so axis
//! bounds that hold along the motion hold on the samples' first, second and third differences.
//! Per step it takes the largest path jerk from which a jerk-limited braking rollout still reaches
//! rest (s' = 0, s'' = 0) by the next stop point; see docs/jerk.md "## Planner".

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <vector>

#include "servotraj/locus.hpp"

namespace servotraj {

//! The moving point's limits per axis (for two robots: the relative motion's, after the split).
struct JerkAxisLimits {
  //! speed limit per axis (m/s), inf for none
  Eigen::Vector2d vmax_m_s{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Eigen::Vector2d amax_m_s2{1.0, 1.0};    //!< acceleration limit per axis (m/s^2), > 0
  Eigen::Vector2d jerk_m_s3{50.0, 50.0};  //!< jerk limit per axis (m/s^3), > 0 and finite
};

//! What the jerk-limited planner plans along one locus.
struct JerkPlanInput {
  JerkAxisLimits limits;         //!< per-axis bounds of the moving point
  double sample_time_s = 0.002;  //!< sample period T (s)
  //! Planned with (1 - margin) of each bound: the samples' differences are averages of the
  //! continuous derivatives, which the planner checks at the sample times and switch points only.
  double margin = 1e-3;
  //! Interior arc lengths where the motion must be at rest (corners, curvature jumps), ascending.
  std::vector<double> stops;
  //! Path speed cap per locus segment (m/s, inf: none; a feed, a chord tolerance); empty: none.
  std::vector<double> segment_max_speed_m_s;
  double time_budget_s = 60.0;  //!< wall time budget (s); exhausted: NoSolution
};

//! Counters of the jerk planner's work.
struct JerkPlanStats {
  std::size_t rollouts = 0;       //!< braking rollouts tried
  std::size_t rollout_steps = 0;  //!< periods simulated in rollouts
  std::size_t bisections = 0;     //!< steps whose path jerk was bisected (the braking boundary bound)
  std::size_t stops = 0;          //!< interior rest points (corners and curvature jumps)
};

//! The sampled path coordinate of a jerk-limited plan.
struct JerkProfile {
  std::vector<double> s_m;  //!< arc length at every sample, from 0 to the locus length (m)
  JerkPlanStats stats;      //!< work counters
};

//! Interior arc lengths where a jerk-limited motion must stop: the corners (tangent jumps above
//! angle_tol_rad) and the joints where the curvature jumps by more than curvature_tol_1_m (1/m).
std::vector<double> jerk_stop_points(const Locus& locus, double angle_tol_rad = 1e-9, double curvature_tol_1_m = 1e-9);

//! Plans s(t) from rest at 0 to rest at locus.length(), at rest at every input.stops. Throws
//! InvalidInput for a bad limit (naming it) and NoSolution when the time budget runs out.
JerkProfile plan_jerk_profile(const Locus& locus, const JerkPlanInput& input);

//! Minimum time of a rest-to-rest move of length d_m (zero acceleration at both ends) under
//! |s'| <= v, |s''| <= a, |s'''| <= j: the classic seven-phase profile (s).
double rest_to_rest_jerk_time(double d_m, double v_m_s, double a_m_s2, double j_m_s3);

//! The certificate of a jerk-limited plan (docs/jerk.md "## Certificate"): a lower bound on every
//! motion along `locus` that rests at both ends and at `stops` under per-axis `limits`, the sum
//! over the rest-to-rest pieces of the larger of (a) the piece's acceleration-only time-optimal
//! limit and (b) rest_to_rest_jerk_time under |s'| <= |vmax|, |s''| <= |amax|, |s'''| <= |jerk| +
//! kappa_max^2 s'_max^3 (Euclidean norms of the per-axis vectors; t . x''' = s''' - kappa^2 s'^3).
double jerk_limit(const Locus& locus, const JerkAxisLimits& limits, const std::vector<double>& stops);

}  // namespace servotraj
