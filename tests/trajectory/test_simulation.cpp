// The simulate command end to end: file format, sampling, constraint residuals.
#include "test_support.hpp"

#include <kinoatlas/model/closure.hpp>
#include <kinoatlas/model/model_io.hpp>
#include <kinoatlas/planning/problem_io.hpp>
#include <kinoatlas/trajectory/simulate.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include <gtest/gtest.h>

namespace kinoatlas {
namespace {

TEST(SimulateCommand, WritesAVersionOneTrajectoryOnTheManifold) {
  const std::string out = testing::test_dir() + "/swing.json";
  const std::string csv = testing::test_dir() + "/swing.csv";
  std::string err;
  const int code =
      testing::run_cli("simulate " + testing::source_path("models/five_bar.yaml") +
                           " --q 1.4883902277104415,0.4671745577216398,2.3653051746204135,0.3390449936962651,"
                           "1.6232703534308268 --u 1,-1 --duration 1.5 --out " +
                           out + " --csv " + csv,
                       &err);
  ASSERT_EQ(code, 0) << err;
  const TrajectoryFile file = read_trajectory_file(out);
  const Trajectory& t = file.trajectory;
  EXPECT_TRUE(file.success);
  EXPECT_EQ(t.model, "five_bar");
  EXPECT_EQ(t.coordinates, (std::vector<std::string>{"q1", "q2", "q3", "q4", "q5"}));
  EXPECT_EQ(t.actuated, (std::vector<std::string>{"q1", "q5"}));
  ASSERT_GT(t.samples.size(), 10u);
  EXPECT_NEAR(t.samples.back().t, 1.5, 1e-12);
  const Model model = testing::shipped_model("five_bar");
  ClosureData closure(model);
  for (std::size_t i = 0; i < t.samples.size(); ++i) {
    const Sample& s = t.samples[i];
    if (i > 0) {
      EXPECT_LE(s.t - t.samples[i - 1].t, 0.05 + 1e-12);
    }
    EXPECT_DOUBLE_EQ(s.u[0], 1.0);
    EXPECT_DOUBLE_EQ(s.u[1], -1.0);
    compute_closure(model, s.q, nullptr, ClosureOrder::jacobian, closure);
    EXPECT_LT(closure.phi.norm(), 1e-10);
    EXPECT_LT((closure.phi_q * s.v).norm(), 1e-9);
  }
  EXPECT_GT((t.samples.back().q - t.samples.front().q).norm(), 0.01);  // it moved
}

TEST(SimulateCommand, HelpExplainsTheOptions) {
  std::string err;
  EXPECT_EQ(testing::run_cli("simulate --help", &err), 0);
  EXPECT_EQ(testing::run_cli("--help", &err), 0);
  EXPECT_EQ(testing::run_cli("no-such-command", &err), 2);
}

TEST(Simulate, StatesAndActionsOfTheWrongSizeAreInputErrorsNamingThem) {
  const Problem lift = testing::shipped_problem("four_bar_lift");
  for (const std::string field : {"q0", "v0", "u"}) {
    SimulationRequest request;
    request.q0 = lift.start_q;
    request.v0 = lift.start_v;
    request.u = VecX::Zero(lift.model.na());
    VecX& wrong = field == "q0" ? request.q0 : field == "v0" ? request.v0 : request.u;
    wrong = VecX::Zero(wrong.size() + 1);
    try {
      simulate(lift.model, request);
      ADD_FAILURE() << field << " of the wrong size was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  }
}

}  // namespace
}  // namespace kinoatlas
