// Reading model files: the shipped models, and one test per kind of bad input
// (the message names the file, line and field; the CLI exits with code 2).
#include "test_support.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/model/model_io.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace kinoatlas {
namespace {

using testing::run_cli;
using testing::shipped_model;
using testing::source_path;

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the model";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Writes a variant of the five-bar file and returns its path.
std::string five_bar_variant(const std::string& name, const std::string& from, const std::string& to) {
  const std::string path = testing::test_dir() + "/" + name + ".yaml";
  std::ofstream(path) << replace_once(testing::read_text(source_path("models/five_bar.yaml")), from, to);
  return path;
}

const std::string kStart =
    "--q 1.4883902277104415,0.4671745577216398,2.3653051746204135,"
    "0.3390449936962651,1.6232703534308268";

// Expects `kinoatlas simulate` on the file to exit 2 with a message that
// names the file, the line and the field.
void expect_rejected(const std::string& path, int line, const std::string& field, const std::string& problem) {
  std::string err;
  const std::string out = testing::test_dir() + "/rejected.json";
  const int code = run_cli("simulate " + path + " " + kStart + " --duration 0.1 --out " + out, &err);
  EXPECT_EQ(code, 2) << err;
  EXPECT_NE(err.find(path + ":" + std::to_string(line) + ": " + field), std::string::npos) << err;
  EXPECT_NE(err.find(problem), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << "one line: " << err;
}

TEST(ModelFiles, ShippedModelsLoad) {
  const Model five = shipped_model("five_bar");
  EXPECT_EQ(five.nq(), 5);
  EXPECT_EQ(five.ne(), 3);
  EXPECT_EQ(five.dof(), 2);
  EXPECT_EQ(five.actuated, (std::vector<int>{0, 4}));
  EXPECT_EQ(five.unactuated, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(five.coordinate_names(), (std::vector<std::string>{"q1", "q2", "q3", "q4", "q5"}));
  EXPECT_EQ(five.bodies.size(), 5u);  // four links and the weight
  const Model four = shipped_model("four_bar");
  EXPECT_EQ(four.nq(), 4);
  EXPECT_EQ(four.dof(), 1);
  const Model pendulum = shipped_model("pendulum");
  EXPECT_EQ(pendulum.ne(), 0);
  EXPECT_EQ(pendulum.na(), 1);
}

TEST(ModelFiles, MissingField) {
  const std::string path = five_bar_variant("missing_mass", "    mass: 0.5\n    com: [0.45", "    com: [0.45");
  expect_rejected(path, 22, "links[1].mass", "missing required field");
}

TEST(ModelFiles, WrongType) {
  const std::string path =
      five_bar_variant("wrong_type", "velocity_limit: 25, actuated: true", "velocity_limit: fast, actuated: true");
  expect_rejected(path, 47, "joints[0].velocity_limit", "expected a number");
}

TEST(ModelFiles, NegativeMass) {
  const std::string path =
      five_bar_variant("negative_mass", "    mass: 0.5\n    com: [0.57", "    mass: -0.5\n    com: [0.57");
  expect_rejected(path, 16, "links[0].mass", "must not be negative");
}

TEST(ModelFiles, WrongVectorLength) {
  const std::string path = five_bar_variant("wrong_length", "com: [0.45, 0.0]", "com: [0.45, 0.0, 1.0]");
  expect_rejected(path, 24, "links[1].com", "expected 2 numbers, got 3");
}

TEST(ModelFiles, NotANumber) {
  const std::string path = five_bar_variant("nan_inertia", "inertia: 0.03375", "inertia: .nan");
  expect_rejected(path, 25, "links[1].inertia", "must be a finite number");
}

TEST(ModelFiles, UnknownLink) {
  const std::string path =
      five_bar_variant("unknown_link", "parent: link2, parent_point: A", "parent: link9, parent_point: A");
  expect_rejected(path, 48, "joints[1].parent", "unknown link 'link9'");
}

TEST(ModelFiles, LoopThatIsNotACycle) {
  const std::string path = five_bar_variant("bad_loop", "[q1, q2, q3, q4, q5]", "[q1, q3, q2, q4, q5]");
  expect_rejected(path, 59, "loops[0][1]", "does not touch link");
}

TEST(ModelFiles, UnknownWorkingModeJoint) {
  const std::string path = five_bar_variant("bad_mode", "working_mode: [q2, q4]", "working_mode: [q2, q7]");
  expect_rejected(path, 67, "working_mode[1]", "unknown joint 'q7'");
}

TEST(ModelFiles, UnknownField) {
  const std::string path = five_bar_variant("unknown_model_field", "gravity:", "gravty:");
  expect_rejected(path, 9, "gravty", "unknown field");
}

TEST(ModelFiles, MissingFile) {
  std::string err;
  EXPECT_EQ(run_cli("simulate /nonexistent/model.yaml " + kStart + " --duration 1 --out x.json", &err), 2);
  EXPECT_NE(err.find("/nonexistent/model.yaml: cannot open file"), std::string::npos) << err;
}

TEST(ModelFiles, LoopThatDoesNotCloseAtTheGivenState) {
  std::string err;
  const int code = run_cli("simulate " + source_path("models/five_bar.yaml") +
                               " --q 1.5,0.4671745577216398,2.3653051746204135,0.3390449936962651,"
                               "1.6232703534308268 --duration 0.1 --out " +
                               testing::test_dir() + "/x.json",
                           &err);
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("command line: --q: the loops do not close"), std::string::npos) << err;
}

TEST(ModelFiles, WrongStateLength) {
  std::string err;
  const int code = run_cli("simulate " + source_path("models/five_bar.yaml") + " --q 1,2,3 --duration 0.1 --out " +
                               testing::test_dir() + "/x.json",
                           &err);
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--q: expected 5 positions"), std::string::npos) << err;
}

TEST(ModelFiles, NaNOnTheCommandLine) {
  std::string err;
  const int code = run_cli("simulate " + source_path("models/five_bar.yaml") + " " + kStart +
                               " --u nan,0 --duration 0.1 --out " + testing::test_dir() + "/x.json",
                           &err);
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--u: 'nan' is not a finite number"), std::string::npos) << err;
}

TEST(ModelFiles, ErrorsNameFileLineAndFieldInTheApi) {
  try {
    parse_model("name: x\nlinks: 3\njoints: []\n", "inline.yaml");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "inline.yaml");
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "links");
  }
}

}  // namespace
}  // namespace kinoatlas
