#pragma once
// One atlas-RRT search: the start tree grows forward, the goal tree backward,
// until they meet and the meeting's gap is closed. How the trees are grown
// is the schedule (search_schedule.hpp): in turn with one atlas (atlas_rrt.cpp),
// or each by its own grower in batches on two threads (paired_search.cpp).

#include <kinoatlas/core/termination.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/planning/motion_tree.hpp>
#include <kinoatlas/planning/planner.hpp>

#include "../core/fork_join.hpp"
#include "problem_copy.hpp"
#include "search_monitor.hpp"
#include "search_race.hpp"
#include "search_schedule.hpp"
#include "tree_growth.hpp"

#include <memory>
#include <optional>
#include <utility>
#include <vector>

namespace kinoatlas::detail {

// A meeting of the trees: (start tree node, goal tree node).
using Meeting = std::pair<int, int>;

class AtlasRrt {
 public:
  // `problem` (validated, its limits reduced by the reserve) must outlive
  // the search. Without a goal tree the schedule is alternating.
  AtlasRrt(const Problem& problem, Schedule schedule);

  // The search; in a race (several searches) it is search `index` and stops
  // once another has won.
  PlanResult solve(const PlanControl& control, SearchRace* race = nullptr, int index = 0);

 private:
  // One tree's side of the paired search: its grower, the other tree as
  // seen at the last synchronisation, and the batch's new nodes with their
  // nearest nodes in the other tree. Aligned to a cache line: each thread
  // writes its own lane's counts as it goes.
  struct alignas(64) Lane {
    TreeGrower* grower = nullptr;
    MotionTree* tree = nullptr;
    const MotionTree* other = nullptr;
    VecX other_root, other_newest;
    int count = 0;                 // extensions in the batch
    std::vector<int> added;        // the node each added; -1: none
    std::vector<int> partners;     // its nearest node in the other tree
    std::vector<double> gaps;      // the distance to it
    std::vector<VecX> for_other;   // targets drawn from this tree's atlas for the other tree
    std::vector<VecX> from_other;  // and those the other drew for this one
    int other_charts = 0;          // the other tree's atlas' size
    SearchCounts counts;
  };

  MotionTree& start_tree() const { return *start_tree_; }
  MotionTree& goal_tree() const { return *goal_tree_; }
  int charts() const { return start_grower_->charts() + (goal_grower_ ? goal_grower_->charts() : 0); }
  TreeGrower& grower_of(const MotionTree& tree) {
    return &tree == &goal_tree() && goal_grower_ ? *goal_grower_ : *start_grower_;
  }
  // The other tree's node nearest to node `added` of `tree`, and the gap.
  std::pair<int, double> connect(const MotionTree& tree, int added, const MotionTree& other, SearchCounts& counts);
  // Extracts the plan of a meeting found after `at` iterations and closes
  // its gap; false when the gap stays open (the search goes on).
  bool accept(Meeting m, long at);
  bool may_go_on(SearchMonitor& monitor) const;
  Trajectory extract(int start_node, std::optional<int> goal_node);
  PlanResult result(std::optional<Meeting> meeting, SearchMonitor& monitor);

  // The paper's loop: both trees in turn, one grower.
  std::optional<Meeting> search_alternating(SearchMonitor& monitor);

  // paired_search.cpp: each tree by its own grower, in batches, on
  // fork_join_'s two threads (or in the same order on this one).
  std::optional<Meeting> search_paired(SearchMonitor& monitor);
  // The lane of the start tree (start) or of the goal tree.
  void set_up(Lane& lane, bool start, const SearchMonitor& monitor);
  void grow_batch(Lane& lane);
  void connect_batch(Lane& lane, Lane& other);
  // After a batch (the other thread waiting): the batch's meetings in the
  // order the alternating loop would meet them; true when the search ends.
  bool end_batch(Lane (&lanes)[2], SearchMonitor& monitor, std::optional<Meeting>& meeting);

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
  int rejected_ = 0;
  double rejected_time_ = 0.0, rejected_gap_ = 0.0;
};

}  // namespace kinoatlas::detail
