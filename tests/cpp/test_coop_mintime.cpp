#include <doctest/doctest.h>

#include <cmath>

#include "servotraj/coop_mintime.hpp"
#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/mono_baseline.hpp"

using namespace servotraj;

namespace {

double rel_err(double x, double ref) { return std::abs(x / ref - 1.0); }

// The plan's own samples within the true bounds, on the locus, and at rest at both ends.
void check_samples(const CoopMinTimePlan& p, const CoopMinTimeInput& in, const Locus& l) {
  const double Ts = in.sample_time_s;
  const Eigen::Index n = p.q.rows();
  for (int j = 0; j < 4; ++j) {
    const JointLimits& lim = j < 2 ? in.limits_a : in.limits_b;
    CHECK(p.max_joint_accel(j) <= lim.accel_max_rad_s2(j % 2));
    CHECK(p.max_joint_vel(j) <= lim.vel_max_rad_s(j % 2));
    CHECK(std::abs(p.q(1, j) - p.q(0, j)) / Ts <= lim.accel_max_rad_s2(j % 2) * Ts);
    CHECK(std::abs(p.q(n - 1, j) - p.q(n - 2, j)) / Ts <= lim.accel_max_rad_s2(j % 2) * Ts);
  }
  CHECK(p.max_locus_distance_m <= in.tolerance_m);
  CHECK((p.pc.row(n - 1).transpose() - l.end()).norm() < 1e-9);
  if (in.vmax_m_s > 0) CHECK(p.max_relative_speed_m_s <= in.vmax_m_s);
  CHECK(p.duration_s == doctest::Approx(static_cast<double>(n - 1) * Ts));
}

}  // namespace

TEST_CASE("joint path derivatives agree with finite differences of the IK") {
  for (const ArmParams& ap : {performer_mk2(), performer_mk3()}) {
    const Arm arm(ap);
    // A curved path p(s) = c + r (cos(s / r), sin(s / r)) through the workspace.
    const Eigen::Vector2d c(0.25, 0.28);
    const double r = 0.02, s = 0.013, h = 1e-5;
    auto p = [&](double t) { return Eigen::Vector2d(c + r * Eigen::Vector2d(std::cos(t / r), std::sin(t / r))); };
    Eigen::Vector2d qm, q0, qp;
    REQUIRE(arm.ik(p(s - h), qm));
    REQUIRE(arm.ik(p(s), q0));
    REQUIRE(arm.ik(p(s + h), qp));
    const Eigen::Vector2d ps = (p(s + h) - p(s - h)) / (2 * h), pss = (p(s + h) - 2 * p(s) + p(s - h)) / (h * h);
    Eigen::Vector2d qs, qss;
    joint_path_derivatives(ap, q0, ps, pss, qs, qss);
    CHECK((qs - (qp - qm) / (2 * h)).norm() < 1e-6 * qs.norm());
    CHECK((qss - (qp - 2 * q0 + qm) / (h * h)).norm() < 1e-3 * qss.norm());
  }
}

TEST_CASE("the split's time gradient (reverse mode through the passes) agrees with central differences") {
  const Locus l = make_s_locus();
  CoopMinTimeInput in;
  in.basis = 6;
  Eigen::MatrixXd c(6, 2);  // a split away from kinks: B takes 40 %, plus a bend
  c << 0.004, -0.003, 0.002, 0.001, -0.0008, 0.0005, 0.0003, -0.0002, 0.0001, 0.0001, -0.00005, 0.00002;
  const double lam = 0.4;
  Eigen::VectorXd g;
  const double t = coop_split_time(l, in, lam, c, 160, &g);
  REQUIRE(std::isfinite(t));
  REQUIRE(g.size() == 13);
  CHECK(coop_split_time(l, in, lam, c, 160) == t);  // the gradient does not change the value
  for (Eigen::Index k = 0; k < g.size(); ++k) {
    const double h = k == 0 ? 1e-6 : 1e-7;
    double fp, fm;
    if (k == 0) {
      fp = coop_split_time(l, in, lam + h, c, 160);
      fm = coop_split_time(l, in, lam - h, c, 160);
    } else {
      Eigen::MatrixXd cp = c, cm = c;
      cp((k - 1) / 2, (k - 1) % 2) += h;
      cm((k - 1) / 2, (k - 1) % 2) -= h;
      fp = coop_split_time(l, in, lam, cp, 160);
      fm = coop_split_time(l, in, lam, cm, 160);
    }
    const double fd = (fp - fm) / (2 * h);
    INFO("parameter " << k << ": adjoint " << g(k) << ", central difference " << fd);
    CHECK(std::abs(g(k) - fd) <= 2e-3 * g.cwiseAbs().maxCoeff());
  }
}

TEST_CASE("single arms on the default task: the independent references within 0.5 %") {
  const Locus l = make_s_locus();
  CoopMinTimeInput in;
  const CoopMinTimePlan a = plan_coop_min_time(l, in, CoopMovers::OnlyA);
  const CoopMinTimePlan b = plan_coop_min_time(l, in, CoopMovers::OnlyB);
  CHECK(rel_err(a.duration_s, 1.9946) <= 0.005);
  CHECK(rel_err(b.duration_s, 2.3713) <= 0.005);
  check_samples(a, in, l);
  check_samples(b, in, l);
  // The still arm does not move.
  CHECK((a.q.col(2).array() - a.q(0, 2)).abs().maxCoeff() < 1e-12);
  CHECK((b.q.col(0).array() - b.q(0, 0)).abs().maxCoeff() < 1e-12);
  // mono_baseline solves the same single-arm problem (no joint speed bound, which does not bind here).
  MonoInput mi;
  mi.speed_limit_m_s = 1e3;
  CHECK(rel_err(a.duration_s, mono_min_time(l, mi).duration_s) <= 0.005);
}

TEST_CASE("the pair on the default task is verified and much faster than either arm alone") {
  const Locus l = make_s_locus();
  CoopMinTimeInput in;
  const CoopMinTimePlan p = plan_coop_min_time(l, in);
  check_samples(p, in, l);
  // The direct-transcription reference is 1.1097 s; issue 14's goal is within 1 %. The polished plan
  // takes 1.116 s (the searched split alone 1.134 s, 1.142 s with finite-difference gradients).
  CHECK(p.polished);
  CHECK(p.duration_s <= 1.1208);
  // Regression: with the rows held at each interval's start only, a joint turning (q_s = 0) let one
  // interval's s'' exceed its bound a node later; the samples showed it (0.9056 rad/s^2) and every
  // bound was lowered by 0.8 % for it. With both ends held the samples need no lowering.
  CHECK(p.limit_scale > 0.998);
  CHECK(p.duration_s >= 1.1097 * 0.99);  // below the reference would mean a bound is not held
  CHECK(p.duration_s < 0.6 * 1.9946);
  const CoopMinTimePlan again = plan_coop_min_time(l, in);
  CHECK(again.duration_s == p.duration_s);
  CHECK(again.coefficients == p.coefficients);
  CHECK(again.evaluations == p.evaluations);
}

TEST_CASE("the polish improves on the searched split, and without it the searched split is planned") {
  const Locus l = make_s_locus();
  CoopMinTimeInput in;
  in.polish_intervals = 0;
  const CoopMinTimePlan searched = plan_coop_min_time(l, in);
  CHECK_FALSE(searched.polished);
  CHECK(searched.polish_iterations == 0);
  check_samples(searched, in, l);
  in.polish_intervals = CoopMinTimeInput{}.polish_intervals;
  const CoopMinTimePlan p = plan_coop_min_time(l, in);
  CHECK(p.polished);
  CHECK(p.polish_time_s < p.basis_time_s);
  CHECK(p.duration_s < searched.duration_s);
  check_samples(p, in, l);
  in.polish_intervals = 5;
  CHECK_THROWS_AS(in.validate(), InvalidInput);
}

TEST_CASE("with the cooperative speed cap 0.035 m/s: pair within 1 % of 2.293 s, A alone within 0.5 % of 2.351 s") {
  const Locus l = make_s_locus();
  CoopMinTimeInput in;
  in.vmax_m_s = 0.035;
  const CoopMinTimePlan p = plan_coop_min_time(l, in);
  const CoopMinTimePlan a = plan_coop_min_time(l, in, CoopMovers::OnlyA);
  CHECK(rel_err(p.duration_s, 2.293) <= 0.01);
  CHECK(rel_err(a.duration_s, 2.351) <= 0.005);
  check_samples(p, in, l);
  check_samples(a, in, l);
}

TEST_CASE("a joint speed bound that binds is held on the samples and slows the plan") {
  const Locus l = make_s_locus();
  CoopMinTimeInput in;
  in.limits_b.vel_max_rad_s = Eigen::Vector2d(0.3, 0.3);  // B alone reaches 0.44 rad/s on beta unbounded
  const CoopMinTimePlan b = plan_coop_min_time(l, in, CoopMovers::OnlyB);
  check_samples(b, in, l);
  CHECK(b.max_joint_vel(3) > 0.29);
  CHECK(b.duration_s > 2.3713 * 1.005);
}

TEST_CASE("bad input and unreachable loci are refused with a reason") {
  const Locus l = make_s_locus();
  CoopMinTimeInput in;
  in.vmax_m_s = -1;
  CHECK_THROWS_AS(plan_coop_min_time(l, in), InvalidInput);
  in = CoopMinTimeInput{};
  in.limits_a.accel_max_rad_s2 = Eigen::Vector2d(0.9, 0.0);
  CHECK_THROWS_AS(plan_coop_min_time(l, in), InvalidInput);
  in = CoopMinTimeInput{};
  in.start_m = Eigen::Vector2d(0.9, 0.9);  // outside both workspaces
  CHECK_THROWS_AS(plan_coop_min_time(l, in, CoopMovers::OnlyA), InvalidInput);
  CHECK_THROWS_AS(plan_coop_min_time(l, in), NoSolution);
}
