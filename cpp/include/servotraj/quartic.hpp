#pragma once
//! \file quartic.hpp
//! Fine level of Chapter 3: quartic minimum-acceleration interpolation of knots (3.17-3.25).

#include <Eigen/Core>

namespace servotraj {

//! Joint samples at the sampling time, interpolated from knots at the segment time.
struct QuarticSamples {
  Eigen::VectorXd t_s;    //!< sample times from the first knot (s)
  Eigen::MatrixXd q;      //!< one row per sample, one column per joint (rad)
  Eigen::VectorXd f_max;  //!< largest |f| (3.20) per joint over all segments (rad/s^2)
};

//! Interpolates every column of `knots` (one row per knot, at segment_time_s apart) to samples at
//! sample_time_s with (3.25). The velocity at knot i is segment i's Euler velocity
//! (q[i+1] - q[i]) / T and the velocity after the last knot is zero, so a plan that must start at
//! rest needs knots[0] == knots[1] (a lead-in segment with zero net displacement). Within each
//! segment the acceleration stays within 3|f| (3.24); segment_time_s must be a whole multiple of
//! sample_time_s. Throws InvalidInput otherwise or for fewer than two knots.
QuarticSamples interpolate_quartic(const Eigen::MatrixXd& knots, double segment_time_s, double sample_time_s);

//! Position of (3.25) at time t in [0, T] of one segment: start d0, Euler velocity v0, f of (3.20).
double quartic_position(double d0, double v0, double f, double T, double t);

//! Acceleration of (3.24) at time t in [0, T]: -3f at the start, +3f at the end.
double quartic_acceleration(double f, double T, double t);

}  // namespace servotraj
