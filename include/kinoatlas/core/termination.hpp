#pragma once
/// @file
/// When a long computation must stop: a wall-clock budget or a request from
/// outside (std::stop_token, e.g. a user's Ctrl-C or a GUI's cancel button),
/// in the spirit of OMPL's PlannerTerminationCondition. Computations poll it
/// between their steps; it costs one clock read.

#include <chrono>
#include <limits>
#include <stop_token>

namespace kinoatlas {

class Termination {
 public:
  using Clock = std::chrono::steady_clock;

  /// Stops once `seconds` have passed from now (infinity, or beyond a
  /// century: never by time), or when `stop` is requested.
  explicit Termination(double seconds = std::numeric_limits<double>::infinity(), std::stop_token stop = {});

  /// The same deadline and stop request, and also `also` (OMPL's
  /// plannerOrTerminationCondition): e.g. a part of a search that another
  /// thread can make pointless.
  Termination or_stopped_by(std::stop_token also) const {
    Termination t = *this;
    t.also_ = std::move(also);
    return t;
  }

  bool time_is_up() const { return Clock::now() >= deadline_; }
  bool cancelled() const { return stop_.stop_requested() || also_.stop_requested(); }  // asked for from outside
  bool operator()() const { return time_is_up() || cancelled(); }

 private:
  Clock::time_point deadline_;
  std::stop_token stop_;
  std::stop_token also_;  ///< empty: never
};

}  // namespace kinoatlas
