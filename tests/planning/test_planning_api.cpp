// The planning API: cancellation, problems built in code validated as files
// are, and the planners' names.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <stop_token>
#include <string>

namespace kinoatlas {
namespace {

TEST(PlanControl, AProgressCallbackOrAStopTokenCancelsThePlan) {
  Problem p = testing::shipped_problem("five_bar_throw");
  p.goal_tolerance = 1e-9;         // never reached
  for (int threads : {1, 2, 3}) {  // one search; its trees on two threads; two searches
    p.planner.threads = threads;
    PlanControl control;
    control.progress_interval = 0.05;
    int reports = 0;
    control.progress = [&](const PlannerStats&) { return ++reports < 3; };
    const PlanResult by_callback = plan(p, control);
    EXPECT_EQ(by_callback.status, PlanStatus::cancelled) << threads;
    EXPECT_EQ(reports, 3) << threads;

    std::stop_source source;
    source.request_stop();
    PlanControl stopped;
    stopped.stop = source.get_token();
    const PlanResult by_token = plan(p, stopped);
    EXPECT_EQ(by_token.status, PlanStatus::cancelled) << threads;
    EXPECT_LE(by_token.stats.iterations, 1) << threads;
  }
}

TEST(Problems, BuiltInCodeAreValidatedLikeFiles) {
  const Problem good = testing::shipped_problem("four_bar_lift");
  EXPECT_NO_THROW(validate_problem(good));
  auto rejects = [&](const std::function<void(Problem&)>& mutate, const std::string& field) {
    Problem p = good;
    mutate(p);
    try {
      validate_problem(p);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
    EXPECT_THROW(plan(p), InputError) << field;
  };
  rejects([](Problem& p) { p.planner.integration.step = 1e-9; }, "planner.step");
  rejects([](Problem& p) { p.planner.action_time = 1e308; }, "planner.action_time");
  rejects([](Problem& p) { p.planner.actions_per_extension = 1000000000; }, "planner.actions_per_extension");
  rejects([](Problem& p) { p.planner.simulated_actions = 65; }, "planner.simulated_actions");
  rejects([](Problem& p) { p.goal_tolerance = std::nan(""); }, "goal_tolerance");
  rejects([](Problem& p) { p.avoidance.margin = 1e-16; }, "singularity_avoidance.margin");
  rejects([](Problem& p) { p.start_q[1] += 0.1; }, "start.q");
  rejects([](Problem& p) { p.goal_v = VecX::Constant(p.goal_v.size(), 1e3); }, "goal.v");
}

TEST(Problems, ParsedFromTextAsFromAFile) {
  const std::string path = testing::source_path("problems/four_bar_lift.yaml");
  const Problem from_file = load_problem(path);
  const Problem from_text = parse_problem(testing::read_text(path), "lift.yaml", testing::source_path("problems"));
  EXPECT_EQ(from_text.source, "lift.yaml");
  EXPECT_EQ(from_text.start_q, from_file.start_q);
  EXPECT_EQ(from_text.goal_v, from_file.goal_v);
  EXPECT_EQ(from_text.planner.seed, from_file.planner.seed);
  std::string text = testing::read_text(path);
  const std::size_t at = text.find("planner:\n");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 9, "  step: 1e-9\n");  // below its documented range
  const int line = static_cast<int>(std::count(text.begin(), text.begin() + at, '\n')) + 2;
  try {
    parse_problem(text, "text.yaml", testing::source_path("problems"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "text.yaml");
    EXPECT_EQ(e.line(), line);
    EXPECT_EQ(e.field(), "planner.step");
  }
}

TEST(PlannerKinds, EveryNameParsesBackToItsKind) {
  const std::string names = planner_kind_names();
  int count = 0;
  for (std::size_t at = 0; at < names.size();) {
    const std::size_t end = std::min(names.find(", ", at), names.size());
    PlannerKind kind;
    ASSERT_TRUE(parse_planner_kind(names.substr(at, end - at), kind)) << names;
    EXPECT_EQ(to_string(kind), names.substr(at, end - at));
    EXPECT_EQ(ambient_propagation(kind), names.substr(at, end - at).ends_with("-ambient"));
    ++count;
    at = end + 2;
  }
  EXPECT_EQ(count, 7);
  PlannerKind kind;
  EXPECT_FALSE(parse_planner_kind("ompl-kpiece-", kind));
}

}  // namespace
}  // namespace kinoatlas
