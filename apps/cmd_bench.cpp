// kinoatlas bench: the planner over many seeds, one table.
#include "cli_common.hpp"

#include <kinoatlas/io/benchmark_file.hpp>

#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

namespace kinoatlas::cli {

namespace {

struct BenchOptions {
  std::string problem, seeds = "1-20", out, planners = "atlas-rrt", save;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::optional<double> time_limit, effort_limit, goal_tolerance, margin;
  std::optional<int> max_nodes;
  bool no_avoidance = false, growth = false;
};

// --planners a,b,c as names, in order.
std::vector<std::string> planner_list(const std::string& names) {
  std::vector<std::string> list;
  for (std::size_t at = 0; at <= names.size();) {
    const std::size_t comma = std::min(names.find(',', at), names.size());
    list.push_back(names.substr(at, comma - at));
    at = comma + 1;
  }
  return list;
}

std::string saved_plan_path(const std::string& dir, const std::string& planner, std::uint64_t seed) {
  return fmt::format("{}/{}_seed{}.json", dir, planner, seed);
}

int run_bench(const BenchOptions& o) {
  Problem problem = load_problem(o.problem);
  const std::vector<std::uint64_t> seeds = parse_seeds(o.seeds, "--seeds");
  const std::vector<std::string> planners = planner_list(o.planners);
  if (!o.out.empty()) require_writable_outputs({{"--out", o.out}}, problem_inputs(problem));
  if (!o.save.empty())  // distinct by their names; each checked against the inputs alone
    for (const std::string& name : planners)
      for (std::uint64_t seed : seeds)
        require_writable_outputs({{"--save", saved_plan_path(o.save, name, seed)}}, problem_inputs(problem));
  OptionFields overrides;
  if (o.time_limit) {
    problem.planner.time_limit = *o.time_limit;
    overrides.emplace_back("planner.time_limit", "--time-limit");
  }
  if (o.effort_limit)
    for (int a : problem.model.actuated) problem.model.joints[a].effort_limit = *o.effort_limit;
  if (o.goal_tolerance) {
    problem.goal_tolerance = *o.goal_tolerance;
    overrides.emplace_back("goal_tolerance", "--goal-tolerance");
  }
  if (o.margin) {
    problem.avoidance.margin = *o.margin;
    // The margin also decides whether the states are outside it.
    overrides.insert(overrides.end(), {{"singularity_avoidance.margin", "--margin"}, {"start.q", "--margin"},
                                       {"goal.q", "--margin"}});
  }
  if (o.max_nodes) {
    problem.planner.max_nodes = *o.max_nodes;
    overrides.emplace_back("planner.max_nodes", "--max-nodes");
  }
  if (o.no_avoidance) problem.avoidance.enabled = false;
  validate_overrides(problem, overrides);
  std::vector<std::pair<std::string, std::vector<BenchmarkRun>>> results;
  for (const std::string& name : planners) {
    const PlannerKind kind = planner_option(name, "--planners");
    // OMPL's random seed is process-wide: its planners run one at a time.
    const int jobs = kind == PlannerKind::atlas_rrt ? o.jobs : 1;
    const auto runs = run_benchmark(problem, seeds, jobs, [&](const BenchmarkRun& r) {
      if (!o.save.empty() && r.solved)
        write_plan(r.plan, saved_plan_path(o.save, name, r.seed));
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
    if (o.growth && kind == PlannerKind::atlas_rrt)
      std::cout << "#### How the cost grows (" << name << ")\n\n" << growth_table(runs) << '\n';
    results.emplace_back(name, runs);
  }
  if (results.size() > 1) std::cout << "### Planners side by side\n\n" << planner_comparison_table(results);
  if (!o.out.empty()) write_benchmark(o.problem, results, o.out);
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
  sub->add_option("--jobs", o->jobs, "Runs in parallel, 1 to 64 (default: the number of cores)")
      ->check(whole_number_in(1, kMaxBenchmarkJobs));
  sub->add_option("--time-limit", o->time_limit, "Wall-time limit per run in seconds, (0, 1e6]")
      ->check(positive_up_to(1e6));
  sub->add_option("--out", o->out, "Also write the runs as JSON");
  sub->add_option("--save", o->save, "Also write every plan to DIR/PLANNER_seedN.json (DIR must exist)")
      ->check(CLI::ExistingDirectory);
  sub->add_flag("--no-singularity-avoidance", o->no_avoidance, "Plan without singularity avoidance");
  sub->add_option("--effort-limit", o->effort_limit,
                  "Override every actuator's effort limit (a harder task), (0, 1e6]")
      ->check(positive_up_to(1e6));
  sub->add_option("--goal-tolerance", o->goal_tolerance, "Override the goal tolerance (metric units), (0, 1000]")
      ->check(positive_up_to(1e3));
  sub->add_option("--margin", o->margin, "Override the singularity margin, [1e-6, 1000]")
      ->check(number_in(1e-6, 1e3));
  sub->add_option("--max-nodes", o->max_nodes, "Cap on the nodes of both trees together, 2 to 1e8")
      ->check(whole_number_in(2, 100000000));
  sub->add_flag("--growth", o->growth,
                "Also print how the time per iteration and the heap grow with the trees");
  return {sub, [o] { return run_bench(*o); }};
}

}  // namespace kinoatlas::cli
