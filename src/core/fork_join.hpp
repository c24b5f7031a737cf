#pragma once
// Two tasks at once: one on the calling thread, one on a helper thread kept
// for the purpose (starting a thread costs tens of microseconds, handing
// it a task a few). The paired search grows one tree on each, and the gap
// closer simulates one side of the junction on each. Without a helper
// (serial), the same calls run both tasks on the calling thread, the
// caller's first: what the tasks compute cannot depend on which it is.

#include <atomic>
#include <cstdint>
#include <exception>
#include <utility>
#include <thread>

namespace kinoatlas::detail {

class ForkJoin {
 public:
  explicit ForkJoin(bool concurrent);
  ~ForkJoin();
  ForkJoin(const ForkJoin&) = delete;
  ForkJoin& operator=(const ForkJoin&) = delete;

  bool concurrent() const { return helper_.joinable(); }

  // Runs here() on this thread and there() on the helper (without one,
  // there() after here()); returns once both have run, then rethrows an
  // exception of either (here's first).
  template <class Here, class There>
  void run(Here&& here, There&& there) {
    auto call = [&there] { there(); };  // lives until wait() returns
    if (concurrent()) post(&call, [](void* task) { (*static_cast<decltype(call)*>(task))(); });
    std::exception_ptr error;
    try {
      here();
    } catch (...) {
      error = std::current_exception();
    }
    if (concurrent()) {
      wait();  // before anything `there` refers to can go
      std::exception_ptr there_error = std::exchange(helper_error_, nullptr);
      if (!error) error = std::move(there_error);
    } else {
      try {
        call();
      } catch (...) {
        if (!error) error = std::current_exception();
      }
    }
    if (error) std::rethrow_exception(error);
  }

 private:
  void post(void* task, void (*invoke)(void*));
  void wait();
  void serve(std::stop_token stop);

  void* task_ = nullptr;
  void (*invoke_)(void*) = nullptr;
  std::exception_ptr helper_error_;
  // Each written by one thread and watched by the other: a cache line each.
  alignas(64) std::atomic<std::uint64_t> posted_{0};
  alignas(64) std::atomic<std::uint64_t> done_{0};
  std::jthread helper_;  // last: it starts once the rest is set up
};

}  // namespace kinoatlas::detail
