#include <kinoatlas/core/box_quadratic.hpp>

#include <algorithm>
#include <cmath>

namespace kinoatlas {

BoxQuadratic::BoxQuadratic(int n) : system_(n, n), rhs_(n), direction_(n), held_(n), ldlt_(n) {}

void BoxQuadratic::minimise(const MatX& hessian, const VecX& gradient, const VecX& lo, const VecX& hi, VecX& x) {
  const int n = static_cast<int>(x.size());
  held_.setZero(n);
  for (int round = 0; round < 4 * n + 4; ++round) {
    // The minimiser over the free coordinates with the held ones fixed.
    system_ = hessian;
    rhs_ = -gradient;
    for (int i = 0; i < n; ++i) {
      if (held_[i] == 0) continue;
      rhs_ -= hessian.col(i) * x[i];
      system_.row(i).setZero();
      system_.col(i).setZero();
      system_(i, i) = 1.0;
    }
    for (int i = 0; i < n; ++i)
      if (held_[i] != 0) rhs_[i] = x[i];
    // Relative regularisation of the free ones (a held one stays exactly
    // at its bound); a coordinate with no effect at all goes to zero.
    for (int i = 0; i < n; ++i)
      if (held_[i] == 0) system_(i, i) = system_(i, i) > 0.0 ? system_(i, i) * (1.0 + 1e-12) : 1.0;
    ldlt_.compute(system_);
    direction_ = ldlt_.solve(rhs_);
    direction_ -= x;
    double step = 1.0;
    int blocking = -1;
    for (int i = 0; i < n; ++i) {
      if (held_[i] != 0 || direction_[i] == 0.0) continue;
      const double room = (direction_[i] > 0.0 ? hi[i] : lo[i]) - x[i];
      if (room / direction_[i] < step) {
        step = std::max(0.0, room / direction_[i]);
        blocking = i;
      }
    }
    x += step * direction_;
    if (blocking >= 0) {
      held_[blocking] = direction_[blocking] > 0.0 ? 1 : -1;
      x[blocking] = held_[blocking] > 0 ? hi[blocking] : lo[blocking];
      continue;
    }
    // Optimal over the free set: release a held coordinate that wants inwards.
    direction_.noalias() = hessian * x;  // the gradient at x
    direction_ += gradient;
    int release = -1;
    double worst = 0.0;
    for (int i = 0; i < n; ++i) {
      const double pull = held_[i] * direction_[i];  // > 0: descent points inside
      if (held_[i] != 0 && pull > worst + 1e-12 * (1.0 + std::abs(gradient[i]))) {
        worst = pull;
        release = i;
      }
    }
    if (release < 0) return;
    held_[release] = 0;
  }
}

}  // namespace kinoatlas
