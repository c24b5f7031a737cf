// Problem files: the shipped ones, and bad input giving exit code 2 with a
// message naming the file, line and field.
#include "test_support.hpp"

#include <kinoatlas/planning/problem.hpp>

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

namespace kinoatlas {
namespace {

// A variant of problems/four_bar_lift.yaml written next to the original
// (so the relative model path still resolves) and removed afterwards.
struct ProblemVariant {
  std::string path;
  ProblemVariant(const std::string& name, const std::string& from, const std::string& to) {
    std::string text = testing::read_text(testing::source_path("problems/four_bar_lift.yaml"));
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    path = testing::test_dir() + "/" + name + ".yaml";
    // The model path is relative to the problem file: make it absolute.
    const std::string model = "model: ../models/four_bar.yaml";
    const auto m = text.find(model);
    if (m != std::string::npos) text.replace(m, model.size(), "model: " + testing::source_path("models/four_bar.yaml"));
    std::ofstream(path) << text;
  }
  ~ProblemVariant() { std::remove(path.c_str()); }
  ProblemVariant(const ProblemVariant&) = delete;
  ProblemVariant& operator=(const ProblemVariant&) = delete;
};

void expect_plan_rejects(const ProblemVariant& v, const std::string& field, const std::string& problem) {
  std::string err;
  const int code = testing::run_cli("plan " + v.path + " --out " + testing::test_dir() + "/never.json", &err);
  EXPECT_EQ(code, 2) << err;
  EXPECT_NE(err.find(v.path + ":"), std::string::npos) << err;
  EXPECT_NE(err.find(field), std::string::npos) << err;
  EXPECT_NE(err.find(problem), std::string::npos) << err;
}

TEST(ProblemFiles, ShippedProblemsLoad) {
  const Problem throw_problem = testing::shipped_problem("five_bar_throw");
  EXPECT_EQ(throw_problem.model.name, "five_bar");
  EXPECT_NEAR(throw_problem.goal_tolerance, 0.1 * std::sqrt(10.0), 1e-15);
  EXPECT_TRUE(throw_problem.avoidance.enabled);
  EXPECT_DOUBLE_EQ(throw_problem.avoidance.margin, 0.054);
  EXPECT_EQ(throw_problem.planner.candidates(throw_problem.model), 4);
  EXPECT_DOUBLE_EQ(throw_problem.planner.action_time, 0.1);
  const Problem lift = testing::shipped_problem("four_bar_lift");
  EXPECT_NEAR(lift.goal_tolerance, 0.1 * std::sqrt(8.0), 1e-15);
  testing::shipped_problem("pendulum_swing_up");
}

TEST(ProblemFiles, ReferenceStatesAreProjectedSilently) {
  const Problem p = testing::shipped_problem("five_bar_throw");
  // Projected: moved by about the rounding of the reference values.
  EXPECT_LT((p.start_q - testing::five_bar_start_q()).norm(), 1e-7);
  EXPECT_GT((p.start_q - testing::five_bar_start_q()).norm(), 0.0);
}

TEST(ProblemFiles, UnknownModelFile) {
  const ProblemVariant v("unknown_model", "model: ../models/four_bar.yaml", "model: no_such_model.yaml");
  expect_plan_rejects(v, ":3: model", "not found");
}

TEST(ProblemFiles, StartOffTheManifold) {
  const ProblemVariant v("start_off", "q: [1.266103673046205,", "q: [1.366103673046205,");
  expect_plan_rejects(v, "start.q", "the loops do not close");
}

TEST(ProblemFiles, AStartWoundUpBeyondAThousandRadiansIsToldToWindBack) {
  // The same configuration 200 turns on (1,258 rad): beyond it the loops'
  // round-off approaches the closure's tolerance.
  const double wound = 1.266103673046205 + 200.0 * 2.0 * std::numbers::pi;
  const ProblemVariant v("start_wound", "q: [1.266103673046205,", fmt::format("q: [{:.17g},", wound));
  expect_plan_rejects(v, "start.q", "positions must be finite, within +-1000 (got 1257.9 for ");
}

TEST(ProblemFiles, StartInsideTheSingularityMargin) {
  const ProblemVariant v("start_margin", "margin: 0.07333333333333333", "margin: 1.06");
  expect_plan_rejects(v, "start.q", "inside the singularity margin");
}

TEST(ProblemFiles, GoalInsideTheSingularityMargin) {
  const ProblemVariant v("goal_margin", "margin: 0.07333333333333333", "margin: 0.7");
  expect_plan_rejects(v, "goal.q", "inside the singularity margin");
}

TEST(ProblemFiles, GoalVelocityOverItsLimit) {
  const ProblemVariant v("goal_fast", "  v: [0, 0, 0, 0]\n\ngoal_tolerance", "  v: [20, 0, 0, 0]\n\ngoal_tolerance");
  expect_plan_rejects(v, "goal.v", "limit");
}

TEST(ProblemFiles, NonPositiveTolerance) {
  const ProblemVariant v("zero_tolerance", "goal_tolerance: 0.28284271247461906", "goal_tolerance: 0");
  expect_plan_rejects(v, "goal_tolerance", "must be at least 1e-06 (got 0)");
}

TEST(ProblemFiles, UnknownPlannerField) {
  const ProblemVariant v("unknown_field", "  seed: 1", "  sead: 1");
  expect_plan_rejects(v, "planner.sead", "unknown field");
}

TEST(ProblemFiles, SteeringIsNamed) {
  const ProblemVariant random("random_steering", "  seed: 1", "  seed: 1\n  steering: random");
  EXPECT_EQ(load_problem(random.path).planner.steering, Steering::random);
  const ProblemVariant bad("bad_steering", "  seed: 1", "  seed: 1\n  steering: lqr");
  expect_plan_rejects(bad, "planner.steering", "unknown steering 'lqr' (linearised or random)");
}

TEST(ProblemFiles, EffortReserveIsAShareBelowOne) {
  const ProblemVariant ok("reserve", "  seed: 1", "  seed: 1\n  effort_reserve: 0.1");
  EXPECT_DOUBLE_EQ(load_problem(ok.path).planner.effort_reserve, 0.1);
  const ProblemVariant bad("reserve_all", "  seed: 1", "  seed: 1\n  effort_reserve: 1");
  expect_plan_rejects(bad, "planner.effort_reserve", "must be in [0, 0.99]");
}

TEST(ProblemFiles, AlwaysExtendIsTrueOrFalse) {
  EXPECT_TRUE(PlannerSettings{}.always_extend);
  const ProblemVariant off("always_extend_off", "  seed: 1", "  seed: 1\n  always_extend: false");
  EXPECT_FALSE(load_problem(off.path).planner.always_extend);
  const ProblemVariant bad("always_extend_maybe", "  seed: 1", "  seed: 1\n  always_extend: maybe");
  expect_plan_rejects(bad, "planner.always_extend", "expected true or false");
}

TEST(ProblemFiles, ThreadsAreOneToSixtyFour) {
  const ProblemVariant ok("threads", "  seed: 1", "  seed: 1\n  threads: 4");
  EXPECT_EQ(load_problem(ok.path).planner.threads, 4);
  const ProblemVariant bad("threads_65", "  seed: 1", "  seed: 1\n  threads: 65");
  expect_plan_rejects(bad, "planner.threads", "must be an integer in [1, 64]");
}

// A chain of n actuated links, as a model file, and a problem from rest to
// rest a little further on.
std::string chain_problem(int n) {
  std::string model = "name: chain\ngravity: [0.0, -9.80665]\nlinks:\n";
  for (int i = 0; i < n; ++i)
    model += "  - {name: l" + std::to_string(i) +
             ", mass: 0.1, com: [0.05, 0.0], inertia: 0.0001, points: {a: [0.0, 0.0], b: [0.1, 0.0]}}\n";
  model += "joints:\n";
  for (int i = 0; i < n; ++i)
    model +=
        "  - {name: j" + std::to_string(i) + ", type: revolute, axis: +z, parent: " +
        (i == 0 ? std::string("base, parent_point: [0.0, 0.0]") : "l" + std::to_string(i - 1) + ", parent_point: b") +
        ", child: l" + std::to_string(i) +
        ", child_point: a, damping: 0.1, velocity_limit: 10, actuated: true, effort_limit: 5}\n";
  const std::string model_path = testing::test_dir() + "/chain.yaml";
  std::ofstream(model_path) << model;
  std::string rest, on;
  for (int i = 0; i < n; ++i) rest += (i ? ", 0" : "0"), on += (i ? ", 0.1" : "0.1");
  const std::string path = testing::test_dir() + "/chain_problem.yaml";
  std::ofstream(path) << "model: " << model_path << "\nstart: {q: [" << rest << "], v: [" << rest << "]}\ngoal: {q: ["
                      << on << "], v: [" << rest << "]}\ngoal_tolerance: 0.1\n";
  return path;
}

// Every extension costs O(nq^3): a model too large to plan in any budget is
// refused up front, naming the model and the bound; one at the bound loads.
TEST(ProblemFiles, AModelTooLargeToPlanIsRefusedWithItsBound) {
  EXPECT_NO_THROW(load_problem(chain_problem(kMaxPlanningJoints)));
  try {
    load_problem(chain_problem(kMaxPlanningJoints + 1));
    ADD_FAILURE() << "a chain of " << kMaxPlanningJoints + 1 << " joints was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "model");
    EXPECT_NE(std::string(e.what()).find(std::to_string(kMaxPlanningJoints)), std::string::npos) << e.what();
  }
}

TEST(ProblemFiles, ALinkWithMoreShapesThanItsBoundIsRefusedInFilesAndInCode) {
  // The pendulum's link with n capsules (each pair of one link's shapes is
  // visited by a clearance query).
  const std::string model = testing::read_text(testing::source_path("models/pendulum.yaml"));
  auto with_shapes = [&](int n) {
    std::string shapes = "\n    shapes:";
    for (int i = 0; i < n; ++i) shapes += "\n      - {shape: capsule, from: [0, 0], to: [1, 0], radius: 0.01}";
    const std::string::size_type at = model.find("    inertia:");
    const std::string::size_type end = model.find('\n', at);
    return model.substr(0, end) + shapes + model.substr(end);
  };
  ASSERT_NE(model.find("    inertia:"), std::string::npos);
  Model fits = parse_model(with_shapes(kMaxLinkShapes), "m.yaml");
  try {
    parse_model(with_shapes(kMaxLinkShapes + 1), "m.yaml");
    ADD_FAILURE() << "a link of " << kMaxLinkShapes + 1 << " shapes was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.field().find("shapes"), std::string::npos) << e.what();
    EXPECT_GT(e.line(), 0);
  }
  Problem p = testing::shipped_problem("pendulum_swing_up");
  p.model = fits;
  EXPECT_NO_THROW(validate_problem(p));
  p.model.links.back().shapes.push_back(p.model.links.back().shapes.front());
  try {
    validate_problem(p);
    ADD_FAILURE() << "a link of " << kMaxLinkShapes + 1 << " shapes was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "model");
    EXPECT_NE(std::string(e.what()).find(std::to_string(kMaxLinkShapes)), std::string::npos) << e.what();
  }
}

TEST(ProblemFiles, CheckRejectsATrajectoryOfAnotherModel) {
  std::string err;
  const std::string swing = testing::test_dir() + "/pendulum_swing.json";
  ASSERT_EQ(
      testing::run_cli(
          "simulate " + testing::source_path("models/pendulum.yaml") + " --q 0.5 --duration 0.2 --out " + swing, &err),
      0)
      << err;
  EXPECT_EQ(testing::run_cli("check " + testing::source_path("problems/four_bar_lift.yaml") + " " + swing, &err), 2);
  EXPECT_NE(err.find("trajectory is for 'pendulum'"), std::string::npos) << err;
}

}  // namespace
}  // namespace kinoatlas
