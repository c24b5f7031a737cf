// Closing the junction gap (gap_closing.hpp) on the four-bar lift, and its
// solver (box_least_squares.hpp) on residuals with known minima.
#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/gap_closing.hpp>
#include <kinoatlas/planning/planner.hpp>

#include "test_support.hpp"
#include "../../src/planning/gap_closing/box_least_squares.hpp"
#include "../../src/planning/gap_closing/parallel_gap_closing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>
#include <stop_token>

namespace kinoatlas {
namespace {

Problem lift() {
  Problem p = testing::shipped_problem("four_bar_lift");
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
// along them, and none of their states may go past them. Whether a meeting
// can be closed that tightly depends on the meeting (the raw plan changes
// with the search's round-off), so the limits are the tightest of a few at
// which it closes.
TEST(GapClosing, StaysWithinLimitsTheMotionTouches) {
  Problem problem = lift();
  Trajectory t;
  const int nq = problem.model.nq();
  VecX peak = VecX::Zero(nq);
  for (const Sample& s : raw_plan().samples) peak = peak.cwiseMax(s.v.cwiseAbs());
  GapClosingResult r;
  for (const double above_peak : {1.0005, 1.002, 1.01, 1.05}) {
    for (int i = 0; i < nq; ++i) problem.model.joints[i].velocity_limit = above_peak * peak[i];
    // (The metric scales rates by their limits: the raw gap is larger now.)
    t = raw_plan();
    r = close_gap(problem, t);
    if (r.closed) break;
  }
  ASSERT_TRUE(r.closed) << r.message;
  CheckTolerances tight;
  tight.junction = 1e-6;
  const CheckReport report = check_trajectory(problem, t, tight);
  EXPECT_TRUE(report.passed()) << format_report(report, problem);
  EXPECT_LE(report.max_velocity_ratio, 1.0);
  for (const Sample& s : t.samples)
    for (int i = 0; i < nq; ++i) ASSERT_LE(std::abs(s.v[i]), problem.model.joints[i].velocity_limit);
}

// The closing's fixed steps are checked against the integrator's
// local_error and refined where they miss it: every step of the closing
// motions, re-simulated finely, must agree to about that error, where the
// unchecked closing's (local_error 0) do not.
double scaled_step_error(const Problem& problem, const Sample& a, const Sample& b) {
  const StateManifold manifold(problem.model, problem.avoidance);
  ProjectedRk4 rk4(problem.model);
  VecX q = a.q, v = a.v;
  const int n = 100, nq = problem.model.nq();
  const double h = (b.t - a.t) / n;
  for (int k = 0; k < n; ++k) rk4.step(problem.model, q, v, a.u, h);
  double error = 0.0;
  for (int i = 0; i < nq; ++i)
    error = std::max(
        {error, manifold.scale()[i] * std::abs(q[i] - b.q[i]), manifold.scale()[nq + i] * std::abs(v[i] - b.v[i])});
  return error;
}

// The largest error of the steps of `closed` that the closing made (those
// with a state the raw plan does not have; not the junction's zero step).
double closing_step_error(const Problem& problem, const Trajectory& raw, const Trajectory& closed) {
  const auto is_raw = [&](const Sample& s) {
    return std::any_of(raw.samples.begin(), raw.samples.end(),
                       [&](const Sample& r) { return r.q == s.q && r.v == s.v; });
  };
  double worst = 0.0;
  int steps = 0;
  for (std::size_t i = 0; i + 1 < closed.samples.size(); ++i) {
    if (static_cast<int>(i) == closed.junction->index) continue;
    if (is_raw(closed.samples[i]) && is_raw(closed.samples[i + 1])) continue;
    worst = std::max(worst, scaled_step_error(problem, closed.samples[i], closed.samples[i + 1]));
    ++steps;
  }
  EXPECT_GT(steps, 10);
  return worst;
}

TEST(GapClosing, ClosingStepsAreRefinedToTheIntegratorsLocalError) {
  // The throw (the lift's motions are too slow for its 4 ms steps to err).
  Problem throw_problem = testing::shipped_problem("five_bar_throw");
  throw_problem.planner.close_gap = false;
  const double accuracy = 1e-6;
  // The first seed whose unchecked closing needs refining (many close
  // with four actions of small steps, some not at all).
  int refined = 0;
  for (std::uint64_t seed = 1; seed <= 12 && refined == 0; ++seed) {
    throw_problem.planner.seed = seed;
    const PlanResult raw = plan(throw_problem);
    ASSERT_EQ(raw.status, PlanStatus::solved);
    Problem unchecked_problem = throw_problem;
    unchecked_problem.planner.integration.local_error = 0.0;
    Trajectory unchecked = raw.trajectory;
    if (!close_gap(unchecked_problem, unchecked).closed ||
        closing_step_error(unchecked_problem, raw.trajectory, unchecked) <= 2 * accuracy)
      continue;
    Problem problem = throw_problem;
    problem.planner.integration.local_error = accuracy;
    Trajectory checked = raw.trajectory;
    const GapClosingResult r = close_gap(problem, checked);
    ASSERT_TRUE(r.closed) << "seed " << seed << ": " << r.message;
    EXPECT_LE(closing_step_error(problem, raw.trajectory, checked), 2 * accuracy) << "seed " << seed;
    refined = static_cast<int>(seed);
  }
  EXPECT_GT(refined, 0) << "no seed's closing needed refining";
}

// The closer on two threads (the paired search's) gives the closer's
// numbers to the bit: the same steps, the same Jacobian columns, the same
// trajectory, whichever thread took which column (they take them as they
// come free); and its columns are the solver's own forward differences over
// the whole residual. On one thread the caller takes every column, either
// side's with its copy of the other's, so a column's value cannot depend on
// what the side simulated before it. The throw among obstacles too (each
// copy of a side shares a collision checker with the other side).
TEST(GapClosing, OnTwoThreadsIsTheSameToTheBit) {
  detail::ForkJoin two_threads(true);
  for (const char* file : {"problems/five_bar_throw.yaml", "problems/five_bar_throw_obstacle.yaml"}) {
    Problem problem = load_problem(testing::source_path(file));
    problem.planner.close_gap = false;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      problem.planner.seed = seed;
      const PlanResult raw = plan(problem);
      ASSERT_EQ(raw.status, PlanStatus::solved) << file << " seed " << seed;
      Trajectory one = raw.trajectory, two = raw.trajectory, reference = raw.trajectory;
      const GapClosingSettings& settings = problem.planner.gap_closing;
      const GapClosingResult a = close_gap(problem, one, settings);
      const GapClosingResult b = detail::close_gap(problem, two, settings, Termination(), two_threads);
      detail::ForkJoin one_thread(false);
      const GapClosingResult c =
          detail::close_gap(problem, reference, settings, Termination(), one_thread, /*own_jacobian=*/false);
      ASSERT_GT(a.iterations, 0) << file << " seed " << seed << ": nothing to close";
      for (const GapClosingResult* r : {&b, &c}) {
        EXPECT_EQ(r->closed, a.closed) << file << " seed " << seed;
        EXPECT_EQ(r->segments, a.segments);
        EXPECT_EQ(r->iterations, a.iterations);
        EXPECT_EQ(r->gap_after, a.gap_after);
      }
      EXPECT_EQ(testing::trajectory_values(two), testing::trajectory_values(one)) << file << " seed " << seed;
      EXPECT_EQ(testing::trajectory_values(reference), testing::trajectory_values(one)) << file << " seed " << seed;
    }
  }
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

// The lift with no gap closable: no Gauss-Newton steps allowed, one action
// (each refusal quick), a node cap rather than a time limit (the result must
// not depend on the build's speed).
Problem unclosable_lift(int max_nodes) {
  Problem problem = lift();
  problem.planner.close_gap = true;
  problem.planner.gap_closing.max_iterations = 0;
  problem.planner.gap_closing.segments = {1};
  problem.planner.max_nodes = max_nodes;
  problem.planner.time_limit = 600.0;
  return problem;
}

// A meeting whose gap stays open is no plan: with no Gauss-Newton steps
// allowed (and one action, so that each refusal is quick), no meeting
// closes, and the search goes on to its node cap (not a time limit: the
// result must not depend on the build's speed; 9 meetings in 300 nodes).
TEST(GapClosing, AMeetingThatCannotBeClosedIsNoPlan) {
  const Problem problem = unclosable_lift(300);
  const PlanResult r = plan(problem);
  EXPECT_EQ(r.status, PlanStatus::limit_reached);
  EXPECT_NE(r.message.find("no closed plan within the limits"), std::string::npos) << r.message;
  EXPECT_EQ(r.message.find("(1 meetings"), std::string::npos) << r.message;  // it went on after the first
  EXPECT_TRUE(r.trajectory.samples.empty());
}

// Where no gap closes, the trees meet in the same places again and again:
// a node whose meetings failed two closings takes part in no more, and the
// message counts those meetings apart from the ones tried (a node cap: the
// same search on any build).
TEST(GapClosing, ANodeThatFailedTwoClosingsTakesPartInNoMore) {
  const Problem problem = unclosable_lift(300);
  const PlanResult r = plan(problem);
  ASSERT_EQ(r.status, PlanStatus::limit_reached) << r.message;
  int tried = 0, skipped = 0;
  ASSERT_EQ(std::sscanf(r.message.c_str(), "no closed plan within the limits (%d meetings", &tried), 1) << r.message;
  const std::size_t more = r.message.find("s spent closing; ");
  ASSERT_NE(more, std::string::npos) << r.message;
  ASSERT_EQ(std::sscanf(r.message.c_str() + more, "s spent closing; %d more not tried", &skipped), 1) << r.message;
  EXPECT_GT(tried, 2);
  EXPECT_GT(skipped, 0) << r.message;
}

// A start tree that reaches the goal region needs no junction: with no
// gap closable, the plan is the start branch that came within the goal
// tolerance of the goal, as a plan of one tree (a node cap, not a time
// limit, so the result does not depend on the build's speed).
TEST(GapClosing, AStartTreeInTheGoalRegionIsAPlanWithoutAJunction) {
  Problem problem = unclosable_lift(50000);
  for (int threads : {1, 2}) {
    problem.planner.threads = threads;
    const PlanResult r = plan(problem);
    ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
    ASSERT_TRUE(r.gap_closing);
    EXPECT_FALSE(r.gap_closing->closed);
    EXPECT_TRUE(r.gap_closing->goal_region);
    EXPECT_FALSE(r.trajectory.junction);
    ASSERT_TRUE(r.goal_error);
    EXPECT_LT(*r.goal_error, problem.goal_tolerance);
    EXPECT_EQ(r.trajectory.samples.front().q, problem.start_q);
    const CheckReport report = check_trajectory(problem, r.trajectory);
    EXPECT_TRUE(report.passed()) << format_report(report, problem);
  }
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
    ASSERT_TRUE(r.gap_closing && (r.gap_closing->closed || r.gap_closing->goal_region)) << seed;
    if (r.gap_closing->closed)
      EXPECT_LE(r.trajectory.junction->gap, 1e-6);
    else
      EXPECT_FALSE(r.trajectory.junction) << seed;
    const CheckReport report = check_trajectory(problem, r.trajectory);
    EXPECT_TRUE(report.passed()) << format_report(report, problem);
    went_on = r.gap_closing->rejected_meetings >= 1;
    if (went_on) {
      EXPECT_GT(r.gap_closing->rejected_time_s, 0.0);
    }
  }
  EXPECT_TRUE(went_on) << "no seed met an unclosable gap first";
}

// Rosenbrock's valley as residuals: the minimum |r| = 0 at (1, 1), reached
// from (-1.2, 1) along a curved valley.
bool rosenbrock(const VecX& p, VecX& r) {
  r << 10.0 * (p[1] - p[0] * p[0]), 1.0 - p[0];
  return true;
}

TEST(BoxLeastSquares, FindsTheMinimumOfRosenbrocksValley) {
  VecX p(2);
  p << -1.2, 1.0;
  const BoxLeastSquaresResult result =
      box_least_squares(rosenbrock, VecX::Constant(2, -2.0), VecX::Constant(2, 2.0), 2, {200, 1e-12}, Termination(), p);
  EXPECT_LE(result.norm, 1e-12);
  EXPECT_NEAR(p[0], 1.0, 1e-9);
  EXPECT_NEAR(p[1], 1.0, 1e-9);
  EXPECT_GE(result.jacobians, 1);
  // One evaluation at the start, one per parameter per Jacobian, one per step.
  EXPECT_EQ(result.evaluations, 1 + 2L * result.jacobians + result.iterations);
}

TEST(BoxLeastSquares, ReachesAMinimumOnTheBoxsCorner) {
  // r = 0 on 3 p0 + p1 = 4, p2 = sin(p0 p1): within [-1, 1]^3 only at
  // (1, 1, sin 1), where two parameters sit at their bounds (as forces held
  // at their limits in the gap closer); steps towards it leave the box.
  const Residual residual = [](const VecX& p, VecX& r) {
    r << 3.0 * p[0] + p[1] - 4.0, p[2] - std::sin(p[0] * p[1]);
    return true;
  };
  VecX p = VecX::Zero(3);
  const BoxLeastSquaresResult result =
      box_least_squares(residual, VecX::Constant(3, -1.0), VecX::Constant(3, 1.0), 2, {200, 1e-12}, Termination(), p);
  EXPECT_LE(result.norm, 1e-12);
  EXPECT_TRUE((p.array() >= -1.0).all() && (p.array() <= 1.0).all()) << p.transpose();
  EXPECT_NEAR(p[0], 1.0, 1e-12);
  EXPECT_NEAR(p[1], 1.0, 1e-12);
  EXPECT_NEAR(p[2], std::sin(1.0), 1e-12);
}

// Rosenbrock's valley in n = 16 dimensions (Moré, Garbow and Hillstrom's
// extended function), from their standard start: the minimum is 0 at 1.
bool extended_rosenbrock(const VecX& p, VecX& r) {
  for (int i = 0; i + 1 < p.size(); i += 2) {
    r[i] = 10.0 * (p[i + 1] - p[i] * p[i]);
    r[i + 1] = 1.0 - p[i];
  }
  return true;
}

TEST(BoxLeastSquares, RetriesAStaleJacobianBeforeTakingAFreshOne) {
  const int n = 16;
  auto solve = [&](int retries) {
    VecX p(n);
    for (int i = 0; i < n; i += 2) p.segment<2>(i) << -1.2, 1.0;
    BoxLeastSquaresSettings settings{400, 1e-10};
    settings.stale_retries = retries;
    const BoxLeastSquaresResult result = box_least_squares(extended_rosenbrock, VecX::Constant(n, -3.0),
                                                           VecX::Constant(n, 3.0), n, settings, Termination(), p);
    EXPECT_LE(result.norm, 1e-10) << retries << " retries";
    EXPECT_LT((p - VecX::Ones(n)).norm(), 1e-8) << retries << " retries";
    return result;
  };
  const BoxLeastSquaresResult at_once = solve(0), retried = solve(4);
  // A retry costs one evaluation, a fresh Jacobian n: fewer of those.
  EXPECT_LT(retried.jacobians, at_once.jacobians);
  EXPECT_LT(retried.evaluations, at_once.evaluations);
}

TEST(BoxLeastSquares, StopsWhenTheTerminationSaysSoWithoutAnotherEvaluation) {
  for (const long stop_after : {1L, 2L, 3L, 5L, 8L}) {
    std::stop_source stop;
    long calls = 0;
    const Residual residual = [&](const VecX& p, VecX& r) {
      if (++calls == stop_after) stop.request_stop();
      return rosenbrock(p, r);
    };
    VecX p(2);
    p << -1.2, 1.0;
    const BoxLeastSquaresResult result = box_least_squares(residual, VecX::Constant(2, -2.0), VecX::Constant(2, 2.0), 2,
                                                           {}, Termination(1e9, stop.get_token()), p);
    EXPECT_EQ(result.evaluations, stop_after);
    EXPECT_EQ(calls, stop_after);
    EXPECT_TRUE(std::isfinite(result.norm));
  }
}

// Columns taken in parts are the columns taken at once, and a solve given
// them as its Jacobian is the solve with its own.
TEST(BoxLeastSquares, AJacobianInPartsIsTheJacobian) {
  const int n = 16;
  VecX p0(n);
  for (int i = 0; i < n; i += 2) p0.segment<2>(i) << -1.2, 1.0;
  const VecX lo = VecX::Constant(n, -3.0), hi = VecX::Constant(n, 3.0);
  VecX r(n);
  ASSERT_TRUE(extended_rosenbrock(p0, r));
  MatX whole(n, n), parts(n, n);
  long evaluations = 0;
  ASSERT_TRUE(forward_differences(extended_rosenbrock, p0, r, hi, 0, n, Termination(), whole, evaluations));
  EXPECT_EQ(evaluations, n);
  for (auto [begin, end] : {std::pair{0, 5}, {5, 11}, {11, 16}})
    ASSERT_TRUE(forward_differences(extended_rosenbrock, p0, r, hi, begin, end, Termination(), parts, evaluations));
  EXPECT_EQ(parts, whole);
  EXPECT_EQ(evaluations, 2 * n);
  // Each column against the closed form (r_i = 10 (p_i+1 - p_i^2), 1 - p_i).
  EXPECT_NEAR(whole(0, 0), -20.0 * p0[0], 1e-4);
  EXPECT_NEAR(whole(0, 1), 10.0, 1e-6);
  EXPECT_NEAR(whole(1, 0), -1.0, 1e-6);

  const Jacobian in_parts = [&](const VecX& p, const VecX& r_p, MatX& J, long& count) {
    return forward_differences(extended_rosenbrock, p, r_p, hi, 0, 7, Termination(), J, count) &&
           forward_differences(extended_rosenbrock, p, r_p, hi, 7, n, Termination(), J, count);
  };
  VecX p_own = p0, p_given = p0;
  const BoxLeastSquaresSettings settings{400, 1e-10};
  const BoxLeastSquaresResult own = box_least_squares(extended_rosenbrock, lo, hi, n, settings, Termination(), p_own);
  const BoxLeastSquaresResult given =
      box_least_squares(extended_rosenbrock, lo, hi, n, settings, Termination(), p_given, in_parts);
  EXPECT_EQ(p_given, p_own);
  EXPECT_EQ(given.iterations, own.iterations);
  EXPECT_EQ(given.jacobians, own.jacobians);
  EXPECT_EQ(given.evaluations, own.evaluations);
  EXPECT_LE(own.norm, 1e-10);
}

TEST(BoxLeastSquares, AnUndefinedResidualAtTheStartIsInfinite) {
  VecX p = VecX::Zero(2);
  const BoxLeastSquaresResult result =
      box_least_squares([](const VecX&, VecX&) { return false; }, VecX::Constant(2, -1.0), VecX::Constant(2, 1.0), 2,
                        {}, Termination(), p);
  EXPECT_EQ(result.norm, std::numeric_limits<double>::infinity());
  EXPECT_EQ(result.evaluations, 1);
  EXPECT_EQ(p, VecX::Zero(2));
}

}  // namespace
}  // namespace kinoatlas
