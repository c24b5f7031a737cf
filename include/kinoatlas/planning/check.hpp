#pragma once
/// @file
/// Independent verification of a trajectory against a problem.
///
/// Every sample interval is re-simulated from its first sample under its
/// recorded action with ProjectedRk4 at a fine step (a code path separate from
/// the planner's chart integrators), and every figure a plan promises is
/// measured: constraint residuals, actuator and velocity limits, start, goal
/// and junction errors, the singularity margin, the sign of det(Phi_r) and
/// the least distance of the problem's checked pairs (collisions).

#include <kinoatlas/planning/problem.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include <limits>
#include <string>
#include <vector>

namespace kinoatlas {

/// The re-simulation of one check takes at most this many steps (2000 s of
/// motion at the default step); a longer trajectory is refused (InputError).
inline constexpr double kMaxCheckSteps = 1e7;

struct CheckTolerances {
  double constraint = 1e-6;         ///< ||Phi(q)|| and ||Phi_q v|| at every sample
  double resimulation_q = 1e-3;     ///< rad (or m) after re-simulating an interval
  double resimulation_v = 1e-2;     ///< rad/s (or m/s)
  double start = 1e-6;              ///< metric distance of the first sample to the start
  double goal = -1.0;               ///< metric; < 0 means the problem's goal tolerance
  double junction = -1.0;           ///< metric; < 0 means the problem's goal tolerance
  double b_consistency = 1e-6;      ///< |b det(Phi_r) - 1| where b is recorded
  double resimulation_step = 2e-4;  ///< s
  /// m the re-simulated motion may come below the problem's clearance (the
  /// samples themselves must keep it exactly).
  double clearance = 1e-4;
  /// Share of the singularity margin the re-simulated motion may come below
  /// it (the samples themselves must keep it exactly).
  double margin = 1e-3;
};

struct CheckReport {
  CheckTolerances tolerances;  ///< as applied (goal and junction resolved)
  int samples = 0;
  double max_position_residual = 0.0, max_velocity_residual = 0.0;
  double max_effort_ratio = 0.0;    ///< max |u_i| / limit_i
  double max_velocity_ratio = 0.0;  ///< max |v_i| / limit_i at the samples
  /// Between the samples: every step of the re-simulation (resimulation_step
  /// apart, however far apart the samples are) is held to the same limits,
  /// within the re-simulation's tolerances.
  double max_velocity_excess_resimulated = 0.0;  ///< max |v_i| - limit_i, rad/s or m/s (<= 0: within)
  /// How far q goes beyond a joint's position limits (0: within them).
  double max_position_excess_samples = 0.0, max_position_excess_resimulated = 0.0;
  int position_excess_joint = -1;  ///< the joint of the larger excess (-1: none)
  double max_interval = 0.0;       ///< s, the longest time between two samples
  double start_error = 0.0, goal_error = 0.0;
  double junction_gap = 0.0;
  bool has_junction = false;
  double min_abs_det_samples = 0.0, min_abs_det_resimulated = 0.0;
  bool det_sign_changes = false;
  double max_b_error = 0.0;
  double max_resimulation_q = 0.0, max_resimulation_v = 0.0;
  int worst_interval = -1;
  /// Per interval i (samples i to i + 1): how far its re-simulation ends from
  /// sample i + 1, relative to the tolerances, max(|dq| / resimulation_q,
  /// |dv| / resimulation_v); 0 for the junction's, +infinity where the
  /// re-simulation failed or time runs backwards.
  std::vector<double> interval_errors;
  bool checks_collisions = false;  ///< the problem has pairs to check
  double clearance = 0.0;          ///< the problem's
  double min_clearance_samples = std::numeric_limits<double>::infinity();
  double min_clearance_resimulated = std::numeric_limits<double>::infinity();
  std::string closest_pair;           ///< of the least distance re-simulated
  std::vector<std::string> failures;  ///< one line per violated tolerance

  bool passed() const { return failures.empty(); }
};

/// Throws InputError when the trajectory does not belong to the problem's
/// model (name, coordinates, sizes), has no samples or is too long to
/// re-simulate (kMaxCheckSteps). An interval without time passes only when
/// its samples are the same state; the junction's, within its tolerance.
CheckReport check_trajectory(const Problem& problem, const Trajectory& trajectory,
                             const CheckTolerances& tolerances = {});

/// A human-readable table of the report, one figure per line with its tolerance.
std::string format_report(const CheckReport& report, const Problem& problem);

}  // namespace kinoatlas
