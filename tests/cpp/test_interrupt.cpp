#include <doctest/doctest.h>

#include <chrono>
#include <thread>

#include "servotraj/errors.hpp"
#include "servotraj/interrupt.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/time_optimal.hpp"

using namespace servotraj;

namespace {
// Removes the hook whatever the test does, so that no other test sees it.
struct PollGuard {
  ~PollGuard() { set_interrupt_poll({}); }
};
}  // namespace

TEST_CASE("without a hook check_interrupt does nothing") {
  set_interrupt_poll({});
  for (int i = 0; i < 100000; ++i) check_interrupt();
}

TEST_CASE("a hook that asks to stop makes check_interrupt throw Interrupted") {
  PollGuard guard;
  set_interrupt_poll([] { return true; });
  std::this_thread::sleep_for(std::chrono::milliseconds(25));  // past the last poll of this thread
  bool thrown = false;
  for (int i = 0; i < 200 && !thrown; ++i) {
    try {
      check_interrupt();
    } catch (const Interrupted&) {
      thrown = true;
    }
  }
  CHECK(thrown);
}

TEST_CASE("the hook runs at most every ~20 ms however often check_interrupt is called") {
  PollGuard guard;
  int calls = 0;
  set_interrupt_poll([&calls] {
    ++calls;
    return false;
  });
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(100)) check_interrupt();
  CHECK(calls >= 1);
  CHECK(calls <= 7);  // 100 ms / 20 ms, and the first call
}

TEST_CASE("the time-optimal solver polls in its passes and stops at the interrupt") {
  PollGuard guard;
  const Locus s = make_s_locus(0.01);
  CHECK_NOTHROW(solve_time_optimal(s, 1.0, 1e-5));
  set_interrupt_poll([] { return true; });
  std::this_thread::sleep_for(std::chrono::milliseconds(25));  // past the last poll of this thread
  CHECK_THROWS_AS(solve_time_optimal(s, 1.0, 1e-6), Interrupted);
  set_interrupt_poll({});
  CHECK_NOTHROW(solve_time_optimal(s, 1.0, 1e-5));
}
