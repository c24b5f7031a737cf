#pragma once
// The bidirectional kinodynamic atlas-RRT of the paper (Section 3).
//
// One tree grows from the start forward in time, one from the goal backward
// in time, over one atlas shared by both. Each iteration, for each tree:
// draw a target (a random atlas sample, or with some probability the other
// tree's root or newest node), find the tree's nearest node, simulate a few
// actions from it in local chart coordinates (steered towards the target,
// steering.hpp, or random as in the paper), keep the motion that comes
// closest to the target (each action is held for up to action_time, cut
// where it is closest), add it if feasible, and try to connect the new node
// to the other tree. The plan is the start branch forward, then the
// goal branch in forward time, with the junction marked.

#include <kinoatlas/problem.hpp>
#include <kinoatlas/trajectory.hpp>

#include <functional>
#include <string>
#include <vector>

namespace kinoatlas {

// The search's cost when the trees had grown to `nodes` (both together).
struct GrowthPoint {
  int nodes = 0;
  long iterations = 0;
  double time_s = 0.0;          // wall, from the start of the search
  double nearest_time_s = 0.0;  // of it, in nearest-neighbour queries
  double heap_bytes = 0.0;      // heap in use beyond what it was at the start
};

struct PlannerStats {
  double planning_time_s = 0.0;  // wall
  double cpu_time_s = 0.0;       // this thread
  int nodes = 0, start_tree_nodes = 0, goal_tree_nodes = 0;
  int charts = 0;
  long iterations = 0;
  std::uint64_t seed = 0;
  double best_gap = 0.0;  // closest the trees (or the tree and the goal) came, metric units
  double nearest_time_s = 0.0;  // wall time in nearest-neighbour queries
  // Heap in use at the end of the search beyond what it was at its start
  // (the trees, the atlas and their indices; they only grow, so this is the
  // peak). Process-wide: meaningful when one plan runs at a time.
  double heap_bytes = 0.0;
  // Recorded as the trees pass 1000, 2000, 5000, 10000, ... nodes.
  std::vector<GrowthPoint> growth;
};

enum class PlanStatus { solved, limit_reached, no_solution_exists };

struct PlanResult {
  PlanStatus status = PlanStatus::limit_reached;
  Trajectory trajectory;  // success = (status == solved); stats in trajectory.extra
  PlannerStats stats;
  std::string message;
};

// Called about every `interval` seconds while planning.
struct Progress {
  std::function<void(const PlannerStats&)> report;
  double interval = 0.5;
};

// Plans the problem (seed, limits and settings from problem.planner).
// Deterministic: the same problem and seed give the same plan on one build.
PlanResult plan(const Problem& problem, const Progress& progress = {});

// Statistics and plan metadata as the trajectory file's "stats" object.
nlohmann::json stats_to_json(const PlannerStats& stats);

}  // namespace kinoatlas
