#pragma once
//! \file mintime_samples.hpp
//! The samples of a minimum-time plan written from its arc lengths: both robots' end effectors and
//! the relative motion (what plan_mintime's result holds for the improved variant), and the locus
//! segment under way at each sample. A long program writes every block's samples straight into
//! one program-length buffer instead of copying each block's result (MintimeInput::sample_columns).

#include <Eigen/Core>
#include <cstdint>

#include "servotraj/locus.hpp"
#include "servotraj/mintime.hpp"

namespace servotraj {

//! Rows of an (n, 2) array of any strides (a slice of a whole program's buffer, either order).
using SampleRows = Eigen::Ref<Eigen::MatrixX2d, 0, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>;
//! The same, read only.
using ConstSampleRows = Eigen::Ref<const Eigen::MatrixX2d, 0, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>;

//! Robot A's and B's end effectors and the relative motion at the arc lengths `s` of an
//! improved-variant plan along `locus` (not jerk-limited), bit for bit as plan_mintime writes them:
//! with dq = locus.position(s) - locus.start(), robot A is at start_a + r dq and robot B at
//! start_b - (1 - r) dq per axis (r = split_a, the result's; one robot: A moves all of dq, B
//! stays), the relative motion at locus.start() + (A - A0) - (B - B0). Each output has s.size()
//! rows. With in.per_robot_limits every row is checked against the robot's travel: NoSolution
//! naming the robot, axis and time (row i at i T).
void write_mintime_samples(const Locus& locus, const MintimeInput& in, const Eigen::Vector2d& split_a,
                           const Eigen::Ref<const Eigen::VectorXd>& s, SampleRows robot_a, SampleRows robot_b,
                           SampleRows relative);

//! With in.per_robot_limits: every row of robot_a and robot_b within its robot's travel (row i at
//! time i T); NoSolution naming the robot, axis and time otherwise.
void check_mintime_travel(const MintimeInput& in, const ConstSampleRows& robot_a, const ConstSampleRows& robot_b);

namespace detail {
//! Robot A's and B's offsets from their starts for the relative offset dq, each axis split in the
//! fixed shares r_a and 1 - r_a (one robot: A moves all of it).
inline void split_offset(const Eigen::Vector2d& dq, const Eigen::Vector2d& r_a, int robots, Eigen::Vector2d& pa,
                         Eigen::Vector2d& pb) {
  pa = robots == 2 ? Eigen::Vector2d(r_a.cwiseProduct(dq)) : dq;
  pb = robots == 2 ? Eigen::Vector2d(-(Eigen::Vector2d::Ones() - r_a).cwiseProduct(dq)) : Eigen::Vector2d::Zero();
}
}  // namespace detail

//! The segment under way at each arc length s[i]: the last segment whose start is at or before
//! s[i] (clipped to the locus's segments), written to segment[i]; in one pass where s never
//! decreases (a plan's arc lengths), by bisection otherwise.
void segments_under_way(const Locus& locus, const Eigen::Ref<const Eigen::VectorXd>& s,
                        Eigen::Ref<Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>> segment);

}  // namespace servotraj
