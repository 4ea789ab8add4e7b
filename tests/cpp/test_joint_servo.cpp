#include <doctest/doctest.h>

#include <cmath>

#include "servotraj/errors.hpp"
#include "servotraj/joint_servo.hpp"

using namespace servotraj;

TEST_CASE("(3.9) with Kv = 4 Kp follows a ramp like the critically damped analytic response") {
  // Kp 30, Kv 120: s^2 + 120 s + 3600 = (s + 60)^2. From rest, r(t) = t gives
  // q(t) = t - 2/w + (2/w + t) exp(-w t), w = 60 1/s; its acceleration peaks at w / e = 22 rad/s^2.
  const double Ts = 0.002, w = 60.0;
  const int n = 251;
  Eigen::MatrixXd ref(n, 1);
  for (int k = 0; k < n; ++k) ref(k, 0) = k * Ts;
  const Eigen::MatrixXd q = simulate_joint_servo(ref, Ts, JointServoParams{30.0, 120.0, 100.0});
  double worst = 0.0;
  for (int k = 0; k < n; ++k) {
    const double t = k * Ts, exact = t - 2.0 / w + (2.0 / w + t) * std::exp(-w * t);
    worst = std::max(worst, std::abs(q(k, 0) - exact));
  }
  CHECK(worst < 1e-9);
  CHECK(ref(n - 1, 0) - q(n - 1, 0) == doctest::Approx(2.0 / w).epsilon(1e-6));  // the steady ramp lag 2/w
}

TEST_CASE("a saturated servo accelerates at its limit: q = a t^2 / 2 on a large step") {
  const double Ts = 0.002, a = 0.9;
  const int n = 101;
  Eigen::MatrixXd ref = Eigen::MatrixXd::Ones(n, 2);
  ref(0, 0) = ref(0, 1) = 0.0;  // starts at rest on 0, then a step to 1 rad (and the same on a second joint)
  ref.col(1) *= -1.0;
  const Eigen::MatrixXd q = simulate_joint_servo(ref, Ts, JointServoParams{30.0, 120.0, a});
  for (int k = 10; k < n; ++k) {
    const double t = k * Ts;
    CHECK(q(k, 0) == doctest::Approx(0.5 * a * t * t).epsilon(1e-4));
    CHECK(q(k, 1) == doctest::Approx(-0.5 * a * t * t).epsilon(1e-4));
  }
  for (int k = 1; k + 1 < n; ++k)
    CHECK(std::abs(q(k + 1, 0) - 2 * q(k, 0) + q(k - 1, 0)) / (Ts * Ts) <= a * (1 + 1e-6));
}

TEST_CASE("the servo starts on the first reference sample and holds a constant reference") {
  const Eigen::MatrixXd ref = Eigen::MatrixXd::Constant(20, 3, 0.7);
  const Eigen::MatrixXd q = simulate_joint_servo(ref, 0.002, JointServoParams{});
  CHECK((q.array() - 0.7).abs().maxCoeff() == 0.0);
  CHECK(simulate_joint_servo(Eigen::MatrixXd(0, 2), 0.002, JointServoParams{}).rows() == 0);
}

TEST_CASE("non-positive gains, limit, sample time or substeps are bad input") {
  const Eigen::MatrixXd ref = Eigen::MatrixXd::Zero(3, 1);
  CHECK_THROWS_WITH_AS(simulate_joint_servo(ref, 0.002, JointServoParams{-1.0, 120.0, 0.9}), doctest::Contains("kp"),
                       InvalidInput);
  CHECK_THROWS_AS(simulate_joint_servo(ref, 0.002, JointServoParams{30.0, 0.0, 0.9}), InvalidInput);
  CHECK_THROWS_AS(simulate_joint_servo(ref, 0.002, JointServoParams{30.0, 120.0, std::nan("")}), InvalidInput);
  CHECK_THROWS_AS(simulate_joint_servo(ref, 0.0, JointServoParams{}), InvalidInput);
  CHECK_THROWS_AS(simulate_joint_servo(ref, 0.002, JointServoParams{}, 0), InvalidInput);
}
