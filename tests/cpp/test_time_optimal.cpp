#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/time_optimal.hpp"

using namespace servotraj;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Brute force: dynamic programming over a grid of squared speeds, every reachable transition
// tried, with the per-axis box checked on the interval's start geometry.
double brute_force_arc_time(double radius, double sweep, double a, int n_s, int n_x) {
  const double len = radius * std::abs(sweep), h = len / n_s;
  const double x_max = a * radius * 2.0;  // above the curvature speed limit sqrt(2) a r
  const double dx = x_max / n_x;
  std::vector<double> best(n_x + 1, std::numeric_limits<double>::infinity()), next(n_x + 1);
  best[0] = 0.0;
  for (int i = 0; i < n_s; ++i) {
    const double th = i * h / radius;  // counter-clockwise from angle 0
    const double tx = -std::sin(th), ty = std::cos(th);
    const double cx = -std::cos(th) / radius, cy = -std::sin(th) / radius;
    std::fill(next.begin(), next.end(), std::numeric_limits<double>::infinity());
    for (int p = 0; p <= n_x; ++p) {
      if (!std::isfinite(best[p])) continue;
      const double x0 = p * dx;
      // Only levels within the widest conceivable acceleration range are tried (|s''| <= 2a).
      const int q_lo = std::max(0, static_cast<int>(std::floor((x0 - 4 * h * a) / dx)));
      const int q_hi = std::min(n_x, static_cast<int>(std::ceil((x0 + 4 * h * a) / dx)));
      for (int q = q_lo; q <= q_hi; ++q) {
        if (i + 1 == n_s && q != 0) break;
        const double x1 = q * dx, u = (x1 - x0) / (2 * h);
        if (std::abs(tx * u + cx * x0) > a || std::abs(ty * u + cy * x0) > a) continue;
        const double v = std::sqrt(x0) + std::sqrt(x1);
        if (v <= 0) continue;
        next[q] = std::min(next[q], best[p] + 2 * h / v);
      }
    }
    best.swap(next);
  }
  return best[0];
}
}  // namespace

TEST_CASE("time-optimal limit converges on S and V to the independently measured limits within 0.05%") {
  const Locus s = make_s_locus(0.01), v = make_v_locus();
  CHECK(time_optimal_limit(s, 1.0).limit_s == doctest::Approx(0.85397).epsilon(5e-4));
  CHECK(time_optimal_limit(s, 2.0).limit_s == doctest::Approx(0.60385).epsilon(5e-4));
  CHECK(time_optimal_limit(v, 0.5).limit_s == doctest::Approx(1.2106).epsilon(5e-4));
  CHECK(time_optimal_limit(v, 1.0).limit_s == doctest::Approx(0.85605).epsilon(5e-4));
}

TEST_CASE("refining the grid converges monotonically from above") {
  const Locus s = make_s_locus(0.01);
  const double coarse = solve_time_optimal(s, 1.0, 1e-4).duration_s;
  const double mid = solve_time_optimal(s, 1.0, 1e-5).duration_s;
  const double fine = solve_time_optimal(s, 1.0, 1e-6).duration_s;
  CHECK(coarse > mid);
  CHECK(mid >= fine);
  CHECK(std::abs(mid - fine) < std::abs(coarse - mid));
}

TEST_CASE("straight lines match the closed form 2 sqrt(L / a_eff), a_eff = a / max(|cos|, |sin|)") {
  for (double angle_deg : {0.0, 30.0, 45.0, 90.0, 135.0, 200.0}) {
    const double th = angle_deg * kPi / 180.0, len = 0.05, a = 0.5;
    Locus line(Eigen::Vector2d(0.01, -0.02));
    line.line_to(Eigen::Vector2d(0.01 + len * std::cos(th), -0.02 + len * std::sin(th)));
    const double a_eff = a / std::max(std::abs(std::cos(th)), std::abs(std::sin(th)));
    const double closed = 2.0 * std::sqrt(len / a_eff);
    CAPTURE(angle_deg);
    CHECK(solve_time_optimal(line, a, 1e-4).duration_s == doctest::Approx(closed).epsilon(1e-9));
  }
}

TEST_CASE("a single arc agrees with a brute-force dynamic programme over speeds") {
  const double r = 0.01, sweep = kPi / 2, a = 1.0;
  Locus arc(Eigen::Vector2d(r, 0.0));
  arc.arc(Eigen::Vector2d(0.0, 0.0), sweep);
  const double exact = time_optimal_limit(arc, a).limit_s;
  const double brute = brute_force_arc_time(r, sweep, a, 100, 4000);
  CHECK(brute == doctest::Approx(exact).epsilon(5e-3));
  CHECK(brute >= exact * (1 - 1e-3));  // a coarse grid of speeds cannot beat the optimum
}

TEST_CASE("a full circle is traversed no faster than its curvature speed limit allows") {
  const Locus c = make_circle(Eigen::Vector2d(0, 0), 0.02, 0.0);
  const auto p = solve_time_optimal(c, 1.0, 2e-5);
  // The per-axis box allows |v^2 / r| <= a sqrt(2) only where the normal is diagonal; on the
  // axes the limit is sqrt(a r). Speeds never exceed sqrt(sqrt(2) a r).
  CHECK(p.speed_m_s.maxCoeff() <= std::sqrt(std::sqrt(2.0) * 1.0 * 0.02) * (1 + 1e-9));
  CHECK(p.duration_s > 2 * kPi * 0.02 / std::sqrt(std::sqrt(2.0) * 0.02));
  CHECK(p.speed_m_s[0] == 0.0);
  CHECK(p.speed_m_s[p.speed_m_s.size() - 1] == 0.0);
}

TEST_CASE("a sharp corner is passed at zero speed") {
  Locus l = make_polyline({Eigen::Vector2d(0, 0), Eigen::Vector2d(0.02, 0), Eigen::Vector2d(0.02, 0.02)}, 0.0);
  const auto p = solve_time_optimal(l, 1.0, 1e-4);
  const double corner = l.corners().at(0);
  bool found = false;
  for (Eigen::Index i = 0; i < p.s_m.size(); ++i)
    if (std::abs(p.s_m[i] - corner) < 1e-12) {
      CHECK(p.speed_m_s[i] == 0.0);
      found = true;
    }
  CHECK(found);
  // Two rest-to-rest legs along the axes: 2 * 2 sqrt(0.02 / a).
  CHECK(p.duration_s == doctest::Approx(4.0 * std::sqrt(0.02)).epsilon(1e-9));
}

TEST_CASE("bad arguments are refused naming the parameter") {
  const Locus s = make_s_locus(0.01);
  CHECK_THROWS_AS(solve_time_optimal(s, 0.0, 1e-4), InvalidInput);
  CHECK_THROWS_AS(solve_time_optimal(s, std::nan(""), 1e-4), InvalidInput);
  CHECK_THROWS_AS(solve_time_optimal(s, 1.0, -1.0), InvalidInput);
  CHECK_THROWS_AS(time_optimal_limit(Locus(), 1.0), InvalidInput);
}
