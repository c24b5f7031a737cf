#include "test_support.hpp"

#include <kinoatlas/model/closure.hpp>
#include <kinoatlas/model/model_io.hpp>
#include <kinoatlas/model/constraint_projection.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace kinoatlas::testing {

namespace {

std::string current_test_dir;  // the running test's, once made

void remove_test_dir() {
  if (current_test_dir.empty()) return;
  std::error_code ignored;
  std::filesystem::remove_all(current_test_dir, ignored);
  current_test_dir.clear();
}

class TestDirRemover : public ::testing::EmptyTestEventListener {
  void OnTestEnd(const ::testing::TestInfo&) override { remove_test_dir(); }
};

// Registered before gtest's main runs the tests; gtest owns the listener.
const bool test_dir_remover = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new TestDirRemover);
  return true;
}();

}  // namespace

std::string test_dir() {
  if (!current_test_dir.empty()) return current_test_dir;
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "outside_a_test";
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.') c = '_';
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("kinoatlas_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  current_test_dir = dir.string();
  return current_test_dir;
}

std::string source_path(const std::string& relative) { return std::string(KINOATLAS_SOURCE_DIR) + "/" + relative; }

Model shipped_model(const std::string& name) { return load_model(source_path("models/" + name + ".yaml")); }
Problem shipped_problem(const std::string& name) { return load_problem(source_path("problems/" + name + ".yaml")); }

namespace {
VecX vec(std::initializer_list<double> values) {
  VecX v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v[i++] = x;
  return v;
}
}  // namespace

VecX five_bar_start_q() {
  return vec({1.4883902277104415, 0.4671745577216398, 2.3653051746204135, 0.3390449936962651, 1.6232703534308268});
}
VecX five_bar_goal_q() {
  return vec({-2.2003289671234887, 0.9766878207847952, 2.3840215553861461, 1.0078742071966940, -2.1682546162441461});
}
VecX five_bar_goal_v() {
  return vec({-1.430612088309548, -8.236934400988266, 4.818671465738205, -0.984895566039733, 5.833770589599342});
}
VecX four_bar_start_q() { return vec({1.266103673046205, 1.875488980166699, 1.875488980763652, 1.266103673203655}); }
VecX four_bar_goal_q() { return vec({-2.498091546180760, 2.498091544128014, 2.498091545489701, -2.498091543436972}); }

VecX delta_configuration(const Vec3& p) {
  // Leg k (alpha = -90, 30, 150 degrees): outward u, motor axis a = z x u,
  // motor at 0.3 u, upper arm 0.5, forearm 1.0, platform joint at p + 0.1 u.
  const Vec3 z = Vec3::UnitZ();
  VecX q(15);
  for (int k = 0; k < 3; ++k) {
    const double alpha = (-90.0 + 120.0 * k) * std::numbers::pi / 180.0;
    const Vec3 u(std::cos(alpha), std::sin(alpha), 0.0), a = z.cross(u);
    const Vec3 d = p + 0.1 * u - 0.3 * u;  // motor to platform joint
    // |d - 0.5 (cos t u - sin t z)| = 1  <=>  d.u cos t - d.z sin t = |d|^2 - 0.75
    const double du = d.dot(u), dz = d.dot(z), r = std::hypot(du, dz);
    const double theta = -std::atan2(dz, du) - std::acos((d.squaredNorm() - 0.75) / r);
    const Vec3 elbow = 0.5 * (std::cos(theta) * u - std::sin(theta) * z);
    const Vec3 n = d - elbow;  // unit forearm direction
    // n = R(a, phi) R(u, e2) (-z) = -cos e2 (cos phi z + sin phi u) + sin e2 a;
    // the platform keeps the base's orientation, so its joint undoes both.
    const double e2 = std::asin(n.dot(a)), phi = std::atan2(-n.dot(u), -n.dot(z));
    q.segment<5>(5 * k) << theta, phi - theta, e2, -e2, -phi;
  }
  return q;
}

Vec3 delta_start_position() { return {-0.30, 0.0, -1.10}; }
Vec3 delta_start_velocity() { return {0.0, -0.5, 0.0}; }
Vec3 delta_goal_position() { return {0.25, 0.0, -1.12}; }

VecX delta_rates(const Vec3& p, const Vec3& velocity) {
  const double h = 1e-5;
  return (delta_configuration(p + h * velocity) - delta_configuration(p - h * velocity)) / (2 * h);
}

VecX seed_configuration(const Model& model) {
  if (model.name == "delta") return delta_configuration(delta_start_position());
  if (model.name == "five_bar") return five_bar_start_q();
  if (model.name == "four_bar") return four_bar_start_q();
  if (model.name == "three_rrr") return load_problem(source_path("problems/three_rrr_move.yaml")).start_q;
  return VecX::Constant(model.nq(), 0.3);
}

VecX random_configuration(const Model& model, const VecX& seed_q, std::mt19937& rng, double spread) {
  std::uniform_real_distribution<double> noise(-spread, spread);
  ClosureData data(model);
  // Newton from far off may meet a configuration where the loops lose rank
  // (the Delta's 15 coordinates, once in twenty): draw again.
  for (int attempt = 0;; ++attempt) {
    VecX q = seed_q;
    for (int i = 0; i < q.size(); ++i) q[i] += noise(rng);
    try {
      project_position(model, q, data);
      return q;
    } catch (const NumericalError&) {
      if (attempt == 9) throw;
    }
  }
}

VecX random_tangent_velocity(const Model& model, const VecX& q, std::mt19937& rng, double speed) {
  std::normal_distribution<double> normal(0.0, 1.0);
  VecX v(model.nq());
  for (int i = 0; i < v.size(); ++i) v[i] = normal(rng);
  ClosureData data(model);
  project_velocity(model, q, v, data);
  return v * (speed / std::max(v.norm(), 1e-12));
}

VecX random_action(const Model& model, std::mt19937& rng) {
  VecX u(model.na());
  for (int i = 0; i < model.na(); ++i) {
    const double limit = model.joints[model.actuated[i]].effort_limit;
    u[i] = std::uniform_real_distribution<double>(-limit, limit)(rng);
  }
  return u;
}

VecX random_normal_point(int dim, std::mt19937& rng, double scale) {
  std::normal_distribution<double> normal(0.0, scale);
  return VecX::NullaryExpr(dim, [&](Eigen::Index) { return normal(rng); });
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

int run_cli(const std::string& arguments, std::string* stderr_text) {
  // One file per call and process: ctest runs test programs in parallel.
  static int calls = 0;
  const std::string err_file =
      test_dir() + "/kinoatlas_cli_stderr_" + std::to_string(::getpid()) + "_" + std::to_string(calls++) + ".txt";
  // Standard output goes nowhere unless the arguments redirect it.
  const bool redirected = arguments.find('>') != std::string::npos;
  const std::string command =
      std::string(KINOATLAS_CLI) + " " + arguments + (redirected ? "" : " >/dev/null") + " 2>" + err_file;
  const int status = std::system(command.c_str());
  if (stderr_text) *stderr_text = read_text(err_file);
  std::remove(err_file.c_str());  // thousands of runs: leave nothing behind
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace kinoatlas::testing

namespace kinoatlas::testing {
VecX on_manifold(const StateManifold& manifold, VecX q, VecX v) {
  const Model& model = manifold.model();
  accept_state(model, q, v, {"test", 0, "q", "v"});
  DynamicsData data(model);
  return manifold.compose(q, v, manifold.has_b() ? manifold.b_of(q, data) : 0.0);
}
}  // namespace kinoatlas::testing

namespace kinoatlas::testing {

std::vector<double> trajectory_values(const Trajectory& trajectory) {
  std::vector<double> values;
  for (const Sample& s : trajectory.samples) {
    values.push_back(s.t);
    for (const VecX* x : {&s.q, &s.v, &s.u}) values.insert(values.end(), x->data(), x->data() + x->size());
    values.push_back(s.b.value_or(0.0));
  }
  return values;
}

}  // namespace kinoatlas::testing
