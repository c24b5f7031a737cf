#pragma once
// How one search grows its two trees (docs/PLANNER.md, "Threads").

#include <kinoatlas/planning/planner.hpp>

namespace kinoatlas::detail {

enum class Schedule {
  alternating,            // both trees in turn with one atlas: the paper's loop, one thread
  paired,                 // each tree with its own atlas, on a thread of its own
  paired_on_one_thread,   // the paired search's steps in turn on one thread (the same plan)
  paired_in_random_turns  // and in turns of random lengths, as unequal threads might run them (the same plan)
};

// One atlas-RRT search of a problem as plan() searches it (validated, its
// limits reduced by the reserve), without a race; for tests.
PlanResult search(const Problem& problem, const PlanControl& control, Schedule schedule);

}  // namespace kinoatlas::detail
