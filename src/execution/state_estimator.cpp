#include <kinoatlas/execution/state_estimator.hpp>

#include <cmath>

namespace kinoatlas {

const char* to_string(EstimateStatus status) {
  switch (status) {
    case EstimateStatus::ok:
      return "ok";
    case EstimateStatus::near_singularity:
      return "near a forward singularity";
    case EstimateStatus::not_converged:
      return "forward kinematics did not converge";
  }
  return "?";
}

ActuatorStateEstimator::ActuatorStateEstimator(const Model& model, double min_abs_det)
    : model_(&model),
      min_abs_det_(min_abs_det),
      closure_(model),
      phi_r_(model.ne(), model.unactuated.size()),
      phi_a_(model.ne(), model.na()),
      q_(VecX::Zero(model.nq())),
      v_(VecX::Zero(model.nq())) {}

void ActuatorStateEstimator::reset(const VecX& q) { q_ = q; }

EstimateStatus ActuatorStateEstimator::estimate(const VecX& qa, const VecX& va) {
  const Model& m = *model_;
  for (int i = 0; i < m.na(); ++i) {
    q_[m.actuated[i]] = qa[i];
    v_[m.actuated[i]] = va[i];
  }
  if (m.ne() == 0) {
    det_ = 1.0;
    return EstimateStatus::ok;
  }
  const int nr = static_cast<int>(m.unactuated.size());
  bool converged = false;
  for (int it = 0; it < 20 && !converged; ++it) {
    compute_closure(m, q_, nullptr, ClosureOrder::jacobian, closure_);
    if (!closure_.phi.allFinite()) return EstimateStatus::not_converged;
    unactuated_columns(m, closure_.phi_q, phi_r_);
    lu_.compute(phi_r_);
    det_ = lu_.determinant();
    if (!(std::abs(det_) >= min_abs_det_)) return EstimateStatus::near_singularity;
    converged = closure_.phi.norm() < 1e-12;
    if (converged) break;
    const VecX step = lu_.solve(closure_.phi);
    for (int r = 0; r < nr; ++r) q_[m.unactuated[r]] -= step[r];
  }
  if (!converged) return EstimateStatus::not_converged;
  for (int i = 0; i < m.na(); ++i) phi_a_.col(i) = closure_.phi_q.col(m.actuated[i]);
  const VecX vr = -lu_.solve(phi_a_ * va);
  for (int r = 0; r < nr; ++r) v_[m.unactuated[r]] = vr[r];
  return EstimateStatus::ok;
}

}  // namespace kinoatlas
