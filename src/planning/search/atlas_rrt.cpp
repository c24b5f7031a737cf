#include "atlas_rrt.hpp"
#include "paired_search.hpp"

#include <kinoatlas/planning/gap_closing.hpp>

#include "planning/gap_closing/parallel_gap_closing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <iterator>

namespace kinoatlas::detail {

AtlasRrt::AtlasRrt(const Problem& problem, Schedule schedule)
    : problem_(problem),
      settings_(problem.planner),
      model_(problem.model),
      schedule_(settings_.bidirectional ? schedule : Schedule::alternating),
      manifold_(model_, problem.avoidance),
      metric_(manifold_),
      fork_join_(schedule_ == Schedule::paired) {
  DynamicsData dynamics(model_);
  start_ = manifold_.state_of(problem.start_q, problem.start_v, dynamics);
  goal_ = manifold_.state_of(problem.goal_q, problem.goal_v, dynamics);
  // Each tree and its grower are built on the thread that grows the tree,
  // so that their buffers lie in that thread's part of the heap: built on
  // one thread, the two threads' buffers shared cache lines (the gap
  // closer's two sides ran 1.1x faster on two threads instead of 1.3x).
  // The goal tree's random stream: an index no race uses.
  const int nx = manifold_.ambient_dim(), na = model_.na();
  fork_join_.run(
      [&] {
        start_grower_ = std::make_unique<TreeGrower>(problem, manifold_, metric_, settings_.seed);
        start_tree_ = std::make_unique<MotionTree>(metric_, +1, nx, na);
      },
      [&] {
        if (schedule_ == Schedule::alternating) {
          goal_tree_ = std::make_unique<MotionTree>(metric_, -1, nx, na);
          return;
        }
        goal_copy_ = std::make_unique<ProblemCopy>(problem);
        const ProblemCopy& own = *goal_copy_;
        goal_grower_ = std::make_unique<TreeGrower>(own.problem, own.manifold, own.metric,
                                                    search_seed(settings_.seed, kMaxPlannerThreads));
        goal_tree_ = std::make_unique<MotionTree>(own.metric, -1, nx, na);
      });
}

AtlasRrt::~AtlasRrt() = default;

std::pair<int, int> AtlasRrt::goal_sizes() const {
  if (paired_ && paired_->running()) return paired_->published_goal_sizes();
  return {goal_tree().size(), goal_grower_ ? goal_grower_->charts() : 0};
}

std::pair<int, double> AtlasRrt::connect(Eigen::Ref<const VecX> x, const MotionTree& other, SearchCounts& counts) {
  // The other tree's nearest node (the goal for one tree).
  const int partner = settings_.bidirectional ? counts.timed_nearest(other, x) : 0;
  return {partner, metric_.distance(x, other.state(partner))};
}

bool AtlasRrt::accept(Meeting m, long at) {
  const bool junction = settings_.bidirectional;  // one tree: a meeting is its node at the goal
  // Where the trees meet in a region whose gaps do not close, they meet
  // there again and again: on the throw at 8 N m one start node met 49 goal
  // nodes, and 741 of 897 failed closings were of start nodes that had
  // failed twice already. A node that has failed kMaxFailedClosings times
  // takes part in no more closings (docs/PLANNER.md).
  if (junction && settings_.close_gap && hopeless(m)) {
    ++skipped_;
    if (!in_goal_region(m.first)) return false;
    trajectory_ = extract(m.first, std::nullopt);
    closing_.emplace();
    return end_in_goal_region();
  }
  trajectory_ = extract(m.first, junction ? std::optional<int>(m.second) : std::nullopt);
  if (!settings_.close_gap || !trajectory_.junction) return true;
  closing_ = close_gap(problem_, trajectory_, settings_.gap_closing,
                       race_ ? termination_->or_stopped_by(race_->closing(at, index_)) : *termination_, fork_join_);
  if (closing_->closed) return true;
  // A start tree that reached the goal region needs no junction: its
  // branch alone is a plan, as one tree's is. Where the effort limits are
  // low the trees meet moving fast with their forces saturated, and no
  // local adjustment closes those gaps (docs/PLANNER.md).
  if (in_goal_region(m.first)) {
    trajectory_ = extract(m.first, std::nullopt);
    return end_in_goal_region();
  }
  ++rejected_;
  rejected_time_ += closing_->time_s;
  rejected_gap_ = closing_->gap_before;
  record_failure(m);
  return false;
}

bool AtlasRrt::in_goal_region(int start_node) const {
  return metric_.distance(start_tree().state(start_node), goal_) < problem_.goal_tolerance;
}

bool AtlasRrt::end_in_goal_region() {
  closing_->goal_region = true;
  closing_->message += std::string(closing_->message.empty() ? "" : "; ") +
                       "the start tree's end lies within the goal tolerance: the plan ends there";
  return true;
}

bool AtlasRrt::hopeless(Meeting m) const {
  const auto failed = [](const std::vector<std::uint8_t>& failures, int node) {
    return node < static_cast<int>(failures.size()) && failures[node] >= kMaxFailedClosings;
  };
  return failed(start_failures_, m.first) || failed(goal_failures_, m.second);
}

void AtlasRrt::record_failure(Meeting m) {
  for (auto [failures, node] : {std::pair{&start_failures_, m.first}, {&goal_failures_, m.second}}) {
    if (node >= static_cast<int>(failures->size())) failures->resize(node + 1, 0);
    if ((*failures)[node] < kMaxFailedClosings) ++(*failures)[node];
  }
}

bool AtlasRrt::may_go_on(SearchMonitor& monitor) const {
  return !(*termination_)() && !monitor.cancelled() && !(race_ && race_->lost(monitor.iterations(), index_)) &&
         monitor.nodes() < settings_.max_nodes && charts() < problem_.atlas.max_charts;
}

namespace {

// Nodes a tree has added per extension, its root counting as one.
double yield(const MotionTree& tree, long extensions) { return tree.size() / (extensions + 1.0); }

}  // namespace

// Grow both trees in turn until they meet, and (with gap closing on) until
// a meeting's gap is closed: a meeting that cannot be closed is no plan,
// and the search goes on for another.
//
// A tree whose extensions mostly repeat (saturated forces steer its
// frontier nodes to the same motions again) spends its iterations on
// nothing, so the goal tree takes its turn only while its extensions add
// nodes at least kGoalTreeYield as often as the start tree's. On the throw
// at 10-15 N m it adds 0.5-0.9 as many and takes nearly every turn; at
// 8 N m, grown backward from the fast release, 0.3-0.45 as many, and the
// start tree searches mostly alone, for the goal region or the goal tree's
// nodes, until its own yield has fallen to twice the goal tree's
// (docs/PLANNER.md, "Meetings at low effort limits").
std::optional<Meeting> AtlasRrt::search_alternating(SearchMonitor& monitor) {
  TreeGrower& grower = *start_grower_;
  const auto grow = [&](MotionTree& tree, const MotionTree& other) -> std::optional<Meeting> {
    OtherTree targets{other.state(0), other.state(other.size() - 1)};  // its root and newest node
    const int added = grower.grow(tree, targets, monitor.counts, *termination_);
    if (added < 0) return std::nullopt;
    const auto [partner, gap] = connect(tree.state(added), other, monitor.counts);
    monitor.counts.best_gap = std::min(monitor.counts.best_gap, gap);
    if (gap >= problem_.goal_tolerance) return std::nullopt;
    return tree.direction() > 0 ? Meeting{added, partner} : Meeting{partner, added};
  };
  const long& goal_extensions = monitor.counts.goal_tree_extensions;  // the start tree's: the iterations
  while (may_go_on(monitor)) {
    std::optional<Meeting> meeting = grow(start_tree(), goal_tree());
    if (!meeting && settings_.bidirectional &&
        yield(goal_tree(), goal_extensions) >= kGoalTreeYield * yield(start_tree(), monitor.iterations() + 1))
      meeting = grow(goal_tree(), start_tree());
    const bool met = meeting && accept(*meeting, monitor.iterations() + 1);
    monitor.end_iteration();
    if (met) return meeting;
  }
  return std::nullopt;
}

// The branches are re-simulated at once, each by its tree's grower (on its
// thread in the paired schedule); the goal branch's samples start at the
// junction's time, summed from the start branch's durations in the order
// its samples add them, so the result does not depend on the schedule.
Trajectory AtlasRrt::extract(int start_node, std::optional<int> goal_node) {
  const std::vector<int> branch = start_tree().branch(start_node);
  Trajectory t = make_trajectory(model_), after = make_trajectory(model_);
  VecX x;  // the goal tree's junction node
  fork_join_.run(
      [&] {
        for (std::size_t i = 1; i < branch.size(); ++i)
          grower_of(start_tree()).append_edge(t, start_tree(), branch[i], false);
        if (t.samples.empty())  // the start itself met the goal tree
          t.samples.push_back(make_sample(manifold_, 0.0, start_, VecX::Zero(model_.na())));
      },
      [&] {
        if (!goal_node) return;
        double t_junction = 0.0;
        for (std::size_t i = 1; i < branch.size(); ++i) t_junction += start_tree().duration(branch[i]);
        std::vector<int> back = goal_tree().branch(*goal_node);
        std::reverse(back.begin(), back.end());  // junction node ... goal root
        // The junction sample k+1: the goal tree's node, at the same time.
        x = goal_tree().state(*goal_node);
        after.samples.push_back(make_sample(manifold_, t_junction, x, VecX::Zero(model_.na())));
        for (std::size_t i = 0; i + 1 < back.size(); ++i)
          grower_of(goal_tree()).append_edge(after, goal_tree(), back[i], true);
      });
  if (!goal_node) return t;
  const int junction = static_cast<int>(t.samples.size()) - 1;
  t.samples.insert(t.samples.end(), std::make_move_iterator(after.samples.begin()),
                   std::make_move_iterator(after.samples.end()));
  // The zero-length junction interval carries the next action.
  t.samples[junction].u = t.samples[junction + 1].u;
  t.junction = Junction{junction, metric_.distance(VecX(start_tree().state(start_node)), x), std::nullopt};
  return t;
}

PlanResult AtlasRrt::solve(const PlanControl& control, SearchRace* race, int index) {
  race_ = race;
  index_ = index;
  termination_.emplace(settings_.time_limit, control.stop);
  const bool bidirectional = settings_.bidirectional;
  const VecX no_action = VecX::Zero(model_.na());
  // Each root (its tree's first buffers, its atlas' first chart) added on
  // the thread that grows the tree, as the growers are built.
  fork_join_.run([&] { start_tree().add(start_, grower_of(start_tree()).add_chart(start_), -1, no_action, 0.0); },
                 [&] { goal_tree().add(goal_, grower_of(goal_tree()).add_chart(goal_), -1, no_action, 0.0); });
  SearchMonitor monitor(control, settings_.seed, [&](PlannerStats& s) {
    s.start_tree_nodes = start_tree().size();
    s.goal_tree_nodes = bidirectional ? goal_sizes().first : 0;
    s.nodes = s.start_tree_nodes + s.goal_tree_nodes;
    s.charts = charts();
  });
  monitor.counts.best_gap = metric_.distance(start_, goal_);
  std::optional<Meeting> meeting;
  if (monitor.counts.best_gap < problem_.goal_tolerance && accept({0, 0}, 0))
    meeting = Meeting{0, 0};
  else if (schedule_ == Schedule::alternating)
    meeting = search_alternating(monitor);
  else
    meeting = (paired_ = std::make_unique<PairedSearch>(*this))->run(monitor);
  // The helper's CPU time, read on it (it has run only this search's tasks).
  if (fork_join_.concurrent()) fork_join_.run([] {}, [&] { monitor.counts.helper_cpu_s = thread_cpu_seconds(); });
  return result(meeting, monitor);
}

PlanResult AtlasRrt::result(std::optional<Meeting> meeting, SearchMonitor& monitor) {
  if (!meeting) {
    const bool cancelled = monitor.cancelled() || termination_->cancelled();
    PlanResult result = unsolved_result(
        model_, cancelled ? PlanStatus::cancelled : PlanStatus::limit_reached,
        cancelled   ? kCancelledMessage
        : rejected_ ? fmt::format("no closed plan within the limits ({} meetings of the trees, none of their "
                                  "gaps closed; the last was {:.4f}; {:.1f} s spent closing; {} more not tried: "
                                  "a node of theirs had failed {} closings)",
                                  rejected_, rejected_gap_, rejected_time_, skipped_, kMaxFailedClosings)
                    : fmt::format("no plan within the limits (closest approach {:.4f} > tolerance {:.4f})",
                                  monitor.counts.best_gap, problem_.goal_tolerance),
        PlannerKind::atlas_rrt, problem_.avoidance.enabled, settings_.seed);
    result.stats = monitor.finish();
    return result;
  }
  if (race_) race_->finished(monitor.iterations(), index_);
  PlanResult result;
  result.status = PlanStatus::solved;
  result.singularity_avoidance = problem_.avoidance.enabled;
  result.trajectory = std::move(trajectory_);
  if (closing_) {
    closing_->rejected_meetings = rejected_;
    closing_->rejected_time_s = rejected_time_;
    closing_->skipped_meetings = skipped_;
    result.gap_closing = closing_;
  }
  const Sample& last = result.trajectory.samples.back();
  result.goal_error = metric_.distance(last.q, last.v, problem_.goal_q, problem_.goal_v);
  result.stats = monitor.finish();  // after the extraction, which adds charts
  return result;
}

}  // namespace kinoatlas::detail
