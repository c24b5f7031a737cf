// States given in task space (docs/PROBLEM_FORMAT.md, "States in task
// space"): the loader's joint states against the references' own, and one
// test per kind of refusal (file, line and field named; exit 2).
#include "test_support.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/model/kinematics.hpp>
#include <kinoatlas/model/task_space_state.hpp>
#include <kinoatlas/planning/problem_io.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace kinoatlas {
namespace {

std::string numbers(const VecX& x) {
  std::string text = "[";
  for (int i = 0; i < x.size(); ++i) text += fmt::format("{}{:.17g}", i ? ", " : "", x[i]);
  return text + "]";
}

// Writes `text` as a problem beside the shipped ones' models and returns its path.
std::string write_problem(const std::string& name, const std::string& text) {
  const std::string path = testing::test_dir() + "/" + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

// The shipped problem with its state `key` ("start" or "goal", up to the
// next top-level key) replaced by `state`.
std::string with_state(const std::string& problem, const std::string& key, const std::string& state) {
  std::string text = testing::read_text(testing::source_path("problems/" + problem + ".yaml"));
  text.replace(text.find("model: ../"), 10, "model: " + testing::source_path("") + "/");
  const auto from = text.find(key + ":");
  auto to = text.find('\n', from);
  while (to + 1 < text.size() && (text[to + 1] == ' ' || text[to + 1] == '\n')) to = text.find('\n', to + 1);
  return text.replace(from, to + 1 - from, state);
}
std::string with_start(const std::string& problem, const std::string& start) {
  return with_state(problem, "start", start);
}

// The reference five-bar's Q from its relative angles (five_bar_throw.md):
// J1 + L2 e(phi2) + L3 e(phi3), e(phi) = (cos phi, -sin phi).
Vec2 five_bar_q_point(const VecX& q) {
  auto e = [](double phi) { return Vec2(std::cos(phi), -std::sin(phi)); };
  return Vec2(0.6472, 0.0) + 1.14 * e(q[0]) + 0.9 * e(q[0] + q[1]);
}

TEST(TaskSpaceStates, FiveBarThrowFromTheWeightsPositionAndVelocity) {
  const VecX q = testing::five_bar_goal_q(), v = testing::five_bar_goal_v();
  const Vec2 position = five_bar_q_point(q);
  const VecX guess = q + VecX::Constant(5, 0.05);
  const std::string start =
      fmt::format("start:\n  end_effector: {{position: [{:.17g}, {:.17g}], velocity: [-9.5, 2.0]}}\n  q: {}\n",
                  position.x(), position.y(), numbers(guess));
  const Problem p = load_problem(write_problem("five_bar_task_space", with_start("five_bar_throw", start)));
  // The reference's angles close the loop to about 4e-9 (kStateTolerance's
  // note), the task-space solution to 1e-12.
  EXPECT_LT((p.start_q - q).norm(), 5e-8);
  EXPECT_LT((p.start_v - v).norm(), 1e-6);
}

TEST(TaskSpaceStates, PrintedStatesLoadBackAsTheSame) {
  const std::string path = testing::source_path("problems/delta_pick_place.yaml");
  const std::string out = testing::test_dir() + "/delta_states.txt";
  ASSERT_EQ(testing::run_cli("problem " + path + " --print-states > " + out), 0);
  std::string printed = testing::read_text(out);
  printed = printed.substr(printed.find("start:"));
  std::string text = testing::read_text(path);
  text.replace(text.find("model: ../"), 10, "model: " + testing::source_path("") + "/");
  const auto from = text.find("start:"), to = text.find("goal_tolerance:");
  text.replace(from, to - from, printed + "\n");
  const Problem joint_space = load_problem(write_problem("delta_joint_space", text));
  const Problem task_space = load_problem(path);
  // Equal but for the last bits that moving onto the manifold may change.
  EXPECT_LT((joint_space.start_q - task_space.start_q).norm(), 1e-14);
  EXPECT_LT((joint_space.start_v - task_space.start_v).norm(), 1e-13);
  EXPECT_LT((joint_space.goal_q - task_space.goal_q).norm(), 1e-14);
}

// The problem with its state `key` replaced by `state` is refused: one
// line naming the file, the state's second line and `field`; exit 2.
void expect_refused_state(const std::string& problem, const std::string& key, const std::string& state,
                          const std::string& field, const std::string& message) {
  // One file per test and state: ctest runs them in parallel.
  const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::string path = write_problem("refused_" + name + "_" + key, with_state(problem, key, state));
  std::string err;
  EXPECT_EQ(testing::run_cli("problem " + path, &err), 2) << err;
  // the state's end_effector is on the line after "start:" or "goal:"
  const std::string text = testing::read_text(path);
  const auto key_line = std::count(text.begin(), text.begin() + static_cast<long>(text.find(key + ":")), '\n') + 1;
  EXPECT_NE(err.find(path + ":" + std::to_string(key_line + 1) + ": " + field + ": "), std::string::npos) << err;
  EXPECT_NE(err.find(message), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}
void expect_refused(const std::string& problem, const std::string& start, const std::string& field,
                    const std::string& message) {
  expect_refused_state(problem, "start", start, field, message);
}

TEST(TaskSpaceStates, OutOfReachIsRefusedWithTheResidual) {
  expect_refused("delta_pick_place", "start:\n  end_effector: {position: [0.0, 0.0, -3.0]}\n",
                 "start.end_effector.position",
                 "out of reach: the loops and the end effector's position leave a residual of");
}

TEST(TaskSpaceStates, OutsideTheJointLimitsIsRefused) {
  // Reachable, but only with theta0 at 80 degrees (beyond 70).
  expect_refused("delta_pick_place", "start:\n  end_effector: {position: [0.0, 0.0, -1.45]}\n",
                 "start.end_effector.position", "outside the joint limits: theta0 = 1.39");
}

TEST(TaskSpaceStates, APositionThatLeavesFreedomIsRefused) {
  // The 3-RRR's platform position leaves its angle free.
  expect_refused("three_rrr_move", "start:\n  end_effector: {position: [-0.15, 0.0]}\n", "start.end_effector.position",
                 "leaves 1 of model 'three_rrr''s 9 coordinates free");
}

// In joint space, a Delta start that does not close the loops.
TEST(TaskSpaceStates, AJointStateOffTheLoopsIsRefused) {
  VecX q = testing::delta_configuration(testing::delta_start_position());
  q[0] += 0.3;  // theta0 turned, the legs left as they were
  expect_refused("delta_pick_place", "start:\n  q: " + numbers(q) + "\n", "start.q", "the loops do not close");
}

TEST(TaskSpaceStates, OtherMistakes) {
  expect_refused("delta_pick_place", "start:\n  end_effector: {position: [0.0, -1.1]}\n", "start.end_effector.position",
                 "expected 3 numbers, got 2");
  expect_refused("delta_pick_place", "start:\n  end_effector: {where: [0.0, 0.0, -1.1]}\n", "start.end_effector.where",
                 "unknown field");
}

// The 3-RRR's platform angle (planar orientation, in degrees) fixes what
// its position leaves free: the shipped start, in the mode of its guess.
TEST(TaskSpaceStates, ThreeRrrFromThePlatformsPositionAndAngle) {
  const Problem shipped = testing::shipped_problem("three_rrr_move");
  const VecX guess = shipped.start_q + VecX::Constant(9, 0.05);
  const std::string start = fmt::format(
      "start:\n  end_effector: {{position: [-0.15, 0.0], orientation: {:.17g}, angular_velocity: 0.5}}\n  q: {}\n",
      -0.3 * 180.0 / M_PI, numbers(guess));
  const Problem p = load_problem(write_problem("three_rrr_task_space", with_start("three_rrr_move", start)));
  // The shipped angles carry 15 digits.
  EXPECT_LT((p.start_q - shipped.start_q).norm(), 1e-12);
  // The rates turn the platform at 0.5 rad/s about its centre, which stays.
  PathKinematics walk(p.model);
  const EndEffector& ee = *p.model.end_effector;
  walk_path(p.model, p.model.link_paths[ee.link], ee.point, p.start_q, &p.start_v, walk);
  EXPECT_NEAR(walk.angle, -0.3, 1e-12);
  EXPECT_NEAR(walk.angular_rate, 0.5, 1e-10);
  EXPECT_LT(walk.point_rate.norm(), 1e-10);
}

// Through the library call: an orientation the Delta's platform cannot take
// is out of reach, an angular velocity it cannot have is refused as such.
TEST(TaskSpaceStates, APoseOrRateTheDeltaCannotTakeIsRefused) {
  const Model model = testing::shipped_model("delta");
  const VecX guess = testing::delta_configuration(testing::delta_start_position());
  EndEffectorTarget target{testing::delta_start_position(), Vec3::Zero(), Mat3::Identity(), Vec3::Zero()};
  EXPECT_EQ(solve_task_space_state(model, target, guess).status, TaskSpaceStatus::solved);
  target.angular_velocity = Vec3(0.0, 0.0, 1.0);
  const TaskSpaceState turning = solve_task_space_state(model, target, guess);
  EXPECT_EQ(turning.status, TaskSpaceStatus::velocity_unreachable);
  EXPECT_NE(turning.message.find("cannot move the end effector at this velocity"), std::string::npos);
  target.orientation = roll_pitch_yaw_rotation(0.0, 0.0, 0.2);
  const TaskSpaceState turned = solve_task_space_state(model, target, guess);
  EXPECT_EQ(turned.status, TaskSpaceStatus::out_of_reach);
  EXPECT_NE(turned.message.find("the end effector's pose leave a residual"), std::string::npos);
}

// R = Rz(yaw) Ry(pitch) Rx(roll): each angle alone about its axis, and the
// order of composition.
TEST(TaskSpaceStates, RollPitchYawComposeAboutTheWorldsAxes) {
  const double a = 0.3, b = -0.2, c = 0.7;
  EXPECT_TRUE(roll_pitch_yaw_rotation(a, 0, 0).isApprox(Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix(), 1e-15));
  const Mat3 r = roll_pitch_yaw_rotation(a, b, c);
  // The x axis of the turned frame: Rz Ry e_x = (cos b cos c, cos b sin c, -sin b).
  EXPECT_NEAR((r.col(0) - Vec3(std::cos(b) * std::cos(c), std::cos(b) * std::sin(c), -std::sin(b))).norm(), 0, 1e-15);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-15);
}

// The Gough-Stewart platform's poses that are no state to plan from.
TEST(TaskSpaceStates, StewartPosesOutsideTheStrokeOrAtTheSingularityAreRefused) {
  const auto goal = [](const std::string& pose) { return "goal:\n  end_effector: " + pose + "\n"; };
  expect_refused_state("gough_stewart_tilt", "goal", goal("{position: [0, 0, 0.70], orientation: [0, 0, 85]}"),
                       "goal.end_effector.position", "outside the joint limits: l1 = 0.978");
  // Lower, the same turn stays within the stroke but not outside the margin.
  expect_refused_state("gough_stewart_tilt", "goal", goal("{position: [0, 0, 0.60], orientation: [0, 0, 80]}"),
                       "goal.end_effector", "inside the singularity margin (|det(Phi_r)| = 0.1219 < 0.2)");
  expect_refused_state("gough_stewart_tilt", "goal", goal("{position: [0, 0, 0.70]}"), "goal.end_effector.position",
                       "leaves 3 of model 'gough_stewart''s 36 coordinates free: give its orientation");
  expect_refused_state("gough_stewart_tilt", "goal", goal("{position: [0, 0, 0.7], angular_velocity: [1, 0, 0]}"),
                       "goal.end_effector.angular_velocity", "give the orientation with the angular velocity");
  expect_refused_state("gough_stewart_tilt", "goal", goal("{position: [0, 0, 0.7], orientation: [0, 0, 400]}"),
                       "goal.end_effector.orientation", "within +-360 degrees");
  expect_refused_state("gough_stewart_tilt", "goal", goal("{position: [0, 0, 0.7], orientation: [0, 0]}"),
                       "goal.end_effector.orientation", "expected 3 numbers, got 2");
  expect_refused_state("gough_stewart_tilt", "goal",
                       goal("{position: [0, 0, 0.7], orientation: [0, 0, 0], angular_velocity: [.nan, 0, 0]}"),
                       "goal.end_effector.angular_velocity[0]", "must be a finite number");
  expect_refused_state("gough_stewart_tilt", "goal",
                       goal("{position: [0, 0, 0.7], orientation: [0, 0, 0], angular_velocity: [0, 2e6, 0]}"),
                       "goal.end_effector.angular_velocity[1]", "must be within +-1e+06 (got 2000000)");
}

// A five-bar goal solved, from its guess, in the other assembly mode
// (det(Phi_r) of the other sign) is refused, not left for the planner.
TEST(TaskSpaceStates, AGoalAcrossTheSingularityFromTheStartIsRefused) {
  const VecX q = testing::five_bar_goal_q();
  const Vec2 position = five_bar_q_point(q);
  VecX guess = q;
  guess[3] = -guess[3];
  const std::string goal = fmt::format("goal:\n  end_effector: {{position: [{:.17g}, {:.17g}]}}\n  q: {}\n",
                                       position.x(), position.y(), numbers(guess));
  expect_refused_state("five_bar_throw", "goal", goal, "goal.end_effector",
                       "across the forward singularity from the start (det(Phi_r) = +0.3003 here, -0.5675");
}

TEST(TaskSpaceStates, ModelWithoutEndEffectorSaysSo) {
  Model model = testing::shipped_model("delta");
  model.end_effector.reset();
  const TaskSpaceState s = solve_task_space_state(model, Vec3(0.0, 0.0, -1.1), Vec3::Zero(), VecX::Zero(15));
  EXPECT_EQ(s.status, TaskSpaceStatus::no_end_effector);
  EXPECT_NE(s.message.find("has no end_effector"), std::string::npos);
}

}  // namespace
}  // namespace kinoatlas
