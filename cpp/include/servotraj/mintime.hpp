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
#include <limits>
#include <string>
#include <vector>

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

//! One robot's limits per axis, in the common frame.
struct RobotAxisLimits {
  Eigen::Vector2d amax_m_s2{1.0, 1.0};  //!< acceleration limit per axis (m/s^2), (4.13)
  //! speed limit per axis (m/s), inf for none
  Eigen::Vector2d vmax_m_s{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  //! travel range of the end effector per axis, rows x and y, columns min and max (m)
  Eigen::Matrix2d travel_m =
      (Eigen::Matrix2d() << -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
       -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity())
          .finished();
  //! jerk limit per axis (m/s^3), inf for none; any finite value selects the jerk-limited planner
  Eigen::Vector2d jerk_m_s3{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
};

//! What to plan. Plain data, as in Ruckig.
struct MintimeInput {
  double amax_m_s2 = 1.0;  //!< per-axis acceleration limit of each robot (m/s^2), (4.13); unused with per_robot_limits
  //! per-axis jerk limit of each robot (m/s^3), 0 for none; unused with per_robot_limits (their
  //! jerk_m_s3 then). Set: the jerk-limited planner of mintime_jerk.hpp, with an exact stop at every
  //! curvature jump, and the certificate jerk_limit_s.
  double jerk_m_s3 = 0.0;
  //! Jerk-limited plans: 0 (default) stops exactly at every curvature jump; > 0 plans along
  //! smooth_curvature(locus, this) (g2_blend.hpp), the jumps replaced by clothoids within it (m).
  double jerk_curvature_tolerance_m = 0.0;
  double sample_time_s = 0.002;                       //!< segmentation time T = servo sampling time (s)
  int robots = 2;                                     //!< 2: cooperative; 1: robot B held still
  MintimeVariant variant = MintimeVariant::Improved;  //!< rule set
  double contribution_min = 0.35;                     //!< lower bound of each robot's share of a step, (4.15)
  double contribution_max = 0.65;                     //!< upper bound of each robot's share of a step, (4.15)
  Eigen::Vector2d start_a_m{0.15, 0.30};              //!< robot A's end-effector start in the common frame (m)
  Eigen::Vector2d start_b_m{0.15, 0.30};              //!< robot B's end-effector start in the common frame (m)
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
  //! Improved variant: robot_a and robot_b replace amax_m_s2 (per robot and per axis, with speed
  //! limits and travel). The robots may differ: each axis of the relative motion is then split
  //! in proportion to the robots' acceleration limits on that axis (within the (4.15) bounds when
  //! contribution_bounds is set), which makes the pair one robot whose relative box is the sum of
  //! the two, and whose speed limit per axis is the least of v_A / r and v_B / (1 - r).
  bool per_robot_limits = false;
  RobotAxisLimits robot_a;  //!< robot A's limits (with per_robot_limits)
  RobotAxisLimits robot_b;  //!< robot B's limits (with per_robot_limits)
  //! Improved variant: robot A's share of each axis of the relative motion, fixed; NaN (default):
  //! the planner's choice above. With scalar limits the choice is 1/2 on both axes.
  Eigen::Vector2d split_a{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  //! Improved variant: hold robot A's share of each axis within [contribution_min, contribution_max] (4.15).
  bool contribution_bounds = false;
  //! Improved variant: cap of the relative motion's path speed along each locus segment (m/s, inf:
  //! none), e.g. a feed F; empty: none. Every step is held to the least cap of the segments it covers.
  std::vector<double> segment_max_speed_m_s;
  //! Also compute the certificate: the time-optimal limit of the relative motion under the bounds
  //! the robots together allow (per axis the sum of their amax and of their vmax; the feed caps).
  //! Where the braking guide solved that very problem (no chord-tolerance cap binds, the split's
  //! limits are the sums), its profile is reused: one more solve on a grid twice as fine, and the
  //! Richardson extrapolation of the two; otherwise time_optimal_limit.
  bool certificate = false;
  //! With the certificate from the guide (the case above, a locus without corners): compute it in a
  //! second thread while this one plans the steps, on a machine of two or more hardware threads.
  //! The same numbers either way; false: one thread, certificate first.
  bool certificate_beside_plan = true;
  //! false: the result holds s_m only, not t_s, the robots, the relative motion nor
  //! contribution_a, nor is the travel checked (improved variant, not jerk-limited; otherwise
  //! ignored): the caller writes the samples with write_mintime_samples (mintime_samples.hpp), e.g.
  //! straight into a whole program's buffer, and that checks the travel.
  bool sample_columns = true;
  //! Budget of path-window evaluations (the planner's unit of work); exhausted: NoSolution.
  std::size_t step_budget = 20000000;
  //! Budget of wall time (s); exhausted: NoSolution saying how far the plan got.
  double time_budget_s = 60.0;
};

//! Counters of the planner's work.
struct MintimeStats {
  std::size_t fold_backs = 0;       //!< no-solution events resolved by stepping back
  std::size_t steps = 0;            //!< path-window evaluations (the budget's unit)
  std::size_t rollout_steps = 0;    //!< samples simulated in trial decelerations (improved variant)
  std::size_t trials = 0;           //!< trial decelerations rolled out by the fold-backs' searches (improved variant)
  std::size_t max_step_back = 0;    //!< largest number of samples stepped back at once
  std::size_t total_step_back = 0;  //!< samples stepped back, summed over all fold-backs
  std::size_t corner_stops = 0;     //!< unfilleted corners passed at rest
  //! window fronts that arc_front decided from one inverse trigonometric call (LocusWindow::window_front_analytic)
  std::size_t arc_fronts = 0;
  //! 1 where the sampled certificate took the braking guide's solve as its first (guide_is_sampled_start), else 0
  std::size_t certificate_from_guide = 0;
};

//! The sampled plan. Row i of every matrix is time i T.
struct MintimeResult {
  double duration_s = 0.0;            //!< time from the first sample to the first sample at the end (s)
  double path_length_m = 0.0;         //!< locus length (m)
  Eigen::VectorXd t_s;                //!< sample times (s)
  Eigen::VectorXd s_m;                //!< arc length of the relative motion at each sample (m)
  Eigen::MatrixX2d robot_a_m;         //!< robot A's end effector in the common frame (m)
  Eigen::MatrixX2d robot_b_m;         //!< robot B's end effector in the common frame (m)
  Eigen::MatrixX2d relative_m;        //!< relative motion in the locus frame: locus.start() + (A - A0) - (B - B0) (m)
  Eigen::MatrixX2d contribution_a;    //!< robot A's signed share dA_j / dC_j per step and axis (NaN: no motion)
  Eigen::Vector2d split_a{0.5, 0.5};  //!< improved variant: robot A's share of each axis of the relative motion
  Eigen::Vector2d relative_amax_m_s2{
      0, 0};  //!< improved variant: the relative motion's acceleration limit per axis it planned with (m/s^2)
  Eigen::Vector2d relative_vmax_m_s{
      0, 0};  //!< improved variant: the relative motion's speed limit per axis (m/s; inf: none)
  double limit_s = std::numeric_limits<double>::quiet_NaN();  //!< the certificate (s); NaN when not asked for
  double limit_grid_step_m = 0.0;                             //!< finest grid step of the certificate (m)
  //! the certificate for the sampled plan (s): a lower bound on duration_s (docs/verify.md, "The
  //! certificate of a sampled plan"), below limit_s by up to about a period per dip of the profile;
  //! NaN when not asked for and for jerk-limited plans
  double sampled_limit_s = std::numeric_limits<double>::quiet_NaN();
  //! jerk-limited plans: the relative motion's jerk limit per axis planned with (m/s^3); 0 otherwise
  Eigen::Vector2d relative_jerk_m_s3{0, 0};
  //! jerk-limited plans with the certificate: the lower bound jerk_limit (mintime_jerk.hpp), tighter
  //! than limit_s (which stays the acceleration-only limit); NaN otherwise
  double jerk_limit_s = std::numeric_limits<double>::quiet_NaN();
  MintimeStats stats;  //!< planner work counters
};

//! Plans the minimum-time rest-to-rest motion along `locus`. Throws InvalidInput for a bad
//! parameter (naming it) and NoSolution when the budget runs out or no plan exists (saying how
//! far along the path it got).
MintimeResult plan_mintime(const Locus& locus, const MintimeInput& input);

//! The farthest a sampled rest-to-rest move goes in n steps along one direction (m): R(n) =
//! sum_k min(k h, (n + 1 - k) h, v), with second differences within h (m) and steps within v (m,
//! inf: none), rest padded before the first sample and after the last (the sampled certificate's
//! reach, docs/verify.md). 0 for n <= 0.
double sampled_reach(double n, double h, double v);

//! "improved" or "thesis".
std::string to_string(MintimeVariant variant);
//! Parses "improved" or "thesis"; throws InvalidInput otherwise.
MintimeVariant parse_mintime_variant(const std::string& name);

}  // namespace servotraj
