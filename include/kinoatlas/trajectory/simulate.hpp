#pragma once
/// @file
/// Simulation under a constant action on the state-space manifold, with the
/// chart-based integrators (integrator.hpp): `kinoatlas simulate`.

#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include <string>

namespace kinoatlas {

/// A simulation records one sample per step: duration / step is bounded.
inline constexpr double kMaxSimulationSteps = 1e6;

struct SimulationRequest {
  VecX q0, v0, u;         ///< (q0, v0) must lie on the manifold (see accept_state)
  double duration = 1.0;  ///< s, (0, 1e4]
  double step = 0.01;     ///< s, [1e-5, 0.05] (one sample per step)
  IntegrationMethod method = IntegrationMethod::rk4;
  SingularityAvoidance avoidance;
  AtlasSettings atlas;
};

struct SimulationResult {
  Trajectory trajectory;  ///< every accepted step (with b when avoidance is on)
  bool completed = true;  ///< false: a step was refused and the motion ends early
  std::string message;    ///< why it ended early ("" when completed)
  bool singularity_avoidance = true;
  IntegrationMethod method = IntegrationMethod::rk4;
  int charts = 0;  ///< of the atlas grown along the motion
};

/// Throws InputError (field "q0") when the start is inside the singularity
/// margin, "duration" or "step" (or "u": [-1e6, 1e6]) out of their ranges.
SimulationResult simulate(const Model& model, const SimulationRequest& request);

}  // namespace kinoatlas
