#pragma once
// The transcription's starting point from a plan: the plan's states at the
// grid's nodes and midpoints, its mean action over each interval.

#include "optimization/transcription.hpp"

#include <kinoatlas/trajectory/trajectory.hpp>

#include <vector>

namespace kinoatlas::detail {

struct SeedGrid {
  VecX z;             // the variables (GridLayout)
  VecX start, goal;   // (q, v) of the problem's states; the goal's angles the turns nearest the seed's end
  double sign = 1.0;  // of s(q) at the start
};

// The seed's motion at the times of the mesh (fractions of its duration),
// re-timed to `duration` (rates scaled to match).
SeedGrid seed_grid(const Problem& problem, const Trajectory& seed, const std::vector<double>& mesh, double duration);

}  // namespace kinoatlas::detail
