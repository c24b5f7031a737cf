// kinoatlas check: verify a trajectory independently.
#include "cli_common.hpp"

#include <kinoatlas/planning/check.hpp>

#include <iostream>
#include <memory>
#include <optional>

namespace kinoatlas::cli {

namespace {

struct CheckOptions {
  std::string problem, trajectory;
  std::optional<double> junction_tolerance;
  bool no_avoidance = false;
};

int run_check(const CheckOptions& o) {
  Problem problem = load_problem(o.problem);
  if (o.no_avoidance) problem.avoidance.enabled = false;
  const Trajectory trajectory = read_trajectory(o.trajectory);
  CheckTolerances tolerances;
  if (o.junction_tolerance) tolerances.junction = *o.junction_tolerance;
  const CheckReport report = check_trajectory(problem, trajectory, tolerances);
  std::cout << "kinoatlas check " << o.trajectory << " against " << o.problem << ":\n"
            << format_report(report, problem);
  return report.passed() ? kExitOk : kExitFailed;
}

}  // namespace

Command add_check(CLI::App& app) {
  auto o = std::make_shared<CheckOptions>();
  CLI::App* sub = app.add_subcommand(
      "check", "Re-simulate a trajectory independently and verify every figure against its tolerance.");
  sub->add_option("problem", o->problem, "Problem file (YAML)")->required();
  sub->add_option("trajectory", o->trajectory, "Trajectory file (JSON)")->required();
  sub->add_option("--junction-tolerance", o->junction_tolerance,
                  "Largest accepted gap where the trees met, [0, 1000] (default: the goal tolerance)")
      ->check(number_in(0.0, 1e3));
  sub->add_flag("--no-singularity-avoidance", o->no_avoidance,
                "Do not require the singularity margin (for plans made without avoidance)");
  return {sub, [o] { return run_check(*o); }};
}

}  // namespace kinoatlas::cli
