#include <kinoatlas/core/error.hpp>
#include <kinoatlas/benchmark/benchmark_grid.hpp>

#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <ctime>
#include <stdexcept>

namespace kinoatlas {

namespace {

// The whole text is one int.
bool whole_number(std::string_view text, int& value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

// The number of run (problem, planner, seed) in the grid.
std::size_t run_number(const BenchmarkGrid& grid, std::size_t problem, std::size_t planner, std::size_t seed) {
  return (problem * grid.planners.size() + planner) * grid.seeds.size() + seed;
}

bool in_shard(std::size_t run, BenchmarkShard shard) {
  return run % static_cast<std::size_t>(shard.count) == static_cast<std::size_t>(shard.index - 1);
}

}  // namespace

BenchmarkShard parse_shard(const std::string& text, const std::string& field) {
  const std::string_view view(text);
  const std::size_t slash = view.find('/');
  int index = 0, count = 0;
  const bool parsed = slash != std::string_view::npos && whole_number(view.substr(0, slash), index) &&
                      whole_number(view.substr(slash + 1), count);
  if (!parsed || index < 1 || index > count || count > kMaxBenchmarkShards)
    throw InputError("command line", 0, field,
                     fmt::format("'{}' is not a shard K/N with 1 <= K <= N <= {}", text, kMaxBenchmarkShards));
  return {index, count};
}

std::vector<std::uint64_t> shard_seeds(const BenchmarkGrid& grid, BenchmarkShard shard, std::size_t problem,
                                       std::size_t planner) {
  std::vector<std::uint64_t> seeds;
  for (std::size_t s = 0; s < grid.seeds.size(); ++s)
    if (in_shard(run_number(grid, problem, planner, s), shard)) seeds.push_back(grid.seeds[s]);
  return seeds;
}

BenchmarkExperiment experiment_of(const std::string& file, const Problem& problem) {
  BenchmarkExperiment e;
  e.problem = file;
  e.time_limit_s = problem.planner.time_limit;
  e.singularity_avoidance = problem.avoidance.enabled;
  e.margin = problem.avoidance.margin;
  e.goal_tolerance = problem.goal_tolerance;
  e.max_nodes = problem.planner.max_nodes;
  e.optimize = problem.planner.optimize;
  const VecX limits = effort_limits(problem.model);
  e.effort_limits.assign(limits.data(), limits.data() + limits.size());
  return e;
}

bool same_settings(const BenchmarkExperiment& a, const BenchmarkExperiment& b) {
  return a.problem == b.problem && a.time_limit_s == b.time_limit_s &&
         a.singularity_avoidance == b.singularity_avoidance && a.margin == b.margin &&
         a.goal_tolerance == b.goal_tolerance && a.max_nodes == b.max_nodes && a.effort_limits == b.effort_limits &&
         a.optimize == b.optimize;
}

std::size_t shard_run_count(const BenchmarkGrid& grid, BenchmarkShard shard) {
  const std::size_t runs = grid.problems.size() * grid.planners.size() * grid.seeds.size();
  const auto count = static_cast<std::size_t>(shard.count), index = static_cast<std::size_t>(shard.index);
  return runs / count + (runs % count >= index ? 1 : 0);
}

namespace {

std::string host_name() {
  std::array<char, 256> name{};
  if (gethostname(name.data(), name.size() - 1) != 0) return "unknown";
  return name.data();
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::array<char, 32> text{};
  std::strftime(text.data(), text.size(), "%Y-%m-%d %H:%M:%S", &utc);
  return text.data();
}

PlannerKind known_planner(const std::string& name) {
  PlannerKind kind;
  if (!parse_planner_kind(name, kind)) throw InputError("benchmark", 0, "planners", "unknown planner '" + name + "'");
  require_planner_available(kind);
  return kind;
}

}  // namespace

BenchmarkRecord run_benchmark_grid(
    const BenchmarkGrid& grid, const std::vector<Problem>& problems, BenchmarkShard shard, int jobs,
    const std::function<void(const std::string& problem, const std::string& planner, const BenchmarkRun&)>& on_run) {
  if (problems.size() != grid.problems.size())
    throw std::invalid_argument("run_benchmark_grid: one problem per grid.problems entry");
  std::vector<PlannerKind> kinds;
  for (const std::string& name : grid.planners) kinds.push_back(known_planner(name));
  BenchmarkRecord record{grid, shard, jobs, host_name(), utc_now(), 0.0, {}, {}, {}};
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t p = 0; p < problems.size(); ++p) {
    BenchmarkExperiment& e = record.experiments.emplace_back(experiment_of(grid.problems[p], problems[p]));
    std::vector<std::vector<std::uint64_t>> seeds;
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      seeds.push_back(shard_seeds(grid, shard, p, k));
      e.planners.emplace_back(grid.planners[k], std::vector<BenchmarkRun>{});
    }
    // planners[k] runs `these` seeds (in order) on `planner_jobs` threads.
    auto run = [&](std::size_t k, const std::vector<std::uint64_t>& these, int planner_jobs) {
      auto report = [&](const BenchmarkRun& r) {
        if (on_run) on_run(grid.problems[p], grid.planners[k], r);
      };
      for (BenchmarkRun& r : run_benchmark(problems[p], these, planner_jobs, report, kinds[k]))
        e.planners[k].second.push_back(std::move(r));
    };
    if (jobs > 1) {  // atlas-rrt's runs in parallel, then each other planner's one at a time
      for (std::size_t k = 0; k < kinds.size(); ++k) run(k, seeds[k], kinds[k] == PlannerKind::atlas_rrt ? jobs : 1);
      continue;
    }
    // One run at a time: seed by seed, every planner in turn, so that a
    // drift of the machine's speed during the benchmark meets all alike.
    for (std::size_t s = 0; s < grid.seeds.size(); ++s)
      for (std::size_t k = 0; k < kinds.size(); ++k)
        if (s < seeds[k].size()) run(k, {seeds[k][s]}, 1);
  }
  record.total_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return record;
}

namespace {

// Every record is a different shard of the first one's grid and settings.
void require_shards_of_one_grid(const std::vector<BenchmarkRecord>& shards, const std::vector<std::string>& sources) {
  const BenchmarkRecord& first = shards.front();
  std::vector<int> seen(static_cast<std::size_t>(first.shard.count), -1);
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const BenchmarkRecord& r = shards[i];
    auto fail = [&](const std::string& field, const std::string& problem) {
      throw InputError(sources[i], 0, field, problem + fmt::format(" (as in {})", sources.front()));
    };
    if (r.grid.problems != first.grid.problems) fail("grid.problems", "must be the same problems");
    if (r.grid.planners != first.grid.planners) fail("grid.planners", "must be the same planners");
    if (r.grid.seeds != first.grid.seeds) fail("grid.seeds", "must be the same seeds");
    if (r.shard.count != first.shard.count) fail("shard", fmt::format("must be one of {} shards", first.shard.count));
    int& other = seen[static_cast<std::size_t>(r.shard.index - 1)];
    if (other >= 0)
      throw InputError(sources[i], 0, "shard",
                       fmt::format("shard {}/{} is also {}", r.shard.index, r.shard.count, sources[other]));
    other = static_cast<int>(i);
    for (std::size_t e = 0; e < r.experiments.size(); ++e)
      if (!same_settings(r.experiments[e], first.experiments[e]))
        fail(fmt::format("experiments[{}]", e),
             "must have the same settings (time limit, singularity avoidance and margin, goal tolerance, node "
             "cap, effort limits)");
  }
  for (std::size_t k = 0; k < seen.size(); ++k)
    if (seen[k] < 0)
      throw InputError(sources.front(), 0, "shard",
                       fmt::format("shard {}/{} is missing from the merge", k + 1, seen.size()));
}

}  // namespace

BenchmarkRecord merge_shards(const std::vector<BenchmarkRecord>& shards, const std::vector<std::string>& sources) {
  if (shards.empty()) throw InputError("command line", 0, "merge", "no shard records to merge");
  require_shards_of_one_grid(shards, sources);
  const BenchmarkGrid& grid = shards.front().grid;
  std::vector<const BenchmarkRecord*> by_index(shards.size());
  for (const BenchmarkRecord& r : shards) by_index[static_cast<std::size_t>(r.shard.index - 1)] = &r;

  BenchmarkRecord merged = shards.front();
  merged.shard = {1, 1};
  merged.host.clear();
  merged.build.clear();
  merged.total_time_s = 0.0;
  auto add_distinct = [](std::string& list, const std::string& item, const char* separator) {
    if (list.find(item) == std::string::npos) list += (list.empty() ? "" : separator) + item;
  };
  for (const BenchmarkRecord* r : by_index) {
    add_distinct(merged.host, r->host, ",");
    add_distinct(merged.build, r->build, "; ");
    merged.started = std::min(merged.started, r->started);
    merged.total_time_s += r->total_time_s;
    merged.jobs = std::max(merged.jobs, r->jobs);
  }
  for (std::size_t e = 0; e < grid.problems.size(); ++e)
    for (std::size_t k = 0; k < grid.planners.size(); ++k) {
      // Each shard's runs of this cell in its seed order; taken back in turn.
      std::vector<std::size_t> next(shards.size(), 0);
      std::vector<BenchmarkRun>& runs = merged.experiments[e].planners[k].second;
      runs.clear();
      for (std::size_t s = 0; s < grid.seeds.size(); ++s) {
        const std::size_t shard = run_number(grid, e, k, s) % shards.size();
        const auto& from = by_index[shard]->experiments[e].planners[k].second;
        const std::string source = sources[static_cast<std::size_t>(by_index[shard] - shards.data())];
        if (next[shard] >= from.size() || from[next[shard]].seed != grid.seeds[s])
          throw InputError(
              source, 0, fmt::format("experiments[{}].planners[{}]", e, k),
              fmt::format("has no run of seed {} where shard {}/{} runs it", grid.seeds[s], shard + 1, shards.size()));
        runs.push_back(from[next[shard]++]);
      }
    }
  return merged;
}

std::string record_tables(const BenchmarkRecord& record, bool growth) {
  std::string out;
  const std::string processes =
      record.shard.count > 1 ? fmt::format(", shard {}/{}", record.shard.index, record.shard.count) : "";
  for (const BenchmarkExperiment& e : record.experiments) {
    for (const auto& [name, runs] : e.planners) {
      const int jobs = name == to_string(PlannerKind::atlas_rrt) ? record.jobs : 1;
      const int threads = runs.empty() ? 1 : runs.front().stats.threads;  // planner.threads, the same for all
      const std::string searches = threads > 1 ? fmt::format(", {} threads per run", threads) : "";
      const std::string title =
          fmt::format("{} ({}, singularity avoidance {}, {} job(s){}{}, time limit {} s)", e.problem, name,
                      e.singularity_avoidance ? "on" : "off", jobs, searches, processes, e.time_limit_s);
      out += benchmark_table(runs, title) + '\n';
      if (growth && name == to_string(PlannerKind::atlas_rrt))
        out += "#### How the cost grows (" + name + ")\n\n" + growth_table(runs) + '\n';
    }
    if (e.planners.size() > 1)
      out += "### Planners side by side (" + e.problem + ")\n\n" + planner_comparison_table(e.planners) + '\n';
  }
  return out;
}

}  // namespace kinoatlas
