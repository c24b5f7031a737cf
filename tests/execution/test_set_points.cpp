// Set-points for a drive (docs/EXPORT.md): the grid, the re-simulated
// motion against a finer independent integration, the feed-forward effort
// against the plan's actions and driving a simulated robot, the files.
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/execution/set_points.hpp>
#include <kinoatlas/execution/simulated_robot.hpp>
#include <kinoatlas/io/set_points_file.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>
#include <kinoatlas/model/reachable_region.hpp>
#include <kinoatlas/planning/planner.hpp>
#include <kinoatlas/trajectory/simulate.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>

namespace kinoatlas {
namespace {

struct ThrowPlan {
  Problem problem = testing::shipped_problem("five_bar_throw");
  Trajectory plan;
  ThrowPlan() {
    problem.planner.seed = 1;
    problem.planner.time_limit = 1e5;  // the same plan in every build
    const PlanResult r = kinoatlas::plan(problem);
    EXPECT_EQ(r.status, PlanStatus::solved);
    plan = r.trajectory;
  }
};
const ThrowPlan& throw_plan() {
  static const ThrowPlan p;
  return p;
}

// The plan's sample whose interval [t_i, t_i+1) holds time t from the start.
std::size_t interval_of(const Trajectory& plan, double t) {
  const double t0 = plan.samples.front().t;
  std::size_t i = 0;
  while (i + 2 < plan.samples.size() && plan.samples[i + 1].t - t0 <= t + 1e-9) ++i;
  return i;
}

TEST(SetPoints, RowsLieOnTheGridThroughTheEnd) {
  const ThrowPlan& p = throw_plan();
  for (double rate : {1000.0, 333.0, 1.0}) {
    const SetPoints s = resample(p.problem.model, p.plan, rate);
    ASSERT_GT(s.size(), 0);
    for (int k = 0; k < s.size(); ++k) EXPECT_EQ(s.t[k], k / rate);
    EXPECT_LE(s.t[s.size() - 1], p.plan.duration() + 1e-9);
    EXPECT_GT(s.t[s.size() - 1] + 1 / rate, p.plan.duration());
    EXPECT_EQ(s.joints, p.problem.model.actuated_names());
    EXPECT_EQ(s.position.cols(), p.problem.model.na());
  }
}

// The mean over [a, b) of the plan's actions (times from its start).
VecX mean_action(const Trajectory& plan, double a, double b) {
  const double t0 = plan.samples.front().t;
  VecX sum = VecX::Zero(plan.samples.front().u.size());
  for (std::size_t i = 0; i + 1 < plan.samples.size(); ++i) {
    const double lo = std::max(a, plan.samples[i].t - t0), hi = std::min(b, plan.samples[i + 1].t - t0);
    if (hi > lo) sum += (hi - lo) * plan.samples[i].u;
  }
  return sum / (b - a);
}

// Every row against the plan's sample integrated to its time with ten
// times finer steps, and its effort against the actions held over its
// period.
TEST(SetPoints, AreTheReSimulatedMotionAndItsActions) {
  const ThrowPlan& p = throw_plan();
  const Model& model = p.problem.model;
  const SetPoints s = resample(model, p.plan, 250.0);
  ProjectedRk4 fine(model);
  double position = 0.0, velocity = 0.0, effort = 0.0;
  int switching = 0;
  for (int k = 0; k < s.size(); ++k) {
    const double period_end = std::min(s.t[k] + 1 / s.rate, p.plan.duration());
    const VecX held = period_end - s.t[k] > 1e-9 ? mean_action(p.plan, s.t[k], period_end) : p.plan.samples.end()[-2].u;
    if ((held - p.plan.samples[interval_of(p.plan, s.t[k])].u).norm() > 1e-6) ++switching;
    const Sample& from = p.plan.samples[interval_of(p.plan, s.t[k])];
    VecX q = from.q, v = from.v;
    const double span = s.t[k] - (from.t - p.plan.samples.front().t);
    const int n = static_cast<int>(std::ceil(span / 2.5e-5));
    for (int i = 0; i < n; ++i) fine.step(model, q, v, from.u, span / n);
    for (int a = 0; a < model.na(); ++a) {
      const int j = model.actuated[a];
      position = std::max(position, std::abs(s.position(k, a) - q[j]));
      velocity = std::max(velocity, std::abs(s.velocity(k, a) - v[j]));
      effort = std::max(effort, std::abs(s.effort(k, a) - held[a]));
    }
  }
  EXPECT_LT(position, 1e-9);
  EXPECT_LT(velocity, 1e-8);
  EXPECT_LT(effort, 1e-8);   // inverse dynamics undoes forward dynamics
  EXPECT_GT(switching, 10);  // periods with a switch inside, where the mean is not the row's action
}

// Velocity and acceleration are the derivatives of the rows next to them:
// central differences, within their truncation error (h^2 / 6 times the
// third derivative, estimated from the accelerations), where no sample
// interval starts nearby.
TEST(SetPoints, RatesAreTheDerivativesOfThePositions) {
  const ThrowPlan& p = throw_plan();
  const SetPoints s = resample(p.problem.model, p.plan, 1e4);
  const double h = 1 / s.rate;
  int compared = 0;
  for (int k = 1; k + 1 < s.size(); ++k) {
    if (interval_of(p.plan, s.t[k - 1]) != interval_of(p.plan, s.t[k + 1])) continue;
    for (int a = 0; a < p.problem.model.na(); ++a) {
      const double* acc = &s.acceleration(k, a);
      const double da_dt = (s.acceleration(k + 1, a) - s.acceleration(k - 1, a)) / (2 * h);
      const double d2a_dt2 = (s.acceleration(k + 1, a) - 2 * *acc + s.acceleration(k - 1, a)) / (h * h);
      const double dv = (s.position(k + 1, a) - s.position(k - 1, a)) / (2 * h);
      const double da = (s.velocity(k + 1, a) - s.velocity(k - 1, a)) / (2 * h);
      EXPECT_NEAR(dv, s.velocity(k, a), 1e-8 * (1 + std::abs(dv)) + h * h / 3 * std::abs(da_dt)) << s.t[k];
      EXPECT_NEAR(da, *acc, 1e-5 * (1 + std::abs(da)) + h * h / 3 * std::abs(d2a_dt2)) << s.t[k];
    }
    ++compared;
  }
  EXPECT_GT(compared, s.size() / 2);
}

// A motion whose actions switch on the 1 kHz grid: the throw's start under
// actions drawn at random and held 50 ms each, for 0.6 s.
Trajectory switching_on_the_grid(const Problem& problem) {
  std::mt19937 rng(5);
  Trajectory motion = make_trajectory(problem.model);
  SimulationRequest request;
  request.q0 = problem.start_q;
  request.v0 = problem.start_v;
  request.duration = 0.05;
  request.avoidance = problem.avoidance;
  for (int segment = 0; segment < 12; ++segment) {
    request.u = 0.5 * testing::random_action(problem.model, rng);
    const SimulationResult r = simulate(problem.model, request);
    EXPECT_TRUE(r.completed) << r.message;
    const double t0 = motion.samples.empty() ? 0.0 : motion.samples.back().t;
    if (!motion.samples.empty()) motion.samples.pop_back();  // the segment's first sample replaces it
    for (Sample sample : r.trajectory.samples) {
      sample.t += t0;
      sample.u = request.u;
      motion.samples.push_back(sample);
    }
    request.q0 = motion.samples.back().q;
    request.v0 = motion.samples.back().v;
  }
  return motion;
}

// The largest difference of the actuated joints from the set-points when a
// simulated robot is driven by the exported efforts alone, each held for
// its period: what a drive's feed-forward does without feedback.
double feed_forward_error(const Model& model, const Trajectory& motion, double rate) {
  const SetPoints s = resample(model, motion, rate);
  const auto robot = make_simulated_robot("kinoatlas", model);
  robot->reset(motion.samples.front().q, motion.samples.front().v);
  VecX q, v, u(model.na());
  double error = 0.0;
  for (int k = 0; k + 1 < s.size(); ++k) {
    u = s.effort.row(k).transpose();
    robot->step(u, s.t[k + 1] - s.t[k]);
    robot->state(q, v);
    for (int a = 0; a < model.na(); ++a) {
      const int j = model.actuated[a];
      error = std::max(error, std::abs(wrapped(model.joints[j], q[j] - s.position(k + 1, a))));
    }
  }
  return error;
}

TEST(SetPoints, FeedForwardEffortsReproduceTheMotion) {
  const Problem problem = testing::shipped_problem("five_bar_throw");
  const Trajectory motion = switching_on_the_grid(problem);
  EXPECT_EQ(resample(problem.model, motion).size(), 601);
  // The plan's samples come from the chart integrator (10 ms steps), the
  // robot steps 1 ms: they agree to about 2e-6 rad over the 0.6 s.
  EXPECT_LT(feed_forward_error(problem.model, motion, 1000.0), 1e-5);
}

// A plan whose actions switch between set-points: the period's mean
// keeps the robot within 1e-5 rad of the lift's 4 s; holding the action at
// t[k] instead strays by 5e-3 rad.
TEST(SetPoints, FeedForwardKeepsAPlanWhoseSwitchesFallBetweenSetPoints) {
  Problem lift = testing::shipped_problem("four_bar_lift");
  lift.planner.seed = 2;
  lift.planner.time_limit = 1e5;
  const PlanResult r = kinoatlas::plan(lift);
  ASSERT_TRUE(r.solved()) << r.message;
  EXPECT_LT(feed_forward_error(lift.model, r.trajectory, 1000.0), 1e-4);
}

TEST(SetPoints, RefusesBadRatesAndOtherModels) {
  const ThrowPlan& p = throw_plan();
  for (double rate : {0.0, -1.0, 0.5, 2e5, std::nan("")})
    EXPECT_THROW(resample(p.problem.model, p.plan, rate), InputError) << rate;
  Trajectory longer = p.plan;
  longer.samples.back().t = 1e3;  // 1e8 rows at 1e5 Hz
  try {
    resample(p.problem.model, longer, 1e5);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "rate");
  }
  EXPECT_THROW(resample(testing::shipped_model("four_bar"), p.plan), InputError);
  // A sample at the forward singularity: the dynamics have no answer there.
  Trajectory singular = p.plan;
  DynamicsData data(p.problem.model);
  ASSERT_TRUE(project_to_singularity(p.problem.model, singular.samples[3].q, data));
  try {
    resample(p.problem.model, singular);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "samples");
    EXPECT_NE(std::string(e.what()).find("sample 3"), std::string::npos) << e.what();
  }
}

TEST(SetPointsFile, CsvHasTheHeaderAndTheRowsToTheLastDigit) {
  const ThrowPlan& p = throw_plan();
  const SetPoints s = resample(p.problem.model, p.plan, 100.0);
  std::istringstream csv(set_points_csv(s));
  std::string line;
  std::getline(csv, line);
  const auto& j = s.joints;
  EXPECT_EQ(line, "t," + j[0] + "_position," + j[0] + "_velocity," + j[0] + "_acceleration," + j[0] + "_effort," +
                      j[1] + "_position," + j[1] + "_velocity," + j[1] + "_acceleration," + j[1] + "_effort");
  int k = 0;
  while (std::getline(csv, line)) {
    std::istringstream row(line);
    std::string cell;
    std::vector<double> values;
    while (std::getline(row, cell, ',')) values.push_back(std::stod(cell));
    ASSERT_EQ(values.size(), 9u);
    EXPECT_EQ(values[0], s.t[k]);
    EXPECT_EQ(values[5], s.position(k, 1));
    EXPECT_EQ(values[8], s.effort(k, 1));
    ++k;
  }
  EXPECT_EQ(k, s.size());
}

TEST(SetPointsFile, JointTrajectoryDocumentsInJsonAndYaml) {
  const ThrowPlan& p = throw_plan();
  const SetPoints s = resample(p.problem.model, p.plan, 64.0);
  const auto doc = nlohmann::json::parse(joint_trajectory_json(s));
  EXPECT_EQ(doc["joint_names"].get<std::vector<std::string>>(), s.joints);
  ASSERT_EQ(doc["points"].size(), static_cast<std::size_t>(s.size()));
  const auto& last = doc["points"].back();
  const int k = s.size() - 1;
  EXPECT_EQ(last["velocities"][1].get<double>(), s.velocity(k, 1));
  EXPECT_EQ(last["time_from_start"]["secs"].get<long long>() + last["time_from_start"]["nsecs"].get<long long>() * 1e-9,
            s.t[k]);  // k / 64 s: exact in nanoseconds
  const std::string yaml = joint_trajectory_yaml(s);
  EXPECT_NE(yaml.find("joint_names: [\"" + s.joints[0] + "\", \"" + s.joints[1] + "\"]"), std::string::npos) << yaml;
  // Every value has a point: YAML 1.1 (PyYAML) reads "1e-05" as text and "2" as an integer.
  const YAML::Node points = YAML::Load(yaml)["points"];
  ASSERT_EQ(points.size(), static_cast<std::size_t>(s.size()));
  for (const auto& point : points)
    for (const char* key : {"positions", "velocities", "accelerations", "effort"})
      for (const auto& x : point[key]) EXPECT_NE(x.Scalar().find('.'), std::string::npos) << x.Scalar();
  EXPECT_EQ(points[k]["effort"][0].as<double>(), s.effort(k, 0));
}

TEST(SetPointsFile, FormatFromTheExtensionOrItsName) {
  EXPECT_EQ(set_points_format_of("a/b.csv"), SetPointsFormat::csv);
  EXPECT_EQ(set_points_format_of("b.yml"), SetPointsFormat::yaml);
  EXPECT_EQ(set_points_format_of("b.json"), SetPointsFormat::json);
  EXPECT_THROW(set_points_format_of("/dev/stdout"), InputError);
  EXPECT_THROW(parse_set_points_format("xml"), InputError);
  EXPECT_EQ(parse_set_points_format("yaml"), SetPointsFormat::yaml);
}

}  // namespace
}  // namespace kinoatlas
