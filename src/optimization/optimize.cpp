#include <kinoatlas/optimization/optimize.hpp>

#include "optimization/mesh_refinement.hpp"
#include "optimization/nlp_solver.hpp"
#include "optimization/seed_grid.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/planning/check.hpp>

#include <fmt/format.h>

#include <chrono>
#include <cmath>

namespace kinoatlas {

const char* to_string(OptimizeStatus status) {
  switch (status) {
    case OptimizeStatus::optimal:
      return "optimal";
    case OptimizeStatus::feasible:
      return "feasible";
    case OptimizeStatus::infeasible:
      return "infeasible";
    case OptimizeStatus::cancelled:
      return "cancelled";
  }
  return "?";
}

double effort_integral(const Trajectory& t) {
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < t.samples.size(); ++i)
    sum += (t.samples[i + 1].t - t.samples[i].t) * t.samples[i].u.squaredNorm();
  return sum;
}

bool optimizer_available() {
#ifdef KINOATLAS_WITH_IPOPT
  return true;
#else
  return false;
#endif
}

void require_optimizer_available() {
  if (!optimizer_available())
    throw InputError("", 0, "optimize", "this kinoatlas is built without Ipopt (KINOATLAS_WITH_IPOPT)");
}

namespace {

using Clock = std::chrono::steady_clock;

void require_in(bool ok, const char* field, const std::string& what) {
  if (!ok) throw InputError("", 0, field, what);
}

void validate_settings(const OptimizeSettings& s) {
  require_in(!s.duration || (*s.duration > 0.0 && *s.duration <= 1e4), "duration", "must be in (0, 1e4] s");
  require_in(!s.duration || s.objective == Objective::effort, "duration",
             "applies to the effort objective only (the time objective chooses the duration)");
  require_in(s.interval >= 1e-3 && s.interval <= 1.0, "interval", "must be in [1e-3, 1] s");
  require_in(s.max_iterations >= 1 && s.max_iterations <= 100000, "max_iterations", "must be in [1, 100000]");
  require_in(s.time_limit > 0.0 && s.time_limit <= 1e6, "time_limit", "must be in (0, 1e6] s");
  require_in(s.tolerance >= 1e-12 && s.tolerance <= 1e-2, "tolerance", "must be in [1e-12, 1e-2]");
  require_in(s.solver_output >= 0 && s.solver_output <= 12, "solver_output", "must be in [0, 12]");
}

// The seed must be a motion of the problem from its start.
void validate_seed(const Problem& problem, const Trajectory& seed) {
  require_trajectory_of(problem.model, seed);
  const std::string name = source_name(seed);
  if (seed.samples.size() < 2 || !(seed.duration() > 0.0))
    throw InputError(name, 0, "samples", "the seed must last more than no time");
  const StateManifold manifold(problem.model, problem.avoidance);
  const StateMetric metric(manifold);
  const Sample& first = seed.samples.front();
  const double error = metric.distance(first.q, first.v, problem.start_q, problem.start_v);
  if (!(error <= CheckTolerances{}.start))
    throw InputError(name, 0, "samples[0]",
                     fmt::format("does not start at the problem's start state (metric distance {:.3g})", error));
}

// The largest violation of the bounds of g (and of z's bounds) at z.
double violation(detail::Transcription& nlp, const detail::Bounds& variables, const VecX& z) {
  VecX g;
  if (!nlp.constraint_values(z, g)) return std::numeric_limits<double>::infinity();
  const detail::Bounds c = nlp.constraint_bounds();
  const double constraints = std::max((c.lower - g).maxCoeff(), (g - c.upper).maxCoeff());
  const double bounds = std::max((variables.lower - z).maxCoeff(), (z - variables.upper).maxCoeff());
  return std::max({0.0, constraints, bounds});
}

// The motion at the nodes: each node's action held to the next node.
Trajectory trajectory_of(const Problem& problem, const detail::Transcription& nlp, const VecX& z) {
  const detail::GridLayout& l = nlp.layout();
  const StateManifold manifold(problem.model, problem.avoidance);
  DynamicsData data(problem.model);
  Trajectory t = make_trajectory(problem.model);
  double time = 0.0;
  for (int k = 0; k <= l.intervals; ++k) {
    const int action = l.action(std::min(k, l.intervals - 1));
    const VecX x = manifold.state_of(nlp.q_at(z, l.node(k)), nlp.v_at(z, l.node(k)), data);
    t.samples.push_back(make_sample(manifold, time, x, z.segment(action, l.na)));
    if (k < l.intervals) time += z[l.duration()] * nlp.mesh()[k];
  }
  return t;
}

// An iterate is a motion when its constraints hold to the solver's tolerance
// (with a little room for the unscaled re-evaluation).
bool feasible(double violation) { return violation <= 10.0 * kOptimizeConstraintTolerance; }

// The status from how the solve ended and how feasible its iterate is.
void set_status(OptimizeResult& r, const detail::NlpOutcome& outcome, double violation, bool cancelled) {
  r.message.clear();
  if (outcome.end == detail::NlpOutcome::End::converged && feasible(violation)) {
    r.status = OptimizeStatus::optimal;
    return;
  }
  if (feasible(violation) && outcome.end == detail::NlpOutcome::End::stopped) {
    r.status = OptimizeStatus::feasible;
  } else {
    r.status = cancelled ? OptimizeStatus::cancelled : OptimizeStatus::infeasible;
  }
  r.message =
      fmt::format("{} after {} iterations (constraint violation {:.2g})", outcome.reason, r.iterations, violation);
}

// The rates of the first round are held this share inside their limits.
constexpr double kInitialVelocityShare = 0.01;
// The most a round adds to the singularity margin, as a share of it.
constexpr double kMaxMarginShare = 0.1;
// m added to the clearance in the first round: the samples must keep it
// exactly, the solver holds its bounds to its tolerance.
constexpr double kInitialClearanceMargin = 1e-6;
// m, the most the rounds add to the clearance.
constexpr double kMaxClearanceMargin = 0.01;

// How far the limits of a round are drawn in from the problem's: the
// transcription holds them at nodes and midpoints only, and a rate at its
// limit may bulge past it in between.
struct Tightening {
  double velocity_share = 0.0;    // of every velocity limit
  double position_margin = 0.0;   // rad or m, inside every position limit
  double margin_share = 0.0;      // of the singularity margin, added to it
  double clearance_margin = 0.0;  // m, added to the clearance
};

Problem tightened(const Problem& planning, const Tightening& t) {
  Problem p = planning;
  for (Joint& j : p.model.joints) {
    j.velocity_limit *= 1.0 - t.velocity_share;
    if (j.lower) *j.lower += t.position_margin;
    if (j.upper) *j.upper -= t.position_margin;
  }
  p.avoidance.margin *= 1.0 + t.margin_share;
  p.collisions.clearance += t.clearance_margin;
  return p;
}

// What the next round changes after the check failed a round's motion: the mesh
// split where the re-simulation disagrees (mesh_refinement.hpp), limits
// drawn in where the motion between samples passes them. False when
// nothing would change.
bool refine(const Problem& planning, const CheckReport& report, std::vector<double>& mesh, Tightening& t) {
  const CheckTolerances& tol = report.tolerances;
  detail::MeshRefinement refined = detail::refine_mesh(report, mesh);
  bool changed = false;
  if (refined.split > 0 && refined.mesh.size() <= static_cast<std::size_t>(kMaxOptimizeIntervals)) {
    mesh = std::move(refined.mesh);
    changed = true;
  }
  // Until the re-simulation agrees, what passes a limit may be its error.
  if (report.max_resimulation_q > tol.resimulation_q || report.max_resimulation_v > tol.resimulation_v) return changed;
  const double excess = report.max_velocity_excess_resimulated;
  if (excess > 0.5 * tol.resimulation_v && t.velocity_share < kMaxVelocityShare) {
    double slowest = std::numeric_limits<double>::infinity();
    for (const Joint& j : planning.model.joints) slowest = std::min(slowest, j.velocity_limit);
    t.velocity_share = std::min(kMaxVelocityShare, t.velocity_share + 2.0 * excess / slowest);
    changed = true;
  }
  if (report.max_position_excess_resimulated > 0.5 * tol.resimulation_q) {
    t.position_margin += 2.0 * report.max_position_excess_resimulated;
    changed = true;
  }
  const double margin = planning.avoidance.margin;
  if (planning.avoidance.enabled && report.min_abs_det_resimulated < margin && t.margin_share < kMaxMarginShare) {
    t.margin_share =
        std::min(kMaxMarginShare, t.margin_share + 2.0 * (margin - report.min_abs_det_resimulated) / margin);
    changed = true;
  }
  const double clearance = planning.collisions.clearance, closest = report.min_clearance_resimulated;
  if (report.checks_collisions && closest < clearance && t.clearance_margin < kMaxClearanceMargin) {
    t.clearance_margin = std::min(kMaxClearanceMargin, t.clearance_margin + 2.0 * (clearance - closest));
    changed = true;
  }
  return changed;
}

struct Round {
  detail::NlpOutcome outcome;
  double violation = 0.0;
  Trajectory trajectory;  // when feasible
};

// One transcription on `mesh` seeded by `seed`, solved.
Round solve_round(const Problem& problem, const Problem& limits, const Trajectory& seed,
                  const std::vector<double>& mesh, double duration, const OptimizeSettings& s,
                  const Termination& termination, const std::function<bool(int)>& progress, double progress_interval) {
  const detail::SeedGrid grid = detail::seed_grid(limits, seed, mesh, duration);
  detail::Transcription nlp(limits, mesh, s.objective, grid.sign, grid.z);
  const detail::Bounds variables = s.objective == Objective::time
                                       ? nlp.variable_bounds(grid.start, grid.goal, duration / 20, 4 * duration)
                                       : nlp.variable_bounds(grid.start, grid.goal, duration, duration);
  Round round;
  round.outcome = detail::solve_nlp(nlp, variables, grid.z, s, termination, progress, progress_interval);
  round.violation = violation(nlp, variables, round.outcome.z);
  if (feasible(round.violation)) round.trajectory = trajectory_of(problem, nlp, round.outcome.z);
  return round;
}

// A uniform mesh of intervals of about settings.interval over the seed.
std::vector<double> initial_mesh(const Trajectory& seed, const OptimizeSettings& settings) {
  const double ratio = std::ceil(seed.duration() / settings.interval);
  if (!(ratio <= kMaxOptimizeIntervals))
    throw InputError("", 0, "interval",
                     fmt::format("makes {:.0f} intervals of the seed's {:.4g} s, more than {}", ratio, seed.duration(),
                                 kMaxOptimizeIntervals));
  const int intervals = std::max(4, static_cast<int>(ratio));
  return std::vector<double>(intervals, 1.0 / intervals);
}

// Rounds until the check passes the motion or the budget ends, into r.
void run_rounds(const Problem& problem, const Trajectory& seed, const OptimizeSettings& settings,
                const Termination& termination, const std::function<bool(int)>& progress, double progress_interval,
                OptimizeResult& r) {
  const Problem planning = planning_problem(problem);
  Trajectory current = seed;
  double duration = settings.duration.value_or(seed.duration());
  std::vector<double> mesh = initial_mesh(seed, settings);
  Tightening tightening{kInitialVelocityShare, 0.0, 0.0, kInitialClearanceMargin};
  for (int round = 1;; ++round) {
    const Problem limits = tightened(planning, tightening);
    Round rd =
        solve_round(problem, limits, current, mesh, duration, settings, termination, progress, progress_interval);
    r.intervals = static_cast<int>(mesh.size());
    r.rounds = round;
    r.iterations += rd.outcome.iterations;
    r.derivative_time_s += rd.outcome.jacobian_time_s;
    r.constraint_violation = rd.violation;
    set_status(r, rd.outcome, rd.violation, termination.cancelled());
    if (!r.succeeded()) return;
    const CheckReport report = check_trajectory(problem, rd.trajectory);
    r.history.push_back({r.intervals, rd.outcome.iterations, rd.trajectory.duration(), report.max_resimulation_q,
                         report.max_resimulation_v, tightening.velocity_share, report.passed()});
    if (report.passed()) {
      r.trajectory = std::move(rd.trajectory);
      return;
    }
    if (round >= kMaxOptimizeRounds || termination() || !refine(planning, report, mesh, tightening)) {
      r.status = OptimizeStatus::infeasible;
      r.message = fmt::format("the optimized motion fails check after {} round(s): {}", round, report.failures.front());
      return;
    }
    current = std::move(rd.trajectory);
    duration = current.duration();
  }
}

}  // namespace

OptimizeResult optimize(const Problem& problem, const Trajectory& seed, const OptimizeSettings& settings,
                        const PlanControl& control) {
  const auto begin = Clock::now();
  validate_settings(settings);
  validate_problem(problem);
  validate_seed(problem, seed);
  require_optimizer_available();
  OptimizeResult r;
  r.objective = settings.objective;
  r.duration_before = seed.duration();
  r.effort_before = effort_integral(seed);
  r.objective_before = settings.objective == Objective::time ? r.duration_before : r.effort_before;
  const Termination termination(settings.time_limit, control.stop);
  std::function<bool(int)> progress;
  if (control.progress)
    progress = [&](int iterations) {
      PlannerStats stats;
      stats.iterations = r.iterations + iterations;
      stats.planning_time_s = std::chrono::duration<double>(Clock::now() - begin).count();
      return control.progress(stats);
    };
  run_rounds(problem, seed, settings, termination, progress, control.progress_interval, r);
  if (r.succeeded()) {
    r.duration_after = r.trajectory.duration();
    r.effort_after = effort_integral(r.trajectory);
    r.objective_after = settings.objective == Objective::time ? r.duration_after : r.effort_after;
  }
  r.solve_time_s = std::chrono::duration<double>(Clock::now() - begin).count();
  return r;
}

}  // namespace kinoatlas
