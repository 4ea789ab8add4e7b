#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/mintime.hpp"
#include "servotraj/mintime_jerk.hpp"

using namespace servotraj;

namespace {

// Largest |k-th difference| / (bound T^k) per axis of one robot's samples, padded with two copies
// of its first and last sample (at rest, zero acceleration, before and after); computed here.
double worst_difference_ratio(const Eigen::MatrixX2d& p, int order, const Eigen::Vector2d& bound, double T) {
  std::vector<Eigen::RowVector2d> q;
  for (int i = 0; i < 2; ++i) q.push_back(p.row(0));
  for (Eigen::Index i = 0; i < p.rows(); ++i) q.push_back(p.row(i));
  for (int i = 0; i < 2; ++i) q.push_back(p.row(p.rows() - 1));
  for (int k = 0; k < order; ++k)
    for (std::size_t i = 0; i + 1 < q.size() - static_cast<std::size_t>(k); ++i) q[i] = q[i + 1] - q[i];
  double worst = 0.0;
  for (std::size_t i = 0; i + static_cast<std::size_t>(order) < q.size(); ++i)
    for (int j = 0; j < 2; ++j) worst = std::max(worst, std::abs(q[i][j]) / (bound[j] * std::pow(T, order)));
  return worst;
}

MintimeInput jerk_input(double jerk, int robots) {
  MintimeInput in;
  in.robots = robots;
  in.jerk_m_s3 = jerk;
  in.certificate = true;
  return in;
}

void check_jerk_plan(const Locus& l, const MintimeInput& in, const MintimeResult& r) {
  const double T = in.sample_time_s;
  for (const Eigen::MatrixX2d* p : {&r.robot_a_m, &r.robot_b_m}) {
    if (in.robots == 1 && p == &r.robot_b_m) continue;
    CHECK(worst_difference_ratio(*p, 3, Eigen::Vector2d::Constant(in.jerk_m_s3), T) <= 1.0 + 1e-9);
    CHECK(worst_difference_ratio(*p, 2, Eigen::Vector2d::Constant(in.amax_m_s2), T) <= 1.0 + 1e-9);
  }
  double dev = 0.0;
  for (Eigen::Index i = 0; i < r.relative_m.rows(); ++i)
    dev = std::max(dev, l.distance_to(r.relative_m.row(i).transpose()));
  CHECK(dev < 1e-12);
  CHECK((r.relative_m.row(r.relative_m.rows() - 1).transpose() - l.end()).norm() < 1e-12);
  // The certificate: jerk_limit_s no lower than limit_s, and no plan beats it.
  CHECK(r.jerk_limit_s >= r.limit_s);
  CHECK(r.duration_s >= r.jerk_limit_s);
}

}  // namespace

TEST_CASE("jerk plan on the circle keeps the third differences within jerk T^3") {
  const Locus circle = make_circle({0.0, 0.0}, 0.02);
  for (double jerk : {10.0, 50.0}) {
    const MintimeInput in = jerk_input(jerk, 1);
    const MintimeResult r = plan_mintime(circle, in);
    check_jerk_plan(circle, in, r);
    // The jerk limit costs time over the acceleration-only limit (1.0102 s), not 20% of it.
    CHECK(r.duration_s > r.limit_s);
    CHECK(r.duration_s < 1.2 * r.limit_s);
  }
}

TEST_CASE("jerk plan stops exactly at the S's curvature jump") {
  const Locus s = make_s_locus();
  const std::vector<double> stops = jerk_stop_points(s);
  REQUIRE(stops.size() == 1);
  CHECK(stops[0] == doctest::Approx(s.segment_start(1)));
  for (int robots : {1, 2}) {
    const MintimeInput in = jerk_input(robots == 1 ? 50.0 : 50.0, robots);
    const MintimeResult r = plan_mintime(s, in);
    check_jerk_plan(s, in, r);
    // A sample at the joint, reached and left within one period's jerk reach: at rest there.
    const auto it = std::find(r.s_m.data(), r.s_m.data() + r.s_m.size(), stops[0]);
    REQUIRE(it != r.s_m.data() + r.s_m.size());
    const Eigen::Index i = it - r.s_m.data();
    const double reach = 2.0 * in.jerk_m_s3 * std::pow(in.sample_time_s, 3);
    CHECK(r.s_m[i] - r.s_m[i - 1] <= reach);
    CHECK(r.s_m[i + 1] - r.s_m[i] <= reach);
    CHECK(r.stats.corner_stops == 1);
  }
}

TEST_CASE("no jerk limit: the acceleration-only plan to the last bit") {
  const Locus s = make_s_locus();
  MintimeInput plain;
  MintimeInput zero = plain;
  zero.jerk_m_s3 = 0.0;
  const MintimeResult a = plan_mintime(s, plain), b = plan_mintime(s, zero);
  CHECK(a.s_m == b.s_m);
  CHECK(std::isnan(b.jerk_limit_s));
  CHECK(b.relative_jerk_m_s3 == Eigen::Vector2d::Zero());
}

TEST_CASE("two unequal robots split the jerk as the acceleration") {
  const Locus circle = make_circle({0.0, 0.0}, 0.02);
  MintimeInput in;
  in.per_robot_limits = true;
  in.robot_a.amax_m_s2 = {1.0, 1.0};
  in.robot_b.amax_m_s2 = {3.0, 3.0};
  in.robot_a.jerk_m_s3 = {20.0, 20.0};
  in.robot_b.jerk_m_s3 = {60.0, 60.0};
  const MintimeResult r = plan_mintime(circle, in);
  CHECK(r.relative_jerk_m_s3.x() == doctest::Approx(80.0));
  CHECK(worst_difference_ratio(r.robot_a_m, 3, in.robot_a.jerk_m_s3, in.sample_time_s) <= 1.0 + 1e-9);
  CHECK(worst_difference_ratio(r.robot_b_m, 3, in.robot_b.jerk_m_s3, in.sample_time_s) <= 1.0 + 1e-9);
}

TEST_CASE("jerk limits refused with the key named") {
  const Locus s = make_s_locus();
  MintimeInput in;
  in.jerk_m_s3 = -1.0;
  CHECK_THROWS_WITH_AS(plan_mintime(s, in), doctest::Contains("jerk"), InvalidInput);
  in.jerk_m_s3 = 50.0;
  in.variant = MintimeVariant::Thesis;
  CHECK_THROWS_WITH_AS(plan_mintime(s, in), doctest::Contains("jerk"), InvalidInput);
}

TEST_CASE("rest-to-rest jerk time: the seven-phase profile's closed forms") {
  // Jerk-bound only: 4 phases of (d / (2 j))^(1/3).
  CHECK(rest_to_rest_jerk_time(2e-6, 1e9, 1e9, 1.0) == doctest::Approx(4.0 * std::cbrt(1e-6)));
  // Long move: accelerate to v (v / a + a / j), cruise, brake.
  const double t = rest_to_rest_jerk_time(10.0, 1.0, 1.0, 10.0);
  CHECK(t == doctest::Approx(10.0 / 1.0 + 1.0 / 1.0 + 1.0 / 10.0));
}
