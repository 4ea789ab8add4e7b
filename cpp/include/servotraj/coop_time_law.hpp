#pragma once
//! \file coop_time_law.hpp
//! The cooperative time law of Chapter 3: where along the locus the relative motion is at each
//! time (a trapezoid per piece between sharp corners, 3.5-3.6), and the knots it gives at the
//! segmentation time T, which the state tree (coop_search.hpp) then splits between the two arms.

#include <Eigen/Core>
#include <vector>

namespace servotraj {

class Locus;

//! The cooperative time law: a rest-to-rest trapezoid (triangle if short) along the locus (3.5, 3.6),
//! one per piece between the stops (sharp corners of the locus, which it passes at rest).
struct CoopTimeLaw {
  double length_m = 0.0;        //!< path length (m)
  double vmax_m_s = 0.035;      //!< cooperative speed limit (m/s)
  double amax_m_s2 = 0.08;      //!< cooperative acceleration limit (m/s^2)
  std::vector<double> stops_m;  //!< interior arc lengths where the motion comes to rest (m), ascending
  //! Duration (s): per piece of length d, d / vmax + vmax / amax, or 2 sqrt(d / amax) for a triangle.
  double duration_s() const;
  //! Arc length reached at time t (clamped to [0, length]) (m).
  double s_at(double t_s) const;
  //! Throws InvalidInput unless all three are positive and the stops lie inside the path.
  void validate() const;
};

//! Distance covered at time t by the rest-to-rest trapezoid of length d_m (profile.hpp's
//! trapezoid_duration gives its duration) (m), clamped to [0, d_m].
double trapezoid_distance(double d_m, double vmax_m_s, double amax_m_s2, double t_s);

//! Most segments a cooperative trajectory may have (memory bound: every level of the state tree is kept).
constexpr double kMaxCoopSegments = 100000.0;

//! Cooperative positions (the locus point, in the locus's frame) at t = 0, T, 2T, ... until the
//! trapezoid has ended: the objective at knot level, without the lead-in segment. The law stops at
//! the locus's sharp corners (Locus::corners) whatever `law.stops_m` says.
//! Throws InvalidInput when the trajectory needs more than kMaxCoopSegments segments.
std::vector<Eigen::Vector2d> cooperative_knots(const Locus& locus, const CoopTimeLaw& law, double segment_time_s);

}  // namespace servotraj
