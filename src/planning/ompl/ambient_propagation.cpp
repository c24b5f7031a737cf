#include "ambient_propagation.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/manifold/integrator.hpp>

#include <cmath>

namespace kinoatlas::detail {

AmbientPropagation::AmbientPropagation(const StateManifold& manifold, CollisionChecker* collisions, double b_sign)
    : manifold_(manifold),
      collisions_(collisions),
      b_sign_(b_sign),
      rk4_(manifold.model()),
      q_(manifold.model().nq()),
      v_(manifold.model().nq()),
      next_(manifold.ambient_dim()) {}

bool AmbientPropagation::valid(Eigen::Ref<const VecX> x) {
  if (!x.allFinite() || state_limits(manifold_, x) != StepStatus::ok) return false;
  if (manifold_.has_b() && x[2 * manifold_.model().nq()] * b_sign_ <= 0.0) return false;
  return collisions_ == nullptr || collisions_->pairs().empty() ||
         collisions_->distance(VecX(x.head(manifold_.model().nq()))).distance >= collisions_->clearance();
}

bool AmbientPropagation::propagate(VecX& x, const VecX& u, double duration,
                                   const std::function<void(double, const VecX&)>& on_step) {
  const Model& model = manifold_.model();
  const long steps = std::max(1L, static_cast<long>(std::ceil(duration / kAmbientStep - 1e-9)));
  const double h = duration / static_cast<double>(steps);
  q_ = manifold_.q(x);
  v_ = manifold_.v(x);
  for (long k = 1; k <= steps; ++k) {
    try {
      rk4_.step(model, q_, v_, u, h);
      next_.head(model.nq()) = q_;
      next_.segment(model.nq(), model.nq()) = v_;
      if (manifold_.has_b()) next_[2 * model.nq()] = manifold_.b_of(q_, rk4_.dynamics);
      if (!valid(next_)) return false;
      x = next_;
    } catch (const NumericalError&) {
      return false;  // the projection or the dynamics failed: a singular state
    }
    if (on_step) on_step(static_cast<double>(k) * h, x);
  }
  return true;
}

}  // namespace kinoatlas::detail
