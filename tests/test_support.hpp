#pragma once
// Shared fixtures for the tests: shipped models, the reference states and
// random states on the constraint manifold.

#include <kinoatlas/kinoatlas.hpp>

#include <random>
#include <string>

namespace kinoatlas::testing {

std::string source_path(const std::string& relative);  // inside the source tree
Model shipped_model(const std::string& name);          // models/NAME.yaml
Problem shipped_problem(const std::string& name);      // problems/NAME.yaml

// docs/REFERENCE_TASKS.md, "The five-bar throw"
VecX five_bar_start_q();
VecX five_bar_goal_q();
VecX five_bar_goal_v();
// docs/REFERENCE_TASKS.md, "The four-bar lift"
VecX four_bar_start_q();
VecX four_bar_goal_q();

// docs/REFERENCE_TASKS.md, "The Delta pick-and-place": the joint coordinates of
// models/delta.yaml that put the platform centre at p, elbows out, by the
// Delta's own geometry (independent of the library's kinematics).
VecX delta_configuration(const Vec3& p);
// The reference's start platform position (-0.30, 0, -1.10) and belt velocity.
Vec3 delta_start_position();
Vec3 delta_start_velocity();
Vec3 delta_goal_position();
// Rates for a platform moving at `velocity`: central differences of
// delta_configuration along it.
VecX delta_rates(const Vec3& p, const Vec3& velocity);

// A configuration near `seed_q` moved onto Phi = 0, and a random velocity
// tangent to the constraints, scaled to about `speed` rad/s.
VecX random_configuration(const Model& model, const VecX& seed_q, std::mt19937& rng, double spread = 0.3);
VecX random_tangent_velocity(const Model& model, const VecX& q, std::mt19937& rng, double speed = 3.0);
VecX random_action(const Model& model, std::mt19937& rng);
// A point of `dim` independent normal coordinates of deviation `scale`.
VecX random_normal_point(int dim, std::mt19937& rng, double scale = 1.0);
// A generic starting configuration for each shipped model.
VecX seed_configuration(const Model& model);

// The whole content of a text file.
std::string read_text(const std::string& path);

// The running test's own directory for the files it writes: made fresh at
// the first call in a test, removed with everything in it when the test
// ends. Test programs run in parallel (ctest -j), and a fixed name in the
// system's temporary folder would be shared by them, by other builds and
// by the machine's users.
std::string test_dir();

// Runs the command-line program; returns its exit code and fills stderr text.
int run_cli(const std::string& arguments, std::string* stderr_text = nullptr);

}  // namespace kinoatlas::testing

#include <kinoatlas/manifold/manifold.hpp>

namespace kinoatlas::testing {
// The state x = (q, v[, b]) of a (nearly) consistent q, v, moved onto X.
VecX on_manifold(const StateManifold& manifold, VecX q, VecX v);
}  // namespace kinoatlas::testing

namespace kinoatlas::testing {
// Every number of a trajectory's samples (t, q, v, u, b) in order, for
// comparing two trajectories exactly.
std::vector<double> trajectory_values(const Trajectory& trajectory);
}  // namespace kinoatlas::testing
