// kinoatlas export: a plan's set-points for a drive (docs/EXPORT.md).
#include "cli_common.hpp"

#include <kinoatlas/io/set_points_file.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace kinoatlas::cli {

namespace {

struct ExportOptions {
  std::string problem, trajectory, out, format;
  double rate = 1000.0;
};

int run_export(const ExportOptions& o) {
  const Problem problem = load_problem(o.problem);
  std::vector<std::string> inputs = problem_inputs(problem);
  inputs.push_back(o.trajectory);
  require_writable_outputs({{"--out", o.out}}, inputs);
  SetPointsFormat format{};
  try {
    format = set_points_format(o.out, o.format);
  } catch (const InputError& e) {
    rethrow_as_option(e, {{"out", "--out"}, {"format", "--format"}});
  }
  const Trajectory plan = read_trajectory(o.trajectory);
  SetPoints points;
  try {
    points = resample(problem.model, plan, o.rate);
  } catch (const InputError& e) {
    rethrow_as_option(e, {{"rate", "--rate"}});
  }
  write_set_points(points, o.out, format);
  std::cout << fmt::format("kinoatlas export: {} set-points of {} joint(s) at {:g} Hz over {:.4g} s written to {}\n",
                           points.size(), points.joints.size(), points.rate, plan.duration(), o.out);
  return kExitOk;
}

}  // namespace

Command add_export(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* sub = app.add_subcommand(
      "export",
      "Set-points for a drive: the actuated joints' position, velocity, acceleration and feed-forward "
      "effort at a fixed rate, on the re-simulated motion.");
  sub->add_option("problem", o->problem, "Problem file (YAML)")->required();
  sub->add_option("trajectory", o->trajectory, "Plan (JSON)")->required();
  sub->add_option("--out", o->out, "Set-points: .csv, or a JointTrajectory document in .yaml/.yml or .json")
      ->required();
  sub->add_option("--rate", o->rate, "Set-points per second, Hz, [1, 1e5] (default 1000)")
      ->check(number_in(kMinSetPointRate, kMaxSetPointRate));
  sub->add_option("--format", o->format, "csv, yaml or json (default: from the extension of --out)");
  return {sub, [o] { return run_export(*o); }};
}

}  // namespace kinoatlas::cli
