#pragma once
// What OMPL's benchmark log and database hold of a run, defined once for
// both (ompl_benchmark_log, benchmark_database): each property's name, its
// SQL type as OMPL writes it, and its value. Internal to io/.

#include <kinoatlas/benchmark/benchmark_grid.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace kinoatlas::detail {

// Nothing (a figure an unsolved run does not have), a real or a whole number.
using PropertyValue = std::variant<std::monostate, double, std::int64_t>;

struct RunProperty {
  const char* name;  // OMPL's words ("time", "memory"); columns join them with '_'
  const char* type;  // REAL, INTEGER, BOOLEAN or ENUM
  PropertyValue (*value)(const BenchmarkRun&);
};

// time REAL, solved BOOLEAN, status ENUM, memory REAL (OMPL's), then ours.
const std::vector<RunProperty>& run_properties();

// OMPL's status enum (ompl::base::PlannerStatus, 1.6's list: 1.5's and
// "Infeasible"), so that our runs and OMPL's share the enums table; and the
// value each PlanStatus maps to.
inline constexpr std::array<const char*, 10> kOmplStatusNames = {"Unknown status", "Invalid start",
                                                                 "Invalid goal",   "Unrecognized goal type",
                                                                 "Timeout",        "Approximate solution",
                                                                 "Exact solution", "Crash",
                                                                 "Abort",          "Infeasible"};
int ompl_status(PlanStatus status);

// Progress properties, from the growth points (atlas-rrt records them as the
// trees pass 1000, 2000, 5000, ... nodes): time REAL, nodes INTEGER,
// iterations INTEGER.
struct ProgressProperty {
  const char* name;
  const char* type;
  PropertyValue (*value)(const GrowthPoint&);
};
const std::vector<ProgressProperty>& progress_properties();
bool has_progress(const std::vector<BenchmarkRun>& runs);

// The settings every planner of an experiment ran with, as OMPL's "common
// properties" ("name = value" lines): the same configuration across
// problems, so that a planner is one row of plannerConfigs.
std::vector<std::string> common_properties(const BenchmarkExperiment& experiment);
// The experiment's set-up text: the problem and its settings (margin, goal
// tolerance, effort limits), the common properties, jobs and shard.
std::string experiment_setup(const BenchmarkRecord& record, const BenchmarkExperiment& experiment);
std::string experiment_name(const BenchmarkExperiment& experiment);  // the problem file's stem

// Line breaks in file names would break the log's lines: spaces instead.
std::string one_line(std::string text);
// The value as OMPL's log writes it ("" for nothing).
std::string property_text(const PropertyValue& value);
// "time" -> "time", "motion duration" -> "motion_duration" (the column).
std::string column_name(const char* name);

}  // namespace kinoatlas::detail
