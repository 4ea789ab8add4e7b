#pragma once
//! \file coop_plan.hpp
//! Chapter 3 end to end: cooperative time law, state-tree search, quartic fine level, tracking
//! simulation through (3.9), and the single-robot baselines of Appendix E for Table 3.2.

#include <Eigen/Core>

#include "servotraj/coop_search.hpp"
#include "servotraj/coop_time_law.hpp"
#include "servotraj/joint_servo.hpp"
#include "servotraj/mono_baseline.hpp"

namespace servotraj {

class Locus;

//! Everything the cooperative planner needs besides the locus.
struct CoopPlanInput {
  CoopSearchInput search;        //!< arms, limits f, start, T, grid, shortlisting, budgets (objective is filled in)
  double vmax_m_s = 0.035;       //!< cooperative speed limit (3.5) (m/s)
  double amax_m_s2 = 0.08;       //!< cooperative acceleration limit (3.6) (m/s^2)
  double sample_time_s = 0.002;  //!< sampling time Ts of the fine level (s)
  double kp_per_s = 30.0;        //!< servo position gain Kp of (3.9) (1/s), assumed
  double kv_per_s = 120.0;       //!< servo velocity gain Kv of (3.9) (1/s), assumed
  double saturation_factor =
      1.0;                //!< the servo saturates at this multiple of each arm's f (1: the joint_accel_limit itself)
  bool baselines = true;  //!< also plan the single-arm baselines and the equal-time comparison
  //! Largest |relative motion - objective| allowed on the samples (m): the quartic (3.25) meets the
  //! objective at the knots only, and between them it cuts the locus's bends.
  double objective_tolerance_m = 2e-4;
  //! Throws InvalidInput for a non-positive parameter.
  void validate() const;
};

//! The single-arm side of Table 3.2 for one arm.
struct MonoComparison {
  MonoTrajectory knot_rule;     //!< minimum time with knot-level f and the same lead-in and quartic (thesis discipline)
  MonoTrajectory sampled_rule;  //!< minimum time with the true bound 3f on the samples
  Eigen::Vector2d knot_rule_max_knot_accel{0, 0};  //!< knot-level |second difference| / T^2 of knot_rule, per joint
};

//! The cooperative plan at the sampling time, with its simulation and its baselines.
struct CoopPlan {
  CoopSearchResult search;                      //!< knot-level plan and tree statistics
  double time_law_s = 0.0;                      //!< duration of the cooperative trapezoid alone (s)
  double duration_s = 0.0;                      //!< plan duration: lead-in, segments, hold segments (s)
  Eigen::VectorXd t_s;                          //!< sample times (s)
  Eigen::MatrixXd q;                            //!< alpha_a, beta_a, alpha_b, beta_b per sample (rad)
  Eigen::MatrixXd pa, pb;                       //!< end effectors per sample, common frame (m)
  Eigen::MatrixXd pc;                           //!< relative motion x0 + (pa - pa(0)) - (pb - pb(0)) per sample (m)
  Eigen::MatrixXd objective;                    //!< the objective cooperative trajectory per sample, locus frame (m)
  Eigen::Vector4d max_joint_accel{0, 0, 0, 0};  //!< largest sampled |second difference| / Ts^2 per joint (rad/s^2)
  double max_objective_err_m = 0.0;    //!< largest |pc - objective| on the samples (planned, before simulation)
  double max_path_distance_m = 0.0;    //!< largest distance of pc from the locus (between knots)
  double objective_tolerance_m = 0.0;  //!< the tolerance max_objective_err_m was held to (m)
  Eigen::MatrixXd q_sim;               //!< joint outputs of (3.9) with saturation (rad)
  Eigen::MatrixXd pc_sim;              //!< simulated relative motion (m)
  double coop_err_x_m = 0.0;           //!< largest simulated |X error| against the objective (m)
  double coop_err_y_m = 0.0;           //!< largest simulated |Y error| against the objective (m)
  Eigen::MatrixXd single_q;            //!< robot A alone on the same time law (equal time), quartic samples (rad)
  Eigen::MatrixXd single_p_sim;        //!< its simulated end effector, mapped to the locus frame (m)
  Eigen::Vector2d single_max_joint_accel{0,
                                         0};  //!< sampled |joint acceleration| of the equal-time single arm (rad/s^2)
  double single_err_x_m = 0.0;                //!< largest simulated |X error| of the equal-time single arm (m)
  double single_err_y_m = 0.0;                //!< largest simulated |Y error| of the equal-time single arm (m)
  MonoComparison mono_a;                      //!< robot A alone at minimum time
  MonoComparison mono_b;                      //!< robot B alone at minimum time
  ThesisBisection thesis_a;  //!< Appendix E for robot A, bound 3f on the samples, bisection on the accelerating side
  ThesisBisection thesis_a_plain;  //!< the same with the plain bisection that treats the index as increasing
  bool has_baselines = false;      //!< the single-arm baselines and the equal-time comparison were planned
  double planning_time_s = 0.0;    //!< search plus fine level (s)
  double total_time_s = 0.0;       //!< everything including simulations and baselines (s)
};

//! Most samples a cooperative plan may have (memory bound: q, pa, pb, pc and the simulations per sample).
constexpr double kMaxCoopSamples = 2000000.0;

//! Plans the cooperative trajectory along `locus`. Throws InvalidInput for bad parameters or
//! unreachable or singular paths, NoSolution when the search fails (saying how far it got) or when
//! the fine level strays from the objective by more than objective_tolerance_m (saying where and why).
CoopPlan plan_cooperative(const Locus& locus, const CoopPlanInput& input);

}  // namespace servotraj
