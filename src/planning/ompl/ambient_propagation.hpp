#pragma once
// The propagation of the OMPL set-up a user would write without an atlas
// (the planner kinds ompl-*-ambient, the baseline of docs/RESULTS.md):
// classical RK4 on (q, v) in fixed steps of at most kAmbientStep, each
// followed by the projection back onto Phi = 0, Phi_q v = 0 (ProjectedRk4)
// and b = 1 / det(Phi_r) recomputed. A state is refused when it leaves the
// limits or the margin (state_limits), changes the sign of b, or comes
// closer than the clearance. States are checked at the steps only, as an
// OMPL validity checker would: no error control, no sweep bound.

#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include <functional>

namespace kinoatlas::detail {

inline constexpr double kAmbientStep = 2.5e-3;  // s

class AmbientPropagation {
 public:
  // `collisions` (optional, not owned) must outlive this; b_sign is the
  // start's side of the singularity (ignored without avoidance).
  AmbientPropagation(const StateManifold& manifold, CollisionChecker* collisions, double b_sign);

  // Advances x = (q, v[, b]) by `duration` > 0 seconds under u in equal
  // steps, calling on_step(t, x) after each. Returns false at the first
  // refused step, with x left at the last accepted state.
  bool propagate(VecX& x, const VecX& u, double duration, const std::function<void(double, const VecX&)>& on_step = {});

  // Whether x is a state the search may keep (limits, margin, side, clearance).
  bool valid(Eigen::Ref<const VecX> x);

 private:
  const StateManifold& manifold_;
  CollisionChecker* collisions_;
  double b_sign_;
  ProjectedRk4 rk4_;
  VecX q_, v_, next_;
};

}  // namespace kinoatlas::detail
