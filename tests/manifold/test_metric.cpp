// The planner metric against its definition, written out with no shared code.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace kinoatlas {
namespace {

// The metric, written out from its definition (metric.hpp) with no shared code.
double metric_by_hand(const Model& model, const VecX& qa, const VecX& va, const VecX& qb, const VecX& vb) {
  double sum = 0.0;
  for (int i = 0; i < model.nq(); ++i) {
    const Joint& j = model.joints[i];
    double dq = qa[i] - qb[i];
    if (j.type == JointType::revolute) dq = std::remainder(dq, 2.0 * std::numbers::pi);
    const double w = 2.0 * std::numbers::pi / (2.0 * j.velocity_limit);
    sum += dq * dq + std::pow(w * (va[i] - vb[i]), 2);
  }
  return std::sqrt(sum);
}

TEST(Metric, IsTheReferencesWeightedWrappedDistance) {
  const Model model = testing::shipped_model("five_bar");
  const StateManifold manifold(model, {true, 0.054});
  const StateMetric metric(manifold);
  std::mt19937 rng(7);
  for (int k = 0; k < 50; ++k) {
    const VecX qa = testing::random_configuration(model, testing::seed_configuration(model), rng, 2.0);
    const VecX qb = testing::random_configuration(model, testing::seed_configuration(model), rng, 2.0);
    const VecX va = testing::random_tangent_velocity(model, qa, rng, 10.0);
    const VecX vb = testing::random_tangent_velocity(model, qb, rng, 10.0);
    const double expected = metric_by_hand(model, qa, va, qb, vb);
    EXPECT_NEAR(metric.distance(qa, va, qb, vb), expected, 1e-12 * (1.0 + expected));
    VecX diff(2 * model.nq());
    metric.difference(manifold.compose(qa, va, 1.0), manifold.compose(qb, vb, 1.0), diff);
    EXPECT_NEAR(diff.norm(), expected, 1e-12 * (1.0 + expected));
  }
  // A full turn of an angle is no distance at all.
  VecX q = testing::five_bar_start_q(), v = VecX::Zero(5), q_turned = q;
  q_turned[0] += 2.0 * std::numbers::pi;
  EXPECT_NEAR(metric.distance(q, v, q_turned, v), 0.0, 1e-12);
}

}  // namespace
}  // namespace kinoatlas
