#include <kinoatlas/core/error.hpp>
#include <kinoatlas/optimization/plan_and_optimize.hpp>

#include <chrono>

namespace kinoatlas {

namespace {

// Less than this left of the limit is no budget for a solve.
constexpr double kLeastOptimizeTime = 0.01;  // s

}  // namespace

OptimizedPlan plan_and_optimize(const Problem& problem, PlannerKind kind, Objective objective,
                                const PlanControl& control, OptimizeSettings settings) {
  if (!optimizer_available())
    throw InputError(problem.source, 0, "planner.optimize", "this build has no optimizer (Ipopt)");
  const auto start = std::chrono::steady_clock::now();
  OptimizedPlan out{plan_with(problem, kind, control), std::nullopt};
  if (!out.plan.solved()) return out;
  const double left =
      problem.planner.time_limit - std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (left < kLeastOptimizeTime) {
    out.optimization.emplace();
    out.optimization->status = OptimizeStatus::cancelled;
    out.optimization->objective = objective;
    out.optimization->message = "no time was left of the limit to optimize the plan";
    return out;
  }
  settings.objective = objective;
  settings.time_limit = left;
  out.optimization = optimize(problem, out.plan.trajectory, settings, control);
  return out;
}

}  // namespace kinoatlas
