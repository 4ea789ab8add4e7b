#include <doctest/doctest.h>

#include <cmath>

#include "servotraj/errors.hpp"
#include "servotraj/quartic.hpp"

using namespace servotraj;

TEST_CASE("(3.25) meets the knot positions and velocities and its acceleration runs from -3f to 3f") {
  const double T = 0.1, d0 = 0.2, v0 = 0.5, f = 0.3;
  CHECK(quartic_position(d0, v0, f, T, 0.0) == doctest::Approx(d0));
  CHECK(quartic_position(d0, v0, f, T, T) == doctest::Approx(d0 + v0 * T));
  const double h = 1e-6;  // end velocity is v0 + f T (3.20)
  CHECK((quartic_position(d0, v0, f, T, T) - quartic_position(d0, v0, f, T, T - h)) / h ==
        doctest::Approx(v0 + f * T).epsilon(1e-5));
  CHECK(quartic_acceleration(f, T, 0) == doctest::Approx(-3 * f));
  CHECK(quartic_acceleration(f, T, T) == doctest::Approx(3 * f));
  CHECK(quartic_acceleration(f, T, T / 2) == doctest::Approx(1.5 * f));
}

TEST_CASE("interpolation from rest with a lead-in keeps every sampled second difference within 3 max|f|") {
  const double T = 0.1, Ts = 0.002;
  // Knots of two joints with knot-level accelerations up to about 0.3 rad/s^2, lead-in first.
  const int n = 30;
  Eigen::MatrixXd k(n, 2);
  double q1 = 0, v1 = 0, q2 = 1, v2 = 0;
  k.row(0) << q1, q2;
  for (int i = 1; i < n; ++i) {
    k.row(i) << q1, q2;
    const double a1 = i < n - 4 ? 0.3 * std::sin(0.7 * i) : -v1 / T,
                 a2 = i < n - 4 ? -0.25 * std::cos(0.4 * i) : -v2 / T;
    v1 += a1 * T;
    v2 += a2 * T;
    q1 += v1 * T;
    q2 += v2 * T;
  }
  const QuarticSamples s = interpolate_quartic(k, T, Ts);
  REQUIRE(s.q.rows() == (n - 1) * 50 + 1);
  for (int j = 0; j < 2; ++j) {
    double worst = 0;
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) {
      const double prev = i ? s.q(i - 1, j) : s.q(0, j), next = i + 1 < s.q.rows() ? s.q(i + 1, j) : s.q(i, j);
      worst = std::max(worst, std::abs(next - 2 * s.q(i, j) + prev) / (Ts * Ts));
    }
    CHECK(worst <= 3 * s.f_max(j) * (1 + 1e-9));
    CHECK(worst > 2.5 * s.f_max(j));  // the bound is nearly reached, as (3.24) says
    for (int i = 0; i < n; ++i) CHECK(s.q(i * 50, j) == doctest::Approx(k(i, j)).epsilon(1e-12));
  }
  // From rest: the first sample steps are tiny (zero velocity at t = 0).
  CHECK(std::abs(s.q(1, 0) - s.q(0, 0)) / Ts < 3 * s.f_max(0) * Ts);
}

TEST_CASE("interpolation refuses a segment time that is not a whole multiple of the sample time") {
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(3, 1);
  CHECK_THROWS_AS(interpolate_quartic(k, 0.1, 0.003), InvalidInput);
  CHECK_THROWS_AS(interpolate_quartic(k, -0.1, 0.002), InvalidInput);
  CHECK_THROWS_AS(interpolate_quartic(Eigen::MatrixXd::Zero(1, 1), 0.1, 0.002), InvalidInput);
}
