// Belt-drive benchmark in C++ alone: simulation throughput and profile time (prints figures, no checks).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "servotraj/profile.hpp"
#include "servotraj/servo_model.hpp"

using namespace servotraj;

int main() {
  const double T = 125e-6;
  const StateSpace m = belt_model(BeltParams{});
  const DiscreteStateSpace d = discretize_zoh(m, T);
  const size_t n = 1000000;
  std::vector<double> u(n);
  for (size_t k = 0; k < n; ++k) u[k] = std::sin(1e-4 * static_cast<double>(k));
  double best = 1e9, sink = 0.0;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd y = simulate(d, u, Eigen::VectorXd::Zero(4));
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    sink += y(static_cast<Eigen::Index>(n - 1), 2);
  }
  std::printf("belt 4th-order simulation: %.3g samples/s (%zu samples)\n", static_cast<double>(n) / best, n);
  const int np = 1000000;
  double best_p = 1e9;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < np; ++i) sink += trapezoid_duration(1e-6 * i, 24.0, 4314.0);
    best_p = std::min(best_p, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("trapezoid duration: %.3g ns per profile\n", best_p / np * 1e9);
  std::printf("(checksum %g)\n", sink);
  return 0;
}
