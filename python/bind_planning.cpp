// Problems, plan and optimize (GIL released, Ctrl-C stops them) and check.
#include "arrays.hpp"
#include "bindings.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/io/trajectory_file.hpp>
#include <kinoatlas/optimization/optimize.hpp>
#include <kinoatlas/optimization/plan_and_optimize.hpp>
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/planner.hpp>
#include <kinoatlas/planning/problem_io.hpp>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <stop_token>
#include <string>
#include <thread>

namespace py = pybind11;

namespace kinoatlas::python {

namespace {

// A read-write attribute for one setting deep inside the Problem; the
// ranges are checked where the problem is used (validate_problem).
template <typename T>
void setting(py::class_<Problem>& c, const char* name, T& (*field)(Problem&), const char* doc) {
  c.def_property(
      name, [field](Problem& p) { return field(p); }, [field](Problem& p, T value) { field(p) = value; }, doc);
}

void bind_problem(py::module_& m) {
  py::class_<Problem> c(m, "Problem", "A planning task: model, work cell, start and goal, settings.");
  c.def_readonly("source", &Problem::source)
      .def_readonly("model", &Problem::model)
      .def_property_readonly("start_q", [](const Problem& p) { return p.start_q; })
      .def_property_readonly("start_v", [](const Problem& p) { return p.start_v; })
      .def_property_readonly("goal_q", [](const Problem& p) { return p.goal_q; })
      .def_property_readonly("goal_v", [](const Problem& p) { return p.goal_v; })
      .def_property_readonly("obstacles", [](const Problem& p) {
        std::vector<std::string> names;
        for (const Obstacle& o : p.obstacles) names.push_back(o.name);
        return names;
      });
  setting<std::uint64_t>(
      c, "seed", [](Problem& p) -> std::uint64_t& { return p.planner.seed; }, "planner.seed");
  setting<double>(
      c, "time_limit", [](Problem& p) -> double& { return p.planner.time_limit; }, "planner.time_limit, s");
  setting<int>(
      c, "max_nodes", [](Problem& p) -> int& { return p.planner.max_nodes; }, "planner.max_nodes");
  setting<int>(
      c, "threads", [](Problem& p) -> int& { return p.planner.threads; },
      "planner.threads, threads for one plan (2: a tree on each; more: several searches race)");
  setting<double>(
      c, "action_time", [](Problem& p) -> double& { return p.planner.action_time; }, "planner.action_time, s");
  setting<int>(
      c, "simulated_actions", [](Problem& p) -> int& { return p.planner.simulated_actions; },
      "planner.simulated_actions: steered candidates simulated per extension, 0 all");
  setting<bool>(
      c, "always_extend", [](Problem& p) -> bool& { return p.planner.always_extend; },
      "planner.always_extend: an extension coming no closer still adds its action's end state");
  setting<double>(
      c, "effort_reserve", [](Problem& p) -> double& { return p.planner.effort_reserve; },
      "planner.effort_reserve, share of every effort limit left unused");
  setting<double>(
      c, "goal_bias", [](Problem& p) -> double& { return p.planner.goal_bias; }, "planner.goal_bias");
  setting<double>(
      c, "connect_bias", [](Problem& p) -> double& { return p.planner.connect_bias; }, "planner.connect_bias");
  setting<bool>(
      c, "bidirectional", [](Problem& p) -> bool& { return p.planner.bidirectional; }, "planner.bidirectional");
  setting<bool>(
      c, "close_gap", [](Problem& p) -> bool& { return p.planner.close_gap; }, "planner.close_gap");
  setting<double>(
      c, "step", [](Problem& p) -> double& { return p.planner.integration.step; }, "planner.step, s");
  setting<double>(
      c, "goal_tolerance", [](Problem& p) -> double& { return p.goal_tolerance; }, "goal.tolerance (metric)");
  setting<bool>(
      c, "singularity_avoidance", [](Problem& p) -> bool& { return p.avoidance.enabled; },
      "singularity_avoidance.enabled");
  setting<double>(
      c, "margin", [](Problem& p) -> double& { return p.avoidance.margin; },
      "singularity_avoidance.margin: |det(Phi_r)| kept above it");
  setting<double>(
      c, "clearance", [](Problem& p) -> double& { return p.collisions.clearance; }, "collisions.clearance, m");
  c.def("validate", &validate_problem, "Checks every setting's range (InputError naming the field).");
  m.def("load_problem", &load_problem, py::arg("path"), py::call_guard<py::gil_scoped_release>(),
        "Reads a problem file (YAML, docs/PROBLEM_FORMAT.md) and its model.");
  m.def("parse_problem", &parse_problem, py::arg("text"), py::arg("name") = "<string>", py::arg("base_directory") = ".",
        "A problem from YAML text; its model path is relative to base_directory.");
}

// Plans running with the GIL released, and the stop every plan listens to
// at interpreter exit. Python runs its atexit functions before it finalises,
// while threads may still take the GIL; a plan in a daemon thread that
// took it after finalisation began would kill the process. So at exit the
// running plans are stopped and awaited (they stop within about 0.1 s).
std::atomic<int> running_plans{0};
std::stop_source exit_stop;
constexpr auto kExitWait = std::chrono::seconds(10);  // a bound, should a plan not stop

void stop_plans_at_exit() {
  exit_stop.request_stop();
  py::gil_scoped_release release;  // the plans' threads take the GIL to return
  const auto until = std::chrono::steady_clock::now() + kExitWait;
  while (running_plans.load() > 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

// Runs `work(control)` with the GIL released; Ctrl-C (or interpreter exit)
// stops it through the control's progress and stop token, and raises
// KeyboardInterrupt once it has returned.
template <typename Work>
auto run_interruptible(Work&& work) {
  bool interrupted = false;
  PlanControl control;
  control.progress_interval = 0.1;
  control.stop = exit_stop.get_token();
  control.progress = [&interrupted](const PlannerStats&) {
    if (interrupted || exit_stop.stop_requested()) return false;
    py::gil_scoped_acquire gil;
    interrupted = PyErr_CheckSignals() != 0;  // Ctrl-C: KeyboardInterrupt once the work returns
    return !interrupted;
  };
  decltype(work(control)) result;
  ++running_plans;  // with the GIL held: the exit function sees it
  try {
    py::gil_scoped_release release;
    result = work(control);
  } catch (...) {
    --running_plans;  // the GIL is held again
    throw;
  }
  --running_plans;
  if (interrupted) throw py::error_already_set();
  return result;
}

// plan()'s and plan_and_optimize()'s overrides of the problem's settings.
Problem with_overrides(const Problem& problem, std::optional<std::uint64_t> seed, std::optional<double> time_limit,
                       std::optional<int> threads) {
  Problem p = problem;
  if (seed) p.planner.seed = *seed;
  if (time_limit) p.planner.time_limit = *time_limit;
  if (threads) p.planner.threads = *threads;
  return p;
}

PlannerKind planner_from_python(const std::string& planner) {
  PlannerKind kind;
  if (!parse_planner_kind(planner, kind))
    throw InputError("", 0, "planner", "'" + planner + "' (" + planner_kind_names() + ")");
  return kind;
}

Objective objective_from_python(const std::string& objective) {
  Objective goal;
  if (!parse_objective(objective, goal)) throw InputError("", 0, "objective", "'" + objective + "' (time or effort)");
  return goal;
}

PlanResult plan_from_python(const Problem& problem, std::optional<std::uint64_t> seed, std::optional<double> time_limit,
                            std::optional<int> threads, const std::string& planner) {
  const Problem p = with_overrides(problem, seed, time_limit, threads);
  const PlannerKind kind = planner_from_python(planner);
  return run_interruptible([&](const PlanControl& control) { return plan_with(p, kind, control); });
}

OptimizedPlan plan_and_optimize_from_python(const Problem& problem, const std::string& objective,
                                            std::optional<std::uint64_t> seed, std::optional<double> time_limit,
                                            std::optional<int> threads, const std::string& planner) {
  const Problem p = with_overrides(problem, seed, time_limit, threads);
  const PlannerKind kind = planner_from_python(planner);
  const Objective goal = objective_from_python(objective);
  return run_interruptible([&](const PlanControl& control) { return plan_and_optimize(p, kind, goal, control); });
}

OptimizeResult optimize_from_python(const Problem& problem, const Trajectory& seed, const std::string& objective,
                                    std::optional<double> duration, double interval, double time_limit,
                                    int max_iterations) {
  OptimizeSettings settings;
  settings.objective = objective_from_python(objective);
  settings.duration = duration;
  settings.interval = interval;
  settings.time_limit = time_limit;
  settings.max_iterations = max_iterations;
  return run_interruptible([&](const PlanControl& control) { return optimize(problem, seed, settings, control); });
}

void bind_optimize(py::module_& m) {
  py::class_<OptimizeResult>(m, "OptimizeResult",
                             "What optimize returns: status, message, trajectory and the figures before and after.")
      .def_property_readonly("status", [](const OptimizeResult& r) { return std::string(to_string(r.status)); })
      .def_property_readonly("succeeded", &OptimizeResult::succeeded)
      .def_readonly("message", &OptimizeResult::message)
      .def_property_readonly("objective", [](const OptimizeResult& r) { return std::string(to_string(r.objective)); })
      .def_readonly("trajectory", &OptimizeResult::trajectory)
      .def_readonly("intervals", &OptimizeResult::intervals)
      .def_readonly("rounds", &OptimizeResult::rounds)
      .def_readonly("iterations", &OptimizeResult::iterations)
      .def_readonly("objective_before", &OptimizeResult::objective_before)
      .def_readonly("objective_after", &OptimizeResult::objective_after)
      .def_readonly("duration_before", &OptimizeResult::duration_before)
      .def_readonly("duration_after", &OptimizeResult::duration_after)
      .def_readonly("effort_before", &OptimizeResult::effort_before)
      .def_readonly("effort_after", &OptimizeResult::effort_after)
      .def_readonly("solve_time_s", &OptimizeResult::solve_time_s)
      .def_readonly("constraint_violation", &OptimizeResult::constraint_violation)
      .def(
          "save", [](const OptimizeResult& r, const std::string& path) { write_optimization(r, path); },
          py::arg("path"), "Writes the optimized plan file (kinoatlas.trajectory.v1), atomically.");
  m.def("optimize", &optimize_from_python, py::arg("problem"), py::arg("seed"), py::kw_only(),
        py::arg("objective") = "time", py::arg("duration") = py::none(), py::arg("interval") = 0.01,
        py::arg("time_limit") = 60.0, py::arg("max_iterations") = 3000,
        "Optimizes a plan of the problem for 'time' (the least duration) or 'effort' (the least integral of "
        "u^2 over `duration`, default the seed's), ending at the goal state exactly (docs/OPTIMIZE.md). The GIL "
        "is released; Ctrl-C stops it.");
  m.def("optimizer_available", &optimizer_available, "Whether this build has Ipopt (optimize).");
  py::class_<OptimizedPlan>(m, "OptimizedPlan", "What plan_and_optimize returns: both stages.")
      .def_readonly("plan", &OptimizedPlan::plan, "The PlanResult of the first stage")
      .def_readonly("optimization", &OptimizedPlan::optimization,
                    "The OptimizeResult of the second, or None when the plan was not solved")
      .def_property_readonly("optimized", &OptimizedPlan::optimized)
      .def_property_readonly(
          "trajectory", [](const OptimizedPlan& r) { return r.trajectory(); },
          "The optimized motion when there is one, else the plan's")
      .def(
          "save",
          [](const OptimizedPlan& r, const std::string& path) {
            if (r.optimized())
              write_optimization(*r.optimization, path);
            else
              write_plan(r.plan, path);
          },
          py::arg("path"), "Writes the optimized plan file, or the plan as planned when it was not optimized.");
  m.def("plan_and_optimize", &plan_and_optimize_from_python, py::arg("problem"), py::kw_only(),
        py::arg("objective") = "time", py::arg("seed") = py::none(), py::arg("time_limit") = py::none(),
        py::arg("threads") = py::none(), py::arg("planner") = "atlas-rrt",
        "Plans, then optimizes the plan for 'time' or 'effort' with what the plan left of time_limit "
        "(kinoatlas plan --optimize; docs/OPTIMIZE.md). A plan that is found is kept when the optimization "
        "fails. The GIL is released; Ctrl-C stops it.");
}

void bind_plan(py::module_& m) {
  py::module_::import("atexit").attr("register")(py::cpp_function(&stop_plans_at_exit));
  py::class_<GapClosingResult>(m, "GapClosing", "How the junction's gap was closed (docs/PLANNER.md).")
      .def_readonly("attempted", &GapClosingResult::attempted, "False without a junction")
      .def_readonly("closed", &GapClosingResult::closed)
      .def_readonly("stopped", &GapClosingResult::stopped, "The time limit or a stop ended it")
      .def_readonly("gap_before", &GapClosingResult::gap_before)
      .def_readonly("gap_after", &GapClosingResult::gap_after)
      .def_readonly("segments", &GapClosingResult::segments, "Actions adjusted")
      .def_readonly("iterations", &GapClosingResult::iterations, "Gauss-Newton steps, all attempts")
      .def_readonly("time_s", &GapClosingResult::time_s)
      .def_readonly("rejected_meetings", &GapClosingResult::rejected_meetings)
      .def_readonly("skipped_meetings", &GapClosingResult::skipped_meetings)
      .def_readonly("rejected_time_s", &GapClosingResult::rejected_time_s)
      .def_readonly("goal_region", &GapClosingResult::goal_region, "The plan ends in the goal region, no junction")
      .def_readonly("message", &GapClosingResult::message);
  py::class_<PlanResult>(m, "PlanResult", "What plan returns: status, message, trajectory, stats.")
      .def_property_readonly("status", [](const PlanResult& r) { return std::string(to_string(r.status)); })
      .def_property_readonly("solved", &PlanResult::solved)
      .def_readonly("message", &PlanResult::message)
      .def_property_readonly("planner", [](const PlanResult& r) { return std::string(to_string(r.planner)); })
      .def_readonly("trajectory", &PlanResult::trajectory)
      .def_readonly("stats", &PlanResult::stats)
      .def_readonly("goal_error", &PlanResult::goal_error)
      .def_readonly("gap_closing", &PlanResult::gap_closing, "A GapClosing, or None without a junction")
      .def(
          "save", [](const PlanResult& r, const std::string& path) { write_plan(r, path); }, py::arg("path"),
          "Writes the plan file (kinoatlas.trajectory.v1), atomically.");
  m.def(
      "search_count",
      [](const Problem& problem, std::optional<int> threads) {
        PlannerSettings settings = problem.planner;
        if (threads) settings.threads = *threads;
        if (settings.threads < 1 || settings.threads > kMaxPlannerThreads)
          throw InputError("", 0, "planner.threads",
                           "must be an integer in [1, " + std::to_string(kMaxPlannerThreads) + "]");
        return search_count(settings);
      },
      py::arg("problem"), py::kw_only(), py::arg("threads") = py::none(),
      "How many searches plan() runs with `threads` (default: the problem's): two trees take two threads "
      "per search, an odd one left runs a search of its own.");
  m.def("plan", &plan_from_python, py::arg("problem"), py::kw_only(), py::arg("seed") = py::none(),
        py::arg("time_limit") = py::none(), py::arg("threads") = py::none(), py::arg("planner") = "atlas-rrt",
        "Plans from the problem's start to its goal. seed, time_limit and threads (1 to 64: 2 grow the "
        "trees at once, more race several searches) override the problem's. The GIL is released; Ctrl-C stops the "
        "search.");
}

void bind_check(py::module_& m) {
  py::class_<CheckTolerances>(m, "CheckTolerances", "What check allows (docs/PLANNER.md, \"Verification\").")
      .def(py::init<>())
      .def_readwrite("constraint", &CheckTolerances::constraint)
      .def_readwrite("resimulation_q", &CheckTolerances::resimulation_q)
      .def_readwrite("resimulation_v", &CheckTolerances::resimulation_v)
      .def_readwrite("start", &CheckTolerances::start)
      .def_readwrite("goal", &CheckTolerances::goal)
      .def_readwrite("junction", &CheckTolerances::junction)
      .def_readwrite("b_consistency", &CheckTolerances::b_consistency)
      .def_readwrite("resimulation_step", &CheckTolerances::resimulation_step)
      .def_readwrite("clearance", &CheckTolerances::clearance)
      .def_readwrite("margin", &CheckTolerances::margin);
  py::class_<CheckReport>(m, "CheckReport", py::dynamic_attr(),
                          "Every figure check measures, with .tolerances as applied; .text is the table.")
      .def_property_readonly("passed", &CheckReport::passed)
      .def_readonly("failures", &CheckReport::failures)
      .def_readonly("tolerances", &CheckReport::tolerances)
      .def_readonly("samples", &CheckReport::samples)
      .def_readonly("max_position_residual", &CheckReport::max_position_residual)
      .def_readonly("max_velocity_residual", &CheckReport::max_velocity_residual)
      .def_readonly("max_effort_ratio", &CheckReport::max_effort_ratio)
      .def_readonly("max_velocity_ratio", &CheckReport::max_velocity_ratio)
      .def_readonly("max_velocity_excess_resimulated", &CheckReport::max_velocity_excess_resimulated)
      .def_readonly("max_position_excess_samples", &CheckReport::max_position_excess_samples)
      .def_readonly("max_position_excess_resimulated", &CheckReport::max_position_excess_resimulated)
      .def_readonly("max_interval", &CheckReport::max_interval)
      .def_readonly("start_error", &CheckReport::start_error)
      .def_readonly("goal_error", &CheckReport::goal_error)
      .def_readonly("has_junction", &CheckReport::has_junction)
      .def_readonly("junction_gap", &CheckReport::junction_gap)
      .def_readonly("min_abs_det_samples", &CheckReport::min_abs_det_samples)
      .def_readonly("min_abs_det_resimulated", &CheckReport::min_abs_det_resimulated)
      .def_readonly("det_sign_changes", &CheckReport::det_sign_changes)
      .def_readonly("max_b_error", &CheckReport::max_b_error)
      .def_readonly("max_resimulation_q", &CheckReport::max_resimulation_q)
      .def_readonly("max_resimulation_v", &CheckReport::max_resimulation_v)
      .def_readonly("checks_collisions", &CheckReport::checks_collisions)
      .def_readonly("clearance", &CheckReport::clearance)
      .def_readonly("min_clearance_samples", &CheckReport::min_clearance_samples)
      .def_readonly("min_clearance_resimulated", &CheckReport::min_clearance_resimulated)
      .def_readonly("closest_pair", &CheckReport::closest_pair);
  m.def(
      "check",
      [](const Problem& problem, const Trajectory& trajectory, const CheckTolerances& tolerances) {
        CheckReport report;
        {
          py::gil_scoped_release release;
          report = check_trajectory(problem, trajectory, tolerances);
        }
        py::object r = py::cast(report);
        r.attr("text") = format_report(report, problem);
        return r;
      },
      py::arg("problem"), py::arg("trajectory"), py::arg("tolerances") = CheckTolerances{},
      "Verifies a trajectory against the problem by an independent fine re-simulation.");
}

}  // namespace

void bind_planning(py::module_& m) {
  bind_problem(m);
  bind_plan(m);
  bind_optimize(m);
  bind_check(m);
}

}  // namespace kinoatlas::python
