#pragma once
//! \file coop_search.hpp
//! Segment level of Chapter 3: candidates (3.10-3.15), shortlisting (3.16) and the state tree
//! (Fig. 3.4-3.6) that splits a given cooperative trajectory (the knots of coop_time_law.hpp)
//! between two arms.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "servotraj/arm.hpp"

namespace servotraj {

//! How the shortlisting criterion (3.16) is applied to the feasible solution space.
enum class Shortlist {
  Off,    //!< every feasible candidate becomes a child
  Prune,  //!< drop candidates with a joint acceleration above the single-robot one plus the allowance
  Order,  //!< keep every feasible candidate but try the shortlisted ones first
  Margin  //!< keep every feasible candidate; rank by Z plus margin_weight times B's used share of f
};

//! Everything the segment-level search needs.
struct CoopSearchInput {
  ArmParams robot_a = performer_mk2();     //!< robot A, whose joint velocities are the free parameters
  ArmParams robot_b = performer_mk3();     //!< robot B, which completes the cooperative motion
  double accel_limit_a_rad_s2 = 0.3;       //!< knot-level joint acceleration bound f of robot A (3.7)
  double accel_limit_b_rad_s2 = 0.3;       //!< knot-level joint acceleration bound f of robot B (3.7)
  Eigen::Vector2d start_m{0.25, 0.30};     //!< common start of both end effectors (common frame, m)
  std::vector<Eigen::Vector2d> objective;  //!< cooperative positions at knots (see cooperative_knots)
  double segment_time_s = 0.1;             //!< segmentation time T (s)
  int grid = 11;                           //!< values of k1 and of k2 on [-1, 1] (3.10); odd keeps k = 0
  Shortlist shortlist = Shortlist::Off;    //!< use of (3.16)
  double allowance_rad_s2 = 0.1;           //!< a_allowance of (3.16) (rad/s^2)
  double margin_weight = 0.05;             //!< Shortlist::Margin: weight of max|a_B| / f_B beside Z (rad/s)
  //! Weight of the two arms' speeds beside Z (3.8), which ranks children by the speeds of the segment
  //! they end (not by running maxima): Z alone leaves a common drift of both arms free.
  double tie_break = 0.05;
  bool braking_check = true;    //!< drop children whose joints can no longer stop in time
  int hold_segments = 5;        //!< extra segments after the trajectory in which the arms may come to rest
  double min_sin_beta = 0.05;   //!< smallest |sin(beta)| allowed on either arm (singularity margin)
  long node_budget = 2000000;   //!< most children generated before giving up
  double time_budget_s = 20.0;  //!< most wall time before giving up (s)
  //! Called now and then with (deepest level, levels needed, nodes generated); may be empty.
  std::function<void(int, int, long)> progress;
  //! Throws InvalidInput for a non-positive or inconsistent parameter.
  void validate() const;
};

//! Counters of the state tree (Fig. 3.4).
struct CoopSearchStats {
  long nodes_generated = 0;  //!< children appended to the tree
  long nodes_deleted = 0;    //!< nodes deleted for having no children (3.4.3 c)
  long fold_backs = 0;       //!< moves to the parent level after a level ran empty
  long expansions = 0;       //!< nodes whose children were generated
  long candidates = 0;       //!< candidates evaluated (grid points times expansions)
  long shortlisted_out = 0;  //!< feasible candidates the shortlisting dropped or moved back
  int deepest_level = 0;     //!< deepest level reached (knots after the lead-in)
  int levels_needed = 0;     //!< levels of the shortest complete plan
  long pruned_by_bound =
      0;  //!< nodes cut without expansion because the acceleration bound proves they have no completion
  //! children cut because a path explored before had reached the same state and found no completion
  long pruned_as_explored = 0;
  double search_time_s = 0.0;  //!< wall time of the search (s)
};

//! Why the arms hold the end point after the cooperative trajectory has ended: the search stops
//! only when both arms' joints can stop within one segment (|v| <= f T), so arms that reach the
//! end still drifting together need hold segments in which the relative motion stays put.
struct CoopHold {
  int segments = 0;                 //!< hold segments used, each of T
  double end_speed_a_rad_s = 0.0;   //!< largest joint speed of robot A at the knot where the trajectory ends
  double end_speed_b_rad_s = 0.0;   //!< same for robot B
  double stop_speed_a_rad_s = 0.0;  //!< largest joint speed robot A stops from in one segment, f_A T
  double stop_speed_b_rad_s = 0.0;  //!< same for robot B
  std::string reason;               //!< one sentence saying whether and why the arms hold the end point
};

//! The acceleration bound of a split: the relative acceleration the objective asks for at a knot
//! against the most both arms can give there (a necessary condition for a split to exist).
struct CoopReach {
  int knot = -1;             //!< knot where the demand is highest relative to the bound (-1: no demand)
  double demand_m_s2 = 0.0;  //!< |second difference of the objective| / T^2 there (m/s^2)
  double bound_m_s2 = 0.0;   //!< the most the two arms can give there (m/s^2)
  //! Whether the demand is within the bound everywhere (otherwise no split exists).
  bool feasible() const { return demand_m_s2 <= bound_m_s2; }
};

//! The acceleration bound for the whole trajectory from the start at rest (the search's root).
//! At knot k, with u the direction of the objective's second difference d2c_k (3.13):
//! |d2c_k| <= sum over both arms of T^2 f (sum_i |J_i(q0) . u| + C D_k) + C (V_k^2 + V_(k+1)^2) T^2 / 2,
//! C = l2 + 4 l3 (bounds both the Hessian of (3.12) and the change of J), V_k the most joint speed
//! (f T (k - 1) from rest, f T (k_max - k + 1) to stop in time) and D_k the most joint travel from q0.
//! Throws InvalidInput as search_cooperative does for an unreachable start.
CoopReach cooperative_reach(const CoopSearchInput& input);

//! The knot-level plan: joint positions of both arms at every knot, lead-in included.
struct CoopSearchResult {
  Eigen::MatrixXd knots_a;                 //!< robot A (alpha, beta) per knot, row 0 and 1 equal (lead-in) (rad)
  Eigen::MatrixXd knots_b;                 //!< robot B (alpha, beta) per knot (rad)
  Eigen::MatrixXd objective;               //!< cooperative objective per knot, locus frame (m)
  int hold_segments_used = 0;              //!< extra segments the arms needed to come to rest
  double fairness_rad_s = 0.0;             //!< Z of (3.8) on the whole plan: |max speed of A - max speed of B|
  double mean_segment_z_rad_s = 0.0;       //!< Z of (3.8) per segment, averaged
  double max_speed_a_rad_s = 0.0;          //!< largest joint speed of A at knot level
  double max_speed_b_rad_s = 0.0;          //!< largest joint speed of B at knot level
  Eigen::Vector2d max_knot_accel_a{0, 0};  //!< largest |second difference| / T^2 per joint of A, final stop included
  Eigen::Vector2d max_knot_accel_b{0, 0};  //!< same for B
  Eigen::MatrixXd single_accel_a;          //!< knot-level joint accelerations of A doing the task alone (per knot)
  Eigen::MatrixXd single_accel_b;          //!< same for B alone
  CoopHold hold;                           //!< the hold segments and why they were needed
  CoopSearchStats stats;                   //!< tree statistics
};

//! Runs the state-tree search. Throws InvalidInput when the start or either arm's single-robot path
//! leaves its workspace or meets a singularity, and NoSolution (saying how far it got) when the tree
//! is exhausted or a budget runs out, or at once (saying where) when the acceleration bound of
//! cooperative_reach shows that no split exists. A node whose own bound fails is cut unexpanded.
CoopSearchResult search_cooperative(const CoopSearchInput& input);

//! Knot-level joint accelerations of one arm tracing `points` (common frame) alone, lead-in
//! included and stop at the end: rows match the knots; throws InvalidInput when a point is unreachable.
Eigen::MatrixXd single_robot_knot_accel(const Arm& arm, const std::vector<Eigen::Vector2d>& points,
                                        double segment_time_s);

}  // namespace servotraj
