#pragma once
//! \file mono_baseline.hpp
//! Appendix E: one arm's minimum-time trajectory along a locus under its joint-acceleration limit
//! and an end-effector speed limit, the single-robot baseline of Table 3.2. The passes are the
//! phase-plane core's (phase_plane.hpp) with joint-space bounds.

#include <Eigen/Core>

#include "servotraj/arm.hpp"

namespace servotraj {

class Locus;

//! One arm drawing the locus alone from `start_m`.
struct MonoInput {
  ArmParams arm = performer_mk2();      //!< the arm
  double accel_limit_rad_s2 = 0.9;      //!< joint acceleration limit on the samples (rad/s^2)
  double speed_limit_m_s = 0.035;       //!< end-effector speed limit (m/s)
  double sample_time_s = 0.002;         //!< sampling time of the output (s)
  Eigen::Vector2d start_m{0.25, 0.30};  //!< where the end effector starts, the locus start maps here (m)
  double min_sin_beta = 0.05;           //!< smallest |sin(beta)| allowed along the path
  int grid_intervals = 4000;            //!< arc-length intervals of the forward/backward passes
  //! Throws InvalidInput for a non-positive parameter.
  void validate() const;
};

//! A sampled single-arm trajectory along the locus.
struct MonoTrajectory {
  Eigen::VectorXd t_s;      //!< sample times (s)
  Eigen::VectorXd s_m;      //!< arc length along the locus per sample (m)
  Eigen::MatrixXd q;        //!< joint angles (alpha, beta) per sample (rad)
  Eigen::MatrixXd p;        //!< end effector per sample, common frame (m)
  double duration_s = 0.0;  //!< time of the last sample (s)
  Eigen::Vector2d max_joint_accel{0,
                                  0};  //!< largest |second difference| / Ts^2 per joint on the samples, stop included
  double max_speed_m_s = 0.0;          //!< largest |dp| / Ts on the samples
  double limit_scale = 1.0;            //!< fraction of the limit the passes planned with so the samples meet it
};

//! Time-optimal trajectory by forward and backward passes over an arc-length grid (joint
//! accelerations are linear in s'' at fixed s'^2), then sampled and checked on its samples: if a
//! sampled second difference exceeds the limit, the passes are redone with a slightly lower limit.
//! Throws InvalidInput when the path leaves the workspace or meets a singularity.
MonoTrajectory mono_min_time(const Locus& locus, const MonoInput& input);

//! Appendix E taken literally, kept to measure how it breaks its limits.
struct ThesisBisection {
  MonoTrajectory trajectory;    //!< the concatenated sections
  double fraction_above = 0.0;  //!< share of sampled joint accelerations above the limit
  double max_ratio = 0.0;       //!< largest sampled |joint acceleration| / limit
  long steps = 0;               //!< samples planned
};

//! Appendix E, steps 1-4: bisection on the parameter increment per sample, index within
//! [1 - delta, 1 + delta], the first half of the locus forward and the second half backward, concatenated.
//! With `accelerating_side` the bisection runs from the least-index increment upwards (the index
//! is unimodal in the increment); without it, it is the plain bisection on [0, vmax Ts] that
//! treats the index as increasing, which brakes whenever the index is too high, even to a crawl.
ThesisBisection mono_thesis_bisection(const Locus& locus, const MonoInput& input, double delta = 0.01,
                                      bool accelerating_side = true);

//! Largest |second difference| / Ts^2 per column of q, with a rest before the first and after the last sample.
Eigen::VectorXd sampled_accel_max(const Eigen::MatrixXd& q, double sample_time_s);

}  // namespace servotraj
