#pragma once
/// @file
/// Closing the junction of a bidirectional plan.
///
/// Where the two trees met, the forward branch ends near, not at, the
/// backward branch's state. close_gap re-plans the few actions on either side
/// of the junction (their forces and durations) by damped Gauss-Newton
/// shooting: simulate the actions before it forward from the state where
/// they start and the actions after it backward from the state where they
/// end, measure the weighted difference of the two ends in the planner
/// metric, and step the actions to shrink it. Forces stay within their
/// limits; how far a motion goes beyond the velocity and position limits or
/// the singularity margin is part of the residual, and a result is kept only
/// if all its states are within them. Each segment is integrated with a
/// fixed number of steps so that its end state is a smooth function of the
/// actions; at the solution every step is checked by step doubling against
/// the integrator's local_error, and segments whose steps miss it get twice
/// as many and the actions are solved again (up to three times). When it
/// fails the trajectory is left as it was.

#include <kinoatlas/core/termination.hpp>
#include <kinoatlas/planning/problem.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include <string>
#include <vector>

namespace kinoatlas {

// GapClosingSettings: in problem.hpp (PlannerSettings::gap_closing).

struct GapClosingResult {
  bool attempted = false;  ///< false without a junction
  bool stopped = false;    ///< the termination condition ended it
  bool closed = false;
  double gap_before = 0.0, gap_after = 0.0;  ///< metric
  int segments = 0;                          ///< actions adjusted in the successful (or last) attempt
  int iterations = 0;                        ///< Gauss-Newton steps, all attempts
  double time_s = 0.0;
  /// Set by the planner: earlier meetings of the trees whose gaps this could
  /// not close (the search went on for another), and the time spent on them.
  int rejected_meetings = 0;
  double rejected_time_s = 0.0;
  /// Set by the planner: meetings not tried, as a node of theirs had failed
  /// two closings already (docs/PLANNER.md).
  int skipped_meetings = 0;
  /// Set by the planner: this gap stayed open, but the start tree's node lay
  /// within the goal tolerance of the goal itself, so the plan is the start
  /// tree's branch alone and ends in the goal region, as a plan of one tree
  /// does (no junction).
  bool goal_region = false;
  std::string message;
};

/// Closes the gap at the trajectory's junction, in place. On success the
/// junction's gap is the new one and gap_before the old; otherwise the
/// trajectory is unchanged. Times after the junction shift by the change of
/// the adjusted durations. Stops between attempts and iterations once
/// `termination` says so (the result then says it ran out of time).
GapClosingResult close_gap(const Problem& problem, Trajectory& trajectory, const GapClosingSettings& settings = {},
                           const Termination& termination = Termination());

}  // namespace kinoatlas
