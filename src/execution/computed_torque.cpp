#include <kinoatlas/execution/computed_torque.hpp>

#include <cmath>

namespace kinoatlas {

ComputedTorque::ComputedTorque(const Model& model, double kp, double kd)
    : model_(&model),
      kp_(kp),
      kd_(kd),
      limit_(effort_limits(model)),
      dynamics_(model),
      phi_r_(model.ne(), model.unactuated.size()),
      phi_r_lu_(static_cast<Eigen::Index>(model.unactuated.size())),
      ddq_ref_(model.nq()),
      ddq_(model.nq()),
      rhs_(model.ne()),
      ddq_r_(model.unactuated.size()),
      u_(model.na()) {}

// ddq* into ddq_: the reference acceleration corrected on the actuated
// joints, the unactuated ones from the constraints at (q, v).
void ComputedTorque::desired_acceleration(const VecX& q, const VecX& v, const VecX& q_ref, const VecX& v_ref) {
  const Model& model = *model_;
  ddq_.setZero();
  for (int a = 0; a < model.na(); ++a) {
    const int j = model.actuated[a];
    ddq_[j] = ddq_ref_[j] + kp_ * wrapped(model.joints[j], q_ref[j] - q[j]) + kd_ * (v_ref[j] - v[j]);
  }
  if (model.ne() == 0) return;
  compute_closure(model, q, &v, ClosureOrder::velocity, dynamics_.closure);
  unactuated_columns(model, dynamics_.closure.phi_q, phi_r_);
  rhs_ = -dynamics_.closure.phi_q_rate_v;
  rhs_.noalias() -= dynamics_.closure.phi_q * ddq_;
  phi_r_lu_.compute(phi_r_);
  ddq_r_ = phi_r_lu_.solve(rhs_);
  for (std::size_t r = 0; r < model.unactuated.size(); ++r) ddq_[model.unactuated[r]] = ddq_r_[r];
}

void ComputedTorque::saturate() {
  saturated_ = false;
  effort_ratio_ = 0.0;
  for (int a = 0; a < model_->na(); ++a) {
    effort_ratio_ = std::max(effort_ratio_, std::abs(u_[a]) / limit_[a]);
    if (std::abs(u_[a]) > limit_[a]) {
      u_[a] = std::copysign(limit_[a], u_[a]);
      saturated_ = true;
    }
  }
}

const VecX& ComputedTorque::control(const VecX& q, const VecX& v, const VecX& q_ref, const VecX& v_ref,
                                    const VecX& u_ref) {
  ddq_ref_ = forward_dynamics(*model_, q_ref, v_ref, u_ref, dynamics_);
  desired_acceleration(q, v, q_ref, v_ref);
  u_ = inverse_dynamics(*model_, q, v, ddq_, dynamics_);
  saturate();
  return u_;
}

}  // namespace kinoatlas
