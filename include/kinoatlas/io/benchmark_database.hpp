#pragma once
// Benchmark records as an SQLite database with the schema OMPL's
// ompl_benchmark_statistics.py creates (`bench --db`, `bench merge --db`):
// tables experiments, plannerConfigs, enums, runs and progress, and the views
// bestPlannerConfigsPerExperiment and bestPlannerConfigs, so that Planner
// Arena and OMPL's scripts open it. One experiment per problem.

#include <kinoatlas/planning/benchmark_grid.hpp>

#include <string>

namespace kinoatlas {

// The database as the bytes of its file (write it with core/output_file).
std::string benchmark_database(const BenchmarkRecord& record);

}  // namespace kinoatlas
