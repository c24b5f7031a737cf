// Spatial model files (docs/MODEL_FORMAT.md, "Spatial models"): a planar
// mechanism written in 3-D is the planar one (same dynamics, three of its
// six closure rows kept), universal joints expand into two revolute ones,
// and every kind of bad spatial input is one error naming file, line, field.
#include "test_support.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/model/closure_rows.hpp>
#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/model/model_io.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

namespace kinoatlas {
namespace {

// models/four_bar.yaml written as a spatial model: z = 0 appended to every
// point, the inertias about z as diagonals, the axes as vectors.
std::string spatial_four_bar_text() {
  std::string text = testing::read_text(testing::source_path("models/four_bar.yaml"));
  text = std::regex_replace(text, std::regex("name: four_bar"), "name: four_bar\nspace: spatial");
  text = std::regex_replace(text, std::regex(R"(\[(-?[0-9.]+), (-?[0-9.]+)\])"), "[$1, $2, 0.0]");
  text = std::regex_replace(text, std::regex(R"(inertia: ([0-9.]+))"), "inertia: [0.0, 0.0, $1]");
  return std::regex_replace(text, std::regex(R"(axis: \+z)"), "axis: [0.0, 0.0, 1.0]");
}

TEST(SpatialModel, PlanarFourBarInSpaceKeepsThreeRowsAndTheSameDynamics) {
  const Model planar = testing::shipped_model("four_bar");
  Model spatial = parse_model(spatial_four_bar_text(), "four_bar_spatial.yaml");
  ASSERT_TRUE(spatial.spatial);
  EXPECT_EQ(spatial.ne(), 6);  // every row until a closed state is given
  const ClosureRank rank = select_closure_rows(spatial, testing::four_bar_start_q());
  EXPECT_EQ(rank.rows, 6);
  EXPECT_EQ(rank.kept, 3);
  // x, y and the turn about z: the rows that move in the plane.
  EXPECT_EQ(spatial.closure_rows, (std::vector<int>{0, 1, 5}));
  EXPECT_EQ(spatial.dof(), 1);

  DynamicsData planar_data(planar), spatial_data(spatial);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const VecX q = testing::random_configuration(planar, testing::four_bar_start_q(), rng);
    const VecX v = testing::random_tangent_velocity(planar, q, rng);
    const VecX u = testing::random_action(planar, rng);
    const VecX ddq = forward_dynamics(planar, q, v, u, planar_data);
    EXPECT_LT((forward_dynamics(spatial, q, v, u, spatial_data) - ddq).norm(), 1e-9 * (1 + ddq.norm()));
    EXPECT_NEAR(singularity_function(spatial, q, spatial_data), singularity_function(planar, q, planar_data), 1e-12);
    EXPECT_NEAR(kinetic_energy(spatial, q, v, spatial_data), kinetic_energy(planar, q, v, planar_data), 1e-12);
    EXPECT_NEAR(potential_energy(spatial, q, spatial_data), potential_energy(planar, q, planar_data), 1e-12);
  }
}

TEST(SpatialModel, UniversalJointIsTwoRevoluteJointsThroughOnePoint) {
  const Model model = testing::shipped_model("delta");
  const Joint& first = model.joints[model.joint_index("elbow0_1")];
  const Joint& second = model.joints[model.joint_index("elbow0_2")];
  EXPECT_EQ(first.type, JointType::revolute);
  EXPECT_EQ(second.type, JointType::revolute);
  EXPECT_EQ(first.child, second.parent);
  EXPECT_EQ(model.links[first.child].name, "elbow0_cross");
  EXPECT_EQ(model.links[first.child].mass, 0.0);
  EXPECT_EQ(first.child_point, Vec3::Zero());
  EXPECT_EQ(second.parent_point, Vec3::Zero());
  EXPECT_LT((first.parent_point - Vec3(0.0, -0.5, 0.0)).norm(), 1e-15);
  EXPECT_NEAR(first.axis.dot(second.axis), 0.0, 1e-15);
  EXPECT_EQ(first.velocity_limit, 25.0);
  EXPECT_EQ(second.velocity_limit, 25.0);
}

std::string delta_variant(const std::string& from, const std::string& to) {
  std::string text = testing::read_text(testing::source_path("models/delta.yaml"));
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the model";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

int line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

void expect_rejected(const std::string& text, const std::string& needle, const std::string& field,
                     const std::string& problem) {
  try {
    parse_model(text, "variant.yaml");
    ADD_FAILURE() << "accepted; expected " << problem;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "variant.yaml");
    EXPECT_EQ(e.line(), line_of(text, needle)) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
  }
}

TEST(SpatialModelInput, JointAxisOfZeroLength) {
  const std::string text = delta_variant("axis: [1.0, 0.0, 0.0]", "axis: [0.0, 0.0, 0.0]");
  expect_rejected(text, "axis: [0.0, 0.0, 0.0]", "joints[0].axis", "must not be the zero vector");
}

TEST(SpatialModelInput, UniversalJointWhoseAxesAreNotOrthogonal) {
  const std::string text =
      delta_variant("axes: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]", "axes: [[1.0, 0.0, 0.0], [0.1, -1.0, 0.0]]");
  expect_rejected(text, "axes: [[1.0, 0.0, 0.0], [0.1", "joints[1].axes", "must be orthogonal");
}

TEST(SpatialModelInput, UniversalJointAxisOfZeroLength) {
  const std::string text =
      delta_variant("axes: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]", "axes: [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]");
  expect_rejected(text, "[0.0, 0.0, 0.0]]", "joints[1].axes[1]", "must not be the zero vector");
}

TEST(SpatialModelInput, UniversalJointWithTheSameNameForBothCoordinates) {
  const std::string text = delta_variant("axes: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]",
                                         "axes: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0]], coordinates: [a, a]");
  expect_rejected(text, "coordinates: [a, a]", "joints[1].coordinates", "duplicate joint name 'a'");
}

TEST(SpatialModelInput, OtherSpatialMistakes) {
  expect_rejected(delta_variant("space: spatial", "space: curved"), "space: curved", "space",
                  "expected planar or spatial");
  expect_rejected(delta_variant("B0: [0.0, -0.3, 0.0]", "B0: [0.0, -0.3]"), "B0: [0.0, -0.3]", "base.points.B0",
                  "expected 3 numbers, got 2");
  expect_rejected(delta_variant("velocity_limit: 25}\n  - {name: wrist0",
                                "velocity_limit: 25, actuated: true, effort_limit: 1}\n  - {name: wrist0"),
                  "actuated: true, effort_limit: 1}", "joints[1].actuated", "cannot be actuated");
  expect_rejected(delta_variant("axes: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]", "axes: [[1.0, 0.0, 0.0]]"),
                  "axes: [[1.0, 0.0, 0.0]]", "joints[1].axes", "expected two axes");
  expect_rejected(delta_variant("axis: [1.0, 0.0, 0.0]", "axis: w"), "axis: w", "joints[0].axis", "expected [x, y, z]");
  expect_rejected(delta_variant("inertia: [0.0, 0.0, 0.0]      # it never turns",
                                "inertia: [[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]"),
                  "inertia: [[1.0, 0.5", "links[6].inertia", "must be symmetric");
  expect_rejected(delta_variant("inertia: [0.0, 0.0, 0.0]      # it never turns",
                                "inertia: [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]"),
                  "inertia: [[1.0, 2.0", "links[6].inertia", "positive semi-definite");
  // A universal joint in a planar model.
  std::string planar = testing::read_text(testing::source_path("models/five_bar.yaml"));
  const std::string revolute = "type: revolute, axis: -z, parent: link2";
  planar.replace(planar.find(revolute), revolute.size(), "type: universal, axes: [x, y], parent: link2");
  expect_rejected(planar, "type: universal", "joints[1].type", "needs a spatial model");
}

// A spherical joint: three orthogonal axes, three coordinates, two crosses.
TEST(SpatialModelInput, SphericalJointExpandsAndIsChecked) {
  const Model model = testing::shipped_model("gough_stewart");
  EXPECT_GE(model.joint_index("top0_3"), 0);
  EXPECT_GE(model.link_index("top0_cross2"), 0);
  const int first = model.joint_index("top0_1"), third = model.joint_index("top0_3");
  EXPECT_EQ(model.joints[first].parent, model.link_index("piston0"));
  EXPECT_EQ(model.joints[third].child, model.link_index("platform"));
  EXPECT_LT((model.joints[third].child_point - Vec3(0.3 * std::cos(-M_PI / 4), 0.3 * std::sin(-M_PI / 4), 0.0)).norm(),
            1e-15);
  std::string text = testing::read_text(testing::source_path("models/gough_stewart.yaml"));
  const std::string axes = "spherical, axes: [[0.292117223797062, -0.9563825215681733, 0.0], [-0.8865821157681323";
  auto variant = [&](const std::string& to) {
    std::string t = text;
    t.replace(t.find(axes), axes.size(), to);
    return t;
  };
  expect_rejected(variant("spherical, axes: [[0.292117223797062, -0.9563825215681733, 0.1], [-0.8865821157681323"),
                  "axes: [[0.292117223797062, -0.9563825215681733, 0.1]", "joints[2].axes", "must be orthogonal");
  expect_rejected(variant("spherical, axes: [[-0.8865821157681323"), "spherical, axes: [[-0.8865821157681323",
                  "joints[2].axes", "expected three axes");
  const std::string tail = "child: platform, child_point: p0, velocity_limit: 10}";
  text.replace(text.find(tail), tail.size(),
               "child: platform, child_point: p0, velocity_limit: 10, actuated: true, effort_limit: 1}");
  expect_rejected(text, "actuated: true, effort_limit: 1}", "joints[2].actuated", "cannot be actuated");
}

// The singularity factor names coordinates of the right kinds.
TEST(SpatialModelInput, SingularityFactorIsChecked) {
  const std::string text = testing::read_text(testing::source_path("models/gough_stewart.yaml"));
  auto variant = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  expect_rejected(variant("constant: -0.027", "constant: 0"), "constant: 0", "singularity_factor.constant",
                  "must not be 0");
  expect_rejected(variant("powers: {l0: 2", "powers: {lx: 2"), "powers: {lx: 2", "singularity_factor.powers.lx",
                  "unknown joint 'lx'");
  expect_rejected(variant("powers: {l0: 2", "powers: {base0_1: 2"), "powers: {base0_1: 2",
                  "singularity_factor.powers.base0_1", "prismatic joint whose lower position limit is positive");
  expect_rejected(variant("powers: {l0: 2", "powers: {l0: 20"), "powers: {l0: 20", "singularity_factor.powers.l0",
                  "must be in [-12, 12]");
  expect_rejected(variant("cosines: [base0_2", "cosines: [l0"), "cosines: [l0", "singularity_factor.cosines[0]",
                  "a cosine needs a revolute joint");
  expect_rejected(variant("  cosines:", "  sines:"), "  sines:", "singularity_factor.sines", "unknown field");
}

// The command line: exit 2 and one line naming the file, line and field.
TEST(SpatialModelInput, CommandLineExitsWithTwo) {
  const std::string path = testing::test_dir() + "/delta_zero_axis.yaml";
  std::ofstream(path) << delta_variant("axis: [1.0, 0.0, 0.0]", "axis: [0.0, 0.0, 0.0]");
  std::string err;
  const std::string out = testing::test_dir() + "/delta_zero_axis.json";
  const std::string q(" --q 0,0,0,0,0,0,0,0,0,0,0,0,0,0,0");
  EXPECT_EQ(testing::run_cli("simulate " + path + q + " --duration 0.1 --out " + out, &err), 2) << err;
  EXPECT_NE(err.find(path + ":"), std::string::npos) << err;
  EXPECT_NE(err.find("joints[0].axis"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

// Stages that are planar for now refuse a spatial model by name.
TEST(SpatialModelInput, PlanarOnlyStagesSaySo) {
  const Model model = testing::shipped_model("delta");
  try {
    require_planar(model, "drawing a mechanism");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "space");
    EXPECT_NE(std::string(e.what()).find("model 'delta' is spatial"), std::string::npos);
  }
}

// ... and so does the command line: exit 2, one line naming the model's space.
TEST(SpatialModelInput, WorkspaceRefusesSpatialModels) {
  const std::string model = testing::source_path("models/delta.yaml");
  std::string err;
  EXPECT_EQ(testing::run_cli("workspace " + model + " --out " + testing::test_dir() + "/delta.svg", &err), 2);
  EXPECT_NE(err.find(model + ": space: "), std::string::npos) << err;
  EXPECT_NE(err.find("model 'delta' is spatial"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

}  // namespace
}  // namespace kinoatlas
