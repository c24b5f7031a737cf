#pragma once
/// @file
/// From a feasible plan to an optimal trajectory (docs/OPTIMIZE.md).
///
/// The plan seeds a direct transcription on a uniform grid of N intervals:
/// the state (q, v) at every node and every interval's midpoint, one action
/// per interval held constant over it (zero-order hold, as a drive applies
/// it), and the duration T. Hermite-Simpson collocation of the actuated
/// coordinates' (q_a, v_a) makes the dynamics' defects; the loop closure
/// Phi(q) = 0 and Phi_q v = 0 at every node and midpoint fix the other
/// coordinates (Phi_r is invertible away from the singularity, so the
/// actuated ones are coordinates of the manifold there and the constraints
/// are independent). The start and the goal are the problem's states
/// exactly; actions, rates and positions stay within their limits (the
/// efforts within the problem's effort_reserve) and sign * det(Phi_r) >= the
/// singularity margin at every node and midpoint, the sign the plan's. Ipopt
/// solves it.

#include <kinoatlas/planning/plan_result.hpp>
#include <kinoatlas/planning/problem.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include <optional>
#include <string>
#include <vector>

namespace kinoatlas {

/// The grid has at most this many intervals (the seed's duration over
/// OptimizeSettings::interval).
inline constexpr int kMaxOptimizeIntervals = 4000;

struct OptimizeSettings {
  Objective objective = Objective::time;
  /// s, (0, 1e4]: the duration of an effort optimization (default: the
  /// seed's). Not used by the time objective.
  std::optional<double> duration;
  /// s, [1e-3, 1]: the grid's spacing at the seed's duration (the number of
  /// intervals is the seed's duration over it, rounded up).
  double interval = 0.01;
  int max_iterations = 3000;  ///< Ipopt's, [1, 100000]
  double time_limit = 60.0;   ///< s of wall time, (0, 1e6]
  /// Ipopt's tolerance on the scaled optimality error, [1e-12, 1e-2]; the
  /// constraints are held to kOptimizeConstraintTolerance whatever it is.
  double tolerance = 1e-6;
  int solver_output = 0;         ///< Ipopt's print_level, [0, 12] (0: silent), to standard output
  bool derivative_test = false;  ///< run Ipopt's first-order derivative checker (printed)
};

/// Rounds of one optimization at most: after a round whose motion the
/// check does not pass, the next has more intervals or limits drawn in
/// (docs/OPTIMIZE.md, "Rounds").
inline constexpr int kMaxOptimizeRounds = 8;
/// The most a round draws the velocity limits in, as a share of them.
inline constexpr double kMaxVelocityShare = 0.1;

/// The most checked pairs with clearance constraints: where a work cell has
/// more, those that come closest along the seed (docs/OPTIMIZE.md,
/// "Among obstacles").
inline constexpr int kMaxClearancePairs = 32;

/// Every constraint of the transcription holds to this at a solution
/// (closure, defects, start and goal, in their own units).
inline constexpr double kOptimizeConstraintTolerance = 1e-9;

enum class OptimizeStatus {
  optimal,     ///< Ipopt converged
  feasible,    ///< stopped early (time, iterations, a stop request) at a feasible point
  infeasible,  ///< no feasible trajectory found within the budget
  cancelled    // stopped from outside before a feasible point
};
const char* to_string(OptimizeStatus status);

/// One round of an optimization: its grid, its solve and how the check
/// found its motion.
struct OptimizeRound {
  int intervals = 0;
  int iterations = 0;
  double duration = 0.0;                                      ///< s, of its motion
  double max_resimulation_q = 0.0, max_resimulation_v = 0.0;  ///< the check's
  double velocity_share = 0.0;                                ///< of the limits drawn in
  bool passed = false;                                        ///< the check passed its motion
};

struct OptimizeResult {
  OptimizeStatus status = OptimizeStatus::infeasible;
  std::string message;  ///< why it is not optimal ("" when optimal)
  Objective objective = Objective::time;
  Trajectory trajectory;  ///< the optimized motion; no samples unless optimal or feasible
  int intervals = 0;      ///< of the last round's grid
  int rounds = 0;
  std::vector<OptimizeRound> history;                    ///< the rounds whose solve gave a feasible motion
  double objective_before = 0.0, objective_after = 0.0;  ///< s (time) or N^2 m^2 s (effort)
  double duration_before = 0.0, duration_after = 0.0;    ///< s
  double effort_before = 0.0, effort_after = 0.0;        ///< integral of |u|^2 dt
  int iterations = 0;                                    ///< Ipopt's, all rounds
  double solve_time_s = 0.0;                             ///< wall, the whole call
  double constraint_violation = 0.0;                     ///< largest, unscaled, at the result
  double derivative_time_s = 0.0;                        ///< of it, in the constraints' Jacobian

  bool succeeded() const { return status == OptimizeStatus::optimal || status == OptimizeStatus::feasible; }
};

/// Whether this build has the optimizer (Ipopt is optional at build time);
/// the require_ form throws InputError (field "optimize") when it has not.
bool optimizer_available();
void require_optimizer_available();

/// Optimizes the seed trajectory (a plan of the problem: its model, from
/// its start) for the objective. Throws InputError when the seed is not one
/// of the problem (naming the seed's file) or a setting is out of its
/// range. The result's trajectory ends at the goal state exactly.
/// control.progress is called about every progress_interval seconds with
/// the iterations so far in stats.iterations; a stop request ends the solve.
OptimizeResult optimize(const Problem& problem, const Trajectory& seed, const OptimizeSettings& settings = {},
                        const PlanControl& control = {});

/// The integral of |u|^2 dt of a trajectory under zero-order hold.
double effort_integral(const Trajectory& trajectory);

}  // namespace kinoatlas
