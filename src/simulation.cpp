#include <kinoatlas/error.hpp>
#include <kinoatlas/projection.hpp>
#include <kinoatlas/simulation.hpp>

#include <cmath>

namespace kinoatlas {

ProjectedRk4::ProjectedRk4(const Model& model)
    : dynamics(model), q_stage(model.nq()), v_stage(model.nq()) {
  for (int i = 0; i < 4; ++i) {
    kq[i] = VecX::Zero(model.nq());
    kv[i] = VecX::Zero(model.nq());
  }
}

void ProjectedRk4::step_unprojected(const Model& model, VecX& q, VecX& v, const VecX& u,
                                    double h) {
  static constexpr double stage_weight[4] = {0.0, 0.5, 0.5, 1.0};
  for (int s = 0; s < 4; ++s) {
    q_stage = q;
    v_stage = v;
    if (s > 0) {
      q_stage.noalias() += stage_weight[s] * h * kq[s - 1];
      v_stage.noalias() += stage_weight[s] * h * kv[s - 1];
    }
    kq[s] = v_stage;
    kv[s] = forward_dynamics(model, q_stage, v_stage, u, dynamics);
  }
  q.noalias() += (h / 6.0) * (kq[0] + 2.0 * kq[1] + 2.0 * kq[2] + kq[3]);
  v.noalias() += (h / 6.0) * (kv[0] + 2.0 * kv[1] + 2.0 * kv[2] + kv[3]);
}

void ProjectedRk4::step(const Model& model, VecX& q, VecX& v, const VecX& u, double h) {
  step_unprojected(model, q, v, u, h);
  project_position(model, q, dynamics.closure);
  project_velocity(model, q, v, dynamics.closure);
}

Trajectory simulate_projected_rk4(const Model& model, const SimulationRequest& request) {
  Trajectory trajectory = make_trajectory(model);
  ProjectedRk4 integrator(model);
  VecX q = request.q0, v = request.v0;
  const int steps = std::max(1, static_cast<int>(std::ceil(request.duration / request.step - 1e-9)));
  const double h = request.duration / steps;
  trajectory.samples.push_back({0.0, q, v, request.u, std::nullopt});
  for (int i = 1; i <= steps; ++i) {
    try {
      integrator.step(model, q, v, request.u, h);
    } catch (const NumericalError& e) {
      trajectory.success = false;
      trajectory.extra["message"] = e.what();
      break;
    }
    trajectory.samples.push_back({i * h, q, v, request.u, std::nullopt});
  }
  return trajectory;
}

}  // namespace kinoatlas

namespace kinoatlas {

Trajectory simulate(const Model& model, const SimulationRequest& request) {
  const StateManifold manifold(model, request.avoidance);
  require_outside_margin(model, request.q0, request.avoidance, {"", 0, "q0", "v0"});
  DynamicsData dynamics(model);
  Atlas atlas(manifold, request.atlas);
  IntegratorSettings settings;
  settings.method = request.method;
  settings.step = request.step;
  LocalIntegrator integrator(atlas, settings);

  Trajectory trajectory = make_trajectory(model);
  auto record = [&](double t, const VecX& x) {
    trajectory.samples.push_back(make_sample(manifold, t, x, request.u));
  };
  ManifoldState state{manifold.state_of(request.q0, request.v0, dynamics), -1};
  record(0.0, state.x);
  double elapsed = 0.0;
  const StepStatus status = integrator.integrate(
      state, request.u, request.duration, elapsed,
      [&](double t, const ManifoldState& s) { record(t, s.x); });
  if (status != StepStatus::ok) {
    trajectory.success = false;
    trajectory.extra["message"] = to_string(status);
  }
  trajectory.extra["singularity_avoidance"] = manifold.has_b();
  trajectory.extra["integrator"] = to_string(request.method);
  trajectory.extra["charts"] = atlas.size();
  return trajectory;
}

}  // namespace kinoatlas
