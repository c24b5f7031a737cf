#pragma once
// One atlas-RRT search: the start tree grows forward, the goal tree backward,
// until they meet and the meeting's gap is closed. How the trees are grown
// is the schedule (search_schedule.hpp): in turn with one atlas (atlas_rrt.cpp),
// or each by its own grower on two threads (paired_search.cpp).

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

#include <atomic>
#include <cstdint>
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
  // One extension of a lane of the paired search, as the other lane reads
  // it (written once, before the lane's count of them is raised).
  struct Extension {
    long work_end = 0;  // the lane's work (its logical time) after it
    int added = -1;     // the node it added; -1: none
    VecX newest;        // the tree's newest node after it: the other tree's connect target
    VecX target;        // drawn from the lane's atlas after it, for the other tree
    int charts = 0;     // the lane's atlas size after it
    int nodes = 0;      // its tree's size after it
  };
  // What ends a run of the lanes, at a lane's logical time: a meeting to
  // close, or the node or chart limit.
  struct Event {
    long at = 0;
    int lane = 0;                    // 0: the start tree's
    std::optional<Meeting> meeting;  // none: a limit
  };
  // One tree's side of the paired search: its grower, the extensions it
  // has published for the other lane (a ring), and how far it has read
  // the other lane's. Aligned to cache lines: each thread writes its own.
  struct alignas(64) Lane {
    TreeGrower* grower = nullptr;
    MotionTree* tree = nullptr;
    VecX other_root;
    long base = 0;                     // the grower's work when the search began
    long work = 0;                     // this lane's logical time: its work since then
    std::vector<Extension> published;  // extension n in slot n % size
    long read = -1;                    // the other lane's latest extension in use
    long next_target = 0;              // the other lane's extension whose target is to be taken next
    long checked = 0;                  // the other lane's extensions checked for meetings
    std::vector<Event> events;
    SearchCounts counts;
    alignas(64) std::atomic<long> count{0};      // extensions published
    alignas(64) std::atomic<long> released{-1};  // the other's extensions before this are no longer read
  };
  enum class Step { extended, blocked, stopped };

  MotionTree& start_tree() const { return *start_tree_; }
  MotionTree& goal_tree() const { return *goal_tree_; }
  int charts() const { return start_grower_->charts() + goal_sizes().second; }
  // The goal tree's size and its own atlas' (0 without one); while the
  // paired search's lanes run, as its lane last published them.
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

  // The paper's loop: both trees in turn, one grower.
  std::optional<Meeting> search_alternating(SearchMonitor& monitor);

  // paired_search.cpp: each tree by its own grower, on fork_join_'s two
  // threads (or in turn on this one), reading the other's extensions at a
  // fixed lag of logical time.
  std::optional<Meeting> search_paired(SearchMonitor& monitor);
  void set_up(Lane& lane, bool start);
  // One step of `self`: its meeting checks, then an extension, unless it
  // must wait for `other` or the run of the lanes ends here.
  Step step(Lane& self, Lane& other, int index);
  void check_meetings(Lane& self, const Lane& other, long published, int index);
  void extend(Lane& self, const Lane& other);
  // A lane on its own thread until the run ends; the start lane (main)
  // reports progress and watches the limits of time and the race.
  void run_lane(Lane& self, Lane& other, int index, SearchMonitor& monitor);
  void run_lanes_in_turn(SearchMonitor& monitor);
  void end_start_step(SearchMonitor& monitor);
  void post_event(Lane& lane, Event event);
  // What a run of the lanes settles: the search goes on, or it ends met
  // (the first meeting whose gap closed) or unmet (a limit came first).
  struct Settled {
    enum class Outcome { go_on, met, unmet } outcome = Outcome::go_on;
    std::optional<Meeting> meeting;  // when met
  };
  // The run's events in order.
  Settled settle(SearchMonitor& monitor);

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
  // The paired search's lanes, and while they run: where the run ends (a
  // logical time), and whether it was cut short (time, cancel, race).
  Lane lanes_[2];
  bool lanes_running_ = false;
  alignas(64) std::atomic<long> stop_at_{0};
  alignas(64) std::atomic<bool> abort_{false};
};

}  // namespace kinoatlas::detail
