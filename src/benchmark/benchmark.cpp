#include <kinoatlas/benchmark/benchmark.hpp>
#include <kinoatlas/optimization/plan_and_optimize.hpp>
#include <kinoatlas/planning/planner.hpp>

#include "benchmark/summary_statistics.hpp"
#include "planning/search/search_monitor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <map>
#include <atomic>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>

namespace kinoatlas {

using detail::summarise;
using detail::Summary;
using detail::table_cell;

namespace {

// One seed planned and its plan checked.
BenchmarkRun measure_run(const Problem& problem, std::uint64_t seed, PlannerKind planner) {
  Problem p = problem;
  p.planner.seed = seed;
  BenchmarkRun run;
  if (p.planner.optimize) {
    OptimizedPlan both = plan_and_optimize(p, planner, *p.planner.optimize);
    run.plan = std::move(both.plan);
    if (both.optimization) run.optimization_time_s = both.optimization->solve_time_s;
    if (both.optimization && !both.optimized())
      run.optimization_message =
          fmt::format("{}: {}", to_string(both.optimization->status), both.optimization->message);
    run.optimization = std::move(both.optimization);
  } else {
    run.plan = plan_with(p, planner);
  }
  run.seed = seed;
  run.status = run.plan.status;
  run.solved = run.plan.solved();
  run.goal_error = run.plan.goal_error;
  run.stats = run.plan.stats;
  if (!run.solved) return run;
  const Trajectory& t = run.plan.trajectory;
  run.duration = t.duration();
  if (t.junction) run.junction_gap = run.gap_before = t.junction->gap;
  if (const auto& g = run.plan.gap_closing) {
    run.gap_closed = g->closed || g->goal_region;  // no open junction
    run.gap_before = g->gap_before;
    run.gap_closing_time_s = g->time_s + g->rejected_time_s;  // every attempt's
  }
  const CheckReport check = check_trajectory(p, t);
  run.check_passed = check.passed();
  run.crosses_singularity = check.det_sign_changes;
  if (run.optimization && run.optimization->succeeded()) {
    run.optimized_duration = run.optimization->trajectory.duration();
    run.optimized_check_passed = check_trajectory(p, run.optimization->trajectory).passed();
  }
  return run;
}

// The second stage of runs with planner.optimize: per seed the planned and
// the optimized durations; nothing for runs without it.
std::string optimization_table(const std::vector<BenchmarkRun>& runs) {
  const bool any =
      std::any_of(runs.begin(), runs.end(), [](const BenchmarkRun& r) { return r.optimization_attempted(); });
  if (!any) return "";
  std::string out =
      "\n| seed | planned (s) | optimized (s) | ratio | optimizing (s) | check | not optimized because |\n"
      "|---:|---:|---:|---:|---:|:---:|---|\n";
  std::vector<double> ratios, optimized, times;
  int checked = 0;
  for (const BenchmarkRun& r : runs) {
    if (!r.solved) continue;
    times.push_back(r.optimization_time_s);
    if (!r.optimized_duration) {
      out += fmt::format("| {} | {:.3f} | - | - | {:.2f} | - | {} |\n", r.seed, r.duration, r.optimization_time_s,
                         table_cell(r.optimization_message));
      continue;
    }
    const double ratio = *r.optimized_duration / r.duration;
    ratios.push_back(ratio);
    optimized.push_back(*r.optimized_duration);
    checked += r.optimized_check_passed;
    out += fmt::format("| {} | {:.3f} | {:.3f} | {:.2f} | {:.2f} | {} | |\n", r.seed, r.duration, *r.optimized_duration,
                       ratio, r.optimization_time_s, r.optimized_check_passed ? "pass" : "FAIL");
  }
  const Summary d = summarise(optimized), q = summarise(ratios);
  out += fmt::format("\noptimized {}/{} solved (check passed {})", optimized.size(), times.size(), checked);
  if (!optimized.empty())
    out += fmt::format(": duration median {:.3f} s (min {:.3f}, max {:.3f}), median {:.2f}x the plan's", d.median,
                       d.min, d.max, q.median);
  return out + fmt::format("; optimization time median {:.2f} s\n", summarise(times).median);
}

}  // namespace

std::vector<BenchmarkRun> run_benchmark(const Problem& problem, const std::vector<std::uint64_t>& seeds, int jobs,
                                        const std::function<void(const BenchmarkRun&)>& on_run, PlannerKind planner) {
  validate_problem(problem);  // here, not first in every worker thread
  std::vector<BenchmarkRun> runs(seeds.size());
  std::atomic<std::size_t> next{0};
  std::mutex report;
  // The first exception of any run (or of on_run), rethrown once every
  // thread has finished: an exception must not leave a thread.
  std::exception_ptr failure;
  std::atomic<bool> failed{false};
  auto worker = [&] {
    try {
      for (std::size_t i = next++; i < seeds.size() && !failed; i = next++) {
        runs[i] = measure_run(problem, seeds[i], planner);
        const std::lock_guard lock(report);
        if (on_run) on_run(runs[i]);
      }
    } catch (...) {
      const std::lock_guard lock(report);
      if (!failure) failure = std::current_exception();
      failed = true;
    }
  };
  // Runs do not depend on the thread that makes them: when the system
  // refuses a thread (a memory or process limit), fewer do the work, and
  // with none this one does.
  const std::size_t wanted = std::min<std::size_t>(std::clamp(jobs, 1, kMaxBenchmarkJobs), seeds.size());
  std::vector<std::thread> threads;
  try {
    while (threads.size() < wanted) threads.emplace_back(worker);
  } catch (const std::system_error&) {
  }
  if (threads.empty()) worker();
  for (std::thread& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  return runs;
}

std::string benchmark_table(const std::vector<BenchmarkRun>& runs, const std::string& title) {
  std::string out = fmt::format("### {}\n\n", title);
  out +=
      "| seed | solved | check | time (s) | cpu (s) | nodes | charts | duration (s) | raw gap | gap | closing (s) | "
      "crosses singularity |\n";
  out += "|---:|:---:|:---:|---:|---:|---:|---:|---:|---:|---:|---:|:---:|\n";
  std::vector<double> times, nodes, charts, durations, all_times, closing;
  int solved = 0, checked = 0, crossing = 0, closed = 0;
  for (const BenchmarkRun& r : runs) {
    out += fmt::format(
        "| {} | {} | {} | {:.2f} | {:.2f} | {} | {} | {} | {} | {} | {} | {} |\n", r.seed, r.solved ? "yes" : "no",
        r.solved ? (r.check_passed ? "pass" : "FAIL") : "-", r.stats.planning_time_s, r.stats.cpu_time_s, r.stats.nodes,
        r.stats.charts, r.solved ? fmt::format("{:.2f}", r.duration) : "-",
        r.solved ? fmt::format("{:.4f}", r.gap_before) : "-", r.solved ? fmt::format("{:.1e}", r.junction_gap) : "-",
        r.solved ? fmt::format("{:.2f}", r.gap_closing_time_s) : "-",
        r.solved ? (r.crosses_singularity ? "yes" : "no") : "-");
    all_times.push_back(r.stats.planning_time_s);
    if (!r.solved) continue;
    ++solved;
    checked += r.check_passed;
    crossing += r.crosses_singularity;
    closed += r.gap_closed;
    closing.push_back(r.gap_closing_time_s);
    times.push_back(r.stats.planning_time_s);
    nodes.push_back(r.stats.nodes);
    charts.push_back(r.stats.charts);
    durations.push_back(r.duration);
  }
  const Summary t = summarise(times), n = summarise(nodes), c = summarise(charts), d = summarise(durations);
  out += optimization_table(runs);
  out += fmt::format(
      "\nsolved {}/{} (check passed {}, crossing the singularity {}); over solved runs: planning time "
      "median {:.2f} s (min {:.2f}, max {:.2f}), nodes median {:.0f}, charts median {:.0f}, "
      "duration median {:.2f} s (min {:.2f}, max {:.2f}); median planning time over all runs "
      "{:.2f} s; junction gap closed in {}/{} (closing time median {:.2f} s, max {:.2f} s)\n",
      solved, runs.size(), checked, crossing, t.median, t.min, t.max, n.median, c.median, d.median, d.min, d.max,
      summarise(all_times).median, closed, solved, summarise(closing).median, summarise(closing).max);
  return out;
}

std::string planner_comparison_table(const PlannerRuns& planners) {
  std::string out =
      "| planner | solved | check passed | planning time median (s) | min | max | duration median (s) | min | max |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& [name, runs] : planners) {
    std::vector<double> times, durations;
    int checked = 0;
    for (const BenchmarkRun& r : runs) {
      if (!r.solved) continue;
      times.push_back(r.stats.planning_time_s);
      durations.push_back(r.duration);
      checked += r.check_passed;
    }
    const Summary t = summarise(times), d = summarise(durations);
    out += fmt::format("| {} | {}/{} | {} | {:.3f} | {:.3f} | {:.3f} | {:.2f} | {:.2f} | {:.2f} |\n", name,
                       times.size(), runs.size(), checked, t.median, t.min, t.max, d.median, d.min, d.max);
  }
  return out;
}

std::string growth_table(const std::vector<BenchmarkRun>& runs) {
  std::map<int, std::vector<std::array<double, 4>>> at;  // growth mark -> per run
  for (const BenchmarkRun& r : runs) {
    GrowthPoint previous;
    for (const GrowthPoint& g : r.stats.growth) {
      const double iterations = std::max(1.0, static_cast<double>(g.iterations - previous.iterations));
      at[detail::growth_mark_of(g.nodes)].push_back({g.time_s, 1e6 * (g.time_s - previous.time_s) / iterations,
                                                     1e6 * (g.nearest_time_s - previous.nearest_time_s) / iterations,
                                                     g.heap_bytes / g.nodes * 1e5 / 1048576.0});
      previous = g;
    }
  }
  std::string out =
      "| nodes | runs | time (s) | us per iteration | of which nearest neighbour (us) | heap per 100k nodes (MB) |\n"
      "|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& [nodes, values] : at) {
    std::array<std::vector<double>, 4> columns;
    for (const auto& v : values)
      for (int c = 0; c < 4; ++c) columns[c].push_back(v[c]);
    out += fmt::format("| {} | {} | {:.2f} | {:.0f} | {:.1f} | {:.0f} |\n", nodes, values.size(),
                       summarise(columns[0]).median, summarise(columns[1]).median, summarise(columns[2]).median,
                       summarise(columns[3]).median);
  }
  return out;
}

}  // namespace kinoatlas
