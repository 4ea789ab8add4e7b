#pragma once
//! \file profile.hpp
//! Rest-to-rest minimum-time profiles of one axis: the trapezoid/triangle of thesis Sec. 2.2
//! (acceleration and velocity bounds) and a jerk-limited 7-segment S-curve, sampled for a
//! zero-order-hold servo.

#include <vector>

namespace servotraj {

//! One piece of a profile with constant jerk: position, velocity and acceleration at its start.
struct ProfileSegment {
  double t0_s = 0.0;         //!< start time of the segment, s
  double duration_s = 0.0;   //!< length of the segment, s
  double p0_rad = 0.0;       //!< position at the segment start, rad
  double v0_rad_s = 0.0;     //!< velocity at the segment start, rad/s
  double a0_rad_s2 = 0.0;    //!< acceleration at the segment start, rad/s^2
  double jerk_rad_s3 = 0.0;  //!< constant jerk over the segment, rad/s^3
};

//! Position, velocity and acceleration of a profile at one instant.
struct ProfileState {
  double position_rad = 0.0;         //!< r(t), rad
  double velocity_rad_s = 0.0;       //!< r'(t), rad/s
  double acceleration_rad_s2 = 0.0;  //!< r''(t), rad/s^2 (right-hand value at a switch)
};

//! A planned rest-to-rest move: piecewise-constant jerk segments from start to start + distance.
struct Profile {
  double start_rad = 0.0;                //!< position at rest before the move, rad
  double distance_rad = 0.0;             //!< signed displacement, rad (zero: an empty move)
  double vmax_rad_s = 0.0;               //!< velocity bound it was planned under, rad/s
  double amax_rad_s2 = 0.0;              //!< acceleration bound it was planned under, rad/s^2
  double jmax_rad_s3 = 0.0;              //!< jerk bound it was planned under, rad/s^3 (0: unlimited)
  double duration_s = 0.0;               //!< total move time, s
  double peak_velocity_rad_s = 0.0;      //!< largest |r'| reached, rad/s (< vmax for a triangle)
  std::vector<ProfileSegment> segments;  //!< in time order, covering [0, duration_s]

  //! Position, velocity, acceleration at time t_s; at rest before 0 and after duration_s.
  ProfileState evaluate(double t_s) const;
  //! Positions at times t_s (any order).
  std::vector<double> positions(const std::vector<double>& t_s) const;
  //! Times where the acceleration jumps (trapezoid) or the jerk switches (S-curve), s.
  std::vector<double> switch_times() const;
};

//! Minimum-time rest-to-rest trapezoid (triangle when short) under |r'| <= vmax, |r''| <= amax.
//! Duration T = 2 sqrt(|d|/amax) if |d| <= vmax^2/amax, else |d|/vmax + vmax/amax  (2.1)-(2.4).
Profile plan_trapezoid(double start_rad, double distance_rad, double vmax_rad_s, double amax_rad_s2);

//! Minimum-time rest-to-rest 7-segment S-curve under |r'| <= vmax, |r''| <= amax, |r'''| <= jmax.
Profile plan_scurve(double start_rad, double distance_rad, double vmax_rad_s, double amax_rad_s2, double jmax_rad_s3);

//! Closed-form duration of the trapezoid/triangle for |distance_rad| (no segments built), s.
double trapezoid_duration(double distance_rad, double vmax_rad_s, double amax_rad_s2);

//! Closed-form duration of the 7-segment S-curve for |distance_rad|, s.
double scurve_duration(double distance_rad, double vmax_rad_s, double amax_rad_s2, double jmax_rad_s3);

//! Durations of many trapezoid problems; vmax and amax have the distances' length or length 1.
std::vector<double> trapezoid_durations(const std::vector<double>& distance_rad, const std::vector<double>& vmax_rad_s,
                                        const std::vector<double>& amax_rad_s2);

//! Samples r(i T), i = 0..N, N = ceil(duration/T) + extra_samples, for a zero-order-hold servo (2.5).
//! The last samples repeat the target, so the sampled plan ends at rest where it should.
std::vector<double> sample_profile(const Profile& profile, double sample_time_s, long extra_samples = 0);

//! Number of samples sample_profile returns for this profile and sample time.
long sample_count(const Profile& profile, double sample_time_s, long extra_samples = 0);

}  // namespace servotraj
