#include <kinoatlas/planning/planner.hpp>

#include "planning/search/atlas_rrt.hpp"
#include "planning/search/search_race.hpp"
#include "planning/search/search_schedule.hpp"

#include <fmt/format.h>

#include <exception>
#include <stop_token>
#include <thread>
#include <vector>

namespace kinoatlas {

namespace {

// How planner.threads are spent (search_count): a search with two trees
// takes two threads, one per tree (the paired schedule), and an odd one
// left runs a search of its own; a search with one tree takes one. Several
// searches race, each with its own seed (search_race.hpp). Search 0 runs on
// the calling thread and is the only one that reports progress (so a
// callback that needs the caller's thread, as Python's signal check does,
// still works); a cancel, from outside or from that callback, stops them all.
PlanResult race_searches(const Problem& problem, const PlanControl& control) {
  const int threads = problem.planner.threads;
  const int n = search_count(problem.planner);
  const int paired = problem.planner.bidirectional ? threads / 2 : 0;
  const auto schedule = [&](int k) { return k < paired ? detail::Schedule::paired : detail::Schedule::alternating; };
  if (n == 1) {
    PlanResult result = detail::AtlasRrt(problem, schedule(0)).solve(control);
    result.stats.threads = threads;
    return result;
  }
  detail::SearchRace race(n);
  std::stop_source stop_all;
  std::stop_callback forward(control.stop, [&] { stop_all.request_stop(); });
  std::vector<PlanResult> results(n);
  std::vector<std::exception_ptr> errors(n);
  const auto run = [&](int k) {
    try {
      Problem own = problem;
      own.planner.seed = search_seed(problem.planner.seed, k);
      PlanControl own_control;
      own_control.stop = stop_all.get_token();
      if (k == 0) {
        own_control.progress = control.progress;
        own_control.progress_interval = control.progress_interval;
      }
      results[k] = detail::AtlasRrt(own, schedule(k)).solve(own_control, &race, k);
      if (results[k].status == PlanStatus::cancelled) stop_all.request_stop();
    } catch (...) {
      errors[k] = std::current_exception();
      stop_all.request_stop();
    }
  };
  {
    std::vector<std::jthread> threads;
    for (int k = 1; k < n; ++k) threads.emplace_back(run, k);
    run(0);
  }  // joined
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  const int winner = race.winner();
  PlanResult result = std::move(results[winner >= 0 ? winner : 0]);
  result.stats.seed = problem.planner.seed;
  result.stats.threads = threads;
  return result;
}

}  // namespace

int search_count(const PlannerSettings& settings) {
  return settings.bidirectional ? settings.threads / 2 + settings.threads % 2 : settings.threads;
}

std::uint64_t search_seed(std::uint64_t seed, int index) {
  if (index == 0) return seed;
  // SplitMix64's finaliser of the pair: well spread for neighbouring seeds.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(index);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return (z ^ (z >> 31)) >> 1;  // within the seeds' range, [0, 2^63)
}

PlanResult plan(const Problem& full_problem, const PlanControl& control) {
  validate_problem(full_problem);
  const Problem problem = planning_problem(full_problem);
  if (problem.avoidance.enabled) {
    // b det(Phi_r) = 1 has two sheets, one per sign of det: no motion on X
    // joins states on different sheets.
    DynamicsData data(problem.model);
    const double start_det = singularity_function(problem.model, problem.start_q, data);
    const double goal_det = singularity_function(problem.model, problem.goal_q, data);
    if ((start_det > 0) != (goal_det > 0))
      return unsolved_result(problem.model, PlanStatus::no_solution_exists,
                             fmt::format("start and goal have opposite signs of det(Phi_r) ({:+.4f} and "
                                         "{:+.4f}): no singularity-free trajectory joins them",
                                         start_det, goal_det),
                             PlannerKind::atlas_rrt, true, problem.planner.seed);
  }
  // Gap closing is part of the search (AtlasRrt::solve): its time counts,
  // and the time limit holds for both together.
  if (problem.planner.threads > 1) return race_searches(problem, control);
  return detail::AtlasRrt(problem, detail::Schedule::alternating).solve(control);
}

PlanResult detail::search(const Problem& problem, const PlanControl& control, Schedule schedule) {
  return detail::AtlasRrt(problem, schedule).solve(control);
}

}  // namespace kinoatlas