#pragma once
/// @file
/// Benchmark records as an SQLite database with the schema OMPL's
/// ompl_benchmark_statistics.py creates (`bench --db`, `bench merge --db`):
/// tables experiments, plannerConfigs, enums, runs and progress, and the views
/// bestPlannerConfigsPerExperiment and bestPlannerConfigs, so that Planner
/// Arena and OMPL's scripts open it. One experiment per problem.

#include <kinoatlas/benchmark/benchmark_grid.hpp>

#include <string>

namespace kinoatlas {

/// The database as the bytes of its file (write it with core/output_file).
/// It carries kinoatlas' SQLite application id (`PRAGMA application_id`).
std::string benchmark_database(const BenchmarkRecord& record);

/// Throws InputError naming `path` when a file is there that is not a
/// database benchmark_database wrote (another file, another program's SQLite
/// database): an output replaces only what this program made.
void require_replaceable_database(const std::string& path);

}  // namespace kinoatlas
