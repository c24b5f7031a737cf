// kinoatlas optimize: a plan made optimal in time or effort (docs/OPTIMIZE.md).
#include "cli_common.hpp"

#include <kinoatlas/optimization/optimize.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

namespace kinoatlas::cli {

namespace {

struct OptimizeOptions {
  std::string problem, trajectory, out = "optimized.json", objective = "time";
  std::optional<double> duration;
  OptimizeSettings settings;
};

// The figures of a result, one line.
std::string summary(const OptimizeResult& r) {
  return fmt::format(
      "duration {:.4g} s -> {:.4g} s, integral of u^2 {:.4g} -> {:.4g}; {} intervals, {} round(s), {} "
      "iterations, {:.2f} s, constraint violation {:.2g}",
      r.duration_before, r.duration_after, r.effort_before, r.effort_after, r.intervals, r.rounds, r.iterations,
      r.solve_time_s, r.constraint_violation);
}

int run_optimize(OptimizeOptions& o) {
  const Problem problem = load_problem(o.problem);
  std::vector<std::string> inputs = problem_inputs(problem);
  inputs.push_back(o.trajectory);
  require_writable_outputs({{"--out", o.out}}, inputs);
  o.settings.objective = objective_option(o.objective, "--objective");
  o.settings.duration = o.duration;
  const Trajectory seed = read_trajectory(o.trajectory);
  OptimizeResult result;
  try {
    result = optimize(problem, seed, o.settings);
  } catch (const InputError& e) {
    rethrow_as_option(e, {{"duration", "--duration"},
                          {"interval", "--interval"},
                          {"time_limit", "--time-limit"},
                          {"max_iterations", "--max-iterations"},
                          {"solver_output", "--solver-output"}});
  }
  if (!result.succeeded()) {
    std::cerr << fmt::format("kinoatlas optimize: {}: {}; nothing written\n", to_string(result.status), result.message);
    return kExitFailed;
  }
  write_optimization(result, o.out);
  std::cerr << fmt::format("kinoatlas optimize: {} ({}): {}; written to {}\n", to_string(result.status),
                           to_string(result.objective), summary(result), o.out);
  return kExitOk;
}

}  // namespace

Command add_optimize(CLI::App& app) {
  auto o = std::make_shared<OptimizeOptions>();
  CLI::App* sub = app.add_subcommand(
      "optimize",
      "Optimize a plan: the least duration or the least integral of u^2, from the problem's start to its goal "
      "state exactly, within every limit and outside the singularity margin (direct collocation, Ipopt).");
  sub->add_option("problem", o->problem, "Problem file (YAML)")->required();
  sub->add_option("trajectory", o->trajectory, "The seed: a plan of the problem (JSON)")->required();
  sub->add_option("--objective", o->objective, "time or effort (default time)");
  sub->add_option("--duration", o->duration,
                  "Duration of an effort optimization in seconds, (0, 1e4] (default: the seed's)")
      ->check(positive_up_to(1e4));
  sub->add_option("--out", o->out, "Optimized trajectory (JSON, default optimized.json)");
  sub->add_option("--interval", o->settings.interval,
                  "Grid spacing at the seed's duration in seconds, [1e-3, 1] (default 0.01); refined where needed")
      ->check(number_in(1e-3, 1.0));
  sub->add_option("--time-limit", o->settings.time_limit, "Wall-time limit in seconds, (0, 1e6] (default 60)")
      ->check(positive_up_to(1e6));
  sub->add_option("--max-iterations", o->settings.max_iterations,
                  "Ipopt's iterations per round, [1, 100000] (default 3000)")
      ->check(whole_number_in(1, 100000));
  sub->add_option("--solver-output", o->settings.solver_output, "Ipopt's print level, [0, 12] (default 0: silent)")
      ->check(whole_number_in(0, 12));
  sub->add_flag("--derivative-test", o->settings.derivative_test,
                "Run Ipopt's first-order derivative checker at the start of each round (printed)");
  return {sub, [o] { return run_optimize(*o); }};
}

}  // namespace kinoatlas::cli
