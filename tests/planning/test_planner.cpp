// The planner end to end on the small problems, its determinism, and the
// independent check catching tampered plans.
#include "test_support.hpp"

#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/model/kinematics.hpp>
#include <kinoatlas/planning/planner.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include "../../src/planning/search/search_monitor.hpp"
#include "../../src/planning/search/search_race.hpp"
#include "../../src/planning/search/search_schedule.hpp"

#include <gtest/gtest.h>

#include <set>

namespace kinoatlas {
namespace {

// The searches are deterministic; the problem's time limit is lifted so that
// their outcome does not depend on the build's speed (the sanitizer build is
// about 50 times slower than the release build).
Problem problem(const std::string& name) {
  Problem p = testing::shipped_problem(name);
  p.planner.time_limit = 1e4;
  return p;
}

// One plan per problem, shared by the tests that only read it.
const PlanResult& planned(const std::string& name) {
  static std::map<std::string, PlanResult> cache;
  auto found = cache.find(name);
  if (found == cache.end()) found = cache.emplace(name, plan(problem(name))).first;
  return found->second;
}

class SmallProblem : public ::testing::TestWithParam<std::string> {};

TEST_P(SmallProblem, IsPlannedAndPassesTheCheck) {
  const Problem p = problem(GetParam());
  const PlanResult& result = planned(GetParam());
  ASSERT_EQ(result.status, PlanStatus::solved) << result.message;
  const Trajectory& t = result.trajectory;
  const CheckReport report = check_trajectory(p, t);
  EXPECT_TRUE(report.passed()) << format_report(report, p);
  EXPECT_LT(report.max_resimulation_q, 1e-6);  // far inside the 1e-3 tolerance
  EXPECT_FALSE(report.det_sign_changes);
  EXPECT_GT(t.samples.back().t, 1.0);  // it had to swing
  ASSERT_TRUE(t.junction);
  EXPECT_LT(t.junction->gap, p.goal_tolerance);
  EXPECT_EQ(result.stats.seed, p.planner.seed);
  for (std::size_t i = 1; i < t.samples.size(); ++i) EXPECT_LE(t.samples[i].t - t.samples[i - 1].t, 0.05 + 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Shipped, SmallProblem, ::testing::Values("four_bar_lift", "pendulum_swing_up"));

TEST(Planner, SameSeedGivesTheSamePlan) {
  const Problem p = problem("four_bar_lift");
  const PlanResult again = plan(p);
  ASSERT_EQ(again.status, PlanStatus::solved);
  const PlanResult& first = planned("four_bar_lift");
  EXPECT_EQ(testing::trajectory_values(first.trajectory), testing::trajectory_values(again.trajectory));
  EXPECT_EQ(first.stats.nodes, again.stats.nodes);
  EXPECT_EQ(first.stats.iterations, again.stats.iterations);
  ASSERT_TRUE(first.gap_closing && again.gap_closing);
  EXPECT_EQ(first.gap_closing->iterations, again.gap_closing->iterations);
}

TEST(Planner, DifferentSeedsGiveDifferentPlans) {
  Problem p = problem("four_bar_lift");
  p.planner.seed = 2;
  const PlanResult other = plan(p);
  ASSERT_EQ(other.status, PlanStatus::solved);
  EXPECT_NE(testing::trajectory_values(other.trajectory),
            testing::trajectory_values(planned("four_bar_lift").trajectory));
}

TEST(Planner, SingleTreeAlsoSolvesTheLift) {
  Problem p = problem("four_bar_lift");
  p.planner.bidirectional = false;
  const PlanResult result = plan(p);
  ASSERT_EQ(result.status, PlanStatus::solved) << result.message;
  EXPECT_FALSE(result.trajectory.junction);
  EXPECT_TRUE(check_trajectory(p, result.trajectory).passed());
}

// The five-bar's other assembly of the same actuator angles: Q reflected
// across the line through the elbows, which flips the sign of q3.
VecX mirrored_five_bar(const Model& model, const VecX& q) {
  PathKinematics walk(model);
  const Vec2 a = link_point_position(model, model.link_index("link3"), Vec3::Zero(), q, walk);
  const Vec2 b = link_point_position(model, model.link_index("link5"), Vec3::Zero(), q, walk);
  const double elbow_line = std::atan2(-(b - a).y(), (b - a).x());  // clockwise-positive angle
  const double phi3 = q[0] + q[1], phi5 = phi3 + q[2] + q[3];
  VecX m = q;
  m[1] = 2 * elbow_line - phi3 - q[0];
  m[2] = -q[2];
  m[3] = phi5 - (2 * elbow_line - phi3 - q[2]);
  return m;
}

TEST(Planner, ReportsOppositeSingularitySignsAtOnce) {
  Problem p = problem("five_bar_throw");
  DynamicsData data(p.model);
  VecX q = mirrored_five_bar(p.model, p.goal_q), v = VecX::Zero(5);
  accept_state(p.model, q, v, {"test", 0, "q", "v"});  // it closes the loop
  EXPECT_LT(singularity_function(p.model, q, data) * singularity_function(p.model, p.start_q, data), 0.0);
  p.goal_q = q;
  p.goal_v = v;
  const PlanResult result = plan(p);
  EXPECT_EQ(result.status, PlanStatus::no_solution_exists);
  EXPECT_NE(result.message.find("opposite signs"), std::string::npos);
  EXPECT_EQ(result.stats.iterations, 0);
  EXPECT_TRUE(result.trajectory.samples.empty());
}

TEST(Planner, GivesUpAtTheTimeLimit) {
  Problem p = problem("four_bar_lift");
  p.goal_tolerance = 1e-9;  // unreachable in practice
  p.planner.time_limit = 0.3;
  const PlanResult result = plan(p);
  EXPECT_EQ(result.status, PlanStatus::limit_reached);
  EXPECT_TRUE(result.trajectory.samples.empty());
  EXPECT_GT(result.stats.nodes, 2);
  EXPECT_NE(result.message.find("no plan within the limits"), std::string::npos);
}

TEST(Planner, RecordsHowTheCostGrows) {
  Problem p = problem("pendulum_swing_up");
  // One tree towards random targets only: it will not come within 1e-12 of
  // the goal (steered towards one point, even the swing-up's 2-d state space
  // is closed in on to 1e-9), so it grows to the cap.
  p.goal_tolerance = 1e-12;
  p.planner.bidirectional = false;
  p.planner.goal_bias = p.planner.connect_bias = 0.0;
  p.planner.max_nodes = 5000;
  const PlanResult result = plan(p);
  EXPECT_EQ(result.status, PlanStatus::limit_reached);
  const std::vector<GrowthPoint>& growth = result.stats.growth;
  ASSERT_EQ(growth.size(), 3u);
  const int marks[] = {1000, 2000, 5000};
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(growth[i].nodes, marks[i]);
    EXPECT_EQ(growth[i].nodes, marks[i]);  // one tree: one node per iteration at most
    EXPECT_GT(growth[i].nearest_time_s, 0.0);
    EXPECT_LT(growth[i].nearest_time_s, growth[i].time_s);
#ifndef KINOATLAS_TEST_SANITIZED           // AddressSanitizer's allocator is not malloc's: no heap figures
    EXPECT_GT(growth[i].heap_bytes, 0.0);  // nodes and charts take memory
    if (i > 0) {
      EXPECT_GT(growth[i].heap_bytes, growth[i - 1].heap_bytes);
    }
#endif
    if (i > 0) {
      EXPECT_GT(growth[i].iterations, growth[i - 1].iterations);
      EXPECT_GT(growth[i].time_s, growth[i - 1].time_s);
    }
  }
  EXPECT_EQ(result.stats.nodes, 5000);
  // Two trees pass a mark by up to a node; the tables group by the mark.
  for (const auto& [nodes, mark] : std::vector<std::pair<int, int>>{
           {1000, 1000}, {1001, 1000}, {1999, 1000}, {2000, 2000}, {5001, 5000}, {10001, 10000}, {2000000, 2000000}})
    EXPECT_EQ(detail::growth_mark_of(nodes), mark) << nodes;
}

TEST(Planner, EffortReserveLeavesPartOfEveryLimitUnused) {
  Problem p = problem("four_bar_lift");
  p.planner.effort_reserve = 0.2;
  const PlanResult result = plan(p);
  ASSERT_EQ(result.status, PlanStatus::solved) << result.message;
  const CheckReport report = check_trajectory(p, result.trajectory);
  EXPECT_TRUE(report.passed()) << format_report(report, p);
  EXPECT_LE(report.max_effort_ratio, 0.8 + 1e-12);
  EXPECT_GT(report.max_effort_ratio, 0.7);  // steered forces still go to the (reduced) limit
  // The problem itself keeps its limits: only the search sees the reduced ones.
  EXPECT_EQ(planning_problem(p).model.joints[p.model.actuated[0]].effort_limit,
            0.8 * p.model.joints[p.model.actuated[0]].effort_limit);
}

// planner.simulated_actions: 0 and the candidate count both simulate every
// candidate (the same search); the default, 1, simulates the best-predicted
// one, another search that solves. Random candidates have no prediction:
// all of them are simulated whatever the setting.
TEST(Planner, SimulatedActionsChooseByThePrediction) {
  Problem p = problem("four_bar_lift");
  EXPECT_EQ(p.planner.simulated_actions, 1);  // the default
  p.planner.simulated_actions = 0;
  const PlanResult all = plan(p);
  ASSERT_EQ(all.status, PlanStatus::solved) << all.message;
  p.planner.simulated_actions = p.planner.candidates(p.model);
  const PlanResult counted = plan(p);
  ASSERT_EQ(counted.status, PlanStatus::solved) << counted.message;
  EXPECT_EQ(testing::trajectory_values(all.trajectory), testing::trajectory_values(counted.trajectory));
  const PlanResult& best = planned("four_bar_lift");
  ASSERT_EQ(best.status, PlanStatus::solved) << best.message;
  EXPECT_NE(best.stats.nodes, all.stats.nodes);
  p.planner.simulated_actions = 1;
  EXPECT_EQ(p.planner.simulated(p.model), 1);
  p.planner.steering = Steering::random;
  EXPECT_EQ(p.planner.simulated(p.model), p.planner.candidates(p.model));
}

// planner.always_extend: an iteration grows each tree by a node unless its
// best-predicted action is refused (a limit, the margin); without it only
// motions that come closer to their targets do. The trees are grown to
// 800 nodes without meeting (no meeting reaches the goal tolerance).
TEST(Planner, AlwaysExtendGrowsBothTreesMostIterations) {
  Problem p = problem("five_bar_throw");
  p.goal_tolerance = 1e-9;
  p.planner.max_nodes = 800;
  EXPECT_TRUE(p.planner.always_extend);  // the default
  const PlanResult always = plan(p);
  ASSERT_EQ(always.status, PlanStatus::limit_reached) << always.message;
  p.planner.always_extend = false;
  const PlanResult closer = plan(p);
  ASSERT_EQ(closer.status, PlanStatus::limit_reached) << closer.message;
  // Nodes per iteration (two extensions each, the goal tree keeping up: it
  // took all 827 turns and 1,350 of 1,359; an action a sibling already ran
  // adds none either way): measured 0.97 and 0.59.
  EXPECT_GT(always.stats.nodes, 0.8 * always.stats.iterations);
  EXPECT_LT(closer.stats.nodes, 0.7 * closer.stats.iterations);
}

// The goal tree takes its turn only while its extensions add nodes at least
// half as often as the start tree's. Grown backward from the throw's fast
// release with 8 N m, its frontier repeats saturated motions and it falls
// behind (measured: about 0.4 as many nodes per extension); with 15 N m it
// keeps up and takes every turn. On two threads its lane grows throughout.
TEST(Planner, AGoalTreeThatAddsFewNodesPerExtensionSkipsTurns) {
  const auto grown = [](double effort_limit, int threads) {
    Problem p = problem("five_bar_throw");
    for (int j : p.model.actuated) p.model.joints[j].effort_limit = effort_limit;
    p.goal_tolerance = 1e-9;
    p.planner.max_nodes = 3000;
    p.planner.threads = threads;
    const PlanResult r = plan(p);
    EXPECT_EQ(r.status, PlanStatus::limit_reached) << r.message;
    return r.stats;
  };
  const PlannerStats weak = grown(8.0, 1), strong = grown(15.0, 1), paired = grown(8.0, 2);
  EXPECT_LT(weak.goal_tree_extensions, 0.8 * weak.iterations);
  EXPECT_GE(weak.goal_tree_extensions, 0.1 * weak.iterations);
  EXPECT_GE(strong.goal_tree_extensions, strong.iterations - 1);
  EXPECT_GE(paired.goal_tree_extensions, 0.5 * paired.iterations);
}

// A motion that ends where a sibling's does is not added: the throw's
// saturated steering repeats motions often (about one in four).
TEST(Planner, ARepeatedMotionIsNotAdded) {
  Problem p = problem("five_bar_throw");
  p.goal_tolerance = 1e-9;
  p.planner.max_nodes = 300;
  const PlanResult r = plan(p);
  ASSERT_EQ(r.status, PlanStatus::limit_reached) << r.message;
  EXPECT_GT(r.stats.repeated_motions, r.stats.nodes / 10);
}

TEST(Planner, RandomSteeringIsTheReferencesAndAlsoSolves) {
  Problem p = problem("four_bar_lift");
  EXPECT_EQ(p.planner.steering, Steering::linearised);  // the default
  p.planner.steering = Steering::random;
  const PlanResult random = plan(p);
  ASSERT_EQ(random.status, PlanStatus::solved) << random.message;
  EXPECT_TRUE(check_trajectory(p, random.trajectory).passed());
  // Not the same search as the default one.
  EXPECT_NE(random.stats.nodes, planned("four_bar_lift").stats.nodes);
}

// --- several searches for one plan (planner.threads) -------------------------

TEST(SearchRace, TheFewestIterationsWinThenTheLowestIndex) {
  detail::SearchRace race(8);
  EXPECT_EQ(race.winner(), -1);
  EXPECT_FALSE(race.lost(1000000, 5));
  race.finished(40, 3);
  EXPECT_EQ(race.winner(), 3);
  EXPECT_FALSE(race.lost(38, 7));  // its next iteration may still meet (39 < 40)
  EXPECT_TRUE(race.lost(39, 7));   // it would meet at 40 at best: a tie, and 7 > 3
  EXPECT_FALSE(race.lost(39, 1));  // a tie at 40 goes to the lower index
  EXPECT_TRUE(race.lost(40, 1));
  race.finished(40, 1);
  EXPECT_EQ(race.winner(), 1);
  race.finished(41, 0);  // later: does not win
  EXPECT_EQ(race.winner(), 1);
}

// A search closing a meeting's gap is stopped once another has met in fewer
// iterations (or as many, with a lower index), never before.
TEST(SearchRace, AClosingThatCanNoLongerWinIsStopped) {
  detail::SearchRace race(5);
  const std::stop_token late = race.closing(50, 2);
  const std::stop_token early = race.closing(30, 3);
  const std::stop_token tie_lower = race.closing(40, 0);
  EXPECT_FALSE(late.stop_requested());
  race.finished(40, 1);
  EXPECT_TRUE(late.stop_requested());                 // 50 > 40
  EXPECT_FALSE(early.stop_requested());               // 30 < 40: it may still win
  EXPECT_FALSE(tie_lower.stop_requested());           // a tie at 40, and 0 < 1
  EXPECT_TRUE(race.closing(45, 4).stop_requested());  // begun after the finish: stopped at once
  race.finished(30, 3);
  EXPECT_TRUE(tie_lower.stop_requested());
  EXPECT_EQ(race.winner(), 3);

  // A termination with the token stops when it does, the outer one not.
  std::stop_source loser;
  const Termination outer;
  const Termination closing = outer.or_stopped_by(loser.get_token());
  EXPECT_FALSE(closing());
  loser.request_stop();
  EXPECT_TRUE(closing());
  EXPECT_TRUE(closing.cancelled());
  EXPECT_FALSE(outer());
}

TEST(SearchRace, SeedsOfTheSearches) {
  EXPECT_EQ(search_seed(17, 0), 17u);  // one thread is the plain search
  std::set<std::uint64_t> seeds;
  for (std::uint64_t seed : {0ull, 1ull, 2ull, (1ull << 63) - 1})
    for (int k = 0; k < 64; ++k) {
      const std::uint64_t s = search_seed(seed, k);
      EXPECT_LT(s, 1ull << 63);
      seeds.insert(s);
    }
  EXPECT_EQ(seeds.size(), 4u * 64u);
}

// Two threads grow a tree each, each reading of the other only what it
// had published a fixed lag of work earlier: the plan is that of the same
// steps on one thread, bit for bit, in strict turns or in turns of random
// lengths (one lane running up to eight extensions ahead, as unequal cores
// would let it); a search of its own, not the one of the alternating loop.
TEST(Threads, TwoGrowATreeEachAsOneThreadWould) {
  std::vector<std::string> names = {"five_bar_throw", "pendulum_swing_up"};
#ifndef KINOATLAS_TEST_SANITIZED        // the Delta's plans take minutes under the sanitizers
  names.push_back("delta_pick_place");  // seed 1: one lane's extensions far cheaper than the other's
#endif
  for (const std::string& name : names) {
    Problem p = problem(name);
    p.planner.threads = 2;
    p.planner.time_limit = 30.0;  // a lane waiting for ever fails, not hangs
    const PlanResult paired = plan(p);
    ASSERT_EQ(paired.status, PlanStatus::solved) << name << ": " << paired.message;
    EXPECT_EQ(paired.stats.threads, 2);
    EXPECT_EQ(paired.stats.search_seed, p.planner.seed);
    EXPECT_TRUE(check_trajectory(p, paired.trajectory).passed()) << name;
    for (detail::Schedule turns : {detail::Schedule::paired_on_one_thread, detail::Schedule::paired_in_random_turns}) {
      const PlanResult serial = detail::search(planning_problem(p), {}, turns);
      ASSERT_EQ(serial.status, PlanStatus::solved) << name;
      EXPECT_EQ(testing::trajectory_values(paired.trajectory), testing::trajectory_values(serial.trajectory)) << name;
      EXPECT_EQ(paired.stats.iterations, serial.stats.iterations) << name;
      EXPECT_EQ(paired.stats.start_tree_nodes, serial.stats.start_tree_nodes) << name;
      EXPECT_EQ(paired.stats.goal_tree_nodes, serial.stats.goal_tree_nodes) << name;
      EXPECT_EQ(paired.stats.charts, serial.stats.charts) << name;
    }
    p.planner.threads = 1;
    EXPECT_NE(testing::trajectory_values(paired.trajectory), testing::trajectory_values(plan(p).trajectory)) << name;
  }
}

// The node limit ends the paired search at the same point on two threads
// as in turns on one: the start lane posts it as an event at its logical
// time, as it sees both trees (the goal tree a lag earlier), and both lanes
// stop a lag after it.
TEST(Threads, TheNodeLimitStopsBothLanesWhereOneThreadWould) {
  Problem p = problem("five_bar_throw");
  p.goal_tolerance = 1e-9;  // no meeting
  p.planner.max_nodes = 800;
  p.planner.threads = 2;
  const PlanResult paired = plan(p);
  ASSERT_EQ(paired.status, PlanStatus::limit_reached) << paired.message;
  EXPECT_GE(paired.stats.nodes, 800);
  EXPECT_LE(paired.stats.nodes, 830);  // a lag (about two extensions) and one extension per lane beyond it
  for (detail::Schedule turns : {detail::Schedule::paired_on_one_thread, detail::Schedule::paired_in_random_turns}) {
    const PlanResult serial = detail::search(planning_problem(p), {}, turns);
    EXPECT_EQ(serial.status, PlanStatus::limit_reached);
    EXPECT_EQ(serial.stats.start_tree_nodes, paired.stats.start_tree_nodes);
    EXPECT_EQ(serial.stats.goal_tree_nodes, paired.stats.goal_tree_nodes);
    EXPECT_EQ(serial.stats.iterations, paired.stats.iterations);
  }
}

TEST(Threads, SpentAsTwoPerSearchOfTwoTrees) {
  PlannerSettings s;
  for (auto [threads, searches] : {std::pair{1, 1}, {2, 1}, {3, 2}, {4, 2}, {5, 3}, {64, 32}}) {
    s.threads = threads;
    EXPECT_EQ(search_count(s), searches) << threads;
  }
  s.bidirectional = false;  // one tree: a thread per search
  s.threads = 5;
  EXPECT_EQ(search_count(s), 5);
}

// The plan of several searches is the plan of the one of them that met in
// fewer iterations, planned alone: the race changes when a search stops,
// never what it does. With 4 threads both searches grow a tree per thread;
// with 3, search 1 has one thread.
TEST(Threads, ThePlanIsThatOfTheSearchThatMetFirst) {
  for (int threads : {3, 4}) {
    Problem p = problem("pendulum_swing_up");
    p.planner.seed = 2;  // search 1 meets first
    p.planner.threads = threads;
    const PlanResult raced = plan(p);
    ASSERT_EQ(raced.status, PlanStatus::solved) << raced.message;
    EXPECT_EQ(raced.stats.threads, threads);
    EXPECT_EQ(raced.stats.seed, 2u);
    EXPECT_TRUE(check_trajectory(p, raced.trajectory).passed());

    std::vector<PlanResult> alone;
    for (int k = 0; k < 2; ++k) {
      p.planner.seed = search_seed(2, k);
      p.planner.threads = k == 1 && threads == 3 ? 1 : 2;
      alone.push_back(plan(p));
      ASSERT_EQ(alone.back().status, PlanStatus::solved);
    }
    const int winner = alone[1].stats.iterations < alone[0].stats.iterations ? 1 : 0;
    EXPECT_EQ(winner, 1) << threads;  // the case where the race matters
    EXPECT_EQ(raced.stats.search_seed, search_seed(2, winner));
    EXPECT_EQ(raced.stats.iterations, alone[winner].stats.iterations);
    EXPECT_EQ(testing::trajectory_values(raced.trajectory), testing::trajectory_values(alone[winner].trajectory));
  }
}

TEST(Threads, SameSeedAndCountGiveTheSamePlan) {
  Problem p = problem("pendulum_swing_up");
  for (int threads : {2, 3, 5}) {  // more threads than cores: the outcome still does not depend on timing
    p.planner.threads = threads;
    const PlanResult first = plan(p), again = plan(p);
    ASSERT_EQ(first.status, PlanStatus::solved);
    EXPECT_EQ(testing::trajectory_values(first.trajectory), testing::trajectory_values(again.trajectory));
    EXPECT_EQ(first.stats.search_seed, again.stats.search_seed);
  }
}

TEST(Threads, CountIsOneToSixtyFour) {
  Problem p = problem("pendulum_swing_up");
  for (int bad : {0, 65}) {
    p.planner.threads = bad;
    try {
      plan(p);
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "planner.threads");
    }
  }
}

// --- the check catches tampering ---------------------------------------------

struct Tampering : ::testing::Test {
  Problem p = problem("four_bar_lift");
  Trajectory t = planned("four_bar_lift").trajectory;
  void SetUp() override { ASSERT_TRUE(check_trajectory(p, t).passed()); }
  bool fails_with(const std::string& failure) {
    const CheckReport r = check_trajectory(p, t);
    for (const std::string& f : r.failures)
      if (f.find(failure) != std::string::npos) return true;
    ADD_FAILURE() << "expected a failure '" << failure << "':\n" << format_report(r, p);
    return false;
  }
};

TEST_F(Tampering, ChangedAction) {
  t.samples[10].u[0] = -t.samples[10].u[0] + 1.0;
  EXPECT_TRUE(fails_with("re-simulated"));
}

TEST_F(Tampering, ActionOverItsLimit) {
  t.samples[5].u[0] = 10.5;
  EXPECT_TRUE(fails_with("actuator force exceeds"));
}

TEST_F(Tampering, VelocityOverItsLimit) {
  t.samples[20].v *= 1e3;
  EXPECT_TRUE(fails_with("joint velocity exceeds"));
}

TEST_F(Tampering, SampleMovedOffTheManifold) {
  t.samples[30].q[1] += 0.01;
  EXPECT_TRUE(fails_with("loop-closure residual"));
}

TEST_F(Tampering, WrongStart) {
  t.samples[0].q[0] += 1e-3;
  EXPECT_TRUE(fails_with("not the start state"));
}

// The throw's five-bar swung from near its goal through q3 = 0, simulated
// without avoidance.
SimulationResult swing_across_the_singularity(const Problem& p) {
  SimulationRequest request;
  request.q0 = p.goal_q;
  request.v0 = 0.2 * p.goal_v;
  request.u = (VecX(2) << 4.0, -6.0).finished();
  request.duration = 0.7;
  request.avoidance.enabled = false;
  accept_state(p.model, request.q0, request.v0, {"test", 0, "q", "v"});
  return simulate(p.model, request);
}

// A swing simulated without avoidance through q3 = 0, checked against a
// problem that demands avoidance.
TEST(CheckSingularity, CrossingIsCaught) {
  Problem p = problem("five_bar_throw");
  const SimulationResult simulated = swing_across_the_singularity(p);
  ASSERT_TRUE(simulated.completed);
  const Trajectory& t = simulated.trajectory;
  p.start_q = t.samples.front().q;
  p.start_v = t.samples.front().v;
  p.goal_q = t.samples.back().q;
  p.goal_v = t.samples.back().v;
  const CheckReport r = check_trajectory(p, t);
  EXPECT_TRUE(r.det_sign_changes);
  bool reported = false;
  for (const std::string& f : r.failures) reported |= f.find("changes sign") != std::string::npos;
  EXPECT_TRUE(reported) << format_report(r, p);
  // Without avoidance the same motion is a valid plan.
  p.avoidance.enabled = false;
  EXPECT_TRUE(check_trajectory(p, t).passed()) << format_report(check_trajectory(p, t), p);
}

// The pendulum released from rest at q0 and let swing for `duration`: a
// motion whose velocity peaks between its ends (or whose angle does, when
// thrown up from the bottom with v0), as a trajectory of its two ends only
// (`ends`) or of every simulated sample.
struct Swing {
  Problem problem;
  Trajectory all, ends;
  double peak_v = 0.0, peak_q = 0.0;
};

Swing swing(double q0, double v0, double duration) {
  Swing s{problem("pendulum_swing_up"), {}, {}};
  SimulationRequest request;
  request.q0 = VecX::Constant(1, q0);
  request.v0 = VecX::Constant(1, v0);
  request.u = VecX::Zero(1);
  request.duration = duration;
  const SimulationResult simulated = simulate(s.problem.model, request);
  EXPECT_TRUE(simulated.completed);
  s.all = simulated.trajectory;
  for (const Sample& x : s.all.samples) {
    s.peak_v = std::max(s.peak_v, std::abs(x.v[0]));
    s.peak_q = std::max(s.peak_q, x.q[0]);
  }
  s.ends = s.all;
  s.ends.samples = {s.all.samples.front(), s.all.samples.back()};
  s.problem.start_q = s.all.samples.front().q;
  s.problem.start_v = s.all.samples.front().v;
  s.problem.goal_q = s.all.samples.back().q;
  s.problem.goal_v = s.all.samples.back().v;
  return s;
}

bool reports(const CheckReport& r, const std::string& failure) {
  return std::any_of(r.failures.begin(), r.failures.end(),
                     [&](const std::string& f) { return f.find(failure) != std::string::npos; });
}

// A sample beyond a joint's position limits fails the check, as the planner
// refuses it (a lift plan reaching q1 = 2.28 passed against q1 <= 2.0).
TEST(CheckLimits, ASampleBeyondAPositionLimitFails) {
  Swing s = swing(0.0, 2.0, 1.0);
  ASSERT_GT(s.peak_q, 0.3);
  const CheckReport within = check_trajectory(s.problem, s.all);
  EXPECT_TRUE(within.passed()) << format_report(within, s.problem);
  s.problem.model.joints[0].upper = 0.5 * s.peak_q;
  const CheckReport r = check_trajectory(s.problem, s.all);
  EXPECT_TRUE(reports(r, "a sample is outside theta's position limits")) << format_report(r, s.problem);
  EXPECT_NEAR(r.max_position_excess_samples, 0.5 * s.peak_q, 1e-2);
  s.problem.model.joints[0].upper.reset();
  s.problem.model.joints[0].lower = 0.5 * s.peak_q;  // the other side: the start is below it
  EXPECT_TRUE(reports(check_trajectory(s.problem, s.all), "position limits"));
}

// Samples far apart are held to the limits along the re-simulated motion
// between them: a swing whose ends are at rest and within every limit, but
// whose velocity (or angle) between them goes beyond it, fails.
TEST(CheckLimits, TheMotionBetweenSamplesIsHeldToTheVelocityLimit) {
  Swing s = swing(1.0, 0.0, 1.0);  // down through the bottom and up the other side
  ASSERT_LT(std::abs(s.ends.samples.back().v[0]), 0.5 * s.peak_v);
  ASSERT_LT(std::abs(s.ends.samples.front().v[0]), 0.5 * s.peak_v);
  CheckReport r = check_trajectory(s.problem, s.ends);
  EXPECT_TRUE(r.passed()) << format_report(r, s.problem);
  EXPECT_NEAR(r.max_interval, 1.0, 1e-9);
  s.problem.model.joints[0].velocity_limit = 0.5 * s.peak_v;
  r = check_trajectory(s.problem, s.ends);
  EXPECT_LE(r.max_velocity_ratio, 1.0);  // the samples keep it
  EXPECT_TRUE(reports(r, "exceeds a joint's velocity limit between samples")) << format_report(r, s.problem);
  EXPECT_NEAR(r.max_velocity_excess_resimulated, 0.5 * s.peak_v, 0.02 * s.peak_v);
}

TEST(CheckLimits, TheMotionBetweenSamplesIsHeldToThePositionLimits) {
  Swing s = swing(0.0, 3.0, 1.0);  // up and back down
  ASSERT_LT(s.ends.samples.back().q[0], 0.5 * s.peak_q);
  EXPECT_TRUE(check_trajectory(s.problem, s.ends).passed());
  s.problem.model.joints[0].upper = 0.5 * s.peak_q;
  const CheckReport r = check_trajectory(s.problem, s.ends);
  EXPECT_EQ(r.max_position_excess_samples, 0.0);
  EXPECT_TRUE(reports(r, "leaves theta's position limits between samples")) << format_report(r, s.problem);
}

// The singularity margin holds between samples too: the five-bar driven
// across its singularity, as a trajectory of two samples that both keep the
// margin, fails because the motion between them enters it.
TEST(CheckLimits, TheMotionBetweenSamplesIsHeldToTheSingularityMargin) {
  Problem p = problem("five_bar_throw");
  const SimulationResult simulated = swing_across_the_singularity(p);
  ASSERT_TRUE(simulated.completed);
  Trajectory t = simulated.trajectory;
  t.samples = {t.samples.front(), t.samples.back()};
  for (Sample& x : t.samples) x.b.reset();
  DynamicsData data(p.model);
  const double det_ends = std::min(std::abs(singularity_function(p.model, t.samples.front().q, data)),
                                   std::abs(singularity_function(p.model, t.samples.back().q, data)));
  p.avoidance.margin = 0.5 * det_ends;
  p.start_q = t.samples.front().q, p.start_v = t.samples.front().v;
  p.goal_q = t.samples.back().q, p.goal_v = t.samples.back().v;
  const CheckReport r = check_trajectory(p, t);
  EXPECT_GE(r.min_abs_det_samples, p.avoidance.margin);
  EXPECT_LT(r.min_abs_det_resimulated, 0.1 * p.avoidance.margin);
  EXPECT_TRUE(reports(r, "enters the singularity margin between samples")) << format_report(r, p);
}

}  // namespace
}  // namespace kinoatlas
