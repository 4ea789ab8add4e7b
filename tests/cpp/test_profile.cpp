#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "servotraj/errors.hpp"
#include "servotraj/profile.hpp"

using namespace servotraj;

namespace {
constexpr double kVmax = 24.0, kAmax = 4314.0, kT = 125e-6;

// Sampled limits: |second difference|/T^2 <= amax and |first difference|/T <= vmax (within rounding).
void check_sampled_limits(const std::vector<double>& r, double T, double vmax, double amax) {
  const double tol = 1e-9;
  for (size_t i = 1; i < r.size(); ++i) CHECK(std::fabs(r[i] - r[i - 1]) / T <= vmax * (1 + tol) + 1e-9);
  for (size_t i = 2; i < r.size(); ++i)
    CHECK(std::fabs(r[i] - 2 * r[i - 1] + r[i - 2]) / (T * T) <= amax * (1 + tol) + 1e-6);
}
}  // namespace

TEST_CASE("trapezoid and triangle durations are the closed forms of (2.1)-(2.4)") {
  const double d_switch = kVmax * kVmax / kAmax;  // 0.13352 rad
  CHECK(d_switch == doctest::Approx(0.133519).epsilon(1e-5));
  const Profile tri = plan_trapezoid(0.0, 0.1, kVmax, kAmax);
  CHECK(tri.duration_s == doctest::Approx(2.0 * std::sqrt(0.1 / kAmax)).epsilon(1e-14));
  CHECK(tri.peak_velocity_rad_s < kVmax);
  CHECK(tri.segments.size() == 2);
  const Profile trap = plan_trapezoid(0.0, M_PI, kVmax, kAmax);
  CHECK(trap.duration_s == doctest::Approx(M_PI / kVmax + kVmax / kAmax).epsilon(1e-14));
  CHECK(trap.duration_s == doctest::Approx(0.136462).epsilon(1e-5));
  CHECK(trap.segments.size() == 3);
  CHECK(trap.evaluate(trap.duration_s / 2).velocity_rad_s == doctest::Approx(kVmax));
  // Both formulas meet at the switch distance.
  CHECK(trapezoid_duration(d_switch, kVmax, kAmax) == doctest::Approx(2.0 * kVmax / kAmax).epsilon(1e-14));
  CHECK(trapezoid_duration(d_switch * (1 + 1e-12), kVmax, kAmax) ==
        doctest::Approx(2.0 * kVmax / kAmax).epsilon(1e-10));
}

TEST_CASE("profile state is continuous, ends at rest at the target, and is bounded") {
  const Profile p = plan_trapezoid(0.3, M_PI, kVmax, kAmax);
  const ProfileState end = p.evaluate(p.duration_s);
  CHECK(end.position_rad == doctest::Approx(0.3 + M_PI).epsilon(1e-15));
  CHECK(end.velocity_rad_s == 0.0);
  // Just before the end the segment polynomial reaches the target too (no jump at duration_s).
  const ProfileState pre = p.evaluate(p.duration_s * (1 - 1e-12));
  CHECK(std::fabs(pre.position_rad - (0.3 + M_PI)) < 1e-12);
  CHECK(std::fabs(pre.velocity_rad_s) < 1e-6);
  for (int i = 0; i <= 1000; ++i) {
    const ProfileState s = p.evaluate(p.duration_s * i / 1000.0);
    CHECK(std::fabs(s.velocity_rad_s) <= kVmax * (1 + 1e-12));
    CHECK(std::fabs(s.acceleration_rad_s2) <= kAmax * (1 + 1e-12));
  }
  for (double t : p.switch_times()) {  // position continuous across every switch
    CHECK(std::fabs(p.evaluate(t * (1 - 1e-13)).position_rad - p.evaluate(t * (1 + 1e-13)).position_rad) < 1e-12);
  }
}

TEST_CASE("negative distance and non-zero start mirror the positive move") {
  const Profile a = plan_trapezoid(0.0, 1.0, kVmax, kAmax);
  const Profile b = plan_trapezoid(5.0, -1.0, kVmax, kAmax);
  CHECK(a.duration_s == doctest::Approx(b.duration_s).epsilon(1e-15));
  for (int i = 0; i <= 50; ++i) {
    const double t = a.duration_s * i / 50.0;
    CHECK(b.evaluate(t).position_rad - 5.0 == doctest::Approx(-a.evaluate(t).position_rad).epsilon(1e-12));
  }
  const auto r = sample_profile(b, kT, 10);
  CHECK(r.front() == 5.0);
  CHECK(r.back() == doctest::Approx(4.0).epsilon(1e-15));
  check_sampled_limits(r, kT, kVmax, kAmax);
}

TEST_CASE("zero distance is a valid empty move") {
  const Profile p = plan_trapezoid(1.5, 0.0, kVmax, kAmax);
  CHECK(p.duration_s == 0.0);
  CHECK(p.segments.empty());
  const auto r = sample_profile(p, kT);
  REQUIRE(r.size() == 1);
  CHECK(r[0] == 1.5);
  CHECK(sample_profile(p, kT, 4).size() == 5);
}

TEST_CASE("sampling at T for a zero-order-hold servo keeps the limits on the samples") {
  for (double d : {1e-4, 0.05, 0.1335, 0.2, M_PI, 20.0}) {
    const Profile p = plan_trapezoid(0.0, d, kVmax, kAmax);
    const auto r = sample_profile(p, kT, 3);
    CHECK(static_cast<long>(r.size()) == static_cast<long>(std::ceil(p.duration_s / kT)) + 4);
    CHECK(r.front() == 0.0);
    CHECK(r.back() == doctest::Approx(d).epsilon(1e-15));
    check_sampled_limits(r, kT, kVmax, kAmax);
  }
}

TEST_CASE("batch durations equal single calls, with broadcast limits") {
  const std::vector<double> d = {0.0, -0.05, 0.2, 3.0};
  const auto one = trapezoid_durations(d, {kVmax}, {kAmax});
  const auto many = trapezoid_durations(d, {kVmax, 1.0, 2.0, 3.0}, {kAmax, 10.0, 20.0, 30.0});
  for (size_t i = 0; i < d.size(); ++i) CHECK(one[i] == trapezoid_duration(d[i], kVmax, kAmax));
  CHECK(many[3] == doctest::Approx(3.0 / 3.0 + 3.0 / 30.0));
  CHECK_THROWS_AS(trapezoid_durations(d, {1.0, 2.0}, {kAmax}), InvalidInput);
}

TEST_CASE("bad limits are rejected by name") {
  const double inf = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(plan_trapezoid(0.0, 1.0, 0.0, kAmax), InvalidInput);
  CHECK_THROWS_AS(plan_trapezoid(0.0, 1.0, kVmax, -1.0), InvalidInput);
  CHECK_THROWS_AS(plan_trapezoid(0.0, 1.0, std::nan(""), kAmax), InvalidInput);
  CHECK_THROWS_AS(plan_trapezoid(0.0, inf, kVmax, kAmax), InvalidInput);
  CHECK_THROWS_AS(plan_trapezoid(std::nan(""), 1.0, kVmax, kAmax), InvalidInput);
  CHECK_THROWS_AS(sample_profile(plan_trapezoid(0.0, 1.0, kVmax, kAmax), 0.0), InvalidInput);
  CHECK_THROWS_AS(sample_profile(plan_trapezoid(0.0, 1.0, kVmax, kAmax), 1e-14), InvalidInput);
  try {
    plan_trapezoid(0.0, 1.0, kVmax, 0.0);
  } catch (const InvalidInput& e) {
    CHECK(std::string(e.what()).find("amax") != std::string::npos);
  }
}

TEST_CASE("S-curve durations: pure-jerk, amax-reaching and cruising cases") {
  // Short move, neither amax nor vmax reached: T = 4 (d / (2 J))^(1/3).
  CHECK(scurve_duration(1.0, 1.0, 1.0, 1.0) == doctest::Approx(4.0 * std::cbrt(0.5)).epsilon(1e-14));
  // Long move reaching both: T = d/V + V/A + A/J.
  CHECK(scurve_duration(M_PI, kVmax, kAmax, 1e6) ==
        doctest::Approx(M_PI / kVmax + kVmax / kAmax + kAmax / 1e6).epsilon(1e-14));
  // amax reached, vmax not: vp solves vp^2/A + vp A/J = d, T = 2 (vp/A + A/J).
  const double A = 10.0, J = 100.0, V = 100.0, d = 5.0;
  const double vp = 0.5 * A * (-A / J + std::sqrt(A * A / (J * J) + 4 * d / A));
  CHECK(scurve_duration(d, V, A, J) == doctest::Approx(2 * (vp / A + A / J)).epsilon(1e-14));
  // vmax below amax^2/J: the acceleration is a triangle reaching sqrt(V J).
  CHECK(scurve_duration(10.0, 1.0, 10.0, 1.0) ==
        doctest::Approx(10.0 / 1.0 + 2.0 * std::sqrt(1.0 / 1.0)).epsilon(1e-14));
  // Very large jerk tends to the trapezoid.
  CHECK(scurve_duration(M_PI, kVmax, kAmax, 1e12) ==
        doctest::Approx(trapezoid_duration(M_PI, kVmax, kAmax)).epsilon(1e-8));
}

TEST_CASE("S-curve respects vmax, amax, jmax and ends at rest at the target") {
  for (double d : {1e-3, 0.05, 0.5, -M_PI}) {
    const double J = 2e6;
    const Profile p = plan_scurve(0.2, d, kVmax, kAmax, J);
    CHECK(p.duration_s == doctest::Approx(scurve_duration(d, kVmax, kAmax, J)).epsilon(1e-15));
    const ProfileState end = p.evaluate(p.duration_s * (1 - 1e-13));
    CHECK(std::fabs(end.position_rad - (0.2 + d)) < 1e-11);
    CHECK(std::fabs(end.velocity_rad_s) < 1e-6);
    CHECK(std::fabs(end.acceleration_rad_s2) < 1e-3);
    double prev_a = 0.0;
    const int n = 4000;
    for (int i = 0; i <= n; ++i) {
      const double t = p.duration_s * i / n;
      const ProfileState s = p.evaluate(t);
      CHECK(std::fabs(s.velocity_rad_s) <= kVmax * (1 + 1e-12));
      CHECK(std::fabs(s.acceleration_rad_s2) <= kAmax * (1 + 1e-12));
      if (i > 0) CHECK(std::fabs(s.acceleration_rad_s2 - prev_a) <= J * p.duration_s / n * (1 + 1e-9) + 1e-9);
      prev_a = s.acceleration_rad_s2;
    }
    check_sampled_limits(sample_profile(p, kT, 2), kT, kVmax, kAmax);
  }
}
