#include <kinoatlas/core/error.hpp>
#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include <fmt/format.h>

namespace kinoatlas {

Trajectory make_trajectory(const Model& model) {
  Trajectory t;
  t.model = model.name;
  t.coordinates = model.coordinate_names();
  t.actuated = model.actuated_names();
  return t;
}

void require_trajectory_of(const Model& model, const Trajectory& t) {
  const std::string source = source_name(t);
  if (t.model != model.name)
    throw InputError(source, 0, "model", fmt::format("trajectory is for '{}', the model is '{}'", t.model, model.name));
  if (t.coordinates != model.coordinate_names())
    throw InputError(source, 0, "coordinates", "do not match the model's joints");
  if (t.actuated != model.actuated_names())
    throw InputError(source, 0, "actuated", "do not match the model's actuated joints");
  if (t.samples.empty()) throw InputError(source, 0, "samples", "the trajectory has no samples");
}

Sample make_sample(const StateManifold& manifold, double t, const VecX& x, const VecX& u) {
  Sample s{t, manifold.q(x), manifold.v(x), u, std::nullopt};
  if (manifold.has_b()) s.b = manifold.b(x);
  return s;
}

}  // namespace kinoatlas
