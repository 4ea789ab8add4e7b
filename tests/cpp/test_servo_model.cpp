#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <complex>

#include "belt_fixture.hpp"
#include "servotraj/errors.hpp"
#include "servotraj/servo_model.hpp"

using namespace servotraj;
using namespace servotraj::testing;
using cd = std::complex<double>;

TEST_CASE("belt model poles: two real (-79.8, -14.4 rad/s) and a lightly damped pair at 441 Hz") {
  const BeltParams p;  // Table 2.1 with JM = 1e-5, JL = 2e-5
  const auto poles = belt_model(p).poles();
  REQUIRE(poles.size() == 4);
  std::vector<cd> real, pair;
  for (const cd& z : poles) (std::fabs(z.imag()) < 1e-6 ? real : pair).push_back(z);
  REQUIRE(real.size() == 2);
  REQUIRE(pair.size() == 2);
  std::sort(real.begin(), real.end(), [](cd a, cd b) { return a.real() < b.real(); });
  CHECK(real[0].real() == doctest::Approx(-79.778).epsilon(1e-4));
  CHECK(real[1].real() == doctest::Approx(-14.428).epsilon(1e-4));
  const double wn = std::abs(pair[0]);
  CHECK(wn / (2 * M_PI) == doctest::Approx(441.29).epsilon(1e-4));
  CHECK(-pair[0].real() / wn == doctest::Approx(0.0292).epsilon(2e-3));
  // The same poles from the denominator of (2.11)/(2.12): the state space and the transfer functions agree.
  const auto tf_poles = belt_load_transfer(p).poles();
  for (size_t i = 0; i < 4; ++i) CHECK(std::abs(tf_poles[i] - poles[i]) < 1e-8 * std::abs(poles[i]));
}

TEST_CASE("state-space outputs equal G_M (2.11) and G_L (2.12) at any frequency") {
  const BeltParams p;
  const StateSpace m = belt_model(p);
  const TransferFunction gm = belt_motor_transfer(p), gl = belt_load_transfer(p);
  for (cd s : {cd(0.0, 1.0), cd(-3.0, 50.0), cd(0.0, 2771.0), cd(10.0, -1e4)}) {
    CHECK(std::abs(m.evaluate(s, 0) - gm.evaluate(s)) < 1e-10 * std::abs(gm.evaluate(s)));
    CHECK(std::abs(m.evaluate(s, 2) - gl.evaluate(s)) < 1e-10 * std::abs(gl.evaluate(s)));
  }
  CHECK(gm.dc_gain() == doctest::Approx(1.0));
  CHECK(gl.dc_gain() == doctest::Approx(1.0));
  // Coefficients as printed in (2.12): a1 = KL Kv + Kp Kv DL + KL DL.
  CHECK(gl.den[3] == doctest::Approx(p.KL * p.Kv + p.Kp * p.Kv * p.DL + p.KL * p.DL));
  CHECK(gl.den[0] == doctest::Approx(p.JL * p.JM));
}

TEST_CASE("a stiff belt tends to the rigid model; D.1 and D.2 have their closed forms") {
  BeltParams p;
  p.KL = 1e9;
  const StateSpace flex = belt_model(p), rigid = rigid_belt_model(p);
  for (cd s : {cd(0.0, 1.0), cd(0.0, 30.0), cd(-5.0, 100.0)})
    CHECK(std::abs(flex.evaluate(s, 0) - rigid.evaluate(s, 0)) < 1e-5 * std::abs(rigid.evaluate(s, 0)));
  // (D.1) step response 1 - e^{-Kp t}, exactly at the samples.
  const StateSpace m1 = first_order_model(15.0);
  const auto d1 = discretize_zoh(m1, 0.01);
  const auto y1 = simulate(d1, std::vector<double>(50, 1.0), Eigen::VectorXd::Zero(1));
  for (int k = 0; k < 50; ++k) CHECK(y1(k, 0) == doctest::Approx(1.0 - std::exp(-15.0 * 0.01 * k)).epsilon(1e-13));
  // (D.2) poles are the roots of s^2 + Kv s + Kp Kv.
  const auto p2 = second_order_model(15.0, 200.0).poles();
  const double disc = std::sqrt(200.0 * 200.0 - 4 * 15.0 * 200.0);
  CHECK(p2[0].real() == doctest::Approx((-200.0 - disc) / 2));
  CHECK(p2[1].real() == doctest::Approx((-200.0 + disc) / 2));
}

TEST_CASE("ZOH discretisation matches the eigen-decomposition of e^{AT}") {
  const StateSpace m = belt_model(BeltParams{});
  const DiscreteStateSpace d = discretize_zoh(m, kT);
  Eigen::ComplexEigenSolver<Eigen::MatrixXd> es(m.A);
  const Eigen::MatrixXcd V = es.eigenvectors();
  const Eigen::VectorXcd lam = es.eigenvalues();
  Eigen::MatrixXcd ead = V * (lam * kT).array().exp().matrix().asDiagonal() * V.inverse();
  // Bd = A^{-1} (Ad - I) B, valid since A is invertible.
  Eigen::MatrixXd bd = m.A.fullPivLu().solve((ead.real() - Eigen::MatrixXd::Identity(4, 4)) * m.B);
  CHECK((d.Ad - ead.real()).cwiseAbs().maxCoeff() < 1e-10);
  CHECK((d.Bd - bd).cwiseAbs().maxCoeff() < 1e-10);
  CHECK(ead.imag().cwiseAbs().maxCoeff() < 1e-10);
}

TEST_CASE("step response from partial fractions: G(0) and s(0) = 0, s'(0) = 0 for relative degree 4") {
  const StepResponse sl = step_response(belt_load_transfer(BeltParams{}));
  CHECK(sl.real_pole.size() == 2);
  CHECK(sl.osc_sigma.size() == 1);
  CHECK(sl.dc == doctest::Approx(1.0));
  CHECK(std::fabs(sl(0.0)) < 1e-12);
  CHECK(std::fabs(sl(1e-7)) < 1e-12);  // ~ t^4: no jump, no slope
  CHECK(sl(5.0) == doctest::Approx(1.0).epsilon(1e-12));
  const StepResponse s1 = step_response({{15.0}, {1.0, 15.0}});
  CHECK(s1(0.1) == doctest::Approx(1.0 - std::exp(-1.5)).epsilon(1e-14));
  CHECK_THROWS_AS(step_response({{1.0}, {1.0, 2.0, 1.0}}), InvalidInput);  // repeated pole
}

TEST_CASE("exact discretisation and the analytic solution (2.15)-(2.17) agree to 1e-9 rad on the demo move") {
  const BeltParams p;
  const StateSpace m = belt_model(p);
  const DiscreteStateSpace d = discretize_zoh(m, kT);
  const double start = 0.4;
  const Profile prof = plan_trapezoid(start, kDemoDistance, kVmax, kAmax);
  const std::vector<double> u = sample_profile(prof, kT, 2000);  // the move and 0.25 s after it
  const Eigen::MatrixXd y = simulate_from_rest(m, d, u, start);
  std::vector<double> t(u.size());
  for (size_t k = 0; k < u.size(); ++k) t[k] = static_cast<double>(k) * kT;
  const auto thm = analytic_response(step_response(belt_motor_transfer(p)), u, kT, start, t);
  const auto thl = analytic_response(step_response(belt_load_transfer(p)), u, kT, start, t);
  double em = 0.0, el = 0.0;
  for (size_t k = 0; k < u.size(); ++k) {
    em = std::max(em, std::fabs(y(static_cast<Eigen::Index>(k), 0) - thm[k]));
    el = std::max(el, std::fabs(y(static_cast<Eigen::Index>(k), 2) - thl[k]));
  }
  MESSAGE("max |sim - analytic|: motor " << em << " rad, load " << el << " rad");
  CHECK(em < 1e-9);
  CHECK(el < 1e-9);
  // Not trivially equal: the load lags the reference by a large amount mid-move.
  CHECK(std::fabs(thl[u.size() / 8] - u[u.size() / 8]) > 0.1);
}

TEST_CASE("invalid belt parameters are rejected by name") {
  BeltParams p;
  p.JM = 0.0;
  CHECK_THROWS_AS(belt_model(p), InvalidInput);
  p = BeltParams{};
  p.KL = std::nan("");
  CHECK_THROWS_AS(belt_model(p), InvalidInput);
  p = BeltParams{};
  p.DL = -1.0;
  try {
    p.validate();
    FAIL("expected a throw");
  } catch (const InvalidInput& e) {
    CHECK(std::string(e.what()).find("DL") != std::string::npos);
  }
  CHECK_THROWS_AS(discretize_zoh(belt_model(BeltParams{}), -1.0), InvalidInput);
  CHECK_THROWS_AS(simulate(discretize_zoh(belt_model(BeltParams{}), kT), {1.0}, Eigen::VectorXd::Zero(3)),
                  InvalidInput);
}
