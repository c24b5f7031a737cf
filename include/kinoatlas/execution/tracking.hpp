#pragma once
/// @file
/// Executing a plan on a simulated robot (docs/EXECUTION.md).
///
/// track: computed-torque control (computed_torque.hpp). At every control
/// step the controller measures only the actuated joints (optionally with
/// noise), recovers the full state by forward kinematics
/// (ActuatorStateEstimator) and commands the forces that follow the
/// reference. The reference (q, v, ddq) comes from the plan: each sample
/// interval re-simulated under its action with the controller's model.
/// replay: the plan's actions open loop, no feedback.

#include <kinoatlas/execution/simulated_robot.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include <cstdint>
#include <string>

namespace kinoatlas {

/// An execution takes at most this many steps (duration / step).
inline constexpr double kMaxTrackingSteps = 1e7;

struct TrackingSettings {
  bool feedback = true;        ///< false: replay the plan's actions open loop
  double kp = 400.0;           ///< 1/s^2, on the actuated coordinates, [0, 1e6]
  double kd = 40.0;            ///< 1/s (kp = 400, kd = 40: critically damped at 20 rad/s), [0, 1e4]
  double step = 1e-3;          ///< s, control and simulation step (at most; intervals are split evenly), [1e-5, 0.01]
  double initial_error = 0.0;  ///< rad (or m) added to every actuated coordinate at the start, [-1, 1]
  double sensor_noise = 0.0;   ///< standard deviation on the measured positions (rad) and rates (rad/s), [0, 1]
  std::uint64_t seed = 1;      ///< of the sensor noise
};

struct TrackingReport {
  int steps = 0;
  int saturated_steps = 0;  ///< steps with some actuator at its limit
  double max_error = 0.0;   ///< max |a - a_ref| over actuated joints, rad (or m)
  double rms_error = 0.0;   ///< of the same
  double final_error = 0.0;
  double max_full_error = 0.0;          ///< max over all joints, wrapped
  double max_end_effector_error = 0.0;  ///< m, max distance of the end effector from its reference (0: none)
  double max_velocity_error = 0.0;      ///< max |v - v_ref| over all joints
  double max_effort_ratio = 0.0;        ///< max |u_i| / limit_i commanded
  double max_loop_residual = 0.0;       ///< m, of the simulated robot
  double min_abs_det = 0.0;             ///< of the simulated robot's det(Phi_r)
  bool estimator_failed = false;        ///< forward kinematics failed (near a singularity)
  bool engine_failed = false;
  bool contact = false;  ///< a checked pair touched (the robot hit something)
  std::string message;
};

struct TrackingResult {
  Trajectory executed;  ///< the simulated robot's motion, one sample per control step
  TrackingReport report;
  std::string engine;  ///< the simulated robot's name

  bool completed() const { return report.message.empty(); }
};

/// Runs `plan` (a trajectory of `model`) on `robot`, which may simulate a
/// different model (mass error). Throws InputError when the plan has fewer
/// than two samples or does not match the model, when settings.step is not
/// positive (field "step"), or when the start perturbed by initial_error
/// cannot be assembled (field "initial_error").
TrackingResult track(const Model& model, const Trajectory& plan, SimulatedRobot& robot,
                     const TrackingSettings& settings);

}  // namespace kinoatlas
