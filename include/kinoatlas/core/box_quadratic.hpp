#pragma once
/// @file
/// A convex quadratic minimised within a box: min 1/2 x'Hx + g'x subject to
/// lo <= x <= hi, with H symmetric positive semi-definite and g in its range
/// (a least-squares problem: H = J'J, g = J'r). Linearised steering's action
/// (n_a unknowns) and the gap closer's damped Gauss-Newton step (up to 3 per
/// adjusted action) are such problems.

#include <kinoatlas/core/types.hpp>

#include <Eigen/Cholesky>

namespace kinoatlas {

/// A primal active-set method: x stays feasible; each round moves towards
/// the minimiser over the free coordinates until a bound blocks (that
/// coordinate is then held there), and releases the held coordinate whose
/// multiplier has the wrong sign once none blocks. It ends in at most a few
/// rounds per coordinate. A coordinate with no curvature at all (a zero
/// column of J) goes to zero. The workspace is sized once: minimise()
/// allocates nothing for problems of the constructor's size.
class BoxQuadratic {
 public:
  explicit BoxQuadratic(int n = 0);

  /// x: a feasible start (lo <= x <= hi, lo <= hi) in, the minimiser out.
  void minimise(const MatX& hessian, const VecX& gradient, const VecX& lo, const VecX& hi, VecX& x);

 private:
  MatX system_;
  VecX rhs_, direction_;
  Eigen::VectorXi held_;  ///< 0 free, -1 at the lower bound, +1 at the upper
  Eigen::LDLT<MatX> ldlt_;
};

}  // namespace kinoatlas
