// The planar 3-RRR (models/three_rrr.yaml, docs/THREE_RRR.md): a mechanism of
// two loops, checked against hand geometry, the closed form of its forward
// singularity, virtual work, and a plan that passes the check.
#include "test_support.hpp"

#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/planner.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

namespace kinoatlas {
namespace {

// The design values of docs/THREE_RRR.md.
constexpr double kBaseRadius = 0.4, kPlatformRadius = 0.1, kProximal = 0.3, kDistal = 0.3;
constexpr std::array<double, 3> kCornerAngle = {std::numbers::pi / 2, 7 * std::numbers::pi / 6,
                                                11 * std::numbers::pi / 6};

Vec2 direction(double angle) { return {std::cos(angle), std::sin(angle)}; }

// Leg i's elbow B and platform corner C, by plane geometry: the joint angles
// are relative, so the absolute direction of a link is the sum along the leg.
struct Leg {
  Vec2 elbow, corner;
  double platform_angle;  // the platform's orientation reached through this leg
};
Leg leg(const VecX& q, int i) {
  const Vec2 anchor = kBaseRadius * direction(kCornerAngle[i]);
  const double proximal = q[3 * i], distal = proximal + q[3 * i + 1];
  const Vec2 elbow = anchor + kProximal * direction(proximal);
  return {elbow, elbow + kDistal * direction(distal), distal + q[3 * i + 2]};
}

// The joint angles that put the platform at (centre, angle), every elbow
// negative: each leg's elbow is where the circles about its anchor and
// its platform corner meet.
VecX inverse_kinematics(const Vec2& centre, double angle) {
  VecX q(9);
  for (int i = 0; i < 3; ++i) {
    const Vec2 anchor = kBaseRadius * direction(kCornerAngle[i]);
    const Vec2 corner = centre + kPlatformRadius * direction(angle + kCornerAngle[i]);
    const Vec2 reach = corner - anchor;
    const double r = reach.norm();
    const double proximal = std::atan2(reach.y(), reach.x()) +
                            std::acos((kProximal * kProximal + r * r - kDistal * kDistal) / (2 * kProximal * r));
    const Vec2 distal = corner - anchor - kProximal * direction(proximal);
    const double distal_angle = std::atan2(distal.y(), distal.x());
    q.segment<3>(3 * i) << proximal, distal_angle - proximal, angle - distal_angle;
  }
  for (double& angle_i : q) angle_i = std::remainder(angle_i, 2 * std::numbers::pi);
  return q;
}

Problem move() { return testing::shipped_problem("three_rrr_move"); }

TEST(ThreeRrr, HasTwoLoopsAndThreeDegreesOfFreedom) {
  const Model model = testing::shipped_model("three_rrr");
  EXPECT_EQ(model.nq(), 9);
  EXPECT_EQ(model.loops.size(), 2u);
  EXPECT_EQ(model.ne(), 6);
  EXPECT_EQ(model.na(), 3);
  EXPECT_EQ(model.dof(), 3);
}

// The problem's states reach the platform poses its comment gives, through
// every leg: corners on the platform triangle, one orientation.
TEST(ThreeRrr, ProblemStatesAreTheDocumentedPlatformPoses) {
  const Problem p = move();
  const struct {
    VecX q;
    Vec2 centre;
    double angle;
  } poses[] = {{p.start_q, {-0.15, 0.0}, -0.3}, {p.goal_q, {0.15, 0.05}, 0.3}};
  for (const auto& pose : poses) {
    EXPECT_LT((inverse_kinematics(pose.centre, pose.angle) - pose.q).norm(), 1e-9);
    for (int i = 0; i < 3; ++i) {
      const Leg l = leg(pose.q, i);
      const Vec2 corner = pose.centre + kPlatformRadius * direction(pose.angle + kCornerAngle[i]);
      EXPECT_LT((l.corner - corner).norm(), 1e-9) << "leg " << i;
      EXPECT_NEAR(std::remainder(l.platform_angle - pose.angle, 2 * std::numbers::pi), 0.0, 1e-9);
      EXPECT_LT(pose.q[3 * i + 1], 0.0);  // the working mode: every elbow negative
    }
  }
  EXPECT_TRUE(p.start_v.isZero() && p.goal_v.isZero());
}

// Motors locked, the platform can still move exactly when the three distal
// links' lines meet in one point (or are parallel): det(Phi_r) is the
// determinant of their line coordinates (-d_y, d_x, B x d), d = C - B.
TEST(ThreeRrr, SingularityFunctionIsTheConcurrencyOfTheDistalLines) {
  const Model model = testing::shipped_model("three_rrr");
  DynamicsData data(model);
  std::mt19937 rng(41);
  const auto concurrency = [](const VecX& q) {
    Eigen::Matrix3d lines;
    for (int i = 0; i < 3; ++i) {
      const Leg l = leg(q, i);
      const Vec2 d = l.corner - l.elbow;
      lines.row(i) << -d.y(), d.x(), l.elbow.x() * d.y() - l.elbow.y() * d.x();
    }
    return lines.determinant();
  };
  for (int trial = 0; trial < 20; ++trial) {
    const VecX q = testing::random_configuration(model, testing::seed_configuration(model), rng);
    EXPECT_NEAR(singularity_function(model, q, data), concurrency(q), 1e-9) << "trial " << trial;
  }
  // Turning the platform clockwise about the centre crosses the singularity
  // (near -0.77 rad): both sides agree too.
  int negative = 0;
  for (int k = 0; k <= 12; ++k) {
    const double angle = -0.1 * k;
    const VecX q = inverse_kinematics({0.0, 0.0}, angle);
    const double s = singularity_function(model, q, data);
    EXPECT_NEAR(s, concurrency(q), 1e-9) << "angle " << angle;
    negative += s < 0;
  }
  EXPECT_EQ(negative, 5);  // -0.8 ... -1.2
}

// At rest the motors hold the weight: for every motion v the constraints
// allow, u . v_actuated = dV/dq . v (virtual work), with V by finite
// differences; and the holding torques are within the 8 N m limits.
TEST(ThreeRrr, HoldingTorquesDoTheVirtualWorkOfGravity) {
  const Problem p = move();
  const Model& model = p.model;
  DynamicsData data(model);
  std::mt19937 rng(42);
  for (const VecX& q : {p.start_q, p.goal_q}) {
    const VecX u = inverse_dynamics(model, q, VecX::Zero(9), VecX::Zero(9), data);
    for (int trial = 0; trial < 5; ++trial) {
      const VecX v = testing::random_tangent_velocity(model, q, rng);
      const double eps = 1e-6;
      const double dv =
          (potential_energy(model, q + eps * v, data) - potential_energy(model, q - eps * v, data)) / (2 * eps);
      double work = 0.0;
      for (int k = 0; k < model.na(); ++k) work += u[k] * v[model.actuated[k]];
      EXPECT_NEAR(work, dv, 1e-6 * (1 + std::abs(dv)));
    }
    for (int k = 0; k < model.na(); ++k) EXPECT_LT(std::abs(u[k]), model.joints[model.actuated[k]].effort_limit);
  }
}

#ifndef KINOATLAS_TEST_SANITIZED  // one plan takes minutes under the sanitizers
TEST(ThreeRrr, MoveIsPlannedAndPassesTheCheck) {
  Problem p = move();
  p.planner.seed = 9;          // among the quickest of seeds 1-10
  p.planner.time_limit = 1e4;  // deterministic: the search's outcome, not the build's speed
  const PlanResult result = plan(p);
  ASSERT_EQ(result.status, PlanStatus::solved) << result.message;
  const CheckReport report = check_trajectory(p, result.trajectory);
  EXPECT_TRUE(report.passed()) << format_report(report, p);
  EXPECT_FALSE(report.det_sign_changes);
  EXPECT_GE(report.min_abs_det_resimulated, p.avoidance.margin);
  ASSERT_TRUE(result.gap_closing);
  EXPECT_TRUE(result.gap_closing->closed);
}
#endif

}  // namespace
}  // namespace kinoatlas
