#include <kinoatlas/core/output_file.hpp>
#include <kinoatlas/benchmark/benchmark_file.hpp>

#include "core/input_text.hpp"
#include "io/json_fields.hpp"

#include <fmt/format.h>

#include <cmath>

namespace kinoatlas {

using nlohmann::json;

namespace {

json run_json(const BenchmarkRun& r) {
  json j = {{"seed", r.seed},
            {"status", to_string(r.status)},
            {"solved", r.solved},
            {"check_passed", r.check_passed},
            {"crosses_singularity", r.crosses_singularity},
            {"duration_s", r.duration},
            {"junction_gap", r.junction_gap},
            {"gap_before", r.gap_before},
            {"gap_closed", r.gap_closed},
            {"gap_closing_time_s", r.gap_closing_time_s},
            {"goal_error", r.goal_error ? json(*r.goal_error) : json(nullptr)},
            {"stats", detail::stats_json(r.stats)}};
  if (r.optimization_attempted())
    j["optimization"] = {{"duration_s", r.optimized_duration ? json(*r.optimized_duration) : json(nullptr)},
                         {"time_s", r.optimization_time_s},
                         {"check_passed", r.optimized_check_passed},
                         {"message", r.optimization_message}};
  return j;
}

json experiment_json(const BenchmarkExperiment& e) {
  json planners = json::array();
  for (const auto& [name, runs] : e.planners) {
    json out = json::array();
    for (const BenchmarkRun& r : runs) out.push_back(run_json(r));
    planners.push_back({{"planner", name}, {"runs", std::move(out)}});
  }
  return {{"problem", e.problem},
          {"time_limit_s", e.time_limit_s},
          {"singularity_avoidance", e.singularity_avoidance},
          {"margin", e.margin},
          {"goal_tolerance", e.goal_tolerance},
          {"max_nodes", e.max_nodes},
          {"effort_limits", e.effort_limits},
          {"optimize", e.optimize ? json(to_string(*e.optimize)) : json(nullptr)},
          {"planners", std::move(planners)}};
}

}  // namespace

std::string benchmark_json(const BenchmarkRecord& record) {
  json experiments = json::array();
  for (const BenchmarkExperiment& e : record.experiments) experiments.push_back(experiment_json(e));
  const json doc = {
      {"format", kBenchmarkFormat},
      {"grid", {{"problems", record.grid.problems}, {"planners", record.grid.planners}, {"seeds", record.grid.seeds}}},
      {"shard", {{"index", record.shard.index}, {"count", record.shard.count}}},
      {"jobs", record.jobs},
      {"host", record.host},
      {"started", record.started},
      {"total_time_s", record.total_time_s},
      {"build", record.build},
      {"command", record.command},
      {"experiments", std::move(experiments)}};
  return doc.dump(1, ' ', false, json::error_handler_t::replace) + '\n';
}

void write_benchmark(const BenchmarkRecord& record, const std::string& path) {
  write_file_atomically(path, benchmark_json(record));
}

namespace {

// What a record's numbers may be: medians and sums of them stay finite.
constexpr double kMaxRecordValue = 1e12;

class BenchmarkReader {
 public:
  BenchmarkReader(const json& doc, const std::string& name) : doc_(doc), in_(name) {}

  BenchmarkRecord read() const {
    if (!doc_.is_object() || !doc_.contains("format") || doc_["format"] != kBenchmarkFormat)
      in_.fail("format", fmt::format("not a {} file", kBenchmarkFormat));
    BenchmarkRecord r;
    read_grid(r);
    r.jobs = in_.integer(doc_, "jobs", "jobs");
    r.host = line(doc_, "host");
    r.started = in_.text(doc_, "started", "started");
    r.total_time_s = figure(doc_, "total_time_s", "total_time_s");
    if (doc_.contains("build")) r.build = line(doc_, "build");
    if (doc_.contains("command")) r.command = line(doc_, "command");
    const json& experiments = in_.array(doc_, "experiments", "experiments");
    if (experiments.size() != r.grid.problems.size())
      in_.fail("experiments", fmt::format("expected one per problem of the grid ({})", r.grid.problems.size()));
    for (std::size_t e = 0; e < experiments.size(); ++e) r.experiments.push_back(read_experiment(r, e, experiments[e]));
    return r;
  }

 private:
  void read_grid(BenchmarkRecord& r) const {
    const json& grid = doc_.contains("grid") ? doc_["grid"] : json();
    r.grid.problems = in_.names(grid, "problems", "grid.problems");
    r.grid.planners = in_.names(grid, "planners", "grid.planners");
    for (const json& seed : in_.array(grid, "seeds", "grid.seeds")) {
      if (!seed.is_number_unsigned()) in_.fail("grid.seeds", "expected non-negative whole numbers");
      r.grid.seeds.push_back(seed.get<std::uint64_t>());
    }
    const json& shard = doc_.contains("shard") ? doc_["shard"] : json();
    r.shard = {in_.integer(shard, "index", "shard.index"), in_.integer(shard, "count", "shard.count")};
    if (r.shard.count < 1 || r.shard.count > kMaxBenchmarkShards || r.shard.index < 1 || r.shard.index > r.shard.count)
      in_.fail("shard", fmt::format("expected 1 <= index <= count <= {}", kMaxBenchmarkShards));
  }

  BenchmarkExperiment read_experiment(const BenchmarkRecord& r, std::size_t e, const json& j) const {
    const std::string at = fmt::format("experiments[{}]", e);
    BenchmarkExperiment out;
    out.problem = in_.text(j, "problem", at + ".problem");
    if (out.problem != r.grid.problems[e]) in_.fail(at + ".problem", "must be the grid's problem of this place");
    out.time_limit_s = in_.number(j, "time_limit_s", at + ".time_limit_s");
    out.singularity_avoidance = in_.boolean(j, "singularity_avoidance", at + ".singularity_avoidance");
    out.margin = in_.number(j, "margin", at + ".margin");
    out.goal_tolerance = in_.number(j, "goal_tolerance", at + ".goal_tolerance");
    out.max_nodes = in_.integer(j, "max_nodes", at + ".max_nodes");
    const json& limits = in_.array(j, "effort_limits", at + ".effort_limits");
    const VecX read_limits = in_.vector(j, "effort_limits", at + ".effort_limits", limits.size());
    out.effort_limits.assign(read_limits.data(), read_limits.data() + read_limits.size());
    if (j.contains("optimize") && !j["optimize"].is_null()) {
      Objective objective;
      if (!parse_objective(in_.text(j, "optimize", at + ".optimize"), objective))
        in_.fail(at + ".optimize", "expected time or effort");
      out.optimize = objective;
    }
    const json& planners = in_.array(j, "planners", at + ".planners");
    if (planners.size() != r.grid.planners.size()) in_.fail(at + ".planners", "expected one per planner of the grid");
    for (std::size_t k = 0; k < planners.size(); ++k) {
      const std::string pat = fmt::format("{}.planners[{}]", at, k);
      const std::string name = in_.text(planners[k], "planner", pat + ".planner");
      if (name != r.grid.planners[k]) in_.fail(pat + ".planner", "must be the grid's planner of this place");
      const json& runs = in_.array(planners[k], "runs", pat + ".runs");
      const std::vector<std::uint64_t> seeds = shard_seeds(r.grid, r.shard, e, k);
      if (runs.size() != seeds.size())
        in_.fail(pat + ".runs",
                 fmt::format("expected the {} runs of shard {}/{}", seeds.size(), r.shard.index, r.shard.count));
      std::vector<BenchmarkRun> read;
      for (std::size_t i = 0; i < runs.size(); ++i) {
        read.push_back(read_run(runs[i], fmt::format("{}.runs[{}]", pat, i)));
        if (read.back().seed != seeds[i]) in_.fail(fmt::format("{}.runs[{}].seed", pat, i), "not the shard's seed");
      }
      out.planners.emplace_back(name, std::move(read));
    }
    return out;
  }

  BenchmarkRun read_run(const json& j, const std::string& at) const {
    BenchmarkRun run;
    run.seed = in_.unsigned_integer(j, "seed", at + ".seed");
    run.status = read_status(in_.text(j, "status", at + ".status"), at + ".status");
    run.solved = in_.boolean(j, "solved", at + ".solved");
    if (run.solved != (run.status == PlanStatus::solved)) in_.fail(at + ".solved", "does not match the status");
    run.check_passed = in_.boolean(j, "check_passed", at + ".check_passed");
    run.crosses_singularity = in_.boolean(j, "crosses_singularity", at + ".crosses_singularity");
    run.duration = figure(j, "duration_s", at + ".duration_s");
    run.junction_gap = figure(j, "junction_gap", at + ".junction_gap");
    run.gap_before = figure(j, "gap_before", at + ".gap_before");
    run.gap_closed = in_.boolean(j, "gap_closed", at + ".gap_closed");
    run.gap_closing_time_s = figure(j, "gap_closing_time_s", at + ".gap_closing_time_s");
    if (j.contains("goal_error") && !j["goal_error"].is_null())
      run.goal_error = figure(j, "goal_error", at + ".goal_error");
    if (j.contains("optimization")) read_optimization(j["optimization"], at + ".optimization", run);
    if (!j.contains("stats") || !j["stats"].is_object()) in_.fail(at + ".stats", "expected an object");
    run.stats = detail::read_stats_json(in_, j["stats"], at + ".stats");
    const PlannerStats& s = run.stats;
    for (const auto& [value, key] : {std::pair{s.planning_time_s, "planning_time_s"},
                                     {s.cpu_time_s, "cpu_time_s"},
                                     {s.best_gap, "best_gap"},
                                     {s.nearest_time_s, "nearest_time_s"},
                                     {s.heap_bytes, "heap_bytes"}})
      bounded(value, at + ".stats." + key);
    for (std::size_t i = 0; i < s.growth.size(); ++i)
      for (double value : {s.growth[i].time_s, s.growth[i].nearest_time_s, s.growth[i].heap_bytes})
        bounded(value, fmt::format("{}.stats.growth[{}]", at, i));
    return run;
  }

  void read_optimization(const json& j, const std::string& at, BenchmarkRun& run) const {
    if (!j.is_object()) in_.fail(at, "expected an object");
    if (j.contains("duration_s") && !j["duration_s"].is_null())
      run.optimized_duration = figure(j, "duration_s", at + ".duration_s");
    run.optimization_time_s = figure(j, "time_s", at + ".time_s");
    run.optimized_check_passed = in_.boolean(j, "check_passed", at + ".check_passed");
    if (j.contains("message")) run.optimization_message = line(j, "message", at + ".message");
  }

  // A line of text that tables print: no control characters.
  std::string line(const json& obj, const char* key) const { return line(obj, key, key); }
  std::string line(const json& obj, const char* key, const std::string& field) const {
    std::string text = in_.text(obj, key, field);
    if (const int c = detail::first_control_character(text); c >= 0)
      in_.fail(field, fmt::format("contains the control character U+{:04X}", c));
    return text;
  }

  // Durations, gaps and times: at least 0.
  double figure(const json& obj, const char* key, const std::string& field) const {
    const double value = bounded(in_.number(obj, key, field), field);
    if (value < 0.0) in_.fail(field, "must be at least 0");
    return value;
  }
  double bounded(double value, const std::string& field) const {
    if (std::abs(value) > kMaxRecordValue) in_.fail(field, fmt::format("must be within +-{:g}", kMaxRecordValue));
    return value;
  }

  PlanStatus read_status(const std::string& text, const std::string& field) const {
    for (PlanStatus s :
         {PlanStatus::solved, PlanStatus::limit_reached, PlanStatus::no_solution_exists, PlanStatus::cancelled})
      if (text == to_string(s)) return s;
    in_.fail(field, fmt::format("unknown status '{}'", text));
  }

  const json& doc_;
  detail::JsonFields in_;
};

}  // namespace

BenchmarkRecord parse_benchmark(const std::string& text, const std::string& name) {
  return BenchmarkReader(detail::parse_json_text(text, name), name).read();
}

BenchmarkRecord read_benchmark_file(const std::string& path) {
  return parse_benchmark(detail::read_input_file(path), path);
}

}  // namespace kinoatlas
