// kinoatlas bench: the planner over many seeds, one table.
#include "cli_common.hpp"

#include <kinoatlas/benchmark.hpp>

#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

namespace kinoatlas::cli {

namespace {

struct BenchOptions {
  std::string problem, seeds = "1-20", out, planners = "atlas-rrt";
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  double time_limit = -1.0;
  bool no_avoidance = false;
};

int run_bench(const BenchOptions& o) {
  Problem problem = load_problem(o.problem);
  const std::vector<std::uint64_t> seeds = parse_seeds(o.seeds, "--seeds");
  if (o.jobs < 1) throw InputError("command line", 0, "--jobs", "must be at least 1");
  if (o.time_limit >= 0) {
    if (!(o.time_limit > 0)) throw InputError("command line", 0, "--time-limit", "must be positive");
    problem.planner.time_limit = o.time_limit;
  }
  if (o.no_avoidance) problem.avoidance.enabled = false;
  std::vector<std::pair<std::string, std::vector<BenchmarkRun>>> results;
  nlohmann::json json = nlohmann::json::object();
  std::string names = o.planners;
  for (std::size_t at = 0; at <= names.size();) {
    const std::size_t comma = std::min(names.find(',', at), names.size());
    const std::string name = names.substr(at, comma - at);
    at = comma + 1;
    PlannerKind kind;
    if (!parse_planner_kind(name, kind))
      throw InputError("command line", 0, "--planners",
                       "unknown planner '" + name + "' (atlas-rrt, ompl-kpiece, ompl-sst, ompl-rrt)");
    // OMPL's random seed is process-wide: its planners run one at a time.
    const int jobs = kind == PlannerKind::atlas_rrt ? o.jobs : 1;
    const auto runs = run_benchmark(problem, seeds, jobs, [&](const BenchmarkRun& r) {
      std::cerr << fmt::format("{} seed {:>3}: {} in {:.2f} s, {} nodes, {} charts{}\n", name, r.seed,
                               r.solved ? "solved" : "not solved", r.stats.planning_time_s,
                               r.stats.nodes, r.stats.charts,
                               r.solved ? fmt::format(", {:.2f} s motion, check {}", r.duration,
                                                      r.check_passed ? "passed" : "FAILED")
                                        : "");
    }, kind);
    const std::string title = fmt::format(
        "{} ({}, singularity avoidance {}, {} job(s), time limit {} s)", o.problem, name,
        problem.avoidance.enabled ? "on" : "off", jobs, problem.planner.time_limit);
    std::cout << benchmark_table(runs, title) << '\n';
    json[name] = benchmark_json(runs);
    results.emplace_back(name, runs);
  }
  if (results.size() > 1) std::cout << "### Planners side by side\n\n" << planner_comparison_table(results);
  if (!o.out.empty()) {
    std::ofstream file(o.out);
    if (!file) throw InputError(o.out, 0, "", "cannot open file for writing");
    file << nlohmann::json{{"problem", o.problem}, {"planners", json}}.dump(1) << '\n';
  }
  return kExitOk;
}

}  // namespace

Command add_bench(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* sub = app.add_subcommand("bench", "Run the planner over many seeds and print one table.");
  sub->add_option("problem", o->problem, "Problem file (YAML)")->required();
  sub->add_option("--seeds", o->seeds, "Seeds: a range 1-20, a list 1,4,7, or both (default 1-20)");
  sub->add_option("--planners", o->planners,
                  "Comma-separated planners to compare on the same seeds (default atlas-rrt): "
                  "atlas-rrt, ompl-kpiece, ompl-sst, ompl-rrt");
  sub->add_option("--jobs", o->jobs, "Runs in parallel (default: the number of cores)");
  sub->add_option("--time-limit", o->time_limit, "Wall-time limit per run in seconds");
  sub->add_option("--out", o->out, "Also write the runs as JSON");
  sub->add_flag("--no-singularity-avoidance", o->no_avoidance, "Plan without singularity avoidance");
  return {sub, [o] { return run_bench(*o); }};
}

}  // namespace kinoatlas::cli
