// kinoatlas simulate: the mechanism under constant actuator forces.
#include "cli_common.hpp"

#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/model/model_io.hpp>
#include <kinoatlas/trajectory/simulate.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace kinoatlas::cli {

namespace {

struct SimulateOptions {
  std::string model, q, v, u, out, csv, integrator = "rk4";
  double duration = 1.0, step = 0.01, margin = SingularityAvoidance{}.margin;
  bool force_projection = false, no_avoidance = false;
};

int run_simulate(const SimulateOptions& o) {
  const Model model = load_model(o.model);
  std::vector<OutputPath> paths{{"--out", o.out}};
  if (!o.csv.empty()) paths.push_back({"--csv", o.csv});
  require_writable_outputs(paths, {model.source});
  SimulationRequest request;
  request.q0 = parse_list(o.q, "--q");
  request.v0 = o.v.empty() ? VecX::Zero(model.nq()) : parse_list(o.v, "--v");
  request.u = o.u.empty() ? VecX::Zero(model.na()) : parse_list(o.u, "--u");
  if (request.u.size() != model.na())
    throw InputError("command line", 0, "--u",
                     fmt::format("expected {} actuator values (for {}), got {}", model.na(),
                                 fmt::join(model.actuated_names(), ", "), request.u.size()));
  if (!parse_integration_method(o.integrator, request.method))
    throw InputError("command line", 0, "--integrator",
                     fmt::format("unknown method '{}' (rk4, trapezoid, projected-rk4 or ambient-rk4)", o.integrator));
  const StateOrigin origin{"command line", 0, "--q", "--v"};
  accept_state(model, request.q0, request.v0, origin, o.force_projection);
  request.avoidance = {!o.no_avoidance, o.margin};
  require_outside_margin(model, request.q0, request.avoidance, origin);
  request.duration = o.duration;
  request.step = o.step;
  SimulationResult result;
  try {
    result = simulate(model, request);
  } catch (const InputError& e) {
    rethrow_as_option(e, {{"duration", "--duration"}, {"step", "--step"}, {"u", "--u"}});
  }
  const Trajectory& trajectory = result.trajectory;
  std::vector<OutputText> outputs{{o.out, simulation_json(result)}};
  if (!o.csv.empty()) outputs.push_back({o.csv, trajectory_csv(trajectory)});
  write_files_atomically(outputs);
  const double t_end = trajectory.samples.back().t;
  if (!result.completed) {
    std::cerr << fmt::format("kinoatlas simulate: stopped at t = {:.3f} s: {} (trajectory so far in {})\n", t_end,
                             result.message, o.out);
    return kExitFailed;
  }
  std::cerr << fmt::format("kinoatlas simulate: {} samples over {:.3f} s written to {}\n", trajectory.samples.size(),
                           t_end, o.out);
  return kExitOk;
}

}  // namespace

Command add_simulate(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* sub =
      app.add_subcommand("simulate", "Simulate the mechanism under constant actuator forces from a given state.");
  sub->add_option("model", o->model, "Mechanism file (YAML)")->required();
  sub->add_option("--q", o->q, "Initial joint positions, comma-separated, in joint order")->required();
  sub->add_option("--v", o->v, "Initial joint velocities, comma-separated (default 0)");
  sub->add_option("--u", o->u,
                  "Constant actuator forces/torques, comma-separated, in the order of the "
                  "actuated joints (default 0)");
  sub->add_option("--duration", o->duration, "Simulated time in seconds, (0, 1e4]")->required();
  sub->add_option("--step", o->step, "Integration step in seconds, [1e-5, 0.05] (default 0.01)");

  sub->add_option("--out", o->out, "Trajectory output (JSON, kinoatlas.trajectory.v1)")->required();
  sub->add_option("--csv", o->csv, "Also write the trajectory as CSV");
  sub->add_option("--integrator", o->integrator,
                  "rk4 (chart coordinates; default), trapezoid (implicit, chart coordinates) or "
                  "ambient-rk4 (no projection: drifts, for comparison)");
  sub->add_option("--margin", o->margin,
                  "Singularity margin: keep |det(Phi_r)| >= margin (default 0.054, the reference "
                  "five-bar value: |sin q3| >= 1/15), [1e-6, 1000]")
      ->check(number_in(1e-6, 1e3));
  sub->add_flag("--no-singularity-avoidance", o->no_avoidance,
                "Simulate on (q, v) without the b det(Phi_r) = 1 equation");
  sub->add_flag("--project", o->force_projection, "Project a state that is off the manifold instead of rejecting it");
  return {sub, [o] { return run_simulate(*o); }};
}

}  // namespace kinoatlas::cli
