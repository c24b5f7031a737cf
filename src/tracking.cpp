#include <kinoatlas/dynamics.hpp>
#include <kinoatlas/error.hpp>
#include <kinoatlas/simulation.hpp>
#include <kinoatlas/state_estimator.hpp>
#include <kinoatlas/tracking.hpp>

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <random>

namespace kinoatlas {

TrackingResult track(const Model& model, const Trajectory& plan, PhysicsEngine& robot,
                     const TrackingSettings& settings) {
  if (plan.samples.size() < 2) throw InputError("trajectory", 0, "samples", "needs at least two samples");
  if (plan.coordinates != model.coordinate_names())
    throw InputError("trajectory", 0, "coordinates", "do not match the model's joints");
  if (!(settings.step > 0.0)) throw InputError("command line", 0, "--step", "must be positive");
  const int na = model.na(), nq = model.nq();
  TrackingResult result;
  TrackingReport& report = result.report;
  result.executed = make_trajectory(model);

  DynamicsData dynamics(model);
  ProjectedRk4 reference(model);
  ActuatorStateEstimator estimator(model);
  std::mt19937_64 rng(settings.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const VecX limit = effort_limits(model);

  // The robot starts at the plan's start, off by initial_error in every
  // actuated joint (the rest by forward kinematics, same assembly mode).
  const Sample& first = plan.samples.front();
  VecX q = first.q, v = first.v;
  {
    ActuatorStateEstimator start(model);
    start.reset(first.q);
    VecX qa(na), va(na);
    for (int a = 0; a < na; ++a) {
      qa[a] = first.q[model.actuated[a]] + settings.initial_error;
      va[a] = first.v[model.actuated[a]];
    }
    if (start.estimate(qa, va) != EstimateStatus::ok)
      throw InputError("command line", 0, "--initial-error", "the perturbed start cannot be assembled");
    q = start.q();
    v = start.v();
  }
  robot.reset(q, v);
  robot.state(q, v);
  estimator.reset(q);

  VecX qa(na), va(na), u(na), q_ref, v_ref, ddq(nq);
  MatX phi_r(model.ne(), model.unactuated.size());
  double t = first.t, sum_sq = 0.0;
  report.min_abs_det = std::numeric_limits<double>::infinity();
  // (q, v) always hold the robot's current state: read after reset and after every step.
  auto record = [&](const VecX& u_applied) {
    result.executed.samples.push_back({t, q, v, u_applied, std::nullopt});
  };

  for (std::size_t i = 0; i + 1 < plan.samples.size() && report.message.empty(); ++i) {
    const Sample& s = plan.samples[i];
    const double dt = plan.samples[i + 1].t - s.t;
    if (dt <= 1e-12) continue;  // the junction's zero-length interval
    const int n = std::max(1, static_cast<int>(std::ceil(dt / settings.step - 1e-9)));
    const double h = dt / n;
    q_ref = s.q;
    v_ref = s.v;
    for (int k = 0; k < n; ++k) {
      if (settings.feedback) {
        for (int a = 0; a < na; ++a) {
          qa[a] = q[model.actuated[a]] + settings.sensor_noise * noise(rng);
          va[a] = v[model.actuated[a]] + settings.sensor_noise * noise(rng);
        }
        const EstimateStatus status = estimator.estimate(qa, va);
        if (status != EstimateStatus::ok) {
          report.estimator_failed = true;
          report.message = fmt::format("t = {:.3f} s: the state estimate failed: {}", t, to_string(status));
          break;
        }
        // Reference acceleration, then the commanded one of the actuated joints.
        const VecX ddq_ref = forward_dynamics(model, q_ref, v_ref, s.u, dynamics);
        compute_closure(model, estimator.q(), &estimator.v(), ClosureOrder::velocity, dynamics.closure);
        VecX ddq_a(na);
        for (int a = 0; a < na; ++a) {
          const int j = model.actuated[a];
          ddq_a[a] = ddq_ref[j] + settings.kp * wrapped(model.joints[j], q_ref[j] - estimator.q()[j]) +
                     settings.kd * (v_ref[j] - estimator.v()[j]);
        }
        // The unactuated accelerations follow from Phi_q ddq = -d/dt(Phi_q) v.
        ddq.setZero();
        for (int a = 0; a < na; ++a) ddq[model.actuated[a]] = ddq_a[a];
        if (model.ne() > 0) {
          unactuated_columns(model, dynamics.closure.phi_q, phi_r);
          const VecX rhs = -dynamics.closure.phi_q_rate_v - dynamics.closure.phi_q * ddq;
          const VecX ddq_r = phi_r.partialPivLu().solve(rhs);
          for (std::size_t r = 0; r < model.unactuated.size(); ++r) ddq[model.unactuated[r]] = ddq_r[r];
        }
        try {
          u = inverse_dynamics(model, estimator.q(), estimator.v(), ddq, dynamics);
        } catch (const NumericalError& e) {
          report.estimator_failed = true;
          report.message = fmt::format("t = {:.3f} s: inverse dynamics failed: {}", t, e.what());
          break;
        }
        bool saturated = false;
        for (int a = 0; a < na; ++a) {
          report.max_effort_ratio = std::max(report.max_effort_ratio, std::abs(u[a]) / limit[a]);
          if (std::abs(u[a]) > limit[a]) {
            u[a] = std::copysign(limit[a], u[a]);
            saturated = true;
          }
        }
        if (saturated) ++report.saturated_steps;
      } else {
        u = s.u;
        for (int a = 0; a < na; ++a)
          report.max_effort_ratio = std::max(report.max_effort_ratio, std::abs(u[a]) / limit[a]);
      }
      record(u);
      try {
        robot.step(u, h);
        reference.step(model, q_ref, v_ref, s.u, h);
      } catch (const NumericalError& e) {
        report.engine_failed = true;
        report.message = fmt::format("t = {:.3f} s: the simulation failed: {}", t, e.what());
        result.executed.samples.pop_back();
        break;
      }
      t += h;
      ++report.steps;
      // Errors after the step, against the reference at the same time.
      robot.state(q, v);
      double error = 0.0, full = 0.0;
      for (int j = 0; j < nq; ++j) {
        const double e = std::abs(wrapped(model.joints[j], q[j] - q_ref[j]));
        full = std::max(full, e);
        if (model.joints[j].actuated) error = std::max(error, e);
        report.max_velocity_error = std::max(report.max_velocity_error, std::abs(v[j] - v_ref[j]));
      }
      report.max_error = std::max(report.max_error, error);
      report.max_full_error = std::max(report.max_full_error, full);
      report.final_error = error;
      sum_sq += error * error;
      report.max_loop_residual = std::max(report.max_loop_residual, robot.loop_residual());
      report.min_abs_det = std::min(report.min_abs_det, std::abs(singularity_function(model, q, dynamics)));
    }
  }
  record(VecX::Zero(na));
  report.rms_error = report.steps > 0 ? std::sqrt(sum_sq / report.steps) : 0.0;
  result.executed.success = report.message.empty();
  result.executed.extra["engine"] = robot.name();
  result.executed.extra["tracking"] = to_json(report);
  if (!report.message.empty()) result.executed.extra["message"] = report.message;
  return result;
}

nlohmann::json to_json(const TrackingReport& r) {
  return {{"steps", r.steps},
          {"saturated_steps", r.saturated_steps},
          {"saturated_fraction", r.steps > 0 ? static_cast<double>(r.saturated_steps) / r.steps : 0.0},
          {"max_error", r.max_error},
          {"rms_error", r.rms_error},
          {"final_error", r.final_error},
          {"max_full_error", r.max_full_error},
          {"max_velocity_error", r.max_velocity_error},
          {"max_effort_ratio", r.max_effort_ratio},
          {"max_loop_residual", r.max_loop_residual},
          {"min_abs_det", r.min_abs_det},
          {"estimator_failed", r.estimator_failed},
          {"engine_failed", r.engine_failed}};
}

}  // namespace kinoatlas
