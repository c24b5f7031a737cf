// kinoatlas track / replay: execute a plan on a simulated robot (ours or
// MuJoCo), with computed-torque feedback or open loop.
#include "cli_common.hpp"

#include <kinoatlas/execution/tracking.hpp>

#include <fmt/format.h>

#include <iostream>
#include <limits>
#include <memory>

namespace kinoatlas::cli {

namespace {

struct TrackOptions {
  std::string problem, trajectory, out, engine = "kinoatlas";
  TrackingSettings settings;
  double mass_error = 0.0;
};

// "rad", "m" or "rad or m": the unit of the (actuated) joints' positions.
std::string position_unit(const Model& model, bool actuated_only) {
  bool turns = false, slides = false;
  for (const Joint& joint : model.joints) {
    if (actuated_only && !joint.actuated) continue;
    (joint.type == JointType::revolute ? turns : slides) = true;
  }
  return turns && slides ? "rad or m" : slides ? "m" : "rad";
}

int run_track(const TrackOptions& o, bool feedback) {
  const Problem problem = load_problem(o.problem);
  std::vector<std::string> inputs = problem_inputs(problem);
  inputs.push_back(o.trajectory);
  require_writable_outputs({{"--out", o.out}}, inputs);
  const Trajectory plan = read_trajectory(o.trajectory);
  TrackingSettings settings = o.settings;
  settings.feedback = feedback;
  std::unique_ptr<SimulatedRobot> robot;
  TrackingResult result;
  try {
    robot = make_simulated_robot(o.engine, with_scaled_masses(problem.model, 1.0 + o.mass_error), problem.obstacles,
                                 problem.collisions);
    result = track(problem.model, plan, *robot, settings);
  } catch (const InputError& e) {
    rethrow_as_option(e, {{"engine", "--engine"},
                          {"initial_error", "--initial-error"},
                          {"step", "--step"},
                          {"kp", "--kp"},
                          {"kd", "--kd"},
                          {"sensor_noise", "--sensor-noise"}});
  }
  write_tracking(result, o.out);
  const TrackingReport& r = result.report;
  const std::string actuated = position_unit(problem.model, true), all = position_unit(problem.model, false);
  std::cout << fmt::format(
      "kinoatlas {} on {} ({} steps, mass error {:+.0f}%): max error {:.3g} {} (rms {:.3g}, final "
      "{:.3g}), all joints {:.3g} {}, rates {:.3g} {}{}; max |u|/limit {:.2f}, saturated {:.1f}% of "
      "steps; min |det(Phi_r)| {:.4f}; loop residual <= {:.2g} m; written to {}\n",
      feedback ? "track" : "replay", robot->name(), r.steps, 100 * o.mass_error, r.max_error, actuated, r.rms_error,
      r.final_error, r.max_full_error, all, r.max_velocity_error, all == "rad or m" ? "rad/s or m/s" : all + "/s",
      problem.model.end_effector ? fmt::format(", end effector {:.3g} m", r.max_end_effector_error) : "",
      r.max_effort_ratio, r.steps > 0 ? 100.0 * r.saturated_steps / r.steps : 0.0, r.min_abs_det, r.max_loop_residual,
      o.out);
  if (!r.message.empty()) {
    std::cerr << "kinoatlas " << (feedback ? "track" : "replay") << ": " << r.message << '\n';
    return kExitFailed;
  }
  return kExitOk;
}

Command add_execution(CLI::App& app, bool feedback) {
  auto o = std::make_shared<TrackOptions>();
  CLI::App* sub =
      app.add_subcommand(feedback ? "track" : "replay",
                         feedback ? "Execute a plan with computed-torque control, sensing only the actuated joints."
                                  : "Apply a plan's actions open loop to a simulated robot.");
  sub->add_option("problem", o->problem, "Problem file (YAML)")->required();
  sub->add_option("trajectory", o->trajectory, "Plan (JSON)")->required();
  sub->add_option("--out", o->out, "Executed trajectory (JSON)")->required();
  sub->add_option("--engine", o->engine, "Simulated robot: kinoatlas (default) or mujoco");
  sub->add_option("--mass-error", o->mass_error,
                  "Scale every mass and inertia of the simulated robot by 1 + this (e.g. 0.1), [-0.9, 10]")
      ->check(number_in(kMinMassError, kMaxMassError));
  sub->add_option("--step", o->settings.step, "Simulation (and control) step in seconds, [1e-5, 0.01] (default 0.001)");

  sub->add_option("--initial-error", o->settings.initial_error,
                  "Offset of every actuated joint at the start, rad or m, [-1, 1] (default 0)");

  if (feedback) {
    sub->add_option("--kp", o->settings.kp, "Position gain, 1/s^2, [0, 1e6] (default 400)");

    sub->add_option("--kd", o->settings.kd, "Velocity gain, 1/s, [0, 1e4] (default 40)");

    sub->add_option("--sensor-noise", o->settings.sensor_noise,
                    "Standard deviation of the measured joint positions (rad) and rates (rad/s), [0, 1]");

    sub->add_option("--seed", o->settings.seed, "Seed of the sensor noise, 0 to 2^63 - 1 (default 1)")
        ->check(whole_number_in(0, kMaxSeed));
  }
  return {sub, [o, feedback] { return run_track(*o, feedback); }};
}

}  // namespace

Command add_track(CLI::App& app) { return add_execution(app, true); }
Command add_replay(CLI::App& app) { return add_execution(app, false); }

}  // namespace kinoatlas::cli
