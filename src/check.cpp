#include <kinoatlas/check.hpp>
#include <kinoatlas/error.hpp>
#include <kinoatlas/metric.hpp>
#include <kinoatlas/projection.hpp>
#include <kinoatlas/simulation.hpp>

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace kinoatlas {

void require_trajectory_matches(const Problem& problem, const Trajectory& t, const std::string& source) {
  const Model& m = problem.model;
  if (t.model != m.name)
    throw InputError(source, 0, "model", fmt::format("trajectory is for '{}', problem for '{}'", t.model, m.name));
  if (t.coordinates != m.coordinate_names())
    throw InputError(source, 0, "coordinates", "do not match the model's joints");
  if (t.actuated != m.actuated_names())
    throw InputError(source, 0, "actuated", "do not match the model's actuated joints");
  if (t.samples.empty()) throw InputError(source, 0, "samples", "the trajectory has no samples");
}

CheckReport check_trajectory(const Problem& problem, const Trajectory& t,
                             const CheckTolerances& tolerances) {
  require_trajectory_matches(problem, t, "trajectory");
  const Model& model = problem.model;
  const int nq = model.nq();
  CheckReport r;
  r.tolerances = tolerances;
  if (r.tolerances.goal < 0) r.tolerances.goal = problem.goal_tolerance;
  if (r.tolerances.junction < 0) r.tolerances.junction = problem.goal_tolerance;
  const CheckTolerances& tol = r.tolerances;
  r.samples = static_cast<int>(t.samples.size());

  const StateManifold manifold(model, problem.avoidance);
  const StateMetric metric(manifold);
  DynamicsData data(model);
  ClosureData closure(model);
  int junction = -1;
  if (t.extra.contains("junction") && t.extra["junction"].is_object()) {
    junction = t.extra["junction"].value("index", -1);
    if (junction < 0 || junction + 1 >= r.samples)
      throw InputError("trajectory", 0, "junction.index", "outside the samples");
    r.has_junction = true;
  }

  // Every sample: constraints, limits, singularity function, b.
  double first_det = 0.0;
  r.min_abs_det_samples = std::numeric_limits<double>::infinity();
  for (int i = 0; i < r.samples; ++i) {
    const Sample& s = t.samples[i];
    r.max_position_residual = std::max(r.max_position_residual, position_residual(model, s.q, closure));
    r.max_velocity_residual = std::max(r.max_velocity_residual, velocity_residual(model, s.q, s.v, closure));
    for (int j = 0; j < nq; ++j)
      r.max_velocity_ratio = std::max(r.max_velocity_ratio, std::abs(s.v[j]) / model.joints[j].velocity_limit);
    if (i + 1 < r.samples)  // the last sample's action is never applied
      for (int a = 0; a < model.na(); ++a)
        r.max_effort_ratio = std::max(r.max_effort_ratio,
                                      std::abs(s.u[a]) / model.joints[model.actuated[a]].effort_limit);
    const double det = singularity_function(model, s.q, data);
    if (i == 0) first_det = det;
    if ((det > 0) != (first_det > 0)) r.det_sign_changes = true;
    r.min_abs_det_samples = std::min(r.min_abs_det_samples, std::abs(det));
    if (s.b) r.max_b_error = std::max(r.max_b_error, std::abs(*s.b * det - 1.0));
  }
  r.start_error = metric.distance(t.samples.front().q, t.samples.front().v, problem.start_q, problem.start_v);
  r.goal_error = metric.distance(t.samples.back().q, t.samples.back().v, problem.goal_q, problem.goal_v);
  if (r.has_junction)
    r.junction_gap = metric.distance(t.samples[junction].q, t.samples[junction].v,
                                     t.samples[junction + 1].q, t.samples[junction + 1].v);

  // Every interval: re-simulate independently and compare with the next sample.
  ProjectedRk4 rk4(model);
  r.min_abs_det_resimulated = r.min_abs_det_samples;
  for (int i = 0; i + 1 < r.samples; ++i) {
    if (i == junction) continue;
    const Sample& a = t.samples[i];
    const Sample& b = t.samples[i + 1];
    const double dt = b.t - a.t;
    if (dt <= 0.0) continue;
    VecX q = a.q, v = a.v;
    const int steps = std::max(1, static_cast<int>(std::ceil(dt / tol.resimulation_step)));
    try {
      for (int k = 0; k < steps; ++k) {
        rk4.step(model, q, v, a.u, dt / steps);
        const double det = singularity_function(model, q, data);
        if ((det > 0) != (first_det > 0)) r.det_sign_changes = true;
        r.min_abs_det_resimulated = std::min(r.min_abs_det_resimulated, std::abs(det));
      }
    } catch (const NumericalError& e) {
      r.failures.push_back(fmt::format("interval {}: re-simulation failed: {}", i, e.what()));
      continue;
    }
    double eq = 0.0, ev = 0.0;
    for (int j = 0; j < nq; ++j) {
      eq = std::max(eq, std::abs(wrapped(model.joints[j], q[j] - b.q[j])));
      ev = std::max(ev, std::abs(v[j] - b.v[j]));
    }
    if (eq > r.max_resimulation_q || ev > r.max_resimulation_v) r.worst_interval = i;
    r.max_resimulation_q = std::max(r.max_resimulation_q, eq);
    r.max_resimulation_v = std::max(r.max_resimulation_v, ev);
  }

  auto require = [&](bool ok, const std::string& what) {
    if (!ok) r.failures.push_back(what);
  };
  require(r.max_position_residual <= tol.constraint, "loop-closure residual over tolerance");
  require(r.max_velocity_residual <= tol.constraint, "velocity-constraint residual over tolerance");
  require(r.max_effort_ratio <= 1.0 + 1e-9, "an actuator force exceeds its limit");
  require(r.max_velocity_ratio <= 1.0 + 1e-9, "a joint velocity exceeds its limit");
  require(r.start_error <= tol.start, "first sample is not the start state");
  require(r.goal_error <= tol.goal, "last sample is not within the goal tolerance");
  require(!r.has_junction || r.junction_gap <= tol.junction, "junction gap over tolerance");
  require(r.max_resimulation_q <= tol.resimulation_q, "re-simulated positions disagree with the samples");
  require(r.max_resimulation_v <= tol.resimulation_v, "re-simulated velocities disagree with the samples");
  require(r.max_b_error <= tol.b_consistency, "recorded b is not 1 / det(Phi_r)");
  if (problem.avoidance.enabled) {
    require(!r.det_sign_changes, "det(Phi_r) changes sign: the motion crosses a forward singularity");
    require(r.min_abs_det_samples >= problem.avoidance.margin * (1.0 - 1e-9),
            "a sample is inside the singularity margin");
  }
  return r;
}

std::string format_report(const CheckReport& r, const Problem& problem) {
  const CheckTolerances& tol = r.tolerances;
  std::string out;
  auto line = [&](const std::string& what, const std::string& value, const std::string& bound) {
    out += fmt::format("  {:<40} {:>14}   {}\n", what, value, bound);
  };
  line("samples", std::to_string(r.samples), "");
  line("max loop-closure residual ||Phi||", fmt::format("{:.3e}", r.max_position_residual), fmt::format("<= {:.1e}", tol.constraint));
  line("max velocity residual ||Phi_q v||", fmt::format("{:.3e}", r.max_velocity_residual), fmt::format("<= {:.1e}", tol.constraint));
  line("max |u| / limit", fmt::format("{:.4f}", r.max_effort_ratio), "<= 1");
  line("max |dq/dt| / limit", fmt::format("{:.4f}", r.max_velocity_ratio), "<= 1");
  line("start error (metric)", fmt::format("{:.3e}", r.start_error), fmt::format("<= {:.1e}", tol.start));
  line("goal error (metric)", fmt::format("{:.4f}", r.goal_error), fmt::format("<= {:.4f}", tol.goal));
  if (r.has_junction)
    line("junction gap (metric)", fmt::format("{:.4f}", r.junction_gap), fmt::format("<= {:.4g}", tol.junction));
  line("min |det(Phi_r)| at samples", fmt::format("{:.4f}", r.min_abs_det_samples),
       problem.avoidance.enabled ? fmt::format(">= {:.4f} (margin)", problem.avoidance.margin) : "(avoidance off)");
  line("min |det(Phi_r)| re-simulated", fmt::format("{:.4f}", r.min_abs_det_resimulated), "(reported)");
  line("det(Phi_r) changes sign", r.det_sign_changes ? "yes" : "no",
       problem.avoidance.enabled ? "must be no" : "(avoidance off)");
  line("max |b det(Phi_r) - 1|", fmt::format("{:.3e}", r.max_b_error), fmt::format("<= {:.1e}", tol.b_consistency));
  line("max re-simulation error, positions", fmt::format("{:.3e}", r.max_resimulation_q), fmt::format("<= {:.1e}", tol.resimulation_q));
  line("max re-simulation error, rates", fmt::format("{:.3e}", r.max_resimulation_v), fmt::format("<= {:.1e}", tol.resimulation_v));
  for (const std::string& f : r.failures) out += "FAIL: " + f + "\n";
  out += r.passed() ? "check passed\n" : "check FAILED\n";
  return out;
}

}  // namespace kinoatlas
