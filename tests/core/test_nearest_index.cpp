// The planner trees' nearest-point index against brute force, exact and
// approximate, at sizes on either side of its trees' merges.
#include "test_support.hpp"

#include <kinoatlas/core/nearest_index.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace kinoatlas {
namespace {

std::vector<int> brute_force_nearest(const std::vector<VecX>& points, const VecX& query, int k) {
  std::vector<std::pair<double, int>> by_distance;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) by_distance.emplace_back((points[i] - query).norm(), i);
  std::sort(by_distance.begin(), by_distance.end());
  std::vector<int> nearest;
  for (int j = 0; j < std::min<int>(k, static_cast<int>(by_distance.size())); ++j)
    nearest.push_back(by_distance[j].second);
  return nearest;
}

// Exact queries after every few points, from 1 to 3,000: the points in no
// tree yet, single trees and the merges of several (every 32 points a
// tree is built, and trees less than 8 times apart are merged).
TEST(NearestIndex, ExactNearestAgreesWithBruteForceAsItGrows) {
  std::mt19937 rng(3);
  const int dim = 4, n = 3000;
  NearestIndex index(dim);
  std::vector<VecX> points;
  std::vector<int> found;
  for (int i = 0; i < n; ++i) {
    points.push_back(testing::random_normal_point(dim, rng));
    ASSERT_EQ(index.add(points.back()), i);
    ASSERT_EQ(index.size(), i + 1);
    if (i % 7 != 0 && i < n - 1) continue;
    const VecX query = testing::random_normal_point(dim, rng, 1.5);
    index.nearest(query.data(), 5, found);
    ASSERT_EQ(found, brute_force_nearest(points, query, 5)) << "after " << i + 1 << " points";
  }
  EXPECT_TRUE(std::equal(points[1234].begin(), points[1234].end(), index.point(1234)));
  index.nearest(points[0].data(), 0, found);
  EXPECT_TRUE(found.empty());
  // Moved (as a tree that holds it is), it answers as before.
  const NearestIndex moved = std::move(index);
  const VecX query = VecX::Constant(dim, 0.3);
  moved.nearest(query.data(), 5, found);
  EXPECT_EQ(found, brute_force_nearest(points, query, 5));
}

// An approximate search finds points within sqrt(1 + eps) of the true
// nearest's distance (nanoflann's eps is on squared distances), and looks
// at fewer cells for it: far queries, as a planner's targets are.
TEST(NearestIndex, ApproximateNearestIsWithinItsBoundOfBruteForce) {
  std::mt19937 rng(5);
  const int dim = 6, n = 20000;
  NearestIndex index(dim);
  std::vector<VecX> points;
  for (int i = 0; i < n; ++i) {
    points.push_back(testing::random_normal_point(dim, rng));
    index.add(points.back());
  }
  std::vector<int> found;
  int differs = 0;
  for (const double eps : {0.5, 1.0, 3.0}) {
    for (int k = 0; k < 100; ++k) {
      const VecX query = testing::random_normal_point(dim, rng, 4.0);
      const int nearest = brute_force_nearest(points, query, 1)[0];
      index.nearest(query.data(), 1, found, eps);
      ASSERT_EQ(found.size(), 1u);
      const double d = (points[found[0]] - query).norm(), best = (points[nearest] - query).norm();
      EXPECT_LE(d, std::sqrt(1.0 + eps) * best * (1.0 + 1e-6)) << eps;
      differs += d > best;
    }
  }
  EXPECT_GT(differs, 0) << "never approximate: the bound above would test nothing";
}

}  // namespace
}  // namespace kinoatlas
