// Plans a problem through the installed package and checks the plan: the
// smallest program a user of the library writes.
#include <kinoatlas/kinoatlas.hpp>

#include <iostream>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  try {
    const kinoatlas::Problem problem = kinoatlas::load_problem(argv[1]);
    const kinoatlas::PlanResult result = kinoatlas::plan(problem);
    if (!result.solved()) return 1;
    const kinoatlas::CheckReport report = kinoatlas::check_trajectory(problem, result.trajectory);
    std::cout << "consumer: " << result.stats.nodes << " nodes, " << result.trajectory.duration() << " s motion, check "
              << (report.passed() ? "passed" : "failed") << '\n';
    return report.passed() ? 0 : 1;
  } catch (const kinoatlas::InputError& e) {
    std::cerr << e.what() << '\n';
    return 2;
  }
}
