#pragma once
/// @file
/// Many benchmark records in one Markdown table (`kinoatlas bench summary`):
/// a row per problem and effort limit, the planners side by side, and under
/// the table the commands and builds that made the records. docs/RESULTS.md
/// is made of such tables (scripts/results.py regenerates them).
#include <kinoatlas/benchmark/benchmark_grid.hpp>

#include <string>
#include <vector>

namespace kinoatlas {

/// One row per experiment of every record, in order: the problem's name
/// (with the threads per run when more than one), its effort limits, seeds
/// and time limit, then per planner the seeds solved,
/// the plans passing `check`, the plans whose junction is closed to 1e-6,
/// the median planning time over all runs, the median motion of the solved
/// runs, and with two planners the first's median time over the second's.
/// With `growth`, each record's atlas-rrt growth table follows
/// (growth_table). `sources` name the records in errors: InputError when
/// they do not all compare the same planners.
std::string summary_table(const std::vector<BenchmarkRecord>& records, const std::vector<std::string>& sources,
                          bool growth = false);

}  // namespace kinoatlas
