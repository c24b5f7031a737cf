// States given in task space (docs/PROBLEM_FORMAT.md, "States in task
// space"): the loader's joint states against the references' own, and one
// test per kind of refusal (file, line and field named; exit 2).
#include "test_support.hpp"

#include <kinoatlas/core/error.hpp>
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

// The shipped problem with its start (and everything up to the goal)
// replaced by `start`.
std::string with_start(const std::string& problem, const std::string& start) {
  std::string text = testing::read_text(testing::source_path("problems/" + problem + ".yaml"));
  text.replace(text.find("model: ../"), 10, "model: " + testing::source_path("") + "/");
  const auto from = text.find("start:"), to = text.find("goal:");
  return text.replace(from, to - from, start);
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

void expect_refused(const std::string& problem, const std::string& start, const std::string& field,
                    const std::string& message) {
  // One file per test: ctest runs them in parallel.
  const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::string path = write_problem("refused_" + name, with_start(problem, start));
  std::string err;
  EXPECT_EQ(testing::run_cli("problem " + path, &err), 2) << err;
  // the start's end_effector is on the line after "start:"
  const std::string text = testing::read_text(path);
  const auto start_line = std::count(text.begin(), text.begin() + static_cast<long>(text.find("start:")), '\n') + 1;
  EXPECT_NE(err.find(path + ":" + std::to_string(start_line + 1) + ": " + field + ": "), std::string::npos) << err;
  EXPECT_NE(err.find(message), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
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

TEST(TaskSpaceStates, ModelWithoutEndEffectorSaysSo) {
  Model model = testing::shipped_model("delta");
  model.end_effector.reset();
  const TaskSpaceState s = solve_task_space_state(model, Vec3(0.0, 0.0, -1.1), Vec3::Zero(), VecX::Zero(15));
  EXPECT_EQ(s.status, TaskSpaceStatus::no_end_effector);
  EXPECT_NE(s.message.find("has no end_effector"), std::string::npos);
}

}  // namespace
}  // namespace kinoatlas
