#include "servotraj/interrupt.hpp"

#include "servotraj/errors.hpp"

#include <atomic>
#include <chrono>
#include <memory>
#include <utility>

namespace servotraj {
namespace {

// Held by shared_ptr so that a poll running in one thread keeps its hook alive while another
// thread replaces it.
std::shared_ptr<const std::function<bool()>> g_poll;  // NOLINT: process-wide by design
std::atomic<bool> g_has_poll{false};
constexpr auto kPollPeriod = std::chrono::milliseconds(20);

}  // namespace

void set_interrupt_poll(std::function<bool()> poll) {
  auto next = poll ? std::make_shared<const std::function<bool()>>(std::move(poll)) : nullptr;
  std::atomic_store(&g_poll, std::shared_ptr<const std::function<bool()>>(std::move(next)));
  g_has_poll.store(static_cast<bool>(std::atomic_load(&g_poll)), std::memory_order_release);
}

void check_interrupt() {
  if (!g_has_poll.load(std::memory_order_relaxed)) return;
  // Per thread, so that two planners in two threads each poll at their own pace.
  thread_local unsigned calls = 0;
  thread_local std::chrono::steady_clock::time_point last{};
  if ((++calls & 63u) != 1u) return;  // the first call of a run polls, then every 64th
  const auto now = std::chrono::steady_clock::now();
  if (now - last < kPollPeriod) return;
  last = now;
  const auto poll = std::atomic_load(&g_poll);
  if (poll && (*poll)()) throw Interrupted("interrupted");
}

}  // namespace servotraj
