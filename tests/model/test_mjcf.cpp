// Models from MJCF (docs/MJCF.md): every shipped model written as MJCF and
// read back has the same dynamics; a file in MuJoCo's own idiom moves as
// MuJoCo simulates it; what kinoatlas does not have is refused by name.
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/execution/mjcf_export.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>
#include <kinoatlas/model/mjcf_import.hpp>
#include <kinoatlas/model/model_io.hpp>
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/planner.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#ifdef KINOATLAS_TEST_MUJOCO
#include <mujoco/mujoco.h>
#endif

#include <fmt/format.h>

#include <fstream>
#include <random>

namespace kinoatlas {
namespace {

#ifdef KINOATLAS_TEST_MUJOCO

std::string written(const std::string& name, const std::string& text) {
  const std::string path = testing::test_dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

Model round_trip(const Problem& p) {
  return load_model(written(p.model.name + "_round_trip.xml", model_mjcf(p.model, p.start_q)));
}

class ShippedProblem : public ::testing::TestWithParam<std::string> {};

// The same coordinates, limits and forward dynamics (1e-9 relative) at the
// start and at states around it.
TEST_P(ShippedProblem, ReadBackFromMjcfHasTheSameDynamics) {
  const Problem p = testing::shipped_problem(GetParam());
  const Model m = round_trip(p);
  EXPECT_EQ(m.name, p.model.name);
  EXPECT_EQ(m.coordinate_names(), p.model.coordinate_names());
  EXPECT_EQ(m.actuated_names(), p.model.actuated_names());
  EXPECT_EQ(m.spatial, p.model.spatial);
  EXPECT_EQ(m.loops.size(), p.model.loops.size());
  EXPECT_EQ(m.dof(), p.model.dof());
  EXPECT_EQ(m.working_mode, p.model.working_mode);
  for (int j = 0; j < m.nq(); ++j) {
    EXPECT_EQ(m.joints[j].velocity_limit, p.model.joints[j].velocity_limit);
    EXPECT_EQ(m.joints[j].effort_limit, p.model.joints[j].effort_limit);
    EXPECT_NEAR(m.joints[j].damping, p.model.joints[j].damping, 1e-15);
  }
  std::mt19937 rng(3);
  DynamicsData a(p.model), b(m);
  for (int trial = 0; trial < 5; ++trial) {
    const VecX v = trial == 0 ? VecX(p.start_v) : testing::random_tangent_velocity(p.model, p.start_q, rng, 1.0);
    const VecX u = testing::random_action(p.model, rng);
    const VecX expected = forward_dynamics(p.model, p.start_q, v, u, a);
    const VecX got = forward_dynamics(m, p.start_q, v, u, b);
    EXPECT_LT((got - expected).norm(), 1e-9 * (1 + expected.norm())) << trial;
    EXPECT_NEAR(singularity_function(m, p.start_q, b), singularity_function(p.model, p.start_q, a), 1e-9);
  }
}

// A plan for the model as written passes check with the model as read
// back (the plans of one seed differ: MuJoCo's compiler recomposes the
// inertias, and a 1e-15 change of one centre of mass changes the tree).
TEST_P(ShippedProblem, APlanPassesCheckOnTheModelReadBack) {
  Problem p = testing::shipped_problem(GetParam());
  p.planner.seed = 2;
  p.planner.time_limit = 1e5;
  const PlanResult r = plan(p);
  ASSERT_TRUE(r.solved()) << r.message;
  Problem read_back = p;
  read_back.model = round_trip(p);
  const CheckReport report = check_trajectory(read_back, r.trajectory);
  EXPECT_TRUE(report.passed()) << format_report(report, read_back);
}

// The largest difference of the tree joints over `duration` between
// MuJoCo's own simulation of the file (mj_step, its RK4 at the file's
// step) and kinoatlas' of the model read from it (projected RK4), from the
// file's pose at rest under constant motor commands.
double difference_from_mujoco(const std::string& path, double ctrl, double duration) {
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  EXPECT_NE(m, nullptr) << error;
  if (!m) return 1e9;
  mjData* d = mj_makeData(m);
  mju_zero(d->qpos, m->nq);
  const Model model = load_model(path);
  VecX q = VecX::Zero(model.nq()), v = VecX::Zero(model.nq()), u(model.na());
  for (int i = 0; i < m->nu; ++i) {
    d->ctrl[i] = ctrl;
    u[i] = ctrl * m->actuator_gear[6 * i];  // the model's u: the joint's force
  }
  ProjectedRk4 rk4(model);
  const int steps = static_cast<int>(std::round(duration / m->opt.timestep));
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    mj_step(m, d);
    rk4.step(model, q, v, u, m->opt.timestep);
    for (int j = 0; j < m->njnt; ++j)
      worst =
          std::max(worst, std::abs(d->qpos[m->jnt_qposadr[j]] - q[model.joint_index(mj_id2name(m, mjOBJ_JOINT, j))]));
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  return worst;
}

TEST(MjcfIdiom, AFourBarMovesAsMuJoCoSimulatesIt) {
  const std::string path = testing::source_path("models/mjcf/four_bar.xml");
  const Model model = load_model(path);
  EXPECT_FALSE(model.spatial);  // hinges about y in the x-z plane: planar
  EXPECT_EQ(model.nq(), 4);
  EXPECT_EQ(model.dof(), 1);
  EXPECT_DOUBLE_EQ(model.joints[0].effort_limit, 10.0);  // gear 2 x ctrlrange 5
  const double difference = difference_from_mujoco(path, 3.0, 0.5);
  std::cout << "four-bar: largest difference from mj_step over 0.5 s " << difference << " rad\n";
  EXPECT_LT(difference, 1e-6);
}

// Each element kinoatlas has no counterpart for is refused, naming it.
TEST(MjcfRefusals, WhatKinoatlasDoesNotHaveIsNamed) {
  const std::string body = R"(<body name="arm"><joint name="hinge" type="hinge" axis="0 1 0" {}/>
      <geom type="capsule" fromto="0 0 0 1 0 0" size="0.02"/>{}</body>)";
  const struct {
    std::string xml, field, words;
  } cases[] = {
      {"<worldbody><body><joint type=\"ball\"/><geom size=\"0.1\"/></body></worldbody>", "joint", "ball"},
      {"<worldbody><body><freejoint/><geom size=\"0.1\"/></body></worldbody>", "joint", "free"},
      {"<worldbody>" + fmt::format(fmt::runtime(body), "armature=\"0.1\"", "") + "</worldbody>", "joint", "armature"},
      {"<worldbody>" + fmt::format(fmt::runtime(body), "frictionloss=\"0.1\"", "") + "</worldbody>", "joint",
       "friction"},
      {"<worldbody>" + fmt::format(fmt::runtime(body), "stiffness=\"3\"", "") + "</worldbody>", "joint", "springs"},
      {"<worldbody>" + fmt::format(fmt::runtime(body), "", "<site name=\"s\"/>") +
           "</worldbody><tendon><fixed name=\"t\"><joint joint=\"hinge\" coef=\"1\"/></fixed></tendon>",
       "tendon", "'t'"},
      {"<worldbody>" + fmt::format(fmt::runtime(body), "", "") +
           "</worldbody><equality><weld body1=\"arm\"/></equality>",
       "equality", "weld"},
      {"<worldbody>" + fmt::format(fmt::runtime(body), "", "") +
           "</worldbody><equality><connect body1=\"arm\" anchor=\"1 0.5 0\"/></equality>",
       "equality", "ball joint"},
      {"<worldbody><geom name=\"floor\" type=\"plane\" size=\"1 1 1\"/>" + fmt::format(fmt::runtime(body), "", "") +
           "</worldbody><contact><pair geom1=\"floor\" geom2=\"floor\"/></contact>",
       "contact", "contacts"},
      {"<worldbody><geom name=\"floor\" type=\"plane\" size=\"1 1 1\"/>" + fmt::format(fmt::runtime(body), "", "") +
           "</worldbody>",
       "geom", "'floor'"},
      {"<worldbody>" + fmt::format(fmt::runtime(body), "", "") +
           "</worldbody><actuator><position joint=\"hinge\" kp=\"10\"/></actuator>",
       "actuator", "motors"},
      {"<worldbody>" + fmt::format(fmt::runtime(body), "", "") +
           "</worldbody><actuator><motor joint=\"hinge\"/></actuator>",
       "actuator", "ctrlrange"},
      {"<worldbody>" + fmt::format(fmt::runtime(body), "", "") +
           "</worldbody><actuator><motor joint=\"hinge\" ctrllimited=\"true\" ctrlrange=\"-1 2\"/></actuator>",
       "actuator", "symmetric"},
      {"<worldbody>" + fmt::format(fmt::runtime(body), "", "") +
           "</worldbody><custom><numeric name=\"kinoatlas:speed:hinge\" data=\"1\"/></custom>",
       "custom", "not a kinoatlas setting"},
      {"<worldbody><body><geom size=\"0.1\"/></worldbody>", "(mjcf)", "MuJoCo cannot compile it"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string path = written(fmt::format("refused{}.xml", i++), "<mujoco>" + c.xml + "</mujoco>");
    try {
      load_model(path);
      ADD_FAILURE() << c.xml << ": no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), c.field) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.words), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

// A problem names an MJCF model as it names a YAML one; it plans and checks.
TEST(MjcfIdiom, AProblemOnAnMjcfModelPlansAndChecks) {
  Problem p = testing::shipped_problem("four_bar_mjcf_swing");
  p.planner.time_limit = 1e5;
  const PlanResult r = plan(p);
  ASSERT_TRUE(r.solved()) << r.message;
  EXPECT_TRUE(check_trajectory(p, r.trajectory).passed());
}

// kinoatlas model prints a model as read and writes it in either format.
TEST(MjcfCommand, ModelPrintsAndWritesBothWays) {
  const std::string yaml = testing::test_dir() + "/four_bar.yaml", xml = testing::test_dir() + "/five_bar.xml";
  std::string err;
  ASSERT_EQ(testing::run_cli("model " + testing::source_path("models/mjcf/four_bar.xml") + " --yaml " + yaml, &err), 0)
      << err;
  const Model read = load_model(testing::source_path("models/mjcf/four_bar.xml"));
  EXPECT_EQ(parse_model(testing::read_text(yaml), "four_bar.yaml").coordinate_names(), read.coordinate_names());
  EXPECT_EQ(testing::run_cli("model " + testing::source_path("models/five_bar.yaml") + " --mjcf " + xml, &err), 2);
  EXPECT_NE(err.find("--pose-from"), std::string::npos) << err;
  ASSERT_EQ(testing::run_cli("model " + testing::source_path("models/five_bar.yaml") + " --mjcf " + xml +
                                 " --pose-from " + testing::source_path("problems/five_bar_throw.yaml"),
                             &err),
            0)
      << err;
  EXPECT_EQ(load_model(xml).coordinate_names(), testing::shipped_model("five_bar").coordinate_names());
  EXPECT_EQ(testing::run_cli("model " + testing::source_path("models/five_bar.yaml") + " --mjcf " + xml +
                                 " --pose-from " + testing::source_path("problems/four_bar_lift.yaml"),
                             &err),
            2);  // another model's problem
}

INSTANTIATE_TEST_SUITE_P(All, ShippedProblem,
                         ::testing::Values("pendulum_swing_up", "five_bar_throw", "four_bar_lift", "three_rrr_move",
                                           "delta_pick_place"));

#endif

}  // namespace
}  // namespace kinoatlas
