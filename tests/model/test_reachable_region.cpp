// ReachableRegion and forward-singularity loci (workspace.hpp).
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/model/constraint_projection.hpp>
#include <kinoatlas/model/reachable_region.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace kinoatlas {
namespace {

using testing::shipped_model;

ReachableRegionSettings small_settings() {
  ReachableRegionSettings s;
  s.configuration_samples = 60000;
  s.singularity_samples = 8000;
  return s;
}

const ReachableRegion& five_bar_workspace() {
  static const ReachableRegion ws = compute_reachable_region(shipped_model("five_bar"), small_settings());
  return ws;
}

TEST(WorkingMode, FiveBarModesAreTheElbowSigns) {
  const Model model = shipped_model("five_bar");
  ASSERT_EQ(working_mode_count(model), 4);
  VecX q = testing::five_bar_start_q();  // q2 = 0.467, q4 = 0.339: both positive
  EXPECT_EQ(working_mode(model, q), 3);
  EXPECT_EQ(working_mode_label(model, 3), "q2+ q4+");
  q[1] = -0.4;
  EXPECT_EQ(working_mode(model, q), 2);
  EXPECT_EQ(working_mode_label(model, 2), "q2- q4+");
  q[3] = 2.0 * M_PI - 0.2;  // wraps to -0.2
  EXPECT_EQ(working_mode(model, q), 0);
}

TEST(WorkingMode, ModelWithoutModeCoordinatesHasOneMode) {
  const Model model = shipped_model("four_bar");
  EXPECT_EQ(working_mode_count(model), 1);
  EXPECT_EQ(working_mode_label(model, 0), "all");
  EXPECT_EQ(working_mode(model, testing::four_bar_start_q()), 0);
}

TEST(ReachableRegion, FiveBarLociAreSingularReachableAndInTheirMode) {
  const Model model = shipped_model("five_bar");
  const ReachableRegion& ws = five_bar_workspace();
  ASSERT_EQ(ws.loci.size(), 4u);
  ClosureData closure(model);
  PathKinematics walk(model);
  for (const SingularityLocus& locus : ws.loci) {
    SCOPED_TRACE(locus.label);
    ASSERT_GT(locus.points.size(), 100u);
    ASSERT_EQ(locus.points.size(), locus.configurations.size());
    for (std::size_t i = 0; i < locus.points.size(); ++i) {
      const VecX& q = locus.configurations[i];
      EXPECT_LT(position_residual(model, q, closure), 1e-9);  // the loop closes: reachable
      EXPECT_LT(std::abs(std::sin(q[2])), 1e-6);              // det(Phi_r) = -0.81 sin q3
      EXPECT_EQ(working_mode(model, q), locus.mode);
      EXPECT_LT((end_effector_position(model, q, walk) - locus.points[i]).norm(), 1e-12);
      // Independently: the distal links are aligned, so the elbows A and B
      // are 0 (folded) or l3 + l4 = 1.8 m (stretched) apart.
      const Vec2 a = link_point_position(model, 1, Vec3(1.14, 0.0, 0.0), q, walk);
      const Vec2 b = link_point_position(model, 4, Vec3::Zero(), q, walk);
      const double ab = (a - b).norm();
      EXPECT_LT(std::min(ab, std::abs(ab - 1.8)), 1e-6);
    }
  }
}

// Share of a's points farther than `distance` from every point of b.
double share_apart(const SingularityLocus& a, const SingularityLocus& b, double distance) {
  int apart = 0;
  for (const Vec2& p : a.points) {
    double nearest = 1e9;
    for (const Vec2& r : b.points) nearest = std::min(nearest, (p - r).norm());
    if (nearest > distance) ++apart;
  }
  return static_cast<double>(apart) / a.points.size();
}

TEST(ReachableRegion, LocusChangesWithTheWorkingMode) {
  const ReachableRegion& ws = five_bar_workspace();
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      if (a != b) {
        EXPECT_GT(share_apart(ws.loci[a], ws.loci[b], 0.05), 0.3) << a << " vs " << b;
      }
}

TEST(ReachableRegion, ReachedRegionMatchesTheLinkLengths) {
  const Model model = shipped_model("five_bar");
  const ReachableRegion& ws = five_bar_workspace();
  PathKinematics walk(model);
  auto reached = [&](const Vec2& p) {
    const Eigen::Vector2i c = ((p - ws.origin) / ws.cell).array().floor().cast<int>();
    return ws.reached_at(c.x(), c.y());
  };
  EXPECT_TRUE(reached(end_effector_position(model, testing::five_bar_start_q(), walk)));
  EXPECT_TRUE(reached(end_effector_position(model, testing::five_bar_goal_q(), walk)));
  // Q is within L2 + L3 = 2.04 m of J1 (0.6472, 0) and of J5 (0, 0), and
  // farther than L2 - L3 = 0.24 m from both.
  const Vec2 j1(0.6472, 0.0), j5(0.0, 0.0);
  for (int row = 0; row < ws.rows; ++row)
    for (int col = 0; col < ws.columns; ++col) {
      if (!ws.reached_at(col, row)) continue;
      const Vec2 c = ws.cell_centre(col, row);
      const double slack = ws.cell;  // a cell is reached when any of its points is
      EXPECT_LT((c - j1).norm(), 2.04 + slack);
      EXPECT_LT((c - j5).norm(), 2.04 + slack);
      EXPECT_GT((c - j1).norm(), 0.24 - slack);
      EXPECT_GT((c - j5).norm(), 0.24 - slack);
    }
  EXPECT_FALSE(reached({0.3235, 2.2}));  // 2.2 m from both base joints
  EXPECT_FALSE(reached(j1));             // inside the 0.24 m hole
}

TEST(ReachableRegion, DeterministicForASeed) {
  const Model model = shipped_model("five_bar");
  ReachableRegionSettings s;
  s.configuration_samples = 5000;
  s.singularity_samples = 1000;
  const ReachableRegion a = compute_reachable_region(model, s), b = compute_reachable_region(model, s);
  EXPECT_EQ(a.reached, b.reached);
  for (int m = 0; m < 4; ++m) ASSERT_EQ(a.loci[m].points, b.loci[m].points);
}

TEST(ReachableRegion, OpenChainHasNoSingularityLocus) {
  const Model model = shipped_model("pendulum");
  ReachableRegionSettings s;
  s.configuration_samples = 5000;
  const ReachableRegion ws = compute_reachable_region(model, s);
  ASSERT_EQ(ws.loci.size(), 1u);
  EXPECT_TRUE(ws.loci[0].points.empty());
}

TEST(ReachableRegion, ModelWithoutEndEffectorIsAnInputError) {
  Model model = shipped_model("five_bar");
  model.end_effector.reset();
  EXPECT_THROW(compute_reachable_region(model, small_settings()), InputError);
}

TEST(Singularity, ProjectionLandsOnDetZero) {
  const Model model = shipped_model("five_bar");
  DynamicsData data(model);
  std::mt19937 rng(4);
  for (int i = 0; i < 20; ++i) {
    VecX q = testing::random_configuration(model, testing::five_bar_start_q(), rng, 1.0);
    ASSERT_TRUE(project_to_singularity(model, q, data));
    EXPECT_LT(std::abs(singularity_function(model, q, data)), 1e-12);
  }
}

}  // namespace
}  // namespace kinoatlas
