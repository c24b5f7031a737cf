#pragma once
// OMPL's control planners on kinoatlas problems, for side-by-side runs.
//
// kinoatlas provides everything problem-specific: the state space (the
// manifold's ambient coordinates x = (q, v[, b]) with the planner metric as
// distance), the propagator (our integrator, so OMPL's states stay on the
// manifold), the validity check (limits, singularity margin) and the goal
// (the metric ball of the goal tolerance). OMPL provides the search:
// KPIECE1 (projection: the actuated coordinates and their rates), SST or
// control RRT, all growing one tree forward from the start.

#include <kinoatlas/planner.hpp>

#include <string>

namespace kinoatlas {

enum class PlannerKind { atlas_rrt, ompl_kpiece, ompl_sst, ompl_rrt };

const char* to_string(PlannerKind kind);  // "atlas-rrt", "ompl-kpiece", "ompl-sst", "ompl-rrt"
bool parse_planner_kind(const std::string& name, PlannerKind& kind);

// Plans with the given planner; atlas_rrt is plan(). OMPL planners use
// problem.planner's seed, time limit, action time and integrator. OMPL's
// random seed is process-wide: the first OMPL plan of a process is
// reproducible for its seed, later ones in the same process are not.
PlanResult plan_with(const Problem& problem, PlannerKind kind, const Progress& progress = {});

}  // namespace kinoatlas
