#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <complex>

#include "belt_fixture.hpp"
#include "servotraj/compensator.hpp"
#include "servotraj/errors.hpp"

using namespace servotraj;
using namespace servotraj::testing;
using cd = std::complex<double>;

namespace {

// (H r)(t) by quadrature of the impulse response h(tau) = gamma^4 tau^3 e^{-gamma tau} / 6 against the
// continuous profile: independent of every state-space code path.
double filtered_reference(const Profile& prof, double gamma, double t) {
  const int n = 40000;
  const double tmax = 0.4, h = tmax / n;
  double acc = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double tau = i * h;
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    const double k = std::pow(gamma, 4) * tau * tau * tau * std::exp(-gamma * tau) / 6.0;
    acc += w * k * prof.evaluate(t - tau).position_rad;
  }
  return acc * h / 3.0;
}

struct Run {
  Profile prof;
  std::vector<double> r, u;
  Eigen::MatrixXd y_comp, y_plain;
  size_t k_end;
};

Run demo_run(CompensatorHold hold = CompensatorHold::FohAverage) {
  const BeltParams p;
  Run run;
  run.prof = plan_trapezoid(0.0, kDemoDistance, kVmax, kAmax);
  run.r = sample_profile(run.prof, kT, 8000);  // 1 s after the move
  run.k_end = static_cast<size_t>(std::ceil(run.prof.duration_s / kT));
  run.u = compensate(p, kGamma, run.r, kT, hold);
  const StateSpace m = belt_model(p);
  const DiscreteStateSpace d = discretize_zoh(m, kT);
  run.y_comp = simulate_from_rest(m, d, run.u, 0.0);
  run.y_plain = simulate_from_rest(m, d, run.r, 0.0);
  return run;
}

// First index from which |theta_l - target| stays within tol; returns the time after the reference's end.
double settling_after_end(const Eigen::MatrixXd& y, double target, double tol, size_t k_end) {
  size_t last_out = 0;
  for (size_t k = 0; k < static_cast<size_t>(y.rows()); ++k)
    if (std::fabs(y(static_cast<Eigen::Index>(k), 2) - target) > tol) last_out = k;
  return (static_cast<double>(last_out + 1) - static_cast<double>(k_end)) * kT;
}

}  // namespace

TEST_CASE("F = H / G_L: transfer function, realisation and the identity F G_L = H") {
  const BeltParams p;
  const TransferFunction f = compensator_transfer(p, kGamma), h = desired_filter(kGamma), gl = belt_load_transfer(p);
  const StateSpace fs = compensator_state_space(p, kGamma);
  for (cd s : {cd(0.0, 0.0), cd(0.0, 10.0), cd(-20.0, 300.0), cd(0.0, 2771.0), cd(0.0, 1e5)}) {
    CHECK(std::abs(f.evaluate(s) * gl.evaluate(s) - h.evaluate(s)) < 1e-10 * std::abs(h.evaluate(s)) + 1e-300);
    CHECK(std::abs(fs.evaluate(s, 0) - f.evaluate(s)) < 1e-9 * std::abs(f.evaluate(s)));
    CHECK(std::abs(fs.evaluate(s, 1) - h.evaluate(s)) < 1e-9 * std::abs(h.evaluate(s)) + 1e-300);
  }
  CHECK(f.dc_gain() == doctest::Approx(1.0));
  // Biproper: the feedthrough is F(inf) = gamma^4 a4 / a0.
  CHECK(fs.D(0, 0) == doctest::Approx(std::pow(kGamma, 4) * gl.den[0] / gl.num[0]).epsilon(1e-12));
  for (const cd& z : fs.poles()) CHECK(z.real() == doctest::Approx(-kGamma));
}

TEST_CASE("the load under u follows H applied to the reference within 3e-5 rad") {
  // Bound: the compensator interpolates r linearly between samples (error <= amax T^2 / 8 = 8.4e-6 rad,
  // which H, a positive kernel of gain 1, does not enlarge) and holds the interval mean of F r (error
  // about amax T^2 / 12 = 5.6e-6 rad at low frequency, the rest above the sample rate where G_L is
  // ~1e-9); 3e-5 rad leaves a margin of about 2 over these.
  const Run run = demo_run();
  double err = 0.0;
  for (size_t k = 0; k < run.k_end + 2400; k += 13) {
    const double hr = filtered_reference(run.prof, kGamma, static_cast<double>(k) * kT);
    err = std::max(err, std::fabs(run.y_comp(static_cast<Eigen::Index>(k), 2) - hr));
  }
  MESSAGE("max |theta_l - H r| = " << err << " rad (FohAverage)");
  CHECK(err < 3e-5);
  // The naive discretisation (sample F r at kT, hold) lags by half a sample: about vmax T / 2 = 1.5e-3 rad.
  const Run naive = demo_run(CompensatorHold::ZohSample);
  double err_naive = 0.0;
  for (size_t k = 0; k < run.k_end; k += 13) {
    const double hr = filtered_reference(run.prof, kGamma, static_cast<double>(k) * kT);
    err_naive = std::max(err_naive, std::fabs(naive.y_comp(static_cast<Eigen::Index>(k), 2) - hr));
  }
  MESSAGE("max |theta_l - H r| = " << err_naive << " rad (ZohSample)");
  CHECK(err_naive > 20 * err);
  // Half a sample from holding r, half from holding u: one sample of lag at vmax.
  CHECK(err_naive == doctest::Approx(kVmax * kT).epsilon(0.1));
}

TEST_CASE("the compensator's H output equals the quadrature of H r") {
  const BeltParams p;
  const Profile prof = plan_trapezoid(0.0, kDemoDistance, kVmax, kAmax);
  const auto r = sample_profile(prof, kT, 2000);
  const StateSpace fs = compensator_state_space(p, kGamma);
  const auto hr = apply_filter(fs, discretize_filter(fs, kT), r, 1);
  double err = 0.0;
  // Each value is the mean over [kT, (k+1)T), so it belongs to the interval's middle.
  for (size_t k = 0; k < r.size(); k += 37)
    err = std::max(err, std::fabs(hr[k] - filtered_reference(prof, kGamma, (static_cast<double>(k) + 0.5) * kT)));
  CHECK(err < 1.2e-5);  // linear interpolation of r (<= amax T^2 / 8) and the mean against the midpoint
}

TEST_CASE("with compensation the load reaches the target without overshoot or ringing, and far sooner") {
  const Run run = demo_run();
  const double target = kDemoDistance, tol = 1e-4;
  double over_comp = 0.0;
  for (Eigen::Index k = 0; k < run.y_comp.rows(); ++k) over_comp = std::max(over_comp, run.y_comp(k, 2) - target);
  CHECK(over_comp < 1e-6);
  const double ts_comp = settling_after_end(run.y_comp, target, tol, run.k_end);
  const double ts_plain = settling_after_end(run.y_plain, target, tol, run.k_end);
  MESSAGE("settling to 1e-4 rad after the reference ends: compensated " << ts_comp << " s, uncompensated " << ts_plain
                                                                        << " s");
  CHECK(ts_comp < 0.12);  // H's own settling: four poles at -130 rad/s
  CHECK(ts_plain > 5 * ts_comp);
  // Without compensation: lag from the slow servo pole at the end of the reference.
  CHECK(target - run.y_plain(static_cast<Eigen::Index>(run.k_end), 2) > 0.5);
  // With compensation the load differs from the oscillation-free H r by less than 3e-6 rad after the end.
  double dev = 0.0;
  for (size_t k = run.k_end; k < run.k_end + 400; k += 7)
    dev = std::max(dev, std::fabs(run.y_comp(static_cast<Eigen::Index>(k), 2) -
                                  filtered_reference(run.prof, kGamma, static_cast<double>(k) * kT)));
  CHECK(dev < 3e-6);
}

TEST_CASE("a rigid-model compensator H / G_rigid is realised by the same construction") {
  const BeltParams p;
  const StateSpace fr = inverse_filter_state_space(rigid_belt_transfer(p), kGamma);
  const TransferFunction g = rigid_belt_transfer(p), h = desired_filter(kGamma);
  for (cd s : {cd(0.0, 5.0), cd(-3.0, 400.0)})
    CHECK(std::abs(fr.evaluate(s, 0) * g.evaluate(s) - h.evaluate(s)) < 1e-9 * std::abs(h.evaluate(s)));
  CHECK(fr.D(0, 0) == 0.0);  // strictly proper: the rigid model has relative degree 2 only
}

TEST_CASE("the analytic solution also agrees with the simulation under the compensated input") {
  const BeltParams p;
  const Profile prof = plan_trapezoid(0.0, kDemoDistance, kVmax, kAmax);
  const auto r = sample_profile(prof, kT, 2000);
  const auto u = compensate(p, kGamma, r, kT);
  const StateSpace m = belt_model(p);
  const auto y = simulate_from_rest(m, discretize_zoh(m, kT), u, 0.0);
  std::vector<double> t;
  for (size_t k = 0; k < u.size(); k += 3) t.push_back(static_cast<double>(k) * kT);
  const auto thl = analytic_response(step_response(belt_load_transfer(p)), u, kT, 0.0, t);
  double e = 0.0;
  for (size_t i = 0; i < t.size(); ++i) e = std::max(e, std::fabs(thl[i] - y(static_cast<Eigen::Index>(3 * i), 2)));
  CHECK(e < 1e-9);
}

TEST_CASE("input shapers match the standard impulse tables") {
  // Zero damping: ZV [1/2, 1/2], ZVD [1/4, 1/2, 1/4], EI (V = 5%) [0.2625, 0.475, 0.2625] at 0, T/2, T.
  const InputShaper zv = make_shaper("zv", 100.0, 0.0), zvd = make_shaper("zvd", 100.0, 0.0),
                    ei = make_shaper("ei", 100.0, 0.0);
  CHECK(zv.amplitudes[0] == doctest::Approx(0.5));
  CHECK(zv.times_s[1] == doctest::Approx(0.005));
  CHECK(zvd.amplitudes[0] == doctest::Approx(0.25));
  CHECK(zvd.amplitudes[1] == doctest::Approx(0.5));
  CHECK(zvd.times_s[2] == doctest::Approx(0.01));
  CHECK(ei.amplitudes[0] == doctest::Approx(0.2625));
  CHECK(ei.amplitudes[1] == doctest::Approx(0.475));
  CHECK(ei.amplitudes[2] == doctest::Approx(0.2625));
  // Damped: K = exp(-zeta pi / sqrt(1 - zeta^2)), ZV [1, K]/(1 + K) at 0 and half the damped period.
  const double z = 0.1, K = std::exp(-z * M_PI / std::sqrt(1 - z * z));
  const InputShaper zvdamp = make_shaper("zv", 50.0, z);
  CHECK(zvdamp.amplitudes[0] == doctest::Approx(1 / (1 + K)));
  CHECK(zvdamp.times_s[1] == doctest::Approx(0.5 / (50.0 * std::sqrt(1 - z * z))));
  const InputShaper zvddamp = make_shaper("zvd", 50.0, z);
  CHECK(zvddamp.amplitudes[1] == doctest::Approx(2 * K / ((1 + K) * (1 + K))));
  // Residual vibration: zero at the design mode for ZV and ZVD, the tolerance for EI, and ZVD/EI are
  // robust to a 20% frequency error where ZV is not.
  CHECK(zvdamp.residual_vibration(50.0, z) < 1e-12);
  CHECK(zvddamp.residual_vibration(50.0, z) < 1e-12);
  CHECK(ei.residual_vibration(100.0, 0.0) == doctest::Approx(0.05));
  CHECK(zv.residual_vibration(120.0, 0.0) > 0.3);
  CHECK(zvd.residual_vibration(120.0, 0.0) < 0.1);
  CHECK(ei.residual_vibration(120.0, 0.0) < 0.06);
  CHECK(make_shaper("none", 1.0, 0.0).residual_vibration(10.0, 0.0) == doctest::Approx(1.0));
  CHECK_THROWS_AS(make_shaper("zvdd", 1.0, 0.0), InvalidInput);
  CHECK_THROWS_AS(make_shaper("zv", 1.0, 1.0), InvalidInput);
}

TEST_CASE("shaped reference: a convex combination of delayed profiles keeps the limits and the target") {
  const Profile prof = plan_trapezoid(0.0, kDemoDistance, kVmax, kAmax);
  const InputShaper sh = make_shaper("zvd", 441.3, 0.0292);
  const long n = sample_count(prof, kT, 200);
  const auto rs = shape_profile(prof, sh, kT, n);
  CHECK(rs.front() == 0.0);
  CHECK(rs.back() == doctest::Approx(kDemoDistance).epsilon(1e-14));
  for (size_t i = 2; i < rs.size(); ++i)
    CHECK(std::fabs(rs[i] - 2 * rs[i - 1] + rs[i - 2]) / (kT * kT) <= kAmax * (1 + 1e-9) + 1e-6);
}
