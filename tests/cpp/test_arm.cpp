#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "servotraj/arm.hpp"
#include "servotraj/errors.hpp"

using namespace servotraj;

TEST_CASE("closed-form FK follows (3.12) and agrees with the KDL chain, mirrored or not") {
  for (const ArmParams& p : {performer_mk2(), performer_mk3()}) {
    const Arm arm(p);
    const Eigen::Vector2d q(0.3, 1.1);
    const Eigen::Vector2d local(p.l2_m * std::sin(0.3) + p.l3_m * std::sin(1.4),
                                p.l2_m * std::cos(0.3) + p.l3_m * std::cos(1.4));
    CHECK((arm.fk_local(q) - local).norm() < 1e-15);
    const double x = p.mirrored ? p.base_m.x() - local.x() : p.base_m.x() + local.x();  // (3.1)
    CHECK(arm.fk(q).x() == doctest::Approx(x).epsilon(1e-14));
    CHECK((arm.fk(q) - arm.fk_kdl(q)).norm() < 1e-12);
  }
}

TEST_CASE("KDL Jacobian matches central differences of the FK") {
  const Arm arm(performer_mk3());
  const Eigen::Vector2d q(-0.2, 0.9);
  const Eigen::Matrix2d J = arm.jacobian(q);
  const double h = 1e-6;
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d dq = Eigen::Vector2d::Zero();
    dq(j) = h;
    const Eigen::Vector2d col = (arm.fk(q + dq) - arm.fk(q - dq)) / (2 * h);
    CHECK((J.col(j) - col).norm() < 1e-8);
  }
}

TEST_CASE("closed-form IK (atan2) inverts the FK and agrees with KDL's LMA IK") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ua(-2.5, 2.5), ub(0.15, 2.9);
  for (const ArmParams& base : {performer_mk2(), performer_mk3()}) {
    for (Elbow e : {Elbow::Positive, Elbow::Negative}) {
      ArmParams p = base;
      p.elbow = e;
      const Arm arm(p);
      for (int i = 0; i < 200; ++i) {
        const double b = (e == Elbow::Positive ? 1 : -1) * ub(rng);
        const Eigen::Vector2d q(ua(rng), b), pt = arm.fk(q);
        Eigen::Vector2d qi;
        REQUIRE(arm.ik(pt, qi));
        CHECK((arm.fk(qi) - pt).norm() < 1e-12);
        CHECK(std::remainder(qi.y() - q.y(), 2 * M_PI) == doctest::Approx(0).scale(1).epsilon(1e-9));
        // KDL from a nearby guess converges to the same branch and angles.
        const Eigen::Vector2d qk = arm.ik_kdl(pt, qi + Eigen::Vector2d(0.05, -0.05));
        CHECK(std::abs(std::remainder(qk.x() - qi.x(), 2 * M_PI)) < 1e-6);
        CHECK(std::abs(std::remainder(qk.y() - qi.y(), 2 * M_PI)) < 1e-6);
      }
    }
  }
}

TEST_CASE("workspace and singularity checks name the point") {
  const Arm arm(performer_mk2());
  Eigen::Vector2d q;
  CHECK_FALSE(arm.ik({0.0, 0.51}, q));  // beyond l2 + l3 = 0.5 m
  CHECK_FALSE(arm.ik({0.0, 0.03}, q));  // inside |l2 - l3| = 0.04 m
  CHECK(arm.manipulability({0.0, 0.5}) == doctest::Approx(0.0).epsilon(1e-6));
  CHECK_THROWS_AS(arm.ik_checked({0.6, 0.0}, "start"), InvalidInput);
  CHECK_THROWS_WITH_AS(arm.require_regular({0.0, 0.4999}, 0.05, "start"), doctest::Contains("singularity"),
                       InvalidInput);
  CHECK_NOTHROW(arm.require_regular({0.25, 0.30}, 0.05, "start"));
  ArmParams bad = performer_mk2();
  bad.l3_m = -0.1;
  CHECK_THROWS_AS(Arm{bad}, InvalidInput);
}
