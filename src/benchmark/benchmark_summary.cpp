#include <kinoatlas/benchmark/benchmark_summary.hpp>
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/planning/problem.hpp>

#include "benchmark/summary_statistics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

namespace kinoatlas {

namespace {

// "8" when every actuator has the same limit, else "8, 6".
std::string effort_text(const std::vector<double>& limits) {
  if (limits.empty()) return "-";
  if (std::all_of(limits.begin(), limits.end(), [&](double e) { return e == limits.front(); }))
    return fmt::format("{:g}", limits.front());
  std::string out;
  for (double e : limits) out += fmt::format("{}{:g}", out.empty() ? "" : ", ", e);
  return out;
}

// "1-20" for consecutive seeds, else their count.
std::string seeds_text(const std::vector<std::uint64_t>& seeds) {
  if (seeds.empty()) return "-";
  for (std::size_t i = 1; i < seeds.size(); ++i)
    if (seeds[i] != seeds[0] + i) return fmt::format("{} seeds", seeds.size());
  return seeds.size() == 1 ? fmt::format("{}", seeds[0]) : fmt::format("{}-{}", seeds.front(), seeds.back());
}

// ", 2 threads" when the runs planned with more than one (planner.threads);
// ", optimized for time" when every plan was optimized too.
std::string threads_text(const BenchmarkExperiment& e) {
  int threads = 1;
  for (const auto& [name, runs] : e.planners)
    for (const BenchmarkRun& r : runs) threads = std::max(threads, r.stats.threads);
  return (threads > 1 ? fmt::format(", {} threads", threads) : "") +
         (e.optimize ? fmt::format(", optimized for {}", to_string(*e.optimize)) : "");
}

struct PlannerFigures {
  std::string cells;       // the planner's columns of a row
  double median_time = 0;  // over all runs
};

PlannerFigures planner_figures(const std::vector<BenchmarkRun>& runs) {
  const double closed_gap = GapClosingSettings().accept;  // a junction this close is closed
  std::vector<double> times, motions, optimized, ratios, optimizing;
  int solved = 0, checked = 0, closed = 0;
  for (const BenchmarkRun& r : runs) {
    times.push_back(r.stats.planning_time_s);
    if (!r.solved) continue;
    ++solved;
    checked += r.check_passed;
    closed += r.junction_gap <= closed_gap;
    motions.push_back(r.duration);
    if (r.optimized_duration) {
      optimized.push_back(*r.optimized_duration);
      ratios.push_back(*r.optimized_duration / r.duration);
    }
    if (r.optimization_attempted()) optimizing.push_back(r.optimization_time_s);
  }
  const double time = detail::summarise(times).median;
  std::string motion = motions.empty() ? "-" : fmt::format("{:.3g}", detail::summarise(motions).median);
  // Runs with planner.optimize: the optimized motions' median beside the plans'.
  if (!optimizing.empty())
    motion += optimized.empty() ? fmt::format(" (optimized 0 of {})", optimizing.size())
                                : fmt::format(" (optimized {} of {}: {:.3g}, {:.2f}x, in {:.3g} s)", optimized.size(),
                                              optimizing.size(), detail::summarise(optimized).median,
                                              detail::summarise(ratios).median, detail::summarise(optimizing).median);
  return {fmt::format(" {}/{} | {} | {} | {:.3g} | {} |", solved, runs.size(), checked, closed, time, motion), time};
}

std::string header(const std::vector<std::string>& planners) {
  std::string names = "| problem | effort limit | seeds | time limit (s) |";
  std::string rule = "|---|---:|---:|---:|";
  for (const std::string& p : planners) {
    names += fmt::format(" {0} solved | check | closed | median time (s) | median motion (s) |", detail::table_cell(p));
    rule += "---:|---:|---:|---:|---:|";
  }
  if (planners.size() == 2) {
    names += " time ratio |";
    rule += "---:|";
  }
  return names + '\n' + rule + '\n';
}

std::string sources_text(const std::vector<BenchmarkRecord>& records) {
  std::string out = "\n```sh\n";
  for (const BenchmarkRecord& r : records) out += (r.command.empty() ? "# (no command recorded)" : r.command) + '\n';
  out += "```\n\n";
  std::vector<std::string> builds;
  for (const BenchmarkRecord& r : records) {
    const std::string where = fmt::format("{} on {}", r.build.empty() ? "build not recorded" : r.build, r.host);
    if (std::find(builds.begin(), builds.end(), where) == builds.end()) builds.push_back(where);
  }
  out += fmt::format("Build{}: ", builds.size() > 1 ? "s" : "");
  for (std::size_t i = 0; i < builds.size(); ++i) out += (i ? "; " : "") + builds[i];
  out += fmt::format(". Started {}", records.front().started);
  if (records.size() > 1) out += fmt::format(" to {}", records.back().started);
  return out + " (UTC).\n";
}

// Each record's atlas-rrt growth table (bench --growth).
std::string growth_tables(const std::vector<BenchmarkRecord>& records) {
  std::string out;
  for (const BenchmarkRecord& r : records)
    for (const BenchmarkExperiment& e : r.experiments)
      for (const auto& [name, runs] : e.planners)
        if (name == to_string(PlannerKind::atlas_rrt))
          out += fmt::format("\nHow the cost grows ({}, effort limit {}):\n\n{}", e.problem,
                             effort_text(e.effort_limits), growth_table(runs));
  return out;
}

}  // namespace

std::string summary_table(const std::vector<BenchmarkRecord>& records, const std::vector<std::string>& sources,
                          bool growth) {
  if (records.empty()) throw InputError("command line", 0, "summary", "no records to summarise");
  const std::vector<std::string>& planners = records.front().grid.planners;
  std::string out = header(planners);
  for (std::size_t i = 0; i < records.size(); ++i) {
    const BenchmarkRecord& record = records[i];
    if (record.grid.planners != planners)
      throw InputError(sources[i], 0, "grid.planners",
                       fmt::format("must be the planners of {}: one table compares one set", sources.front()));
    for (const BenchmarkExperiment& e : record.experiments) {
      out +=
          fmt::format("| {}{} | {} | {} | {:g} |", detail::table_cell(std::filesystem::path(e.problem).stem().string()),
                      threads_text(e), effort_text(e.effort_limits), seeds_text(record.grid.seeds), e.time_limit_s);
      std::vector<double> times;
      for (const auto& [name, runs] : e.planners) {
        const PlannerFigures f = planner_figures(runs);
        out += f.cells;
        times.push_back(f.median_time);
      }
      if (times.size() == 2) out += times[1] > 0 ? fmt::format(" {:.2f} |", times[0] / times[1]) : " - |";
      out += '\n';
    }
  }
  return out + sources_text(records) + (growth ? growth_tables(records) : "");
}

}  // namespace kinoatlas
