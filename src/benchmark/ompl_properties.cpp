#include "ompl_properties.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>

namespace kinoatlas::detail {

namespace {

PropertyValue boolean(bool b) { return std::int64_t{b}; }
PropertyValue whole(long long n) { return std::int64_t{n}; }
// A figure only a solved run has.
PropertyValue if_solved(const BenchmarkRun& r, double value) {
  return r.solved ? PropertyValue{value} : PropertyValue{};
}

}  // namespace

int ompl_status(PlanStatus status) {
  switch (status) {
    case PlanStatus::solved:
      return 6;  // Exact solution
    case PlanStatus::limit_reached:
      return 4;  // Timeout
    case PlanStatus::cancelled:
      return 8;  // Abort
    case PlanStatus::no_solution_exists:
      return 9;  // Infeasible
  }
  return 0;
}

const std::vector<RunProperty>& run_properties() {
  static const std::vector<RunProperty> properties = {
      {"time", "REAL", [](const BenchmarkRun& r) -> PropertyValue { return r.stats.planning_time_s; }},
      {"solved", "BOOLEAN", [](const BenchmarkRun& r) { return boolean(r.solved); }},
      {"status", "ENUM", [](const BenchmarkRun& r) { return whole(ompl_status(r.status)); }},
      // MB, as OMPL's: the heap the search grew by.
      {"memory", "REAL", [](const BenchmarkRun& r) -> PropertyValue { return r.stats.heap_bytes / 1048576.0; }},
      {"seed", "INTEGER", [](const BenchmarkRun& r) { return whole(static_cast<long long>(r.seed)); }},
      {"cpu time", "REAL", [](const BenchmarkRun& r) -> PropertyValue { return r.stats.cpu_time_s; }},
      {"nodes", "INTEGER", [](const BenchmarkRun& r) { return whole(r.stats.nodes); }},
      {"charts", "INTEGER", [](const BenchmarkRun& r) { return whole(r.stats.charts); }},
      {"iterations", "INTEGER", [](const BenchmarkRun& r) { return whole(r.stats.iterations); }},
      {"motion duration", "REAL", [](const BenchmarkRun& r) { return if_solved(r, r.duration); }},
      {"raw gap", "REAL", [](const BenchmarkRun& r) { return if_solved(r, r.gap_before); }},
      {"gap", "REAL", [](const BenchmarkRun& r) { return if_solved(r, r.junction_gap); }},
      {"gap closing time", "REAL", [](const BenchmarkRun& r) { return if_solved(r, r.gap_closing_time_s); }},
      {"goal error", "REAL",
       [](const BenchmarkRun& r) { return r.goal_error ? PropertyValue{*r.goal_error} : PropertyValue{}; }},
      {"check passed", "BOOLEAN",
       [](const BenchmarkRun& r) { return r.solved ? boolean(r.check_passed) : PropertyValue{}; }},
      {"crosses singularity", "BOOLEAN",
       [](const BenchmarkRun& r) { return r.solved ? boolean(r.crosses_singularity) : PropertyValue{}; }},
  };
  return properties;
}

const std::vector<ProgressProperty>& progress_properties() {
  static const std::vector<ProgressProperty> properties = {
      {"time", "REAL", [](const GrowthPoint& g) -> PropertyValue { return g.time_s; }},
      {"nodes", "INTEGER", [](const GrowthPoint& g) { return whole(g.nodes); }},
      {"iterations", "INTEGER", [](const GrowthPoint& g) { return whole(g.iterations); }},
  };
  return properties;
}

bool has_progress(const std::vector<BenchmarkRun>& runs) {
  return std::any_of(runs.begin(), runs.end(), [](const BenchmarkRun& r) { return !r.stats.growth.empty(); });
}

std::string one_line(std::string text) {
  std::replace_if(
      text.begin(), text.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return text;
}

std::vector<std::string> common_properties(const BenchmarkExperiment& e) {
  return {fmt::format("time_limit = {}", e.time_limit_s), fmt::format("max_nodes = {}", e.max_nodes),
          fmt::format("singularity_avoidance = {}", e.singularity_avoidance ? 1 : 0)};
}

std::string experiment_setup(const BenchmarkRecord& record, const BenchmarkExperiment& e) {
  std::string setup = fmt::format("problem = {}\nmargin = {}\ngoal_tolerance = {}\neffort_limits = {}\n",
                                  one_line(e.problem), e.margin, e.goal_tolerance, fmt::join(e.effort_limits, " "));
  for (const std::string& line : common_properties(e)) setup += line + '\n';
  return setup + fmt::format("jobs = {}\nshard = {}/{}\n", record.jobs, record.shard.index, record.shard.count);
}

std::string experiment_name(const BenchmarkExperiment& e) {
  return one_line(std::filesystem::path(e.problem).stem().string());
}

std::string property_text(const PropertyValue& value) {
  if (const auto* d = std::get_if<double>(&value)) return fmt::format("{}", *d);
  if (const auto* n = std::get_if<std::int64_t>(&value)) return fmt::format("{}", *n);
  return "";
}

std::string column_name(const char* name) {
  std::string column = name;
  std::replace(column.begin(), column.end(), ' ', '_');
  return column;
}

}  // namespace kinoatlas::detail
