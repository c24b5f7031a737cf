#pragma once
// A benchmark's runs as JSON (`bench --out`): per planner, per seed, what
// run_benchmark measured, with each plan's statistics as in a trajectory file.

#include <kinoatlas/planning/benchmark.hpp>

#include <string>
#include <utility>
#include <vector>

namespace kinoatlas {

using PlannerRuns = std::vector<std::pair<std::string, std::vector<BenchmarkRun>>>;

std::string benchmark_json(const std::string& problem, const PlannerRuns& planners);
void write_benchmark(const std::string& problem, const PlannerRuns& planners, const std::string& path);

}  // namespace kinoatlas
