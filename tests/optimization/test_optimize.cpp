// The optimizer: the transcription's derivatives against central
// differences, its defects against true motions, and optimizations end to
// end, re-checked by the independent check; bad input.
#include <kinoatlas/execution/simulated_robot.hpp>
#include <kinoatlas/execution/tracking.hpp>
#include <kinoatlas/io/trajectory_file.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/optimization/optimize.hpp>
#include <kinoatlas/optimization/plan_and_optimize.hpp>
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/trajectory/simulate.hpp>

#include "test_support.hpp"
#include "optimization/mesh_refinement.hpp"
#include "optimization/seed_grid.hpp"
#include "optimization/transcription.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace kinoatlas {
namespace {

using testing::shipped_problem;

static_assert(!std::is_constructible_v<detail::Transcription, Problem&&, const std::vector<double>&, Objective, double,
                                       const VecX&>);

// A seed of `problem` that is a true motion: its start held under `u` for
// `duration`, and the problem's goal moved to where that motion ends.
Trajectory true_motion(Problem& problem, const VecX& u, double duration) {
  SimulationRequest request;
  request.q0 = problem.start_q;
  request.v0 = problem.start_v;
  request.u = u;
  request.duration = duration;
  request.step = 0.005;
  request.avoidance = problem.avoidance;
  SimulationResult sim = simulate(problem.model, request);
  EXPECT_TRUE(sim.completed) << sim.message;
  problem.goal_q = sim.trajectory.samples.back().q;
  problem.goal_v = sim.trajectory.samples.back().v;
  return sim.trajectory;
}

std::vector<double> uniform_mesh(int n) { return std::vector<double>(n, 1.0 / n); }

// The transcription's Jacobian, dense, and its central differences.
void expect_jacobian_matches_differences(const Problem& problem, const Trajectory& seed, Objective objective) {
  const std::vector<double> mesh = uniform_mesh(6);
  const detail::SeedGrid grid = detail::seed_grid(problem, seed, mesh, seed.duration());
  detail::Transcription nlp(problem, mesh, objective, grid.sign, grid.z);
  // Each interval's action its own, so that a node's derivatives under the
  // actions of the intervals on either side differ.
  VecX z = grid.z, plus, minus;
  for (int k = 0; k < nlp.layout().intervals; ++k)
    for (int a = 0; a < nlp.layout().na; ++a) z[nlp.layout().action(k) + a] += 0.4 * std::sin(1.0 + 2.0 * k + a);
  std::vector<int> rows, columns;
  nlp.jacobian_structure(rows, columns);
  VecX values;
  ASSERT_TRUE(nlp.jacobian_values(z, values));
  ASSERT_EQ(values.size(), static_cast<Eigen::Index>(rows.size()));
  MatX jacobian = MatX::Zero(nlp.constraints(), nlp.layout().variables());
  for (std::size_t i = 0; i < rows.size(); ++i) jacobian(rows[i], columns[i]) += values[i];
  double worst = 0.0;
  for (int c = 0; c < z.size(); ++c) {
    const double e = 1e-6 * std::max(1.0, std::abs(z[c]));
    z[c] += e;
    ASSERT_TRUE(nlp.constraint_values(z, plus));
    z[c] -= 2 * e;
    ASSERT_TRUE(nlp.constraint_values(z, minus));
    z[c] += e;
    const VecX difference = (plus - minus) / (2 * e);
    for (int r = 0; r < difference.size(); ++r)
      worst = std::max(worst, std::abs(jacobian(r, c) - difference[r]) / (1.0 + std::abs(difference[r])));
  }
  EXPECT_LT(worst, 1e-6) << problem.model.name;
  EXPECT_EQ(nlp.clearance_pairs().size(),
            CollisionChecker(problem.model, problem.obstacles, problem.collisions).pairs().size());
  // The objective's gradient too.
  VecX gradient;
  nlp.objective_gradient(z, gradient);
  for (int c = 0; c < z.size(); ++c) {
    const double e = 1e-6 * std::max(1.0, std::abs(z[c]));
    z[c] += e;
    const double up = nlp.objective_value(z);
    z[c] -= 2 * e;
    const double down = nlp.objective_value(z);
    z[c] += e;
    EXPECT_NEAR(gradient[c], (up - down) / (2 * e), 1e-6 * (1.0 + std::abs(gradient[c])));
  }
}

TEST(Transcription, JacobianMatchesCentralDifferences) {
  struct Case {
    const char* problem;
    double u, duration;
  };
  for (const Case& c :
       {Case{"five_bar_throw", 3.0, 0.3}, Case{"four_bar_lift", 2.0, 0.3}, Case{"pendulum_swing_up", 1.0, 0.3},
        Case{"delta_pick_place", -2.0, 0.1}, Case{"five_bar_throw_obstacle", 3.0, 0.3}}) {
    Problem problem = planning_problem(shipped_problem(c.problem));
    // The clearance rows too: the Delta's platform a ball, whose distance to
    // a box FCL gives in closed form (GJK's between boxes scatters by 1e-6 m,
    // more than a difference of 1e-6 resolves).
    if (problem.model.name == "delta")
      problem.model.links[problem.model.link_index("platform")].shapes = {sphere(Vec3(0.0, 0.03, -0.1), 0.12)};
    const Trajectory seed = true_motion(problem, VecX::Constant(problem.model.na(), c.u), c.duration);
    for (Objective objective : {Objective::time, Objective::effort})
      expect_jacobian_matches_differences(problem, seed, objective);
  }
}

// A work cell of more pairs than kMaxClearancePairs: the rows are those of
// the pairs closest along the seed (the crate's, then the nearest balls').
TEST(Transcription, ClearanceRowsAreThoseOfTheClosestPairs) {
  Problem problem = planning_problem(shipped_problem("five_bar_throw_obstacle"));
  for (int i = 0; i < 40; ++i)
    problem.obstacles.push_back({fmt::format("ball{}", i), sphere(Vec3(4.0 + 0.5 * i, 4.0, 0.0), 0.1)});
  const Trajectory seed = true_motion(problem, (VecX(2) << 3.0, -2.0).finished(), 0.3);
  const detail::SeedGrid grid = detail::seed_grid(problem, seed, uniform_mesh(6), seed.duration());
  detail::Transcription nlp(problem, uniform_mesh(6), Objective::time, grid.sign, grid.z);
  const CollisionChecker checker(problem.model, problem.obstacles, problem.collisions);
  ASSERT_GT(checker.pairs().size(), static_cast<std::size_t>(4 * kMaxClearancePairs));
  const std::vector<int>& rows = nlp.clearance_pairs();
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kMaxClearancePairs));
  EXPECT_TRUE(std::is_sorted(rows.begin(), rows.end()));
  const int links = static_cast<int>(problem.model.links.size());
  int crate = 0;
  for (int i : rows) {
    const int obstacle = checker.pairs()[i].b - links;  // a link and an obstacle
    if (obstacle == 0) ++crate;
    EXPECT_LT(obstacle, 11) << checker.pair_label(checker.pairs()[i]);
  }
  int crate_pairs = 0;
  for (const EntityPair& p : checker.pairs()) crate_pairs += p.b == links ? 1 : 0;
  EXPECT_EQ(crate, crate_pairs);
}

// On a true motion the closure holds at every node and midpoint and the
// defects are Hermite-Simpson's truncation error: fourth order, so halving
// the intervals divides them by about 16.
TEST(Transcription, DefectsOfATrueMotionFallAsTheFourthPowerOfTheStep) {
  Problem problem = planning_problem(shipped_problem("five_bar_throw"));
  const Trajectory seed = true_motion(problem, (VecX(2) << 5.0, -4.0).finished(), 0.4);
  double previous = 0.0;
  for (int n : {16, 32, 64}) {
    const detail::SeedGrid grid = detail::seed_grid(problem, seed, uniform_mesh(n), seed.duration());
    detail::Transcription nlp(problem, uniform_mesh(n), Objective::time, grid.sign, grid.z);
    VecX g;
    ASSERT_TRUE(nlp.constraint_values(grid.z, g));
    const int defects = 4 * problem.model.na() * n;
    const int ne = problem.model.ne();
    const int per_point = 2 * ne + 1;
    for (int p = 0; p < 2 * n - 1; ++p) {
      const auto point = g.segment(defects + p * per_point, per_point);
      EXPECT_LT(point.head(2 * ne).cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_GE(point[2 * ne], problem.avoidance.margin);  // sign * s(q) at the margin or beyond
    }
    const double defect = g.head(defects).cwiseAbs().maxCoeff();
    // Towards 16 (10 from 16 to 32 intervals, 16 from 32 to 64); second order would give 4.
    if (previous > 0.0) {
      EXPECT_GT(previous / defect, n == 64 ? 13.0 : 8.0) << n << " intervals";
    }
    previous = defect;
  }
}

// The check's error of each interval is its re-simulation's, the largest
// the report's; a mesh whose re-simulation agrees is left alone, one that
// disagrees is split.
TEST(MeshRefinement, SplitsOnlyTheIntervalsThatDisagree) {
  Problem problem = planning_problem(shipped_problem("five_bar_throw"));
  const Trajectory seed = true_motion(problem, (VecX(2) << 5.0, -4.0).finished(), 0.4);
  // The motion's own samples re-simulate to themselves.
  const std::vector<double> fine = uniform_mesh(static_cast<int>(seed.samples.size()) - 1);
  const CheckReport agrees = check_trajectory(problem, seed);
  ASSERT_EQ(agrees.interval_errors.size(), fine.size());
  EXPECT_EQ(detail::refine_mesh(agrees, fine).split, 0);
  // Every other interval's action halved: those intervals disagree.
  Trajectory wrong = seed;
  for (std::size_t i = 0; i < wrong.samples.size(); i += 2) wrong.samples[i].u *= 0.5;
  const CheckReport disagrees = check_trajectory(problem, wrong);
  const CheckTolerances& tol = disagrees.tolerances;
  EXPECT_DOUBLE_EQ(
      *std::max_element(disagrees.interval_errors.begin(), disagrees.interval_errors.end()),
      std::max(disagrees.max_resimulation_q / tol.resimulation_q, disagrees.max_resimulation_v / tol.resimulation_v));
  const detail::MeshRefinement refined = detail::refine_mesh(disagrees, fine);
  EXPECT_GT(refined.split, 0);
  EXPECT_GT(refined.mesh.size(), fine.size());
  double sum = 0.0;
  for (double w : refined.mesh) sum += w;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_THROW(detail::refine_mesh(disagrees, uniform_mesh(3)), std::invalid_argument);
}

class Optimize : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!optimizer_available()) GTEST_SKIP() << "built without Ipopt";
  }
};

// What every optimized motion must be, whatever the objective.
void expect_valid(const Problem& problem, const OptimizeResult& r) {
  ASSERT_TRUE(r.succeeded()) << r.message;
  const CheckReport report = check_trajectory(problem, r.trajectory);
  EXPECT_TRUE(report.passed()) << format_report(report, problem);
  const StateManifold manifold(problem.model, problem.avoidance);
  const StateMetric metric(manifold);
  const Sample& last = r.trajectory.samples.back();
  EXPECT_LT(metric.distance(last.q, last.v, problem.goal_q, problem.goal_v), 1e-6);  // the goal exactly
  EXPECT_LT(r.constraint_violation, 1e-8);
  const VecX limits = effort_limits(planning_problem(problem).model);
  for (const Sample& s : r.trajectory.samples)
    for (int a = 0; a < limits.size(); ++a) EXPECT_LE(std::abs(s.u[a]), limits[a] * (1 + 1e-12));
}

TEST_F(Optimize, ShortensAndSoftensATrueMotionOfTheThrow) {
  Problem problem = shipped_problem("five_bar_throw");
  problem.planner.effort_reserve = 0.2;  // the motion uses 4 and 3 of the 12 N m left
  const Trajectory seed = true_motion(problem, (VecX(2) << 4.0, -3.0).finished(), 0.5);
  OptimizeSettings settings;
  const OptimizeResult fastest = optimize(problem, seed, settings);
  expect_valid(problem, fastest);
  EXPECT_LT(fastest.duration_after, 0.9 * seed.duration());
  settings.objective = Objective::effort;
  const OptimizeResult softest = optimize(problem, seed, settings);
  expect_valid(problem, softest);
  EXPECT_NEAR(softest.duration_after, seed.duration(), 1e-12);
  EXPECT_LT(softest.effort_after, 0.9 * softest.effort_before);
  EXPECT_NEAR(softest.effort_before, effort_integral(seed), 1e-12);
  // Deterministic: the same input, the same motion.
  const OptimizeResult again = optimize(problem, seed, settings);
  ASSERT_EQ(again.trajectory.samples.size(), softest.trajectory.samples.size());
  for (std::size_t i = 0; i < again.trajectory.samples.size(); ++i)
    EXPECT_EQ(again.trajectory.samples[i].u, softest.trajectory.samples[i].u);
}

// The weight's centre (the end of link3) along a motion.
std::vector<Vec2> weight_path(const Model& model, const Trajectory& t) {
  PathKinematics walk(model);
  std::vector<Vec2> path;
  for (const Sample& s : t.samples)
    path.push_back(link_point_position(model, model.link_index("link3"), Vec3(0.9, 0.0, 0.0), s.q, walk));
  return path;
}

// The least distance of the problem's checked pairs along a motion's samples.
double least_clearance(const Problem& problem, const Trajectory& t) {
  CollisionChecker checker(problem.model, problem.obstacles, problem.collisions);
  double least = std::numeric_limits<double>::infinity();
  for (const Sample& s : t.samples) least = std::min(least, checker.distance(s.q).distance);
  return least;
}

// The throw with a 20% effort reserve, a true motion of it and that motion
// optimized for time, valid: made once for the tests that start from it.
struct FastestThrow {
  Problem problem = shipped_problem("five_bar_throw");
  Trajectory seed;
  OptimizeResult result;
  FastestThrow() {
    problem.planner.effort_reserve = 0.2;
    seed = true_motion(problem, (VecX(2) << 4.0, -3.0).finished(), 0.5);
    result = optimize(problem, seed, {});
    expect_valid(problem, result);
  }
};
const FastestThrow& fastest_throw() {
  static const FastestThrow t;
  return t;
}

// A ball just beside the fastest motion's path, on the side away from the
// seed's: the fastest motion comes within half the clearance, the seed keeps
// it. The motion optimized among the ball keeps the clearance (the check
// re-simulates it) and takes longer than the fastest motion without it.
TEST_F(Optimize, KeepsTheClearanceOfAnObstacleInTheFastestMotionsWay) {
  const FastestThrow& fastest = fastest_throw();
  Problem problem = fastest.problem;
  const Trajectory& seed = fastest.seed;
  const OptimizeResult& free = fastest.result;
  const std::vector<Vec2> seed_path = weight_path(problem.model, seed);
  const std::vector<Vec2> fast_path = weight_path(problem.model, free.trajectory);
  const Vec2 fast = fast_path[fast_path.size() / 2];
  Vec2 nearest = seed_path.front();
  for (const Vec2& p : seed_path)
    if ((p - fast).norm() < (nearest - fast).norm()) nearest = p;
  const Vec2 away = (fast - nearest).normalized();
  problem.collisions.clearance = 0.01;
  problem.collisions.check = std::vector<NamePair>{{"link3", "ball"}};
  const double radius = 0.05;
  auto place = [&](double offset) {
    const Vec2 c = fast + offset * away;
    problem.obstacles = {{"ball", sphere(Vec3(c.x(), c.y(), 0.0), radius)}};
  };
  double offset = 1.0;  // the distance grows with the offset at about 1 m/m
  for (int i = 0; i < 5; ++i) {
    place(offset);
    offset += 0.5 * problem.collisions.clearance - least_clearance(problem, free.trajectory);
  }
  place(offset);
  ASSERT_LT(least_clearance(problem, free.trajectory), 0.7 * problem.collisions.clearance);
  ASSERT_GT(least_clearance(problem, seed), problem.collisions.clearance);
  validate_problem(problem);
  const OptimizeResult among = optimize(problem, seed, {});
  expect_valid(problem, among);
  EXPECT_GE(least_clearance(problem, among.trajectory), problem.collisions.clearance);
  EXPECT_GT(among.duration_after, free.duration_after);
  EXPECT_LT(among.duration_after, seed.duration());
}

// Optimized with a 20% effort reserve, the throw runs at the reduced limits
// (the time-optimal motion lies on them) and is tracked on a robot 10%
// heavier: the controller's forces stay within the full limits, and the
// error within the order of what the mass error asks of the feedback
// (0.1 |ddq| / kp: a few mrad at kp = 400 and the throw's tens of rad/s^2).
TEST_F(Optimize, OptimizedMotionIsTrackedOnAHeavierRobot) {
  const FastestThrow& throw_ = fastest_throw();
  const Problem& problem = throw_.problem;
  const OptimizeResult& fastest = throw_.result;
  const std::string engine = engine_available("mujoco") ? "mujoco" : "kinoatlas";
  const auto robot = make_simulated_robot(engine, with_scaled_masses(problem.model, 1.1));
  const TrackingResult r = track(problem.model, fastest.trajectory, *robot, {});
  ASSERT_TRUE(r.completed()) << r.report.message;
  EXPECT_LT(r.report.max_error, 1e-2) << engine;
  EXPECT_LT(r.report.final_error, 5e-3) << engine;
  const VecX limits = effort_limits(problem.model);
  for (const Sample& s : r.executed.samples)
    for (int a = 0; a < limits.size(); ++a) ASSERT_LE(std::abs(s.u[a]), limits[a] * (1 + 1e-12));
}

// A longer duration asks for less effort: the optimal integral of u^2 falls.
TEST_F(Optimize, EffortFallsWithALongerDuration) {
  Problem problem = shipped_problem("four_bar_lift");
  const Trajectory seed = true_motion(problem, VecX::Constant(1, 6.0), 0.4);
  OptimizeSettings settings;
  settings.objective = Objective::effort;
  double previous = std::numeric_limits<double>::infinity();
  for (double duration : {0.4, 0.5, 0.6}) {
    settings.duration = duration;
    const OptimizeResult r = optimize(problem, seed, settings);
    expect_valid(problem, r);
    EXPECT_NEAR(r.duration_after, duration, 1e-12);
    EXPECT_LT(r.effort_after, previous);
    previous = r.effort_after;
  }
}

TEST_F(Optimize, RefusesSeedsOfOtherProblemsAndBadSettings) {
  Problem problem = shipped_problem("five_bar_throw");
  Trajectory seed = true_motion(problem, (VecX(2) << 4.0, -3.0).finished(), 0.3);
  Problem pendulum = shipped_problem("pendulum_swing_up");
  const Trajectory other = true_motion(pendulum, VecX::Constant(1, 1.0), 0.3);
  EXPECT_THROW(optimize(problem, other, {}), InputError);
  Trajectory moved = seed;
  moved.samples.front().v[0] += 0.1;
  try {
    optimize(problem, moved, {});
    ADD_FAILURE() << "a seed away from the start was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "samples[0]");
  }
  const auto refuses = [&](OptimizeSettings s, const char* field) {
    try {
      optimize(problem, seed, s);
      ADD_FAILURE() << field << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field);
    }
  };
  OptimizeSettings s;
  s.duration = 1.0;  // the time objective chooses its duration
  refuses(s, "duration");
  s.objective = Objective::effort;
  s.duration = -1.0;
  refuses(s, "duration");
  s = {};
  s.interval = 1e-4;
  refuses(s, "interval");
  s = {};
  s.time_limit = 0.0;
  refuses(s, "time_limit");
}

// A duration no motion can make within the limits: no trajectory, a reason.
TEST_F(Optimize, ReportsAnInfeasibleDuration) {
  Problem problem = shipped_problem("five_bar_throw");
  const Trajectory seed = true_motion(problem, (VecX(2) << 4.0, -3.0).finished(), 0.5);
  OptimizeSettings s;
  s.objective = Objective::effort;
  s.duration = 0.02;
  s.time_limit = 20.0;
  const OptimizeResult r = optimize(problem, seed, s);
  EXPECT_FALSE(r.succeeded());
  EXPECT_TRUE(r.trajectory.samples.empty());
  EXPECT_FALSE(r.message.empty());
}

// An ipopt.opt in the working directory is not read: it would change the
// solve, and Ipopt would write the output_file it names.
TEST_F(Optimize, IgnoresAnIpoptOptionsFileInTheWorkingDirectory) {
  Problem problem = shipped_problem("five_bar_throw");
  const Trajectory seed = true_motion(problem, (VecX(2) << 4.0, -3.0).finished(), 0.4);
  const std::filesystem::path dir = testing::test_dir(), before = std::filesystem::current_path();
  std::ofstream(dir / "ipopt.opt") << "output_file ipopt_output.txt\n";
  std::filesystem::current_path(dir);
  OptimizeSettings s;
  s.objective = Objective::effort;
  s.time_limit = 20.0;
  const OptimizeResult r = optimize(problem, seed, s);
  std::filesystem::current_path(before);
  EXPECT_TRUE(r.succeeded()) << r.message;
  EXPECT_FALSE(std::filesystem::exists(dir / "ipopt_output.txt"));
}

// Optimizations on several threads at once, as bench --jobs 2 --optimize
// runs them: Debian's MUMPS keeps global state, so the solves take turns,
// and each gives what it gives alone.
TEST_F(Optimize, ThreadsAtOnceGiveWhatEachGivesAlone) {
  Problem problem = shipped_problem("five_bar_throw");
  const Trajectory seed = true_motion(problem, (VecX(2) << 4.0, -3.0).finished(), 0.4);
  OptimizeSettings s;
  s.objective = Objective::effort;
  s.time_limit = 60.0;
  const OptimizeResult alone = optimize(problem, seed, s);
  ASSERT_TRUE(alone.succeeded()) << alone.message;
  std::vector<OptimizeResult> results(8);
  std::vector<std::thread> threads;
  for (OptimizeResult& r : results) threads.emplace_back([&, out = &r] { *out = optimize(problem, seed, s); });
  for (std::thread& t : threads) t.join();
  for (const OptimizeResult& r : results) {
    EXPECT_TRUE(r.succeeded()) << r.message;
    EXPECT_EQ(r.objective_after, alone.objective_after);
    EXPECT_EQ(r.iterations, alone.iterations);
  }
}

TEST_F(Optimize, CommandWritesAPlanThatCheckPasses) {
  Problem problem = shipped_problem("five_bar_throw");
  const Trajectory seed = true_motion(problem, (VecX(2) << 4.0, -3.0).finished(), 0.4);
  const std::string dir = testing::test_dir();
  // The problem with the moved goal, as a file beside its model.
  std::string text = testing::read_text(testing::source_path("problems/five_bar_throw.yaml"));
  const auto list = [](const VecX& x) {
    std::string s = "[";
    for (int i = 0; i < x.size(); ++i) s += fmt::format("{}{:.17g}", i ? ", " : "", x[i]);
    return s + "]";
  };
  const std::string problem_file = dir + "/throw.yaml";
  {
    std::ofstream out(problem_file);
    out << "model: " << testing::source_path("models/five_bar.yaml") << "\nstart:\n  q: " << list(problem.start_q)
        << "\n  v: " << list(problem.start_v) << "\ngoal:\n  q: " << list(problem.goal_q)
        << "\n  v: " << list(problem.goal_v) << "\nsingularity_avoidance: {enabled: true, margin: 0.054}\n";
  }
  PlanResult plan;
  plan.status = PlanStatus::solved;
  plan.trajectory = seed;
  write_plan(plan, dir + "/seed.json");
  std::string err;
  EXPECT_EQ(
      testing::run_cli(
          "optimize " + problem_file + " " + dir + "/seed.json --objective effort --out " + dir + "/opt.json", &err),
      0)
      << err;
  EXPECT_EQ(testing::run_cli("check " + problem_file + " " + dir + "/opt.json", &err), 0) << err;
  const TrajectoryFile read = read_trajectory_file(dir + "/opt.json");
  EXPECT_TRUE(read.success);
  // Bad input: one line, exit 2, nothing written.
  for (const std::string bad : {"--objective speed", "--duration 0", "--interval 5", "--objective time --duration 1"}) {
    EXPECT_EQ(testing::run_cli(
                  "optimize " + problem_file + " " + dir + "/seed.json " + bad + " --out " + dir + "/bad.json", &err),
              2)
        << bad;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  // No feasible motion in so short a time: exit 1, nothing written.
  EXPECT_EQ(testing::run_cli("optimize " + problem_file + " " + dir +
                                 "/seed.json --objective effort --duration "
                                 "0.02 --time-limit 20 --out " +
                                 dir + "/bad.json",
                             &err),
            1)
      << err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad.json"));
}

// Both stages in one call: the plan, then its optimization with what the
// plan left of the one time limit.
TEST_F(Optimize, PlanAndOptimizeRunsBothStagesWithinTheOneLimit) {
  Problem problem = shipped_problem("four_bar_lift");
  problem.planner.seed = 2;
  problem.planner.time_limit = 1e5;  // the same plan and optimum in every build
  const OptimizedPlan both = plan_and_optimize(problem, PlannerKind::atlas_rrt, Objective::effort);
  ASSERT_TRUE(both.plan.solved()) << both.plan.message;
  ASSERT_TRUE(both.optimized());
  expect_valid(problem, *both.optimization);
  EXPECT_EQ(&both.trajectory(), &both.optimization->trajectory);
  EXPECT_NEAR(both.optimization->duration_after, both.plan.trajectory.duration(), 1e-12);
  EXPECT_LT(both.optimization->effort_after, both.optimization->effort_before);
  EXPECT_NEAR(both.optimization->effort_before, effort_integral(both.plan.trajectory), 1e-9);
}

TEST_F(Optimize, PlanCommandOptimizesOrKeepsThePlan) {
  const std::string dir = testing::test_dir(), lift = testing::source_path("problems/four_bar_lift.yaml");
  std::string err;
  ASSERT_EQ(testing::run_cli("plan " + lift + " --seed 2 --optimize time --out " + dir + "/fast.json", &err), 0) << err;
  EXPECT_NE(err.find("optimized (time, optimal)"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli("check " + lift + " " + dir + "/fast.json", &err), 0) << err;
  EXPECT_NE(testing::read_text(dir + "/fast.json").find("\"optimization\""), std::string::npos);
  // No time left for the optimum: the plan is written as planned, and passes.
  ASSERT_EQ(testing::run_cli(
                "plan " + lift + " --seed 2 --optimize effort --time-limit 0.1 --out " + dir + "/kept.json", &err),
            0)
      << err;
  EXPECT_NE(err.find("not optimized"), std::string::npos) << err;
  EXPECT_EQ(testing::read_text(dir + "/kept.json").find("\"optimization\""), std::string::npos);
  EXPECT_EQ(testing::run_cli("check " + lift + " " + dir + "/kept.json", &err), 0) << err;
  // An unknown objective, on the command line or in the problem file.
  EXPECT_EQ(testing::run_cli("plan " + lift + " --optimize fast --out " + dir + "/bad.json", &err), 2);
  EXPECT_NE(err.find("--optimize: unknown objective 'fast'"), std::string::npos) << err;
  std::string text = testing::read_text(lift);
  text.replace(text.find("model: ../"), 10, "model: " + testing::source_path("") + "/");
  text.replace(text.find("planner:"), 8, "planner:\n  optimize: fast");
  std::ofstream(dir + "/lift.yaml") << text;
  EXPECT_EQ(testing::run_cli("plan " + dir + "/lift.yaml --out " + dir + "/bad.json", &err), 2);
  EXPECT_NE(err.find("planner.optimize: unknown objective 'fast'"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad.json"));
}

TEST_F(Optimize, BenchCommandGivesBothDurations) {
  const std::string dir = testing::test_dir(), lift = testing::source_path("problems/four_bar_lift.yaml");
  std::string err;
  ASSERT_EQ(
      testing::run_cli(
          "bench " + lift + " --seeds 1 --jobs 1 --optimize time --save " + dir + " > " + dir + "/bench.md", &err),
      0)
      << err;
  const std::string out = testing::read_text(dir + "/bench.md");
  EXPECT_NE(out.find("| seed | planned (s) | optimized (s) | ratio | optimizing (s) | check |"), std::string::npos)
      << out;
  EXPECT_NE(out.find("optimized 1/1 solved (check passed 1)"), std::string::npos) << out;
  const std::string optimized = dir + "/four_bar_lift_atlas-rrt_seed1_optimized.json";
  EXPECT_EQ(testing::run_cli("check " + lift + " " + optimized, &err), 0) << err;
  EXPECT_EQ(testing::run_cli("bench " + lift + " --seeds 1 --optimize fast", &err), 2);
  EXPECT_NE(err.find("--optimize: unknown objective 'fast'"), std::string::npos) << err;
}

}  // namespace
}  // namespace kinoatlas
