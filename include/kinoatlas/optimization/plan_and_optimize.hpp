#pragma once
/// @file
/// Both stages in one call: plan, then optimize the plan, within one time
/// limit (`plan --optimize`, planner.optimize; docs/OPTIMIZE.md).

#include <kinoatlas/optimization/optimize.hpp>
#include <kinoatlas/planning/planner.hpp>

#include <optional>

namespace kinoatlas {

struct OptimizedPlan {
  PlanResult plan;  ///< the first stage's, as plan_with returns it
  /// The second stage's, when the plan was solved; status cancelled when no
  /// time was left of the limit for it.
  std::optional<OptimizeResult> optimization;

  bool optimized() const { return optimization && optimization->succeeded(); }
  /// The optimized motion when there is one, else the plan's.
  const Trajectory& trajectory() const { return optimized() ? optimization->trajectory : plan.trajectory; }
};

/// plan_with(problem, kind, control), then optimize(problem, its plan) in
/// `objective` with what the plan left of problem.planner.time_limit (which
/// replaces settings.time_limit; `objective` replaces settings.objective).
/// Throws InputError (field "planner.optimize") in a build without the
/// optimizer.
OptimizedPlan plan_and_optimize(const Problem& problem, PlannerKind kind, Objective objective,
                                const PlanControl& control = {}, OptimizeSettings settings = {});

}  // namespace kinoatlas
