// The paired schedule: its lanes, their ring and their stop logic
// (paired_search.hpp).
#include "paired_search.hpp"

#include <algorithm>
#include <limits>
#include <random>
#include <span>
#include <stdexcept>
#include <thread>
#include <tuple>

namespace kinoatlas::detail {

namespace {

// The lag, in work units: about two extensions on the throw (an extension
// costs about 20). Longer lags let a lane run further ahead of the other
// before it waits, but its targets and meetings are staler.
constexpr long kLag = 40;
// Of the other lane's extensions read, the last this many offer their
// atlas targets (one each); a lane takes one about every third extension.
constexpr long kTargets = 4;
// Extensions a lane keeps published for the other: more than it can make
// within 2 kLag (at least 5 work units each) and the targets still on
// offer; a lane about to overwrite one still in use waits.
constexpr long kRing = 64;
static_assert(kRing > 2 * kLag / 5 + kTargets + 1);

constexpr long kNever = std::numeric_limits<long>::max();

// Lowers `value` to `to` if that is lower.
void lower(std::atomic<long>& value, long to) {
  long now = value.load();
  while (to < now && !value.compare_exchange_weak(now, to)) {
  }
}

}  // namespace

PairedSearch::PairedSearch(AtlasRrt& search) : search_(search) {}

std::pair<int, int> PairedSearch::published_goal_sizes() const {
  const Lane& lane = lanes_[1];
  const long n = lane.count.load(std::memory_order_acquire);
  if (n == 0) return {1, 1};  // its root, in its root's chart
  const Extension& e = lane.published[(n - 1) % kRing];
  return {e.nodes, e.charts};
}

void PairedSearch::set_up(Lane& lane, bool start) {
  lane.tree = start ? &search_.start_tree() : &search_.goal_tree();
  lane.grower = &search_.grower_of(*lane.tree);
  lane.other_root = start ? search_.goal_ : search_.start_;
  lane.base = lane.grower->work();
  const int nx = search_.manifold_.ambient_dim();
  lane.published.assign(kRing, Extension{0, -1, VecX(nx), VecX(nx), 0, 0});
  lane.events.reserve(8);
}

void PairedSearch::post_event(Lane& lane, Event event) {
  lower(stop_at_, event.at + kLag);
  lane.events.push_back(std::move(event));
}

// The other lane's extensions published up to the lag before this lane's
// time, against this lane's tree as it is now; the latest of them is what
// the lane's next extension reads.
void PairedSearch::check_meetings(Lane& self, const Lane& other, long published, int index) {
  const long seen_until = self.work - kLag;
  for (; self.checked < published; ++self.checked) {
    const Extension& e = other.published[self.checked % kRing];
    if (e.work_end > seen_until) break;
    if (e.added < 0) continue;
    const auto [partner, gap] = search_.connect(e.newest, *self.tree, self.counts);
    self.counts.best_gap = std::min(self.counts.best_gap, gap);
    if (gap >= search_.problem_.goal_tolerance) continue;
    const Meeting m = index == 0 ? Meeting{partner, e.added} : Meeting{e.added, partner};
    post_event(self, {self.work, index, m});
  }
  while (self.read + 1 < published && other.published[(self.read + 1) % kRing].work_end <= seen_until) ++self.read;
  // The other atlas' next target not yet taken, of the last kTargets read.
  self.next_target = std::max(self.next_target, self.read - kTargets + 1);
  self.released.store(std::min(self.read - kTargets + 1, self.checked), std::memory_order_release);
}

void PairedSearch::extend(Lane& self, const Lane& other) {
  const Extension* seen = self.read >= 0 ? &other.published[self.read % kRing] : nullptr;
  const bool target_left = seen && self.next_target <= self.read;
  const VecX& newest = seen ? seen->newest : self.other_root;
  OtherTree targets{self.other_root, newest,
                    target_left ? std::span<const VecX>(&other.published[self.next_target % kRing].target, 1)
                                : std::span<const VecX>(),
                    seen ? seen->charts : 0};
  const int added = self.grower->grow(*self.tree, targets, self.counts, *search_.termination_);
  self.next_target += static_cast<long>(targets.used);

  const long mine = self.count.load(std::memory_order_relaxed);
  Extension& e = self.published[mine % kRing];
  e.added = added;
  e.newest = self.tree->state(self.tree->size() - 1);
  self.grower->draw_atlas_target(e.target);
  e.charts = self.grower->charts();
  e.nodes = self.tree->size();
  e.work_end = self.work = self.grower->work() - self.base;
  self.count.store(mine + 1, std::memory_order_release);
}

PairedSearch::Step PairedSearch::step(Lane& self, Lane& other, int index) {
  // The run's end only comes sooner as events are posted: past it, the
  // lane stops without waiting (the checks at this time are finished once
  // both lanes have stopped, search_paired).
  if (self.work >= stop_at_.load(std::memory_order_acquire)) return Step::stopped;
  // What the other lane has published can be checked while waiting for it:
  // the checks are at this lane's present time and tree, whenever run.
  const long published = other.count.load(std::memory_order_acquire);
  check_meetings(self, other, published, index);
  // The other lane must have passed this one's time less the lag, and have
  // done with the extension this one would overwrite.
  const long other_work = published > 0 ? other.published[(published - 1) % kRing].work_end : 0;
  if (other_work <= self.work - kLag) return Step::blocked;
  if (self.count.load(std::memory_order_relaxed) - kRing >= other.released.load(std::memory_order_acquire))
    return Step::blocked;
  if (index == 0) {
    // The limits, as the start lane sees both trees (the goal tree as
    // published by the lag earlier): an event like a meeting.
    const Extension* seen = self.read >= 0 ? &other.published[self.read % kRing] : nullptr;
    const int nodes = self.tree->size() + (seen ? seen->nodes : 1);
    const int charts = self.grower->charts() + (seen ? seen->charts : 1);
    if ((nodes >= search_.settings_.max_nodes || charts >= search_.problem_.atlas.max_charts) &&
        (self.events.empty() || self.events.back().meeting))
      post_event(self, {self.work, index, std::nullopt});
  }
  if (self.work >= stop_at_.load(std::memory_order_acquire)) return Step::stopped;
  extend(self, other);
  return Step::extended;
}

// After each extension of the start lane, on the calling thread: progress,
// and the limits that end a search whatever its state (time, cancel, race).
void PairedSearch::end_start_step(SearchMonitor& monitor) {
  monitor.counts.best_gap = std::min(monitor.counts.best_gap, lanes_[0].counts.best_gap);
  monitor.end_iteration();
  if ((*search_.termination_)() || monitor.cancelled() ||
      (search_.race_ && search_.race_->lost(monitor.iterations(), search_.index_)))
    abort_.store(true);
}

// A lane on its own thread: it waits by polling, then yielding its core.
void PairedSearch::run_lane(Lane& self, Lane& other, int index, SearchMonitor& monitor) {
  try {
    for (int waits = 0; !abort_.load(std::memory_order_relaxed);) {
      const Step s = step(self, other, index);
      if (s == Step::stopped) return;
      if (s == Step::extended) {
        waits = 0;
        if (index == 0) end_start_step(monitor);
      } else if (++waits >= 64) {
        std::this_thread::yield();  // to the other lane, if it has no core
        if (index == 0 && (*search_.termination_)()) abort_.store(true);
      }
    }
  } catch (...) {
    abort_.store(true);  // the other lane must not wait for this one
    throw;
  }
}

// The same steps on one thread: each lane in turn for one step, or (for
// tests) for up to eight, a fixed random number, while it can step.
void PairedSearch::run_lanes_in_turn(SearchMonitor& monitor) {
  std::minstd_rand turns(7);
  const bool random = search_.schedule_ == Schedule::paired_in_random_turns;
  bool stopped[2] = {false, false};
  while (!abort_ && !(stopped[0] && stopped[1])) {
    bool moved = false;
    for (int i = 0; i < 2; ++i) {
      for (int k = random ? std::uniform_int_distribution<int>(1, 8)(turns) : 1; k > 0 && !stopped[i] && !abort_; --k) {
        const Step s = step(lanes_[i], lanes_[1 - i], i);
        stopped[i] = s == Step::stopped;
        if (s == Step::blocked) break;
        moved = true;
        if (i == 0 && s == Step::extended) end_start_step(monitor);
      }
    }
    if (!moved && !(stopped[0] && stopped[1])) throw std::logic_error("paired search: both lanes wait");
  }
}

PairedSearch::Settled PairedSearch::settle(SearchMonitor& monitor) {
  std::vector<Event> events;
  for (Lane& lane : lanes_) {
    events.insert(events.end(), lane.events.begin(), lane.events.end());
    lane.events.clear();
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return std::tie(a.at, a.lane) < std::tie(b.at, b.lane); });
  for (const Event& event : events) {
    if (!event.meeting) return {Settled::Outcome::unmet, std::nullopt};  // a limit
    if (search_.accept(*event.meeting, monitor.iterations())) return {Settled::Outcome::met, event.meeting};
  }
  return {};
}

std::optional<Meeting> PairedSearch::run(SearchMonitor& monitor) {
  // Each lane set up on its thread (as the growers, atlas_rrt.cpp).
  search_.fork_join_.run([&] { set_up(lanes_[0], true); }, [&] { set_up(lanes_[1], false); });
  for (Lane& lane : lanes_) lane.counts.best_gap = monitor.counts.best_gap;
  Settled settled;
  while (settled.outcome == Settled::Outcome::go_on) {
    stop_at_ = kNever;
    running_ = true;
    if (search_.fork_join_.concurrent())
      search_.fork_join_.run([&] { run_lane(lanes_[0], lanes_[1], 0, monitor); },
                             [&] { run_lane(lanes_[1], lanes_[0], 1, monitor); });
    else
      run_lanes_in_turn(monitor);
    running_ = false;
    if (abort_) break;
    // The checks at each lane's last time, with all the other has published.
    for (int i = 0; i < 2; ++i) check_meetings(lanes_[i], lanes_[1 - i], lanes_[1 - i].count.load(), i);
    settled = settle(monitor);
  }
  for (const Lane& lane : lanes_) {
    monitor.counts += lane.counts;
    monitor.counts.best_gap = std::min(monitor.counts.best_gap, lane.counts.best_gap);
  }
  return settled.meeting;
}

}  // namespace kinoatlas::detail
