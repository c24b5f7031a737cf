#pragma once
// When a long computation must stop: a wall-clock budget, a request from
// outside (std::stop_token, e.g. a user's Ctrl-C or a GUI's cancel button)
// or any predicate, in the spirit of OMPL's PlannerTerminationCondition.
// Computations poll it between their steps; it costs one clock read.

#include <chrono>
#include <functional>
#include <limits>
#include <stop_token>

namespace kinoatlas {

class Termination {
 public:
  using Clock = std::chrono::steady_clock;

  // Stops once `seconds` have passed from now (infinity: never by time), or
  // when `stop` is requested.
  explicit Termination(double seconds = std::numeric_limits<double>::infinity(),
                       std::stop_token stop = {});

  // Also stop whenever `predicate` returns true.
  void stop_when(std::function<bool()> predicate) { predicate_ = std::move(predicate); }

  bool time_is_up() const { return Clock::now() >= deadline_; }
  // A stop asked for from outside (the stop token or the predicate).
  bool cancelled() const { return stop_.stop_requested() || (predicate_ && predicate_()); }
  bool operator()() const { return time_is_up() || cancelled(); }

  // Seconds until the deadline (negative once passed; infinity without one).
  double remaining_s() const;
  // A condition for a part of the work: this one's stops, and at most
  // `seconds` of its own.
  Termination within(double seconds) const;

 private:
  Clock::time_point deadline_;
  std::stop_token stop_;
  std::function<bool()> predicate_;
};

}  // namespace kinoatlas
