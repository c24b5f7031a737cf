#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

namespace kinoatlas {

Trajectory make_trajectory(const Model& model) {
  Trajectory t;
  t.model = model.name;
  t.coordinates = model.coordinate_names();
  t.actuated = model.actuated_names();
  return t;
}

Sample make_sample(const StateManifold& manifold, double t, const VecX& x, const VecX& u) {
  Sample s{t, manifold.q(x), manifold.v(x), u, std::nullopt};
  if (manifold.has_b()) s.b = manifold.b(x);
  return s;
}

}  // namespace kinoatlas
