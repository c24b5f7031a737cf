#pragma once
// Closing the junction of a bidirectional plan.
//
// Where the two trees met, the forward branch ends near, not at, the
// backward branch's state. close_gap re-plans the few actions on either side
// of the junction (their forces and durations) by damped Gauss-Newton
// shooting: simulate the actions before it forward from the state where
// they start and the actions after it backward from the state where they
// end, measure the weighted difference of the two ends in the planner
// metric, and step the actions to shrink it. Forces stay within their
// limits; how far a motion goes beyond the velocity and position limits or
// the singularity margin is part of the residual, and a result is kept only
// if all its states are within them. Each segment is integrated with a
// fixed number of steps so that its end state is a smooth function of the
// actions. When it fails the trajectory is left as it was.

#include <kinoatlas/core/termination.hpp>
#include <kinoatlas/planning/problem.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include <string>
#include <vector>

namespace kinoatlas {

struct GapClosingSettings {
  // How many actions around the junction are adjusted (half before it, half
  // after): tried in turn until one count closes the gap.
  std::vector<int> segments = {4, 16, 48};
  int max_iterations = 80;         // Gauss-Newton steps per attempt
  double tolerance = 1e-9;         // metric: the iteration stops below it
  double accept = 1e-6;            // metric: a gap at most this is closed
  bool adjust_durations = true;    // also move each action's duration (within 0.5x-1.5x)
};

struct GapClosingResult {
  bool attempted = false;  // false without a junction
  bool stopped = false;    // the termination condition ended it
  bool closed = false;
  double gap_before = 0.0, gap_after = 0.0;  // metric
  int segments = 0;        // actions adjusted in the successful (or last) attempt
  int iterations = 0;      // Gauss-Newton steps, all attempts
  double time_s = 0.0;
  std::string message;
};

// Closes the gap at the trajectory's junction, in place. On success the
// junction's gap is the new one and gap_before the old; otherwise the
// trajectory is unchanged. Times after the junction shift by the change of
// the adjusted durations. Stops between attempts and iterations once
// `termination` says so (the result then says it ran out of time).
GapClosingResult close_gap(const Problem& problem, Trajectory& trajectory,
                           const GapClosingSettings& settings = {},
                           const Termination& termination = Termination());

}  // namespace kinoatlas
