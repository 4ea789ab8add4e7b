#pragma once
//! \file coop_mintime.hpp
//! Minimum-time cooperation of two arms (issue 14): the fastest rest-to-rest motion of tool (arm A)
//! against workpiece (arm B) along the locus, with the split between the arms and the time law
//! chosen together. Robot B's end effector follows B(s) = start + D(s), robot A's
//! A(s) = start + D(s) + (locus(s) - locus(0)), so the relative motion x0 + dA - dB of coop_plan is
//! the locus itself whatever D is. D(s) = -lambda (locus(s) - locus(0)) + sum_k c_k phi_k(s / L)
//! (phi_0 = sigma, phi_k = sin(k pi theta), theta a warp of sigma = s / L denser near both ends,
//! then local_basis quadratic B-splines in theta), zero at s = 0. For a given D the joint paths
//! q(s) of both arms follow by IK, and the joint bounds are linear rows in (s'', s'^2): the
//! phase-plane core gives the exact minimum time (inner objective); a deterministic search over
//! (lambda, c) is the outer one: BFGS on gradients by reverse mode through the passes, coarse to
//! fine (6, 12, all sines, then the local functions too, on grids of 1/2, 3/4, 1 and 2 x
//! search_intervals), each stage warm-started. For the pair, a polish then solves for the split
//! (D = -lambda d + E, E a quadratic spline) and the time law together by direct transcription on
//! polish_intervals (a feasible barrier Newton method, sparse LDL^T), and the shorter of the
//! polished and the searched plan is kept. The
//! single-arm optimum is the same inner problem with the other arm still (D = 0: A alone; D = -(locus - locus(0)): B
//! alone).

#include <Eigen/Core>
#include <string>

#include "servotraj/arm.hpp"

namespace servotraj {

class Locus;

//! Joint bounds of one arm, true on the samples.
struct JointLimits {
  Eigen::Vector2d accel_max_rad_s2{0.9, 0.9};  //!< |q''| per joint (rad/s^2): |second difference| <= a Ts^2
  Eigen::Vector2d vel_max_rad_s{1.0, 1.0};     //!< |q'| per joint (rad/s): |first difference| <= v Ts
  //! Throws InvalidInput naming `name` unless every bound is positive (velocity may be inf).
  void validate(const std::string& name) const;
};

//! Which arms move.
enum class CoopMovers {
  Both,   //!< the pair: the split is searched
  OnlyA,  //!< robot A draws the locus, robot B holds the workpiece still
  OnlyB   //!< robot B moves the workpiece under a still tool
};

//! Everything the minimum-time cooperative planner needs besides the locus.
struct CoopMinTimeInput {
  ArmParams robot_a = performer_mk2();  //!< robot A (tool)
  ArmParams robot_b = performer_mk3();  //!< robot B (workpiece)
  JointLimits limits_a;                 //!< robot A's joint bounds
  JointLimits limits_b;                 //!< robot B's joint bounds
  Eigen::Vector2d start_m{0.25, 0.30};  //!< common start of both end effectors, common frame (m)
  double vmax_m_s = 0.0;                //!< cap on the tool's speed relative to the workpiece (m/s), 0: none
  double sample_time_s = 0.002;         //!< sampling time Ts (s)
  double tolerance_m = 1e-6;            //!< largest distance of the sampled relative motion from the locus (m)
  double min_sin_beta = 0.05;           //!< smallest |sin(beta)| allowed on either arm (singularity margin)
  int basis = 24;                       //!< global (sine) basis functions phi_k of the split (2-D coefficient each)
  int local_basis = 32;                 //!< local (quadratic B-spline) functions after them, searched in the last stage
  int search_intervals = 160;           //!< phase-plane intervals along the locus inside the search
  int final_intervals = 8000;           //!< phase-plane intervals of the final plan
  int evaluation_budget = 800;          //!< most inner solves of the search (its stages share it; a gradient counts 2)
  int polish_intervals = 400;           //!< intervals of the pair's polish grid (split and time law together), 0: none
  int polish_iterations = 40;           //!< most Newton steps of the polish
  //! Throws InvalidInput for a non-positive or inconsistent parameter.
  void validate() const;
};

//! A sampled minimum-time plan of the pair (or of one arm, the other still).
struct CoopMinTimePlan {
  CoopMovers movers = CoopMovers::Both;         //!< which arms move
  Eigen::VectorXd t_s;                          //!< sample times (s)
  Eigen::VectorXd s_m;                          //!< arc length of the relative motion per sample (m)
  Eigen::MatrixXd q;                            //!< alpha_a, beta_a, alpha_b, beta_b per sample (rad)
  Eigen::MatrixXd pa, pb;                       //!< end effectors per sample, common frame (m)
  Eigen::MatrixXd pc;                           //!< relative motion x0 + (pa - pa(0)) - (pb - pb(0)) per sample (m)
  double duration_s = 0.0;                      //!< time of the last sample (s)
  double inner_time_s = 0.0;                    //!< phase-plane time of the final grid before sampling (s)
  Eigen::Vector4d max_joint_accel{0, 0, 0, 0};  //!< largest |second difference| / Ts^2 per joint, rest padded (rad/s^2)
  Eigen::Vector4d max_joint_vel{0, 0, 0, 0};    //!< largest |first difference| / Ts per joint (rad/s)
  double max_relative_speed_m_s = 0.0;          //!< largest |pc(k+1) - pc(k)| / Ts (m/s)
  double max_locus_distance_m = 0.0;            //!< largest distance of pc from its locus point (m)
  double lambda = 0.0;                          //!< share of the relative motion taken by B (D's -lambda term)
  Eigen::MatrixXd coefficients;                 //!< c_k of the searched D, one row (x, y) per basis function (m)
  double limit_scale = 1.0;      //!< fraction of the bounds the phase plane planned with so the samples meet them
  long evaluations = 0;          //!< inner solves of the search
  bool polished = false;         //!< the plan follows the polished split (a quadratic spline), not the searched one
  int polish_iterations = 0;     //!< Newton steps the polish took (0: not run)
  double basis_time_s = 0.0;     //!< phase-plane time of the searched split on the polish grid (s), 0: no polish
  double polish_time_s = 0.0;    //!< the polish's time on its grid (s; inf: it could not start), 0: no polish
  double planning_time_s = 0.0;  //!< wall time of the call (s)
};

//! Plans the minimum-time motion of `movers` along `locus`. Throws InvalidInput for bad parameters
//! or a path one arm cannot reach (single arm), NoSolution when no split tried is reachable and
//! regular or the samples cannot be made to meet the bounds.
CoopMinTimePlan plan_coop_min_time(const Locus& locus, const CoopMinTimeInput& input,
                                   CoopMovers movers = CoopMovers::Both);

//! The search's inner objective: the phase-plane minimum time of the pair for the split
//! (lambda, coefficients: one row (x, y) per basis function, at most input.basis rows) on a grid of
//! `intervals`, with the bounds of `input`; inf when the split leaves a workspace or the passes
//! stall. With `gradient`, also d(time)/d(lambda, c_0x, c_0y, c_1x, ...) by reverse mode through the passes.
double coop_split_time(const Locus& locus, const CoopMinTimeInput& input, double lambda,
                       const Eigen::MatrixXd& coefficients, int intervals, Eigen::VectorXd* gradient = nullptr);

//! d/ds and d2/ds2 of one arm's joints along an end-effector path with derivatives p_s, p_ss
//! (common frame) at joint angles q, from (3.12) differentiated twice.
void joint_path_derivatives(const ArmParams& arm, const Eigen::Vector2d& q, const Eigen::Vector2d& p_s,
                            const Eigen::Vector2d& p_ss, Eigen::Vector2d& q_s, Eigen::Vector2d& q_ss);

}  // namespace servotraj
