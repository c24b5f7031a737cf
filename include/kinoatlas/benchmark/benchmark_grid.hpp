#pragma once
/// @file
/// A benchmark campaign: the grid of problems x planners x seeds, its shards
/// (disjoint shares that run on different machines) and the record one
/// process makes, which the shards' records merge into (docs/CLUSTER.md).

#include <kinoatlas/benchmark/benchmark.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace kinoatlas {

/// The K-th of N disjoint shares of a grid, 1 <= index <= count.
struct BenchmarkShard {
  int index = 1, count = 1;
};
inline constexpr int kMaxBenchmarkShards = 100000;
/// "K/N" with 1 <= K <= N <= kMaxBenchmarkShards; InputError naming `field`.
BenchmarkShard parse_shard(const std::string& text, const std::string& field);

struct BenchmarkGrid {
  std::vector<std::string> problems;  ///< the files, as given
  std::vector<std::string> planners;  ///< planner names (to_string(PlannerKind))
  std::vector<std::uint64_t> seeds;
};

/// The seeds of (problem, planner) that `shard` runs. The grid's runs are
/// numbered problem by problem, planner by planner, seed by seed; shard K of
/// N takes the runs whose number is K - 1 modulo N, so that every shard gets
/// a share of each planner's slow and fast runs.
std::vector<std::uint64_t> shard_seeds(const BenchmarkGrid& grid, BenchmarkShard shard, std::size_t problem,
                                       std::size_t planner);

/// One problem's runs, per planner in the grid's order, with the settings
/// bench can override (shards merge only when they agree on them).
struct BenchmarkExperiment {
  std::string problem;
  double time_limit_s = 0.0;
  bool singularity_avoidance = true;
  double margin = 0.0;
  double goal_tolerance = 0.0;
  int max_nodes = 0;
  std::vector<double> effort_limits;  ///< per actuator
  std::optional<Objective> optimize;  ///< planner.optimize: every plan optimized too
  PlannerRuns planners;
};
/// An experiment without runs, with `problem`'s settings.
BenchmarkExperiment experiment_of(const std::string& file, const Problem& problem);
bool same_settings(const BenchmarkExperiment& a, const BenchmarkExperiment& b);

/// What one bench process measured: `bench --out`, and DIR/bench*.json of
/// `bench --save DIR`, are this record.
struct BenchmarkRecord {
  BenchmarkGrid grid;
  BenchmarkShard shard;
  int jobs = 1;                                  ///< atlas-rrt runs in parallel (OMPL's run one at a time)
  std::string host;                              ///< where it ran (merged: the shards' hosts)
  std::string started;                           ///< UTC, "2026-12-16 23:36:24" (merged: the earliest)
  double total_time_s = 0.0;                     ///< wall time of the runs (merged: the sum over shards)
  std::vector<BenchmarkExperiment> experiments;  ///< one per problem of the grid
  std::string build;                             ///< the program that ran it, set by it (merged: the shards' builds)
  std::string command;  ///< the command that made it, when a command did (merged: the first shard's)
};

/// How many runs `shard` makes of the grid.
std::size_t shard_run_count(const BenchmarkGrid& grid, BenchmarkShard shard);

/// Runs the shard's share of the grid, problem by problem; with one job seed
/// by seed, every planner in turn (the same drift of the machine's speed for
/// all), with more planner by planner (run_benchmark: atlas-rrt on `jobs`
/// threads, OMPL's planners one at a time, their seed being process-wide).
/// Records it with this machine's name and the time. `problems` are the
/// grid's problems, read (and set up) by the caller. `on_run` as in
/// run_benchmark, with the problem's file and the planner's name.
/// InputError for a planner name that is not known or not built in.
BenchmarkRecord run_benchmark_grid(const BenchmarkGrid& grid, const std::vector<Problem>& problems,
                                   BenchmarkShard shard, int jobs,
                                   const std::function<void(const std::string& problem, const std::string& planner,
                                                            const BenchmarkRun&)>& on_run = {});

/// Combines the records of shards 1..N of one grid into the record of the
/// whole grid, every run where one process would have put it. `sources` name
/// the records in errors: InputError when they are not shards of one grid
/// (other problems, planners, seeds, settings), or a shard is missing or
/// given twice.
BenchmarkRecord merge_shards(const std::vector<BenchmarkRecord>& shards, const std::vector<std::string>& sources);

/// The Markdown that bench prints: per problem and planner the table of runs
/// (benchmark_table), the growth table with `growth`, and planners side by
/// side when there are several.
std::string record_tables(const BenchmarkRecord& record, bool growth = false);

}  // namespace kinoatlas
