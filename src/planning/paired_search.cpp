// The paired schedule of one search (planner.threads >= 2): each tree is
// grown by its own grower, on its own thread, in batches; between batches
// the threads check the batch's new nodes against the other tree.
// Everything a thread reads of the other's tree or atlas it reads between
// batches, so the plan does not depend on how the threads are scheduled:
// it is the plan of the same steps on one thread (tested).

#include "atlas_rrt.hpp"

#include <algorithm>
#include <tuple>

namespace kinoatlas::detail {

namespace {

// A tree's batch ends once its grower's work count (TreeGrower::work) has
// grown by kBatchWork, about five extensions on the throw, or after
// kMaxBatch extensions. Counting work rather than extensions evens out
// the threads' batches: on the throw (seeds 1-80, session 23) the busier
// thread's share of the growth took 1.15x the mean instead of 1.27x with
// eight extensions a batch; meetings are found a batch late at most.
constexpr long kBatchWork = 100;
constexpr int kMaxBatch = 32;
// Targets drawn from each atlas for the other tree per batch: more than a
// batch takes (about two of its five extensions; one atlas draw in
// seventeen comes after four were taken). Drawing the six left unused
// takes about 2% of the paired search's time; four instead changes every
// plan, and on the throw's seeds 1-20 those took 5% longer on two threads
// (six interleaved runs; over 400 seeds within the spread, session 24).
constexpr int kAtlasTargets = 8;

}  // namespace

void AtlasRrt::set_up(Lane& lane, bool start, const SearchMonitor& monitor) {
  lane.tree = start ? &start_tree() : &goal_tree();
  lane.other = start ? &goal_tree() : &start_tree();
  lane.grower = &grower_of(*lane.tree);
  lane.other_root = lane.other_newest = start ? goal_ : start_;  // the other tree is its root
  lane.added.assign(kMaxBatch, -1);
  lane.partners.assign(kMaxBatch, -1);
  lane.gaps.assign(kMaxBatch, 0.0);
  lane.for_other.assign(kAtlasTargets, VecX(manifold_.ambient_dim()));
  lane.from_other.assign(kAtlasTargets, VecX(manifold_.ambient_dim()));
}

void AtlasRrt::grow_batch(Lane& lane) {
  lane.grower->draw_atlas_targets(lane.for_other);  // from the atlas as it was at the batch's start
  OtherTree other{lane.other_root, lane.other_newest, lane.from_other, lane.other_charts};
  const long end = lane.grower->work() + kBatchWork;
  for (lane.count = 0; lane.count < kMaxBatch && lane.grower->work() < end; ++lane.count)
    lane.added[lane.count] = lane.grower->grow(*lane.tree, other, lane.counts);
}

// The other lane's new nodes against this lane's tree, which this thread
// grows and has in its cache (querying the other tree instead took 1.4x
// the time on two threads).
void AtlasRrt::connect_batch(Lane& lane, Lane& other) {
  for (int k = 0; k < other.count; ++k) {
    if (other.added[k] < 0) continue;
    std::tie(other.partners[k], other.gaps[k]) = connect(*other.tree, other.added[k], *lane.tree, lane.counts);
  }
}

bool AtlasRrt::end_batch(Lane (&lanes)[2], SearchMonitor& monitor, std::optional<Meeting>& meeting) {
  for (int k = 0; k < std::max(lanes[0].count, lanes[1].count); ++k) {
    for (Lane& lane : lanes) {  // the start tree's extension first, as in the alternating loop
      if (k >= lane.count || lane.added[k] < 0) continue;
      monitor.counts.best_gap = std::min(monitor.counts.best_gap, lane.gaps[k]);  // as progress reports it
      if (lane.gaps[k] >= problem_.goal_tolerance) continue;
      const Meeting m = lane.tree->direction() > 0 ? Meeting{lane.added[k], lane.partners[k]}
                                                   : Meeting{lane.partners[k], lane.added[k]};
      if (accept(m, monitor.iterations() + 1)) {
        meeting = m;
        monitor.end_iteration();
        return true;
      }
    }
    monitor.end_iteration();
  }
  // What the next batch sees of the other tree.
  for (int i = 0; i < 2; ++i) {
    Lane& lane = lanes[i];
    const Lane& other = lanes[1 - i];
    lane.other_newest = lane.other->state(lane.other->size() - 1);
    lane.from_other = other.for_other;  // as many, of one size: copied in place
    lane.other_charts = other.grower->charts();
  }
  return !may_go_on(monitor);
}

std::optional<Meeting> AtlasRrt::search_paired(SearchMonitor& monitor) {
  // The start tree on this thread, the goal tree on the helper, each lane
  // set up on its thread (as the growers, atlas_rrt.cpp); the batch ends on
  // this one, the helper idle but for closing a gap's other side.
  Lane lanes[2];
  fork_join_.run([&] { set_up(lanes[0], true, monitor); }, [&] { set_up(lanes[1], false, monitor); });
  std::optional<Meeting> meeting;
  for (bool done = !may_go_on(monitor); !done; done = end_batch(lanes, monitor, meeting)) {
    fork_join_.run([&] { grow_batch(lanes[0]); }, [&] { grow_batch(lanes[1]); });
    fork_join_.run([&] { connect_batch(lanes[0], lanes[1]); }, [&] { connect_batch(lanes[1], lanes[0]); });
  }
  for (const Lane& lane : lanes) monitor.counts += lane.counts;
  return meeting;
}

}  // namespace kinoatlas::detail
