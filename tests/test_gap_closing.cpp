// Closing the junction gap (gap_closing.hpp) on the four-bar lift.
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/gap_closing.hpp>
#include <kinoatlas/planning/planner.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

namespace kinoatlas {
namespace {

Problem lift() {
  Problem p = load_problem(testing::source_path("problems/four_bar_lift.yaml"));
  p.planner.close_gap = false;
  p.planner.seed = 4;  // a junction gap of 0.25, closed with 4 actions
  // The search these cases were chosen in (every candidate simulated, as
  // before simulated_actions; its meetings are the ones described below).
  p.planner.simulated_actions = 0;
  return p;
}

const Trajectory& raw_plan() {
  static const Trajectory t = [] {
    const PlanResult r = plan(lift());
    EXPECT_EQ(r.status, PlanStatus::solved);
    return r.trajectory;
  }();
  return t;
}

TEST(GapClosing, ClosesTheLiftsJunctionAndTheResultPassesCheck) {
  const Problem problem = lift();
  Trajectory t = raw_plan();
  ASSERT_TRUE(t.junction);
  const double raw_gap = t.junction->gap;
  ASSERT_GT(raw_gap, 1e-2);
  const GapClosingResult r = close_gap(problem, t);
  ASSERT_TRUE(r.closed) << r.message;
  EXPECT_LE(r.gap_after, 1e-6);
  EXPECT_DOUBLE_EQ(r.gap_before, raw_gap);
  EXPECT_LE(t.junction->gap, 1e-6);
  ASSERT_TRUE(t.junction->gap_before);
  EXPECT_DOUBLE_EQ(*t.junction->gap_before, raw_gap);

  CheckTolerances tight;
  tight.junction = 1e-6;
  const CheckReport report = check_trajectory(problem, t, tight);
  EXPECT_TRUE(report.passed()) << format_report(report, problem);
  EXPECT_LE(report.max_effort_ratio, 1.0);
  // Start and goal untouched, time never runs backward.
  EXPECT_EQ(t.samples.front().q, raw_plan().samples.front().q);
  EXPECT_EQ(t.samples.back().q, raw_plan().samples.back().q);
  for (std::size_t i = 1; i < t.samples.size(); ++i) EXPECT_GE(t.samples[i].t, t.samples[i - 1].t);
}

// Rate limits just above the plan's own peaks: the closing motions must run
// along them, and none of their states may go past them.
TEST(GapClosing, StaysWithinLimitsTheMotionTouches) {
  Problem problem = lift();
  Trajectory t = raw_plan();
  const int nq = problem.model.nq();
  VecX peak = VecX::Zero(nq);
  for (const Sample& s : t.samples) peak = peak.cwiseMax(s.v.cwiseAbs());
  for (int i = 0; i < nq; ++i) problem.model.joints[i].velocity_limit = 1.0005 * peak[i];
  // (The metric scales rates by their limits: the raw gap is larger now.)
  const GapClosingResult r = close_gap(problem, t);
  ASSERT_TRUE(r.closed) << r.message;
  CheckTolerances tight;
  tight.junction = 1e-6;
  const CheckReport report = check_trajectory(problem, t, tight);
  EXPECT_TRUE(report.passed()) << format_report(report, problem);
  EXPECT_LE(report.max_velocity_ratio, 1.0);
  for (const Sample& s : t.samples)
    for (int i = 0; i < nq; ++i) ASSERT_LE(std::abs(s.v[i]), problem.model.joints[i].velocity_limit);
}

TEST(GapClosing, FailureKeepsTheRawPlan) {
  const Problem problem = lift();
  Trajectory t = raw_plan();
  GapClosingSettings settings;
  settings.max_iterations = 0;
  const GapClosingResult r = close_gap(problem, t, settings);
  EXPECT_TRUE(r.attempted);
  EXPECT_FALSE(r.closed);
  EXPECT_FALSE(r.message.empty());
  ASSERT_EQ(t.samples.size(), raw_plan().samples.size());
  for (std::size_t i = 0; i < t.samples.size(); ++i) EXPECT_EQ(t.samples[i].q, raw_plan().samples[i].q);
  EXPECT_EQ(t.junction->index, raw_plan().junction->index);
  EXPECT_EQ(t.junction->gap, raw_plan().junction->gap);
  EXPECT_FALSE(t.junction->gap_before);
}

// Trees that meet at the goal tree's root leave no action after the
// junction: only the ones before it move, and the goal sample follows the
// junction at once (the 3-RRR's seed 5 had the goal twice, once out of time
// order).
TEST(GapClosing, MeetingAtTheGoalTreesRootMovesTheActionsBeforeIt) {
  Problem problem = lift();
  Trajectory t = raw_plan();
  const int k = t.junction->index;
  t.samples.resize(k + 2);  // up to the goal tree's node at the junction, made the goal
  problem.goal_q = t.samples.back().q;
  problem.goal_v = t.samples.back().v;
  const GapClosingResult r = close_gap(problem, t);
  ASSERT_TRUE(r.closed) << r.message;
  for (std::size_t i = 1; i < t.samples.size(); ++i) ASSERT_GE(t.samples[i].t, t.samples[i - 1].t) << i;
  EXPECT_EQ(t.junction->index + 2, static_cast<int>(t.samples.size()));
  EXPECT_EQ(t.samples.back().q, problem.goal_q);
  CheckTolerances tight;
  tight.junction = 1e-6;
  const CheckReport report = check_trajectory(problem, t, tight);
  EXPECT_TRUE(report.passed()) << format_report(report, problem);
}

TEST(GapClosing, NothingToDoWithoutAJunction) {
  Trajectory t = raw_plan();
  t.junction.reset();
  const std::size_t n = t.samples.size();
  EXPECT_FALSE(close_gap(lift(), t).attempted);
  EXPECT_EQ(t.samples.size(), n);
}

TEST(GapClosing, PlanClosesByDefault) {
  Problem problem = lift();
  problem.planner.close_gap = true;
  const PlanResult r = plan(problem);
  ASSERT_EQ(r.status, PlanStatus::solved);
  ASSERT_TRUE(r.gap_closing);
  EXPECT_TRUE(r.gap_closing->closed);
  EXPECT_LE(r.trajectory.junction->gap, 1e-6);
}

// A meeting whose gap stays open is no plan: with no Gauss-Newton steps
// allowed (and one action, so that each refusal is quick), no meeting
// closes, and the search goes on to its node cap (not a time limit: the
// result must not depend on the build's speed; 9 meetings in 300 nodes).
TEST(GapClosing, AMeetingThatCannotBeClosedIsNoPlan) {
  Problem problem = lift();
  problem.planner.close_gap = true;
  problem.planner.gap_closing.max_iterations = 0;
  problem.planner.gap_closing.segments = {1};
  problem.planner.max_nodes = 300;
  problem.planner.time_limit = 600.0;
  const PlanResult r = plan(problem);
  EXPECT_EQ(r.status, PlanStatus::limit_reached);
  EXPECT_NE(r.message.find("no closed plan within the limits"), std::string::npos) << r.message;
  EXPECT_EQ(r.message.find("(1 meetings"), std::string::npos) << r.message;  // it went on after the first
  EXPECT_TRUE(r.trajectory.samples.empty());
}

// With closing limited to the two actions at the junction, some meetings
// cannot be closed (half of the seeds 1-10 meet such one first); the
// search goes on until one can, and the plan it returns is closed.
TEST(GapClosing, TheSearchGoesOnUntilAMeetingCloses) {
  Problem problem = lift();
  problem.planner.close_gap = true;
  problem.planner.gap_closing.segments = {2};
  problem.planner.time_limit = 300.0;  // ample under the sanitizers too
  bool went_on = false;
  // Quick seeds first (seed 4: one meeting rejected, 0.4 s; seed 2: 21, 3.5 s).
  for (std::uint64_t seed : {4, 9, 3, 1, 5, 7}) {
    if (went_on) break;
    problem.planner.seed = seed;
    const PlanResult r = plan(problem);
    ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
    ASSERT_TRUE(r.gap_closing && r.gap_closing->closed) << seed;
    EXPECT_LE(r.trajectory.junction->gap, 1e-6);
    const CheckReport report = check_trajectory(problem, r.trajectory);
    EXPECT_TRUE(report.passed()) << format_report(report, problem);
    went_on = r.gap_closing->rejected_meetings >= 1;
    if (went_on) {
      EXPECT_GT(r.gap_closing->rejected_time_s, 0.0);
    }
  }
  EXPECT_TRUE(went_on) << "no seed met an unclosable gap first";
}

}  // namespace
}  // namespace kinoatlas
