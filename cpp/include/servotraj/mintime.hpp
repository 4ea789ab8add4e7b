#pragma once
//! \file mintime.hpp
//! Minimum-time cooperative planner for two Cartesian robots along a locus (thesis Ch. 4), and
//! its single-robot equivalent: bang-bang sampling with a progressive (maximum acceleration)
//! mode and an advancing-through-fold-back (maximum deceleration) mode.
//!
//! The plan is a sequence of samples at period T. Every sample of the relative motion lies on
//! the locus; every axis of every robot has second differences within amax T^2 (the sampled form
//! of (4.13)); the plan starts and ends at rest (4.14) and passes every unfilleted corner at rest
//! (the corner sample is held for one period).

#include <Eigen/Core>
#include <cstddef>
#include <string>

#include "servotraj/locus.hpp"

namespace servotraj {

//! Which rule set the planner follows.
enum class MintimeVariant {
  //! Default. Two robots share every step 50/50 along the chord; on no solution the planner steps
  //! back k samples (k found by doubling then bisection) and bisects, at that sample, for the
  //! largest increment from which maximum deceleration still gets past the failure point (for
  //! the final stop: reaches the end at rest). Converges to the limit as T shrinks.
  Improved,
  //! Steps a-w of thesis 4.3.2 as literally as they can be read: robot A takes its furthest
  //! point along the chord within (4.15), robot B the complement; per-robot fold-back pointers and
  //! a degree of fold-back; the stoppage check of u-w at the end. Stops 2-6% short of the limit.
  Thesis
};

//! What to plan. Plain data, as in Ruckig.
struct MintimeInput {
  double amax_m_s2 = 1.0;         //!< per-axis acceleration limit of each robot (m/s^2), (4.13)
  double sample_time_s = 0.002;   //!< segmentation time T = servo sampling time (s)
  int robots = 2;                 //!< 2: cooperative; 1: robot B held still
  MintimeVariant variant = MintimeVariant::Improved;  //!< rule set
  double contribution_min = 0.35;  //!< lower bound of each robot's share of a step, (4.15)
  double contribution_max = 0.65;  //!< upper bound of each robot's share of a step, (4.15)
  Eigen::Vector2d start_a_m{0.15, 0.30};  //!< robot A's end-effector start in the common frame (m)
  Eigen::Vector2d start_b_m{0.15, 0.30};  //!< robot B's end-effector start in the common frame (m)
  //! Safety factor on amax T^2 so that rounding cannot push a second difference over the limit.
  double plan_margin = 1e-10;
  //! Improved variant: cap progressive steps 2% above the continuous braking curve of the exact
  //! time-optimal solver, and make each fold-back get past the next dip of that curve rather than
  //! only the failing sample. Same durations, 5-10x fewer fold-backs and path evaluations.
  bool braking_guide = true;
  //! Improved variant: also hold each step's path speed (arc length per T) within the continuous
  //! path's curvature speed limit over the step, v^2 <= c amax r (|cos| + |sin|) of the normal's
  //! angle on an arc (c = 2 with two robots). The sampled (4.13) alone lets a step that straddles
  //! a line-arc joint enter the arc faster than the arc allows, since only part of its second
  //! difference is curved; with this the plan honours the continuous limit at every sample.
  //! Needs the braking guide (ignored without it: the fold-back then stalls along a capped arc).
  bool speed_cap = true;
  //! Improved variant with the braking guide: the chord of every step (the motion between two
  //! samples) stays within this distance of the path (m); 0 leaves it unbounded. On an arc of
  //! radius r a step covering angle phi has sagitta r (1 - cos(phi / 2)); a step across a joint is
  //! held to sqrt(2 r tol), which bounds its chord's distance from the path by tol as well.
  double chord_tolerance_m = 1e-5;
  //! Budget of path-window evaluations (the planner's unit of work); exhausted: NoSolution.
  std::size_t step_budget = 20000000;
  //! Budget of wall time (s); exhausted: NoSolution saying how far the plan got.
  double time_budget_s = 60.0;
};

//! Counters of the planner's work.
struct MintimeStats {
  std::size_t fold_backs = 0;        //!< no-solution events resolved by stepping back
  std::size_t steps = 0;             //!< path-window evaluations (the budget's unit)
  std::size_t rollout_steps = 0;     //!< samples simulated in trial decelerations (improved variant)
  std::size_t max_step_back = 0;     //!< largest number of samples stepped back at once
  std::size_t total_step_back = 0;   //!< samples stepped back, summed over all fold-backs
  std::size_t corner_stops = 0;      //!< unfilleted corners passed at rest
};

//! The sampled plan. Row i of every matrix is time i T.
struct MintimeResult {
  double duration_s = 0.0;        //!< time from the first sample to the first sample at the end (s)
  double path_length_m = 0.0;     //!< locus length (m)
  Eigen::VectorXd t_s;            //!< sample times (s)
  Eigen::VectorXd s_m;            //!< arc length of the relative motion at each sample (m)
  Eigen::MatrixX2d robot_a_m;     //!< robot A's end effector in the common frame (m)
  Eigen::MatrixX2d robot_b_m;     //!< robot B's end effector in the common frame (m)
  Eigen::MatrixX2d relative_m;    //!< relative motion in the locus frame: locus.start() + (A - A0) - (B - B0) (m)
  Eigen::VectorXd contribution_a; //!< robot A's share |dA| / |d| of each step (NaN for steps within rounding of zero)
  MintimeStats stats;             //!< planner work counters
};

//! Plans the minimum-time rest-to-rest motion along `locus`. Throws InvalidInput for a bad
//! parameter (naming it) and NoSolution when the budget runs out or no plan exists (saying how
//! far along the path it got).
MintimeResult plan_mintime(const Locus& locus, const MintimeInput& input);

//! "improved" or "thesis".
std::string to_string(MintimeVariant variant);
//! Parses "improved" or "thesis"; throws InvalidInput otherwise.
MintimeVariant parse_mintime_variant(const std::string& name);

}  // namespace servotraj
