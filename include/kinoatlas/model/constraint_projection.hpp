#pragma once
/// @file
/// Moving a state onto the constraint manifold {Phi(q) = 0, Phi_q v = 0}.

#include <kinoatlas/model/closure.hpp>

namespace kinoatlas {

struct ProjectionSettings {
  double tolerance = 1e-12;  ///< on ||Phi(q)||
  int max_iterations = 50;
};

/// Minimum-norm Newton steps q <- q - Phi_q^+ Phi(q) until ||Phi|| <= tolerance.
/// Returns the number of iterations; throws NumericalError when it does not
/// converge or Phi_q loses rank. Leaves `data` (phi, phi_q) at the returned q.
/// The projections allocate nothing.
int project_position(const Model& model, VecX& q, ClosureData& data, const ProjectionSettings& settings = {});

/// Orthogonal projection of v onto the null space of Phi_q(q).
void project_velocity(const Model& model, const VecX& q, VecX& v, ClosureData& data);

/// project_position, then project_velocity with the Jacobian its last
/// iteration left (one closure evaluation fewer); `data` is left at q.
int project_state(const Model& model, VecX& q, VecX& v, ClosureData& data, const ProjectionSettings& settings = {});

/// ||Phi(q)|| and ||Phi_q(q) v|| (2-norms).
double position_residual(const Model& model, const VecX& q, ClosureData& data);
/// ||position rows of Phi(q)||, m: how far the loops are open (rotation rows left out).
double loop_position_residual(const Model& model, const VecX& q, ClosureData& data);
double velocity_residual(const Model& model, const VecX& q, const VecX& v, ClosureData& data);

}  // namespace kinoatlas
