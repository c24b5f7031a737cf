#pragma once
/// @file
/// Running the planner over many seeds and summarising it (kinoatlas bench).

#include <kinoatlas/optimization/optimize.hpp>
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/plan_result.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace kinoatlas {

struct BenchmarkRun {
  std::uint64_t seed = 0;
  PlanStatus status = PlanStatus::limit_reached;
  bool solved = false;
  bool check_passed = false;
  bool crosses_singularity = false;  ///< det(Phi_r) changes sign along the plan
  PlannerStats stats;
  double duration = 0.0;             ///< s of motion
  double junction_gap = 0.0;         ///< after gap closing, when it ran
  double gap_before = 0.0;           ///< the raw gap
  bool gap_closed = false;           ///< no open junction: closed, or ended in the goal region without one
  double gap_closing_time_s = 0.0;   ///< part of stats.planning_time_s
  std::optional<double> goal_error;  ///< metric, the plan's end to the goal (solved)
  PlanResult plan;                   ///< as the planner returned it (empty when read from a file)
  /// With planner.optimize (plan_and_optimize): the optimized motion's
  /// duration, when the optimizer gave one; its solve time (after the
  /// planning time, within the one time limit), and whether the
  /// independent check passes it.
  std::optional<double> optimized_duration;
  double optimization_time_s = 0.0;
  bool optimized_check_passed = false;
  std::string optimization_message;  ///< why it was not optimized ("" when it was)
  /// Whether the run had a second stage (planner.optimize and a plan).
  bool optimization_attempted() const {
    return optimized_duration || optimization_time_s > 0.0 || !optimization_message.empty();
  }
  std::optional<OptimizeResult> optimization;  ///< as the optimizer returned it (none when read from a file)
};

/// Runs per planner name, in the order they were asked for.
using PlannerRuns = std::vector<std::pair<std::string, std::vector<BenchmarkRun>>>;

inline constexpr int kMaxBenchmarkJobs = 64;

/// Plans `problem` once per seed on `jobs` threads (clamped to [1, 64] and to
/// the number of seeds; fewer when the system refuses a thread), each run
/// single-threaded with its own atlas, checks every plan, and calls `on_run`
/// as runs finish.
/// Throws InputError when the problem is not valid (validate_problem); an
/// exception of a run or of on_run stops the others from starting new runs
/// and is rethrown here once all threads have finished.
std::vector<BenchmarkRun> run_benchmark(const Problem& problem, const std::vector<std::uint64_t>& seeds, int jobs,
                                        const std::function<void(const BenchmarkRun&)>& on_run = {},
                                        PlannerKind planner = PlannerKind::atlas_rrt);

/// One line per planner: success, planning time and trajectory duration
/// (medians over solved runs, min and max), from runs of the same seeds.
std::string planner_comparison_table(const PlannerRuns& planners);

/// A Markdown table: one line per seed, then the summary (success rate,
/// median / min / max planning time, nodes, charts, duration).
std::string benchmark_table(const std::vector<BenchmarkRun>& runs, const std::string& title);
/// How the cost grows with the trees: per node count reached (1000, 2000,
/// 5000, ...), medians over the runs that reached it of the time per
/// iteration since the previous count, the part of it in nearest-neighbour
/// queries, and the heap per 100k nodes (meaningful with one job).
std::string growth_table(const std::vector<BenchmarkRun>& runs);

}  // namespace kinoatlas
