// Linearised steering: it recovers the action behind a predicted state, and
// within the effort limits it is the exact minimiser of the predicted
// distance (compared with a brute-force grid over the box).
#include "test_support.hpp"

#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/planning/steering.hpp>

#include <gtest/gtest.h>

namespace kinoatlas {
namespace {

struct FastState {
  Model model = testing::shipped_model("five_bar");
  StateManifold manifold{model, {true, 0.054}};
  StateMetric metric{manifold};
  VecX x = testing::on_manifold(manifold, testing::five_bar_goal_q(), testing::five_bar_goal_v());
};

// (q, v) after holding u for `time` at the constant acceleration f(q, v, u).
VecX predicted(const FastState& s, const VecX& u, double time) {
  DynamicsData data(s.model);
  const int nq = s.model.nq();
  const VecX q = s.manifold.q(s.x), v = s.manifold.v(s.x);
  const VecX ddq = forward_dynamics(s.model, q, v, u, data);
  VecX out(2 * nq);
  out << q + time * v + 0.5 * time * time * ddq, v + time * ddq;
  return out;
}

TEST(Steering, RecoversTheActionOfAReachableTarget) {
  FastState s;
  LinearisedSteering steering(s.model, s.metric);
  std::mt19937 rng(3);
  for (double time : {0.1, 0.03, -0.05}) {  // negative: a backward tree
    for (int trial = 0; trial < 5; ++trial) {
      const VecX wanted = testing::random_action(s.model, rng);
      VecX u;
      ASSERT_TRUE(steering.action(s.x, predicted(s, wanted, time), time, u));
      EXPECT_LT((u - wanted).cwiseAbs().maxCoeff(), 1e-6) << "time " << time;
    }
  }
}

TEST(Steering, IsTheBoxConstrainedMinimiser) {
  FastState s;
  LinearisedSteering steering(s.model, s.metric);
  const double limit = s.model.joints[s.model.actuated[0]].effort_limit;
  ASSERT_EQ(limit, s.model.joints[s.model.actuated[1]].effort_limit);
  std::mt19937 rng(5);
  int saturated = 0;
  for (int trial = 0; trial < 6; ++trial) {
    // Targets from actions up to 3x the limits: most minimisers lie on the box.
    VecX far = 3.0 * testing::random_action(s.model, rng);
    const double time = trial % 2 == 0 ? 0.1 : -0.1;
    const VecX target = predicted(s, far, time);
    VecX u;
    ASSERT_TRUE(steering.action(s.x, target, time, u));
    ASSERT_LE(u.cwiseAbs().maxCoeff(), limit + 1e-12);
    saturated += u.cwiseAbs().maxCoeff() > limit - 1e-9 ? 1 : 0;
    const double best = s.metric.distance(predicted(s, u, time), target);
    const int n = 60;
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n; ++j) {
        VecX grid(2);
        grid << limit * (2.0 * i / n - 1.0), limit * (2.0 * j / n - 1.0);
        EXPECT_LE(best, s.metric.distance(predicted(s, grid, time), target) + 1e-9);
      }
    }
  }
  EXPECT_GE(saturated, 3);
}

// The distance the planner ranks candidates by (planner.simulated_actions)
// is the metric distance of the action's own prediction, recomputed here
// from the forward dynamics.
TEST(Steering, PredictedDistanceIsThatOfThePrediction) {
  FastState s;
  LinearisedSteering steering(s.model, s.metric);
  std::mt19937 rng(7);
  for (double time : {0.1, 0.025, -0.05}) {
    for (int trial = 0; trial < 4; ++trial) {
      // Reachable targets (distance zero) and ones beyond the limits.
      const VecX wanted = (trial % 2 == 0 ? 1.0 : 3.0) * testing::random_action(s.model, rng);
      const VecX target = predicted(s, wanted, time);
      VecX u;
      ASSERT_TRUE(steering.action(s.x, target, time, u));
      const double expected = s.metric.distance(predicted(s, u, time), target);
      EXPECT_NEAR(steering.predicted_distance(), expected, 1e-9 * (1.0 + expected)) << "time " << time;
      if (trial % 2 == 1) {
        EXPECT_GT(expected, 1e-3);  // out of reach: not trivially zero
      }
    }
  }
}

// The planner linearises once per extension and steers every horizon from
// it: the same actions and predictions, bit for bit, as a fresh
// linearisation per call; a new linearisation replaces the old.
TEST(Steering, OneLinearisationServesEveryHorizonAndTarget) {
  FastState s;
  const VecX start = testing::on_manifold(s.manifold, testing::five_bar_start_q(), VecX::Zero(s.model.nq()));
  LinearisedSteering shared(s.model, s.metric);
  std::mt19937 rng(11);
  for (const VecX* x : std::initializer_list<const VecX*>{&s.x, &start, &s.x}) {
    ASSERT_TRUE(shared.linearise(*x));
    for (double time : {0.1, 0.05, 0.025, -0.0125}) {
      const VecX target = predicted(s, 2.0 * testing::random_action(s.model, rng), time);
      LinearisedSteering fresh(s.model, s.metric);
      VecX u_shared, u_fresh;
      ASSERT_TRUE(shared.action(target, time, u_shared));
      ASSERT_TRUE(fresh.action(*x, target, time, u_fresh));
      EXPECT_EQ(u_shared, u_fresh) << "time " << time;
      EXPECT_EQ(shared.predicted_distance(), fresh.predicted_distance());
    }
  }
}

// A linearisation saved at one state and loaded after another's (as the
// planner keeps one per node) steers as linearising there again does: the
// same actions and predictions, bit for bit.
TEST(Steering, ASavedLinearisationSteersAsAFreshOne) {
  FastState s;
  const VecX start = testing::on_manifold(s.manifold, testing::five_bar_start_q(), VecX::Zero(s.model.nq()));
  LinearisedSteering steering(s.model, s.metric);
  ASSERT_TRUE(steering.linearise(s.x));
  std::vector<double> saved(steering.linearisation_size());
  steering.save_linearisation(saved.data());
  ASSERT_TRUE(steering.linearise(start));  // another state's in between
  steering.load_linearisation(s.x, saved.data());
  std::mt19937 rng(13);
  int differing = 0;
  for (double time : {0.1, 0.05, -0.025}) {
    const VecX target = predicted(s, 2.0 * testing::random_action(s.model, rng), time);
    LinearisedSteering fresh(s.model, s.metric);
    VecX u_loaded, u_fresh, u_start;
    ASSERT_TRUE(steering.action(target, time, u_loaded));
    ASSERT_TRUE(fresh.action(s.x, target, time, u_fresh));
    EXPECT_EQ(u_loaded, u_fresh) << "time " << time;
    EXPECT_EQ(steering.predicted_distance(), fresh.predicted_distance());
    // The state matters: from the start the same target asks for another action.
    ASSERT_TRUE(fresh.action(start, target, time, u_start));
    differing += (u_start - u_fresh).norm() > 1e-6;
  }
  EXPECT_GT(differing, 0);
}

}  // namespace
}  // namespace kinoatlas
