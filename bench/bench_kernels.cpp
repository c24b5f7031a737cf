// Google Benchmark programs for the kernels on the five-bar at its reference
// goal state (a fast, generic state).
#include <kinoatlas/dynamics.hpp>
#include <kinoatlas/model_io.hpp>
#include <kinoatlas/simulation.hpp>

#include <benchmark/benchmark.h>

namespace {

using namespace kinoatlas;

struct FiveBar {
  Model model = load_model(KINOATLAS_SOURCE_DIR "/models/five_bar.yaml");
  VecX q = (VecX(5) << -2.2003289671234887, 0.9766878207847952, 2.3840215553861461,
            1.0078742071966940, -2.1682546162441461).finished();
  VecX v = (VecX(5) << -1.430612088309548, -8.236934400988266, 4.818671465738205,
            -0.984895566039733, 5.833770589599342).finished();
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

void BM_ProjectedRk4Step(benchmark::State& state) {
  const FiveBar& f = five_bar();
  ProjectedRk4 rk4(f.model);
  VecX q = f.q, v = f.v;
  for (auto _ : state) {
    rk4.step(f.model, q, v, f.u, 1e-3);
    benchmark::DoNotOptimize(q.data());
  }
}
BENCHMARK(BM_ProjectedRk4Step);

}  // namespace

BENCHMARK_MAIN();
