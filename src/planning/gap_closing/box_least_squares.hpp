#pragma once
// Nonlinear least squares within a box: the gap closer's solver.
//
// Damped Gauss-Newton (Levenberg-Marquardt) on min |r(p)| subject to
// lo <= p <= hi, where r costs a simulation and has no derivatives of its
// own: the Jacobian is taken by forward differences (one evaluation per
// parameter), then kept up to date by Broyden's rank-one secant updates
// (no evaluation), and taken afresh only when steps with more damping keep
// failing. Each step is the damped linear model's minimiser within the box
// (core/box_quadratic.hpp).

#include <kinoatlas/core/termination.hpp>
#include <kinoatlas/core/types.hpp>

#include <functional>

namespace kinoatlas {

// r(p) into r (sized by the caller); false where r is not defined there
// (the simulation failed).
using Residual = std::function<bool(const VecX& p, VecX& r)>;

// The Jacobian of r at p (where r(p) = r) into `jacobian`; false where it
// could not be taken (a simulation failed, or the termination said so).
// Counts its evaluations of r in `evaluations`.
using Jacobian = std::function<bool(const VecX& p, const VecX& r, MatX& jacobian, long& evaluations)>;

// Columns [begin, end) of the Jacobian of `residual` at p by forward
// differences (backward ones at the upper bound, to stay in the box);
// stops, returning false, once `termination` says so (checked per column)
// or an evaluation fails. The solver's own Jacobian, column by column.
bool forward_differences(const Residual& residual, const VecX& p, const VecX& r, const VecX& hi, int begin, int end,
                         const Termination& termination, MatX& jacobian, long& evaluations);

struct BoxLeastSquaresSettings {
  int max_iterations = 200;  // steps tried, retries included
  double tolerance = 1e-9;   // stops once |r| is at most this
  // Failed steps with a Broyden-updated Jacobian retried with more damping
  // before a fresh Jacobian is taken.
  int stale_retries = 2;
};

struct BoxLeastSquaresResult {
  double norm = 0.0;     // |r(p)| at the returned p; infinity where undefined
  int iterations = 0;    // steps tried
  int jacobians = 0;     // finite-difference Jacobians taken
  long evaluations = 0;  // of r, the finite differences' included
};

// Improves p (within [lo, hi], rows residuals) in place until |r| is at most
// the tolerance, the steps stall, the iterations run out or `termination`
// says so (checked before every step and every finite-difference column).
// The fresh Jacobians are `jacobian`'s where given (it must agree with
// forward_differences of r over all columns), else forward_differences'.
BoxLeastSquaresResult box_least_squares(const Residual& residual, const VecX& lo, const VecX& hi, int rows,
                                        const BoxLeastSquaresSettings& settings, const Termination& termination,
                                        VecX& p, const Jacobian& jacobian = nullptr);

}  // namespace kinoatlas
