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
  std::string problem, seeds = "1-20", out;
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
  const auto runs = run_benchmark(problem, seeds, o.jobs, [](const BenchmarkRun& r) {
    std::cerr << fmt::format("seed {:>3}: {} in {:.2f} s, {} nodes, {} charts{}\n", r.seed,
                             r.solved ? "solved" : "not solved", r.stats.planning_time_s,
                             r.stats.nodes, r.stats.charts,
                             r.solved ? fmt::format(", {:.2f} s motion, check {}", r.duration,
                                                    r.check_passed ? "passed" : "FAILED")
                                      : "");
  });
  const std::string title = fmt::format(
      "{} (atlas-rrt, singularity avoidance {}, {} job(s), time limit {} s)", o.problem,
      problem.avoidance.enabled ? "on" : "off", o.jobs, problem.planner.time_limit);
  std::cout << benchmark_table(runs, title);
  if (!o.out.empty()) {
    std::ofstream file(o.out);
    if (!file) throw InputError(o.out, 0, "", "cannot open file for writing");
    file << nlohmann::json{{"problem", o.problem}, {"runs", benchmark_json(runs)}}.dump(1) << '\n';
  }
  return kExitOk;
}

}  // namespace

Command add_bench(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* sub = app.add_subcommand("bench", "Run the planner over many seeds and print one table.");
  sub->add_option("problem", o->problem, "Problem file (YAML)")->required();
  sub->add_option("--seeds", o->seeds, "Seeds: a range 1-20, a list 1,4,7, or both (default 1-20)");
  sub->add_option("--jobs", o->jobs, "Runs in parallel (default: the number of cores)");
  sub->add_option("--time-limit", o->time_limit, "Wall-time limit per run in seconds");
  sub->add_option("--out", o->out, "Also write the runs as JSON");
  sub->add_flag("--no-singularity-avoidance", o->no_avoidance, "Plan without singularity avoidance");
  return {sub, [o] { return run_bench(*o); }};
}

}  // namespace kinoatlas::cli
