#pragma once
// The paired schedule of one search (planner.threads >= 2): each tree is
// grown by its own grower, on its own thread, and the threads never wait
// for each other at a barrier. Each lane keeps a logical time, its grower's
// work count (TreeGrower::work), and reads of the other lane only what that
// lane had published by kLag work units earlier: its newest node (a connect
// target), a target from its atlas, its new nodes to check for meetings.
// Where that is not yet published, the lane waits. What a lane reads thus
// depends on the two lanes' work counts only, never on how the threads run:
// the plan is that of the same steps in turn on one thread (tested).
//
// A lane that finds a meeting (or the node or chart limit) at logical time
// t posts it; both lanes stop at their first step at or after t + kLag.
// A lane steps past logical time s only once the other has passed s -
// kLag, so by then every event posted before s - kLag is known: both lanes
// stop at the same points on every run. The events are then settled in
// order on the calling thread (closing a meeting's gap with both threads);
// if none ends the search, the lanes run on from where they stopped.

#include "atlas_rrt.hpp"

#include <atomic>
#include <optional>
#include <utility>
#include <vector>

namespace kinoatlas::detail {

class PairedSearch {
 public:
  // Over `search`'s trees, growers and closings, which must outlive it.
  explicit PairedSearch(AtlasRrt& search);

  // Grows both trees until a meeting's gap is closed (the meeting) or a
  // limit ends the search (none).
  std::optional<Meeting> run(SearchMonitor& monitor);

  bool running() const { return running_; }
  // The goal tree's size and its atlas' as its lane last published them:
  // while the lanes run, the goal tree is another thread's.
  std::pair<int, int> published_goal_sizes() const;

 private:
  // One extension of a lane, as the other lane reads it (written once,
  // before the lane's count of them is raised).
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
  // One tree's side: its grower, the extensions it has published for the
  // other lane (a ring), and how far it has read the other lane's. Aligned
  // to cache lines: each thread writes its own.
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
  // What a run of the lanes settles: the search goes on, or it ends met
  // (the first meeting whose gap closed) or unmet (a limit came first).
  struct Settled {
    enum class Outcome { go_on, met, unmet } outcome = Outcome::go_on;
    std::optional<Meeting> meeting;  // when met
  };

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
  // The run's events in order.
  Settled settle(SearchMonitor& monitor);

  AtlasRrt& search_;
  Lane lanes_[2];
  bool running_ = false;  // the lanes run (the goal tree is its thread's)
  // Where the run ends (a logical time), and whether it was cut short
  // (time, cancel, race).
  alignas(64) std::atomic<long> stop_at_{0};
  alignas(64) std::atomic<bool> abort_{false};
};

}  // namespace kinoatlas::detail
