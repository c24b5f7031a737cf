#pragma once
// One atlas-RRT search: the start tree grows forward, the goal tree backward,
// until they meet and the meeting's gap is closed. How the trees are grown
// is the schedule (search_schedule.hpp): in turn with one atlas (atlas_rrt.cpp),
// or each by its own grower on two threads (paired_search.hpp).

#include <kinoatlas/core/termination.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/planning/motion_tree.hpp>
#include <kinoatlas/planning/planner.hpp>

#include "../../core/fork_join.hpp"
#include "../problem/problem_copy.hpp"
#include "search_monitor.hpp"
#include "search_race.hpp"
#include "search_schedule.hpp"
#include "tree_growth.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

namespace kinoatlas::detail {

// A meeting of the trees: (start tree node, goal tree node).
using Meeting = std::pair<int, int>;

class PairedSearch;

class AtlasRrt {
 public:
  // `problem` (validated, its limits reduced by the reserve) must outlive
  // the search. Without a goal tree the schedule is alternating.
  AtlasRrt(const Problem& problem, Schedule schedule);
  ~AtlasRrt();

  // The search; in a race (several searches) it is search `index` and stops
  // once another has won.
  PlanResult solve(const PlanControl& control, SearchRace* race = nullptr, int index = 0);

 private:
  friend class PairedSearch;  // the paired schedule runs over this search's trees, growers and closings

  MotionTree& start_tree() const { return *start_tree_; }
  MotionTree& goal_tree() const { return *goal_tree_; }
  int charts() const { return start_grower_->charts() + goal_sizes().second; }
  // The goal tree's size and its own atlas' (0 without one); while the
  // paired search's lanes run, as its lane last published them (the goal
  // tree is then grown on another thread).
  std::pair<int, int> goal_sizes() const;
  TreeGrower& grower_of(const MotionTree& tree) {
    return &tree == &goal_tree() && goal_grower_ ? *goal_grower_ : *start_grower_;
  }
  // The node of `other` nearest to state x (of the other tree), and the gap.
  std::pair<int, double> connect(Eigen::Ref<const VecX> x, const MotionTree& other, SearchCounts& counts);
  // Extracts the plan of a meeting found after `at` iterations and closes
  // its gap; false when the gap stays open (the search goes on).
  bool accept(Meeting m, long at);
  bool in_goal_region(int start_node) const;
  bool end_in_goal_region();  // closing_ says why the plan has no junction
  // Whether a node of the meeting has failed kMaxFailedClosings closings.
  bool hopeless(Meeting m) const;
  void record_failure(Meeting m);
  bool may_go_on(SearchMonitor& monitor) const;
  Trajectory extract(int start_node, std::optional<int> goal_node);
  PlanResult result(std::optional<Meeting> meeting, SearchMonitor& monitor);

  // The paper's loop: both trees in turn, one grower; the goal tree skips
  // its turn while its extensions add nodes less than kGoalTreeYield as
  // often as the start tree's.
  static constexpr double kGoalTreeYield = 0.5;
  std::optional<Meeting> search_alternating(SearchMonitor& monitor);

  const Problem& problem_;
  const PlannerSettings& settings_;
  const Model& model_;
  Schedule schedule_;
  StateManifold manifold_;
  StateMetric metric_;
  VecX start_, goal_;
  ForkJoin fork_join_;  // with a helper thread in the paired schedule
  // The start tree's grower, for both trees unless the goal tree has its
  // own, which reads its own copy of the problem; the trees (atlas_rrt.cpp:
  // each built on its thread).
  std::unique_ptr<ProblemCopy> goal_copy_;
  std::unique_ptr<TreeGrower> start_grower_, goal_grower_;
  std::unique_ptr<MotionTree> start_tree_, goal_tree_;
  // The solve's context and what its meetings gave.
  std::optional<Termination> termination_;
  SearchRace* race_ = nullptr;
  int index_ = 0;
  Trajectory trajectory_;
  std::optional<GapClosingResult> closing_;
  int rejected_ = 0, skipped_ = 0;
  double rejected_time_ = 0.0, rejected_gap_ = 0.0;
  // Failed closings per node of each tree (indexed by node, grown as needed).
  static constexpr std::uint8_t kMaxFailedClosings = 2;
  std::vector<std::uint8_t> start_failures_, goal_failures_;
  // The paired schedule (paired_search.hpp), while it runs.
  std::unique_ptr<PairedSearch> paired_;
};

}  // namespace kinoatlas::detail
