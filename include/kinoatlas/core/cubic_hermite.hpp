#pragma once
/// @file
/// The range a smooth quantity covers over one integration step, from its
/// values and rates at the step's two ends: the cubic Hermite interpolant,
/// which follows the motion to O(h^4) between the ends. It bounds what the
/// ends alone miss (a velocity that peaks between two steps).

#include <algorithm>
#include <cmath>

namespace kinoatlas {

struct ValueRange {
  double min = 0.0, max = 0.0;
};

/// p0, p1: the values at the step's ends; d0, d1: their rates; h: the step
/// (negative for a step backward in time, the rates still per second).
inline ValueRange cubic_hermite_range(double p0, double p1, double d0, double d1, double h) {
  const double m0 = h * d0, m1 = h * d1;  ///< rates per unit of the step's parameter s in [0, 1]
  const auto at = [&](double s) {
    const double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1;
  };
  ValueRange r{std::min(p0, p1), std::max(p0, p1)};
  const auto note = [&](double s) {
    if (!(s > 0.0 && s < 1.0)) return;
    const double p = at(s);
    r.min = std::min(r.min, p);
    r.max = std::max(r.max, p);
  };
  /// The interpolant's rate a s^2 + b s + c vanishes at its extremes.
  const double a = 6 * (p0 - p1) + 3 * (m0 + m1), b = 6 * (p1 - p0) - 4 * m0 - 2 * m1, c = m0;
  if (std::abs(a) < 1e-300) {
    if (b != 0.0) note(-c / b);
    return r;
  }
  const double discriminant = b * b - 4 * a * c;
  if (discriminant < 0.0) return r;
  const double root = std::sqrt(discriminant);
  /// The root without cancellation, and the other by Vieta's product.
  const double q = -0.5 * (b + std::copysign(root, b));
  note(q / a);
  if (q != 0.0) note(c / q);
  return r;
}

}  // namespace kinoatlas
