// The state-space manifold F(x) = 0, its Jacobian F_x (Eq. 8) and the vector
// field g (Eq. 7), against finite differences.
#include "test_support.hpp"

#include <kinoatlas/manifold/manifold.hpp>

#include <gtest/gtest.h>

namespace kinoatlas {
namespace {

struct Case {
  std::string model;
  bool avoidance;
};

class ManifoldCase : public ::testing::TestWithParam<Case> {};

VecX random_state(const Model& model, const StateManifold& manifold, std::mt19937& rng) {
  const VecX q = testing::random_configuration(model, testing::seed_configuration(model), rng);
  const VecX v = testing::random_tangent_velocity(model, q, rng);
  DynamicsData data(model);
  return manifold.compose(q, v, manifold.has_b() ? manifold.b_of(q, data) : 0.0);
}

TEST_P(ManifoldCase, DimensionsFollowThePaper) {
  const Model model = testing::shipped_model(GetParam().model);
  const StateManifold manifold(model, {GetParam().avoidance, 0.054});
  EXPECT_EQ(manifold.dim(), 2 * model.dof());
  EXPECT_EQ(manifold.ambient_dim(), 2 * model.nq() + (GetParam().avoidance ? 1 : 0));
}

TEST_P(ManifoldCase, JacobianMatchesFiniteDifferences) {
  const Model model = testing::shipped_model(GetParam().model);
  const StateManifold manifold(model, {GetParam().avoidance, 0.054});
  ManifoldData data(manifold), probe(manifold);
  std::mt19937 rng(31);
  const double eps = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    VecX x = random_state(model, manifold, rng);
    // Off the manifold too: F_x is a derivative everywhere, not only on X.
    for (int i = 0; i < x.size(); ++i) x[i] += 1e-3 * std::sin(3.0 * i + trial);
    manifold.jacobian(x, data);
    for (int k = 0; k < x.size(); ++k) {
      VecX xp = x, xm = x;
      xp[k] += eps;
      xm[k] -= eps;
      manifold.residual(xp, probe);
      const VecX fp = probe.f;
      manifold.residual(xm, probe);
      const VecX fd = (fp - probe.f) / (2 * eps);
      EXPECT_LT((fd - data.f_x.col(k)).norm(), 1e-7 * (1 + fd.norm())) << "column " << k;
    }
  }
}

TEST_P(ManifoldCase, StatesSatisfyFAndTheFieldIsTangent) {
  const Model model = testing::shipped_model(GetParam().model);
  const StateManifold manifold(model, {GetParam().avoidance, 0.054});
  ManifoldData data(manifold);
  std::mt19937 rng(32);
  for (int trial = 0; trial < 10; ++trial) {
    const VecX x = random_state(model, manifold, rng);
    manifold.residual(x, data);
    EXPECT_LT(data.f.norm(), 1e-10);
    manifold.vector_field(x, testing::random_action(model, rng), data);
    const VecX g = data.dx;
    manifold.jacobian(x, data);
    // A field on X: F_x g = 0 (all three blocks of Eq. 8).
    EXPECT_LT((data.f_x * g).norm(), 1e-8 * (1 + g.norm())) << "trial " << trial;
  }
}

// db/dt of Eq. (6) is the rate of 1 / det(Phi_r) along the motion.
TEST(VectorField, RateOfBMatchesFiniteDifferences) {
  for (const std::string name : {"five_bar", "four_bar", "three_rrr", "delta"}) {
    const Model model = testing::shipped_model(name);
    const StateManifold manifold(model, {true, 0.054});
    ManifoldData data(manifold);
    std::mt19937 rng(33);
    const double eps = 1e-6;
    for (int trial = 0; trial < 10; ++trial) {
      const VecX x = random_state(model, manifold, rng);
      const VecX q = manifold.q(x), v = manifold.v(x);
      manifold.vector_field(x, testing::random_action(model, rng), data);
      const double db = data.dx[x.size() - 1];
      const double fd =
          (manifold.b_of(q + eps * v, data.dynamics) - manifold.b_of(q - eps * v, data.dynamics)) / (2 * eps);
      EXPECT_NEAR(db, fd, 1e-6 * (1 + std::abs(fd))) << "trial " << trial;
      EXPECT_EQ(data.dx.head(model.nq()), v);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedLoops, ManifoldCase,
                         ::testing::Values(Case{"five_bar", true}, Case{"five_bar", false}, Case{"four_bar", true},
                                           Case{"four_bar", false}, Case{"three_rrr", true}, Case{"three_rrr", false},
                                           Case{"delta", true}, Case{"delta", false}),
                         [](const auto& info) {
                           return info.param.model + (info.param.avoidance ? "_avoidance" : "_plain");
                         });

}  // namespace
}  // namespace kinoatlas
