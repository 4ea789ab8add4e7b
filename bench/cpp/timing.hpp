#pragma once
// The benchmark programs' one timer: the best of `reps` runs, so that a busy machine's pauses do
// not count.
#include <algorithm>
#include <chrono>

namespace servotraj::bench {

//! Best wall time of `reps` calls of f (ms).
template <class F>
double best_ms(int reps, F&& f) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  return best;
}

}  // namespace servotraj::bench
