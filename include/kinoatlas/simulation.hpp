#pragma once
// Simulation under a constant action.
//
// simulate() integrates on the state-space manifold with the chart-based
// integrators (integrator.hpp). ProjectedRk4 is the other way: classical RK4
// on (q, v) followed by a projection back onto {Phi = 0, Phi_q v = 0}.
// Simple and independent of the chart machinery, which is why `kinoatlas
// check` uses it to re-simulate plans.

#include <kinoatlas/dynamics.hpp>
#include <kinoatlas/integrator.hpp>
#include <kinoatlas/trajectory.hpp>

namespace kinoatlas {

struct ProjectedRk4 {
  explicit ProjectedRk4(const Model& model);

  // Advances (q, v) by h (negative h integrates backward in time) under the
  // constant action u. Throws NumericalError when the dynamics or the
  // projection fail.
  void step(const Model& model, VecX& q, VecX& v, const VecX& u, double h);
  // Without the projection (ambient RK4, for comparisons).
  void step_unprojected(const Model& model, VecX& q, VecX& v, const VecX& u, double h);

  DynamicsData dynamics;
  VecX kq[4], kv[4], q_stage, v_stage;
};

struct SimulationRequest {
  VecX q0, v0, u;           // (q0, v0) must lie on the manifold (see accept_state)
  double duration = 1.0;    // s
  double step = 0.01;       // s, at most 0.05 (one sample per step)
  IntegrationMethod method = IntegrationMethod::rk4;
  SingularityAvoidance avoidance;
  AtlasSettings atlas;
};

// Simulates under a constant action and records every step (with b when
// singularity avoidance is on). A refused step ends the trajectory early
// with success = false and a "message". Throws InputError (field "q0") when
// the start is inside the singularity margin.
Trajectory simulate(const Model& model, const SimulationRequest& request);

// The same with ProjectedRk4 (method, avoidance and atlas are ignored).
Trajectory simulate_projected_rk4(const Model& model, const SimulationRequest& request);

}  // namespace kinoatlas
