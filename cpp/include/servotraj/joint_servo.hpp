#pragma once
//! \file joint_servo.hpp
//! The second-order joint servo (3.9, D.2) used to simulate tracking, saturating at a torque limit.

#include <Eigen/Core>

namespace servotraj {

//! Gains and limit of one joint's servo: G(s) = Kp Kv / (s^2 + Kv s + Kp Kv) (3.9).
struct JointServoParams {
  double kp_per_s = 30.0;           //!< position loop gain Kp (1/s); the thesis gives no value (assumed)
  double kv_per_s = 120.0;          //!< velocity loop gain Kv (1/s); Kv = 4 Kp is critically damped (assumed)
  double accel_limit_rad_s2 = 0.9;  //!< saturation of the commanded joint acceleration (rad/s^2), the "limited torque"
  //! Throws InvalidInput unless all three are positive and finite.
  void validate() const;
};

//! Simulates every column of `reference` (one row per sample at sample_time_s, one column per joint)
//! through (3.9) with the acceleration Kv (Kp (r - q) - q') clamped to +-accel_limit. The servo starts
//! at rest on the first reference sample; the reference is interpolated linearly between samples and
//! the model is integrated with `substeps` RK4 steps per sample. Returns the output positions.
Eigen::MatrixXd simulate_joint_servo(const Eigen::MatrixXd& reference, double sample_time_s,
                                     const JointServoParams& params, int substeps = 8);

}  // namespace servotraj
