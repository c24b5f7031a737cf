// Benchmark records: shards of a grid and their merge, the JSON record read
// back, OMPL's log (read with a reader of its grammar) and its database
// (opened with SQLite), against the runs and the Markdown table.
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <fstream>
#include <filesystem>
#include <sqlite3.h>

#include <nlohmann/json.hpp>

#include <fmt/format.h>

#include <map>
#include <set>
#include <sstream>

namespace kinoatlas {
namespace {

BenchmarkGrid small_grid() { return {{"a/one.yaml", "b/two.yaml"}, {"atlas-rrt", "ompl-kpiece"}, {1, 2, 3, 4, 5}}; }

// A run whose figures all derive from its seed and planner, so that a
// misplaced run is seen.
BenchmarkRun fake_run(std::uint64_t seed, std::size_t problem, std::size_t planner) {
  BenchmarkRun r;
  r.seed = seed;
  r.solved = (seed + planner) % 3 != 0;
  r.status = r.solved ? PlanStatus::solved : PlanStatus::limit_reached;
  r.check_passed = r.solved;
  r.duration = r.solved ? 1.0 + 0.1 * static_cast<double>(seed) : 0.0;
  r.stats.planning_time_s = 10.0 * static_cast<double>(problem) + static_cast<double>(planner) + 0.01 * seed;
  r.stats.nodes = static_cast<int>(100 * seed + 10 * planner + problem);
  r.stats.seed = seed;
  if (r.solved) r.goal_error = 1e-3 * static_cast<double>(seed);
  if (planner == 0) r.stats.growth = {{1000, 1200, 0.5, 0.1, 1e6}, {2000, 2600, 1.25, 0.2, 2e6}};
  return r;
}

// What a shard of small_grid() would record.
BenchmarkRecord fake_record(const BenchmarkGrid& grid, BenchmarkShard shard) {
  BenchmarkRecord record{grid,
                         shard,
                         2,
                         fmt::format("host{}", shard.index),
                         "2026-12-16 10:00:0" + std::to_string(shard.index),
                         3.0,
                         {},
                         "kinoatlas 0.0.0 (test), GNU 12, Release",
                         "kinoatlas bench a.yaml"};
  for (std::size_t p = 0; p < grid.problems.size(); ++p) {
    BenchmarkExperiment& e = record.experiments.emplace_back();
    e.problem = grid.problems[p];
    e.time_limit_s = 120.0;
    for (std::size_t k = 0; k < grid.planners.size(); ++k) {
      std::vector<BenchmarkRun> runs;
      for (std::uint64_t seed : shard_seeds(grid, shard, p, k)) runs.push_back(fake_run(seed, p, k));
      e.planners.emplace_back(grid.planners[k], runs);
    }
  }
  return record;
}

TEST(BenchmarkShards, PartitionTheGridIntoDisjointBalancedShares) {
  const BenchmarkGrid grid = small_grid();
  for (int count : {1, 2, 3, 7, 25, 40}) {
    std::size_t total = 0;
    std::vector<std::size_t> sizes;
    for (std::size_t p = 0; p < 2; ++p)
      for (std::size_t k = 0; k < 2; ++k) {
        std::multiset<std::uint64_t> seen;
        for (int index = 1; index <= count; ++index)
          for (std::uint64_t s : shard_seeds(grid, {index, count}, p, k)) seen.insert(s);
        EXPECT_EQ(seen, std::multiset<std::uint64_t>(grid.seeds.begin(), grid.seeds.end())) << count;
      }
    for (int index = 1; index <= count; ++index) {
      sizes.push_back(shard_run_count(grid, {index, count}));
      std::size_t counted = 0;
      for (std::size_t p = 0; p < 2; ++p)
        for (std::size_t k = 0; k < 2; ++k) counted += shard_seeds(grid, {index, count}, p, k).size();
      EXPECT_EQ(counted, sizes.back()) << index << "/" << count;
      total += counted;
    }
    EXPECT_EQ(total, 20u);
    EXPECT_LE(*std::max_element(sizes.begin(), sizes.end()) - *std::min_element(sizes.begin(), sizes.end()), 1u);
  }
}

TEST(BenchmarkShards, ParseKOverN) {
  const BenchmarkShard s = parse_shard("2/3", "--shard");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 3);
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "-1/2", "1/2/3", "1/100001", " 1/2", ""}) {
    try {
      parse_shard(bad, "--shard");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--shard"), std::string::npos) << e.what();
    }
  }
}

TEST(BenchmarkShards, MergeGivesTheRecordOfOneProcess) {
  const BenchmarkGrid grid = small_grid();
  const BenchmarkRecord whole = fake_record(grid, {1, 1});
  const std::vector<std::string> sources = {"s1", "s2", "s3"};
  // Shards in any order.
  const std::vector<BenchmarkRecord> shards = {fake_record(grid, {3, 3}), fake_record(grid, {1, 3}),
                                               fake_record(grid, {2, 3})};
  const BenchmarkRecord merged = merge_shards(shards, sources);
  EXPECT_EQ(merged.host, "host1,host2,host3");
  EXPECT_EQ(merged.started, "2026-12-16 10:00:01");
  EXPECT_DOUBLE_EQ(merged.total_time_s, 9.0);
  BenchmarkRecord expected = whole;
  expected.host = merged.host;
  expected.started = merged.started;
  expected.total_time_s = merged.total_time_s;
  EXPECT_EQ(benchmark_json(merged), benchmark_json(expected));
  EXPECT_EQ(record_tables(merged), record_tables(expected));
}

TEST(BenchmarkShards, MergeRefusesWhatIsNotOneGrid) {
  const BenchmarkGrid grid = small_grid();
  auto message = [](const std::vector<BenchmarkRecord>& shards) {
    try {
      merge_shards(shards, {"s1", "s2", "s3"});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("merged");
  };
  EXPECT_NE(message({fake_record(grid, {1, 3}), fake_record(grid, {3, 3})}).find("shard 2/3 is missing"),
            std::string::npos);
  EXPECT_NE(message({fake_record(grid, {1, 2}), fake_record(grid, {1, 2})}).find("shard 1/2 is also s1"),
            std::string::npos);
  BenchmarkGrid other = grid;
  other.seeds.pop_back();
  EXPECT_NE(message({fake_record(grid, {1, 2}), fake_record(other, {2, 2})}).find("s2: grid.seeds"), std::string::npos);
  BenchmarkRecord slower = fake_record(grid, {2, 2});
  slower.experiments[1].time_limit_s = 60.0;
  EXPECT_NE(message({fake_record(grid, {1, 2}), slower}).find("experiments[1]"), std::string::npos);
  EXPECT_NE(message({fake_record(grid, {1, 2}), fake_record(grid, {2, 3})}).find("s2: shard"), std::string::npos);
}

TEST(BenchmarkRecordFile, ReadsBackWhatItWrote) {
  const BenchmarkRecord record = fake_record(small_grid(), {2, 3});
  const std::string text = benchmark_json(record);
  const BenchmarkRecord back = parse_benchmark(text, "record.json");
  EXPECT_EQ(benchmark_json(back), text);
  ASSERT_EQ(back.experiments[0].planners[0].second.size(), 2u);  // runs 1 and 4 of the cell: seeds 2, 5
  EXPECT_EQ(back.experiments[0].planners[0].second[0].stats.growth.size(), 2u);
}

TEST(BenchmarkRecordFile, StatesItsBuildAndCommand) {
  BenchmarkRecord record = fake_record(small_grid(), {1, 1});
  const BenchmarkRecord back = parse_benchmark(benchmark_json(record), "record.json");
  EXPECT_EQ(back.build, "kinoatlas 0.0.0 (test), GNU 12, Release");
  EXPECT_EQ(back.command, "kinoatlas bench a.yaml");
  record.command = "kinoatlas bench a.yaml\n| forged | row |";
  try {
    parse_benchmark(benchmark_json(record), "record.json");
    ADD_FAILURE() << "a command with a line break was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("record.json: command: contains the control character U+000A"),
              std::string::npos)
        << e.what();
  }
}

TEST(BenchmarkSummary, OneRowPerExperimentWithThePlannersSideBySide) {
  const BenchmarkRecord record = fake_record(small_grid(), {1, 1});
  const std::string table = summary_table({record}, {"r.json"});
  // fake_run: planner 0 solves seeds 1, 2, 4, 5 of problem 0 in 0.01 s per
  // seed (median over all 0.03 s), motions 1.1 to 1.5 s (median 1.3);
  // planner 1 seeds 1, 3, 4 in 1 s more (median 1.03 s), motions median 1.3.
  EXPECT_NE(table.find("| one | - | 1-5 | 120 | 4/5 | 4 | 4 | 0.03 | 1.3 | 3/5 | 3 | 3 | 1.03 | 1.3 | 0.03 |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("| two | - | 1-5 | 120 | 4/5 | 4 | 4 | 10 | 1.3 | 3/5 | 3 | 3 | 11 | 1.3 | 0.91 |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("```sh\nkinoatlas bench a.yaml\n```"), std::string::npos) << table;
  BenchmarkRecord threaded = record;
  for (auto& [name, runs] : threaded.experiments[1].planners)
    for (BenchmarkRun& r : runs) r.stats.threads = 2;
  EXPECT_NE(summary_table({threaded}, {"r.json"}).find("| two, 2 threads | - | 1-5 |"), std::string::npos);
  BenchmarkRecord piped = record;
  piped.experiments[0].problem = "a/one|two.yaml";
  EXPECT_NE(summary_table({piped}, {"r.json"}).find("| one\\|two | - |"), std::string::npos);
  EXPECT_NE(table.find("Build: kinoatlas 0.0.0 (test), GNU 12, Release on host1."), std::string::npos) << table;
  BenchmarkRecord other = record;
  other.grid.planners = {"atlas-rrt"};
  try {
    summary_table({record, other}, {"r.json", "s.json"});
    ADD_FAILURE() << "records of other planners were summarised together";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.json: grid.planners: must be the planners of r.json"), std::string::npos)
        << e.what();
  }
}

TEST(BenchmarkSummary, OptimizedRunsGiveBothMotions) {
  BenchmarkRecord record = fake_record(small_grid(), {1, 1});
  // Planner 0 of problem 0 optimizes its runs of seeds 1 and 2 (motions 1.1
  // and 1.2 s) to half their duration; seed 4's optimization fails.
  for (BenchmarkRun& r : record.experiments[0].planners[0].second) {
    if (!r.solved) continue;
    r.optimization_time_s = 2.0;
    r.optimization_message = "infeasible: a | b";
    if (r.seed > 2) continue;
    r.optimization_message.clear();
    r.optimized_duration = 0.5 * r.duration;
    r.optimized_check_passed = true;
  }
  record.experiments[0].optimize = Objective::time;
  const BenchmarkRecord back = parse_benchmark(benchmark_json(record), "record.json");
  EXPECT_EQ(benchmark_json(back), benchmark_json(record));
  EXPECT_EQ(back.experiments[0].optimize, Objective::time);
  EXPECT_FALSE(back.experiments[1].optimize);
  const BenchmarkRun& first = back.experiments[0].planners[0].second[0];
  ASSERT_TRUE(first.optimized_duration);
  EXPECT_DOUBLE_EQ(*first.optimized_duration, 0.55);
  EXPECT_FALSE(back.experiments[0].planners[0].second[3].optimized_duration);  // seed 4
  EXPECT_DOUBLE_EQ(back.experiments[0].planners[0].second[3].optimization_time_s, 2.0);
  const std::string table = summary_table({back}, {"r.json"});
  EXPECT_NE(table.find("| one, optimized for time | - | 1-5 | 120 | 4/5 | 4 | 4 | 0.03 | 1.3 (optimized 2 of 4: 0.575, "
                       "0.50x, in 2 s) | "
                       "3/5 |"),
            std::string::npos)
      << table;
  const std::string runs = benchmark_table(back.experiments[0].planners[0].second, "one");
  EXPECT_NE(runs.find("| 1 | 1.100 | 0.550 | 0.50 | 2.00 | pass | |"), std::string::npos) << runs;
  EXPECT_NE(runs.find("| 4 | 1.400 | - | - | 2.00 | - | infeasible: a \\| b |"), std::string::npos) << runs;
  EXPECT_NE(runs.find("optimized 2/4 solved (check passed 2): duration median 0.575 s"), std::string::npos) << runs;
  // No time left for the second stage: a run of it all the same.
  for (BenchmarkRun& r : record.experiments[0].planners[0].second)
    if (r.solved && !r.optimized_duration) r.optimization_time_s = 0.0, r.optimization_message = "no time left";
  EXPECT_NE(benchmark_json(record).find("\"message\": \"no time left\""), std::string::npos);
  EXPECT_NE(benchmark_table(record.experiments[0].planners[0].second, "one")
                .find("optimized 2/4 solved (check passed 2): duration median 0.575 s"),
            std::string::npos);
  for (BenchmarkRun& r : record.experiments[0].planners[0].second) r.optimized_duration.reset();
  EXPECT_NE(benchmark_table(record.experiments[0].planners[0].second, "one")
                .find("optimized 0/4 solved (check passed 0); optimization time median 1.00 s"),
            std::string::npos);
  nlohmann::json bad = nlohmann::json::parse(benchmark_json(record));
  bad["experiments"][0]["planners"][0]["runs"][0]["optimization"]["duration_s"] = -1.0;
  try {
    parse_benchmark(bad.dump(), "record.json");
    ADD_FAILURE() << "a negative optimized duration was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("runs[0].optimization.duration_s: must be at least 0"), std::string::npos)
        << e.what();
  }
}

TEST(BenchmarkOptimize, PlansAndOptimizesEachSeedAndChecksBoth) {
  if (!optimizer_available()) GTEST_SKIP() << "built without Ipopt";
  Problem problem = load_problem(testing::source_path("problems/four_bar_lift.yaml"));
  problem.planner.optimize = Objective::time;
  problem.planner.time_limit = 120;
  const std::vector<BenchmarkRun> runs = run_benchmark(problem, {1}, 1);
  ASSERT_EQ(runs.size(), 1u);
  const BenchmarkRun& r = runs[0];
  ASSERT_TRUE(r.solved);
  ASSERT_TRUE(r.optimization && r.optimization->succeeded()) << (r.optimization ? r.optimization->message : "");
  ASSERT_TRUE(r.optimized_duration);
  EXPECT_DOUBLE_EQ(r.duration, r.plan.trajectory.duration());
  EXPECT_LT(*r.optimized_duration, r.duration);
  EXPECT_TRUE(r.optimized_check_passed);
  EXPECT_GT(r.optimization_time_s, 0.0);
  const CheckReport check = check_trajectory(problem, r.optimization->trajectory);  // the independent model
  EXPECT_TRUE(check.passed()) << format_report(check, problem);
}

TEST(BenchmarkRecordFile, RefusesRunsThatAreNotTheShards) {
  const std::string text = benchmark_json(fake_record(small_grid(), {2, 3}));
  auto message = [](const std::string& changed) {
    try {
      parse_benchmark(changed, "record.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("read");
  };
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  EXPECT_NE(message(replaced("\"index\": 2", "\"index\": 1")).find("runs"), std::string::npos);
  EXPECT_NE(message(replaced("\"index\": 2", "\"index\": 4")).find("record.json: shard"), std::string::npos);
  EXPECT_NE(message(replaced("\"seed\": 2,", "\"seed\": 3,")).find("seed"), std::string::npos);
  EXPECT_NE(message(replaced("\"status\": \"solved\"", "\"status\": \"maybe\"")).find("unknown status 'maybe'"),
            std::string::npos);
  EXPECT_NE(message(replaced("kinoatlas.bench.v1", "kinoatlas.trajectory.v1")).find("format"), std::string::npos);
  // Times, counts and durations are never negative.
  EXPECT_NE(
      message(replaced("\"planning_time_s\": ", "\"planning_time_s\": -")).find("planning_time_s: must be at least 0"),
      std::string::npos);
  EXPECT_NE(message(replaced("\"nodes\": ", "\"nodes\": -")).find("nodes: must be at least 0"), std::string::npos);
  EXPECT_NE(message(replaced("\"duration_s\": ", "\"duration_s\": -")).find("duration_s: must be at least 0"),
            std::string::npos);
}

// `--db` replaces only a database this program wrote: another file or
// another program's SQLite database (the same bytes with another
// application id) is refused, naming it.
TEST(BenchmarkDatabase, ReplacesOnlyItsOwnDatabases) {
  const std::string ours = benchmark_database(fake_record(small_grid(), {1, 1}));
  const std::string dir = testing::test_dir() + "/kinoatlas_db_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const auto file = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir + "/" + name, std::ios::binary) << bytes;
    return dir + "/" + name;
  };
  EXPECT_NO_THROW(require_replaceable_database(dir + "/none.db"));
  EXPECT_NO_THROW(require_replaceable_database(file("ours.db", ours)));
  std::string foreign = ours;
  foreign.replace(68, 4, std::string(4, '\0'));
  for (const std::string& path :
       {file("foreign.db", foreign), file("text.db", "not a database\n"), file("empty.db", "")}) {
    try {
      require_replaceable_database(path);
      ADD_FAILURE() << "would replace " << path;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": exists and is not a kinoatlas benchmark database"),
                std::string::npos)
          << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}

// OMPL's log, read by the grammar of Benchmark::saveResultsToStream.
struct OmplLog {
  std::string library, version, experiment, host, date, setup;
  double time_limit = 0, memory_limit = 0, total_time = 0;
  long seed = 0, runs_per_planner = 0;
  std::vector<std::string> status_names;
  struct Planner {
    std::string name;
    std::vector<std::string> common;
    std::vector<std::pair<std::string, std::string>> properties;  // name, type
    std::vector<std::vector<std::string>> runs;
    std::vector<std::pair<std::string, std::string>> progress_properties;
    std::vector<std::vector<std::vector<std::string>>> progress;  // run, sample, value
  };
  std::vector<Planner> planners;
};

class OmplLogReader {
 public:
  explicit OmplLogReader(const std::string& text) : in_(text) {}

  OmplLog read() {
    OmplLog log;
    const auto first = words(line());
    expect(first.size() == 3 && first[1] == "version", "version line");
    log.library = first[0];
    log.version = first[2];
    log.experiment = after(line(), "Experiment ");
    log.host = after(line(), "Running on ");
    log.date = after(line(), "Starting at ");
    log.setup = block();
    block();  // the machine
    log.seed = std::stol(counted("is the random seed"));
    log.time_limit = std::stod(counted("seconds per run"));
    log.memory_limit = std::stod(counted("MB per run"));
    log.runs_per_planner = std::stol(counted("runs per planner"));
    log.total_time = std::stod(counted("seconds spent to collect the data"));
    expect(counted("enum type") == "1", "one enum");
    std::stringstream names(line());
    for (std::string name; std::getline(names, name, '|');) log.status_names.push_back(name);
    const int planners = std::stoi(counted("planners"));
    for (int p = 0; p < planners; ++p) log.planners.push_back(planner());
    expect(in_.peek() == EOF, "end of the log");
    return log;
  }

 private:
  OmplLog::Planner planner() {
    OmplLog::Planner p;
    p.name = line();
    for (int i = std::stoi(counted("common properties")); i > 0; --i) p.common.push_back(line());
    p.properties = typed_names(std::stoi(counted("properties for each run")));
    for (int r = std::stoi(counted("runs")); r > 0; --r) {
      const std::string values = line();
      expect(values.size() >= 2 && values.ends_with("; "), "run values end with '; '");
      p.runs.push_back(split(values.substr(0, values.size() - 2), "; "));
    }
    std::string next = line();
    if (next != ".") {
      p.progress_properties = typed_names(std::stoi(before(next, " progress properties for each run")));
      for (int r = std::stoi(counted("runs config")); r > 0; --r) {
        std::vector<std::vector<std::string>> samples;
        const std::string series = line();
        for (const std::string& sample : split(series, ";")) {
          if (sample.empty()) continue;
          expect(sample.ends_with(","), "progress values end with ','");
          samples.push_back(split(sample.substr(0, sample.size() - 1), ","));
        }
        p.progress.push_back(samples);
      }
      next = line();
    }
    expect(next == ".", "planner block ends with '.'");
    return p;
  }

  std::vector<std::pair<std::string, std::string>> typed_names(int n) {
    std::vector<std::pair<std::string, std::string>> out;
    for (; n > 0; --n) {
      const std::string l = line();
      const std::size_t space = l.rfind(' ');
      expect(space != std::string::npos, "property with a type");
      const std::string type = l.substr(space + 1);
      expect(type == "REAL" || type == "INTEGER" || type == "BOOLEAN" || type == "ENUM", "a known type: " + type);
      out.emplace_back(l.substr(0, space), type);
    }
    return out;
  }

  std::string line() {
    std::string l;
    expect(static_cast<bool>(std::getline(in_, l)), "more lines");
    return l;
  }
  std::string block() {
    expect(line() == "<<<|", "<<<|");
    std::string text;
    for (std::string l = line(); l != "|>>>"; l = line()) text += l + '\n';
    return text;
  }
  // "N words": N.
  std::string counted(const std::string& words_after) { return before(line(), " " + words_after); }
  static std::string before(const std::string& l, const std::string& tail) {
    expect(l.ends_with(tail), "'" + l + "' ends with '" + tail + "'");
    return l.substr(0, l.size() - tail.size());
  }
  static std::string after(const std::string& l, const std::string& head) {
    expect(l.starts_with(head), "'" + l + "' starts with '" + head + "'");
    return l.substr(head.size());
  }
  static std::vector<std::string> words(const std::string& l) { return split(l, " "); }
  static std::vector<std::string> split(const std::string& text, const std::string& by) {
    std::vector<std::string> out;
    std::size_t at = 0;
    for (std::size_t next; (next = text.find(by, at)) != std::string::npos; at = next + by.size())
      out.push_back(text.substr(at, next - at));
    out.push_back(text.substr(at));
    return out;
  }
  static void expect(bool ok, const std::string& what) {
    if (!ok) throw std::runtime_error("OMPL log: expected " + what);
  }

  std::istringstream in_;
};

TEST(OmplBenchmarkLog, FollowsTheGrammarAndHoldsEveryRun) {
  const BenchmarkRecord record = fake_record(small_grid(), {1, 1});
  const OmplLog log = OmplLogReader(ompl_benchmark_log(record, 1)).read();
  EXPECT_EQ(log.library, "kinoatlas");
  EXPECT_EQ(log.version, library_version());
  EXPECT_EQ(log.experiment, "two");
  EXPECT_EQ(log.host, "host1");
  EXPECT_EQ(log.date, "2026-12-16 10:00:01");
  EXPECT_NE(log.setup.find("problem = b/two.yaml"), std::string::npos) << log.setup;
  EXPECT_EQ(log.seed, 1);
  EXPECT_DOUBLE_EQ(log.time_limit, 120.0);
  EXPECT_EQ(log.runs_per_planner, 5);
  EXPECT_DOUBLE_EQ(log.total_time, 3.0);
  ASSERT_EQ(log.status_names.size(), 11u);  // the enum's name, then OMPL's ten
  EXPECT_EQ(log.status_names[0], "status");
  EXPECT_EQ(log.status_names[5], "Timeout");
  EXPECT_EQ(log.status_names[7], "Exact solution");
  ASSERT_EQ(log.planners.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const OmplLog::Planner& p = log.planners[k];
    EXPECT_EQ(p.name, small_grid().planners[k]);
    ASSERT_GE(p.properties.size(), 4u);
    EXPECT_EQ(p.properties[0], (std::pair<std::string, std::string>{"time", "REAL"}));
    EXPECT_EQ(p.properties[1], (std::pair<std::string, std::string>{"solved", "BOOLEAN"}));
    EXPECT_EQ(p.properties[2], (std::pair<std::string, std::string>{"status", "ENUM"}));
    EXPECT_EQ(p.properties[3], (std::pair<std::string, std::string>{"memory", "REAL"}));
    std::map<std::string, std::size_t> column;
    for (std::size_t c = 0; c < p.properties.size(); ++c) column[p.properties[c].first] = c;
    ASSERT_EQ(p.runs.size(), 5u);
    for (std::size_t i = 0; i < 5; ++i) {
      const BenchmarkRun expected = fake_run(i + 1, 1, k);
      const std::vector<std::string>& values = p.runs[i];
      ASSERT_EQ(values.size(), p.properties.size());
      EXPECT_EQ(values[column["seed"]], std::to_string(i + 1));
      EXPECT_EQ(values[column["solved"]], expected.solved ? "1" : "0");
      EXPECT_EQ(values[column["status"]], expected.solved ? "6" : "4");
      EXPECT_DOUBLE_EQ(std::stod(values[column["time"]]), expected.stats.planning_time_s);
      EXPECT_EQ(values[column["nodes"]], std::to_string(expected.stats.nodes));
      // Figures only a solved run has are empty for the others (NULL in the database).
      EXPECT_EQ(values[column["motion duration"]].empty(), !expected.solved);
      EXPECT_EQ(values[column["goal error"]].empty(), !expected.solved);
    }
    // Progress: the growth points of atlas-rrt's runs, none for the other.
    if (k == 0) {
      ASSERT_EQ(p.progress.size(), 5u);
      ASSERT_EQ(p.progress[0].size(), 2u);
      EXPECT_EQ(p.progress_properties[0].first, "time");
      EXPECT_EQ(p.progress[0][1], (std::vector<std::string>{"1.25", "2000", "2600"}));
    } else {
      EXPECT_TRUE(p.progress.empty());
    }
  }
}

TEST(OmplBenchmarkLog, OneLogPerProblemAndNoLineBreaksFromNames) {
  EXPECT_EQ(ompl_log_paths(fake_record(small_grid(), {1, 1}), "out/x.log"),
            (std::vector<std::string>{"out/x_one.log", "out/x_two.log"}));
  BenchmarkGrid one = small_grid();
  one.problems = {"c/line\nbreak.yaml"};
  BenchmarkRecord record = fake_record(one, {1, 1});
  EXPECT_EQ(ompl_log_paths(record, "out/x.log"), std::vector<std::string>{"out/x.log"});
  record.host = "evil\nhost";
  const OmplLog log = OmplLogReader(ompl_benchmark_log(record, 0)).read();
  EXPECT_EQ(log.experiment, "line break");
  EXPECT_EQ(log.host, "evil host");
}

// The database opened with SQLite from its bytes.
class Database {
 public:
  explicit Database(const std::string& bytes) {
    EXPECT_EQ(sqlite3_open(":memory:", &db_), SQLITE_OK);
    auto* copy = static_cast<unsigned char*>(sqlite3_malloc64(bytes.size()));
    std::copy(bytes.begin(), bytes.end(), copy);
    EXPECT_EQ(sqlite3_deserialize(db_, "main", copy, static_cast<sqlite3_int64>(bytes.size()),
                                  static_cast<sqlite3_int64>(bytes.size()),
                                  SQLITE_DESERIALIZE_FREEONCLOSE | SQLITE_DESERIALIZE_READONLY),
              SQLITE_OK);
  }
  ~Database() { sqlite3_close(db_); }

  // Every row of a query, values as text ("NULL" for NULL).
  std::vector<std::vector<std::string>> rows(const std::string& sql) const {
    sqlite3_stmt* s = nullptr;
    std::vector<std::vector<std::string>> out;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) {
      ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db_);
      return out;
    }
    while (sqlite3_step(s) == SQLITE_ROW) {
      std::vector<std::string>& row = out.emplace_back();
      for (int c = 0; c < sqlite3_column_count(s); ++c) {
        const unsigned char* text = sqlite3_column_text(s, c);
        row.push_back(text ? reinterpret_cast<const char*>(text) : "NULL");
      }
    }
    sqlite3_finalize(s);
    return out;
  }
  std::set<std::string> columns(const std::string& table) const {
    std::set<std::string> names;
    for (const auto& row : rows("PRAGMA table_info(" + table + ")")) names.insert(row[1]);
    return names;
  }

 private:
  sqlite3* db_ = nullptr;
};

TEST(BenchmarkDatabase, HasOmplsSchemaAndEveryRun) {
  const BenchmarkRecord record = fake_record(small_grid(), {1, 1});
  const Database db(benchmark_database(record));
  std::set<std::string> tables;
  for (const auto& row : db.rows("SELECT name FROM sqlite_master WHERE type IN ('table', 'view')"))
    tables.insert(row[0]);
  for (const char* t : {"experiments", "plannerConfigs", "enums", "runs", "progress", "bestPlannerConfigsPerExperiment",
                        "bestPlannerConfigs"})
    EXPECT_TRUE(tables.count(t)) << t;
  EXPECT_EQ(db.columns("experiments"),
            (std::set<std::string>{"id", "name", "totaltime", "timelimit", "memorylimit", "runcount", "version",
                                   "hostname", "cpuinfo", "date", "seed", "setup"}));
  EXPECT_EQ(db.columns("plannerConfigs"), (std::set<std::string>{"id", "name", "settings"}));
  for (const char* c : {"id", "experimentid", "plannerid", "time", "solved", "status", "memory", "motion_duration",
                        "nodes", "charts", "gap", "goal_error", "check_passed", "seed"})
    EXPECT_TRUE(db.columns("runs").count(c)) << c;
  EXPECT_EQ(db.columns("progress"), (std::set<std::string>{"runid", "time", "nodes", "iterations"}));
  EXPECT_EQ(db.rows("SELECT COUNT(*) FROM enums WHERE name = 'status'")[0][0], "10");
  EXPECT_EQ(db.rows("SELECT description FROM enums WHERE name = 'status' AND value = 6")[0][0], "Exact solution");
  EXPECT_EQ(db.rows("SELECT name, version FROM experiments ORDER BY id"),
            (std::vector<std::vector<std::string>>{{"one", fmt::format("kinoatlas {}", library_version())},
                                                   {"two", fmt::format("kinoatlas {}", library_version())}}));
  EXPECT_EQ(db.rows("SELECT name FROM plannerConfigs ORDER BY id"),
            (std::vector<std::vector<std::string>>{{"atlas-rrt"}, {"ompl-kpiece"}}));
  // Every run, with its figures; a solved run's figures and NULL for the others'.
  const auto runs = db.rows(
      "SELECT experiments.name, plannerConfigs.name, runs.seed, solved, status, time, nodes, motion_duration FROM runs "
      "JOIN experiments ON experiments.id = experimentid JOIN plannerConfigs ON plannerConfigs.id = plannerid "
      "ORDER BY runs.id");
  ASSERT_EQ(runs.size(), 20u);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::size_t p = i / 10, k = i / 5 % 2;
    const BenchmarkRun expected = fake_run(i % 5 + 1, p, k);
    EXPECT_EQ(runs[i][0], p == 0 ? "one" : "two");
    EXPECT_EQ(runs[i][1], small_grid().planners[k]);
    EXPECT_EQ(runs[i][2], std::to_string(expected.seed));
    EXPECT_EQ(runs[i][3], expected.solved ? "1" : "0");
    EXPECT_EQ(runs[i][4], expected.solved ? "6" : "4");
    EXPECT_DOUBLE_EQ(std::stod(runs[i][5]), expected.stats.planning_time_s);
    EXPECT_EQ(runs[i][6], std::to_string(expected.stats.nodes));
    EXPECT_EQ(runs[i][7] == "NULL", !expected.solved);
  }
  EXPECT_EQ(db.rows("SELECT COUNT(*) FROM progress")[0][0], "20");  // 2 points x 10 atlas-rrt runs
  EXPECT_EQ(db.rows("SELECT COUNT(*) FROM bestPlannerConfigsPerExperiment")[0][0], "4");
}

// The table bench prints: per seed, solved and time (two decimals).
std::map<std::string, std::pair<std::string, double>> table_rows(const std::string& table) {
  std::map<std::string, std::pair<std::string, double>> rows;
  std::istringstream in(table);
  for (std::string l; std::getline(in, l);) {
    std::vector<std::string> cells;
    std::stringstream row(l);
    for (std::string cell; std::getline(row, cell, '|');) cells.push_back(cell);
    if (cells.size() < 5 || cells[1].find_first_not_of(" 0123456789") != std::string::npos) continue;
    rows[fmt::format("{}", std::stoul(cells[1]))] = {cells[2].substr(1, cells[2].size() - 2), std::stod(cells[4])};
  }
  return rows;
}

TEST(BenchmarkDatabase, AgreesWithTheTableOfARealBenchmark) {
  const std::string file = testing::source_path("problems/pendulum_swing_up.yaml");
  Problem problem = load_problem(file);
  problem.planner.max_nodes = 3000;  // some runs unsolved, the same ones everywhere
  const BenchmarkGrid grid{{file}, {"atlas-rrt"}, {1, 2, 3, 4}};
  const BenchmarkRecord record = run_benchmark_grid(grid, {problem}, {1, 1}, 2);
  const auto table = table_rows(record_tables(record));
  const Database db(benchmark_database(record));
  const auto runs = db.rows("SELECT runs.seed, solved, time FROM runs ORDER BY id");
  ASSERT_EQ(runs.size(), 4u);
  ASSERT_EQ(table.size(), 4u);
  for (const auto& run : runs) {
    const auto& [solved, time] = table.at(run[0]);
    EXPECT_EQ(solved, run[1] == "1" ? "yes" : "no") << run[0];
    EXPECT_NEAR(time, std::stod(run[2]), 0.0051) << run[0];
  }
}

#ifdef KINOATLAS_TEST_OMPL
// With one job the planners take turns seed by seed (a drift of the
// machine's speed meets both alike), and each planner's runs are the ones it
// makes alone.
TEST(BenchmarkGrid, OneJobRunsThePlannersInTurnSeedBySeed) {
  const std::string file = testing::source_path("problems/pendulum_swing_up.yaml");
  Problem problem = load_problem(file);
  problem.planner.max_nodes = 300;
  const BenchmarkGrid grid{{file}, {"atlas-rrt", "ompl-kpiece-ambient"}, {1, 2, 3}};
  std::vector<std::pair<std::string, std::uint64_t>> order;
  const BenchmarkRecord record = run_benchmark_grid(
      grid, {problem}, {1, 1}, 1, [&](const std::string&, const std::string& planner, const BenchmarkRun& r) {
        order.emplace_back(planner, r.seed);
      });
  const std::vector<std::pair<std::string, std::uint64_t>> turns = {{"atlas-rrt", 1}, {"ompl-kpiece-ambient", 1},
                                                                    {"atlas-rrt", 2}, {"ompl-kpiece-ambient", 2},
                                                                    {"atlas-rrt", 3}, {"ompl-kpiece-ambient", 3}};
  EXPECT_EQ(order, turns);
  const std::vector<BenchmarkRun> alone = run_benchmark(problem, {1, 2, 3}, 1, {}, PlannerKind::atlas_rrt);
  const std::vector<BenchmarkRun>& taken = record.experiments.at(0).planners.at(0).second;
  ASSERT_EQ(taken.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(taken[i].seed, alone[i].seed);
    EXPECT_EQ(taken[i].stats.nodes, alone[i].stats.nodes) << i;
    EXPECT_EQ(taken[i].solved, alone[i].solved) << i;
  }
}
#endif

}  // namespace
}  // namespace kinoatlas
