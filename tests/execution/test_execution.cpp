// From plan to motion: forward-kinematics state recovery, computed-torque
// tracking and MuJoCo as an independent simulator (docs/EXECUTION.md).
#include <kinoatlas/execution/simulated_robot.hpp>
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/planning/planner.hpp>
#include <kinoatlas/execution/state_estimator.hpp>
#include <kinoatlas/execution/tracking.hpp>
#include <kinoatlas/trajectory/simulate.hpp>
#include <kinoatlas/model/reachable_region.hpp>

#include "test_support.hpp"

#ifdef KINOATLAS_TEST_MUJOCO
#include "../../src/execution/mujoco_robot.hpp"
#include "../../src/execution/spherical_joint.hpp"
#endif

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace kinoatlas {
namespace {

VecX actuated_part(const Model& model, const VecX& x) {
  VecX a(model.na());
  for (int i = 0; i < model.na(); ++i) a[i] = x[model.actuated[i]];
  return a;
}

TEST(StateEstimator, RecoversTheFullStateAwayFromSingularities) {
  const Model model = testing::shipped_model("five_bar");
  ActuatorStateEstimator estimator(model);
  DynamicsData data(model);
  std::mt19937 rng(7);
  int tested = 0;
  for (int i = 0; i < 200 && tested < 50; ++i) {
    const VecX q = testing::random_configuration(model, testing::five_bar_start_q(), rng, 0.5);
    if (std::abs(singularity_function(model, q, data)) < 0.05) continue;  // keep away
    const VecX v = testing::random_tangent_velocity(model, q, rng);
    VecX previous = q;
    for (int r : model.unactuated) previous[r] += 0.05;  // the last estimate, a little off
    estimator.reset(previous);
    ASSERT_EQ(estimator.estimate(actuated_part(model, q), actuated_part(model, v)), EstimateStatus::ok);
    EXPECT_LT((estimator.q() - q).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((estimator.v() - v).cwiseAbs().maxCoeff(), 1e-9);
    ++tested;
  }
  EXPECT_EQ(tested, 50);
}

TEST(StateEstimator, ReportsFailureAtASingularity) {
  const Model model = testing::shipped_model("five_bar");
  DynamicsData data(model);
  VecX q = testing::five_bar_start_q();
  ASSERT_TRUE(project_to_singularity(model, q, data));  // the distal links aligned
  ActuatorStateEstimator estimator(model);
  estimator.reset(q);
  const EstimateStatus status = estimator.estimate(actuated_part(model, q), VecX::Zero(2));
  EXPECT_EQ(status, EstimateStatus::near_singularity);
  EXPECT_LT(std::abs(estimator.det()), 1e-6);
}

struct LiftPlan {
  Problem problem = testing::shipped_problem("four_bar_lift");
  Trajectory plan;
  LiftPlan() {
    problem.planner.seed = 3;
    problem.planner.effort_reserve = 0.2;  // planned for execution (docs/EXECUTION.md)
    // The same plan in every build: no wall-clock limit to cut the gap
    // closing short where the sanitizers make it slow.
    problem.planner.time_limit = 1e5;
    const PlanResult r = kinoatlas::plan(problem);
    EXPECT_EQ(r.status, PlanStatus::solved);
    EXPECT_TRUE(r.gap_closing && r.gap_closing->closed);  // tracked across a closed junction
    plan = r.trajectory;
  }
};
const LiftPlan& lift() {
  static const LiftPlan l;
  return l;
}

TEST(Tracking, ExactModelReproducesThePlan) {
  const LiftPlan& l = lift();
  const auto robot = make_simulated_robot("kinoatlas", l.problem.model);
  const TrackingResult r = track(l.problem.model, l.plan, *robot, {});
  ASSERT_TRUE(r.report.message.empty()) << r.report.message;
  EXPECT_LT(r.report.max_full_error, 1e-5);  // the plan's own integration accuracy
  EXPECT_NEAR(r.executed.samples.back().t, l.plan.samples.back().t, 1e-9);
  EXPECT_LT(r.report.max_effort_ratio, 1.001);  // the plan's own forces, at most at their limits
}

TEST(Tracking, TenPercentMassErrorStaysBoundedWhereOpenLoopDrifts) {
  const LiftPlan& l = lift();
  const auto robot = make_simulated_robot("kinoatlas", with_scaled_masses(l.problem.model, 1.1));
  TrackingSettings settings;
  settings.initial_error = 0.01;
  const TrackingResult closed = track(l.problem.model, l.plan, *robot, settings);
  ASSERT_TRUE(closed.report.message.empty()) << closed.report.message;
  EXPECT_LE(closed.report.max_error, 0.0101);  // never worse than the initial offset
  EXPECT_LT(closed.report.final_error, 2e-3);
  settings.feedback = false;
  const TrackingResult open = track(l.problem.model, l.plan, *robot, settings);
  EXPECT_GT(open.report.max_error, 10 * closed.report.max_error);
}

// The pendulum's tip (1 m from the pivot) replayed from an angle off by
// 0.05 rad: the tip's distance from its reference is the chord of the
// angle's error, 2 sin(e / 2), at every step, so at the largest error too.
TEST(Tracking, EndEffectorErrorIsTheChordOfThePendulumsAngleError) {
  const Model model = testing::shipped_model("pendulum");
  SimulationRequest request;
  request.q0 = VecX::Constant(1, 1.0);
  request.v0 = VecX::Zero(1);
  request.u = VecX::Constant(1, 0.5);
  request.duration = 1.0;
  const Trajectory swing = simulate(model, request).trajectory;
  const auto robot = make_simulated_robot("kinoatlas", model);
  TrackingSettings settings;
  settings.feedback = false;
  settings.initial_error = 0.05;
  const TrackingResult r = track(model, swing, *robot, settings);
  ASSERT_TRUE(r.completed()) << r.report.message;
  EXPECT_GT(r.report.max_error, 0.045);  // about the offset, open loop
  EXPECT_NEAR(r.report.max_end_effector_error, 2.0 * std::sin(r.report.max_error / 2.0), 1e-12);
}

TEST(Tracking, SensorNoiseIsSeededAndBounded) {
  const LiftPlan& l = lift();
  const auto robot = make_simulated_robot("kinoatlas", l.problem.model);
  TrackingSettings settings;
  settings.sensor_noise = 1e-4;
  const TrackingResult a = track(l.problem.model, l.plan, *robot, settings);
  const TrackingResult b = track(l.problem.model, l.plan, *robot, settings);
  EXPECT_EQ(a.executed.samples.back().q, b.executed.samples.back().q);
  EXPECT_LT(a.report.max_error, 1e-3);
}

#ifdef KINOATLAS_TEST_MUJOCO
// Ours and MuJoCo's physics from the same state under the same forces.
void compare_engines(const std::string& problem, const VecX& u, double duration, double q_tolerance,
                     double v_tolerance) {
  const Problem p = load_problem(testing::source_path(problem));
  const auto ours = make_simulated_robot("kinoatlas", p.model);
  const auto mujoco = make_simulated_robot("mujoco", p.model);
  ours->reset(p.start_q, p.start_v);
  mujoco->reset(p.start_q, p.start_v);
  VecX qa, va, qb, vb;
  for (int i = 0; i < static_cast<int>(std::lround(duration / 1e-3)); ++i) {
    ours->step(u, 1e-3);
    mujoco->step(u, 1e-3);
    EXPECT_LT(mujoco->loop_residual(), 1e-5);  // MuJoCo's soft loops stay closed
  }
  ours->state(qa, va);
  mujoco->state(qb, vb);
  EXPECT_LT((qa - qb).cwiseAbs().maxCoeff(), q_tolerance) << (qa - qb).transpose();
  EXPECT_LT((va - vb).cwiseAbs().maxCoeff(), v_tolerance) << (va - vb).transpose();
  // And the motion was not trivial.
  EXPECT_GT((qa - p.start_q).cwiseAbs().maxCoeff(), 0.05);
}

TEST(Mujoco, AgreesWithOurDynamicsOnAnUnactuatedSwing) {
  compare_engines("problems/five_bar_throw.yaml", VecX::Zero(2), 0.3, 2e-4, 2e-3);
}

TEST(Mujoco, AgreesWithOurDynamicsUnderConstantTorques) {
  compare_engines("problems/five_bar_throw.yaml", Vec2(5.0, -3.0), 0.3, 2e-4, 2e-3);
}

// In space: the Delta's cut hinges are pairs of connects, its universal
// joints hinges with a (nearly) massless cross between them. After 0.3 s
// the engines differ by 3e-6 rad (falling) and 3e-5 rad (driven), 3e-5 and
// 1e-3 rad/s: MuJoCo's soft loops and the inertia floors.
TEST(Mujoco, AgreesWithOurDynamicsOnTheDeltaFalling) {
  compare_engines("problems/delta_pick_place.yaml", VecX::Zero(3), 0.3, 3e-5, 3e-4);
}

TEST(Mujoco, AgreesWithOurDynamicsOnTheDeltaUnderConstantTorques) {
  compare_engines("problems/delta_pick_place.yaml", Vec3(-4.0, 2.0, 3.0), 0.3, 3e-4, 1e-2);
}
// A spherical joint's three angles from the relative orientation they
// give (either branch, any multiple of 2 pi, from a nearby guess), and its
// rate map against central differences of that orientation: dR/dt R^T is
// the angular velocity's cross-product matrix.
TEST(SphericalJoint, AnglesFromTheOrientationAndRatesFromItsDerivative) {
  const Model model = testing::shipped_model("gough_stewart");
  const std::vector<detail::SphericalJoint> balls = detail::spherical_joints(model);
  ASSERT_EQ(balls.size(), 6u);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-1.2, 1.2);
  for (const detail::SphericalJoint& b : balls)
    for (int trial = 0; trial < 20; ++trial) {
      VecX q = VecX::Zero(model.nq()), v = VecX::Zero(model.nq());
      for (int j : b.joints) q[j] = angle(rng) + (trial % 2 ? 2 * std::numbers::pi : 0.0), v[j] = angle(rng);
      const Mat3 r = detail::spherical_rotation(model, b, q);
      VecX guess = q;
      for (int j : b.joints) guess[j] += 0.1 * angle(rng);
      detail::set_spherical_angles(model, b, r, guess);
      EXPECT_LT((guess - q).cwiseAbs().maxCoeff(), 1e-12);
      const double h = 1e-6;
      const Mat3 rate =
          (detail::spherical_rotation(model, b, q + h * v) - detail::spherical_rotation(model, b, q - h * v)) /
          (2 * h) * r.transpose();
      Vec3 rates;
      for (int i = 0; i < 3; ++i) rates[i] = v[b.joints[i]];
      const Vec3 w = detail::spherical_rate_map(model, b, q) * rates;
      EXPECT_LT((Vec3(rate(2, 1), rate(0, 2), rate(1, 0)) - w).norm(), 1e-8);
    }
}

// The Gough-Stewart platform: MuJoCo simulates its spherical joints as
// balls, five of them cut (connects), without the cross links.
TEST(Mujoco, AgreesWithOurDynamicsOnTheGoughStewartPlatformFalling) {
  const Model model = testing::shipped_model("gough_stewart");
  const std::string xml = detail::mujoco_xml(model);
  auto count = [&](const std::string& text) {
    int n = 0;
    for (std::size_t at = xml.find(text); at != std::string::npos; at = xml.find(text, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("type=\"ball\""), 1);
  EXPECT_EQ(count("<connect"), 5);
  EXPECT_EQ(count("<body "), static_cast<int>(model.links.size()) - 1 - 12);  // no spherical crosses
  compare_engines("problems/gough_stewart_tilt.yaml", VecX::Zero(6), 0.3, 1e-5, 1e-4);
}

// A moving state set on MuJoCo is the state read back from it: the balls'
// quaternions and angular velocities (in the tree) and the cut spherical
// joints' angles and rates from their links (to the connects' softness).
TEST(Mujoco, SetsAndReadsTheGoughStewartPlatformsMovingState) {
  const Problem p = testing::shipped_problem("gough_stewart_tilt");
  const auto mujoco = make_simulated_robot("mujoco", p.model);
  mujoco->reset(p.goal_q, p.goal_v);
  VecX q, v;
  mujoco->state(q, v);
  EXPECT_LT((q - p.goal_q).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((v - p.goal_v).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(p.goal_v.cwiseAbs().maxCoeff(), 0.1);
}

// Damped spherical joints, in the tree and cut: MuJoCo's balls with the
// angles' damping applied as torques move as our three damped revolutes do,
// and unlike undamped ones.
TEST(Mujoco, DampedBallsMoveAsThreeDampedRevolutes) {
  const Problem p = testing::shipped_problem("gough_stewart_tilt");
  Model damped = p.model;
  for (const detail::SphericalJoint& b : detail::spherical_joints(damped))
    for (int j : b.joints) damped.joints[j].damping = 0.5;
  const auto run = [&](const Model& model, const std::string& engine) {
    const auto robot = make_simulated_robot(engine, model);
    robot->reset(p.goal_q, p.goal_v);
    for (int i = 0; i < 200; ++i) robot->step(VecX::Constant(6, 150.0), 1e-3);
    VecX q, v;
    robot->state(q, v);
    return std::pair{q, v};
  };
  const auto [qa, va] = run(damped, "kinoatlas");
  const auto [qb, vb] = run(damped, "mujoco");
  const auto [qc, vc] = run(p.model, "mujoco");
  // 6e-6 rad and 4e-5 rad/s apart after 0.2 s, the damping 14 rad/s.
  EXPECT_LT((qa - qb).cwiseAbs().maxCoeff(), 2e-5) << (qa - qb).transpose();
  EXPECT_LT((va - vb).cwiseAbs().maxCoeff(), 2e-4) << (va - vb).transpose();
  EXPECT_GT((vb - vc).cwiseAbs().maxCoeff(), 1.0);  // the damping mattered
}

// Leg 0's spherical joint written from the platform to the piston (its
// axes in reverse order): the ball in MuJoCo's tree is then walked from
// its child to its parent. A moving state of ours set on MuJoCo reads back.
TEST(Mujoco, SetsAndReadsABallWalkedFromItsChild) {
  std::string text = testing::read_text(testing::source_path("models/gough_stewart.yaml"));
  const std::string from =
      "  - {name: top0, type: spherical, axes: [[0.292117223797062, -0.9563825215681733, 0.0], "
      "[-0.8865821157681323, -0.2707974063575053, -0.3750212216797212], "
      "[-0.3586637416316286, -0.1095501581420627, 0.9270162260121716]],\n"
      "     parent: piston0, parent_point: [0.0, 0.0, 0.0], child: platform, child_point: p0,";
  const std::string to =
      "  - {name: top0, type: spherical, axes: [[-0.3586637416316286, -0.1095501581420627, 0.9270162260121716], "
      "[-0.8865821157681323, -0.2707974063575053, -0.3750212216797212], "
      "[0.292117223797062, -0.9563825215681733, 0.0]],\n"
      "     parent: platform, parent_point: p0, child: piston0, child_point: [0.0, 0.0, 0.0],";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), to);
  const Model model = parse_model(text, testing::source_path("models/gough_stewart_reversed.yaml"));
  // A moving state: ours after 0.2 s of falling from home.
  const auto ours = make_simulated_robot("kinoatlas", model);
  const VecX home = testing::shipped_problem("gough_stewart_tilt").start_q;
  ours->reset(home, VecX::Zero(model.nq()));
  for (int i = 0; i < 200; ++i) ours->step(VecX::Zero(6), 1e-3);
  VecX q0, v0, q, v;
  ours->state(q0, v0);
  const auto mujoco = make_simulated_robot("mujoco", model);
  mujoco->reset(q0, v0);
  mujoco->state(q, v);
  EXPECT_LT((q - q0).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((v - v0).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_GT(v0.cwiseAbs().maxCoeff(), 0.1);
}

// A spherical joint driven to its gimbal lock (a quarter turn of its second
// angle) has no rates: the engine says so instead of returning them.
TEST(Mujoco, GimbalLockOfABallIsANumericalError) {
  const Problem p = testing::shipped_problem("gough_stewart_tilt");
  const auto mujoco = make_simulated_robot("mujoco", p.model);
  VecX q = p.start_q, v;
  q[p.model.joint_index("top0_2")] = std::numbers::pi / 2;
  mujoco->reset(q, VecX::Zero(p.model.nq()));
  EXPECT_THROW(mujoco->state(q, v), NumericalError);
  mujoco->reset(p.start_q, VecX::Zero(p.model.nq()));
  EXPECT_NO_THROW(mujoco->state(q, v));
}

// Names from the model file never reach MuJoCo's XML or the temporary
// file's name: quotes, markup, a path, MuJoCo's own "world" all work.
TEST(Mujoco, AnyNameOfTheModelFileWorks) {
  Model model = testing::shipped_model("pendulum");
  model.name = "../../x\" <&>";
  model.links[1].name = "world";
  model.joints[0].name = "a\"/><joint name=\"b";
  const auto mujoco = make_simulated_robot("mujoco", model);
  const auto ours = make_simulated_robot("kinoatlas", model);
  for (SimulatedRobot* robot : {mujoco.get(), ours.get()}) {
    robot->reset(VecX::Constant(1, 1.0), VecX::Zero(1));
    for (int i = 0; i < 200; ++i) robot->step(VecX::Zero(1), 1e-3);
  }
  VecX qa, va, qb, vb;
  ours->state(qa, va);
  mujoco->state(qb, vb);
  EXPECT_LT(std::abs(qa[0] - qb[0]), 1e-4);
  EXPECT_GT(std::abs(qa[0] - 1.0), 0.05);  // it swung
}
#else
TEST(Mujoco, IsAnInputErrorWhenNotBuiltIn) {
  EXPECT_FALSE(engine_available("mujoco"));
  EXPECT_THROW(make_simulated_robot("mujoco", testing::shipped_model("five_bar")), InputError);
}
#endif

TEST(Engine, UnknownEngineIsAnInputError) {
  EXPECT_THROW(make_simulated_robot("bullet", testing::shipped_model("five_bar")), InputError);
}

}  // namespace
}  // namespace kinoatlas

namespace kinoatlas {
namespace {

// A pendulum's free fall that passes through a post: every engine reports
// the contact (as a failed execution), and without the post none.
TEST(Tracking, ContactWithAnObstacleFailsTheExecution) {
  Model model = testing::shipped_model("pendulum");
  model.links[model.link_index("rod")].shapes = {sphere(Vec3(0, -1, 0), 0.05)};
  SimulationRequest request;
  request.q0 = VecX::Constant(1, 1.5);
  request.v0 = VecX::Zero(1);
  request.u = VecX::Zero(1);
  request.duration = 1.2;
  const Trajectory fall = simulate(model, request).trajectory;
  // The bob swings through the bottom (0, -1) at about 0.55 s.
  const std::vector<Obstacle> post{{"post", cylinder(Vec3(-0.5, -std::sqrt(0.75), 0), Vec3::UnitZ(), 0.02, 1.0)}};
  std::vector<std::string> engines{"kinoatlas"};
#ifdef KINOATLAS_TEST_MUJOCO
  engines.push_back("mujoco");
#endif
  for (const std::string& engine : engines) {
    const auto robot = make_simulated_robot(engine, model, post);
    const TrackingResult hit = track(model, fall, *robot, {});
    EXPECT_TRUE(hit.report.contact) << engine;
    EXPECT_NE(hit.report.message.find("link 'rod' and obstacle 'post' touch"), std::string::npos) << hit.report.message;
    // The bob reaches the post (x = -0.5 - 0.07 for the two radii) after the bottom.
    EXPECT_GT(hit.executed.duration(), 0.6) << engine;
    EXPECT_LT(hit.executed.duration(), 1.2) << engine;
    const auto free = make_simulated_robot(engine, model);
    const TrackingResult clear = track(model, fall, *free, {});
    EXPECT_TRUE(clear.completed()) << engine << ": " << clear.report.message;
  }
}

}  // namespace
}  // namespace kinoatlas
