// The motion trees against brute force: nearest nodes, children near a state
// or under an action.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace kinoatlas {
namespace {

// The throw's manifold and metric, for motion trees built by hand.
struct ThrowSpace {
  ThrowSpace() = default;
  ThrowSpace(const ThrowSpace&) = delete;  // the manifold and metric point into it
  const Problem p = testing::shipped_problem("five_bar_throw");
  const StateManifold manifold{p.model, p.avoidance};
  const StateMetric metric{manifold};

  // A state near the start: configuration spread and rate about `speed`.
  VecX random_state(std::mt19937& rng, double spread, double speed) const {
    const VecX q = testing::random_configuration(p.model, p.start_q, rng, spread);
    return manifold.compose(q, testing::random_tangent_velocity(p.model, q, rng, speed), 1.0);
  }
  // `tree` filled with n random states (spread 1.5, 8 rad/s), also into `states`.
  void fill(MotionTree& tree, int n, std::mt19937& rng, std::vector<VecX>& states) const {
    const VecX no_action = VecX::Zero(p.model.na());
    for (int i = 0; i < n; ++i) {
      states.push_back(random_state(rng, 1.5, 8.0));
      tree.add(states.back(), -1, i == 0 ? -1 : 0, no_action, 0.0);
    }
  }
};

TEST(MotionTree, NearestIsTheMetricsNearestNode) {
  const ThrowSpace space;
  const auto& [p, manifold, metric] = space;
  MotionTree tree(metric, +1, manifold.ambient_dim(), p.model.na());
  std::mt19937 rng(11);
  std::vector<VecX> states;
  space.fill(tree, 1500, rng, states);
  int misses = 0;
  for (int k = 0; k < 200; ++k) {
    const VecX target = space.random_state(rng, 1.5, 8.0);
    int best = 0;
    for (int i = 1; i < static_cast<int>(states.size()); ++i)
      if (metric.distance(states[i], target) < metric.distance(states[best], target)) best = i;
    const int found = tree.nearest(target);
    // The k-d tree ranks by the chord embedding, then re-ranks a few
    // candidates exactly: it may miss only by what the embedding distorts.
    if (found != best) {
      ++misses;
      EXPECT_LT(metric.distance(states[found], target), 1.05 * metric.distance(states[best], target));
    }
  }
  EXPECT_LE(misses, 4) << "nearest differs from brute force in " << misses << " of 200 queries";
}

// Past 10,000 nodes the search is approximate: the node found is within
// sqrt 2 of the nearest's distance, up to what the chord embedding distorts.
TEST(MotionTree, NearestInABigTreeIsWithinTheApproximationsBound) {
  const ThrowSpace space;
  const auto& [p, manifold, metric] = space;
  MotionTree tree(metric, +1, manifold.ambient_dim(), p.model.na());
  std::mt19937 rng(13);
  std::vector<VecX> states;
  space.fill(tree, 12000, rng, states);
  for (int k = 0; k < 100; ++k) {
    const VecX target = space.random_state(rng, 3.0, 16.0);
    double best = std::numeric_limits<double>::infinity();
    for (const VecX& s : states) best = std::min(best, metric.distance(s, target));
    EXPECT_LE(metric.distance(states[tree.nearest(target)], target), std::sqrt(2.0) * 1.05 * best) << k;
  }
}

// has_child_near against brute force over all nodes with that parent.
TEST(MotionTree, HasChildNearIsThatOfTheParentsOwnChildren) {
  const ThrowSpace space;
  const auto& [p, manifold, metric] = space;
  MotionTree tree(metric, -1, manifold.ambient_dim(), p.model.na());
  std::mt19937 rng(5);
  std::vector<VecX> states;
  std::vector<int> parents;
  const VecX no_action = VecX::Zero(p.model.na());
  for (int i = 0; i < 400; ++i) {
    const int parent = i == 0 ? -1 : std::uniform_int_distribution<int>(0, std::max(0, i / 8))(rng);
    // Every fifth node repeats an earlier one's state (a copy of a sibling or of a stranger).
    VecX x;
    if (i % 5 == 4) {
      x = states[std::uniform_int_distribution<int>(0, i - 1)(rng)];
    } else {
      x = space.random_state(rng, 0.3, 1.0);
    }
    states.push_back(x);
    parents.push_back(parent);
    ASSERT_EQ(tree.add(x, -1, parent, no_action, 0.0), i);
  }
  int near_found = 0;
  for (int k = 0; k < 2000; ++k) {
    const int node = std::uniform_int_distribution<int>(0, 399)(rng);
    const VecX& x = states[std::uniform_int_distribution<int>(0, 399)(rng)];
    const double distance = k % 2 ? 1e-6 : 0.5;
    bool brute = false;
    for (int c = 0; c < 400; ++c) brute = brute || (parents[c] == node && metric.distance(states[c], x) <= distance);
    EXPECT_EQ(tree.has_child_near(node, x, distance), brute) << "node " << node << ", query " << k;
    near_found += brute;
  }
  EXPECT_GT(near_found, 20);  // the queries also test the true case
}

// has_child_with_action against brute force: actions from a small set of
// saturated corners, so that siblings and strangers share them.
TEST(MotionTree, HasChildWithActionIsThatOfTheParentsOwnChildren) {
  const ThrowSpace space;
  const auto& [p, manifold, metric] = space;
  MotionTree tree(metric, +1, manifold.ambient_dim(), p.model.na());
  std::mt19937 rng(7);
  const VecX x = manifold.compose(p.start_q, p.start_v, 1.0);
  std::vector<VecX> actions;
  std::vector<int> parents;
  const int na = p.model.na();  // a structured binding is not captured (clang 14)
  const auto corner = [&] {
    VecX u(na);
    for (int i = 0; i < u.size(); ++i) u[i] = std::uniform_int_distribution<int>(0, 1)(rng) ? 15.0 : -15.0;
    return u;
  };
  for (int i = 0; i < 300; ++i) {
    const int parent = i == 0 ? -1 : std::uniform_int_distribution<int>(0, std::max(0, i / 6))(rng);
    actions.push_back(corner());
    parents.push_back(parent);
    ASSERT_EQ(tree.add(x, -1, parent, actions.back(), 0.1), i);
  }
  int found = 0;
  for (int k = 0; k < 1000; ++k) {
    const int node = std::uniform_int_distribution<int>(0, 299)(rng);
    VecX u = corner();
    if (k % 3 == 0) u[0] = std::nextafter(u[0], 0.0);  // exactly, not nearly
    bool brute = false;
    for (int c = 0; c < 300; ++c) brute = brute || (parents[c] == node && actions[c] == u);
    EXPECT_EQ(tree.has_child_with_action(node, u), brute) << "node " << node << ", query " << k;
    found += brute;
  }
  EXPECT_GT(found, 50);
}

}  // namespace
}  // namespace kinoatlas
