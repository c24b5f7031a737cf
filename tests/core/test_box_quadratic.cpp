// The box-constrained quadratic minimiser (core/box_quadratic.hpp) against
// brute force: every pattern of coordinates held at a bound, the free ones
// solved exactly, the best feasible one kept.
#include <kinoatlas/core/box_quadratic.hpp>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <limits>
#include <random>

namespace kinoatlas {
namespace {

double objective(const MatX& h, const VecX& g, const VecX& x) { return 0.5 * x.dot(h * x) + g.dot(x); }

// The minimum over the box by enumeration of the 3^n patterns (free, at the
// lower bound, at the upper bound).
double brute_force_minimum(const MatX& h, const VecX& g, const VecX& lo, const VecX& hi) {
  const int n = static_cast<int>(g.size());
  int patterns = 1;
  for (int i = 0; i < n; ++i) patterns *= 3;
  double best = std::numeric_limits<double>::infinity();
  for (int code = 0; code < patterns; ++code) {
    VecX x = VecX::Zero(n);
    std::vector<int> free;
    for (int i = 0, c = code; i < n; ++i, c /= 3) {
      if (c % 3 == 0)
        free.push_back(i);
      else
        x[i] = c % 3 == 1 ? lo[i] : hi[i];
    }
    const int m = static_cast<int>(free.size());
    MatX hf(m, m);
    VecX rhs(m);
    for (int a = 0; a < m; ++a) {
      rhs[a] = -g[free[a]] - h.row(free[a]).dot(x);
      for (int b = 0; b < m; ++b) hf(a, b) = h(free[a], free[b]);
    }
    const VecX xf = hf.ldlt().solve(rhs);
    for (int a = 0; a < m; ++a) x[free[a]] = xf[a];
    if (!x.allFinite() || (x - lo).minCoeff() < -1e-12 || (hi - x).minCoeff() < -1e-12) continue;
    best = std::min(best, objective(h, g, x));
  }
  return best;
}

TEST(BoxQuadratic, IsTheMinimiserFoundByEnumeration) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  int held = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 6;
    const MatX a = MatX::NullaryExpr(n + 2, n, [&] { return uniform(rng); });
    const MatX h = a.transpose() * a + 1e-3 * MatX::Identity(n, n);
    const VecX g = 3.0 * VecX::NullaryExpr(n, [&] { return uniform(rng); });
    // An asymmetric box around zero, one coordinate's bounds on one side of it.
    VecX lo = -VecX::NullaryExpr(n, [&] { return 0.1 + std::abs(uniform(rng)); });
    VecX hi = VecX::NullaryExpr(n, [&] { return 0.1 + std::abs(uniform(rng)); });
    if (trial % 3 == 0) lo[0] = 0.2 * hi[0];
    const VecX start = 0.5 * (lo + hi);
    VecX x = start;
    BoxQuadratic box(n);
    box.minimise(h, g, lo, hi, x);
    ASSERT_TRUE(((x - lo).array() >= 0.0).all() && ((hi - x).array() >= 0.0).all())
        << "trial " << trial << ": " << (x - lo).transpose() << " / " << (hi - x).transpose();
    const double best = brute_force_minimum(h, g, lo, hi);
    EXPECT_NEAR(objective(h, g, x), best, 1e-10 * (1.0 + std::abs(best))) << "trial " << trial;
    // The multipliers: zero gradient where free, pointing out where held.
    const VecX gradient = h * x + g;
    for (int i = 0; i < n; ++i) {
      if (x[i] == lo[i] || x[i] == hi[i]) {
        EXPECT_GE((x[i] == lo[i] ? 1.0 : -1.0) * gradient[i], -1e-10) << "trial " << trial;
        ++held;
      } else {
        EXPECT_NEAR(gradient[i], 0.0, 1e-9) << "trial " << trial;
      }
    }
  }
  EXPECT_GT(held, 100);  // the bounds mattered
}

// A least-squares problem (H = J'J, g = J'r) where one coordinate has no
// effect: its column of J is zero, and it goes to zero (the steering's
// forces of an actuator that cannot move the state).
TEST(BoxQuadratic, ACoordinateWithoutEffectGoesToZero) {
  MatX j = MatX::Zero(3, 2);
  j.col(0) << 1.0, 2.0, -1.0;
  const VecX r = (VecX(3) << 0.5, -1.0, 2.0).finished();
  const MatX h = j.transpose() * j;
  const VecX g = j.transpose() * r;
  const VecX lo = (VecX(2) << -1.0, -3.0).finished(), hi = (VecX(2) << 1.0, 2.0).finished();
  VecX x = (VecX(2) << 0.0, 1.5).finished();
  BoxQuadratic(2).minimise(h, g, lo, hi, x);
  EXPECT_NEAR(x[0], -g[0] / h(0, 0), 1e-12);
  EXPECT_EQ(x[1], 0.0);
}

}  // namespace
}  // namespace kinoatlas
