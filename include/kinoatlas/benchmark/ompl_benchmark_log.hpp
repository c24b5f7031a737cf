#pragma once
/// @file
/// Benchmark records in OMPL's benchmark log format (`bench --ompl-log`), the
/// text ompl::tools::Benchmark::saveResultsToStream writes and
/// ompl_benchmark_statistics.py reads into a database (docs/CLUSTER.md,
/// "OMPL's formats"): one experiment per log, one block per planner.

#include <kinoatlas/core/output_file.hpp>
#include <kinoatlas/benchmark/benchmark_grid.hpp>

#include <string>
#include <vector>

namespace kinoatlas {

/// The log of experiment `experiment` of the record.
std::string ompl_benchmark_log(const BenchmarkRecord& record, std::size_t experiment);

/// Where the logs of a record go: `path` itself for one problem; with several,
/// one per problem, the problem's name before the extension
/// (out.log -> out_five_bar_throw.log).
std::vector<std::string> ompl_log_paths(const BenchmarkRecord& record, const std::string& path);
/// Every log with its path, to be written with write_files_atomically
/// (core/output_file) beside a command's other outputs.
std::vector<OutputText> ompl_benchmark_log_files(const BenchmarkRecord& record, const std::string& path);

}  // namespace kinoatlas
