#include "core/fork_join.hpp"

#include <chrono>

namespace kinoatlas::detail {

namespace {

// Waits until `value` differs from `old`: spinning, then yielding the core
// (to the thread waited for, where there are more threads than cores),
// then asleep. On the virtual machines this runs on, a thread woken from
// sleep is slow to start (the paired search's meeting checks took 1.6x as
// long with 0.2 ms of spinning as with 2 ms), and the closing steps it
// waits for are 20-500 us apart.
constexpr auto kSpin = std::chrono::milliseconds(2);
constexpr int kBusyPolls = 64;

std::uint64_t await_change(const std::atomic<std::uint64_t>& value, std::uint64_t old) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (int i = 0;; ++i) {
    const std::uint64_t now = value.load(std::memory_order_acquire);
    if (now != old) return now;
    if (i < kBusyPolls) continue;
    if (std::chrono::steady_clock::now() > until) break;
    std::this_thread::yield();
  }
  value.wait(old, std::memory_order_acquire);
  return value.load(std::memory_order_acquire);
}

}  // namespace

ForkJoin::ForkJoin(bool concurrent) {
  if (concurrent) helper_ = std::jthread([this](std::stop_token stop) { serve(stop); });
}

ForkJoin::~ForkJoin() {
  if (!concurrent()) return;
  helper_.request_stop();
  posted_.fetch_add(1);  // wakes the helper, which sees the stop
  posted_.notify_one();
}  // joins

// The hand-over: the task is written before posted_ is raised (release),
// and the helper reads it after seeing the rise (acquire); done_ likewise
// the other way.
void ForkJoin::post(void* task, void (*invoke)(void*)) {
  task_ = task;
  invoke_ = invoke;
  posted_.fetch_add(1, std::memory_order_release);
  posted_.notify_one();
}

void ForkJoin::wait() {
  const std::uint64_t posted = posted_.load(std::memory_order_relaxed);
  for (std::uint64_t done = done_.load(std::memory_order_acquire); done != posted;) done = await_change(done_, done);
}

void ForkJoin::serve(std::stop_token stop) {
  std::uint64_t seen = 0;
  for (;;) {
    seen = await_change(posted_, seen);
    if (stop.stop_requested()) return;
    try {
      invoke_(task_);
    } catch (...) {
      helper_error_ = std::current_exception();
    }
    done_.store(seen, std::memory_order_release);
    done_.notify_one();
  }
}

}  // namespace kinoatlas::detail
