// Integration on the manifold through charts: no drift, reversibility, the
// singularity margin as a hard stop, equivalence with the plain state space.
#include "test_support.hpp"

#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/core/cubic_hermite.hpp>
#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/model/model_io.hpp>
#include <kinoatlas/trajectory/simulate.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <functional>
#include <numbers>
#include <random>
#include <vector>

namespace kinoatlas {
namespace {

Model undamped_five_bar() {
  Model model = testing::shipped_model("five_bar");
  for (Joint& joint : model.joints) joint.damping = 0.0;
  return model;
}

double energy(const Model& model, const VecX& q, const VecX& v) {
  DynamicsData data(model);
  return kinetic_energy(model, q, v, data) + potential_energy(model, q, data);
}

struct SwingResult {
  double worst_residual = 0.0;
  double energy_drift = 0.0;  // relative, worst over the swing
  int charts = 0;
};

// Released at the reference start, the undamped swing reaches the margin in
// about half a second, so it runs on the plain manifold (no b) here.
SwingResult undamped_swing(IntegrationMethod method, double duration) {
  const Model model = undamped_five_bar();
  const StateManifold manifold(model, {false, 0.054});
  Atlas atlas(manifold, {});
  LocalIntegrator integrator(atlas, {method, 0.01});
  ManifoldData data(manifold);
  ManifoldState state{testing::on_manifold(manifold, testing::five_bar_start_q(), VecX::Zero(5))};
  const double e0 = energy(model, manifold.q(state.x), manifold.v(state.x));
  SwingResult result;
  double elapsed = 0.0;
  const StepStatus status =
      integrator.integrate(state, VecX::Zero(2), duration, elapsed, [&](double, const ManifoldState& s) {
        manifold.residual(s.x, data);
        result.worst_residual = std::max(result.worst_residual, data.f.norm());
        const double e = energy(model, manifold.q(s.x), manifold.v(s.x));
        result.energy_drift = std::max(result.energy_drift, std::abs(e - e0) / std::abs(e0));
      });
  EXPECT_EQ(status, StepStatus::ok) << to_string(status);
  EXPECT_NEAR(elapsed, duration, 1e-12);
  result.charts = atlas.size();
  return result;
}

TEST(LocalIntegration, TenSecondSwingStaysOnTheManifold) {
  for (IntegrationMethod method : {IntegrationMethod::trapezoid, IntegrationMethod::rk4}) {
    const SwingResult r = undamped_swing(method, 10.0);
    EXPECT_LE(r.worst_residual, 1e-9) << to_string(method);
    EXPECT_LE(r.energy_drift, 1e-3) << to_string(method);
    EXPECT_GT(r.charts, 1) << to_string(method);
    ::testing::Test::RecordProperty(std::string("energy_drift_") + to_string(method), std::to_string(r.energy_drift));
    std::printf("%s: max ||F|| = %.2e, relative energy drift = %.2e, charts = %d\n", to_string(method),
                r.worst_residual, r.energy_drift, r.charts);
  }
  const SwingResult ambient = undamped_swing(IntegrationMethod::ambient_rk4, 10.0);
  std::printf("ambient-rk4: max ||F|| = %.2e\n", ambient.worst_residual);
  EXPECT_GT(ambient.worst_residual, 1e-7);  // drifts measurably
}

TEST(LocalIntegration, ForwardThenBackwardReturnsToTheStart) {
  const Model model = testing::shipped_model("five_bar");
  const StateManifold manifold(model, {true, 0.054});
  std::mt19937 rng(41);
  // The trapezoidal rule is symmetric, but each chart switch costs it an
  // O(h^3) asymmetry; it needs a finer step than RK4 for the same bound.
  struct Method {
    IntegrationMethod method;
    double step;
  };
  for (const Method m : {Method{IntegrationMethod::trapezoid, 0.0001}, Method{IntegrationMethod::rk4, 0.0025}}) {
    const IntegrationMethod method = m.method;
    int trials = 0;
    for (int draw = 0; draw < 20 && trials < 3; ++draw) {
      Atlas atlas(manifold, {});
      LocalIntegrator integrator(atlas, {method, m.step});
      const VecX q = testing::random_configuration(model, testing::five_bar_start_q(), rng, 0.1);
      const VecX x0 = testing::on_manifold(manifold, q, testing::random_tangent_velocity(model, q, rng, 1.0));
      const VecX u = (VecX(2) << -3.0, 2.0).finished() + 0.1 * testing::random_action(model, rng);
      ManifoldState state{x0};
      double elapsed = 0.0;
      // Draws whose motion runs into the singularity margin are not this test's case.
      if (integrator.integrate(state, u, 1.0, elapsed) == StepStatus::singularity_margin) continue;
      ++trials;
      const int trial = draw;
      EXPECT_GT((state.x - x0).norm(), 0.1);
      ASSERT_EQ(integrator.integrate(state, u, -1.0, elapsed), StepStatus::ok);
      EXPECT_LE((state.x - x0).norm(), 1e-6) << to_string(method) << " trial " << trial;
    }
    EXPECT_EQ(trials, 3);
  }
}

// Chart RK4 takes its stages in the ambient space and maps only the step's
// end onto X: it must still be of order 4 (halving h divides the error by
// about 16) and every state on X. The reference is an independent method,
// projected RK4 at a 64 times finer step.
TEST(LocalIntegration, ChartRk4IsOfOrderFourAndOnTheManifold) {
  const Model model = testing::shipped_model("five_bar");
  const StateManifold manifold(model, {true, 0.054});
  std::mt19937 rng(5);
  const VecX q = testing::random_configuration(model, testing::five_bar_start_q(), rng, 0.1);
  const VecX x0 = testing::on_manifold(manifold, q, testing::random_tangent_velocity(model, q, rng, 3.0));
  const VecX u = (VecX(2) << -3.0, 2.0).finished();
  auto end_state = [&](IntegrationMethod method, double h) {
    Atlas atlas(manifold, {});
    IntegratorSettings settings{method, h};
    settings.max_rotation = 0.0;  // exactly the steps asked for
    settings.local_error = 0.0;
    LocalIntegrator integrator(atlas, settings);
    ManifoldState state{x0};
    double elapsed = 0.0;
    EXPECT_EQ(integrator.integrate(state, u, 0.2, elapsed), StepStatus::ok);
    return state.x;
  };
  const VecX reference = end_state(IntegrationMethod::projected_rk4, 0.02 / 64);
  ManifoldData data(manifold);
  double previous = 0.0;
  for (double h : {0.02, 0.01, 0.005}) {
    const VecX x = end_state(IntegrationMethod::rk4, h);
    manifold.residual(x, data);
    EXPECT_LE(data.f.norm(), 1e-10) << h;
    const double error = manifold.scale().cwiseProduct(x - reference).norm();
    std::printf("h = %.3f s: error %.3e%s\n", h, error,
                previous > 0.0 ? fmt::format(", ratio {:.1f}", previous / error).c_str() : "");
    if (previous > 0.0) {
      EXPECT_GE(previous / error, 11.0) << h;  // 16 for order 4, 8 for order 3
      EXPECT_LE(previous / error, 24.0) << h;
    }
    previous = error;
  }
  EXPECT_GT((reference - x0).norm(), 0.1);  // it did move
}

// Pushing the distal links into alignment: the motion stops at the margin,
// with the documented status, and no accepted state is past it.
class MarginStop : public ::testing::TestWithParam<IntegrationMethod> {};

TEST_P(MarginStop, StopsAtTheSingularityMargin) {
  const Model model = testing::shipped_model("five_bar");
  const double margin = 0.054;
  const StateManifold manifold(model, {true, margin});
  Atlas atlas(manifold, {});
  LocalIntegrator integrator(atlas, {GetParam(), 0.01});
  ManifoldState state{testing::on_manifold(manifold, testing::five_bar_start_q(), VecX::Zero(5))};
  DynamicsData data(model);
  double smallest = 1e9, elapsed = 0.0;
  const VecX u = (VecX(2) << 15.0, -15.0).finished();
  const StepStatus status = integrator.integrate(state, u, 5.0, elapsed, [&](double, const ManifoldState& s) {
    smallest = std::min(smallest, std::abs(singularity_function(model, manifold.q(s.x), data)));
  });
  EXPECT_EQ(status, StepStatus::singularity_margin) << to_string(status);
  EXPECT_LT(elapsed, 5.0);
  EXPECT_GE(smallest, margin);
  EXPECT_LT(smallest, 3 * margin);  // it did get close before stopping
  EXPECT_LE(std::abs(manifold.b(state.x)) * margin, 1.0);
}

INSTANTIATE_TEST_SUITE_P(LocalMethods, MarginStop,
                         ::testing::Values(IntegrationMethod::trapezoid, IntegrationMethod::rk4),
                         [](const auto& info) { return std::string(to_string(info.param)); });

// X with b is diffeomorphic to the plain state space: dropping b gives the
// plain trajectory (same action, away from the singularity).
TEST(LocalIntegration, AvoidanceStateIsDiffeomorphicToThePlainOne) {
  const Model model = testing::shipped_model("five_bar");
  const StateManifold with_b(model, {true, 0.054}), plain(model, {false, 0.054});
  Atlas atlas_b(with_b, {}), atlas_plain(plain, {});
  LocalIntegrator int_b(atlas_b, {IntegrationMethod::rk4, 0.005});
  LocalIntegrator int_plain(atlas_plain, {IntegrationMethod::rk4, 0.005});
  // From the start under this action |sin q3| stays above 0.36.
  const VecX q = testing::five_bar_start_q(), v = VecX::Zero(5);
  ManifoldState sb{testing::on_manifold(with_b, q, v)}, sp{testing::on_manifold(plain, q, v)};
  const VecX u = (VecX(2) << -3.0, 2.0).finished();
  double worst = 0.0, elapsed = 0.0;
  for (int segment = 0; segment < 10; ++segment) {
    ASSERT_EQ(int_b.integrate(sb, u, 0.1, elapsed), StepStatus::ok);
    ASSERT_EQ(int_plain.integrate(sp, u, 0.1, elapsed), StepStatus::ok);
    worst = std::max(worst, (sb.x.head(10) - sp.x).norm());
  }
  EXPECT_LT(worst, 1e-6);
}

// integrate_while stops after the step its predicate refuses, where
// integrate runs on: the motion up to there is the same to the bit, and
// integrating for the elapsed time reproduces its end (the step sequence
// depends on the states alone; the last step's length to rounding).
TEST(LocalIntegration, IntegrateWhileStopsAfterTheRefusedStep) {
  const Model model = testing::shipped_model("five_bar");
  const StateManifold manifold(model, {true, 0.054});
  const VecX start = testing::on_manifold(manifold, testing::five_bar_start_q(), VecX::Zero(5));
  const VecX u = (VecX(2) << 6.0, -4.0).finished();
  auto run = [&](const std::function<bool(int)>& go_on, std::vector<VecX>& states, double& elapsed) {
    Atlas atlas(manifold, {});
    LocalIntegrator integrator(atlas, {IntegrationMethod::rk4, 0.01});
    ManifoldState state{start};
    const StepStatus status = integrator.integrate_while(state, u, -0.3, elapsed, [&](double, const ManifoldState& s) {
      states.push_back(s.x);
      return go_on(static_cast<int>(states.size()));
    });
    EXPECT_EQ(status, StepStatus::ok) << to_string(status);
    EXPECT_EQ(state.x, states.back());
  };
  std::vector<VecX> whole, cut;
  double whole_time = 0.0, cut_time = 0.0;
  run([](int) { return true; }, whole, whole_time);
  ASSERT_GE(whole.size(), 10u);
  EXPECT_NEAR(whole_time, -0.3, 1e-12);
  const int stop_at = static_cast<int>(whole.size()) / 2;
  run([&](int steps) { return steps < stop_at; }, cut, cut_time);
  ASSERT_EQ(static_cast<int>(cut.size()), stop_at);
  for (int i = 0; i < stop_at; ++i) EXPECT_EQ(cut[i], whole[i]) << "step " << i;
  EXPECT_LT(cut_time, 0.0);
  EXPECT_GT(cut_time, whole_time);
  double replay_time = 0.0;
  {
    Atlas atlas(manifold, {});
    LocalIntegrator integrator(atlas, {IntegrationMethod::rk4, 0.01});
    ManifoldState state{start};
    ASSERT_EQ(integrator.integrate(state, u, cut_time, replay_time), StepStatus::ok);
    EXPECT_LT((state.x - cut.back()).norm(), 1e-12);
  }
  EXPECT_NEAR(replay_time, cut_time, 1e-15);
}

TEST(SimulateCommand, StopsAtTheMarginWithAClearMessage) {
  const std::string out = testing::test_dir() + "/margin.json";
  std::string err;
  const int code =
      testing::run_cli("simulate " + testing::source_path("models/five_bar.yaml") +
                           " --q 1.4883902277104415,0.4671745577216398,2.3653051746204135,0.3390449936962651,"
                           "1.6232703534308268 --u 15,-15 --duration 5 --out " +
                           out,
                       &err);
  EXPECT_EQ(code, 1);
  EXPECT_NE(err.find("singularity margin"), std::string::npos) << err;
  const TrajectoryFile file = read_trajectory_file(out);
  const Trajectory& t = file.trajectory;
  EXPECT_FALSE(file.success);
  ASSERT_TRUE(t.samples.back().b.has_value());
  for (const Sample& s : t.samples) {
    EXPECT_LE(std::abs(*s.b) * 0.054, 1.0);
  }
}

// A step that needs a new chart in a full atlas is refused as such, and
// leaves the state where it was (the chart switch comes before the commit).
TEST(Integrator, ARefusedChartSwitchLeavesTheStateAtTheLastGoodOne) {
  const Model model = testing::shipped_model("five_bar");
  const StateManifold manifold(model, {true, 0.054});
  AtlasSettings settings;
  settings.max_charts = 1;
  Atlas atlas(manifold, settings);
  LocalIntegrator integrator(atlas, {IntegrationMethod::rk4, 0.01});
  ManifoldState state{testing::on_manifold(manifold, testing::five_bar_start_q(), VecX::Zero(5))};
  const VecX u = Vec2(5.0, 0.0);
  StepStatus status = StepStatus::ok;
  ManifoldState before = state;
  for (int k = 0; k < 1000 && status == StepStatus::ok; ++k) {
    before = state;
    status = integrator.step(state, u, 0.01);
  }
  EXPECT_EQ(status, StepStatus::atlas_full) << to_string(status);
  EXPECT_EQ(atlas.size(), 1);
  EXPECT_EQ(state.x, before.x);
  EXPECT_EQ(state.chart, before.chart);
}

// Error control. The rate error of one 10 ms step from x0 under u against a
// fine projected RK4: max_rotation alone lets steps through whose
// acceleration turns sharply within them; the embedded estimate halves those.
double step_rate_error(const StateManifold& manifold, const VecX& x0, const VecX& u, double local_error) {
  const Model& model = manifold.model();
  VecX q = manifold.q(x0), v = manifold.v(x0);
  ProjectedRk4 reference(model);
  for (int i = 0; i < 500; ++i) reference.step(model, q, v, u, 0.01 / 500);
  Atlas atlas(manifold, {});
  IntegratorSettings settings;
  settings.local_error = local_error;
  LocalIntegrator integrator(atlas, settings);
  ManifoldState state{x0};
  double elapsed = 0.0;
  if (integrator.integrate(state, u, 0.01, elapsed) != StepStatus::ok) return -1.0;
  return (manifold.v(state.x) - v).cwiseAbs().maxCoeff();
}

TEST(Integrator, ErrorControlKeepsFastStepsWithinTheCheckTolerance) {
  const Model model = testing::shipped_model("five_bar");
  const StateManifold manifold(model, {true, 0.054});
  const double tolerance = CheckTolerances{}.resimulation_v;
  // The step of a planned obstacle throw (seed 14) whose rates `check` found
  // 1.8e-2 rad/s off: one 10 ms step at 11 rad/s with the acceleration
  // turning within it, which max_rotation let through.
  VecX q(5), v(5), u(2);
  q << 1.7505166965094079, -0.04317534998662509, 2.887504754525528, -0.07251663372142057, 1.7608558398526957;
  v << 3.7319565931179564, -8.994425913301303, 5.539698821822042, -0.9507756361986898, 0.673546134559995;
  u << -10.759773756770507, -14.999999999984999;
  const VecX x = testing::on_manifold(manifold, q, v);
  EXPECT_GT(step_rate_error(manifold, x, u, 0.0), tolerance);
  const double controlled = step_rate_error(manifold, x, u, IntegratorSettings{}.local_error);
  EXPECT_GE(controlled, 0.0);
  EXPECT_LE(controlled, tolerance / 4);
  // And over random fast states and actions near the throw's start.
  std::mt19937 rng(7);
  int cases = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const VecX q0 = testing::random_configuration(model, testing::five_bar_start_q(), rng, 1.0);
    const VecX x0 = testing::on_manifold(manifold, q0, testing::random_tangent_velocity(model, q0, rng, 12.0));
    if (!manifold.within_margin(x0)) continue;
    const double error =
        step_rate_error(manifold, x0, testing::random_action(model, rng), IntegratorSettings{}.local_error);
    if (error < 0.0) continue;  // a limit or the margin within the step
    ++cases;
    worst = std::max(worst, error);
  }
  EXPECT_GE(cases, 100);
  EXPECT_LE(worst, tolerance / 4);
}

// The state error of one step of h from x0 under u against a fine projected
// RK4, in metric units (max over the scaled coordinates, as local_error).
double scaled_step_error(const StateManifold& manifold, const VecX& x0, const VecX& x1, const VecX& u, double h) {
  const Model& model = manifold.model();
  VecX q = manifold.q(x0), v = manifold.v(x0);
  ProjectedRk4 reference(model);
  for (int i = 0; i < 500; ++i) reference.step(model, q, v, u, h / 500);
  const int nq = model.nq();
  const VecX& scale = manifold.scale();
  return std::max(scale.head(nq).cwiseProduct(manifold.q(x1) - q).cwiseAbs().maxCoeff(),
                  scale.segment(nq, nq).cwiseProduct(manifold.v(x1) - v).cwiseAbs().maxCoeff());
}

TEST(Integrator, EstimatesNearTheToleranceAreConfirmedByStepDoubling) {
  const Model model = testing::shipped_model("five_bar");
  const StateManifold manifold(model, {true, 0.054});
  // A step of a planned throw (seed 11, partitioned dynamics) that `check`
  // found 1.045e-2 rad/s off: 5 ms at 19 rad/s, both elbows through zero,
  // full efforts. RK4's embedded estimate h (g(x1) - k4) / 6 is 7x low here.
  VecX q(5), v(5), u(2);
  q << 1.7376635900306694, -0.017363057294062345, 2.82876031432818, 0.007028348675091915, 1.7270961114397076;
  v << -8.2483222120647, 19.039470213703503, -0.9506226180786742, -17.306437316438988, 7.4659119328788615;
  u << -15.0, 15.0;
  const VecX x0 = testing::on_manifold(manifold, q, v);
  const double h = 0.005, tolerance = IntegratorSettings{}.local_error;
  // The estimate, from the stages of the same ambient RK4.
  ProjectedRk4 rk4(model);
  VecX q1 = manifold.q(x0), v1 = manifold.v(x0);
  rk4.step_unprojected(model, q1, v1, u, h);
  DynamicsData data(model);
  const VecX a1 = forward_dynamics(model, q1, v1, u, data);
  const VecX& scale = manifold.scale();
  const double estimate = (h / 6) * std::max(scale.head(5).cwiseProduct(v1 - rk4.kq[3]).cwiseAbs().maxCoeff(),
                                             scale.segment(5, 5).cwiseProduct(a1 - rk4.kv[3]).cwiseAbs().maxCoeff());
  ASSERT_LT(estimate, tolerance);
  ASSERT_GT(estimate, kConfirmedEstimate * tolerance);
  // The step is refused, and integrating the same 5 ms halves it.
  Atlas atlas(manifold, {});
  LocalIntegrator integrator(atlas, {});
  ManifoldState state{x0};
  const StepStatus status = integrator.step(state, u, h);
  EXPECT_EQ(status, StepStatus::inaccurate) << to_string(status);
  EXPECT_EQ(state.x, x0);
  IntegratorSettings unchecked;
  unchecked.local_error = 0.0;
  Atlas atlas0(manifold, {});
  LocalIntegrator one_step(atlas0, unchecked);
  ManifoldState once{x0};
  ASSERT_EQ(one_step.step(once, u, h), StepStatus::ok);
  EXPECT_GT(scaled_step_error(manifold, x0, once.x, u, h), 3 * tolerance);
  double elapsed = 0.0;
  ASSERT_EQ(integrator.integrate(state, u, h, elapsed), StepStatus::ok);
  EXPECT_NEAR(elapsed, h, 1e-12);
  EXPECT_LE(scaled_step_error(manifold, x0, state.x, u, h), tolerance);
}

// The range of a step's cubic Hermite interpolant, against the cubic
// sampled finely, and against sin t over steps where it peaks inside: off
// by O(h^4), and exact at the ends when the quantity is monotone.
TEST(CubicHermiteRange, IsTheRangeOfTheInterpolantAndFollowsASmoothMotion) {
  Rng rng(7);
  std::uniform_real_distribution<double> any(-2.0, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double p0 = any(rng), p1 = any(rng), d0 = 5 * any(rng), d1 = 5 * any(rng);
    const double h = trial % 2 ? 0.3 : -0.3;
    const ValueRange r = cubic_hermite_range(p0, p1, d0, d1, h);
    double lo = std::min(p0, p1), hi = std::max(p0, p1);
    for (int k = 1; k < 10000; ++k) {
      const double s = k / 10000.0, s2 = s * s, s3 = s2 * s;
      const double p =
          (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * d0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * h * d1;
      lo = std::min(lo, p), hi = std::max(hi, p);
    }
    EXPECT_NEAR(r.min, lo, 1e-6) << trial;
    EXPECT_NEAR(r.max, hi, 1e-6) << trial;
  }
  for (const double h : {0.2, 0.1, 0.05}) {
    const double t0 = 0.5 * std::numbers::pi - 0.3 * h;  // sin peaks inside the step
    const ValueRange r = cubic_hermite_range(std::sin(t0), std::sin(t0 + h), std::cos(t0), std::cos(t0 + h), h);
    EXPECT_NEAR(r.max, 1.0, 0.02 * h * h * h * h) << h;
    EXPECT_GT(r.max, std::max(std::sin(t0), std::sin(t0 + h)) + 0.01 * h * h) << h;
  }
  const ValueRange monotone = cubic_hermite_range(0.0, 1.0, 1.0, 1.0, 1.0);
  EXPECT_EQ(monotone.min, 0.0);
  EXPECT_EQ(monotone.max, 1.0);
}

// A step whose ends keep the velocity limit but whose motion between them
// passes it is refused: the pendulum let go at 1 rad from rest peaks at
// sqrt(2 g (1 - cos 1)) at the bottom, between two steps of 50 ms.
TEST(LocalIntegrator, RefusesAStepWhoseVelocityPeaksPastTheLimitBetweenItsEnds) {
  Model model = load_model(testing::source_path("models/pendulum.yaml"));
  const double peak = std::sqrt(2.0 * 9.80665 * (1.0 - std::cos(1.0)));
  SimulationRequest request;
  request.q0 = VecX::Constant(1, 1.0);
  request.v0 = VecX::Zero(1);
  request.u = VecX::Zero(1);
  request.duration = 0.8;
  request.step = 0.05;
  model.joints[0].velocity_limit = peak + 1e-3;
  SimulationResult r = simulate(model, request);
  ASSERT_TRUE(r.completed) << r.message;
  double sampled = 0.0;
  for (const Sample& s : r.trajectory.samples) sampled = std::max(sampled, std::abs(s.v[0]));
  ASSERT_LT(sampled, peak - 1e-5) << r.trajectory.samples.size();  // no step ends at the peak
  model.joints[0].velocity_limit = 0.5 * (sampled + peak);
  r = simulate(model, request);
  EXPECT_FALSE(r.completed);
  EXPECT_NE(r.message.find("velocity limit"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace kinoatlas
