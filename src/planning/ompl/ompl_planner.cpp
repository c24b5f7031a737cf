// OMPL's control planners on a kinoatlas problem (ompl_planner.hpp).
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/termination.hpp>
#include <kinoatlas/manifold/atlas.hpp>
#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/manifold/metric.hpp>

#include "ambient_propagation.hpp"
#include "ompl_planner.hpp"

#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/control/SimpleSetup.h>
#include <ompl/control/planners/kpiece/KPIECE1.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>

namespace kinoatlas::detail {

namespace ob = ompl::base;
namespace oc = ompl::control;

namespace {

// The ambient coordinates of X with the planner metric as OMPL's distance.
class ManifoldStateSpace : public ob::RealVectorStateSpace {
 public:
  ManifoldStateSpace(const StateManifold& manifold, const StateMetric& metric)
      : ob::RealVectorStateSpace(manifold.ambient_dim()), metric_(metric), dim_(manifold.ambient_dim()) {
    setName("kinoatlas");
  }
  double distance(const ob::State* a, const ob::State* b) const override {
    return metric_.distance(as_vector(a), as_vector(b));
  }
  Eigen::Map<const VecX> as_vector(const ob::State* s) const { return {s->as<StateType>()->values, dim_}; }
  Eigen::Map<VecX> as_vector(ob::State* s) const { return {s->as<StateType>()->values, dim_}; }

 private:
  const StateMetric& metric_;
  int dim_;
};

// KPIECE's projection: the actuated coordinates and their rates.
class ActuatedProjection : public ob::ProjectionEvaluator {
 public:
  ActuatedProjection(const ob::StateSpacePtr& space, const Model& model)
      : ob::ProjectionEvaluator(space), model_(model) {
    std::vector<double> cells;
    for (int a = 0; a < model.na(); ++a) cells.push_back(0.25);  // rad (or m)
    for (int a = 0; a < model.na(); ++a) cells.push_back(2.0 * model.joints[model.actuated[a]].velocity_limit / 25.0);
    setCellSizes(cells);
  }
  unsigned int getDimension() const override { return 2 * model_.na(); }
  void project(const ob::State* state, Eigen::Ref<Eigen::VectorXd> projection) const override {
    const double* x = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (int a = 0; a < model_.na(); ++a) {
      projection[a] = x[model_.actuated[a]];
      projection[model_.na() + a] = x[model_.nq() + model_.actuated[a]];
    }
  }

 private:
  const Model& model_;
};

// Our integrator as OMPL's propagator: from the chart that covers the
// state, for the given duration. A refused step leaves a state the
// validity checker rejects.
class ManifoldPropagator : public oc::StatePropagator {
 public:
  ManifoldPropagator(const oc::SpaceInformationPtr& si, const ManifoldStateSpace& space, Atlas& atlas,
                     const IntegratorSettings& settings, CollisionChecker& collisions)
      : oc::StatePropagator(si),
        space_(space),
        atlas_(atlas),
        integrator_(atlas, settings, &collisions),
        na_(atlas.manifold().model().na()) {}

  void propagate(const ob::State* from, const oc::Control* control, double duration, ob::State* result) const override {
    const double* c = control->as<oc::RealVectorControlSpace::ControlType>()->values;
    const VecX u = Eigen::Map<const VecX>(c, na_);
    ManifoldState state{VecX(space_.as_vector(from)), -1};
    double elapsed = 0.0;
    StepStatus status = StepStatus::ok;
    try {
      state.chart = atlas_.chart_at(state.x, work_);
      status = integrator_.integrate(state, u, duration, elapsed);
    } catch (const NumericalError&) {
      status = StepStatus::dynamics_failed;
    }
    auto out = space_.as_vector(result);
    out = state.x;
    if (status != StepStatus::ok) out[0] = std::numeric_limits<double>::quiet_NaN();
  }

 private:
  const ManifoldStateSpace& space_;
  Atlas& atlas_;
  mutable LocalIntegrator integrator_;
  mutable ChartWorkspace work_{atlas_.manifold()};
  int na_;
};

// The propagator of the -ambient kinds: fixed-step projected RK4 on (q, v),
// no atlas (ambient_propagation.hpp).
class AmbientPropagator : public oc::StatePropagator {
 public:
  AmbientPropagator(const oc::SpaceInformationPtr& si, const ManifoldStateSpace& space, AmbientPropagation& propagation,
                    int na)
      : oc::StatePropagator(si), space_(space), propagation_(propagation), u_(na) {}

  void propagate(const ob::State* from, const oc::Control* control, double duration, ob::State* result) const override {
    u_ = Eigen::Map<const VecX>(control->as<oc::RealVectorControlSpace::ControlType>()->values, u_.size());
    x_ = space_.as_vector(from);
    const bool ok = propagation_.propagate(x_, u_, duration);
    auto out = space_.as_vector(result);
    out = x_;
    if (!ok) out[0] = std::numeric_limits<double>::quiet_NaN();
  }

 private:
  const ManifoldStateSpace& space_;
  AmbientPropagation& propagation_;
  mutable VecX u_, x_;
};

// The metric ball around the goal. It remembers when a state satisfied it:
// SST reports its plan only once stopped, so this ends its search.
class MetricGoal : public ob::GoalRegion {
 public:
  MetricGoal(const ob::SpaceInformationPtr& si, const ManifoldStateSpace& space, const StateMetric& metric,
             const VecX& goal, double tolerance)
      : ob::GoalRegion(si), space_(space), metric_(metric), goal_(goal) {
    setThreshold(tolerance);
  }
  double distanceGoal(const ob::State* s) const override { return metric_.distance(space_.as_vector(s), goal_); }
  bool isSatisfied(const ob::State* s, double* distance) const override {
    double d = 0.0;
    const bool satisfied = ob::GoalRegion::isSatisfied(s, &d);
    if (distance) *distance = d;
    reached_ = reached_ || satisfied;
    closest_ = std::min(closest_, d);
    return satisfied;
  }
  bool reached() const { return reached_; }
  double closest() const { return closest_; }  ///< of the states tested so far

 private:
  const ManifoldStateSpace& space_;
  const StateMetric& metric_;
  VecX goal_;
  mutable bool reached_ = false;
  mutable double closest_ = std::numeric_limits<double>::infinity();
};

// Where OMPL samples states (its "random targets"): a turn either way of
// the start's angles, the rates and b within their limits.
ob::RealVectorBounds sampling_bounds(const StateManifold& manifold, const VecX& start, double margin) {
  const Model& model = manifold.model();
  ob::RealVectorBounds bounds(manifold.ambient_dim());
  for (int i = 0; i < model.nq(); ++i) {
    bounds.setLow(i, start[i] - std::numbers::pi);
    bounds.setHigh(i, start[i] + std::numbers::pi);
    bounds.setLow(model.nq() + i, -model.joints[i].velocity_limit);
    bounds.setHigh(model.nq() + i, model.joints[i].velocity_limit);
  }
  if (manifold.has_b()) {
    bounds.setLow(manifold.ambient_dim() - 1, -1.0 / margin);
    bounds.setHigh(manifold.ambient_dim() - 1, 1.0 / margin);
  }
  return bounds;
}

std::shared_ptr<oc::RealVectorControlSpace> control_space(const ob::StateSpacePtr& space, const Model& model) {
  auto controls = std::make_shared<oc::RealVectorControlSpace>(space, model.na());
  ob::RealVectorBounds bounds(model.na());
  const VecX limits = effort_limits(model);
  for (int a = 0; a < model.na(); ++a) {
    bounds.setLow(a, -limits[a]);
    bounds.setHigh(a, limits[a]);
  }
  controls->setBounds(bounds);
  return controls;
}

ob::PlannerPtr make_planner(PlannerKind kind, const oc::SpaceInformationPtr& si) {
  switch (kind) {
    case PlannerKind::ompl_kpiece:
      return std::make_shared<oc::KPIECE1>(si);
    case PlannerKind::ompl_sst: {
      // SST's default radii come from the bounding box's extent, far larger
      // than distances in the planner metric; these are in metric units.
      auto sst = std::make_shared<oc::SST>(si);
      sst->setSelectionRadius(0.1);
      sst->setPruningRadius(0.01);
      return sst;
    }
    case PlannerKind::ompl_kpiece_ambient:
      return make_planner(PlannerKind::ompl_kpiece, si);
    case PlannerKind::ompl_sst_ambient:
      return make_planner(PlannerKind::ompl_sst, si);
    default:
      return std::make_shared<oc::RRT>(si);
  }
}

// One OMPL set-up of a problem: our state space, propagator, validity and goal.
struct OmplProblem {
  OmplProblem(const Problem& problem, PlannerKind kind)
      : manifold(problem.model, problem.avoidance),
        metric(manifold),
        atlas(manifold, problem.atlas),
        dynamics(problem.model),
        collisions(problem.model, problem.obstacles, problem.collisions),
        start(manifold.state_of(problem.start_q, problem.start_v, dynamics)),
        goal_state(manifold.state_of(problem.goal_q, problem.goal_v, dynamics)),
        space(std::make_shared<ManifoldStateSpace>(manifold, metric)),
        ambient(manifold, &collisions, manifold.b(start) < 0.0 ? -1.0 : 1.0) {
    const Model& model = problem.model;
    space->setBounds(sampling_bounds(manifold, start, problem.avoidance.margin));
    space->registerDefaultProjection(std::make_shared<ActuatedProjection>(space, model));
    setup = std::make_unique<oc::SimpleSetup>(control_space(space, model));
    const oc::SpaceInformationPtr si = setup->getSpaceInformation();
    // Actions held for 1 to 5 propagation steps of a fifth of the action
    // time. The ambient kinds' propagation step is one RK4 step, so that OMPL
    // checks validity and the goal after each, as a hand-written set-up
    // would, and actions last up to 5 action times (0.5 s on the throw: of
    // the holds tried, 0.1 s to 0.5 s, the fastest).
    if (ambient_propagation(kind)) {
      si->setPropagationStepSize(kAmbientStep);
      si->setMinMaxControlDuration(
          1, std::max(1U, static_cast<unsigned>(std::lround(5.0 * problem.planner.action_time / kAmbientStep))));
      setup->setStatePropagator(std::make_shared<AmbientPropagator>(si, *space, ambient, model.na()));
    } else {
      si->setPropagationStepSize(problem.planner.action_time / 5.0);
      si->setMinMaxControlDuration(1, 5);
      setup->setStatePropagator(
          std::make_shared<ManifoldPropagator>(si, *space, atlas, problem.planner.integration, collisions));
    }
    // Limits, margin, side of the singularity and clearance (checked again:
    // OMPL also asks about states it did not propagate, e.g. the start).
    setup->setStateValidityChecker([this](const ob::State* s) { return ambient.valid(space->as_vector(s)); });
    ob::ScopedState<> start_state(space);
    space->as_vector(start_state.get()) = start;
    setup->setStartState(start_state);
    goal = std::make_shared<MetricGoal>(si, *space, metric, goal_state, problem.goal_tolerance);
    setup->setGoal(goal);
    setup->setPlanner(make_planner(kind, si));
    setup->setup();
  }

  StateManifold manifold;
  StateMetric metric;
  Atlas atlas;
  DynamicsData dynamics;
  CollisionChecker collisions;  // one thread: OMPL's control planners run in the caller's
  VecX start, goal_state;
  std::shared_ptr<ManifoldStateSpace> space;
  AmbientPropagation ambient;  // the -ambient kinds' propagator; its validity test for all kinds
  std::unique_ptr<oc::SimpleSetup> setup;
  std::shared_ptr<MetricGoal> goal;
};

// The solution path as samples: every control of the path re-simulated
// from its state, recording each integrator step, as OMPL propagated it:
// one propagation step at a time, each from the chart covering its start.
// A control simulated in one piece takes other steps and ended up to 1e-2
// rad/s away from the next path state at the throw's speeds; this way the
// joins differ only where the atlas, grown since, offers another chart
// (about 1e-10), and restarting at each path state keeps that from
// accumulating. The ambient kinds repeat their fixed steps exactly.
Trajectory resimulate_path(OmplProblem& o, const Problem& problem, bool ambient) {
  const Model& model = problem.model;
  Trajectory trajectory = make_trajectory(model);
  const oc::PathControl& path = o.setup->getSolutionPath();
  LocalIntegrator integrator(o.atlas, problem.planner.integration, &o.collisions);
  ChartWorkspace work(o.manifold);
  const double step = o.setup->getSpaceInformation()->getPropagationStepSize();
  double t = 0.0;
  for (std::size_t i = 0; i < path.getControlCount(); ++i) {
    const double* c = path.getControl(i)->as<oc::RealVectorControlSpace::ControlType>()->values;
    const VecX u = Eigen::Map<const VecX>(c, model.na());
    ManifoldState state{VecX(o.space->as_vector(path.getState(i))), -1};
    if (i == 0) trajectory.samples.push_back(make_sample(o.manifold, t, state.x, u));
    trajectory.samples.back().u = u;
    const long pieces = std::lround(path.getControlDuration(i) / step);
    for (long k = 0; k < pieces; ++k) {
      const double t0 = t;
      const auto record = [&](double time, const VecX& x) {
        trajectory.samples.push_back(make_sample(o.manifold, t0 + time, x, u));
      };
      double elapsed = 0.0;
      if (ambient) {
        o.ambient.propagate(state.x, u, step, record);
      } else {
        state.chart = o.atlas.chart_at(state.x, work);
        integrator.integrate(state, u, step, elapsed, [&](double time, const ManifoldState& s) { record(time, s.x); });
      }
      t = t0 + step;
    }
  }
  trajectory.samples.back().u.setZero();
  return trajectory;
}

int node_count(const OmplProblem& o) {
  ob::PlannerData data(o.setup->getSpaceInformation());
  o.setup->getPlannerData(data);
  return static_cast<int>(data.numVertices());
}

// The caller's progress callback, at its interval, with the statistics
// `fill` gives: false from the callback cancels the plan.
class ProgressReports {
 public:
  ProgressReports(const PlanControl& control, std::uint64_t seed)
      : control_(control), next_(control.progress_interval) {
    stats_.seed = stats_.search_seed = seed;
  }
  bool cancelled() const { return cancelled_; }
  template <class Fill>
  bool stopped(const Fill& fill) {
    if (cancelled_ || !control_.progress) return cancelled_;
    const double elapsed = seconds();
    if (elapsed < next_) return false;
    stats_.planning_time_s = stats_.cpu_time_s = elapsed;
    fill(stats_);
    cancelled_ = !control_.progress(stats_);
    // Counting a planner's nodes walks its whole graph: at most a tenth of
    // the time goes to the reports, however large the graph.
    const double now = seconds();
    next_ = now + std::max(control_.progress_interval, 9.0 * (now - elapsed));
    return cancelled_;
  }

 private:
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  const PlanControl& control_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double next_;
  PlannerStats stats_;
  bool cancelled_ = false;
};

}  // namespace

PlanResult plan_with_ompl(const Problem& full_problem, PlannerKind kind, const PlanControl& control) {
  const auto wall_start = std::chrono::steady_clock::now();
  validate_problem(full_problem);
  const Problem problem = planning_problem(full_problem);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  // OMPL seeds every generator from one process-wide seed, which can be set
  // once, before the first generator exists (later calls only warn).
  static std::once_flag seeded;
  std::call_once(seeded, [&] { ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(problem.planner.seed + 1)); });
  OmplProblem o(problem, kind);

  // Stop at the first plan within the tolerance (planning time means time to
  // a plan, as for atlas-rrt), at the time limit, or when asked to: by the
  // stop token or by the progress callback, called at its interval as
  // atlas-rrt's monitor calls it (OMPL's planners evaluate the condition
  // every iteration; Python's Ctrl-C arrives through the callback).
  const Termination termination(problem.planner.time_limit, control.stop);
  ProgressReports reports(control, problem.planner.seed);
  const auto fill = [&](PlannerStats& s) {
    s.nodes = s.start_tree_nodes = node_count(o);  // O(nodes), at the callback's interval
    s.charts = o.atlas.size();
    s.best_gap = o.goal->closest();
  };
  const ob::PlannerStatus status = o.setup->solve(ob::plannerOrTerminationCondition(
      ob::exactSolnPlannerTerminationCondition(o.setup->getProblemDefinition()),
      ob::PlannerTerminationCondition([&] { return termination() || o.goal->reached() || reports.stopped(fill); })));
  const bool solved = status == ob::PlannerStatus::EXACT_SOLUTION;

  PlanResult result;
  if (solved) {
    result.status = PlanStatus::solved;
    result.planner = kind;
    result.singularity_avoidance = problem.avoidance.enabled;
    result.stats.seed = result.stats.search_seed = problem.planner.seed;
    result.trajectory = resimulate_path(o, problem, ambient_propagation(kind));
    const Sample& last = result.trajectory.samples.back();
    result.goal_error = o.metric.distance(last.q, last.v, problem.goal_q, problem.goal_v);
  } else {
    const bool cancelled = termination.cancelled() || reports.cancelled();
    result = unsolved_result(
        problem.model, cancelled ? PlanStatus::cancelled : PlanStatus::limit_reached,
        cancelled ? kCancelledMessage
                  : fmt::format("no plan within the limits ({} could not reach the goal tolerance)", to_string(kind)),
        kind, problem.avoidance.enabled, problem.planner.seed);
  }
  result.stats.nodes = result.stats.start_tree_nodes = node_count(o);
  result.stats.charts = o.atlas.size();
  result.stats.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.stats.cpu_time_s = result.stats.planning_time_s;
  return result;
}

}  // namespace kinoatlas::detail
