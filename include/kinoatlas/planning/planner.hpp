#pragma once
/// @file
/// The bidirectional kinodynamic atlas-RRT of the paper (Section 3).
///
/// One tree grows from the start forward in time, one from the goal backward
/// in time, over one atlas shared by both. Each iteration, for each tree:
/// draw a target (a random atlas sample, or with some probability the other
/// tree's root or newest node), find the tree's nearest node, simulate a few
/// actions from it in local chart coordinates (steered towards the target,
/// steering.hpp, or random as in the paper), keep the motion that comes
/// closest to the target (each action is held for up to action_time, cut
/// where it is closest; if none comes closer than the node, the
/// best-predicted action's whole motion, planner.always_extend), add it if
/// feasible, and try to connect the new node
/// to the other tree. The plan is the start branch forward, then the
/// goal branch in forward time, with the junction marked; the gap closer
/// (gap_closing.hpp) then joins the two at the junction.
///
/// With planner.threads >= 2 the trees of a search grow at once, one per
/// thread, each with its own atlas (docs/PLANNER.md, "Threads").

#include <kinoatlas/planning/plan_result.hpp>
#include <kinoatlas/planning/problem.hpp>

namespace kinoatlas {

/// Plans the problem (seed, limits and settings from problem.planner) with
/// atlas-rrt. Deterministic: the same problem and seed give the same plan on
/// one build. Throws InputError when the problem is not valid
/// (validate_problem).
PlanResult plan(const Problem& problem, const PlanControl& control = {});

/// How many searches race for one plan with planner.threads = N: with two
/// trees, N / 2 searches that grow each tree on a thread of its own, and for
/// an odd N one more on one thread; with one tree, N (docs/PLANNER.md).
int search_count(const PlannerSettings& settings);

/// Plans with any planner kind. InputError (field "planner") for a kind this
/// build does not have (planner_available). OMPL's random seed is
/// process-wide: the first OMPL plan of a process is reproducible for its
/// seed, later ones in the same process are not.
PlanResult plan_with(const Problem& problem, PlannerKind kind, const PlanControl& control = {});
/// What plan_with requires of the problem for `kind` beyond validate_problem:
/// OMPL's planners run on one thread (InputError naming planner.threads).
void require_planner_settings(const Problem& problem, PlannerKind kind);

}  // namespace kinoatlas
