#include <kinoatlas/core/error.hpp>
#include <kinoatlas/planning/steering.hpp>

#include <algorithm>
#include <cmath>

namespace kinoatlas {

LinearisedSteering::LinearisedSteering(const Model& model, const StateMetric& metric)
    : model_(&model), metric_(&metric), data_(model) {
  const int nq = model.nq(), na = model.na();
  q_.resize(nq);
  v_.resize(nq);
  limit_ = effort_limits(model);
  a0_.resize(nq);
  predicted_.resize(2 * nq);
  residual_.resize(2 * nq);
  effect_.resize(nq, na);
  jacobian_.resize(2 * nq, na);
  hessian_.resize(na, na);
  gradient_.resize(na);
  system_.resize(na, na);
  rhs_.resize(na);
  unit_.resize(na);
  direction_.resize(na);
  held_.resize(na);
  ldlt_ = Eigen::LDLT<MatX>(na);
}

// A primal active-set method for min 1/2 u'Hu + g'u over |u_i| <= limit_i
// (convex): u stays feasible; each round moves towards the minimiser over
// the free forces until a bound blocks (that force is then held there), and
// releases the held force whose multiplier has the wrong sign once none
// blocks. It ends in at most a few rounds per force.
void LinearisedSteering::minimise_in_box(VecX& u) {
  const int na = static_cast<int>(u.size());
  held_.setZero();  // 0 free, -1 at the lower limit, +1 at the upper
  for (int round = 0; round < 4 * na + 4; ++round) {
    // The minimiser over the free forces with the held ones fixed.
    system_ = hessian_;
    rhs_ = -gradient_;
    for (int i = 0; i < na; ++i) {
      if (held_[i] == 0) continue;
      rhs_ -= hessian_.col(i) * u[i];
      system_.row(i).setZero();
      system_.col(i).setZero();
      system_(i, i) = 1.0;
    }
    for (int i = 0; i < na; ++i)
      if (held_[i] != 0) rhs_[i] = u[i];
    // Relative regularisation; a force with no effect at all goes to zero.
    for (int i = 0; i < na; ++i) system_(i, i) = system_(i, i) > 0.0 ? system_(i, i) * (1.0 + 1e-12) : 1.0;
    ldlt_.compute(system_);
    direction_ = ldlt_.solve(rhs_) - u;
    double step = 1.0;
    int blocking = -1;
    for (int i = 0; i < na; ++i) {
      if (held_[i] != 0 || direction_[i] == 0.0) continue;
      const double room = (direction_[i] > 0.0 ? limit_[i] : -limit_[i]) - u[i];
      if (room / direction_[i] < step) {
        step = std::max(0.0, room / direction_[i]);
        blocking = i;
      }
    }
    u += step * direction_;
    if (blocking >= 0) {
      held_[blocking] = direction_[blocking] > 0.0 ? 1 : -1;
      u[blocking] = held_[blocking] * limit_[blocking];
      continue;
    }
    // Optimal over the free set: release a held force that wants inwards.
    direction_.noalias() = hessian_ * u + gradient_;  // the gradient at u
    int release = -1;
    double worst = 0.0;
    for (int i = 0; i < na; ++i) {
      const double pull = held_[i] * direction_[i];  // > 0: descent points inside
      if (held_[i] != 0 && pull > worst + 1e-12 * (1.0 + std::abs(gradient_[i]))) {
        worst = pull;
        release = i;
      }
    }
    if (release < 0) return;
    held_[release] = 0;
  }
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
  minimise_in_box(u);
  residual_.noalias() += jacobian_ * u;
  predicted_distance_ = residual_.norm();
  return u.allFinite();
}

}  // namespace kinoatlas
