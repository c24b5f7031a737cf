// kinoatlas plan: plan a problem and write the trajectory.
#include "cli_common.hpp"

#include <kinoatlas/io/trajectory_file.hpp>
#include <kinoatlas/optimization/plan_and_optimize.hpp>
#include <kinoatlas/planning/planner.hpp>

#include <fmt/format.h>

#include <unistd.h>

#include <iostream>
#include <limits>
#include <memory>

#include <optional>

namespace kinoatlas::cli {

namespace {

struct PlanOptions {
  std::string problem, out = "plan.json", planner = "atlas-rrt";
  std::optional<std::string> optimize;
  std::optional<std::uint64_t> seed;
  std::optional<double> time_limit, effort_reserve;
  std::optional<int> threads;
  bool no_avoidance = false, single_tree = false, quiet = false, no_close_gap = false;
};

std::string progress_line(const PlannerStats& s) {
  return fmt::format("{:7.1f} s  nodes {} + {}  charts {}  closest {:.4f}", s.planning_time_s, s.start_tree_nodes,
                     s.goal_tree_nodes, s.charts, s.best_gap);
}

// The second stage's line: its figures, or why the plan was written as planned.
void report_optimization(const OptimizeResult& r, const std::string& out) {
  if (r.succeeded())
    std::cerr << fmt::format(
        "kinoatlas plan: optimized ({}, {}): duration {:.4g} s -> {:.4g} s, integral of u^2 {:.4g} -> {:.4g}, "
        "{:.2f} s; {} holds the optimized motion\n",
        to_string(r.objective), to_string(r.status), r.duration_before, r.duration_after, r.effort_before,
        r.effort_after, r.solve_time_s, out);
  else
    std::cerr << fmt::format("kinoatlas plan: not optimized ({}: {}); {} holds the plan as planned\n",
                             to_string(r.status), r.message, out);
}

// The options' overrides of the problem's settings, and the fields they
// stand for (so that an out-of-range value is blamed on the option).
OptionFields apply_options(const PlanOptions& o, Problem& problem) {
  OptionFields overrides;
  if (o.seed) problem.planner.seed = *o.seed;
  if (o.time_limit) {
    problem.planner.time_limit = *o.time_limit;
    overrides.emplace_back("planner.time_limit", "--time-limit");
  }
  if (o.effort_reserve) {
    problem.planner.effort_reserve = *o.effort_reserve;
    overrides.emplace_back("planner.effort_reserve", "--effort-reserve");
  }
  if (o.threads) {
    problem.planner.threads = *o.threads;
    overrides.emplace_back("planner.threads", "--threads");
  }
  if (o.no_avoidance) problem.avoidance.enabled = false;
  if (o.single_tree) problem.planner.bidirectional = false;
  if (o.no_close_gap) problem.planner.close_gap = false;
  if (o.optimize) {
    problem.planner.optimize = objective_option(*o.optimize, "--optimize");
    overrides.emplace_back("planner.optimize", "--optimize");
  }
  return overrides;
}

// The solved plan's line (and the optimization's after it).
void report_solved(const Problem& problem, const OptimizedPlan& both, const std::string& out) {
  const PlanResult& result = both.plan;
  const Trajectory& t = result.trajectory;
  if (result.gap_closing && result.gap_closing->rejected_meetings > 0)
    std::cerr << fmt::format(
        "kinoatlas plan: the gaps of {} earlier meetings of the trees could not be closed "
        "({:.2f} s); the search went on\n",
        result.gap_closing->rejected_meetings, result.gap_closing->rejected_time_s);
  const PlannerStats& s = result.stats;
  const int searches = search_count(problem.planner);
  const std::string seed = searches > 1 ? fmt::format("seed {}; {} threads, {} searches, the winner's seed {}", s.seed,
                                                      s.threads, searches, s.search_seed)
                           : s.threads > 1 ? fmt::format("seed {}; {} threads, a tree on each", s.seed, s.threads)
                                           : fmt::format("seed {}", s.seed);
  std::cerr << fmt::format(
      "kinoatlas plan: solved in {:.2f} s ({}): {:.2f} s motion, {} samples, "
      "{} nodes, {} charts, junction gap {:.3g}; written to {}\n",
      s.planning_time_s, seed, t.samples.back().t, t.samples.size(), s.nodes, s.charts,
      t.junction ? t.junction->gap : 0.0, out);
  if (both.optimization) report_optimization(*both.optimization, out);
}

int run_plan(const PlanOptions& o) {
  Problem problem = load_problem(o.problem);
  require_writable_outputs({{"--out", o.out}}, problem_inputs(problem));
  const OptionFields overrides = apply_options(o, problem);
  validate_overrides(problem, overrides);
  const PlannerKind kind = planner_option(o.planner, "--planner");
  try {
    require_planner_settings(problem, kind);
  } catch (const InputError& e) {
    rethrow_as_option(e, overrides, problem.source);
  }

  const bool terminal = !o.quiet && isatty(STDERR_FILENO);
  PlanControl control;
  if (terminal)
    control.progress = [](const PlannerStats& s) {
      std::cerr << '\r' << progress_line(s) << std::flush;
      return true;
    };
  OptimizedPlan both;
  try {
    both = problem.planner.optimize ? plan_and_optimize(problem, kind, *problem.planner.optimize, control)
                                    : OptimizedPlan{plan_with(problem, kind, control), std::nullopt};
  } catch (const InputError& e) {
    rethrow_as_option(e, overrides, problem.source);
  }
  if (terminal) std::cerr << '\r' << std::string(70, ' ') << '\r';
  if (both.optimized())
    write_optimization(*both.optimization, o.out);
  else
    write_plan(both.plan, o.out);
  if (!both.plan.solved()) {
    std::cerr << fmt::format("kinoatlas plan: {} [{}]; statistics in {}\n", both.plan.message,
                             progress_line(both.plan.stats), o.out);
    return kExitFailed;
  }
  report_solved(problem, both, o.out);
  return kExitOk;
}

}  // namespace

Command add_plan(CLI::App& app) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* sub = app.add_subcommand(
      "plan", "Plan a dynamic motion from the problem's start to its goal (bidirectional atlas-RRT).");
  sub->add_option("problem", o->problem, "Problem file (YAML)")->required();
  sub->add_option("--seed", o->seed, "Random seed, 0 to 2^63 - 1 (default: the problem's planner.seed)")
      ->check(whole_number_in(0, kMaxSeed));
  sub->add_option("--time-limit", o->time_limit,
                  "Wall-time limit in seconds, (0, 1e6], for the search and the gap closing together "
                  "(default: the problem's)")
      ->check(positive_up_to(1e6));
  sub->add_option("--out", o->out, "Trajectory output (JSON, default plan.json)");
  sub->add_option("--effort-reserve", o->effort_reserve,
                  "Share of every effort limit to leave unused, for feedback when the plan is executed "
                  "(default: the problem's planner.effort_reserve), [0, 0.99]")
      ->check(number_in(0.0, 0.99));
  sub->add_option("--threads", o->threads,
                  fmt::format("Threads for the plan, 1 to {} (default: the problem's planner.threads): 2 grow "
                              "the two trees at once, more race several searches; the plan depends on the seed "
                              "and this count only",
                              kMaxPlannerThreads))
      ->check(whole_number_in(1, kMaxPlannerThreads));
  sub->add_flag("--no-singularity-avoidance", o->no_avoidance,
                "Plan on (q, v) only, allowing forward singularities to be crossed");
  sub->add_option("--planner", o->planner,
                  "atlas-rrt (default), or OMPL's control planners: ompl-kpiece, ompl-sst, ompl-rrt on "
                  "the same manifold, integrator and goal; ompl-kpiece-ambient, ompl-sst-ambient, "
                  "ompl-rrt-ambient with fixed-step projected RK4 in (q, v) instead");
  sub->add_flag("--single-tree", o->single_tree, "Grow only the start tree, towards the goal");
  sub->add_flag("--no-close-gap", o->no_close_gap,
                "Keep the raw plan: do not refine the actions before the junction to close its gap");
  sub->add_option("--optimize", o->optimize,
                  "Then optimize the plan, time or effort (kinoatlas optimize's defaults), within the same "
                  "--time-limit (default: the problem's planner.optimize; none)");
  sub->add_flag("--quiet", o->quiet, "No progress line, even on a terminal");
  return {sub, [o] { return run_plan(*o); }};
}

}  // namespace kinoatlas::cli
