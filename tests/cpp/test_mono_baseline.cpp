#include <doctest/doctest.h>

#include <cmath>

#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/mono_baseline.hpp"

using namespace servotraj;

TEST_CASE("regression: a very short segment between two sharp corners is crossed, not a segfault") {
  // A 6e-8 m piece between two reversals got one grid interval with rest at both ends: its traversal
  // time was 2 ds / 0 = inf, cast to long for the sample count (a segfault in servotraj coop).
  // Pieces below 1 um are no longer segments (locus.hpp), so the short piece is now 1.5 um.
  const Locus l = make_polyline({{1.5e-6, -0.00573203}, {0.0, 0.0}, {1.5e-6, 0.0}, {-0.00892155, 0.0}}, 0.0);
  REQUIRE(l.corners().size() == 2);
  MonoInput in;
  in.accel_limit_rad_s2 = 0.9;
  in.start_m = Eigen::Vector2d(0.23, 0.32);
  const MonoTrajectory m = mono_min_time(l, in);
  CHECK(std::isfinite(m.duration_s));
  CHECK(m.duration_s > 0.0);
  CHECK(m.max_joint_accel.maxCoeff() <= in.accel_limit_rad_s2);
  CHECK((m.p.row(m.p.rows() - 1).transpose() - (in.start_m + l.end() - l.start())).norm() < 1e-9);
}
