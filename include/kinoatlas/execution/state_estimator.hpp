#pragma once
/// @file
/// The full state from the actuated joints alone (forward kinematics).
///
/// A controller that senses only the actuated joints recovers the others
/// from the loop-closure equations: Newton on Phi(q) = 0 over the unactuated
/// coordinates, continuing from the previous estimate so that it stays in
/// the current assembly mode; then v_r = -Phi_r^-1 Phi_a v_a. Both need
/// Phi_r invertible: the estimate degenerates exactly at forward
/// singularities, and says so.

#include <kinoatlas/model/closure.hpp>

#include <Eigen/LU>

namespace kinoatlas {

enum class EstimateStatus {
  ok,
  near_singularity,  ///< |det(Phi_r)| below the threshold: the estimate is not trusted
  not_converged      // Newton did not close the loops
};
const char* to_string(EstimateStatus status);

class ActuatorStateEstimator {
 public:
  /// `min_abs_det`: below it the estimate is reported as near a singularity.
  explicit ActuatorStateEstimator(const Model& model, double min_abs_det = 1e-6);
  explicit ActuatorStateEstimator(Model&&, double = 1e-6) = delete;  ///< would dangle

  /// The configuration to continue from (its assembly mode is kept).
  void reset(const VecX& q);
  /// From the actuated positions and velocities (in the order of model.actuated).
  EstimateStatus estimate(const VecX& qa, const VecX& va);

  const VecX& q() const { return q_; }
  const VecX& v() const { return v_; }
  double det() const { return det_; }  // det(Phi_r) at the estimate

 private:
  const Model* model_;
  double min_abs_det_;
  ClosureData closure_;
  MatX phi_r_, phi_a_;
  Eigen::PartialPivLU<MatX> lu_;
  VecX q_, v_;
  double det_ = 1.0;
};

}  // namespace kinoatlas
