#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/mintime.hpp"
#include "servotraj/mintime_samples.hpp"

using namespace servotraj;

namespace {

Locus line_arc_line() {
  Locus l(Eigen::Vector2d(0.0, 0.0));
  l.line_to(Eigen::Vector2d(0.02, 0.0));
  l.arc(Eigen::Vector2d(0.02, 0.01), 1.5707963267948966);
  l.line_to(Eigen::Vector2d(0.03, 0.03));
  return l;
}

MintimeInput unequal_robots() {
  MintimeInput in;
  in.per_robot_limits = true;
  in.robot_a.amax_m_s2 = Eigen::Vector2d(1.0, 1.0);
  in.robot_b.amax_m_s2 = Eigen::Vector2d(2.0, 1.5);
  in.start_a_m = Eigen::Vector2d(0.1, 0.2);
  in.start_b_m = Eigen::Vector2d(0.3, -0.1);
  return in;
}

}  // namespace

TEST_CASE("write_mintime_samples writes the planner's own samples, into rows of a larger buffer") {
  const Locus locus = line_arc_line();
  MintimeInput in = unequal_robots();
  const MintimeResult full = plan_mintime(locus, in);
  in.sample_columns = false;
  const MintimeResult s_only = plan_mintime(locus, in);
  REQUIRE(s_only.s_m.size() == full.s_m.size());
  CHECK(s_only.s_m == full.s_m);
  CHECK(s_only.robot_a_m.rows() == 0);
  CHECK(s_only.t_s.size() == 0);
  const Eigen::Index n = full.s_m.size(), pad = 3;
  Eigen::MatrixX2d a = Eigen::MatrixX2d::Zero(n + 2 * pad, 2), b = a, c = a;
  write_mintime_samples(locus, in, s_only.split_a, s_only.s_m, a.middleRows(pad, n), b.middleRows(pad, n),
                        c.middleRows(pad, n));
  CHECK(a.middleRows(pad, n) == full.robot_a_m);  // bit for bit
  CHECK(b.middleRows(pad, n) == full.robot_b_m);
  CHECK(c.middleRows(pad, n) == full.relative_m);
  CHECK(a.topRows(pad).isZero(0.0));
  CHECK(a.bottomRows(pad).isZero(0.0));
}

TEST_CASE("write_mintime_samples over a long block (two threads) writes the rows short blocks write") {
  // 120001 arc lengths back and forth along the locus, each row written again in blocks of 1000
  // (one thread each): the same bytes.
  const Locus locus = line_arc_line();
  const MintimeInput in = unequal_robots();
  const Eigen::Index n = 120001, block = 1000;
  Eigen::VectorXd s(n);
  for (Eigen::Index i = 0; i < n; ++i)
    s[i] = locus.length() * (0.5 - 0.5 * std::cos(static_cast<double>(i) * 1e-4));  // 2 back-and-forths
  const Eigen::Vector2d split(0.4, 0.7);
  Eigen::MatrixX2d a(n, 2), b(n, 2), c(n, 2);
  write_mintime_samples(locus, in, split, s, a, b, c);
  Eigen::MatrixX2d a1 = Eigen::MatrixX2d::Zero(n, 2), b1 = a1, c1 = a1;
  for (Eigen::Index i = 0; i < n; i += block) {
    const Eigen::Index m = std::min(block, n - i);
    write_mintime_samples(locus, in, split, s.segment(i, m), a1.middleRows(i, m), b1.middleRows(i, m),
                          c1.middleRows(i, m));
  }
  CHECK(a == a1);  // bit for bit
  CHECK(b == b1);
  CHECK(c == c1);
  CHECK(a(n / 2 + 7, 0) != a(0, 0));
  // The segments under way, likewise (each block starts with a search instead of the pass).
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> seg(n), seg1(n);
  segments_under_way(locus, s, seg);
  for (Eigen::Index i = 0; i < n; i += block) {
    const Eigen::Index m = std::min(block, n - i);
    segments_under_way(locus, s.segment(i, m), seg1.segment(i, m));
  }
  CHECK(seg == seg1);
  CHECK(seg.maxCoeff() == 2);
  CHECK(seg[n / 2] == locus.segment_at(s[n / 2]));
}

TEST_CASE("write_mintime_samples checks the travel as the planner does") {
  const Locus locus = line_arc_line();
  MintimeInput in = unequal_robots();
  const MintimeResult plan = plan_mintime(locus, in);
  in.robot_b.travel_m << -1.0, 1.0, -0.105, 0.0;  // robot B goes down to y = -0.1 - 0.6 * 0.03
  CHECK_THROWS_AS(plan_mintime(locus, in), NoSolution);
  Eigen::MatrixX2d a(plan.s_m.size(), 2), b = a, c = a;
  CHECK_THROWS_WITH_AS(write_mintime_samples(locus, in, plan.split_a, plan.s_m, a, b, c),
                       doctest::Contains("robot B leaves its y travel"), NoSolution);
  Eigen::MatrixX2d short_rows(2, 2);
  CHECK_THROWS_AS(write_mintime_samples(locus, in, plan.split_a, plan.s_m, short_rows, b, c), InvalidInput);
}

TEST_CASE("segments_under_way: the last segment starting at or before each arc length") {
  const Locus locus = line_arc_line();
  const double j1 = locus.segment_start(1), j2 = locus.segment_start(2), L = locus.length();
  Eigen::VectorXd s(9);
  s << 0.0, 0.5 * j1, j1, j1, 0.5 * (j1 + j2), j2, L, 0.25 * j1, L + 1.0;  // a joint, a hold, back, beyond
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> seg(9);
  segments_under_way(locus, s, seg);
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> want(9);
  want << 0, 0, 1, 1, 1, 2, 2, 0, 2;
  CHECK(seg == want);
}
