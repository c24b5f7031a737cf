#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/model/constraint_projection.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace kinoatlas {

namespace {

// The stages of a check, each filling its part of the report.
class TrajectoryCheck {
 public:
  TrajectoryCheck(const Problem& problem, const Trajectory& t, CheckReport& r)
      : problem_(problem),
        model_(problem.model),
        t_(t),
        r_(r),
        manifold_(model_, problem.avoidance),
        metric_(manifold_),
        data_(model_),
        closure_(model_),
        rk4_(model_),
        collisions_(model_, problem.obstacles, problem.collisions) {
    r_.checks_collisions = collisions_.active();
    r_.clearance = collisions_.clearance();
  }

  void junction();
  void samples();
  void intervals();
  void verdict();

 private:
  void note_det(double det) {
    if ((det > 0) != (first_det_ > 0)) r_.det_sign_changes = true;
  }
  bool resimulate(int i);
  // The limits of velocity and position at a state (of a sample, or of a
  // re-simulated step), into the report.
  void note_limits(const VecX& q, const VecX& v, bool resimulated);
  // The least distance at q, into `least` (and the closest pair's name into
  // the report when it is the least re-simulated one).
  void note_clearance(const VecX& q, double& least, bool name_pair);
  // Steps of the re-simulation of an interval of dt > 0, in double so that
  // a huge interval is counted before anything is cast.
  double resimulation_steps(double dt) const { return std::max(1.0, std::ceil(dt / r_.tolerances.resimulation_step)); }

  const Problem& problem_;
  const Model& model_;
  const Trajectory& t_;
  CheckReport& r_;
  StateManifold manifold_;
  StateMetric metric_;
  DynamicsData data_;
  ClosureData closure_;
  ProjectedRk4 rk4_;
  CollisionChecker collisions_;
  int junction_ = -1;
  double first_det_ = 0.0;
};

void TrajectoryCheck::junction() {
  if (!t_.junction) return;
  junction_ = t_.junction->index;
  if (junction_ < 0 || junction_ + 1 >= r_.samples)
    throw InputError(source_name(t_), 0, "junction.index", "outside the samples");
  r_.has_junction = true;
  const Sample& a = t_.samples[junction_];
  const Sample& b = t_.samples[junction_ + 1];
  r_.junction_gap = metric_.distance(a.q, a.v, b.q, b.v);
}

void TrajectoryCheck::note_limits(const VecX& q, const VecX& v, bool resimulated) {
  for (int j = 0; j < model_.nq(); ++j) {
    const Joint& joint = model_.joints[j];
    if (resimulated)
      r_.max_velocity_excess_resimulated =
          std::max(r_.max_velocity_excess_resimulated, std::abs(v[j]) - joint.velocity_limit);
    else
      r_.max_velocity_ratio = std::max(r_.max_velocity_ratio, std::abs(v[j]) / joint.velocity_limit);
    const double excess = std::max(joint.lower ? *joint.lower - q[j] : 0.0, joint.upper ? q[j] - *joint.upper : 0.0);
    double& worst = resimulated ? r_.max_position_excess_resimulated : r_.max_position_excess_samples;
    if (excess > worst) {
      worst = excess;
      if (worst >= std::max(r_.max_position_excess_samples, r_.max_position_excess_resimulated))
        r_.position_excess_joint = j;
    }
  }
}

void TrajectoryCheck::note_clearance(const VecX& q, double& least, bool name_pair) {
  if (!collisions_.active()) return;
  const Clearance c = collisions_.distance(q);
  if (c.distance < least) {
    least = c.distance;
    if (name_pair) r_.closest_pair = collisions_.pair_label(c.pair);
  }
}

// Every sample: constraints, limits, singularity function, b, clearance; start and goal.
void TrajectoryCheck::samples() {
  r_.min_abs_det_samples = std::numeric_limits<double>::infinity();
  for (int i = 0; i < r_.samples; ++i) {
    const Sample& s = t_.samples[i];
    r_.max_position_residual = std::max(r_.max_position_residual, position_residual(model_, s.q, closure_));
    r_.max_velocity_residual = std::max(r_.max_velocity_residual, velocity_residual(model_, s.q, s.v, closure_));
    note_limits(s.q, s.v, false);
    if (i + 1 < r_.samples)  // the last sample's action is never applied
      for (int a = 0; a < model_.na(); ++a)
        r_.max_effort_ratio =
            std::max(r_.max_effort_ratio, std::abs(s.u[a]) / model_.joints[model_.actuated[a]].effort_limit);
    const double det = singularity_function(model_, s.q, data_);
    if (i == 0) first_det_ = det;
    note_det(det);
    r_.min_abs_det_samples = std::min(r_.min_abs_det_samples, std::abs(det));
    if (s.b) r_.max_b_error = std::max(r_.max_b_error, std::abs(*s.b * det - 1.0));
    note_clearance(s.q, r_.min_clearance_samples, true);
  }
  const Sample& first = t_.samples.front();
  const Sample& last = t_.samples.back();
  r_.start_error = metric_.distance(first.q, first.v, problem_.start_q, problem_.start_v);
  r_.goal_error = metric_.distance(last.q, last.v, problem_.goal_q, problem_.goal_v);
}

// Interval i re-simulated independently and compared with the next sample;
// false when the re-simulation failed (recorded as a failure).
bool TrajectoryCheck::resimulate(int i) {
  const Sample& a = t_.samples[i];
  const Sample& b = t_.samples[i + 1];
  const double dt = b.t - a.t;
  r_.interval_errors[i] = std::numeric_limits<double>::infinity();  // until re-simulated
  if (dt < 0.0) {
    r_.failures.push_back(fmt::format("interval {}: time runs backwards", i));
    return false;
  }
  // An interval without time is re-simulated by no step: its two samples
  // must then be the same state, or the motion jumps.
  VecX q = a.q, v = a.v;
  const long steps = dt > 0.0 ? static_cast<long>(resimulation_steps(dt)) : 0;  // bounded in intervals()
  r_.max_interval = std::max(r_.max_interval, dt);
  try {
    for (long k = 0; k < steps; ++k) {
      rk4_.step(model_, q, v, a.u, dt / steps);
      note_limits(q, v, true);
      const double det = singularity_function(model_, q, data_);
      note_det(det);
      r_.min_abs_det_resimulated = std::min(r_.min_abs_det_resimulated, std::abs(det));
      note_clearance(q, r_.min_clearance_resimulated, true);
    }
  } catch (const NumericalError& e) {
    r_.failures.push_back(fmt::format("interval {}: re-simulation failed: {}", i, e.what()));
    return false;
  }
  double eq = 0.0, ev = 0.0;
  for (int j = 0; j < model_.nq(); ++j) {
    eq = std::max(eq, std::abs(wrapped(model_.joints[j], q[j] - b.q[j])));
    ev = std::max(ev, std::abs(v[j] - b.v[j]));
  }
  if (eq > r_.max_resimulation_q || ev > r_.max_resimulation_v) r_.worst_interval = i;
  r_.max_resimulation_q = std::max(r_.max_resimulation_q, eq);
  r_.max_resimulation_v = std::max(r_.max_resimulation_v, ev);
  r_.interval_errors[i] = std::max(eq / r_.tolerances.resimulation_q, ev / r_.tolerances.resimulation_v);
  return true;
}

void TrajectoryCheck::intervals() {
  double steps = 0.0;  // the whole re-simulation's, bounded before it starts
  for (int i = 0; i + 1 < r_.samples; ++i)
    if (i != junction_ && t_.samples[i + 1].t > t_.samples[i].t)
      steps += resimulation_steps(t_.samples[i + 1].t - t_.samples[i].t);
  if (!(steps <= kMaxCheckSteps))
    throw InputError(source_name(t_), 0, "samples",
                     fmt::format("re-simulating {:.4g} s of motion takes {:.3g} steps of {:g} s, more than the "
                                 "{:.0e} a check may take",
                                 t_.samples.back().t - t_.samples.front().t, steps, r_.tolerances.resimulation_step,
                                 kMaxCheckSteps));
  r_.min_abs_det_resimulated = r_.min_abs_det_samples;
  r_.min_clearance_resimulated = r_.min_clearance_samples;
  r_.interval_errors.assign(std::max(0, r_.samples - 1), 0.0);
  for (int i = 0; i + 1 < r_.samples; ++i)
    if (i != junction_) resimulate(i);
}

void TrajectoryCheck::verdict() {
  const CheckTolerances& tol = r_.tolerances;
  auto require = [&](bool ok, const std::string& what) {
    if (!ok) r_.failures.push_back(what);
  };
  require(r_.max_position_residual <= tol.constraint, "loop-closure residual over tolerance");
  require(r_.max_velocity_residual <= tol.constraint, "velocity-constraint residual over tolerance");
  require(r_.max_effort_ratio <= 1.0 + 1e-9, "an actuator force exceeds its limit");
  require(r_.max_velocity_ratio <= 1.0 + 1e-9, "a joint velocity exceeds its limit");
  require(r_.max_velocity_excess_resimulated <= tol.resimulation_v,
          "the re-simulated motion exceeds a joint's velocity limit between samples");
  const std::string joint = r_.position_excess_joint >= 0 ? model_.joints[r_.position_excess_joint].name : "";
  require(r_.max_position_excess_samples <= 0.0, fmt::format("a sample is outside {}'s position limits", joint));
  require(r_.max_position_excess_resimulated <= tol.resimulation_q,
          fmt::format("the re-simulated motion leaves {}'s position limits between samples", joint));
  require(r_.start_error <= tol.start, "first sample is not the start state");
  require(r_.goal_error <= tol.goal, "last sample is not within the goal tolerance");
  require(!r_.has_junction || r_.junction_gap <= tol.junction, "junction gap over tolerance");
  require(r_.max_resimulation_q <= tol.resimulation_q, "re-simulated positions disagree with the samples");
  require(r_.max_resimulation_v <= tol.resimulation_v, "re-simulated velocities disagree with the samples");
  require(r_.max_b_error <= tol.b_consistency, "recorded b is not 1 / det(Phi_r)");
  if (problem_.avoidance.enabled) {
    require(!r_.det_sign_changes, "det(Phi_r) changes sign: the motion crosses a forward singularity");
    require(r_.min_abs_det_samples >= problem_.avoidance.margin * (1.0 - 1e-9),
            "a sample is inside the singularity margin");
    require(r_.min_abs_det_resimulated >= problem_.avoidance.margin * (1.0 - tol.margin),
            "the re-simulated motion enters the singularity margin between samples");
  }
  if (r_.checks_collisions) {
    require(r_.min_clearance_samples >= r_.clearance, "a sample is closer to a collision than the clearance");
    require(r_.min_clearance_resimulated >= r_.clearance - tol.clearance,
            fmt::format("the re-simulated motion comes closer than the clearance ({})", r_.closest_pair));
  }
}

}  // namespace

CheckReport check_trajectory(const Problem& problem, const Trajectory& t, const CheckTolerances& tolerances) {
  require_trajectory_of(problem.model, t);
  const CheckTolerances& tol = tolerances;
  for (const auto& [value, field] : {std::pair{tol.constraint, "constraint"},
                                     {tol.resimulation_q, "resimulation_q"},
                                     {tol.resimulation_v, "resimulation_v"},
                                     {tol.start, "start"},
                                     {tol.b_consistency, "b_consistency"},
                                     {tol.clearance, "clearance"},
                                     {tol.margin, "margin"}})
    if (!(value >= 0.0 && value <= 1e3)) throw InputError("", 0, field, "a tolerance must be in [0, 1000]");
  for (const auto& [value, field] : {std::pair{tol.goal, "goal"}, {tol.junction, "junction"}})
    if (!(value <= 1e3)) throw InputError("", 0, field, "a tolerance must be at most 1000 (< 0: the goal tolerance)");
  if (!(tol.resimulation_step >= 1e-6 && tol.resimulation_step <= 0.01))
    throw InputError("", 0, "resimulation_step", "must be in [1e-6, 0.01] s");
  CheckReport r;
  r.tolerances = tolerances;
  if (r.tolerances.goal < 0) r.tolerances.goal = problem.goal_tolerance;
  if (r.tolerances.junction < 0) r.tolerances.junction = problem.goal_tolerance;
  r.samples = static_cast<int>(t.samples.size());
  TrajectoryCheck check(problem, t, r);
  check.junction();
  check.samples();
  check.intervals();
  check.verdict();
  return r;
}

std::string format_report(const CheckReport& r, const Problem& problem) {
  const CheckTolerances& tol = r.tolerances;
  std::string out;
  auto line = [&](const std::string& what, const std::string& value, const std::string& bound) {
    out += fmt::format("  {:<40} {:>14}   {}\n", what, value, bound);
  };
  line("samples", std::to_string(r.samples), "");
  line("max loop-closure residual ||Phi||", fmt::format("{:.3e}", r.max_position_residual),
       fmt::format("<= {:.1e}", tol.constraint));
  line("max velocity residual ||Phi_q v||", fmt::format("{:.3e}", r.max_velocity_residual),
       fmt::format("<= {:.1e}", tol.constraint));
  line("max |u| / limit", fmt::format("{:.4f}", r.max_effort_ratio), "<= 1");
  line("max |dq/dt| / limit", fmt::format("{:.4f}", r.max_velocity_ratio), "<= 1");
  line("max |dq/dt| - limit re-simulated", fmt::format("{:.3e}", r.max_velocity_excess_resimulated),
       fmt::format("<= {:.1e}", tol.resimulation_v));
  line("max beyond position limits at samples", fmt::format("{:.3e}", r.max_position_excess_samples), "<= 0");
  line("max beyond position limits re-simulated", fmt::format("{:.3e}", r.max_position_excess_resimulated),
       fmt::format("<= {:.1e}", tol.resimulation_q));
  line("max time between samples (s)", fmt::format("{:.4f}", r.max_interval),
       fmt::format("(limits held at every {:g} s between them)", tol.resimulation_step));
  line("start error (metric)", fmt::format("{:.3e}", r.start_error), fmt::format("<= {:.1e}", tol.start));
  line("goal error (metric)", fmt::format("{:.4f}", r.goal_error), fmt::format("<= {:.4f}", tol.goal));
  if (r.has_junction)
    line("junction gap (metric)", fmt::format("{:.4f}", r.junction_gap), fmt::format("<= {:.4g}", tol.junction));
  line("min |det(Phi_r)| at samples", fmt::format("{:.4f}", r.min_abs_det_samples),
       problem.avoidance.enabled ? fmt::format(">= {:.4f} (margin)", problem.avoidance.margin) : "(avoidance off)");
  line("min |det(Phi_r)| re-simulated", fmt::format("{:.4f}", r.min_abs_det_resimulated),
       problem.avoidance.enabled ? fmt::format(">= {:.4f} (margin less {:g} of it)",
                                               problem.avoidance.margin * (1.0 - tol.margin), tol.margin)
                                 : "(avoidance off)");
  line("det(Phi_r) changes sign", r.det_sign_changes ? "yes" : "no",
       problem.avoidance.enabled ? "must be no" : "(avoidance off)");
  line("max |b det(Phi_r) - 1|", fmt::format("{:.3e}", r.max_b_error), fmt::format("<= {:.1e}", tol.b_consistency));
  line("max re-simulation error, positions", fmt::format("{:.3e}", r.max_resimulation_q),
       fmt::format("<= {:.1e}", tol.resimulation_q));
  line("max re-simulation error, rates", fmt::format("{:.3e}", r.max_resimulation_v),
       fmt::format("<= {:.1e}", tol.resimulation_v));
  if (r.checks_collisions) {
    line("min clearance at samples (m)", fmt::format("{:.4f}", r.min_clearance_samples),
         fmt::format(">= {:g}", r.clearance));
    line("min clearance re-simulated (m)", fmt::format("{:.4f}", r.min_clearance_resimulated),
         fmt::format(">= {:g} - {:.0e}", r.clearance, tol.clearance));
    if (!r.closest_pair.empty()) line("  closest pair", "", r.closest_pair);
  } else {
    line("collisions", "not checked", "(no pairs)");
  }
  for (const std::string& f : r.failures) out += "FAIL: " + f + "\n";
  out += r.passed() ? "check passed\n" : "check FAILED\n";
  return out;
}

}  // namespace kinoatlas
