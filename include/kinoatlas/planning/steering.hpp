#pragma once
/// @file
/// Linearised steering: an action chosen towards a target instead of at random.
///
/// At a state (q, v) the accelerations are affine in the actuator forces,
/// ddq = a0 + A u (A from one forward dynamics per actuator). Holding u for
/// a time T under that constant acceleration predicts
///
///   q(T) = q + v T + A' (a0 + A u) T^2 / 2,   v(T) = v + (a0 + A u) T,
///
/// and the action returned minimises the planner metric's distance from the
/// prediction to the target within the effort limits: a box-constrained
/// least-squares problem in n_a unknowns, solved exactly by an active-set
/// method (it is convex; core/box_quadratic.hpp). T may be negative (a
/// backward tree). The prediction is first order, so the planner still
/// simulates the true motion and keeps the candidate only if it comes
/// closest.

#include <kinoatlas/core/box_quadratic.hpp>
#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/manifold/metric.hpp>

namespace kinoatlas {

class LinearisedSteering {
 public:
  LinearisedSteering(const Model& model, const StateMetric& metric);
  LinearisedSteering(Model&&, const StateMetric&) = delete;  ///< would dangle
  LinearisedSteering(const Model&, StateMetric&&) = delete;

  /// The accelerations' affine model ddq = a0 + A u at state x (its (q, v)
  /// part); false when the dynamics at x are singular. One linearisation
  /// serves every horizon and target from x.
  bool linearise(Eigen::Ref<const VecX> x);
  /// The linearisation as doubles (a0, then A column by column), to keep
  /// per state: linearisation_size() of them.
  int linearisation_size() const { return static_cast<int>(a0_.size() + effect_.size()); }
  void save_linearisation(double* out) const;
  /// As linearise(x) after the linearisation `saved` was saved at x: the
  /// same numbers, without the dynamics.
  void load_linearisation(Eigen::Ref<const VecX> x, const double* saved);
  /// The action for holding time `time` from the linearised state towards
  /// the target (its (q, v) part). Requires a successful linearise().
  bool action(Eigen::Ref<const VecX> target, double time, VecX& u);
  /// Both: the action from state x.
  bool action(Eigen::Ref<const VecX> x, Eigen::Ref<const VecX> target, double time, VecX& u) {
    return linearise(x) && action(target, time, u);
  }
  /// The metric distance from the last action's prediction to its target
  /// (the first-order model's, not the simulated motion's).
  double predicted_distance() const { return predicted_distance_; }

 private:
  const Model* model_;
  const StateMetric* metric_;
  DynamicsData data_;
  VecX q_, v_, limit_, lower_;  ///< lower_ = -limit_
  VecX a0_, predicted_, residual_;
  MatX effect_;    ///< d ddq / d u, nq x na
  MatX jacobian_;  ///< d (weighted predicted difference) / d u, 2 nq x na
  MatX hessian_;
  VecX gradient_;
  VecX unit_;  ///< one actuator's unit force, for A's columns
  BoxQuadratic box_;
  double predicted_distance_ = 0.0;
};

}  // namespace kinoatlas
