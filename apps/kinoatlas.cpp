// kinoatlas: the command line. A thin layer over the library: parse options,
// call the API, turn errors into one line and an exit code.
//
// Exit codes: 0 success, 1 the task could not be done (a simulation that
// stopped early, no plan within the limits), 2 bad input, 3 internal error.

#include <kinoatlas/error.hpp>
#include <kinoatlas/manifold.hpp>
#include <kinoatlas/model_io.hpp>
#include <kinoatlas/projection.hpp>
#include <kinoatlas/simulation.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

namespace {

using namespace kinoatlas;

constexpr int kExitOk = 0, kExitFailed = 1, kExitBadInput = 2, kExitInternal = 3;

// "1.5,-2,0" -> vector; a clear InputError on anything else.
VecX parse_list(const std::string& text, const std::string& option) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    char* stop = nullptr;
    const double value = std::strtod(item.c_str(), &stop);
    if (item.empty() || stop != item.c_str() + item.size())
      throw InputError("command line", 0, option, fmt::format("'{}' is not a number", item));
    if (!std::isfinite(value))
      throw InputError("command line", 0, option, fmt::format("'{}' is not a finite number", item));
    values.push_back(value);
    start = end + 1;
  }
  return Eigen::Map<VecX>(values.data(), static_cast<Eigen::Index>(values.size()));
}

struct SimulateOptions {
  std::string model, q, v, u, out, csv, integrator = "rk4";
  double duration = 1.0, step = 0.01, margin = SingularityAvoidance{}.margin;
  bool force_projection = false, no_avoidance = false;
};

int run_simulate(const SimulateOptions& o) {
  const Model model = load_model(o.model);
  SimulationRequest request;
  request.q0 = parse_list(o.q, "--q");
  request.v0 = o.v.empty() ? VecX::Zero(model.nq()) : parse_list(o.v, "--v");
  request.u = o.u.empty() ? VecX::Zero(model.na()) : parse_list(o.u, "--u");
  if (request.u.size() != model.na())
    throw InputError("command line", 0, "--u",
                     fmt::format("expected {} actuator values (for {}), got {}", model.na(),
                                 fmt::join(model.actuated_names(), ", "), request.u.size()));
  if (!(o.duration > 0.0) || !std::isfinite(o.duration))
    throw InputError("command line", 0, "--duration", "must be a positive number of seconds");
  if (!(o.step > 0.0) || o.step > 0.05)
    throw InputError("command line", 0, "--step", "must be in (0, 0.05] seconds");
  if (!parse_integration_method(o.integrator, request.method))
    throw InputError("command line", 0, "--integrator",
                     fmt::format("unknown method '{}' (trapezoid, rk4 or ambient-rk4)", o.integrator));
  if (!(o.margin > 0.0))
    throw InputError("command line", 0, "--margin", "must be positive");
  const StateOrigin origin{"command line", 0, "--q", "--v"};
  accept_state(model, request.q0, request.v0, origin, o.force_projection);
  request.avoidance = {!o.no_avoidance, o.margin};
  require_outside_margin(model, request.q0, request.avoidance, origin);
  request.duration = o.duration;
  request.step = o.step;
  const Trajectory trajectory = simulate(model, request);
  write_trajectory_json(trajectory, o.out);
  if (!o.csv.empty()) write_trajectory_csv(trajectory, o.csv);
  const double t_end = trajectory.samples.back().t;
  if (!trajectory.success) {
    std::cerr << fmt::format("kinoatlas simulate: stopped at t = {:.3f} s: {}\n", t_end,
                             trajectory.extra.value("message", "failure"));
    return kExitFailed;
  }
  std::cerr << fmt::format("kinoatlas simulate: {} samples over {:.3f} s written to {}\n",
                           trajectory.samples.size(), t_end, o.out);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kinoatlas: dynamic motion planning for closed-chain robots that never crosses a "
               "forward singularity.\nExit codes: 0 success, 1 task not achieved, 2 bad input, "
               "3 internal error."};
  app.require_subcommand(1);

  SimulateOptions sim;
  CLI::App* simulate = app.add_subcommand(
      "simulate", "Simulate the mechanism under constant actuator forces from a given state.");
  simulate->add_option("model", sim.model, "Mechanism file (YAML)")->required();
  simulate->add_option("--q", sim.q, "Initial joint positions, comma-separated, in joint order")
      ->required();
  simulate->add_option("--v", sim.v, "Initial joint velocities, comma-separated (default 0)");
  simulate->add_option("--u", sim.u,
                       "Constant actuator forces/torques, comma-separated, in the order of the "
                       "actuated joints (default 0)");
  simulate->add_option("--duration", sim.duration, "Simulated time in seconds")->required();
  simulate->add_option("--step", sim.step, "Integration step in seconds, <= 0.05 (default 0.01)");
  simulate->add_option("--out", sim.out, "Trajectory output (JSON, kinoatlas.trajectory.v1)")
      ->required();
  simulate->add_option("--csv", sim.csv, "Also write the trajectory as CSV");
  simulate->add_option("--integrator", sim.integrator,
                       "rk4 (chart coordinates; default), trapezoid (implicit, chart "
                       "coordinates) or ambient-rk4 (no projection: drifts, for comparison)");
  simulate->add_option("--margin", sim.margin,
                       "Singularity margin: keep |det(Phi_r)| >= margin (default 0.054, the "
                       "reference five-bar value: |sin q3| >= 1/15)");
  simulate->add_flag("--no-singularity-avoidance", sim.no_avoidance,
                     "Simulate on (q, v) without the b det(Phi_r) = 1 equation");
  simulate->add_flag("--project", sim.force_projection,
                     "Project a state that is off the manifold instead of rejecting it");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (simulate->parsed()) return run_simulate(sim);
  } catch (const InputError& e) {
    std::cerr << "kinoatlas: error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "kinoatlas: internal error: " << e.what() << '\n';
    return kExitInternal;
  }
  return kExitInternal;
}
