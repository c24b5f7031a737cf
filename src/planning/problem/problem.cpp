#include <kinoatlas/planning/problem.hpp>

namespace kinoatlas {

const char* to_string(Objective objective) { return objective == Objective::time ? "time" : "effort"; }

bool parse_objective(const std::string& name, Objective& objective) {
  if (name == "time")
    objective = Objective::time;
  else if (name == "effort")
    objective = Objective::effort;
  else
    return false;
  return true;
}

Problem planning_problem(const Problem& problem) {
  Problem planning = problem;
  for (int a : planning.model.actuated) planning.model.joints[a].effort_limit *= 1.0 - problem.planner.effort_reserve;
  return planning;
}

std::uint64_t search_seed(std::uint64_t seed, int index) {
  if (index == 0) return seed;
  // SplitMix64's finaliser of the pair: well spread for neighbouring seeds.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(index);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return (z ^ (z >> 31)) >> 1;  // within the seeds' range, [0, 2^63)
}

}  // namespace kinoatlas
