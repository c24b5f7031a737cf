// The radius queries of the atlas' k-d tree index against brute force.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace kinoatlas {
namespace {

TEST(PointIndex, WithinAgreesWithBruteForce) {
  std::mt19937 rng(3);
  const int dim = 4, n = 3000;
  PointIndex index(dim);
  std::vector<VecX> points;
  for (int i = 0; i < n; ++i) {
    points.push_back(testing::random_normal_point(dim, rng));
    EXPECT_EQ(index.add(points.back()), i);
  }
  std::vector<int> found;
  for (int k = 0; k < 100; ++k) {
    const VecX query = testing::random_normal_point(dim, rng);
    std::vector<std::pair<double, int>> by_distance;
    for (int i = 0; i < n; ++i) by_distance.emplace_back((points[i] - query).norm(), i);
    std::sort(by_distance.begin(), by_distance.end());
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

}  // namespace
}  // namespace kinoatlas
