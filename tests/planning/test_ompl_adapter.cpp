// The OMPL adapter and the baseline's ambient propagation.
#include "test_support.hpp"
#include "../../src/planning/ompl/ambient_propagation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace kinoatlas {
namespace {

// The baseline's propagator is fixed-step projected RK4: its states are
// ProjectedRk4's, step for step.
TEST(AmbientPropagation, IsProjectedRk4InEqualSteps) {
  const Problem p = testing::shipped_problem("five_bar_throw");
  const StateManifold manifold(p.model, p.avoidance);
  DynamicsData dynamics(p.model);
  const VecX x0 = manifold.state_of(p.start_q, p.start_v, dynamics);
  detail::AmbientPropagation propagation(manifold, nullptr, manifold.b(x0) < 0 ? -1.0 : 1.0);
  const VecX u = VecX::Constant(p.model.na(), 3.0);
  VecX x = x0;
  std::vector<double> times;
  std::vector<VecX> states;
  ASSERT_TRUE(propagation.propagate(x, u, 0.0101, [&](double t, const VecX& s) {
    times.push_back(t);
    states.push_back(s);
  }));
  ASSERT_EQ(times.size(), 5u);  // ceil(0.0101 / 2.5e-3) equal steps
  ProjectedRk4 rk4(p.model);
  VecX q = p.start_q, v = p.start_v;
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_NEAR(times[k], 0.0101 * static_cast<double>(k + 1) / 5.0, 1e-15);
    rk4.step(p.model, q, v, u, 0.0101 / 5.0);
    EXPECT_LT((states[k] - manifold.state_of(q, v, dynamics)).norm(), 1e-13) << k;
  }
  EXPECT_EQ(x, states.back());
}

// With the margin just inside the start's |det(Phi_r)|, a push that lowers
// it is refused at the first step that would enter the margin, and the
// state stays at the last one outside it.
TEST(AmbientPropagation, RefusesTheFirstStepIntoTheMargin) {
  const Problem p = testing::shipped_problem("five_bar_throw");
  DynamicsData dynamics(p.model);
  const double det0 = 1.0 / StateManifold(p.model, p.avoidance).b_of(p.start_q, dynamics);
  const StateManifold manifold(p.model, {true, 0.999 * std::abs(det0)});
  const VecX x0 = manifold.state_of(p.start_q, p.start_v, dynamics);
  int refused = 0;
  for (double sign : {1.0, -1.0}) {
    detail::AmbientPropagation propagation(manifold, nullptr, det0 < 0 ? -1.0 : 1.0);
    const VecX u = sign * effort_limits(p.model);
    VecX x = x0;
    int steps = 0;
    if (propagation.propagate(x, u, 0.2, [&](double, const VecX&) { ++steps; })) continue;
    ++refused;
    EXPECT_TRUE(propagation.valid(x));
    EXPECT_LE(std::abs(manifold.b(x)) * manifold.avoidance().margin, 1.0);
    ProjectedRk4 rk4(p.model);  // the refused step, by hand
    VecX q = manifold.q(x), v = manifold.v(x);
    rk4.step(p.model, q, v, u, detail::kAmbientStep);
    EXPECT_GT(std::abs(manifold.b_of(q, dynamics)) * manifold.avoidance().margin, 1.0) << steps;
  }
  EXPECT_GE(refused, 1);
}

#ifdef KINOATLAS_TEST_OMPL
// An OMPL kind's plan of the pendulum swing-up, with what every kind must
// give: solved, by that kind, within the goal tolerance, accepted by check.
PlanResult checked_pendulum_plan(PlannerKind kind, const Problem& p) {
  PlanResult result = plan_with(p, kind);
  EXPECT_TRUE(result.solved()) << result.message;
  EXPECT_EQ(result.planner, kind);
  EXPECT_TRUE(result.goal_error && *result.goal_error <= p.goal_tolerance);
  EXPECT_GT(result.stats.nodes, 1);
  const CheckReport report = check_trajectory(p, result.trajectory);
  EXPECT_TRUE(report.passed()) << format_report(report, p);
  return result;
}

Problem pendulum_for_ompl() {
  Problem p = testing::shipped_problem("pendulum_swing_up");
  p.planner.time_limit = 20.0;
  return p;
}

// The baseline's samples are its propagator's: each is one projected RK4
// step from the one before.
TEST(OmplAdapter, AmbientKpiecePlansWhatCheckAcceptsInFixedSteps) {
  const Problem p = pendulum_for_ompl();
  const PlanResult result = checked_pendulum_plan(PlannerKind::ompl_kpiece_ambient, p);
  EXPECT_EQ(result.stats.charts, 0);
  ProjectedRk4 rk4(p.model);
  const auto& samples = result.trajectory.samples;
  ASSERT_GT(samples.size(), 10u);
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < samples.size(); ++k) {
    const double h = samples[k + 1].t - samples[k].t;
    EXPECT_NEAR(h, detail::kAmbientStep, 1e-12) << k;
    VecX q = samples[k].q, v = samples[k].v;
    rk4.step(p.model, q, v, samples[k].u, h);
    worst = std::max({worst, (q - samples[k + 1].q).norm(), (v - samples[k + 1].v).norm()});
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(OmplAdapter, KpieceThroughTheLibraryPlansWhatCheckAccepts) {
  const PlanResult result = checked_pendulum_plan(PlannerKind::ompl_kpiece, pendulum_for_ompl());
  EXPECT_FALSE(result.trajectory.junction);  // one tree
}

// The progress callback is called while OMPL plans, and false from it
// cancels the plan at once (Python's Ctrl-C arrives so).
TEST(OmplAdapter, AProgressCallbackThatSaysStopCancelsThePlan) {
  Problem p = pendulum_for_ompl();
  p.goal_tolerance = 1e-9;  // never reached: only the callback ends the plan
  p.planner.time_limit = 60.0;
  PlanControl control;
  control.progress_interval = 0.05;
  int calls = 0;
  double last_time = -1.0;
  control.progress = [&](const PlannerStats& s) {
    EXPECT_GT(s.planning_time_s, last_time);
    EXPECT_GT(s.nodes, 0);
    EXPECT_GT(s.best_gap, p.goal_tolerance);
    last_time = s.planning_time_s;
    return ++calls < 3;
  };
  const PlanResult result = plan_with(p, PlannerKind::ompl_kpiece_ambient, control);
  EXPECT_EQ(result.status, PlanStatus::cancelled) << result.message;
  EXPECT_EQ(calls, 3);
  EXPECT_LT(result.stats.planning_time_s, 30.0);  // not the time limit (a bound for slow builds, not a timing)
}

TEST(OmplAdapter, RunsOnOneThreadOnly) {
  Problem p = pendulum_for_ompl();
  p.planner.threads = 2;
  try {
    plan_with(p, PlannerKind::ompl_kpiece);
    ADD_FAILURE() << "planned on two threads";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "planner.threads");
  }
}
#else
TEST(OmplAdapter, IsAnInputErrorWhenNotBuiltIn) {
  EXPECT_FALSE(planner_available(PlannerKind::ompl_kpiece));
  EXPECT_THROW(plan_with(testing::shipped_problem("pendulum_swing_up"), PlannerKind::ompl_kpiece), InputError);
}
#endif

}  // namespace
}  // namespace kinoatlas
