#include <kinoatlas/core/output_file.hpp>
#include <kinoatlas/io/benchmark_file.hpp>

#include "json_fields.hpp"

namespace kinoatlas {

std::string benchmark_json(const std::string& problem, const PlannerRuns& planners) {
  nlohmann::json by_planner = nlohmann::json::object();
  for (const auto& [name, runs] : planners) {
    nlohmann::json out = nlohmann::json::array();
    for (const BenchmarkRun& r : runs)
      out.push_back({{"seed", r.seed}, {"solved", r.solved}, {"check_passed", r.check_passed},
                     {"crosses_singularity", r.crosses_singularity}, {"duration_s", r.duration},
                     {"junction_gap", r.junction_gap}, {"gap_before", r.gap_before},
                     {"gap_closed", r.gap_closed}, {"gap_closing_time_s", r.gap_closing_time_s},
                     {"stats", detail::stats_json(r.stats)}});
    by_planner[name] = std::move(out);
  }
  return nlohmann::json{{"problem", problem}, {"planners", by_planner}}.dump(
             1, ' ', false, nlohmann::json::error_handler_t::replace) + '\n';
}

void write_benchmark(const std::string& problem, const PlannerRuns& planners, const std::string& path) {
  write_file_atomically(path, benchmark_json(problem, planners));
}

}  // namespace kinoatlas
