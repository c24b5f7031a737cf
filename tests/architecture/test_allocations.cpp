// The hot kernels allocate nothing once their workspaces exist (the
// integration and extension loops call them millions of times). Counted by
// interposing malloc in this test program: the library is linked into it,
// so its (and Eigen's) allocations come here.
#include "test_support.hpp"

#include <kinoatlas/core/box_quadratic.hpp>
#include <kinoatlas/core/nearest_index.hpp>
#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>
#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/planning/steering.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>

#ifndef KINOATLAS_TEST_SANITIZED  // the sanitizers bring their own malloc

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);

namespace {
std::atomic<long> allocations{0};
}  // namespace

extern "C" void* malloc(std::size_t n) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t n) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}

namespace kinoatlas {
namespace {

// Calls `f` once to warm up, then counts the allocations of ten more calls.
template <class F>
long allocations_of(F&& f) {
  f();
  const long before = allocations.load();
  for (int i = 0; i < 10; ++i) f();
  return allocations.load() - before;
}

class KernelAllocations : public ::testing::TestWithParam<std::string> {};

TEST_P(KernelAllocations, DynamicsAndClosureAllocateNothing) {
  const Model model = testing::shipped_model(GetParam());
  std::mt19937 rng(41);
  const VecX q = testing::random_configuration(model, testing::seed_configuration(model), rng, 0.05);
  const VecX v = testing::random_tangent_velocity(model, q, rng);
  const VecX u = testing::random_action(model, rng);
  DynamicsData data(model);
  EXPECT_EQ(allocations_of([&] { forward_dynamics(model, q, v, u, data); }), 0);
  EXPECT_EQ(allocations_of([&] { compute_closure(model, q, &v, ClosureOrder::hessian, data.closure); }), 0);
  EXPECT_EQ(allocations_of([&] { singularity_gradient_from_closure(model, data); }), 0);
  EXPECT_EQ(allocations_of([&] { kinetic_energy(model, q, v, data); }), 0);
}

// One integrator step of `method` from x0 that stays in its chart (the
// integration loop's common case: its stages, psi at its end or the
// projection, the error control and the coverage test) allocates nothing.
// A very short step, so that it stays.
void expect_a_step_within_its_chart_allocates_nothing(const StateManifold& manifold, const VecX& x0, const VecX& u,
                                                      IntegrationMethod method) {
  Atlas atlas(manifold, {});
  LocalIntegrator integrator(atlas, {method, 1e-4});
  ManifoldState start{x0};
  ASSERT_EQ(integrator.step(start, u, 0.0), StepStatus::ok);  // makes the chart
  ManifoldState state = start;
  StepStatus status = StepStatus::ok;
  EXPECT_EQ(allocations_of([&] {
              state.x = start.x;
              state.chart = start.chart;
              status = integrator.step(state, u, 1e-4);
            }),
            0)
      << to_string(method);
  EXPECT_EQ(status, StepStatus::ok) << to_string(status);
  EXPECT_EQ(state.chart, start.chart);
  EXPECT_EQ(atlas.size(), 1);
}

TEST_P(KernelAllocations, AChartStepWithinItsChartAllocatesNothing) {
  const Model model = testing::shipped_model(GetParam());
  const StateManifold manifold(model, {model.ne() > 0, 1e-6});
  std::mt19937 rng(41);
  const VecX q = testing::random_configuration(model, testing::seed_configuration(model), rng, 0.05);
  const VecX x0 = testing::on_manifold(manifold, q, testing::random_tangent_velocity(model, q, rng));
  expect_a_step_within_its_chart_allocates_nothing(manifold, x0, testing::random_action(model, rng),
                                                   IntegrationMethod::rk4);
}

// Nor does a projected RK4 step (the gap closer's and `check`'s fixed step:
// its stages, the projection onto X), alone or as the integrator's
// projected-rk4 method.
TEST_P(KernelAllocations, AProjectedStepAllocatesNothing) {
  const Model model = testing::shipped_model(GetParam());
  const StateManifold manifold(model, {model.ne() > 0, 1e-6});
  std::mt19937 rng(42);
  const VecX q0 = testing::random_configuration(model, testing::seed_configuration(model), rng, 0.05);
  const VecX v0 = testing::random_tangent_velocity(model, q0, rng);
  const VecX u = testing::random_action(model, rng);
  ProjectedRk4 rk4(model);
  VecX q = q0, v = v0;
  EXPECT_EQ(allocations_of([&] {
              q = q0;
              v = v0;
              rk4.step(model, q, v, u, 1e-3);
            }),
            0);
  expect_a_step_within_its_chart_allocates_nothing(manifold, testing::on_manifold(manifold, q0, v0), u,
                                                   IntegrationMethod::projected_rk4);
}

// Nor does linearised steering (every extension's candidates): its
// linearisation and the box-constrained least squares of an action.
TEST_P(KernelAllocations, SteeringAllocatesNothing) {
  const Model model = testing::shipped_model(GetParam());
  const StateManifold manifold(model, {model.ne() > 0, 1e-6});
  const StateMetric metric(manifold);
  std::mt19937 rng(43);
  const VecX q = testing::random_configuration(model, testing::seed_configuration(model), rng, 0.05);
  const VecX x = testing::on_manifold(manifold, q, testing::random_tangent_velocity(model, q, rng));
  const VecX target = x + 0.3 * VecX::Ones(x.size());
  LinearisedSteering steering(model, metric);
  VecX u(model.na());
  EXPECT_EQ(allocations_of([&] { steering.action(x, target, 0.05, u); }), 0);
  // Nor does steering from a linearisation the planner kept for a node.
  std::vector<double> saved(steering.linearisation_size());
  steering.save_linearisation(saved.data());
  EXPECT_EQ(allocations_of([&] {
              steering.load_linearisation(x, saved.data());
              steering.action(target, 0.05, u);
            }),
            0);
}

// Nor does the box-constrained quadratic alone at the gap closer's size
// (48 unknowns for 16 actions of a two-actuator robot).
TEST(BoxQuadraticAllocations, MinimiseAllocatesNothing) {
  const int n = 48;
  const MatX j = MatX::Random(n + 4, n);
  const MatX h = j.transpose() * j;
  const VecX g = j.transpose() * VecX::Random(n + 4);
  const VecX lo = -VecX::Ones(n), hi = VecX::Ones(n);
  BoxQuadratic box(n);
  VecX x(n);
  EXPECT_EQ(allocations_of([&] {
              x.setZero();
              box.minimise(h, g, lo, hi, x);
            }),
            0);
}

// Nor do a tree's nearest-node queries, exact and approximate (every
// iteration makes two), over a few trees and the points not yet in one.
TEST(NearestIndexAllocations, NearestAllocatesNothing) {
  std::mt19937 rng(11);
  const int dim = 12;
  NearestIndex index(dim);
  for (int i = 0; i < 5000; ++i) index.add(testing::random_normal_point(dim, rng));
  const VecX query = testing::random_normal_point(dim, rng, 3.0);
  std::vector<int> found;
  for (const double eps : {0.0, 1.0})
    EXPECT_EQ(allocations_of([&] { index.nearest(query.data(), 8, found, eps); }), 0) << eps;
}

INSTANTIATE_TEST_SUITE_P(ShippedModels, KernelAllocations,
                         ::testing::Values("five_bar", "four_bar", "pendulum", "three_rrr", "delta"));

}  // namespace
}  // namespace kinoatlas

#endif
