// The k-d tree index against brute force, exact and approximate.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace kinoatlas {
namespace {

TEST(PointIndex, NearestAndWithinAgreeWithBruteForce) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  const int dim = 4, n = 3000;
  PointIndex index(dim);
  std::vector<VecX> points;
  for (int i = 0; i < n; ++i) {
    points.push_back(VecX::NullaryExpr(dim, [&](Eigen::Index) { return normal(rng); }));
    EXPECT_EQ(index.add(points.back()), i);
  }
  std::vector<int> found;
  for (int k = 0; k < 100; ++k) {
    const VecX query = VecX::NullaryExpr(dim, [&](Eigen::Index) { return normal(rng); });
    std::vector<std::pair<double, int>> by_distance;
    for (int i = 0; i < n; ++i) by_distance.emplace_back((points[i] - query).norm(), i);
    std::sort(by_distance.begin(), by_distance.end());
    index.nearest(query.data(), 5, found);
    ASSERT_EQ(found.size(), 5u);
    for (int j = 0; j < 5; ++j) EXPECT_EQ(found[j], by_distance[j].second);
    const double radius = 0.8;
    index.within(query.data(), radius, found);
    std::sort(found.begin(), found.end());
    std::vector<int> inside;
    for (const auto& [d, i] : by_distance)
      if (d <= radius) inside.push_back(i);
    std::sort(inside.begin(), inside.end());
    EXPECT_EQ(found, inside);
  }
}

// An approximate search finds points within sqrt(1 + eps) of the true k
// nearest's distances (nanoflann's eps is on squared distances), and looks
// at fewer cells for it: far queries, as a planner's targets are.
TEST(PointIndex, ApproximateNearestIsWithinItsBoundOfBruteForce) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  const int dim = 6, n = 20000;
  PointIndex index(dim);
  std::vector<VecX> points;
  for (int i = 0; i < n; ++i) {
    points.push_back(VecX::NullaryExpr(dim, [&](Eigen::Index) { return normal(rng); }));
    index.add(points.back());
  }
  std::vector<int> found;
  int differs = 0;
  for (const double eps : {0.5, 1.0, 3.0}) {
    for (int k = 0; k < 100; ++k) {
      const VecX query = VecX::NullaryExpr(dim, [&](Eigen::Index) { return 4.0 * normal(rng); });
      double nearest = std::numeric_limits<double>::infinity();
      for (const VecX& point : points) nearest = std::min(nearest, (point - query).norm());
      index.nearest(query.data(), 1, found, eps);
      ASSERT_EQ(found.size(), 1u);
      const double d = (points[found[0]] - query).norm();
      EXPECT_LE(d, std::sqrt(1.0 + eps) * nearest * (1.0 + 1e-6)) << eps;
      differs += d > nearest;
    }
  }
  EXPECT_GT(differs, 0) << "never approximate: the bound above would test nothing";
}

}  // namespace
}  // namespace kinoatlas
