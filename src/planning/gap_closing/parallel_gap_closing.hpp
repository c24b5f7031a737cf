#pragma once
// close_gap with the two sides of the junction simulated at once, one on
// each of fork_join's threads: the paired search's closer (on one thread
// without a helper). The same result as close_gap to the bit.

#include <kinoatlas/planning/gap_closing.hpp>

#include "../../core/fork_join.hpp"

namespace kinoatlas::detail {

// own_jacobian: the closer's Jacobian, its columns taken by both threads
// (each column against the other side's end); false takes them as the
// solver does by itself, one after the other over the whole residual (the
// same numbers, tested: the reference).
GapClosingResult close_gap(const Problem& problem, Trajectory& trajectory, const GapClosingSettings& settings,
                           const Termination& termination, ForkJoin& fork_join, bool own_jacobian = true);

}  // namespace kinoatlas::detail
