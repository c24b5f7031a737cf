// kinoatlas bench: planners over problems and seeds, one table; its shards
// and `bench merge` (docs/CLUSTER.md).
#include "build_info.hpp"
#include "cli_common.hpp"

#include <kinoatlas/benchmark/benchmark_database.hpp>
#include <kinoatlas/benchmark/benchmark_file.hpp>
#include <kinoatlas/benchmark/benchmark_summary.hpp>
#include <kinoatlas/benchmark/ompl_benchmark_log.hpp>

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

namespace kinoatlas::cli {

namespace {

struct BenchOptions {
  std::vector<std::string> problems;
  std::string seeds = "1-20", out, planners = "atlas-rrt", save, shard = "1/1", ompl_log, db;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::optional<double> time_limit, effort_limit, goal_tolerance, margin;
  std::optional<int> max_nodes, threads;
  std::optional<std::string> optimize;
  bool no_avoidance = false, growth = false;
};

struct MergeOptions {
  std::vector<std::string> dirs;
  std::string out, db, ompl_log, json;
};

struct SummaryOptions {
  std::vector<std::string> records;
  std::string out;
  bool growth = false;
};

// A word of a command line as a POSIX shell reads it back.
std::string shell_word(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                              "_-+=.,/:@%") == std::string::npos)
    return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// The command that makes these runs again, every option that shapes them
// spelled out (the outputs left out): what a record states it was made by.
std::string bench_command(const BenchOptions& o) {
  std::string command = "kinoatlas bench";
  for (const std::string& p : o.problems) command += ' ' + shell_word(p);
  command += fmt::format(" --seeds {} --planners {} --jobs {}", shell_word(o.seeds), shell_word(o.planners), o.jobs);
  auto add = [&](const char* option, const auto& value) {
    if (value) command += fmt::format(" {} {}", option, *value);
  };
  add("--time-limit", o.time_limit);
  add("--effort-limit", o.effort_limit);
  add("--goal-tolerance", o.goal_tolerance);
  add("--margin", o.margin);
  add("--max-nodes", o.max_nodes);
  add("--threads", o.threads);
  add("--optimize", o.optimize);
  if (o.shard != "1/1") command += " --shard " + shell_word(o.shard);
  if (o.no_avoidance) command += " --no-singularity-avoidance";
  if (o.growth) command += " --growth";
  return command;
}

// --planners a,b,c as names, in order.
std::vector<std::string> planner_list(const std::string& names) {
  std::vector<std::string> list;
  for (std::size_t at = 0; at <= names.size();) {
    const std::size_t comma = std::min(names.find(',', at), names.size());
    list.push_back(names.substr(at, comma - at));
    at = comma + 1;
  }
  return list;
}

std::string problem_name(const std::string& path) { return std::filesystem::path(path).stem().string(); }

std::string saved_plan_path(const std::string& dir, const std::string& problem, const std::string& planner,
                            std::uint64_t seed, bool optimized = false) {
  return fmt::format("{}/{}_{}_seed{}{}.json", dir, problem_name(problem), planner, seed,
                     optimized ? "_optimized" : "");
}

// The record beside the plans: DIR/bench.json, or DIR/bench_shard-K-of-N.json.
std::string saved_record_path(const std::string& dir, BenchmarkShard shard) {
  return shard.count == 1 ? dir + "/bench.json"
                          : fmt::format("{}/bench_shard-{}-of-{}.json", dir, shard.index, shard.count);
}

// The options that change the problem, applied and validated (naming the option).
void apply_overrides(Problem& problem, const BenchOptions& o) {
  OptionFields overrides;
  if (o.time_limit) {
    problem.planner.time_limit = *o.time_limit;
    overrides.emplace_back("planner.time_limit", "--time-limit");
  }
  if (o.effort_limit)
    for (int a : problem.model.actuated) problem.model.joints[a].effort_limit = *o.effort_limit;
  if (o.goal_tolerance) {
    problem.goal_tolerance = *o.goal_tolerance;
    overrides.emplace_back("goal_tolerance", "--goal-tolerance");
  }
  if (o.margin) {
    problem.avoidance.margin = *o.margin;
    // The margin also decides whether the states are outside it.
    overrides.insert(overrides.end(),
                     {{"singularity_avoidance.margin", "--margin"}, {"start.q", "--margin"}, {"goal.q", "--margin"}});
  }
  if (o.max_nodes) {
    problem.planner.max_nodes = *o.max_nodes;
    overrides.emplace_back("planner.max_nodes", "--max-nodes");
  }
  if (o.threads) {
    problem.planner.threads = *o.threads;
    overrides.emplace_back("planner.threads", "--threads");
  }
  if (o.optimize) {
    problem.planner.optimize = objective_option(*o.optimize, "--optimize");
    overrides.emplace_back("planner.optimize", "--optimize");
  }
  if (problem.planner.optimize && !optimizer_available())
    throw InputError(o.optimize ? "command line" : problem.source, 0, o.optimize ? "--optimize" : "planner.optimize",
                     "this build has no optimizer (Ipopt)");
  if (o.no_avoidance) problem.avoidance.enabled = false;
  validate_overrides(problem, overrides);
}

// Runs done, solved, elapsed and left, on one line of the terminal;
// nothing when stderr is not one (a log, a cluster's output file).
class Progress {
 public:
  explicit Progress(std::size_t total) : total_(total), terminal_(isatty(STDERR_FILENO) == 1) {}

  void run_done(const std::string& planner, const BenchmarkRun& r) {
    ++done_;
    solved_ += r.solved;
    if (!terminal_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double left = elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_);
    std::cerr << fmt::format("\r\033[K{} seed {}: {} in {:.2f} s{}\n", planner, r.seed,
                             r.solved ? "solved" : "not solved", r.stats.planning_time_s,
                             r.solved ? fmt::format(", {:.2f} s motion, check {}", r.duration,
                                                    r.check_passed ? "passed" : "FAILED")
                                      : "")
              << fmt::format("[{}/{} runs, {} solved, {:.0f} s elapsed, about {:.0f} s left]", done_, total_, solved_,
                             elapsed, left)
              << std::flush;
    if (done_ == total_) std::cerr << '\n';
  }

 private:
  std::size_t total_, done_ = 0, solved_ = 0;
  bool terminal_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// The files a record goes to: the JSON (named by `json_option`), the
// database, OMPL's logs.
std::vector<OutputPath> record_outputs(const char* json_option, const std::string& json, const std::string& db,
                                       const std::string& log, const BenchmarkRecord& shape) {
  std::vector<OutputPath> outputs;
  if (!json.empty()) outputs.push_back({json_option, json});
  if (!db.empty()) outputs.push_back({"--db", db});
  if (!log.empty())
    for (const std::string& path : ompl_log_paths(shape, log)) outputs.push_back({"--ompl-log", path});
  return outputs;
}

// Their texts, to be written together: all of them or none.
std::vector<OutputText> record_files(const BenchmarkRecord& record, const std::string& json, const std::string& db,
                                     const std::string& log) {
  std::vector<OutputText> files;
  if (!json.empty()) files.push_back({json, benchmark_json(record)});
  if (!db.empty()) files.push_back({db, benchmark_database(record)});
  if (!log.empty())
    for (OutputText& file : ompl_benchmark_log_files(record, log)) files.push_back(std::move(file));
  return files;
}

// A record with the grid's experiments and no runs: what the outputs' names depend on.
BenchmarkRecord record_shape(const BenchmarkGrid& grid) {
  BenchmarkRecord shape;
  for (const std::string& problem : grid.problems) shape.experiments.emplace_back().problem = problem;
  return shape;
}

void require_distinct_names(const std::vector<std::string>& problems) {
  for (std::size_t i = 0; i < problems.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (problem_name(problems[i]) == problem_name(problems[j]))
        throw InputError("command line", 0, "problem",
                         fmt::format("{} and {} have the same name; plans, logs and database rows are named "
                                     "by it",
                                     problems[j], problems[i]));
}

int run_bench(const BenchOptions& o) {
  if (o.problems.empty())
    throw InputError("command line", 0, "problem", "bench needs a problem file (or: bench merge DIR...)");
  const BenchmarkGrid grid{o.problems, planner_list(o.planners), parse_seeds(o.seeds, "--seeds")};
  const BenchmarkShard shard = parse_shard(o.shard, "--shard");
  require_distinct_names(grid.problems);
  for (const std::string& name : grid.planners) {
    const PlannerKind kind = planner_option(name, "--planners");
    if (o.threads && *o.threads > 1 && kind != PlannerKind::atlas_rrt)
      throw InputError("", 0, "--threads", name + " runs on one thread: --threads above 1 is for atlas-rrt only");
  }
  std::vector<Problem> problems;
  std::vector<std::string> inputs;
  for (const std::string& path : grid.problems) {
    problems.push_back(load_problem(path));
    apply_overrides(problems.back(), o);
    for (const std::string& input : problem_inputs(problems.back())) inputs.push_back(input);
  }
  std::vector<OutputPath> outputs = record_outputs("--out", o.out, o.db, o.ompl_log, record_shape(grid));
  if (!o.save.empty()) outputs.push_back({"--save", saved_record_path(o.save, shard)});
  require_writable_outputs(outputs, inputs);
  if (!o.db.empty()) require_replaceable_database(o.db);
  if (!o.save.empty())  // distinct by their names; each checked against the inputs alone
    for (const std::string& problem : grid.problems)
      for (const std::string& name : grid.planners)
        for (std::uint64_t seed : grid.seeds)
          for (bool optimized : {false, true})
            require_writable_outputs({{"--save", saved_plan_path(o.save, problem, name, seed, optimized)}}, inputs);

  Progress progress(shard_run_count(grid, shard));
  auto on_run = [&](const std::string& problem, const std::string& planner, const BenchmarkRun& r) {
    if (!o.save.empty() && r.solved) write_plan(r.plan, saved_plan_path(o.save, problem, planner, r.seed));
    if (!o.save.empty() && r.optimization && r.optimization->succeeded())
      write_optimization(*r.optimization, saved_plan_path(o.save, problem, planner, r.seed, true));
    progress.run_done(planner, r);
  };
  BenchmarkRecord record = run_benchmark_grid(grid, problems, shard, o.jobs, on_run);
  record.command = bench_command(o);
  record.build = build_description();
  std::cout << record_tables(record, o.growth);
  std::vector<OutputText> files = record_files(record, o.out, o.db, o.ompl_log);
  if (!o.save.empty()) files.push_back({saved_record_path(o.save, shard), benchmark_json(record)});
  write_files_atomically(files);
  return kExitOk;
}

int run_merge(const MergeOptions& o) {
  std::vector<BenchmarkRecord> shards;
  std::vector<std::string> sources;
  for (const std::string& dir : o.dirs) {
    std::vector<std::string> found;
    std::error_code error;
    for (std::filesystem::directory_iterator it(dir, error), end; !error && it != end; it.increment(error)) {
      const std::string name = it->path().filename().string();
      if (it->is_regular_file(error) && name.starts_with("bench") && name.ends_with(".json"))
        found.push_back(it->path().string());
    }
    if (error) throw InputError(dir, 0, "merge", "cannot read the directory (" + error.message() + ")");
    if (found.empty()) throw InputError(dir, 0, "merge", "no bench*.json record (bench --save DIR writes one)");
    std::sort(found.begin(), found.end());  // the order of a directory's entries is the system's
    for (const std::string& path : found) {
      shards.push_back(read_benchmark_file(path));
      sources.push_back(path);
    }
  }
  const BenchmarkRecord merged = merge_shards(shards, sources);
  std::vector<OutputPath> outputs = record_outputs("--json", o.json, o.db, o.ompl_log, merged);
  if (!o.out.empty()) outputs.push_back({"--out", o.out});
  require_writable_outputs(outputs, sources);
  if (!o.db.empty()) require_replaceable_database(o.db);
  const std::string tables = record_tables(merged);
  std::vector<OutputText> files = record_files(merged, o.json, o.db, o.ompl_log);
  if (o.out.empty())
    std::cout << tables;
  else
    files.push_back({o.out, tables});
  write_files_atomically(files);
  return kExitOk;
}

int run_summary(const SummaryOptions& o) {
  std::vector<BenchmarkRecord> records;
  for (const std::string& path : o.records) records.push_back(read_benchmark_file(path));
  const std::string tables = summary_table(records, o.records, o.growth);
  if (o.out.empty()) {
    std::cout << tables;
    return kExitOk;
  }
  require_writable_outputs({{"--out", o.out}}, o.records);
  write_files_atomically({{o.out, tables}});
  return kExitOk;
}

void add_summary(CLI::App& bench, SummaryOptions& o) {
  CLI::App* summary = bench.add_subcommand(
      "summary", "One Markdown table over bench records (--out JSON): a row per problem and effort limit.");
  summary->add_option("records", o.records, "Records of bench --out (kinoatlas.bench.v1), one row each")
      ->required()
      ->check(CLI::ExistingFile);
  summary->add_option("--out", o.out, "Write the Markdown here (default: print it)");
  summary->add_flag("--growth", o.growth, "Also the growth table of each record's atlas-rrt runs (bench --growth)");
}

void add_merge(CLI::App& bench, MergeOptions& o) {
  CLI::App* merge =
      bench.add_subcommand("merge", "Merge the records of bench --shard runs into one table and database.");
  merge->add_option("dirs", o.dirs, "Directories of bench --save DIR (each with its bench*.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  merge->add_option("--out", o.out, "Write the Markdown tables here (default: print them)");
  merge->add_option("--db", o.db, "Also write the SQLite database in OMPL's schema (Planner Arena)");
  merge->add_option("--ompl-log", o.ompl_log, "Also write OMPL's benchmark log (one per problem)");
  merge->add_option("--json", o.json, "Also write the merged record (kinoatlas.bench.v1)");
}

}  // namespace

Command add_bench(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  auto m = std::make_shared<MergeOptions>();
  auto s = std::make_shared<SummaryOptions>();
  CLI::App* sub = app.add_subcommand("bench", "Run planners over problems and seeds and print one table.");
  sub->add_option("problem", o->problems, "Problem files (YAML)");
  sub->add_option("--seeds", o->seeds, "Seeds: a range 1-20, a list 1,4,7, or both (default 1-20)");
  sub->add_option("--planners", o->planners,
                  "Comma-separated planners to compare on the same seeds (default atlas-rrt): " + planner_kind_names());
  sub->add_option("--jobs", o->jobs, "Runs in parallel, 1 to 64 (default: the number of cores)")
      ->check(whole_number_in(1, kMaxBenchmarkJobs));
  sub->add_option("--time-limit", o->time_limit, "Wall-time limit per run in seconds, (0, 1e6]")
      ->check(positive_up_to(1e6));
  sub->add_option("--shard", o->shard, "Run the K-th of N disjoint shares of the runs, K/N (default 1/1)");
  sub->add_option("--out", o->out, "Also write the record as JSON (kinoatlas.bench.v1)");
  sub->add_option("--db", o->db, "Also write an SQLite database in OMPL's schema (Planner Arena)");
  sub->add_option("--ompl-log", o->ompl_log, "Also write OMPL's benchmark log (one per problem)");
  sub->add_option("--save", o->save,
                  "Also write every plan to DIR/PROBLEM_PLANNER_seedN.json and the record to DIR/bench*.json "
                  "(DIR must exist)")
      ->check(CLI::ExistingDirectory);
  sub->add_flag("--no-singularity-avoidance", o->no_avoidance, "Plan without singularity avoidance");
  sub->add_option("--effort-limit", o->effort_limit, "Override every actuator's effort limit (a harder task), (0, 1e6]")
      ->check(positive_up_to(1e6));
  sub->add_option("--goal-tolerance", o->goal_tolerance, "Override the goal tolerance (metric units), (0, 1000]")
      ->check(positive_up_to(1e3));
  sub->add_option("--margin", o->margin, "Override the singularity margin, [1e-6, 1000]")->check(number_in(1e-6, 1e3));
  sub->add_option("--threads", o->threads,
                  fmt::format("Threads per atlas-rrt run (planner.threads), 1 to {}: 2 grow a search's two "
                              "trees at once, more race several searches; a run then takes this many cores "
                              "besides --jobs",
                              kMaxPlannerThreads))
      ->check(whole_number_in(1, kMaxPlannerThreads));
  sub->add_option("--max-nodes", o->max_nodes, "Cap on the nodes of both trees together, 2 to 1e8")
      ->check(whole_number_in(2, 100000000));
  sub->add_option("--optimize", o->optimize,
                  "Optimize every plan too, time or effort, within its --time-limit, as plan --optimize does; "
                  "the table gives both durations (default: each problem's planner.optimize; none)");
  sub->add_flag("--growth", o->growth, "Also print how the time per iteration and the heap grow with the trees");
  add_merge(*sub, *m);
  add_summary(*sub, *s);
  CLI::App* merge = sub->get_subcommand("merge");
  CLI::App* summary = sub->get_subcommand("summary");
  return {sub, [o, m, s, merge, summary] {
            if (summary->parsed()) return run_summary(*s);
            return merge->parsed() ? run_merge(*m) : run_bench(*o);
          }};
}

}  // namespace kinoatlas::cli
