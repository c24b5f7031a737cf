#pragma once
/// @file
/// The reference integrator: classical RK4 on (q, v) followed by a
/// projection back onto {Phi = 0, Phi_q v = 0}. Simple and independent of
/// the chart machinery (integrator.hpp), which is why `check` re-simulates
/// plans with it and the gap closer uses it for its smooth fixed-step maps.

#include <kinoatlas/model/dynamics.hpp>

namespace kinoatlas {

struct ProjectedRk4 {
  explicit ProjectedRk4(const Model& model);

  /// Advances (q, v) by h (negative h integrates backward in time) under the
  /// constant action u. Throws NumericalError when the dynamics or the
  /// projection fail. Leaves dynamics.closure (phi, phi_q) at the new q.
  void step(const Model& model, VecX& q, VecX& v, const VecX& u, double h);
  /// Without the projection (ambient RK4, for comparisons).
  void step_unprojected(const Model& model, VecX& q, VecX& v, const VecX& u, double h);

  DynamicsData dynamics;
  VecX kq[4], kv[4], q_stage, v_stage;
};

}  // namespace kinoatlas
