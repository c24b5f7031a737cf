#include <kinoatlas/core/termination.hpp>
#include <kinoatlas/manifold/atlas.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/planning/motion_tree.hpp>
#include <kinoatlas/planning/gap_closing.hpp>
#include <kinoatlas/planning/planner.hpp>
#include <kinoatlas/planning/steering.hpp>

#include "search_monitor.hpp"
#include "search_race.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <stop_token>
#include <thread>
#include <utility>
#include <vector>

namespace kinoatlas {

namespace {

// States this close (planner metric) are one: as close as a closed gap.
constexpr double kSameState = 1e-6;

class AtlasRrt {
 public:
  explicit AtlasRrt(const Problem& problem)
      : problem_(problem),
        model_(problem.model),
        manifold_(model_, problem.avoidance),
        metric_(manifold_),
        atlas_(manifold_, problem.atlas),
        collisions_(model_, problem.obstacles, problem.collisions),
        integrator_(atlas_, problem.planner.integration, &collisions_),
        work_(manifold_),
        rng_(problem.planner.seed),
        dynamics_(model_),
        steering_(model_, metric_) {
    start_ = manifold_.state_of(problem.start_q, problem.start_v, dynamics_);
    goal_ = manifold_.state_of(problem.goal_q, problem.goal_v, dynamics_);
    effort_limit_ = effort_limits(model_);
    const int candidates = problem.planner.candidates(model_);
    candidate_u_.assign(candidates, VecX(model_.na()));
    predicted_.resize(candidates);
    order_.resize(candidates);
    candidate_.x.resize(manifold_.ambient_dim());
  }

  // The search; in a race (several threads) it is search `index` and stops
  // once another has won.
  PlanResult solve(const PlanControl& control, detail::SearchRace* race = nullptr, int index = 0);

 private:
  // The best motion found by one extension.
  struct Motion {
    VecX x;
    int chart = -1;
    VecX u;
    double duration = 0.0;
    double distance = 0.0;  // to the target
  };

  // One iteration's step for one tree: draw a target, extend the nearest
  // node towards it, add the motion, try to connect to the other tree.
  // Returns the meeting (start node, goal node) when the trees met.
  std::optional<std::pair<int, int>> grow(MotionTree& tree, const MotionTree& other, detail::SearchMonitor& monitor);
  void random_action(VecX& u);
  VecX draw_target(const MotionTree& other, bool bidirectional);
  // The extension's candidate actions into candidate_u_, the ones to
  // simulate first in order_; returns how many to simulate.
  int draw_candidates(const MotionTree& tree, int from, const VecX& target);
  // Simulates the candidates from node `from` and keeps the best motion in
  // `best`; false when none is added. Counts in `repeated` the candidates
  // not simulated because a child of the node was reached by that action.
  bool extend(const MotionTree& tree, int from, const VecX& target, Motion& best, long& repeated);
  void append_edge(Trajectory& t, const MotionTree& tree, int child, bool reverse);
  Trajectory extract(const MotionTree& start_tree, int start_node,
                     const MotionTree* goal_tree, int goal_node);

  const Problem& problem_;
  const Model& model_;
  StateManifold manifold_;
  StateMetric metric_;
  Atlas atlas_;
  CollisionChecker collisions_;
  LocalIntegrator integrator_;
  ChartWorkspace work_;
  Rng rng_;
  DynamicsData dynamics_;
  LinearisedSteering steering_;
  VecX start_, goal_;
  VecX effort_limit_;
  std::vector<VecX> candidate_u_;  // the extension's candidate actions
  VecX predicted_;              // each candidate's predicted distance to the target
  std::vector<int> order_;      // the candidates, closest prediction first
  ManifoldState candidate_;     // its state
  Motion motion_;               // the best motion of the current extension
  Motion fallback_;             // its best-predicted action's whole motion (always_extend)
};

void AtlasRrt::random_action(VecX& u) {
  for (int i = 0; i < model_.na(); ++i)
    u[i] = std::uniform_real_distribution<double>(-effort_limit_[i], effort_limit_[i])(rng_);
}

VecX AtlasRrt::draw_target(const MotionTree& other, bool bidirectional) {
  const PlannerSettings& s = problem_.planner;
  const double r = std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
  if (r < s.goal_bias) return VecX(other.state(0));
  if (bidirectional && r < s.goal_bias + s.connect_bias) return VecX(other.state(other.size() - 1));
  return atlas_.sample_target(rng_);
}

int AtlasRrt::draw_candidates(const MotionTree& tree, int from, const VecX& target) {
  const PlannerSettings& settings = problem_.planner;
  const double time = tree.direction() * settings.action_time;
  const int candidates = settings.candidates(model_);
  // One linearisation at the node serves every horizon.
  const bool steered = settings.steering == Steering::linearised && steering_.linearise(tree.state(from));
  for (int c = 0; c < candidates; ++c) {
    // Steered candidates aim over halving horizons (T, T/2, ...): the
    // prediction is best over short ones, long ones reach further.
    VecX& u = candidate_u_[c];
    if (steered && steering_.action(target, std::ldexp(time, -c), u)) {
      const double d = steering_.predicted_distance();
      predicted_[c] = std::isfinite(d) ? d : std::numeric_limits<double>::infinity();
    } else {
      random_action(u);
      predicted_[c] = std::numeric_limits<double>::infinity();  // no prediction: ranked last
    }
    order_[c] = c;
  }
  // The closest predictions first, ties in drawing order (no allocation).
  const int simulated = settings.simulated(model_);
  if (simulated < candidates)
    std::partial_sort(order_.begin(), order_.begin() + simulated, order_.begin() + candidates, [&](int a, int b) {
      return predicted_[a] < predicted_[b] || (predicted_[a] == predicted_[b] && a < b);
    });
  return simulated;
}

bool AtlasRrt::extend(const MotionTree& tree, int from, const VecX& target, Motion& best, long& repeated) {
  const double time = tree.direction() * problem_.planner.action_time;
  const int simulated = draw_candidates(tree, from, target);
  const double start_distance = metric_.distance(tree.state(from), target);
  best.distance = start_distance;
  bool found = false, whole = false, first = true;
  for (int i = 0; i < simulated; ++i) {
    const VecX& u = candidate_u_[order_[i]];
    // The same action from the same node runs the same motion (a saturated
    // steering action repeats whatever the target; only where it is cut
    // differs): it is not simulated again (docs/PLANNER.md).
    if (tree.has_child_with_action(from, u)) {
      ++repeated;
      continue;
    }
    candidate_.x = tree.state(from);  // sized once: no allocation per candidate
    candidate_.chart = tree.chart(from);
    double elapsed = 0.0;
    // Every accepted step is feasible; keep the one closest to the target.
    // A motion that came closer and then went back beyond where it started
    // is not integrated further: the rest would rarely come closer again
    // (on the throw, a third of the motion integrated lay after the closest
    // state; docs/PLANNER.md).
    const auto closest = [&](double t, const ManifoldState& s) {
      const double d = metric_.distance(s.x, target);
      if (d < best.distance) {
        best.x = s.x;
        best.chart = s.chart;
        best.u = u;
        best.duration = std::abs(t);
        best.distance = d;
        found = true;
      }
      return !(found && d > start_distance);
    };
    const StepStatus status = integrator_.integrate_while(candidate_, u, time, elapsed, closest);
    // The best-predicted action that was simulated ran whole.
    if (std::exchange(first, false) && !found && status == StepStatus::ok && elapsed != 0.0) {
      fallback_.x = candidate_.x;
      fallback_.chart = candidate_.chart;
      fallback_.u = u;
      fallback_.duration = std::abs(elapsed);
      whole = true;
    }
  }
  // Coming no closer, the best-predicted action still grows the tree when
  // it ran whole: such motions explore, and grow the atlas targets are drawn
  // from (docs/PLANNER.md).
  if (!found && whole && problem_.planner.always_extend) {
    fallback_.distance = metric_.distance(fallback_.x, target);
    std::swap(best, fallback_);
    found = true;
  }
  return found;
}

// Samples of the motion into `child`: from its parent for a forward tree;
// for a backward tree the motion runs from the child to the parent in
// forward time, so it is re-simulated backward and reversed.
void AtlasRrt::append_edge(Trajectory& t, const MotionTree& tree, int child, bool reverse) {
  const int parent = tree.parent(child);
  const VecX u = tree.action(child);
  const double duration = tree.duration(child);
  const int from = reverse ? child : parent;
  const int to = reverse ? parent : child;
  // Re-simulate the edge from the parent: the same steps as when it was grown.
  std::vector<std::pair<double, VecX>> steps;  // (time from the parent, state)
  ManifoldState state{VecX(tree.state(parent)), tree.chart(parent)};
  double elapsed = 0.0;
  LocalIntegrator integrator(atlas_, problem_.planner.integration, &collisions_);
  integrator.integrate(state, u, tree.direction() * duration, elapsed,
                       [&](double time, const ManifoldState& s) { steps.emplace_back(std::abs(time), s.x); });
  // The stored end node stands in for the last re-simulated state (they agree
  // to the integrator's reproducibility), so edges join exactly.
  if (!steps.empty()) steps.pop_back();
  // Times of the intermediate states measured from the edge's first sample.
  std::vector<std::pair<double, VecX>> inner;
  for (const auto& [time, x] : steps) inner.emplace_back(reverse ? duration - time : time, x);
  if (reverse) std::reverse(inner.begin(), inner.end());

  auto push = [&](double time, const VecX& x) { t.samples.push_back(make_sample(manifold_, time, x, u)); };
  if (t.samples.empty()) push(0.0, VecX(tree.state(from)));
  t.samples.back().u = u;
  const double t0 = t.samples.back().t;
  for (const auto& [time, x] : inner) push(t0 + time, x);
  push(t0 + duration, VecX(tree.state(to)));
}

Trajectory AtlasRrt::extract(const MotionTree& start_tree, int start_node,
                             const MotionTree* goal_tree, int goal_node) {
  Trajectory t = make_trajectory(model_);
  const std::vector<int> forward = start_tree.branch(start_node);
  for (std::size_t i = 1; i < forward.size(); ++i) append_edge(t, start_tree, forward[i], false);
  if (t.samples.empty())  // the start itself met the goal tree
    t.samples.push_back(make_sample(manifold_, 0.0, start_, VecX::Zero(model_.na())));
  if (!goal_tree) return t;
  const int junction = static_cast<int>(t.samples.size()) - 1;
  std::vector<int> backward = goal_tree->branch(goal_node);
  std::reverse(backward.begin(), backward.end());  // junction node ... goal root
  // The junction sample k+1: the goal tree's node, at the same time.
  const VecX x = VecX(goal_tree->state(goal_node));
  t.samples.push_back(make_sample(manifold_, t.samples.back().t, x, VecX::Zero(model_.na())));
  for (std::size_t i = 0; i + 1 < backward.size(); ++i) append_edge(t, *goal_tree, backward[i], true);
  // The zero-length junction interval carries the next action.
  t.samples[junction].u = t.samples[junction + 1].u;
  t.junction = Junction{junction, metric_.distance(VecX(start_tree.state(start_node)), x), std::nullopt};
  return t;
}

std::optional<std::pair<int, int>> AtlasRrt::grow(MotionTree& tree, const MotionTree& other,
                                                   detail::SearchMonitor& monitor) {
  const bool bidirectional = problem_.planner.bidirectional;
  const VecX target = draw_target(other, bidirectional);
  const int near = monitor.timed_nearest(tree, target);
  if (!extend(tree, near, target, motion_, monitor.repeated_motions)) return std::nullopt;
  // The same action from the same node ends in the same state (a saturated
  // steering action repeats whatever the target): a copy of a sibling would
  // add nothing but a second meeting as hopeless as the first.
  if (tree.has_child_near(near, motion_.x, kSameState)) {
    ++monitor.repeated_motions;
    return std::nullopt;
  }
  const int added = tree.add(motion_.x, motion_.chart, near, motion_.u, motion_.duration);
  // Try to connect: the other tree's nearest node (the goal for one tree).
  const int partner = bidirectional ? monitor.timed_nearest(other, motion_.x) : 0;
  const double gap = metric_.distance(motion_.x, other.state(partner));
  monitor.best_gap = std::min(monitor.best_gap, gap);
  if (gap >= problem_.goal_tolerance) return std::nullopt;
  return tree.direction() > 0 ? std::make_pair(added, partner) : std::make_pair(partner, added);
}

PlanResult AtlasRrt::solve(const PlanControl& control, detail::SearchRace* race, int index) {
  const PlannerSettings& settings = problem_.planner;
  const bool bidirectional = settings.bidirectional;
  MotionTree start_tree(metric_, +1, manifold_.ambient_dim(), model_.na());
  MotionTree goal_tree(metric_, -1, manifold_.ambient_dim(), model_.na());
  const VecX no_action = VecX::Zero(model_.na());
  start_tree.add(start_, atlas_.add_chart(start_, work_), -1, no_action, 0.0);
  goal_tree.add(goal_, atlas_.add_chart(goal_, work_), -1, no_action, 0.0);
  detail::SearchMonitor monitor(control, settings.seed, [&](PlannerStats& s) {
    s.start_tree_nodes = start_tree.size();
    s.goal_tree_nodes = bidirectional ? goal_tree.size() : 0;
    s.nodes = s.start_tree_nodes + s.goal_tree_nodes;
    s.charts = atlas_.size();
  });
  const Termination termination(settings.time_limit, control.stop);
  monitor.best_gap = metric_.distance(start_, goal_);

  // The paper's loop: grow both trees in turn until they meet, and (with
  // gap closing on) until a meeting's gap is closed: a meeting that cannot
  // be closed is no plan, and the search goes on for another.
  std::optional<std::pair<int, int>> meeting;
  Trajectory trajectory;
  std::optional<GapClosingResult> closing;
  int rejected = 0;
  double rejected_time = 0.0, rejected_gap = 0.0;
  // `at`: the iteration count the meeting is ranked by in a race.
  const auto accept = [&](std::pair<int, int> m, long at) {
    trajectory = bidirectional ? extract(start_tree, m.first, &goal_tree, m.second)
                               : extract(start_tree, m.first, nullptr, 0);
    if (!settings.close_gap || !trajectory.junction) return true;
    closing = close_gap(problem_, trajectory, settings.gap_closing,
                        race ? termination.or_stopped_by(race->closing(at, index)) : termination);
    if (closing->closed) return true;
    ++rejected;
    rejected_time += closing->time_s;
    rejected_gap = closing->gap_before;
    return false;
  };
  if (monitor.best_gap < problem_.goal_tolerance && accept({0, 0}, 0)) meeting = {0, 0};
  while (!meeting && !termination() && !monitor.cancelled() && !(race && race->lost(monitor.iterations(), index)) &&
         monitor.nodes() < settings.max_nodes && atlas_.size() < problem_.atlas.max_charts) {
    meeting = grow(start_tree, goal_tree, monitor);
    if (!meeting && bidirectional) meeting = grow(goal_tree, start_tree, monitor);
    if (meeting && !accept(*meeting, monitor.iterations() + 1)) meeting.reset();
    monitor.end_iteration();
  }

  if (!meeting) {
    const bool cancelled = monitor.cancelled() || termination.cancelled();
    PlanResult result = unsolved_result(
        model_, cancelled ? PlanStatus::cancelled : PlanStatus::limit_reached,
        cancelled   ? kCancelledMessage
        : rejected  ? fmt::format("no closed plan within the limits ({} meetings of the trees, none of their "
                                  "gaps closed; the last was {:.4f}; {:.1f} s spent closing)",
                                  rejected, rejected_gap, rejected_time)
                    : fmt::format("no plan within the limits (closest approach {:.4f} > tolerance {:.4f})",
                                  monitor.best_gap, problem_.goal_tolerance),
        PlannerKind::atlas_rrt, problem_.avoidance.enabled, settings.seed);
    result.stats = monitor.finish();
    return result;
  }
  if (race) race->finished(monitor.iterations(), index);
  PlanResult result;
  result.status = PlanStatus::solved;
  result.singularity_avoidance = problem_.avoidance.enabled;
  result.trajectory = std::move(trajectory);
  if (closing) {
    closing->rejected_meetings = rejected;
    closing->rejected_time_s = rejected_time;
    result.gap_closing = closing;
  }
  const Sample& last = result.trajectory.samples.back();
  result.goal_error = metric_.distance(last.q, last.v, problem_.goal_q, problem_.goal_v);
  result.stats = monitor.finish();  // after the extraction, which adds charts
  return result;
}

// planner.threads searches, one per thread, each with its own seed; the
// winner's plan (search_race.hpp). Search 0 runs on the calling thread and
// is the only one that reports progress (so a callback that needs the
// caller's thread, as Python's signal check does, still works); a cancel,
// from outside or from that callback, stops them all.
PlanResult race_searches(const Problem& problem, const PlanControl& control) {
  const int n = problem.planner.threads;
  detail::SearchRace race(n);
  std::stop_source stop_all;
  std::stop_callback forward(control.stop, [&] { stop_all.request_stop(); });
  std::vector<PlanResult> results(n);
  std::vector<std::exception_ptr> errors(n);
  const auto run = [&](int k) {
    try {
      Problem own = problem;
      own.planner.seed = search_seed(problem.planner.seed, k);
      PlanControl own_control;
      own_control.stop = stop_all.get_token();
      if (k == 0) {
        own_control.progress = control.progress;
        own_control.progress_interval = control.progress_interval;
      }
      results[k] = AtlasRrt(own).solve(own_control, &race, k);
      if (results[k].status == PlanStatus::cancelled) stop_all.request_stop();
    } catch (...) {
      errors[k] = std::current_exception();
      stop_all.request_stop();
    }
  };
  {
    std::vector<std::jthread> threads;
    for (int k = 1; k < n; ++k) threads.emplace_back(run, k);
    run(0);
  }  // joined
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  const int winner = race.winner();
  PlanResult result = std::move(results[winner >= 0 ? winner : 0]);
  result.stats.seed = problem.planner.seed;
  result.stats.threads = n;
  return result;
}

}  // namespace

std::uint64_t search_seed(std::uint64_t seed, int index) {
  if (index == 0) return seed;
  // SplitMix64's finaliser of the pair: well spread for neighbouring seeds.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(index);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return (z ^ (z >> 31)) >> 1;  // within the seeds' range, [0, 2^63)
}

PlanResult plan(const Problem& full_problem, const PlanControl& control) {
  validate_problem(full_problem);
  const Problem problem = planning_problem(full_problem);
  if (problem.avoidance.enabled) {
    // b det(Phi_r) = 1 has two sheets, one per sign of det: no motion on X
    // joins states on different sheets.
    DynamicsData data(problem.model);
    const double start_det = singularity_function(problem.model, problem.start_q, data);
    const double goal_det = singularity_function(problem.model, problem.goal_q, data);
    if ((start_det > 0) != (goal_det > 0))
      return unsolved_result(problem.model, PlanStatus::no_solution_exists,
                             fmt::format("start and goal have opposite signs of det(Phi_r) ({:+.4f} and "
                                         "{:+.4f}): no singularity-free trajectory joins them",
                                         start_det, goal_det),
                             PlannerKind::atlas_rrt, true, problem.planner.seed);
  }
  // Gap closing is part of the search (AtlasRrt::solve): its time counts,
  // and the time limit holds for both together.
  if (problem.planner.threads > 1) return race_searches(problem, control);
  return AtlasRrt(problem).solve(control);
}

}  // namespace kinoatlas
