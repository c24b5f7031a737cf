#include "tree_growth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace kinoatlas::detail {

namespace {

// States this close (planner metric) are one: as close as a closed gap.
constexpr double kSameState = 1e-6;

}  // namespace

TreeGrower::TreeGrower(const Problem& problem, const StateManifold& manifold, const StateMetric& metric,
                       std::uint64_t seed)
    : problem_(problem),
      model_(problem.model),
      manifold_(manifold),
      metric_(metric),
      atlas_(manifold_, problem.atlas),
      collisions_(model_, problem.obstacles, problem.collisions),
      integrator_(atlas_, problem.planner.integration, &collisions_),
      work_(manifold_),
      rng_(seed),
      steering_(model_, metric_) {
  effort_limit_ = effort_limits(model_);
  const int candidates = problem.planner.candidates(model_);
  candidate_u_.assign(candidates, VecX(model_.na()));
  predicted_.resize(candidates);
  order_.resize(candidates);
  candidate_.x.resize(manifold_.ambient_dim());
}

void TreeGrower::random_action(VecX& u) {
  for (int i = 0; i < model_.na(); ++i)
    u[i] = std::uniform_real_distribution<double>(-effort_limit_[i], effort_limit_[i])(rng_);
}

VecX TreeGrower::draw_target(OtherTree& other) {
  const PlannerSettings& s = problem_.planner;
  const double r = std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
  if (r < s.goal_bias) return other.root;
  if (s.bidirectional && r < s.goal_bias + s.connect_bias) return other.newest;
  if (other.charts > 0 && other.used < other.atlas_targets.size()) {
    // A chart of either atlas, each as likely.
    std::uniform_int_distribution<int> pick(0, atlas_.size() + other.charts - 1);
    if (pick(rng_) >= atlas_.size()) return other.atlas_targets[other.used++];
  }
  return atlas_.sample_target(rng_);
}

bool TreeGrower::linearise_at(const MotionTree& tree, int node) {
  Linearisations& cache = linearisations_[tree.direction() > 0 ? 0 : 1];
  const std::size_t size = steering_.linearisation_size();
  if (cache.known.size() < static_cast<std::size_t>(tree.size())) {
    cache.known.resize(tree.size(), 0);
    cache.values.resize(tree.size() * size);
  }
  double* values = cache.values.data() + node * size;
  signed char& known = cache.known[node];
  if (known == 0) {
    known = steering_.linearise(tree.state(node)) ? 1 : -1;
    if (known > 0) steering_.save_linearisation(values);
  } else if (known > 0) {
    steering_.load_linearisation(tree.state(node), values);
  }
  return known > 0;
}

int TreeGrower::draw_candidates(const MotionTree& tree, int from, const VecX& target) {
  const PlannerSettings& settings = problem_.planner;
  const double time = tree.direction() * settings.action_time;
  const int candidates = settings.candidates(model_);
  // One linearisation at the node serves every horizon.
  const bool steered = settings.steering == Steering::linearised && linearise_at(tree, from);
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

bool TreeGrower::extend(const MotionTree& tree, int from, const VecX& target, Motion& best, long& repeated,
                        const Termination& termination) {
  const double time = tree.direction() * problem_.planner.action_time;
  const int simulated = draw_candidates(tree, from, target);
  const double start_distance = metric_.distance(tree.state(from), target);
  best.distance = start_distance;
  bool found = false, whole = false, first = true;
  for (int i = 0; i < simulated && !termination(); ++i) {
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
      return !(found && d > start_distance) && !termination();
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

int TreeGrower::grow(MotionTree& tree, OtherTree& other, SearchCounts& counts, const Termination& termination) {
  ++extensions_;
  if (tree.direction() < 0) ++counts.goal_tree_extensions;
  const VecX target = draw_target(other);
  const int near = counts.timed_nearest(tree, target);
  if (!extend(tree, near, target, motion_, counts.repeated_motions, termination)) return -1;
  // The same action from the same node ends in the same state (a saturated
  // steering action repeats whatever the target): a copy of a sibling would
  // add nothing but a second meeting as hopeless as the first.
  if (tree.has_child_near(near, motion_.x, kSameState)) {
    ++counts.repeated_motions;
    return -1;
  }
  return tree.add(motion_.x, motion_.chart, near, motion_.u, motion_.duration);
}

void TreeGrower::append_edge(Trajectory& t, const MotionTree& tree, int child, bool reverse) {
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

}  // namespace kinoatlas::detail
