// The Delta robot (models/delta.yaml) against the derived checks of
// docs/REFERENCE_TASKS.md, "The Delta pick-and-place": the states come from the Delta's
// own inverse kinematics (test_support), the figures from the library's
// spatial kinematics and dynamics.
#include "test_support.hpp"

#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/execution/simulated_robot.hpp>
#include <kinoatlas/execution/tracking.hpp>
#include <kinoatlas/model/closure_rows.hpp>
#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/planner.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace kinoatlas {
namespace {

using testing::delta_configuration;
using testing::delta_rates;

struct ReferenceState {
  Vec3 p, velocity;
  std::array<double, 3> theta, rate;
  double s, kinetic, potential;
  std::array<double, 3> holding;
};

const ReferenceState kStart{testing::delta_start_position(),
                            testing::delta_start_velocity(),
                            {0.735758263, 1.017162483, 0.402658937},
                            {-0.600895597, 0.238731212, 0.333815087},
                            -0.686992,
                            0.144288,
                            -13.343730,
                            {-2.656396, -0.703285, -4.259947}};
const ReferenceState kGoal{testing::delta_goal_position(),
                           Vec3::Zero(),
                           {0.739367293, 0.468334147, 0.975212175},
                           {0.0, 0.0, 0.0},
                           -0.687165,
                           0.0,
                           -13.588605,
                           {-2.649129, -4.014053, -1.037869}};

Vec3 outward(int k) {
  const double alpha = (-90.0 + 120.0 * k) * std::numbers::pi / 180.0;
  return {std::cos(alpha), std::sin(alpha), 0.0};
}

Vec3 elbow(const VecX& q, int k) {
  const Vec3 u = outward(k);
  return 0.3 * u + 0.5 * (std::cos(q[5 * k]) * u - std::sin(q[5 * k]) * Vec3::UnitZ());
}

// Leg k's unit forearm direction from its angles: R(a, theta + e1) R(u, e2)
// applied to the forearm's -z at q = 0 (test_support's inverse kinematics
// runs this backwards).
Vec3 forearm(const VecX& q, int k) {
  const Vec3 u = outward(k), a = Vec3::UnitZ().cross(u);
  const double phi = q[5 * k] + q[5 * k + 1], e2 = q[5 * k + 2];
  return -std::cos(e2) * (std::cos(phi) * Vec3::UnitZ() + std::sin(phi) * u) + std::sin(e2) * a;
}

// The reference's forward-singularity value s = det[n0; n1; n2].
double forearm_determinant(const VecX& q) {
  Mat3 n;
  for (int k = 0; k < 3; ++k) n.row(k) = forearm(q, k).transpose();
  return n.determinant();
}

Vec3 platform_centre(const VecX& q) { return elbow(q, 0) + forearm(q, 0) - 0.1 * outward(0); }

Problem pick_and_place() { return testing::shipped_problem("delta_pick_place"); }

TEST(Delta, HasTwoLoopsOfSixIndependentRowsAndThreeFreedoms) {
  Model model = testing::shipped_model("delta");
  EXPECT_TRUE(model.spatial);
  EXPECT_EQ(model.nq(), 15);           // 3 motors, 6 universal joints of 2 coordinates
  EXPECT_EQ(model.links.size(), 14u);  // base, 7 links, 6 crosses
  EXPECT_EQ(model.loops.size(), 2u);
  const ClosureRank rank = select_closure_rows(model, delta_configuration(kStart.p));
  EXPECT_EQ(rank.rows, 12);
  EXPECT_EQ(rank.kept, 12);
  EXPECT_EQ(model.ne(), 12);
  EXPECT_EQ(model.dof(), 3);
  EXPECT_EQ(model.actuated_names(), (std::vector<std::string>{"theta0", "theta1", "theta2"}));
  EXPECT_EQ(model.joints[1].name, "elbow0_1");
  EXPECT_EQ(model.joints[2].name, "elbow0_2");
}

TEST(Delta, ReferenceStatesCloseTheLoopsWithTheReferenceAnglesAndRates) {
  const Model model = testing::shipped_model("delta");
  ClosureData data(model);
  for (const ReferenceState& state : {kStart, kGoal}) {
    const VecX q = delta_configuration(state.p), v = delta_rates(state.p, state.velocity);
    compute_closure(model, q, &v, ClosureOrder::velocity, data);
    EXPECT_LT(data.phi.norm(), 1e-12);
    EXPECT_LT((data.phi_q * v).norm(), 1e-8);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(q[5 * k], state.theta[k], 1e-8) << "theta" << k;
      EXPECT_NEAR(v[5 * k], state.rate[k], 1e-7) << "rate of theta" << k;
    }
  }
  // The reference's elbows at the start.
  const VecX q = delta_configuration(kStart.p);
  EXPECT_LT((elbow(q, 0) - Vec3(0.0, -0.670661, -0.335575)).norm(), 2e-6);
  EXPECT_LT((elbow(q, 1) - Vec3(0.487478, 0.281445, -0.425310)).norm(), 2e-6);
  EXPECT_LT((elbow(q, 2) - Vec3(-0.658189, 0.380006, -0.195933)).norm(), 2e-6);
}

// The platform is where the library's walk puts it, through every leg.
TEST(Delta, EveryLegPutsThePlatformAtTheInverseKinematicsPosition) {
  const Model model = testing::shipped_model("delta");
  SpatialPathKinematics walk(model);
  const int platform = model.link_index("platform");
  const Vec3 p(0.1, -0.2, -1.2);
  walk_spatial_path(model, model.link_paths[platform], Vec3::Zero(), delta_configuration(p), nullptr, walk);
  EXPECT_LT((walk.point - p).norm(), 1e-12);
  EXPECT_LT((walk.rotation - Mat3::Identity()).norm(), 1e-12);  // it only translates
}

TEST(Delta, EnergiesAreTheReferenceOnes) {
  const Model model = testing::shipped_model("delta");
  DynamicsData data(model);
  for (const ReferenceState& state : {kStart, kGoal}) {
    const VecX q = delta_configuration(state.p), v = delta_rates(state.p, state.velocity);
    EXPECT_NEAR(kinetic_energy(model, q, v, data), state.kinetic, 1e-6);
    EXPECT_NEAR(potential_energy(model, q, data), state.potential, 1e-6);
  }
}

TEST(Delta, HoldingTorquesAreTheReferenceOnes) {
  Model model = testing::shipped_model("delta");
  for (const ReferenceState& state : {kStart, kGoal}) {
    const VecX q = delta_configuration(state.p), rest = VecX::Zero(model.nq());
    DynamicsData data(model);
    const VecX u = inverse_dynamics(model, q, rest, rest, data);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(u[k], state.holding[k], 1e-6) << "motor " << k;
  }
}

// With the motors off at the start pose, at rest: Lagrange's equations in
// the three motor angles give these accelerations (the reference).
TEST(Delta, AccelerationsAtRestWithoutTorqueAreTheReferenceOnes) {
  const Model model = testing::shipped_model("delta");
  DynamicsData data(model);
  const VecX q = delta_configuration(kStart.p);
  const VecX ddq = forward_dynamics(model, q, VecX::Zero(15), VecX::Zero(3), data);
  EXPECT_NEAR(ddq[0], 16.21536, 1e-5);
  EXPECT_NEAR(ddq[5], 13.96796, 1e-5);
  EXPECT_NEAR(ddq[10], 18.52597, 1e-5);
}

TEST(Delta, PickAndPlaceStatesAreTheReferencePositions) {
  const Problem p = pick_and_place();
  EXPECT_EQ(p.model.ne(), 12);  // all rows independent at the start
  EXPECT_LT((p.start_q - delta_configuration(kStart.p)).norm(), 1e-12);
  EXPECT_LT((p.start_v - delta_rates(kStart.p, kStart.velocity)).norm(), 1e-9);
  EXPECT_LT((p.goal_q - delta_configuration(kGoal.p)).norm(), 1e-12);
  EXPECT_EQ(p.goal_v, VecX::Zero(15));
  EXPECT_LT((platform_centre(p.start_q) - kStart.p).norm(), 1e-12);
  EXPECT_NEAR(forearm_determinant(p.start_q), kStart.s, 1e-6);
  EXPECT_NEAR(forearm_determinant(p.goal_q), kGoal.s, 1e-6);
}

// The loudspeaker's bottom is 0.05 above belt 1 at the start and 0.025
// above the box's floor at the goal (the reference's heights), nothing
// closer: FCL on the platform placed by the spatial walk.
TEST(Delta, ClearancesAtStartAndGoalAreTheReferenceHeights) {
  const Problem p = pick_and_place();
  CollisionChecker checker(p.model, p.obstacles, p.collisions);
  const Clearance start = checker.distance(p.start_q);
  EXPECT_NEAR(start.distance, 0.05, 1e-9);
  EXPECT_EQ(checker.pair_label(start.pair), "link 'platform' and obstacle 'belt1'");
  const Clearance goal = checker.distance(p.goal_q);
  EXPECT_NEAR(goal.distance, 0.025, 1e-9);
  EXPECT_EQ(checker.pair_label(goal.pair), "link 'platform' and obstacle 'box_floor'");
}

// The margin's reasoning (docs/DELTA.md): det(Phi_r) = c s with c of one sign
// and |c| < 1 wherever the platform can go with the motors in their limits,
// so |det(Phi_r)| >= 0.1 keeps |s| >= 0.1.
TEST(Delta, SingularityFunctionIsAMultipleOfTheForearmDeterminant) {
  const Model model = testing::shipped_model("delta");
  DynamicsData data(model);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> across(-0.6, 0.6), down(-1.5, -0.6);
  double least = INFINITY, most = -INFINITY;
  int reachable = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const Vec3 p(across(rng), across(rng), down(rng));
    const VecX q = delta_configuration(p);
    bool within = q.allFinite();
    for (int k = 0; within && k < 3; ++k)
      within = q[5 * k] >= *model.joints[5 * k].lower && q[5 * k] <= *model.joints[5 * k].upper;
    if (!within) continue;
    ++reachable;
    EXPECT_LT((platform_centre(q) - p).norm(), 1e-9);
    const double ratio = singularity_function(model, q, data) / forearm_determinant(q);
    least = std::min(least, ratio);
    most = std::max(most, ratio);
  }
  EXPECT_GT(reachable, 1000);
  EXPECT_GT(least, -1.0);  // measured: [-0.908, -0.353]
  EXPECT_LT(most, -0.3);
}

#ifndef KINOATLAS_TEST_SANITIZED  // a plan takes minutes under the sanitizers
TEST(Delta, PickAndPlaceIsPlannedOverTheWallsAndPassesTheCheck) {
  Problem p = pick_and_place();
  p.planner.seed = 4;          // a plan of about 25 nodes
  p.planner.time_limit = 1e4;  // deterministic: the search's outcome, not the build's speed
  const PlanResult result = plan(p);
  ASSERT_EQ(result.status, PlanStatus::solved) << result.message;
  const CheckReport report = check_trajectory(p, result.trajectory);
  EXPECT_TRUE(report.passed()) << format_report(report, p);
  EXPECT_FALSE(report.det_sign_changes);
  EXPECT_GE(report.min_clearance_resimulated, p.collisions.clearance - 1e-4);
  // Independently of the library: every sample keeps the reference's
  // |s| >= 0.1 on one side, and the loudspeaker (0.17 x 0.17 in x and y,
  // 0.035 off the centre in y, its bottom 0.25 below the centre; the
  // platform never turns) keeps the clearance from each of the box's walls
  // (the problem's box_wall_* obstacles): the distance between the two
  // axis-aligned boxes (per axis the gap, or 0 where they overlap; above
  // the wall's top, or beside it). The goal is in the box, so the load
  // passes over one.
  struct Wall {
    double x0, x1, y0, y1, top;
  };
  std::vector<Wall> walls;
  for (const Obstacle& o : p.obstacles) {
    if (o.name.rfind("box_wall", 0) != 0) continue;
    ASSERT_TRUE(o.shape.pose.linear().isIdentity(1e-12)) << o.name;  // axis-aligned boxes
    const Vec3 lo = o.shape.center() - 0.5 * o.shape.size, hi = o.shape.center() + 0.5 * o.shape.size;
    walls.push_back({lo.x(), hi.x(), lo.y(), hi.y(), hi.z()});
  }
  ASSERT_EQ(walls.size(), 4u);
  const double c = p.collisions.clearance;
  int over_a_wall = 0;
  for (const Sample& sample : result.trajectory.samples) {
    const double s = forearm_determinant(sample.q);
    EXPECT_LE(s, -0.1) << "t = " << sample.t;
    const Vec3 centre = platform_centre(sample.q);
    const double x = centre.x(), y = centre.y() + 0.035;
    for (const Wall& w : walls) {
      const double dx = std::max({0.0, w.x0 - (x + 0.085), (x - 0.085) - w.x1});
      const double dy = std::max({0.0, w.y0 - (y + 0.085), (y - 0.085) - w.y1});
      const double dz = std::max(0.0, (centre.z() - 0.25) - w.top);
      EXPECT_GE(std::sqrt(dx * dx + dy * dy + dz * dz), c - 1e-4) << "t = " << sample.t;
      if (dx == 0.0 && dy == 0.0) ++over_a_wall;
    }
  }
  EXPECT_GT(over_a_wall, 0);
  // Executed on both engines, with feedback and open loop, it is what the
  // robot does (measured: 1e-6 rad on ours, 1e-5 rad on MuJoCo).
  std::vector<std::string> engines{"kinoatlas"};
#ifdef KINOATLAS_TEST_MUJOCO
  engines.push_back("mujoco");
#endif
  for (const std::string& engine : engines) {
    const auto robot = make_simulated_robot(engine, p.model, p.obstacles, p.collisions);
    for (const bool feedback : {true, false}) {
      TrackingSettings settings;
      settings.feedback = feedback;
      const TrackingResult run = track(p.model, result.trajectory, *robot, settings);
      EXPECT_TRUE(run.completed()) << engine << ": " << run.report.message;
      EXPECT_LT(run.report.max_full_error, 1e-4) << engine << (feedback ? " track" : " replay");
      EXPECT_LT(run.report.max_loop_residual, 1e-4) << engine;
    }
  }
}
#endif

}  // namespace
}  // namespace kinoatlas
