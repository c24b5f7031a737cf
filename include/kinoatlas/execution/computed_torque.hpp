#pragma once
/// @file
/// Computed-torque control of a closed chain on its actuated joints:
///
///   u = ID(q, v, ddq*),   ddq*_a = ddq_ref_a + kp (a_ref - a) + kd (da_ref - da),
///
/// with ddq*_r following from the constraints (Phi_q ddq* = -d/dt(Phi_q) v)
/// and u saturated at the effort limits. The reference acceleration is the
/// model's forward dynamics at the reference state under its action. The
/// controller owns its workspace: no allocation per control step.

#include <kinoatlas/model/dynamics.hpp>

#include <Eigen/LU>

namespace kinoatlas {

class ComputedTorque {
 public:
  ComputedTorque(const Model& model, double kp, double kd);
  ComputedTorque(Model&&, double, double) = delete;  ///< would dangle

  /// The forces for the (estimated) state (q, v) to follow the reference
  /// (q_ref, v_ref) held under u_ref, into u (saturated). Throws
  /// NumericalError where inverse dynamics fails (a forward singularity).
  const VecX& control(const VecX& q, const VecX& v, const VecX& q_ref, const VecX& v_ref, const VecX& u_ref);

  const VecX& u() const { return u_; }
  bool saturated() const { return saturated_; }          // of the last control
  double effort_ratio() const { return effort_ratio_; }  // max |u_i| / limit_i before saturation

 private:
  void desired_acceleration(const VecX& q, const VecX& v, const VecX& q_ref, const VecX& v_ref);
  void saturate();

  const Model* model_;
  double kp_, kd_;
  VecX limit_;
  DynamicsData dynamics_;
  MatX phi_r_;
  Eigen::PartialPivLU<MatX> phi_r_lu_;
  VecX ddq_ref_, ddq_, rhs_, ddq_r_, u_;
  bool saturated_ = false;
  double effort_ratio_ = 0.0;
};

}  // namespace kinoatlas
