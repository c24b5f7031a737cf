#include <kinoatlas/core/error.hpp>
#include <kinoatlas/planning/planner.hpp>

#include "planning/ompl/ompl_planner.hpp"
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

PlanResult plan(const Problem& full_problem, const PlanControl& control) {
  // Validated here although a problem file is validated as it is read: a
  // problem also comes from code, and the command line and Python change
  // a read one (their overrides, validated there to blame the option).
  // Validation costs a closure check and two clearance queries, nothing
  // beside a plan. The copy is the problem with the effort reserve taken
  // off, the one the search reads; check reads the full one.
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

void require_planner_settings(const Problem& problem, PlannerKind kind) {
  if (kind != PlannerKind::atlas_rrt && problem.planner.threads > 1)
    throw InputError(problem.source, 0, "planner.threads",
                     fmt::format("{} runs on one thread: planner.threads must be 1 (it is {})", to_string(kind),
                                 problem.planner.threads));
}

PlanResult plan_with(const Problem& problem, PlannerKind kind, const PlanControl& control) {
  require_planner_available(kind);
  require_planner_settings(problem, kind);
  if (kind == PlannerKind::atlas_rrt) return plan(problem, control);
#ifdef KINOATLAS_WITH_OMPL
  return detail::plan_with_ompl(problem, kind, control);
#else
  return {};
#endif
}

PlanResult detail::search(const Problem& problem, const PlanControl& control, Schedule schedule) {
  return detail::AtlasRrt(problem, schedule).solve(control);
}

}  // namespace kinoatlas