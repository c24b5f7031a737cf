#include <kinoatlas/core/version.hpp>
#include <kinoatlas/benchmark/ompl_benchmark_log.hpp>

#include "ompl_properties.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

namespace kinoatlas {

namespace {

using detail::PropertyValue;

std::string header(const BenchmarkRecord& record, const BenchmarkExperiment& e) {
  std::size_t runs = 0;
  for (const auto& planner : e.planners) runs = std::max(runs, planner.second.size());
  std::string out = fmt::format("kinoatlas version {}\nExperiment {}\n", library_version(), detail::experiment_name(e));
  out += fmt::format("Running on {}\nStarting at {}\n", detail::one_line(record.host), record.started);
  out += "<<<|\n" + detail::experiment_setup(record, e) + "|>>>\n<<<|\n|>>>\n";  // the machine: not recorded
  out += fmt::format("{} is the random seed\n", record.grid.seeds.empty() ? 0 : record.grid.seeds.front());
  out += fmt::format("{} seconds per run\n0 MB per run\n{} runs per planner\n", e.time_limit_s, runs);
  out += fmt::format("{} seconds spent to collect the data\n", record.total_time_s);
  out += "1 enum type\nstatus";
  for (const char* name : detail::kOmplStatusNames) out += fmt::format("|{}", name);
  return out + '\n';
}

std::string progress_block(const std::vector<BenchmarkRun>& runs) {
  const auto& properties = detail::progress_properties();
  std::string out = fmt::format("{} progress properties for each run\n", properties.size());
  for (const auto& p : properties) out += fmt::format("{} {}\n", p.name, p.type);
  out += fmt::format("{} runs config\n", runs.size());
  for (const BenchmarkRun& r : runs) {
    for (const GrowthPoint& g : r.stats.growth) {
      for (const auto& p : properties) out += detail::property_text(p.value(g)) + ',';
      out += ';';
    }
    out += '\n';
  }
  return out;
}

std::string planner_block(const BenchmarkExperiment& e, const std::string& name,
                          const std::vector<BenchmarkRun>& runs) {
  const std::vector<std::string> common = detail::common_properties(e);
  std::string out = fmt::format("{}\n{} common properties\n", name, common.size());
  for (const std::string& line : common) out += line + '\n';
  const auto& properties = detail::run_properties();
  out += fmt::format("{} properties for each run\n", properties.size());
  for (const auto& p : properties) out += fmt::format("{} {}\n", p.name, p.type);
  out += fmt::format("{} runs\n", runs.size());
  for (const BenchmarkRun& r : runs) {
    for (const auto& p : properties) out += detail::property_text(p.value(r)) + "; ";
    out += '\n';
  }
  if (detail::has_progress(runs)) out += progress_block(runs);
  return out + ".\n";
}

}  // namespace

std::string ompl_benchmark_log(const BenchmarkRecord& record, std::size_t experiment) {
  const BenchmarkExperiment& e = record.experiments.at(experiment);
  std::string out = header(record, e);
  out += fmt::format("{} planners\n", e.planners.size());
  for (const auto& [name, runs] : e.planners) out += planner_block(e, name, runs);
  return out;
}

std::vector<std::string> ompl_log_paths(const BenchmarkRecord& record, const std::string& path) {
  if (record.experiments.size() == 1) return {path};
  const std::filesystem::path p(path);
  std::vector<std::string> paths;
  for (const BenchmarkExperiment& e : record.experiments) {
    std::filesystem::path one = p;
    one.replace_filename(p.stem().string() + "_" + detail::experiment_name(e) + p.extension().string());
    paths.push_back(one.string());
  }
  return paths;
}

std::vector<OutputText> ompl_benchmark_log_files(const BenchmarkRecord& record, const std::string& path) {
  const std::vector<std::string> paths = ompl_log_paths(record, path);
  std::vector<OutputText> files;
  for (std::size_t e = 0; e < paths.size(); ++e) files.push_back({paths[e], ompl_benchmark_log(record, e)});
  return files;
}

}  // namespace kinoatlas
