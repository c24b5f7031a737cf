#include <kinoatlas/core/error.hpp>
#include <kinoatlas/planning/steering.hpp>

#include <algorithm>
#include <cmath>

namespace kinoatlas {

LinearisedSteering::LinearisedSteering(const Model& model, const StateMetric& metric)
    : model_(&model), metric_(&metric), data_(model), box_(model.na()) {
  const int nq = model.nq(), na = model.na();
  q_.resize(nq);
  v_.resize(nq);
  limit_ = effort_limits(model);
  lower_ = -limit_;
  a0_.resize(nq);
  predicted_.resize(2 * nq);
  residual_.resize(2 * nq);
  effect_.resize(nq, na);
  jacobian_.resize(2 * nq, na);
  hessian_.resize(na, na);
  gradient_.resize(na);
  unit_.resize(na);
}

bool LinearisedSteering::linearise(Eigen::Ref<const VecX> x) {
  const int nq = model_->nq(), na = model_->na();
  q_ = x.head(nq);
  v_ = x.segment(nq, nq);
  unit_.setZero(na);
  try {
    compute_mass_and_bias(*model_, q_, v_, data_);
    a0_ = solve_forward_dynamics(*model_, unit_, data_);
    for (int i = 0; i < na; ++i) {
      unit_[i] = 1.0;
      effect_.col(i) = solve_forward_dynamics(*model_, unit_, data_) - a0_;
      unit_[i] = 0.0;
    }
  } catch (const NumericalError&) {
    return false;
  }
  return true;
}

void LinearisedSteering::save_linearisation(double* out) const {
  std::copy_n(a0_.data(), a0_.size(), out);
  std::copy_n(effect_.data(), effect_.size(), out + a0_.size());
}

void LinearisedSteering::load_linearisation(Eigen::Ref<const VecX> x, const double* saved) {
  const int nq = model_->nq();
  q_ = x.head(nq);
  v_ = x.segment(nq, nq);
  std::copy_n(saved, a0_.size(), a0_.data());
  std::copy_n(saved + a0_.size(), effect_.size(), effect_.data());
}

bool LinearisedSteering::action(Eigen::Ref<const VecX> target, double time, VecX& u) {
  const int nq = model_->nq(), na = model_->na();
  u.setZero(na);
  // The prediction with u = 0, and how each force moves it (weighted like
  // the metric: differences of the weighted coordinates are linear in u).
  predicted_.head(nq) = q_ + time * v_ + 0.5 * time * time * a0_;
  predicted_.tail(nq) = v_ + time * a0_;
  metric_->difference(predicted_, target, residual_);
  const VecX& weight = metric_->weights();
  for (int i = 0; i < na; ++i) {
    jacobian_.col(i).head(nq) = weight.head(nq).cwiseProduct(0.5 * time * time * effect_.col(i));
    jacobian_.col(i).tail(nq) = weight.tail(nq).cwiseProduct(time * effect_.col(i));
  }
  hessian_.noalias() = jacobian_.transpose() * jacobian_;
  gradient_.noalias() = jacobian_.transpose() * residual_;
  box_.minimise(hessian_, gradient_, lower_, limit_, u);
  residual_.noalias() += jacobian_ * u;
  predicted_distance_ = residual_.norm();
  return u.allFinite();
}

}  // namespace kinoatlas
