// The 6-UPS Gough-Stewart platform (models/gough_stewart.yaml) against the
// derived checks of its reference task (docs/REFERENCE_TASKS.md): leg
// lengths and rates from the platform's pose and twist in closed form, the
// joint states from the legs by forward kinematics (the state estimator),
// the figures from the library's spatial kinematics and dynamics.
#include "test_support.hpp"

#include <kinoatlas/execution/simulated_robot.hpp>
#include <kinoatlas/execution/state_estimator.hpp>
#include <kinoatlas/execution/tracking.hpp>
#include <kinoatlas/model/closure.hpp>
#include <kinoatlas/model/closure_rows.hpp>
#include <kinoatlas/model/constraint_projection.hpp>
#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/model/spatial_kinematics.hpp>
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/planner.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

namespace kinoatlas {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

struct Pose {
  Vec3 p, velocity, omega;
  double roll, pitch, yaw;  // degrees, R = Rz Ry Rx
  Mat3 rotation() const {
    return (Eigen::AngleAxisd(yaw * kDeg, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch * kDeg, Vec3::UnitY()) *
            Eigen::AngleAxisd(roll * kDeg, Vec3::UnitX()))
        .toRotationMatrix();
  }
};

const Pose kHome{{0, 0, 0.70}, Vec3::Zero(), Vec3::Zero(), 0, 0, 0};
const Pose kGoal{{0.10, 0.05, 0.78}, {0.3, 0, 0.2}, {1.0, 0, 0}, 12, -8, 20};

Vec3 base_joint(int i) {
  const double b = std::array{-15, 15, 105, 135, 225, 255}[i] * kDeg;
  return 0.5 * Vec3(std::cos(b), std::sin(b), 0);
}
Vec3 platform_joint(int i) {
  const double a = std::array{-45, 45, 75, 165, 195, 285}[i] * kDeg;
  return 0.3 * Vec3(std::cos(a), std::sin(a), 0);
}

// Leg lengths and rates of a pose and twist, in closed form.
void legs(const Pose& x, VecX& l, VecX& rate) {
  l.resize(6);
  rate.resize(6);
  for (int i = 0; i < 6; ++i) {
    const Vec3 arm = x.rotation() * platform_joint(i), leg = x.p + arm - base_joint(i);
    l[i] = leg.norm();
    rate[i] = leg.normalized().dot(x.velocity + x.omega.cross(arm));
  }
}

struct Platform {
  Model model = testing::shipped_model("gough_stewart");
  VecX home = VecX::Zero(model.nq());
  Platform() {
    VecX l, rate;
    legs(kHome, l, rate);
    for (int i = 0; i < 6; ++i) home[model.actuated[i]] = l[i];
    select_closure_rows(model, home);
  }
  // The joint state at a pose and twist: forward kinematics from the legs.
  void state(const Pose& x, VecX& q, VecX& v) const {
    VecX l, rate;
    legs(x, l, rate);
    ActuatorStateEstimator estimator(model);
    estimator.reset(home);
    EXPECT_EQ(estimator.estimate(l, rate), EstimateStatus::ok);
    q = estimator.q();
    v = estimator.v();
  }
  SpatialPathKinematics platform_pose(const VecX& q, const VecX* v) const {
    SpatialPathKinematics walk(model);
    walk_spatial_path(model, model.link_paths[model.link_index("platform")], Vec3::Zero(), q, v, walk);
    return walk;
  }
};
const Platform& platform() {
  static const Platform p;
  return p;
}

TEST(GoughStewart, HomeIsAssembledAtTheReferenceLegLengths) {
  const Platform& g = platform();
  EXPECT_EQ(g.model.nq(), 36);
  EXPECT_EQ(g.model.ne(), 30);
  EXPECT_EQ(g.model.actuated_names(), (std::vector<std::string>{"l0", "l1", "l2", "l3", "l4", "l5"}));
  ClosureData closure(g.model);
  EXPECT_LT(loop_position_residual(g.model, g.home, closure), 1e-12);
  for (int a = 0; a < 6; ++a) EXPECT_NEAR(g.home[g.model.actuated[a]], 0.755110839, 1e-9);
  const SpatialPathKinematics walk = g.platform_pose(g.home, nullptr);
  EXPECT_LT((walk.point - kHome.p).norm(), 1e-12);
  EXPECT_LT((walk.rotation - Mat3::Identity()).norm(), 1e-12);
}

// The tilt's states are given as the platform's pose and twist
// (end_effector with orientation): solved for the joints, they are the
// states the closed-form legs give through forward kinematics.
TEST(GoughStewart, TiltStatesFromThePlatformsPoseAreTheLegs) {
  const Problem problem = testing::shipped_problem("gough_stewart_tilt");
  for (const auto& [pose, q, v] :
       {std::tuple{kHome, problem.start_q, problem.start_v}, std::tuple{kGoal, problem.goal_q, problem.goal_v}}) {
    VecX expected_q, expected_v;
    platform().state(pose, expected_q, expected_v);
    EXPECT_LT((q - expected_q).norm(), 1e-12);
    EXPECT_LT((v - expected_v).norm(), 1e-11);
    const SpatialPathKinematics walk = platform().platform_pose(q, &v);
    EXPECT_LT((walk.rotation - pose.rotation()).norm(), 1e-12);
    EXPECT_LT((walk.angular_rate - pose.omega).norm(), 1e-11);
  }
}

TEST(GoughStewart, EnergiesAtStartAndGoal) {
  const Platform& g = platform();
  DynamicsData data(g.model);
  EXPECT_NEAR(kinetic_energy(g.model, g.home, VecX::Zero(36), data), 0.0, 1e-12);
  EXPECT_NEAR(potential_energy(g.model, g.home, data), 100.149623, 1e-6);
  VecX q, v;
  g.state(kGoal, q, v);
  const SpatialPathKinematics walk = g.platform_pose(q, &v);
  EXPECT_LT((walk.point - kGoal.p).norm(), 1e-10);
  EXPECT_LT((walk.rotation - kGoal.rotation()).norm(), 1e-10);
  EXPECT_LT((walk.point_rate - kGoal.velocity).norm(), 1e-9);
  EXPECT_LT((walk.angular_rate - kGoal.omega).norm(), 1e-9);
  EXPECT_NEAR(kinetic_energy(g.model, q, v, data), 1.000932, 1e-6);
  EXPECT_NEAR(potential_energy(g.model, q, data), 110.275508, 1e-6);
  const std::array<double, 6> l{0.775740599, 0.911643054, 0.884614295, 0.839596223, 0.789805692, 0.887291892};
  const std::array<double, 6> rate{0.036935036, 0.333740763, 0.549036077, 0.201288582, 0.125902255, 0.123080080};
  for (int a = 0; a < 6; ++a) {
    EXPECT_NEAR(q[g.model.actuated[a]], l[a], 1e-9);
    EXPECT_NEAR(v[g.model.actuated[a]], rate[a], 1e-9);
  }
}

TEST(GoughStewart, HoldingForcesAtStartAndGoal) {
  const Platform& g = platform();
  DynamicsData data(g.model);
  const VecX zero = VecX::Zero(36);
  const VecX start = inverse_dynamics(g.model, g.home, zero, zero, data);
  for (int a = 0; a < 6; ++a) EXPECT_NEAR(start[a], 23.314633, 1e-6);
  VecX q, v;
  g.state(kGoal, q, v);
  const VecX goal = inverse_dynamics(g.model, q, zero, zero, data);
  const std::array<double, 6> f{57.588966, 13.820615, 20.869377, 23.611094, 35.676802, -17.301097};
  for (int a = 0; a < 6; ++a) EXPECT_NEAR(goal[a], f[a], 1e-6);
}

TEST(GoughStewart, AccelerationsAtRest) {
  const Platform& g = platform();
  DynamicsData data(g.model);
  const VecX zero = VecX::Zero(36);
  VecX u = VecX::Zero(6);
  const VecX falling = forward_dynamics(g.model, g.home, zero, u, data);
  // The platform falls straight down at 10.025876 m/s^2: each leg shortens at u_i . a.
  for (int i = 0; i < 6; ++i) {
    const Vec3 leg = (kHome.p + platform_joint(i) - base_joint(i)).normalized();
    EXPECT_NEAR(falling[g.model.actuated[i]], leg.z() * -10.025876, 1e-6);
  }
  u[0] = 100;
  const VecX pushed = forward_dynamics(g.model, g.home, zero, u, data);
  const std::array<double, 6> ddl{21.551710, -3.214071, -12.583233, -22.732957, -12.583233, 13.660904};
  for (int a = 0; a < 6; ++a) EXPECT_NEAR(pushed[g.model.actuated[a]], ddl[a], 1e-5 * std::abs(ddl[a]) + 1e-6);
}

// The reference's s: the determinant of the map from the platform's twist
// to the leg rates, row i = [u_i, (R p_i x u_i) / 0.3].
double reference_s(const Pose& x) {
  Eigen::Matrix<double, 6, 6> m;
  for (int i = 0; i < 6; ++i) {
    const Vec3 arm = x.rotation() * platform_joint(i), u = (x.p + arm - base_joint(i)).normalized();
    m.row(i) << u.transpose(), (arm.cross(u) / 0.3).transpose();
  }
  return m.determinant();
}

// With the model's singularity factor, det(Phi_r) = -0.3^3 s prod_i l_i^2
// cos(b_i) cos(t_i) (b_i the universal joint's second angle, t_i the
// spherical joint's), the singularity function is the reference's s.
std::vector<Pose> test_poses() {
  std::vector<Pose> poses{kHome, kGoal};
  for (double yaw : {20.0, 40.0, 60.0, 80.0, 89.0}) poses.push_back({kHome.p, Vec3::Zero(), Vec3::Zero(), 0, 0, yaw});
  poses.push_back({{-0.05, 0.08, 0.62}, Vec3::Zero(), Vec3::Zero(), -10, 15, -30});
  return poses;
}

TEST(GoughStewart, SingularityFunctionIsTheReferencesS) {
  const Platform& g = platform();
  DynamicsData data(g.model);
  EXPECT_NEAR(reference_s(kHome), -1.561147, 1e-6);
  EXPECT_NEAR(reference_s(kGoal), -0.925700, 1e-6);
  for (const Pose& x : test_poses()) {
    VecX q, v;
    g.state(x, q, v);
    EXPECT_NEAR(singularity_function(g.model, q, data), reference_s(x), 1e-9) << "yaw " << x.yaw;
    double factor = -std::pow(0.3, 3);
    for (int i = 0; i < 6; ++i) {
      const std::string leg = std::to_string(i);
      factor *= std::pow(q[g.model.joint_index("l" + leg)], 2) * std::cos(q[g.model.joint_index("base" + leg + "_2")]) *
                std::cos(q[g.model.joint_index("top" + leg + "_2")]);
    }
    compute_closure(g.model, q, nullptr, ClosureOrder::jacobian, data.closure);
    unactuated_columns(g.model, data.closure.phi_q, data.phi_r);
    EXPECT_NEAR(data.phi_r.determinant(), factor * reference_s(x), 1e-9 * std::abs(factor)) << "yaw " << x.yaw;
  }
}

// Its gradient against central differences along the motion: ds/dt = grad s . v.
TEST(GoughStewart, SingularityGradientIsTheFiniteDifferenceOfS) {
  const Platform& g = platform();
  DynamicsData data(g.model);
  for (const Pose& x : {kGoal, Pose{{-0.05, 0.08, 0.62}, {0.2, -0.1, 0.3}, {0.4, -0.6, 0.9}, -10, 15, -30}}) {
    VecX q, v;
    g.state(x, q, v);
    const double s = singularity_gradient(g.model, q, data);
    const double rate = data.det_gradient.dot(v);
    const double h = 1e-6;
    const VecX qa = q + h * v, qb = q - h * v;
    const double fd = (singularity_function(g.model, qa, data) - singularity_function(g.model, qb, data)) / (2 * h);
    EXPECT_NEAR(rate, fd, 1e-6 * (1 + std::abs(fd)));
    EXPECT_NEAR(s, reference_s(x), 1e-9);
    // The integrator's db/dt takes d/dt log|s| from d/dt(Phi_q) (Jacobi's
    // formula, less the factor's rate): the same rate.
    compute_mass_and_bias(g.model, q, v, data, ClosureOrder::jacobian_rate);
    EXPECT_NEAR(singularity_log_rate(g.model, data), rate / s, 1e-9 * (1 + std::abs(rate / s)));
  }
}

// The reference tilt plans on the 12-dimensional manifold, passes check,
// and is tracked and replayed open loop on MuJoCo (its spherical joints as
// three hinges).
TEST(GoughStewart, TiltPlansPassesCheckAndIsTrackedOnMuJoCo) {
#ifdef KINOATLAS_TEST_SANITIZED
  GTEST_SKIP() << "seconds of planning in Release, minutes under the sanitizers";
#endif
  Problem problem = testing::shipped_problem("gough_stewart_tilt");
  problem.planner.seed = 8;
  problem.planner.time_limit = 1e5;  // the same plan in every build
  const PlanResult r = plan(problem);
  ASSERT_TRUE(r.solved()) << r.message;
  const CheckReport report = check_trajectory(problem, r.trajectory);
  EXPECT_TRUE(report.passed()) << format_report(report, problem);
  EXPECT_GE(report.min_abs_det_samples, 0.2);  // the reference's |s| >= 0.2
#ifdef KINOATLAS_TEST_MUJOCO
  const auto robot = make_simulated_robot("mujoco", problem.model);
  const TrackingResult tracked = track(problem.model, r.trajectory, *robot, {});
  ASSERT_TRUE(tracked.completed()) << tracked.report.message;
  EXPECT_LT(tracked.report.max_error, 1e-5);  // m, every leg
  // Open loop, the platform amplifies the plan's integration error about
  // e^(4.6 t); with the problem's 5 ms steps it stays within the
  // millimetre of the reference task (about 2 mm with 10 ms steps).
  const auto open_loop = make_simulated_robot("mujoco", problem.model);
  TrackingSettings replay;
  replay.feedback = false;
  const TrackingResult replayed = track(problem.model, r.trajectory, *open_loop, replay);
  ASSERT_TRUE(replayed.completed()) << replayed.report.message;
  EXPECT_LT(replayed.report.max_end_effector_error, 1e-3);  // m, the platform
#endif
}

}  // namespace
}  // namespace kinoatlas
