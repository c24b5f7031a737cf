#include <kinoatlas/motion_tree.hpp>
#include <kinoatlas/gap_closing.hpp>
#include <kinoatlas/planner.hpp>
#include <kinoatlas/steering.hpp>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <malloc.h>
#include <optional>

namespace kinoatlas {

namespace {

// Bytes the heap has handed out and not taken back (glibc).
double heap_in_use() {
  const struct mallinfo2 info = mallinfo2();
  return static_cast<double>(info.uordblks + info.hblkhd);
}

// 1000, 2000, 5000, 10000, 20000, ...: where the cost of growth is recorded.
int next_growth_mark(int mark) {
  int decade = 1;
  while (mark >= 10 * decade) decade *= 10;
  const int digit = mark / decade;
  return (digit == 1 ? 2 : digit == 2 ? 5 : 10) * decade;
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

class AtlasRrt {
 public:
  explicit AtlasRrt(const Problem& problem)
      : problem_(problem),
        model_(problem.model),
        manifold_(model_, problem.avoidance),
        metric_(manifold_),
        atlas_(manifold_, problem.atlas),
        integrator_(atlas_, problem.planner.integration),
        work_(manifold_),
        rng_(problem.planner.seed),
        dynamics_(model_),
        steering_(model_, metric_) {
    start_ = manifold_.state_of(problem.start_q, problem.start_v, dynamics_);
    goal_ = manifold_.state_of(problem.goal_q, problem.goal_v, dynamics_);
    effort_limit_ = effort_limits(model_);
    candidate_u_.resize(model_.na());
    candidate_.x.resize(manifold_.ambient_dim());
  }

  PlanResult solve(const Progress& progress);

 private:
  // The best motion found by one extension.
  struct Motion {
    VecX x;
    int chart = -1;
    VecX u;
    double duration = 0.0;
    double distance = 0.0;  // to the target
  };

  void random_action(VecX& u);
  VecX draw_target(const MotionTree& other, bool bidirectional);
  bool extend(const MotionTree& tree, int from, const VecX& target, Motion& best);
  void append_edge(Trajectory& t, const MotionTree& tree, int child, bool reverse);
  Trajectory extract(const MotionTree& start_tree, int start_node,
                     const MotionTree* goal_tree, int goal_node);

  const Problem& problem_;
  const Model& model_;
  StateManifold manifold_;
  StateMetric metric_;
  Atlas atlas_;
  LocalIntegrator integrator_;
  ChartWorkspace work_;
  Rng rng_;
  DynamicsData dynamics_;
  LinearisedSteering steering_;
  VecX start_, goal_;
  VecX effort_limit_;
  VecX candidate_u_;            // the action of the candidate being simulated
  ManifoldState candidate_;     // its state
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

bool AtlasRrt::extend(const MotionTree& tree, int from, const VecX& target, Motion& best) {
  const double time = tree.direction() * problem_.planner.action_time;
  best.distance = metric_.distance(tree.state(from), target);
  bool found = false;
  for (int c = 0; c < problem_.planner.candidates(model_); ++c) {
    // Steered candidates aim over halving horizons (T, T/2, ...): the
    // prediction is best over short ones, long ones reach further.
    VecX& u = candidate_u_;
    if (problem_.planner.steering == Steering::random ||
        !steering_.action(tree.state(from), target, std::ldexp(time, -c), u))
      random_action(u);
    candidate_.x = tree.state(from);  // sized once: no allocation per candidate
    candidate_.chart = tree.chart(from);
    double elapsed = 0.0;
    // Every accepted step is feasible; keep the one closest to the target.
    integrator_.integrate(candidate_, u, time, elapsed, [&](double t, const ManifoldState& s) {
      const double d = metric_.distance(s.x, target);
      if (d < best.distance) {
        best.x = s.x;
        best.chart = s.chart;
        best.u = u;
        best.duration = std::abs(t);
        best.distance = d;
        found = true;
      }
    });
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
  LocalIntegrator integrator(atlas_, problem_.planner.integration);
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
  if (!goal_tree) {
    t.extra["junction"] = nullptr;
    return t;
  }
  const int junction = static_cast<int>(t.samples.size()) - 1;
  std::vector<int> backward = goal_tree->branch(goal_node);
  std::reverse(backward.begin(), backward.end());  // junction node ... goal root
  // The junction sample k+1: the goal tree's node, at the same time.
  const VecX x = VecX(goal_tree->state(goal_node));
  t.samples.push_back(make_sample(manifold_, t.samples.back().t, x, VecX::Zero(model_.na())));
  for (std::size_t i = 0; i + 1 < backward.size(); ++i) append_edge(t, *goal_tree, backward[i], true);
  // The zero-length junction interval carries the next action.
  t.samples[junction].u = t.samples[junction + 1].u;
  t.extra["junction"] = {
      {"index", junction},
      {"gap", metric_.distance(VecX(start_tree.state(start_node)), x)}};
  return t;
}

PlanResult AtlasRrt::solve(const Progress& progress) {
  using Clock = std::chrono::steady_clock;
  const auto wall_start = Clock::now();
  const double cpu_start = thread_cpu_seconds();
  const double heap_start = heap_in_use();
  double nearest_time = 0.0;
  auto timed_nearest = [&](const MotionTree& tree, const VecX& x) {
    const auto t0 = Clock::now();
    const int node = tree.nearest(x);
    nearest_time += std::chrono::duration<double>(Clock::now() - t0).count();
    return node;
  };
  int growth_mark = 1000;
  const PlannerSettings& settings = problem_.planner;
  PlanResult result;
  result.stats.seed = settings.seed;

  const bool bidirectional = settings.bidirectional;
  MotionTree start_tree(metric_, +1, manifold_.ambient_dim(), model_.na());
  MotionTree goal_tree(metric_, -1, manifold_.ambient_dim(), model_.na());
  const VecX no_action = VecX::Zero(model_.na());
  start_tree.add(start_, atlas_.add_chart(start_, work_), -1, no_action, 0.0);
  goal_tree.add(goal_, atlas_.add_chart(goal_, work_), -1, no_action, 0.0);

  auto node_count = [&] { return start_tree.size() + (bidirectional ? goal_tree.size() : 0); };
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - wall_start).count(); };
  auto update_stats = [&] {
    PlannerStats& s = result.stats;
    s.planning_time_s = elapsed();
    s.cpu_time_s = thread_cpu_seconds() - cpu_start;
    s.start_tree_nodes = start_tree.size();
    s.goal_tree_nodes = bidirectional ? goal_tree.size() : 0;
    s.nodes = node_count();
    s.charts = atlas_.size();
    s.nearest_time_s = nearest_time;
    s.heap_bytes = heap_in_use() - heap_start;
  };

  double best_gap = metric_.distance(start_, goal_);
  std::optional<std::pair<int, int>> meeting;  // (start node, goal node)
  if (best_gap < problem_.goal_tolerance) meeting = {0, 0};
  double next_report = progress.interval;
  Motion motion;

  while (!meeting) {
    if (elapsed() >= settings.time_limit || node_count() >= settings.max_nodes ||
        atlas_.size() >= problem_.atlas.max_charts)
      break;
    for (int side = 0; side < (bidirectional ? 2 : 1) && !meeting; ++side) {
      MotionTree& tree = side == 0 ? start_tree : goal_tree;
      const MotionTree& other = side == 0 ? goal_tree : start_tree;
      const VecX target = draw_target(other, bidirectional);
      const int near = timed_nearest(tree, target);
      if (!extend(tree, near, target, motion)) continue;
      const int added = tree.add(motion.x, motion.chart, near, motion.u, motion.duration);
      // Try to connect: the other tree's nearest node (the goal for one tree).
      const int partner = bidirectional ? timed_nearest(other, motion.x) : 0;
      const double gap = metric_.distance(motion.x, other.state(partner));
      best_gap = std::min(best_gap, gap);
      if (gap < problem_.goal_tolerance)
        meeting = side == 0 ? std::make_pair(added, partner) : std::make_pair(partner, added);
    }
    ++result.stats.iterations;
    if (node_count() >= growth_mark) {
      update_stats();
      const PlannerStats& st = result.stats;
      result.stats.growth.push_back({st.nodes, st.iterations, st.planning_time_s, st.nearest_time_s, st.heap_bytes});
      growth_mark = next_growth_mark(growth_mark);
    }
    if (progress.report && elapsed() >= next_report) {
      update_stats();
      result.stats.best_gap = best_gap;
      progress.report(result.stats);
      next_report = elapsed() + progress.interval;
    }
  }
  update_stats();
  result.stats.best_gap = best_gap;

  if (meeting) {
    result.status = PlanStatus::solved;
    result.trajectory = bidirectional ? extract(start_tree, meeting->first, &goal_tree, meeting->second)
                                      : extract(start_tree, meeting->first, nullptr, 0);
    const Sample& last = result.trajectory.samples.back();
    result.trajectory.extra["goal_error"] =
        metric_.distance(last.q, last.v, problem_.goal_q, problem_.goal_v);
  } else {
    result.status = PlanStatus::limit_reached;
    result.trajectory = make_trajectory(model_);
    result.trajectory.success = false;
    result.message = fmt::format("no plan within the limits (closest approach {:.4f} > tolerance {:.4f})",
                                 best_gap, problem_.goal_tolerance);
    result.trajectory.extra["message"] = result.message;
    result.trajectory.extra["junction"] = nullptr;
  }
  result.trajectory.success = result.status == PlanStatus::solved;
  update_stats();  // extraction adds charts
  return result;
}

}  // namespace

nlohmann::json stats_to_json(const PlannerStats& s) {
  nlohmann::json growth = nlohmann::json::array();
  for (const GrowthPoint& g : s.growth)
    growth.push_back({{"nodes", g.nodes}, {"iterations", g.iterations}, {"time_s", g.time_s},
                      {"nearest_time_s", g.nearest_time_s}, {"heap_bytes", g.heap_bytes}});
  return {{"planning_time_s", s.planning_time_s}, {"cpu_time_s", s.cpu_time_s},
          {"nodes", s.nodes},                     {"start_tree_nodes", s.start_tree_nodes},
          {"goal_tree_nodes", s.goal_tree_nodes}, {"charts", s.charts},
          {"iterations", s.iterations},           {"seed", s.seed},
          {"best_gap", s.best_gap},               {"nearest_time_s", s.nearest_time_s},
          {"heap_bytes", s.heap_bytes},           {"growth", growth}};
}

PlanResult plan(const Problem& full_problem, const Progress& progress) {
  const Problem problem = planning_problem(full_problem);
  PlanResult result;
  if (problem.avoidance.enabled) {
    // b det(Phi_r) = 1 has two sheets, one per sign of det: no motion on X
    // joins states on different sheets.
    DynamicsData data(problem.model);
    const double start_det = singularity_function(problem.model, problem.start_q, data);
    const double goal_det = singularity_function(problem.model, problem.goal_q, data);
    if ((start_det > 0) != (goal_det > 0)) {
      result.status = PlanStatus::no_solution_exists;
      result.message = fmt::format(
          "start and goal have opposite signs of det(Phi_r) ({:+.4f} and {:+.4f}): no "
          "singularity-free trajectory joins them",
          start_det, goal_det);
      result.trajectory = make_trajectory(problem.model);
      result.trajectory.success = false;
      result.trajectory.extra["message"] = result.message;
      result.trajectory.extra["junction"] = nullptr;
      result.stats.seed = problem.planner.seed;
    }
  }
  if (result.status != PlanStatus::no_solution_exists) result = AtlasRrt(problem).solve(progress);
  if (result.status == PlanStatus::solved && problem.planner.close_gap &&
      result.trajectory.extra["junction"].is_object()) {
    const GapClosingResult closing = close_gap(problem, result.trajectory);
    result.trajectory.extra["gap_closing"] = to_json(closing);
    result.stats.planning_time_s += closing.time_s;  // the plan is not done before
    result.stats.cpu_time_s += closing.time_s;
  }
  result.trajectory.extra["singularity_avoidance"] = problem.avoidance.enabled;
  result.trajectory.extra["stats"] = stats_to_json(result.stats);
  return result;
}

}  // namespace kinoatlas
