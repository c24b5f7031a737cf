#pragma once
// OMPL's control planners on kinoatlas problems (built with KINOATLAS_WITH_OMPL).
//
// kinoatlas provides everything problem-specific: the state space (the
// manifold's ambient coordinates x = (q, v[, b]) with the planner metric as
// distance), the propagator (our integrator, so OMPL's states stay on the
// manifold), the validity check (limits, singularity margin) and the goal
// (the metric ball of the goal tolerance). OMPL provides the search:
// KPIECE1 (projection: the actuated coordinates and their rates), SST or
// control RRT, all growing one tree forward from the start.

#include <kinoatlas/planning/plan_result.hpp>
#include <kinoatlas/planning/problem.hpp>

namespace kinoatlas::detail {

// Plans with one of OMPL's planners (kind != atlas_rrt), using
// problem.planner's seed, time limit, action time and integrator; stops at
// the first plan within the goal tolerance.
PlanResult plan_with_ompl(const Problem& problem, PlannerKind kind, const PlanControl& control);

}  // namespace kinoatlas::detail
