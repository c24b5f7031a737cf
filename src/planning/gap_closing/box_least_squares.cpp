#include "box_least_squares.hpp"

#include <kinoatlas/core/box_quadratic.hpp>

#include <algorithm>
#include <limits>
#include <vector>

namespace kinoatlas {

namespace {

// Tuning (chosen on the gap closing of the throw and the lift).
constexpr double kDifferenceStep = 1e-6;  // forward differences, in the parameters' units
constexpr double kInitialDamping = 1e-3;
constexpr double kDampingDecrease = 3.0;  // after a successful step
constexpr double kDampingIncrease = 4.0;  // after a failed step
constexpr double kMinDamping = 1e-9, kMaxDamping = 1e8;
// A solve that has stalled (less than 10% progress in 20 steps) sits in a
// local minimum: more steps would not help (the gap closer then tries more
// actions).
constexpr int kStallWindow = 20;
constexpr double kStallRatio = 0.9;
// A solve that has not cut |r| to a third within its first ten steps is
// given up: on the throw (seeds 1-20) each of the 13 16-action
// gap closings that succeeded was below that by then, and 56 of the 67 that
// failed were above it, after which they took about 14 fresh Jacobians (48
// simulations each) on average to fail.
constexpr int kEarlySteps = 10;
constexpr double kEarlyRatio = 1.0 / 3.0;

}  // namespace

bool forward_differences(const Residual& residual, const VecX& p, const VecX& r, const VecX& hi, int begin, int end,
                         const Termination& termination, MatX& jacobian, long& evaluations) {
  VecX p_i = p, r_i(r.size());
  for (int i = begin; i < end; ++i) {
    if (termination()) return false;
    const double h = p[i] + kDifferenceStep <= hi[i] ? kDifferenceStep : -kDifferenceStep;  // stay in the box
    p_i[i] += h;
    ++evaluations;
    if (!residual(p_i, r_i)) return false;
    jacobian.col(i) = (r_i - r) / h;
    p_i[i] = p[i];
  }
  return true;
}

namespace {

// The damped step within the box, solved as the box-constrained quadratic it
// is: a step taken without the bounds and clipped to them is not a descent
// direction, and most of a bang-bang plan's forces start at their limits (on
// the throw's seeds 1-40: 13 meetings given up instead of 115).
class DampedBoxStep {
 public:
  explicit DampedBoxStep(int n) : normal_(n, n), system_(n, n), gradient_(n), step_(n), lo_(n), hi_(n), box_(n) {}

  // The trial point: p plus the step that minimises the damped model of
  // |r + J step|^2 with p + step inside [lo, hi].
  void trial(const MatX& jacobian, const VecX& r, double damping, const VecX& lo, const VecX& hi, const VecX& p,
             VecX& out) {
    normal_.noalias() = jacobian.transpose() * jacobian;
    gradient_.noalias() = jacobian.transpose() * r;
    system_ = normal_;
    system_.diagonal().array() += damping * (1.0 + normal_.diagonal().array());
    lo_ = lo - p;
    hi_ = hi - p;
    step_.setZero();
    box_.minimise(system_, gradient_, lo_, hi_, step_);
    out = (p + step_).cwiseMax(lo).cwiseMin(hi);
  }

 private:
  MatX normal_, system_;
  VecX gradient_, step_, lo_, hi_;
  BoxQuadratic box_;
};

// A solve that stalls, or starts too slowly, is given up (kStallWindow, kEarlySteps).
bool hopeless(const std::vector<double>& history) {
  const int it = static_cast<int>(history.size()) - 1;
  if (it >= kStallWindow && history[it] > kStallRatio * history[it - kStallWindow]) return true;
  return it == kEarlySteps && history[it] > kEarlyRatio * history[0];
}

}  // namespace

// A step that fails with a Broyden-updated Jacobian is retried with more
// damping, the Jacobian updated with the failed trial's secant as well,
// before a fresh Jacobian is taken: a retry costs one evaluation, a fresh
// Jacobian one per parameter (48 for the gap closer's 16 actions). On the
// throw (seeds 1-80) 2 retries take 0.85x the time of 4 and close as many;
// none, 1.2x the time of 2.
BoxLeastSquaresResult box_least_squares(const Residual& residual, const VecX& lo, const VecX& hi, int rows,
                                        const BoxLeastSquaresSettings& settings, const Termination& termination,
                                        VecX& p, const Jacobian& jacobian_of) {
  BoxLeastSquaresResult result;
  const int n = static_cast<int>(p.size());
  VecX r(rows), r_trial(rows), trial(n);
  MatX jacobian(rows, n);
  DampedBoxStep damped_step(n);
  auto evaluate = [&](const VecX& at, VecX& out) {
    ++result.evaluations;
    return residual(at, out);
  };
  if (!evaluate(p, r)) {
    result.norm = std::numeric_limits<double>::infinity();
    return result;
  }
  // The termination is checked per column, so that it is overrun by one
  // evaluation at most.
  auto finite_differences = [&] {
    ++result.jacobians;
    if (jacobian_of) return jacobian_of(p, r, jacobian, result.evaluations);
    return forward_differences(residual, p, r, hi, 0, n, termination, jacobian, result.evaluations);
  };
  // Broyden's update: the least change to the Jacobian that maps `step` to
  // the change of the residual, r_trial - r, it caused.
  auto secant_update = [&](const VecX& dp) {
    if (dp.squaredNorm() > 0.0) jacobian += (r_trial - r - jacobian * dp) * dp.transpose() / dp.squaredNorm();
  };
  if (!finite_differences()) {
    result.norm = r.norm();
    return result;
  }
  bool fresh = true;
  int retries = 0;  // failed steps since the last success or fresh Jacobian
  double damping = kInitialDamping;
  std::vector<double> history;
  for (int it = 0; it < settings.max_iterations && r.norm() > settings.tolerance && !termination(); ++it) {
    history.push_back(r.norm());
    if (hopeless(history)) break;
    ++result.iterations;
    damped_step.trial(jacobian, r, damping, lo, hi, p, trial);
    const bool defined = evaluate(trial, r_trial);
    if (defined && r_trial.norm() < r.norm()) {
      secant_update(trial - p);
      p = trial;
      r = r_trial;
      damping = std::max(damping / kDampingDecrease, kMinDamping);
      fresh = false;
      retries = 0;
    } else if (!fresh && retries < settings.stale_retries) {
      ++retries;
      if (defined) secant_update(trial - p);
      damping = std::min(damping * kDampingIncrease, kMaxDamping);
    } else if (!fresh) {
      if (!finite_differences()) break;
      fresh = true;
      retries = 0;
    } else if ((damping *= kDampingIncrease) > kMaxDamping) {
      break;
    }
  }
  result.norm = r.norm();
  return result;
}

}  // namespace kinoatlas
