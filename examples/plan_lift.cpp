// Uses the library directly: load the four-bar lift, plan it, check the plan
// independently and print what happened.
#include <kinoatlas/io/trajectory_file.hpp>
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/planner.hpp>
#include <kinoatlas/planning/problem_io.hpp>

#include <fmt/format.h>

int main(int argc, char** argv) {
  using namespace kinoatlas;
  try {
    const Problem problem = load_problem(argc > 1 ? argv[1] : "problems/four_bar_lift.yaml");
    const PlanResult result = plan(problem);
    if (!result.solved()) {
      fmt::print("not solved: {}\n", result.message);
      return 1;
    }
    const Trajectory& t = result.trajectory;
    fmt::print("solved in {:.2f} s: {} nodes, {} charts, a {:.2f} s motion in {} samples\n",
               result.stats.planning_time_s, result.stats.nodes, result.stats.charts, t.samples.back().t,
               t.samples.size());
    const CheckReport report = check_trajectory(problem, t);
    fmt::print("{}", format_report(report, problem));
    write_plan(result, "lift.json");
    return report.passed() ? 0 : 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  }
}
