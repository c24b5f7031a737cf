#pragma once
/// @file
/// Set-points for a drive: a plan's actuated joints at a fixed rate, taken
/// on the exact motion (each sample interval re-simulated under its action
/// with the projected RK4 of projected_rk4.hpp, not interpolated between
/// samples), with the feed-forward effort of inverse dynamics along it
/// (docs/EXPORT.md). Files: io/set_points_file.hpp.

#include <kinoatlas/trajectory/trajectory.hpp>

#include <string>
#include <vector>

namespace kinoatlas {

/// The rates a plan can be resampled at, Hz.
inline constexpr double kMinSetPointRate = 1.0, kMaxSetPointRate = 1e5;
/// At most this many set-points (1,000 s at 1 kHz).
inline constexpr double kMaxSetPoints = 1e6;
/// The longest integration step between two set-points, s.
inline constexpr double kSetPointStep = 2.5e-4;

/// Row k is the motion at t[k] = k / rate from its start, for k = 0 up to
/// the last k with k / rate <= the duration; column a is model.actuated[a].
struct SetPoints {
  std::string model;
  std::vector<std::string> joints;  ///< the actuated joints' names
  double rate = 1000.0;             ///< Hz
  VecX t;                           ///< s
  MatX position, velocity;          ///< rad, rad/s (or m, m/s)
  MatX acceleration;                ///< rad/s^2 (or m/s^2)
  MatX effort;                      ///< N m (or N): see resample

  int size() const { return static_cast<int>(t.size()); }
};

/// Each sample interval is re-simulated from its sample's state (as check
/// and track do), with steps of at most kSetPointStep; a row within 1e-9 s
/// of a sample's time is that sample's. Position, velocity and
/// acceleration are the motion's at t[k]. The effort is the feed-forward
/// a drive holds for one period: the mean of the inverse dynamics along
/// the motion over [t[k], t[k] + 1/rate) (up to the motion's end; the row
/// on the end: the inverse dynamics there). Where no action switches
/// within the period it is the inverse dynamics at t[k]; where one does,
/// holding the mean gives the period the plan's impulse, so that the
/// motion's switches between set-points shift it by O(1/rate^2), not
/// O(1/rate).
/// Throws InputError when the plan is not one of `model`
/// (require_trajectory_of) or has fewer than two samples, when `rate` is
/// outside [kMinSetPointRate, kMaxSetPointRate] or gives more than
/// kMaxSetPoints rows (field "rate"), or when an interval cannot be
/// re-simulated (field "samples": a state at a forward singularity).
SetPoints resample(const Model& model, const Trajectory& plan, double rate = 1000.0);

}  // namespace kinoatlas
