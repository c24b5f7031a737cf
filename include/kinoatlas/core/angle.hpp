#pragma once
/// @file
/// An angle wrapped to [-pi, pi], as std::remainder(a, 2 pi) gives it (the
/// nearest multiple of 2 pi removed, exactly). The metric and the loop
/// closure wrap at every integration step, and most of what they wrap is
/// already within [-pi, pi], where remainder returns its argument: that case
/// skips the call, bit for bit the same (remainder was 3% of a throw's plan,
/// now 1.2%: what is left are the loops' angles, near multiples of 2 pi).

#include <cmath>
#include <numbers>

namespace kinoatlas {

inline double wrap_angle(double a) {
  return std::abs(a) <= std::numbers::pi ? a : std::remainder(a, 2.0 * std::numbers::pi);
}

}  // namespace kinoatlas
