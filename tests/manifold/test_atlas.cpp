// Charts and the atlas: tangent bases, psi/phi round trips, sampling on X.
#include "test_support.hpp"
#include "../../src/manifold/redundant_half_planes.hpp"

#include <kinoatlas/manifold/atlas.hpp>

#include <random>
#include <Eigen/QR>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>

namespace kinoatlas {
namespace {

struct FiveBarManifold : ::testing::Test {
  Model model = testing::shipped_model("five_bar");
  StateManifold manifold{model, {true, 0.054}};
  ChartWorkspace work{manifold};

  VecX start() { return testing::on_manifold(manifold, testing::five_bar_start_q(), VecX::Zero(5)); }
  VecX goal() { return testing::on_manifold(manifold, testing::five_bar_goal_q(), testing::five_bar_goal_v()); }
};

TEST_F(FiveBarManifold, TangentBasisIsOrthonormalNullSpace) {
  for (const VecX& x : {start(), goal()}) {
    MatX basis;
    tangent_basis(manifold, x, work, basis);
    ASSERT_EQ(basis.rows(), 11);
    ASSERT_EQ(basis.cols(), 4);
    EXPECT_LT((basis.transpose() * basis - MatX::Identity(4, 4)).norm(), 1e-12);
    manifold.jacobian(x, work.manifold);
    const Chart chart(manifold, x, basis, 1.0);
    EXPECT_LT((work.manifold.f_x * chart.to_ambient()).norm(), 1e-12);
    EXPECT_LT((chart.to_chart() * chart.to_ambient() - MatX::Identity(4, 4)).norm(), 1e-12);
  }
}

TEST_F(FiveBarManifold, PsiOfPhiIsIdentityInTheChartRegion) {
  for (const VecX& centre : {start(), goal()}) {
    Atlas atlas(manifold, {});
    const int c = atlas.add_chart(centre, work);
    Rng rng(5);
    VecX x, y, back;
    int checked = 0;
    for (int trial = 0; trial < 300; ++trial) {
      if (!atlas.sample_state(rng, x, work)) continue;  // outside the validity region
      atlas.chart(c).phi(x, y);
      ASSERT_TRUE(atlas.chart(c).psi(manifold, y, back, work));
      EXPECT_LT((back - x).norm(), 1e-10);
      ++checked;
    }
    // At the fast goal state the manifold curves within a fraction of the
    // radius, so fewer samples fall inside the error bound there.
    EXPECT_GE(checked, 15);
  }
}

TEST_F(FiveBarManifold, AtlasSamplesLieOnTheManifold) {
  Atlas atlas(manifold, {});
  atlas.add_chart(start(), work);
  atlas.add_chart(goal(), work);
  Rng rng(6);
  VecX x;
  for (int trial = 0; trial < 100; ++trial) {
    if (!atlas.sample_state(rng, x, work)) continue;
    manifold.residual(x, work.manifold);
    EXPECT_LT(work.manifold.f.norm(), 1e-10);
  }
}

TEST_F(FiveBarManifold, NeighbouringChartsShareABisectingHalfPlane) {
  Atlas atlas(manifold, {});
  const int a = atlas.add_chart(start(), work);
  // A nearby state: psi of a small step in the first chart.
  VecX y = VecX::Zero(4);
  y[0] = 1.0;
  VecX x;
  ASSERT_TRUE(atlas.chart(a).psi(manifold, y, x, work));
  const int b = atlas.add_chart(x, work);
  ASSERT_EQ(atlas.chart(a).neighbours(), std::vector<int>{b});
  ASSERT_EQ(atlas.chart(b).neighbours(), std::vector<int>{a});
  // Each centre lies inside its own polytope and outside the other's.
  VecX ya, yb;
  atlas.chart(a).phi(atlas.chart(b).center(), ya);
  EXPECT_FALSE(atlas.chart(a).inside_polytope(ya));
  EXPECT_TRUE(atlas.chart(a).inside_polytope(VecX::Zero(4)));
  atlas.chart(b).phi(atlas.chart(a).center(), yb);
  EXPECT_FALSE(atlas.chart(b).inside_polytope(yb));
  // The plane bisects the centres: normal phi_a(c_b), offset |phi_a(c_b)|^2 / 2.
  ASSERT_EQ(atlas.chart(a).half_plane_count(), 1);
  EXPECT_EQ(VecX(atlas.chart(a).half_plane_normal(0)), ya);
  EXPECT_DOUBLE_EQ(atlas.chart(a).half_plane_offset(0), 0.5 * ya.squaredNorm());
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(atlas.chart(a).half_plane_normal(0).data()) % 16, 0u);
  // A chart far away is not linked.
  const int c = atlas.add_chart(goal(), work);
  EXPECT_TRUE(atlas.chart(c).neighbours().empty());
}

TEST_F(FiveBarManifold, CoversRespectsRadiusAndError) {
  AtlasSettings settings;
  settings.chart_radius = 0.5;
  Atlas atlas(manifold, settings);
  const int c = atlas.add_chart(start(), work);
  VecX y = VecX::Zero(4), x, yy;
  y[1] = 0.4;
  ASSERT_TRUE(atlas.chart(c).psi(manifold, y, x, work));
  EXPECT_TRUE(atlas.covers(c, x, yy));
  y[1] = 0.6;
  ASSERT_TRUE(atlas.chart(c).psi(manifold, y, x, work));
  EXPECT_FALSE(atlas.covers(c, x, yy));  // beyond the radius
}

// A chart of a dense atlas keeps only the half-planes that bound its
// polytope, yet the polytope is the one all bisectors make: checked against
// every pair of charts that add_chart links, at points of the box around
// the sampling ball.
TEST_F(FiveBarManifold, DroppedHalfPlanesLeaveEveryPolytopeAsAllBisectorsMakeIt) {
  const AtlasSettings settings;
  Atlas atlas(manifold, settings);
  const int first = atlas.add_chart(start(), work);
  // 300 charts centred at psi of |y_j| <= 1 in the first chart: each is
  // linked with most of the others.
  Rng rng(11);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  VecX x, y(4);
  while (atlas.size() < 300) {
    for (int k = 0; k < 4; ++k) y[k] = coordinate(rng);
    if (atlas.chart(first).psi(manifold, y, x, work)) atlas.add_chart(x, work);
  }
  // add_chart links a later chart j with an earlier i when their scaled
  // centres are within two radii and phi_i(c_j) within two radii.
  const VecX& scale = manifold.scale();
  std::vector<std::vector<VecX>> bisectors(atlas.size());  // normals; offsets are |n|^2 / 2
  for (int j = 0; j < atlas.size(); ++j)
    for (int i = 0; i < j; ++i) {
      const Chart &a = atlas.chart(i), &b = atlas.chart(j);
      a.phi(b.center(), y);
      if (scale.cwiseProduct(a.center() - b.center()).norm() > 2.0 * settings.chart_radius ||
          y.norm() >= 2.0 * settings.chart_radius)
        continue;
      bisectors[i].push_back(y);
      b.phi(a.center(), y);
      bisectors[j].push_back(y);
    }
  std::uniform_real_distribution<double> in_box(-settings.sampling_radius, settings.sampling_radius);
  int all = 0, kept = 0, inside = 0, outside = 0;
  for (int c = 0; c < atlas.size(); ++c) {
    all += static_cast<int>(bisectors[c].size());
    kept += atlas.chart(c).half_plane_count();
    for (int trial = 0; trial < 200; ++trial) {
      for (int k = 0; k < 4; ++k) y[k] = in_box(rng);
      double worst = -1e300;  // the largest excess over a bisector
      for (const VecX& n : bisectors[c]) worst = std::max(worst, n.dot(y) - 0.5 * n.squaredNorm());
      if (std::abs(worst) < 1e-9) continue;  // on a boundary: too close to call
      EXPECT_EQ(atlas.chart(c).inside_polytope(y), worst < 0.0) << "chart " << c;
      (worst < 0.0 ? inside : outside) += 1;
    }
  }
  EXPECT_LT(kept, all / 2) << "most bisectors are redundant in a dense atlas";
  EXPECT_GT(inside, 500);
  EXPECT_GT(outside, 500);
}

// The square |y_j| <= 1 with half-planes behind it (|y_j| <= 2, y_0 + y_1
// <= 3) and one that cuts a corner (y_0 + y_1 <= 1.5): within the box
// |y_j| <= 4 the polytope is bounded by the square's four sides and the cut.
TEST(BoundingHalfPlanes, OfASquareWithHalfPlanesBehindItAndACorner) {
  const std::vector<double> normals = {1, 0, -1, 0, 0, 1, 0, -1, 1, 0, 0, -1, 1, 1, 1, 1};
  const std::vector<double> offsets = {1, 1, 1, 1, 2, 2, 3, 1.5};
  EXPECT_EQ(bounding_half_planes(normals.data(), 2, offsets, 2, 4.0),
            (std::vector<bool>{true, true, true, true, false, false, false, true}));
  // The box |y_j| <= 0.5 lies inside every half-plane: none is needed.
  EXPECT_EQ(bounding_half_planes(normals.data(), 2, offsets, 2, 0.5), std::vector<bool>(8, false));
  // A half-plane through the centre (offset 0, no dual point): every one kept.
  std::vector<double> through = offsets;
  through[5] = 0.0;
  EXPECT_EQ(bounding_half_planes(normals.data(), 2, through, 2, 4.0), std::vector<bool>(8, true));
}

TEST(TangentAngle, OfKnownSubspaces) {
  MatX a = MatX::Zero(3, 1), b = MatX::Zero(3, 1);
  a(0, 0) = 1.0;
  b(0, 0) = std::cos(0.3);
  b(1, 0) = std::sin(0.3);
  EXPECT_NEAR(tangent_angle(a, b), 0.3, 1e-12);
  EXPECT_NEAR(tangent_angle(a, a), 0.0, 1e-7);
}

// The Cholesky test agrees with the SVD's angle on random subspaces (of the
// five-bar's dimensions, 4 in 11) on both sides of the threshold.
TEST(TangentAngle, WithinAgreesWithTheAngle) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random_basis = [&](const MatX& near, double spread) {
    MatX m = near + spread * MatX::NullaryExpr(11, 4, [&] { return normal(rng); });
    return MatX(Eigen::HouseholderQR<MatX>(m).householderQ() * MatX::Identity(11, 4));
  };
  int within = 0, beyond = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const MatX a = random_basis(MatX::Zero(11, 4), 1.0);
    const MatX b = random_basis(a, 0.05 * (trial % 20));
    const double angle = tangent_angle(a, b);
    for (double threshold : {0.1, 0.5, 1.0, 2.0}) {
      if (std::abs(angle - threshold) < 1e-9) continue;  // too close to call
      EXPECT_EQ(tangent_angle_within(a, b, threshold), angle <= threshold) << angle << " " << threshold;
      (angle <= threshold ? within : beyond) += 1;
    }
  }
  EXPECT_GT(within, 200);
  EXPECT_GT(beyond, 200);
}

}  // namespace
}  // namespace kinoatlas
