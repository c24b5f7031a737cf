#pragma once
/// @file
/// Benchmark records as JSON, format kinoatlas.bench.v1 (`bench --out`,
/// DIR/bench*.json of `bench --save DIR`, read back by `bench merge`): the
/// grid, the shard, where and when, and per problem, planner and seed what
/// run_benchmark measured, with each plan's statistics as in a trajectory file.

#include <kinoatlas/benchmark/benchmark_grid.hpp>

#include <string>

namespace kinoatlas {

inline constexpr const char* kBenchmarkFormat = "kinoatlas.bench.v1";

std::string benchmark_json(const BenchmarkRecord& record);
void write_benchmark(const BenchmarkRecord& record, const std::string& path);

/// Throws InputError naming the file and field when it is not a valid v1
/// record: runs that do not match the grid and shard it states included.
BenchmarkRecord read_benchmark_file(const std::string& path);
BenchmarkRecord parse_benchmark(const std::string& json_text, const std::string& name);

}  // namespace kinoatlas
