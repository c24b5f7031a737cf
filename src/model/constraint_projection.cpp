#include <kinoatlas/core/error.hpp>
#include <kinoatlas/model/constraint_projection.hpp>

#include <Eigen/Cholesky>

#include <fmt/format.h>

#include <cmath>

namespace kinoatlas {

namespace {

// Solves (Phi_q Phi_q^T) y = r for r in data.projection_rhs and leaves
// Phi_q^T y in data.correction: the minimum-norm correction whose image
// under Phi_q is r. Allocates nothing.
void minimum_norm_correction(ClosureData& data) {
  data.gram.noalias() = data.phi_q * data.phi_q.transpose();
  data.gram_ldlt.compute(data.gram);
  if (data.gram_ldlt.info() != Eigen::Success || data.gram_ldlt.vectorD().cwiseAbs().minCoeff() < 1e-14)
    throw NumericalError("projection: the loop-closure Jacobian Phi_q has lost rank");
  data.gram_ldlt.solveInPlace(data.projection_rhs);
  data.correction.noalias() = data.phi_q.transpose() * data.projection_rhs;
}

// v onto the null space of data.phi_q.
void project_velocity_with_closure(VecX& v, ClosureData& data) {
  data.projection_rhs.noalias() = data.phi_q * v;
  minimum_norm_correction(data);
  v -= data.correction;
}

}  // namespace

int project_position(const Model& model, VecX& q, ClosureData& data, const ProjectionSettings& settings) {
  if (model.ne() == 0) return 0;
  for (int it = 0; it <= settings.max_iterations; ++it) {
    compute_closure(model, q, nullptr, ClosureOrder::jacobian, data);
    if (!data.phi.allFinite()) throw NumericalError("projection: closure residual is not finite");
    if (data.phi.norm() <= settings.tolerance) return it;
    data.projection_rhs = data.phi;
    minimum_norm_correction(data);
    q -= data.correction;
  }
  throw NumericalError(
      fmt::format("projection: Newton did not close the loops in {} iterations "
                  "(residual {:.3g})",
                  settings.max_iterations, data.phi.norm()));
}

void project_velocity(const Model& model, const VecX& q, VecX& v, ClosureData& data) {
  if (model.ne() == 0) return;
  compute_closure(model, q, nullptr, ClosureOrder::jacobian, data);
  project_velocity_with_closure(v, data);
}

int project_state(const Model& model, VecX& q, VecX& v, ClosureData& data, const ProjectionSettings& settings) {
  if (model.ne() == 0) return 0;
  const int iterations = project_position(model, q, data, settings);
  project_velocity_with_closure(v, data);  // its last iteration's Phi_q is at q
  return iterations;
}

double position_residual(const Model& model, const VecX& q, ClosureData& data) {
  if (model.ne() == 0) return 0.0;
  compute_closure(model, q, nullptr, ClosureOrder::residual, data);
  return data.phi.norm();
}

double loop_position_residual(const Model& model, const VecX& q, ClosureData& data) {
  if (model.ne() == 0) return 0.0;
  compute_closure(model, q, nullptr, ClosureOrder::residual, data);
  // The position rows: x, y of each planar loop's (x, y, angle); in space
  // the kept rows among each loop's first three (position, then rotation).
  double sum = 0.0;
  for (int i = 0; i < model.ne(); ++i) {
    const bool position = model.spatial ? model.closure_rows[i] % 6 < 3 : i % 3 < 2;
    if (position) sum += data.phi[i] * data.phi[i];
  }
  return std::sqrt(sum);
}

double velocity_residual(const Model& model, const VecX& q, const VecX& v, ClosureData& data) {
  if (model.ne() == 0) return 0.0;
  compute_closure(model, q, nullptr, ClosureOrder::jacobian, data);
  return (data.phi_q * v).norm();
}

}  // namespace kinoatlas
