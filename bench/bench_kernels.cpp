// Google Benchmark programs for the kernels on the five-bar at its reference
// goal state (a fast, generic state).
#include "build_info.hpp"

#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/model/model_io.hpp>
#include <kinoatlas/planning/motion_tree.hpp>
#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>
#include <kinoatlas/planning/planner.hpp>
#include <kinoatlas/planning/steering.hpp>
#include <kinoatlas/planning/problem_io.hpp>
#include <kinoatlas/io/trajectory_file.hpp>
#include <kinoatlas/trajectory/simulate.hpp>
#include <kinoatlas/model/constraint_projection.hpp>

#include <benchmark/benchmark.h>
#include <nanoflann.hpp>
#include <nlohmann/json.hpp>

#include <random>

namespace {

using namespace kinoatlas;

struct FiveBar {
  Model model = load_model(KINOATLAS_SOURCE_DIR "/models/five_bar.yaml");
  VecX q =
      (VecX(5) << -2.2003289671234887, 0.9766878207847952, 2.3840215553861461, 1.0078742071966940, -2.1682546162441461)
          .finished();
  VecX v = (VecX(5) << -1.430612088309548, -8.236934400988266, 4.818671465738205, -0.984895566039733, 5.833770589599342)
               .finished();
  VecX u = (VecX(2) << 3.0, -4.0).finished();
};

const FiveBar& five_bar() {
  static const FiveBar instance;
  return instance;
}

void BM_ForwardDynamics(benchmark::State& state) {
  const FiveBar& f = five_bar();
  DynamicsData data(f.model);
  for (auto _ : state) benchmark::DoNotOptimize(forward_dynamics(f.model, f.q, f.v, f.u, data).data());
}
BENCHMARK(BM_ForwardDynamics);

// The two-loop 3-RRR at its move's start (problems/three_rrr_move.yaml),
// moving: KKT 15 x 15, Phi_r 6 x 6.
void BM_ForwardDynamicsThreeRrr(benchmark::State& state) {
  static const Problem p = load_problem(KINOATLAS_SOURCE_DIR "/problems/three_rrr_move.yaml");
  DynamicsData data(p.model);
  VecX v = VecX::Zero(9), u = (VecX(3) << 1.0, -2.0, 3.0).finished();
  v.segment<3>(0) << 1.0, -2.0, 0.5;  // any rates: project them onto Phi_q v = 0
  ClosureData closure(p.model);
  project_velocity(p.model, p.start_q, v, closure);
  for (auto _ : state) benchmark::DoNotOptimize(forward_dynamics(p.model, p.start_q, v, u, data).data());
}
BENCHMARK(BM_ForwardDynamicsThreeRrr);

// The spatial Delta (models/delta.yaml) at the reference task's start,
// moving with the belt (docs/REFERENCE_TASKS.md, "The Delta pick-and-place"; the state from
// tests' own inverse kinematics): 15 coordinates, KKT 27 x 27, 9 bodies
// walked in SE(3).
void BM_ForwardDynamicsDelta(benchmark::State& state) {
  static const Model model = load_model(KINOATLAS_SOURCE_DIR "/models/delta.yaml");
  const VecX q = (VecX(15) << 0.7357582625527479, -0.094486162220787429, -0.30469265401539741, 0.30469265401539741,
                  -0.64127210033196047, 1.0171624825371453, -0.19742214298923055, 0.150568272776686, -0.150568272776686,
                  -0.8197403395479147, 0.40265893676495357, 0.014082842004297658, 0.15056827277668602,
                  -0.15056827277668602, -0.41674177876925123)
                     .finished();
  const VecX v =
      (VecX(15) << -0.60089559744680443, 0.21059633174003164, 0.0, 0.0, 0.3902992657067727, 0.23873121153261675,
       -0.089856719304171037, -0.43796787185523817, 0.43796787185523817, -0.14887449222844573, 0.33381508728336229,
       -0.10021855419428681, 0.43796787185523817, -0.43796787185523817, -0.23359653308907544)
          .finished();
  const VecX u = (VecX(3) << 1.0, -2.0, 3.0).finished();
  DynamicsData data(model);
  for (auto _ : state) benchmark::DoNotOptimize(forward_dynamics(model, q, v, u, data).data());
}
BENCHMARK(BM_ForwardDynamicsDelta);

void BM_InverseDynamics(benchmark::State& state) {
  const FiveBar& f = five_bar();
  DynamicsData data(f.model);
  const VecX ddq = forward_dynamics(f.model, f.q, f.v, f.u, data);
  for (auto _ : state) benchmark::DoNotOptimize(inverse_dynamics(f.model, f.q, f.v, ddq, data).data());
}
BENCHMARK(BM_InverseDynamics);

void BM_ClosureWithHessian(benchmark::State& state) {
  const FiveBar& f = five_bar();
  ClosureData data(f.model);
  for (auto _ : state) {
    compute_closure(f.model, f.q, &f.v, ClosureOrder::hessian, data);
    benchmark::DoNotOptimize(data.phi_qq.data());
  }
}
BENCHMARK(BM_ClosureWithHessian);

void BM_SingularityGradient(benchmark::State& state) {
  const FiveBar& f = five_bar();
  DynamicsData data(f.model);
  for (auto _ : state) benchmark::DoNotOptimize(singularity_gradient(f.model, f.q, data));
}
BENCHMARK(BM_SingularityGradient);

// Every step from the same state: a state stepped on for minutes under a
// constant action winds its angles up to thousands of radians, where the
// loop closure's round-off exceeds the projection's tolerance.
void BM_ProjectedRk4Step(benchmark::State& state) {
  const FiveBar& f = five_bar();
  ProjectedRk4 rk4(f.model);
  VecX q = f.q, v = f.v;
  for (auto _ : state) {
    q = f.q;
    v = f.v;
    rk4.step(f.model, q, v, f.u, 1e-3);
    benchmark::DoNotOptimize(q.data());
  }
}
BENCHMARK(BM_ProjectedRk4Step);

// The manifold with singularity avoidance at the goal state (b derived).
struct FiveBarManifold {
  const FiveBar& f = five_bar();
  StateManifold manifold{f.model, {true, 0.054}};
  VecX x;
  FiveBarManifold() {
    DynamicsData data(f.model);
    x = manifold.compose(f.q, f.v, manifold.b_of(f.q, data));
    ChartWorkspace work(manifold);
    // Move the rounded reference state exactly onto X.
    MatX basis;
    tangent_basis(manifold, x, work, basis);
    Chart exact(manifold, x, basis, 1.0);
    VecX on;
    exact.psi(manifold, VecX::Zero(manifold.dim()), on, work);
    x = on;
  }
};

void BM_VectorField(benchmark::State& state) {
  FiveBarManifold m;
  ManifoldData data(m.manifold);
  for (auto _ : state) {
    m.manifold.vector_field(m.x, m.f.u, data);
    benchmark::DoNotOptimize(data.dx.data());
  }
}
BENCHMARK(BM_VectorField);

// One steered action: three forward dynamics, the least squares in the box.
// The target is the start state, 0.1 s away at these rates: the forces
// saturate (the usual case in planning).
void BM_LinearisedSteering(benchmark::State& state) {
  FiveBarManifold m;
  const StateMetric metric(m.manifold);
  LinearisedSteering steering(m.f.model, metric);
  const VecX target = m.manifold.compose(
      (VecX(5) << 1.4883902277104415, 0.4671745577216398, 2.3653051746204135, 0.3390449936962651, 1.6232703534308268)
          .finished(),
      VecX::Zero(5), 0.0);
  VecX u;
  for (auto _ : state) {
    steering.action(m.x, target, -0.1, u);
    benchmark::DoNotOptimize(u.data());
  }
}
BENCHMARK(BM_LinearisedSteering);

void BM_ChartConstruction(benchmark::State& state) {
  FiveBarManifold m;
  ChartWorkspace work(m.manifold);
  MatX basis;
  for (auto _ : state) {
    tangent_basis(m.manifold, m.x, work, basis);
    Chart chart(m.manifold, m.x, basis, 1.0);
    benchmark::DoNotOptimize(chart.basis().data());
  }
}
BENCHMARK(BM_ChartConstruction);

void BM_Psi(benchmark::State& state) {
  FiveBarManifold m;
  ChartWorkspace work(m.manifold);
  MatX basis;
  tangent_basis(m.manifold, m.x, work, basis);
  const Chart chart(m.manifold, m.x, basis, 1.0);
  const VecX y = VecX::Constant(m.manifold.dim(), 0.3);  // |y| = 0.6, inside the default radius
  VecX x;
  for (auto _ : state) {
    benchmark::DoNotOptimize(chart.psi(m.manifold, y, x, work));
  }
  state.counters["newton_iterations"] = work.last_iterations;
}
BENCHMARK(BM_Psi);

// One collision query of the five-bar (four capsules and the weight's ball)
// against three obstacles, and the approach-speed bound each step also needs.
struct FiveBarCell {
  const FiveBar& f = five_bar();
  std::vector<Obstacle> obstacles{{"crate", box(Vec3(-1.2, -1.0, 0), Vec3(0.2, 0.2, 1.0), 0.0)},
                                  {"post", cylinder(Vec3(2.0, -1.5, 0), Vec3::UnitZ(), 0.05, 1.0)},
                                  {"ball", sphere(Vec3(-0.5, 2.2, 0), 0.1)}};
  CollisionChecker checker{f.model, obstacles, {}};
};

void BM_CollisionDistance(benchmark::State& state) {
  FiveBarCell cell;
  for (auto _ : state) benchmark::DoNotOptimize(cell.checker.distance(cell.f.q).distance);
}
BENCHMARK(BM_CollisionDistance);

void BM_ApproachSpeed(benchmark::State& state) {
  FiveBarCell cell;
  for (auto _ : state) benchmark::DoNotOptimize(cell.checker.approach_speed(cell.f.q, cell.f.v));
}
BENCHMARK(BM_ApproachSpeed);

// One 0.1 s action with the default step (0.01 s), as the planner does it;
// the second argument 0 turns the local error control off (its peer).
void BM_Integrate100ms(benchmark::State& state) {
  FiveBarManifold m;
  const auto method = static_cast<IntegrationMethod>(state.range(0));
  Atlas atlas(m.manifold, {});
  IntegratorSettings settings{method, 0.01};
  if (state.range(1) == 0) settings.local_error = 0.0;
  LocalIntegrator integrator(atlas, settings);
  ManifoldState start{m.x, -1};
  integrator.step(start, VecX::Zero(2), 0.0);  // creates the first chart
  double elapsed = 0.0;
  for (auto _ : state) {
    ManifoldState s = start;
    benchmark::DoNotOptimize(integrator.integrate(s, m.f.u, 0.1, elapsed));
  }
  state.SetLabel(std::string(to_string(method)) + (state.range(1) ? "" : ", no error control"));
  state.counters["charts"] = atlas.size();
}
BENCHMARK(BM_Integrate100ms)
    ->Args({static_cast<int>(IntegrationMethod::rk4), 1})
    ->Args({static_cast<int>(IntegrationMethod::rk4), 0})
    ->Args({static_cast<int>(IntegrationMethod::trapezoid), 1})
    ->Args({static_cast<int>(IntegrationMethod::ambient_rk4), 1});

// One integration step of h = range(0) x 0.1 ms from the goal state, as the
// planner takes them (chart-coordinate RK4 with its error control; its
// argument 1 = 0 turns the control off), against the same step of projected
// RK4 in ambient coordinates (the ompl-*-ambient baseline's,
// BM_ProjectedRk4StepOf). The step is not shortened (max_rotation 0), so
// both advance the same time; counters: psi's Newton iterations and
// Jacobian factorisations per step.
void BM_ChartRk4Step(benchmark::State& state) {
  FiveBarManifold m;
  Atlas atlas(m.manifold, {});
  IntegratorSettings settings{IntegrationMethod::rk4, 1.0};
  settings.max_rotation = 0.0;
  if (state.range(1) == 0) settings.local_error = 0.0;
  LocalIntegrator integrator(atlas, settings);
  ManifoldState start{m.x, -1};
  integrator.step(start, VecX::Zero(2), 0.0);  // creates the first chart
  const double h = 1e-4 * static_cast<double>(state.range(0));
  ManifoldState s = start;
  const ChartWorkspace& work = integrator.workspace();
  const long calls = work.psi_calls, iterations = work.newton_iterations, factorisations = work.factorisations;
  for (auto _ : state) {
    s.x = start.x;
    s.chart = start.chart;
    benchmark::DoNotOptimize(integrator.step(s, m.f.u, h));
  }
  const double steps = static_cast<double>(state.iterations());
  state.counters["psi_calls"] = static_cast<double>(work.psi_calls - calls) / steps;
  state.counters["newton_iterations"] = static_cast<double>(work.newton_iterations - iterations) / steps;
  state.counters["factorisations"] = static_cast<double>(work.factorisations - factorisations) / steps;
  state.SetLabel(state.range(1) ? "error control" : "no error control");
}
BENCHMARK(BM_ChartRk4Step)->Args({25, 1})->Args({25, 0})->Args({100, 1})->Args({100, 0});

void BM_ProjectedRk4StepOf(benchmark::State& state) {
  const FiveBar& f = five_bar();
  ProjectedRk4 rk4(f.model);
  const double h = 1e-4 * static_cast<double>(state.range(0));
  VecX q = f.q, v = f.v;
  for (auto _ : state) {
    q = f.q;
    v = f.v;
    rk4.step(f.model, q, v, f.u, h);
    benchmark::DoNotOptimize(q.data());
  }
}
BENCHMARK(BM_ProjectedRk4StepOf)->Arg(25)->Arg(100);

// Nearest-neighbour queries in a tree of N nodes, as the planner makes two
// per iteration. The states fill a 4-dimensional set as the throw's do (X
// has dimension 4): angles and rates are fixed linear maps of (s, t) and
// (r, w), drawn uniformly; queries come from the same distribution.
struct TreeStates {
  explicit TreeStates(int n) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const MatX angle_map = MatX::Random(5, 2), rate_map = 10.0 * MatX::Random(5, 2);
    auto random_state = [&] {
      VecX x(11);
      x << 3.0 * angle_map * Eigen::Vector2d(unit(rng), unit(rng)), rate_map * Eigen::Vector2d(unit(rng), unit(rng)),
          1.0;
      return x;
    };
    for (int i = 0; i < n; ++i) states.push_back(random_state());
    for (int i = 0; i < 1024; ++i) queries.push_back(random_state());
  }
  std::vector<VecX> states, queries;
};

void BM_TreeNearest(benchmark::State& state) {
  FiveBarManifold m;
  const StateMetric metric(m.manifold);
  const TreeStates sample(static_cast<int>(state.range(0)));
  MotionTree tree(metric, +1, 11, 2);
  const VecX no_action = VecX::Zero(2);
  for (const VecX& x : sample.states) tree.add(x, 0, tree.size() - 1, no_action, 0.1);
  std::size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(tree.nearest(sample.queries[k++ % sample.queries.size()]));
}
BENCHMARK(BM_TreeNearest)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMicrosecond);

// The peer of the trees' index (NearestIndex): nanoflann's dynamic k-d tree
// over the same embedded states, asked for the same 8 candidates with the
// same approximation (exact below 10,000 points, as MotionTree asks), with
// the metric's re-ranking left out.
struct EmbeddedPoints {
  std::vector<double> coords;
  int dim = 0;
  std::size_t kdtree_get_point_count() const { return coords.size() / dim; }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return coords[i * dim + d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

void BM_TreeNearestDynamicKdTree(benchmark::State& state) {
  FiveBarManifold m;
  const StateMetric metric(m.manifold);
  const TreeStates sample(static_cast<int>(state.range(0)));
  EmbeddedPoints points;
  points.dim = metric.embedding_dim();
  using Dynamic = nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<double, EmbeddedPoints>,
                                                             EmbeddedPoints, -1, int>;
  Dynamic index(points.dim, points, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  VecX e;
  for (const VecX& x : sample.states) {
    metric.embed(x, e);
    points.coords.insert(points.coords.end(), e.data(), e.data() + e.size());
    index.addPoints(points.kdtree_get_point_count() - 1, points.kdtree_get_point_count() - 1);
  }
  const float eps = state.range(0) < 10000 ? 0.0f : 1.0f;
  int found[8];
  double distances[8];
  std::size_t k = 0;
  for (auto _ : state) {
    metric.embed(sample.queries[k++ % sample.queries.size()], e);
    nanoflann::KNNResultSet<double, int> result(8);
    result.init(found, distances);
    index.findNeighbors(result, e.data(), nanoflann::SearchParams(0, eps));
    benchmark::DoNotOptimize(found[0]);
  }
}
BENCHMARK(BM_TreeNearestDynamicKdTree)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMicrosecond);

// Whole plans of the throw, seeds 1-20 in turn, with planner.threads =
// range(0); the one-thread plans also by two benchmark threads at once,
// each planning on its own. Their plans per second against one thread's
// are what the machine's second core adds to the planner's work: the
// ceiling of a plan on two threads, measured in the same run. On 2-core
// virtual machines it ranged from 1.4x to 1.99x within an hour, as one
// core ran at times a third slower than the other.
// Reading a trajectory file of N samples (a simulated pendulum's, at one
// sample per step): linear in N (the complexity fit says so).
void BM_ReadTrajectory(benchmark::State& state) {
  const Model model = load_model(KINOATLAS_SOURCE_DIR "/models/pendulum.yaml");
  SimulationRequest request;
  request.q0 = VecX::Constant(1, 1.0);
  request.v0 = VecX::Zero(1);
  request.u = VecX::Zero(1);
  request.step = 1e-3;
  request.duration = 1e-3 * static_cast<double>(state.range(0));
  const std::string text = simulation_json(simulate(model, request));
  for (auto _ : state) benchmark::DoNotOptimize(parse_trajectory_file(text, "t.json"));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_ReadTrajectory)->RangeMultiplier(4)->Range(1 << 12, 1 << 18)->Complexity()->Unit(benchmark::kMillisecond);

// The peer: nlohmann's parser with a callback (the way to see every key
// before the reader's own DOM builder), whose end of each object scans the
// enclosing array: quadratic.
void BM_ParseWithNlohmannsCallback(benchmark::State& state) {
  nlohmann::json doc = {{"samples", nlohmann::json::array()}};
  for (int i = 0; i < state.range(0); ++i) doc["samples"].push_back({{"t", 1e-3 * i}, {"q", {1.0}}, {"v", {0.0}}});
  const std::string text = doc.dump();
  const nlohmann::json::parser_callback_t keep = [](int, nlohmann::json::parse_event_t, nlohmann::json&) {
    return true;
  };
  for (auto _ : state) benchmark::DoNotOptimize(nlohmann::json::parse(text, keep));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_ParseWithNlohmannsCallback)
    ->RangeMultiplier(4)
    ->Range(1 << 12, 1 << 16)
    ->Complexity()
    ->Unit(benchmark::kMillisecond);

void BM_PlanThrow(benchmark::State& state) {
  Problem problem = load_problem(KINOATLAS_SOURCE_DIR "/problems/five_bar_throw.yaml");
  problem.planner.threads = static_cast<int>(state.range(0));
  int k = 0;
  for (auto _ : state) {
    problem.planner.seed = 1 + k++ % 20;
    benchmark::DoNotOptimize(plan(problem).stats.nodes);
  }
  state.counters["plans_per_s"] = benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlanThrow)->Arg(1)->Iterations(40)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlanThrow)->Arg(1)->Iterations(40)->Threads(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlanThrow)->Arg(2)->Iterations(40)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

// BENCHMARK_MAIN, with the build in the record's context (docs/RESULTS.md
// names the build of every table).
int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("kinoatlas_build", kinoatlas::build_description());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
