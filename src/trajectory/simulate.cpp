#include <kinoatlas/manifold/atlas.hpp>
#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/trajectory/simulate.hpp>
#include <kinoatlas/core/error.hpp>

#include <fmt/format.h>

#include <tuple>

namespace kinoatlas {

namespace {

void require_in_range(const Model& model, const SimulationRequest& r) {
  for (const auto& [x, field, n] :
       {std::tuple{&r.q0, "q0", model.nq()}, std::tuple{&r.v0, "v0", model.nq()}, std::tuple{&r.u, "u", model.na()}})
    if (x->size() != n)
      throw InputError("", 0, field, fmt::format("has {} values, model '{}' needs {}", x->size(), model.name, n));
  if (!(r.duration > 0.0 && r.duration <= 1e4)) throw InputError("", 0, "duration", "must be in (0, 1e4] s");
  if (!(r.step >= 1e-5 && r.step <= 0.05)) throw InputError("", 0, "step", "must be in [1e-5, 0.05] s");
  if (r.duration / r.step > kMaxSimulationSteps)
    throw InputError(
        "", 0, "duration",
        fmt::format("{} s at a step of {} s is more than {:.0e} steps", r.duration, r.step, kMaxSimulationSteps));
  if (!(r.u.array().abs() <= 1e6).all()) throw InputError("", 0, "u", "must be finite, within [-1e6, 1e6]");
}

}  // namespace

SimulationResult simulate(const Model& model, const SimulationRequest& request) {
  require_in_range(model, request);
  const StateManifold manifold(model, request.avoidance);
  require_outside_margin(model, request.q0, request.avoidance, {"", 0, "q0", "v0"});
  DynamicsData dynamics(model);
  Atlas atlas(manifold, request.atlas);
  IntegratorSettings settings;
  settings.method = request.method;
  settings.step = request.step;
  LocalIntegrator integrator(atlas, settings);

  SimulationResult result;
  result.trajectory = make_trajectory(model);
  auto record = [&](double t, const VecX& x) {
    result.trajectory.samples.push_back(make_sample(manifold, t, x, request.u));
  };
  ManifoldState state{manifold.state_of(request.q0, request.v0, dynamics), -1};
  record(0.0, state.x);
  double elapsed = 0.0;
  const StepStatus status = integrator.integrate(state, request.u, request.duration, elapsed,
                                                 [&](double t, const ManifoldState& s) { record(t, s.x); });
  if (status != StepStatus::ok) {
    result.completed = false;
    result.message = to_string(status);
  }
  result.singularity_avoidance = manifold.has_b();
  result.method = request.method;
  result.charts = atlas.size();
  return result;
}

}  // namespace kinoatlas
