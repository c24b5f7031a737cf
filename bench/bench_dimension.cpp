// How the kernels' cost grows with the dimension of the state manifold
// (docs/RESULTS.md, "How the cost grows with the dimension"): the same
// kernels on the five-bar throw (X of dimension 4), the 3-RRR move (6), the
// Delta pick-and-place (6) and the Gough-Stewart tilt (12), each at its
// shipped goal state under half its effort limits. The argument names the
// task (kTasks); its counters give X's dimension and the loop equations.
#include <kinoatlas/manifold/chart.hpp>
#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>
#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/planning/problem_io.hpp>

#include <benchmark/benchmark.h>

#include <array>
#include <memory>
#include <string>

namespace {

using namespace kinoatlas;

constexpr std::array<const char*, 4> kTasks{"five_bar_throw", "three_rrr_move", "delta_pick_place",
                                            "gough_stewart_tilt"};

// A task's problem, manifold and a state exactly on X.
struct Task {
  Problem problem;
  StateManifold manifold;
  VecX x, u;
  explicit Task(const std::string& name)
      : problem(load_problem(KINOATLAS_SOURCE_DIR "/problems/" + name + ".yaml")),
        manifold(problem.model, problem.avoidance) {
    const Model& model = problem.model;
    DynamicsData data(model);
    x = manifold.compose(problem.goal_q, problem.goal_v, manifold.b_of(problem.goal_q, data));
    ChartWorkspace work(manifold);
    MatX basis;
    tangent_basis(manifold, x, work, basis);
    const Chart exact(manifold, x, basis, 1.0);
    VecX on;
    exact.psi(manifold, VecX::Zero(manifold.dim()), on, work);
    x = on;
    u = effort_limits(model) * 0.5;
    for (int a = 1; a < model.na(); a += 2) u[a] = -u[a];
  }
};

const Task& task(benchmark::State& state) {
  static std::array<std::unique_ptr<Task>, kTasks.size()> tasks;
  const auto i = static_cast<std::size_t>(state.range(0));
  if (!tasks[i]) tasks[i] = std::make_unique<Task>(kTasks[i]);
  const Task& t = *tasks[i];
  state.SetLabel(kTasks[i]);
  state.counters["dim_X"] = t.manifold.dim();
  state.counters["loop_equations"] = t.problem.model.ne();
  return t;
}

// One integration step as the planner takes them (h = 2.5 ms, not shortened).
constexpr double kStep = 2.5e-3;

void BM_DimensionForwardDynamics(benchmark::State& state) {
  const Task& t = task(state);
  const Model& model = t.problem.model;
  DynamicsData data(model);
  const VecX q = VecX(t.manifold.q(t.x)), v = VecX(t.manifold.v(t.x));
  for (auto _ : state) benchmark::DoNotOptimize(forward_dynamics(model, q, v, t.u, data).data());
}

// Chart-coordinate RK4 with its error control (the planner's integrator);
// counters: psi's Newton iterations per step.
void BM_DimensionChartStep(benchmark::State& state) {
  const Task& t = task(state);
  Atlas atlas(t.manifold, t.problem.atlas);
  IntegratorSettings settings = t.problem.planner.integration;
  settings.step = 1.0;
  settings.max_rotation = 0.0;
  LocalIntegrator integrator(atlas, settings);
  ManifoldState start{t.x, -1};
  integrator.step(start, VecX::Zero(t.problem.model.na()), 0.0);  // creates the first chart
  ManifoldState s = start;
  const long iterations = integrator.workspace().newton_iterations;
  for (auto _ : state) {
    s.x = start.x;
    s.chart = start.chart;
    benchmark::DoNotOptimize(integrator.step(s, t.u, kStep));
  }
  state.counters["newton_iterations"] = static_cast<double>(integrator.workspace().newton_iterations - iterations) /
                                        static_cast<double>(state.iterations());
}

// Projected RK4 in ambient coordinates (the ompl-*-ambient baseline's step).
void BM_DimensionAmbientStep(benchmark::State& state) {
  const Task& t = task(state);
  const Model& model = t.problem.model;
  ProjectedRk4 rk4(model);
  const VecX q0 = VecX(t.manifold.q(t.x)), v0 = VecX(t.manifold.v(t.x));
  VecX q = q0, v = v0;
  for (auto _ : state) {
    q = q0;
    v = v0;
    rk4.step(model, q, v, t.u, kStep);
    benchmark::DoNotOptimize(q.data());
  }
}

// A new chart: the tangent basis at the state and the chart built on it.
void BM_DimensionChart(benchmark::State& state) {
  const Task& t = task(state);
  ChartWorkspace work(t.manifold);
  MatX basis;
  for (auto _ : state) {
    tangent_basis(t.manifold, t.x, work, basis);
    Chart chart(t.manifold, t.x, basis, t.problem.atlas.chart_radius);
    benchmark::DoNotOptimize(chart.basis().data());
  }
}

BENCHMARK(BM_DimensionForwardDynamics)->DenseRange(0, kTasks.size() - 1);
BENCHMARK(BM_DimensionChartStep)->DenseRange(0, kTasks.size() - 1);
BENCHMARK(BM_DimensionAmbientStep)->DenseRange(0, kTasks.size() - 1);
BENCHMARK(BM_DimensionChart)->DenseRange(0, kTasks.size() - 1);

}  // namespace
