// Loop closure, its derivatives and the singularity function, against the
// reference tables, closed forms and central finite differences.
#include "test_support.hpp"

#include <kinoatlas/core/angle.hpp>
#include <kinoatlas/model/closure.hpp>
#include <kinoatlas/model/constraint_projection.hpp>
#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/model/kinematics.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

namespace kinoatlas {
namespace {

using testing::shipped_model;

Vec2 point_on(const Model& model, const std::string& link, const Vec2& local, const VecX& q) {
  PathKinematics walk(model);
  return link_point_position(model, model.link_index(link), Vec3(local.x(), local.y(), 0.0), q, walk);
}

// wrap_angle is std::remainder(a, 2 pi) bit for bit, its shortcut included:
// at +-pi and the doubles beside it, near multiples of 2 pi, far out, and
// at random.
TEST(WrapAngle, IsRemainderBitForBit) {
  const double pi = std::numbers::pi, two_pi = 2.0 * pi;
  std::vector<double> angles = {0.0, -0.0, pi, -pi, two_pi, -two_pi, 3 * pi, 1e6, -1e6, 1e-300};
  for (const double a : {pi, -pi, two_pi, -two_pi, 3 * pi})
    angles.insert(angles.end(), {std::nextafter(a, 0.0), std::nextafter(a, 2 * a)});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> wide(-40.0, 40.0);
  for (int i = 0; i < 10000; ++i) angles.push_back(wide(rng));
  for (const double a : angles) {
    const double expected = std::remainder(a, two_pi), wrapped = wrap_angle(a);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(wrapped), std::bit_cast<std::uint64_t>(expected)) << a;
    EXPECT_LE(std::abs(wrapped), pi) << a;
  }
}

TEST(FiveBarReference, StartAndGoalCloseTheLoop) {
  const Model model = shipped_model("five_bar");
  ClosureData data(model);
  for (const VecX& q : {testing::five_bar_start_q(), testing::five_bar_goal_q()}) {
    compute_closure(model, q, nullptr, ClosureOrder::residual, data);
    EXPECT_LT(data.phi.norm(), 1e-7);  // the table's values are rounded (~4e-9)
  }
}

TEST(FiveBarReference, PointsMatchTheDerivedChecks) {
  const Model model = shipped_model("five_bar");
  const VecX start = testing::five_bar_start_q(), goal = testing::five_bar_goal_q();
  const double tol = 2e-6;  // the table has six decimals
  EXPECT_NEAR(point_on(model, "link2", {1.14, 0}, start).x(), 0.741037, tol);
  EXPECT_NEAR(point_on(model, "link2", {1.14, 0}, start).y(), -1.136131, tol);
  EXPECT_NEAR(point_on(model, "link3", {0.9, 0}, start).x(), 0.403227, tol);
  EXPECT_NEAR(point_on(model, "link3", {0.9, 0}, start).y(), -1.970328, tol);
  EXPECT_NEAR(point_on(model, "link4", {0.9, 0}, start).x(), 0.059793, tol);
  EXPECT_NEAR(point_on(model, "link4", {0.9, 0}, start).y(), -1.138431, tol);
  EXPECT_NEAR(point_on(model, "link2", {1.14, 0}, goal).x(), -0.023994, tol);
  EXPECT_NEAR(point_on(model, "link2", {1.14, 0}, goal).y(), 0.921465, tol);
  EXPECT_NEAR(point_on(model, "link3", {0.9, 0}, goal).x(), 0.282207, tol);
  EXPECT_NEAR(point_on(model, "link3", {0.9, 0}, goal).y(), 1.767775, tol);
  EXPECT_NEAR(point_on(model, "link4", {0.9, 0}, goal).x(), 0.641299, tol);
  EXPECT_NEAR(point_on(model, "link4", {0.9, 0}, goal).y(), 0.942516, tol);
}

TEST(FiveBarReference, GoalVelocityOfQ) {
  const Model model = shipped_model("five_bar");
  PathKinematics walk(model);
  const VecX q = testing::five_bar_goal_q(), v = testing::five_bar_goal_v();
  walk_path(model, model.link_paths[model.link_index("link3")], Vec3(0.9, 0.0, 0.0), q, &v, walk);
  EXPECT_NEAR(walk.point_rate.x(), -9.5, 1e-5);
  EXPECT_NEAR(walk.point_rate.y(), 2.0, 1e-5);
  // Q reached through the other branch moves the same way.
  walk_path(model, model.link_paths[model.link_index("link4")], Vec3::Zero(), q, &v, walk);
  EXPECT_NEAR(walk.point_rate.x(), -9.5, 1e-5);
  EXPECT_NEAR(walk.point_rate.y(), 2.0, 1e-5);
}

TEST(FiveBarReference, SingularityFunctionAtStartAndGoal) {
  const Model model = shipped_model("five_bar");
  DynamicsData data(model);
  EXPECT_NEAR(singularity_function(model, testing::five_bar_start_q(), data), -0.567515, 2e-6);
  EXPECT_NEAR(singularity_function(model, testing::five_bar_goal_q(), data), -0.556599, 2e-6);
}

TEST(FourBarReference, PointsAndSingularityMatchTheDerivedChecks) {
  const Model model = shipped_model("four_bar");
  ClosureData closure(model);
  DynamicsData data(model);
  const VecX start = testing::four_bar_start_q(), goal = testing::four_bar_goal_q();
  for (const VecX& q : {start, goal}) {
    compute_closure(model, q, nullptr, ClosureOrder::residual, closure);
    EXPECT_LT(closure.phi.norm(), 1e-7);
  }
  const double tol = 2e-6;
  EXPECT_NEAR(point_on(model, "link2", {1.0, 0}, start).x(), 0.3, tol);
  EXPECT_NEAR(point_on(model, "link2", {1.0, 0}, start).y(), 0.953939, tol);
  EXPECT_NEAR(point_on(model, "link3", {1.1, 0}, start).x(), -0.8, tol);
  EXPECT_NEAR(point_on(model, "link3", {1.1, 0}, start).y(), 0.953939, tol);
  EXPECT_NEAR(point_on(model, "link3", {0.55, -0.3}, start).x(), -0.25, tol);
  EXPECT_NEAR(point_on(model, "link3", {0.55, -0.3}, start).y(), 1.253939, tol);
  EXPECT_NEAR(point_on(model, "link2", {1.0, 0}, goal).x(), -0.8, tol);
  EXPECT_NEAR(point_on(model, "link2", {1.0, 0}, goal).y(), -0.6, tol);
  EXPECT_NEAR(point_on(model, "link3", {1.1, 0}, goal).x(), 0.3, tol);
  EXPECT_NEAR(point_on(model, "link3", {1.1, 0}, goal).y(), -0.6, tol);
  EXPECT_NEAR(point_on(model, "link3", {0.55, -0.3}, goal).x(), -0.25, tol);
  EXPECT_NEAR(point_on(model, "link3", {0.55, -0.3}, goal).y(), -0.9, tol);
  EXPECT_NEAR(singularity_function(model, start, data), 1.049333, 2e-6);
  EXPECT_NEAR(singularity_function(model, goal, data), 0.66, 2e-6);
}

// det(Phi_r) is -L3 L4 sin(q3) for the five-bar and L2 L3 sin(q3) for the
// four-bar (closed forms written here, not taken from the library).
TEST(SingularityFunction, IsTheClosedFormAtRandomStates) {
  std::mt19937 rng(7);
  struct Case {
    std::string model;
    double factor;
  };
  for (const Case& c : {Case{"five_bar", -0.9 * 0.9}, Case{"four_bar", 1.1 * 1.0}}) {
    const Model model = shipped_model(c.model);
    DynamicsData data(model);
    for (int trial = 0; trial < 20; ++trial) {
      const VecX q = testing::random_configuration(model, testing::seed_configuration(model), rng, 1.0);
      EXPECT_NEAR(singularity_function(model, q, data), c.factor * std::sin(q[2]), 1e-10)
          << c.model << " trial " << trial;
    }
  }
}

class ClosedChainModel : public ::testing::TestWithParam<std::string> {};

TEST_P(ClosedChainModel, ClosureJacobianMatchesFiniteDifferences) {
  const Model model = shipped_model(GetParam());
  std::mt19937 rng(11);
  ClosureData data(model), probe(model);
  const double eps = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const VecX q = testing::random_configuration(model, testing::seed_configuration(model), rng);
    compute_closure(model, q, nullptr, ClosureOrder::jacobian, data);
    for (int k = 0; k < model.nq(); ++k) {
      VecX qp = q, qm = q;
      qp[k] += eps;
      qm[k] -= eps;
      compute_closure(model, qp, nullptr, ClosureOrder::residual, probe);
      const VecX fp = probe.phi;
      compute_closure(model, qm, nullptr, ClosureOrder::residual, probe);
      const VecX fd = (fp - probe.phi) / (2 * eps);
      EXPECT_LT((fd - data.phi_q.col(k)).norm(), 1e-8) << "column " << k;
    }
  }
}

TEST_P(ClosedChainModel, ClosureHessianAndVelocityTermMatchFiniteDifferences) {
  const Model model = shipped_model(GetParam());
  std::mt19937 rng(12);
  ClosureData data(model), probe(model);
  const int nq = model.nq();
  const double eps = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const VecX q = testing::random_configuration(model, testing::seed_configuration(model), rng);
    const VecX v = testing::random_tangent_velocity(model, q, rng);
    compute_closure(model, q, &v, ClosureOrder::hessian, data);
    for (int k = 0; k < nq; ++k) {
      VecX qp = q, qm = q;
      qp[k] += eps;
      qm[k] -= eps;
      compute_closure(model, qp, nullptr, ClosureOrder::jacobian, probe);
      const MatX jp = probe.phi_q;
      compute_closure(model, qm, nullptr, ClosureOrder::jacobian, probe);
      const MatX djac = (jp - probe.phi_q) / (2 * eps);  // d Phi_q / d q_k
      for (int j = 0; j < nq; ++j)
        EXPECT_LT((djac.col(j) - data.phi_qq.col(j * nq + k)).norm(), 1e-7) << "d col " << j << " / d q" << k;
    }
    // d/dt(Phi_q) v = d/ds [Phi_q(q + s v)] v at s = 0.
    compute_closure(model, VecX(q + eps * v), nullptr, ClosureOrder::jacobian, probe);
    const VecX jp = probe.phi_q * v;
    compute_closure(model, VecX(q - eps * v), nullptr, ClosureOrder::jacobian, probe);
    const VecX rate = (jp - probe.phi_q * v) / (2 * eps);
    EXPECT_LT((rate - data.phi_q_rate_v).norm(), 1e-6 * (1 + rate.norm()));
  }
}

TEST_P(ClosedChainModel, SingularityGradientMatchesFiniteDifferences) {
  const Model model = shipped_model(GetParam());
  std::mt19937 rng(13);
  DynamicsData data(model);
  const double eps = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const VecX q = testing::random_configuration(model, testing::seed_configuration(model), rng);
    singularity_gradient(model, q, data);
    const VecX gradient = data.det_gradient;
    for (int k = 0; k < model.nq(); ++k) {
      VecX qp = q, qm = q;
      qp[k] += eps;
      qm[k] -= eps;
      const double fd = (singularity_function(model, qp, data) - singularity_function(model, qm, data)) / (2 * eps);
      EXPECT_NEAR(gradient[k], fd, 1e-8) << "coordinate " << k;
    }
  }
}

// A scratch reuses the rotations of its last walk where a step reaches the
// same angle: walks of every link path and loop, in a shuffled order, some
// after a change of one coordinate, must give what a fresh scratch gives,
// bit for bit.
TEST_P(ClosedChainModel, WalksSharingAScratchGiveTheNumbersOfFreshWalks) {
  const Model model = shipped_model(GetParam());
  if (model.spatial) GTEST_SKIP() << "walk_path is the planar walk";
  std::mt19937 rng(14);
  std::vector<const Path*> paths;
  for (const Path& p : model.link_paths) paths.push_back(&p);
  for (const Path& p : model.loops) paths.push_back(&p);
  PathKinematics shared(model);
  const Vec3 point(0.3, -0.2, 0.0);
  long compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    VecX q = testing::random_configuration(model, testing::seed_configuration(model), rng);
    const VecX v = testing::random_tangent_velocity(model, q, rng);
    std::shuffle(paths.begin(), paths.end(), rng);
    for (std::size_t i = 0; i < paths.size(); ++i) {
      if (i % 3 == 2) q[rng() % model.nq()] += 0.1;  // later steps of the next walks change
      const VecX* rates = (i % 2 == 0) ? &v : nullptr;
      PathKinematics fresh(model);
      walk_path(model, *paths[i], point, q, rates, fresh);
      walk_path(model, *paths[i], point, q, rates, shared);
      EXPECT_EQ(shared.point, fresh.point);
      EXPECT_EQ(shared.angle, fresh.angle);
      EXPECT_EQ(shared.jacobian, fresh.jacobian);
      if (rates) {
        EXPECT_EQ(shared.point_rate, fresh.point_rate);
        EXPECT_EQ(shared.jacobian_rate_times_v, fresh.jacobian_rate_times_v);
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 20 * static_cast<long>(paths.size()));
}

// From states off the manifold (configurations and rates perturbed), the
// projections land on it: the loops closed to the tolerance, the rates
// tangent, and the rate correction orthogonal to the tangent space (the
// orthogonal projection: the nearest tangent rate). project_state is
// project_position then project_velocity, to the bit.
TEST_P(ClosedChainModel, ProjectionsLandOnTheManifoldAndTheRateCorrectionIsOrthogonal) {
  const Model model = shipped_model(GetParam());
  std::mt19937 rng(15);
  std::normal_distribution<double> noise(0.0, 1.0);
  ClosureData data(model), separate(model);
  for (int trial = 0; trial < 10; ++trial) {
    const VecX q0 = testing::random_configuration(model, testing::seed_configuration(model), rng);
    VecX q = q0, v(model.nq());
    for (int i = 0; i < model.nq(); ++i) q[i] += 1e-3 * noise(rng), v[i] = noise(rng);
    const VecX v_in = v;
    VecX q_separate = q, v_separate = v;
    project_state(model, q, v, data);
    project_position(model, q_separate, separate);
    project_velocity(model, q_separate, v_separate, separate);
    EXPECT_EQ(q, q_separate);
    EXPECT_EQ(v, v_separate);
    compute_closure(model, q, nullptr, ClosureOrder::jacobian, separate);
    EXPECT_LE(separate.phi.norm(), 1e-12);
    EXPECT_LE((separate.phi_q * v).norm(), 1e-12 * v_in.norm());
    // v_in - v in the range of Phi_q^T: orthogonal to every tangent rate.
    const MatX tangent = Eigen::FullPivLU<MatX>(separate.phi_q).kernel();
    ASSERT_EQ(tangent.cols(), model.dof());
    EXPECT_LE((tangent.transpose() * (v_in - v)).norm(), 1e-12 * v_in.norm()) << "trial " << trial;
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedLoops, ClosedChainModel,
                         ::testing::Values("five_bar", "four_bar", "three_rrr", "delta"));

}  // namespace
}  // namespace kinoatlas
